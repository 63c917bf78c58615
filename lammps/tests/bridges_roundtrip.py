#!/usr/bin/env python3
"""A state moves in and out of LAMMPS with its bridges.

1. A data file and a bridges file in the `wetjam export-lammps` format are read
   (serial and np 2); after `run 0` the written bridge set equals the one read, which
   holds every touching pair and only some of the stretched pairs with s <= d_c (so
   the file, not the geometry, decides those).
2. write_restart / read_restart keeps the bridges (the per-atom lists are in the file).
3. A bridges file naming an atom that does not exist is refused with a message.
"""
import argparse
import math
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bridgesio import read_bridges  # noqa: E402
from statefiles import fcc_state, separation, write_bridges, write_data  # noqa: E402

THETA = math.pi / 9.0
V_B = 1e-4
D_C = (1 + THETA / 2) * V_B ** (1.0 / 3.0)

HEADER = """units lj
atom_style sphere
atom_modify map array
boundary p p p
comm_modify vel yes
neighbor 0.3 bin
"""
PAIR = f"""pair_style wet/capillary 1.0 1.0 1e-2 {THETA!r} {V_B!r}
pair_coeff * *
compute cp all pair wet/capillary
thermo_style custom step pe pxy c_cp[1] c_cp[2]
thermo_modify norm no
"""


def run(cmd, cwd):
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--wetlmp", required=True)
    ap.add_argument("--mpirun", required=True)
    ap.add_argument("--workdir", required=True)
    a = ap.parse_args()
    wd = a.workdir
    os.makedirs(wd, exist_ok=True)

    st = fcc_state(cells=5, phi=0.64, tilt_strain=0.013, jitter=0.06, seed=11)
    n = len(st["pos"])
    touching, stretched, near = [], [], 0
    for i in range(n):
        for j in range(i + 1, n):
            s = separation(st, i, j)
            if abs(s) < 1e-9 or abs(s - D_C) < 1e-9:
                near += 1
            if s <= 0:
                touching.append((i + 1, j + 1))
            elif s <= D_C:
                stretched.append((i + 1, j + 1))
    bridged = sorted(touching + stretched[::2])
    write_data(st, os.path.join(wd, "state.data"))
    write_bridges(bridged, os.path.join(wd, "bridges_in.txt"))

    passed = failed = 0

    def check(ok, what, detail=""):
        nonlocal passed, failed
        print(("ok   " if ok else "FAIL ") + what + ("" if ok else "\n" + detail[-3000:]))
        passed, failed = (passed + 1, failed) if ok else (passed, failed + 1)

    check(near == 0 and len(touching) > 50 and len(stretched) > 50,
          f"state has {len(touching)} touching and {len(stretched)} stretched pairs")

    # 1. read, run 0, write: serial and np 2
    with open(os.path.join(wd, "read.lmp"), "w") as fh:
        fh.write(HEADER + "read_data state.data\n" + PAIR +
                 "fix br all wet/bridges file bridges_in.txt\n"
                 "run 0\nfix_modify br write ${out}\nwrite_restart state.restart\n")
    for tag, prefix in [("serial", []), ("np2", [a.mpirun, "-np", "2"])]:
        out = f"bridges_out_{tag}.txt"
        res = run(prefix + [a.wetlmp, "-in", "read.lmp", "-var", "out", out, "-log",
                            f"read_{tag}.log", "-screen", "none"], wd)
        ok = res.returncode == 0 and read_bridges(os.path.join(wd, out)) == bridged
        check(ok, f"{tag}: bridges written after run 0 equal the {len(bridged)} read",
              res.stdout + res.stderr)

    # 2. restart keeps the bridges (read back on 2 ranks)
    with open(os.path.join(wd, "restart.lmp"), "w") as fh:
        fh.write("read_restart state.restart\ncomm_modify vel yes\nneighbor 0.3 bin\n"
                 "fix br all wet/bridges\nfix_modify br write bridges_restart_before.txt\n"
                 "run 0\nfix_modify br write bridges_restart.txt\n")
    res = run([a.mpirun, "-np", "2", a.wetlmp, "-in", "restart.lmp", "-log", "restart.log",
               "-screen", "none"], wd)
    ok = (res.returncode == 0
          and read_bridges(os.path.join(wd, "bridges_restart_before.txt")) == bridged
          and read_bridges(os.path.join(wd, "bridges_restart.txt")) == bridged)
    check(ok, "restart file carries the bridges (np 2)", res.stdout + res.stderr)

    # 3. a bad bridges file is refused
    write_bridges(bridged[:3] + [(1, n + 7)], os.path.join(wd, "bridges_bad.txt"))
    with open(os.path.join(wd, "bad.lmp"), "w") as fh:
        fh.write(HEADER + "read_data state.data\n" + PAIR +
                 "fix br all wet/bridges file bridges_bad.txt\n")
    res = run([a.wetlmp, "-in", "bad.lmp", "-log", "none"], wd)
    check(res.returncode != 0 and "not in the system" in res.stdout + res.stderr,
          "bridges file with an unknown atom id is refused", res.stdout + res.stderr)

    print(f"{passed} passed, {failed} failed")
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
