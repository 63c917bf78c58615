#!/usr/bin/env python3
"""`mpirun -np 2` against a serial run of the same dense wet packing (dense_wet.lmp).

2048 atoms in a shearing triclinic box: bridges form and break, atoms migrate between the
two ranks. After the run the positions, velocities and forces must agree to round-off
(summation order differs between the runs), and the bridge sets must be identical.
"""
import argparse
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bridgesio import read_bridges, read_dump  # noqa: E402


def run(cmd, log):
    with open(log, "w") as fh:
        res = subprocess.run(cmd, stdout=fh, stderr=subprocess.STDOUT)
    if res.returncode != 0:
        print(open(log).read()[-3000:])
        raise SystemExit(f"FAIL: {' '.join(cmd)} exited {res.returncode}")


def final_counts(path):
    last = [l for l in open(path) if l.startswith("FINAL")][-1].split()
    return [float(v) for v in last[1:]]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--wetlmp", required=True)
    ap.add_argument("--mpirun", required=True)
    ap.add_argument("--inputs", required=True)
    ap.add_argument("--workdir", required=True)
    ap.add_argument("--steps", default="2000")
    a = ap.parse_args()
    inp = os.path.join(a.inputs, "dense_wet.lmp")
    outs = {}
    for name, prefix in [("serial", []), ("np2", [a.mpirun, "-np", "2"])]:
        d = os.path.join(a.workdir, name)
        os.makedirs(d, exist_ok=True)
        run(prefix + [a.wetlmp, "-in", inp, "-var", "out", d, "-var", "steps", a.steps,
                      "-log", os.path.join(d, "log.lammps")], os.path.join(d, "screen.txt"))
        outs[name] = d

    passed = failed = 0

    def check(ok, what):
        nonlocal passed, failed
        print(("ok   " if ok else "FAIL ") + what)
        if ok:
            passed += 1
        else:
            failed += 1

    s_rows, cols = read_dump(os.path.join(outs["serial"], "final.dump"))
    p_rows, _ = read_dump(os.path.join(outs["np2"], "final.dump"))
    check(sorted(s_rows) == sorted(p_rows), f"same {len(s_rows)} atom ids")
    worst = {c: 0.0 for c in cols}
    for i, sv in s_rows.items():
        pv = p_rows.get(i)
        if pv is None:
            continue
        for c, x, y in zip(cols, sv, pv):
            worst[c] = max(worst[c], abs(x - y))
    for group, tol in [(("x", "y", "z"), 1e-9), (("vx", "vy", "vz"), 1e-9), (("fx", "fy", "fz"), 1e-8)]:
        w = max(worst[c] for c in group)
        check(w <= tol, f"max |{'/'.join(group)} serial - np2| = {w:.3e} <= {tol:g}")

    sb = read_bridges(os.path.join(outs["serial"], "bridges.txt"))
    pb = read_bridges(os.path.join(outs["np2"], "bridges.txt"))
    check(sb == pb, f"identical bridge sets ({len(sb)} serial, {len(pb)} np2)")
    check(all(i < j for i, j in pb) and pb == sorted(pb), "bridges file sorted with i < j")
    sc, pc = final_counts(os.path.join(outs["serial"], "final.txt")), \
        final_counts(os.path.join(outs["np2"], "final.txt"))
    check(sc[:4] == pc[:4], f"bridges, N_con, N_+, N_- agree: {sc[:4]} vs {pc[:4]}")
    check(abs(sc[4] - pc[4]) <= 1e-10 * max(1e-12, abs(sc[4])), f"pxy agrees: {sc[4]} vs {pc[4]}")
    check(int(sc[0]) == len(sb), "compute pair bridge count = bridges file length")

    mid = set(read_bridges(os.path.join(outs["serial"], "bridges_mid.txt")))
    fin = set(sb)
    check(len(mid - fin) > 0 and len(fin - mid) > 0,
          f"bridges broke ({len(mid - fin)}) and formed ({len(fin - mid)}) in the second half")
    print(f"{passed} passed, {failed} failed")
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
