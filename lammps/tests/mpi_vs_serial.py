#!/usr/bin/env python3
"""`mpirun -np 2` against a serial run of the same dense packing (dense_wet.lmp).

2048 atoms in a shearing triclinic box: bridges form and break, atoms migrate between the
two ranks. After the run the positions, velocities and forces must agree to round-off
(summation order differs between the runs), the contact counts and the stress exactly or
to round-off, and the bridge sets must be identical. Three cases: the wet law (full
neighbour list), and the dry law (half list) with newton off, as the inputs run it, and on.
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
    passed = failed = 0
    counts = {}
    for case, gamma_s, newton in [("wet", "1e-2", "off"), ("dry", "0", "off"),
                                  ("dry_newton_on", "0", "on")]:
        p, f, counts[case] = compare(a, case, gamma_s, newton)
        passed += p
        failed += f
    # a pair across ranks or periodic images is met twice with newton off and once with it
    # on: counted once either way (the trajectories differ at round-off only)
    same = counts["dry"][:4] == counts["dry_newton_on"][:4]
    print(("ok   " if same else "FAIL ") + f"dry N_con, N_+ with newton off = with newton on: "
          f"{counts['dry'][:4]} vs {counts['dry_newton_on'][:4]}")
    passed, failed = passed + same, failed + (not same)
    print(f"{passed} passed, {failed} failed")
    return 0 if failed == 0 else 1


def compare(a, case, gamma_s, newton):
    """Serial against np 2 for one case; returns (passed, failed)."""
    inp = os.path.join(a.inputs, "dense_wet.lmp")
    outs = {}
    for name, prefix in [("serial", []), ("np2", [a.mpirun, "-np", "2"])]:
        d = os.path.join(a.workdir, case, name)
        os.makedirs(d, exist_ok=True)
        run(prefix + [a.wetlmp, "-in", inp, "-var", "out", d, "-var", "steps", a.steps,
                      "-var", "gamma_s", gamma_s, "-var", "newton", newton,
                      "-log", os.path.join(d, "log.lammps")], os.path.join(d, "screen.txt"))
        outs[name] = d

    passed = failed = 0

    def check(ok, what):
        nonlocal passed, failed
        print(("ok   " if ok else "FAIL ") + f"[{case}] " + what)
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

    if float(gamma_s) > 0:
        mid = set(read_bridges(os.path.join(outs["serial"], "bridges_mid.txt")))
        fin = set(sb)
        check(len(mid - fin) > 0 and len(fin - mid) > 0,
              f"bridges broke ({len(mid - fin)}) and formed ({len(fin - mid)}) in the second half")
    else:
        check(len(sb) == 0 and sc[0] == 0 and sc[3] == 0, "dry: no bridges, no N_-")
    return passed, failed, sc


if __name__ == "__main__":
    sys.exit(main())
