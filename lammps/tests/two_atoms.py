#!/usr/bin/env python3
"""Two-atom hysteresis curves of pair style wet/capillary against the analytic law.

The pair sits across the periodic boundaries (ghost images), and the virial is checked
too: `compute pressure NULL virial` (P and the six components, pxy among them).

Atom 2 approaches atom 1 from s > d_c to overlap, then separates to s > d_c again, along
an oblique direction, with a relative velocity so that damping enters. At every sample
the force on atom 1, the bridge count and N_con, N_+, N_- from `compute pair` are checked
against SPEC §2, evaluated here independently of lammps/wet_law.h. Samples avoid
D = 0 and s = d_c exactly. Dry, wet paper, wet willett, unequal diameters, d_c override.
"""
import argparse
import math
import os
import subprocess
import sys

THETA = math.pi / 9.0


def expected(case, s, vn, bridge):
    """(F scalar, F_static, new bridge flag) from SPEC §2."""
    k_n, xi_n, gamma_s, v_b = case["k_n"], case["xi_n"], case["gamma_s"], case["v_b"]
    d1, d2 = case["d1"], case["d2"]
    delta = -s
    if gamma_s == 0.0:
        fs = k_n * delta if delta >= 0 else 0.0
        fd = -xi_n * vn if delta >= 0 else 0.0
        return fs + fd, fs, False
    a1, a2 = d1 / 2, d2 / 2
    rstar = 2 * a1 * a2 / (a1 + a2)
    ell = 2 * rstar if case["convention"] == "paper" else rstar
    f0 = 2 * math.pi * gamma_s * ell * math.cos(THETA)
    d_c = case.get("d_c", (1 + THETA / 2) * v_b ** (1.0 / 3.0))
    if delta >= 0:
        bridge = True
    elif s > d_c:
        bridge = False
    if delta >= 0:
        fs = k_n * delta - f0
        fd = -xi_n * vn
    elif bridge:
        sh = s * math.sqrt(ell / v_b)
        fs = -f0 / (1 + 1.05 * sh + 2.5 * sh * sh)
        fd = 0.0
    else:
        fs, fd = 0.0, 0.0
    return fs + fd, fs, bridge


def d_c_of(case):
    if case["gamma_s"] == 0.0:
        return 0.0
    return case.get("d_c", (1 + THETA / 2) * case["v_b"] ** (1.0 / 3.0))


def path(case):
    """Separations s and relative normal speeds: approach, then separation."""
    dc = d_c_of(case)
    top = 1.6 * dc + 0.0137 if dc > 0 else 0.0437
    bottom = -0.0813
    n = 29
    down = [top - (top - bottom) * k / n for k in range(n + 1)]
    up = list(reversed(down))[1:]
    samples = [(s, -0.0123) for s in down] + [(s, +0.0211) for s in up]
    for s, _ in samples:
        assert abs(s) > 1e-6 and abs(s - dc) > 1e-6, "sample too close to a branch point"
    return samples


def lammps_input(case, samples, out):
    d1, d2 = case["d1"], case["d2"]
    sigma = (d1 + d2) / 2
    if case["gamma_s"] == 0.0:
        style = f"{case['k_n']} {case['xi_n']} 0 {THETA!r} {case['v_b']!r}"
    else:
        style = f"{case['k_n']} {case['xi_n']} {case['gamma_s']!r} {THETA!r} {case['v_b']!r}"
        if "d_c" in case:
            style += f" d_c {case['d_c']!r}"
        style += f" convention {case['convention']}"
    # oblique axis: atom 2 sits at x1 - r e (e a unit vector), wrapped into the box, so
    # the pair interacts across the periodic boundaries through ghost images
    e = (0.6, 0.48, 0.64)
    x1 = (0.3, 0.3, 0.3)
    lines = [
        "units lj", "atom_style sphere", "atom_modify map array", "boundary p p p",
        "region box block 0 12 0 12 0 12", "create_box 1 box",
        f"create_atoms 1 single {x1[0]} {x1[1]} {x1[2]}", "create_atoms 1 single 6 6 6",
        f"set atom 1 diameter {d1!r} density 1.0", f"set atom 2 diameter {d2!r} density 1.0",
        "comm_modify vel yes", "neighbor 0.2 bin",
        f"pair_style wet/capillary {style}", "pair_coeff * *",
        "fix br all wet/bridges", "compute cp all pair wet/capillary",
        "variable fx1 equal fx[1]", "variable fy1 equal fy[1]", "variable fz1 equal fz[1]",
        "compute pvir all pressure NULL virial",
        "thermo_style custom step c_cp[1] c_cp[2] c_cp[3] c_cp[4] v_fx1 v_fy1 v_fz1 "
        "c_pvir c_pvir[1] c_pvir[2] c_pvir[3] c_pvir[4] c_pvir[5] c_pvir[6]",
        "thermo_modify norm no", "thermo 1",
    ]
    for k, (s, vn) in enumerate(samples):
        r = sigma + s
        x2 = [(x1[c] - r * e[c]) % 12.0 for c in range(3)]
        # v_n = (v_1 - v_2).n_12 with n_12 = +e: give atom 2 velocity -vn e
        v2 = [-vn * e[0], -vn * e[1], -vn * e[2]]
        lines += [
            f"set atom 2 x {x2[0]!r} y {x2[1]!r} z {x2[2]!r} vx {v2[0]!r} vy {v2[1]!r} vz {v2[2]!r}",
            "run 0 post no",
            f'print "SAMPLE {k} $(c_cp[1]:%.17g) $(c_cp[2]:%.17g) $(c_cp[3]:%.17g) '
            f'$(c_cp[4]:%.17g) $(v_fx1:%.17g) $(v_fy1:%.17g) $(v_fz1:%.17g) $(c_pvir:%.17g) '
            f'$(c_pvir[1]:%.17g) $(c_pvir[2]:%.17g) $(c_pvir[3]:%.17g) $(c_pvir[4]:%.17g) '
            f'$(c_pvir[5]:%.17g) $(c_pvir[6]:%.17g)" append {out} screen no',
        ]
    return "\n".join(lines) + "\n", e


CASES = [
    dict(name="dry", k_n=1.0, xi_n=0.5, gamma_s=0.0, v_b=1e-4, d1=1.0, d2=1.0, convention="paper"),
    dict(name="wet_paper", k_n=1.0, xi_n=0.5, gamma_s=1e-2, v_b=1e-4, d1=1.0, d2=1.0,
         convention="paper"),
    dict(name="wet_willett", k_n=1.0, xi_n=0.5, gamma_s=1e-2, v_b=1e-4, d1=1.0, d2=1.0,
         convention="willett"),
    dict(name="wet_paper_unequal", k_n=2.0, xi_n=0.3, gamma_s=2e-2, v_b=3e-4, d1=1.0, d2=0.8,
         convention="paper"),
    dict(name="wet_willett_unequal_dc", k_n=1.0, xi_n=1.0, gamma_s=1e-2, v_b=1e-4, d1=1.2,
         d2=0.9, convention="willett", d_c=0.0317),
]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--wetlmp", required=True)
    ap.add_argument("--workdir", required=True)
    a = ap.parse_args()
    os.makedirs(a.workdir, exist_ok=True)
    passed = failed = 0
    for case in CASES:
        samples = path(case)
        out = os.path.join(a.workdir, case["name"] + ".samples")
        if os.path.exists(out):
            os.remove(out)
        text, e = lammps_input(case, samples, out)
        inp = os.path.join(a.workdir, case["name"] + ".lmp")
        with open(inp, "w") as fh:
            fh.write(text)
        res = subprocess.run([a.wetlmp, "-in", inp, "-log", inp + ".log", "-screen", "none"],
                             capture_output=True, text=True)
        if res.returncode != 0:
            print(f"FAIL {case['name']}: wetlmp exited {res.returncode}\n{res.stdout}{res.stderr}")
            failed += 1
            continue
        rows = [l.split()[1:] for l in open(out) if l.startswith("SAMPLE")]
        bridge = False
        bad = []
        seen = {"bridged": 0, "tail": 0, "apart_in_range": 0}
        for (s, vn), row in zip(samples, rows):
            k, nb, ncon, nplus, nminus, fx, fy, fz = int(row[0]), *map(float, row[1:8])
            pvir = list(map(float, row[8:15]))
            f, fs, bridge = expected(case, s, vn, bridge)
            # force on atom 1 is F n_12, n_12 = +e
            want = [f * e[0], f * e[1], f * e[2]]
            got = [fx, fy, fz]
            tol = 1e-9 * max(1.0, abs(f)) + 1e-12
            if any(abs(g - w) > tol for g, w in zip(got, want)):
                bad.append(f"sample {k} s={s:.5g}: force {got} != {want}")
            # contact virial: W_ab = r_12,a F_1,b, P = tr W / 3V, order xx yy zz xy xz yz
            r = (case["d1"] + case["d2"]) / 2 + s
            vol = 12.0 ** 3
            comp = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)]
            want_p = [f * r / (3 * vol)] + [f * r * e[a] * e[b] / vol for a, b in comp]
            ptol = 1e-9 * max(1.0, abs(f)) / vol + 1e-15
            if any(abs(g - w) > ptol for g, w in zip(pvir, want_p)):
                bad.append(f"sample {k} s={s:.5g}: pressure {pvir} != {want_p}")
            if nb != (1.0 if bridge else 0.0):
                bad.append(f"sample {k} s={s:.5g}: bridges {nb} != {int(bridge)}")
            if ncon != (1.0 if f != 0.0 else 0.0):
                bad.append(f"sample {k} s={s:.5g}: N_con {ncon}")
            if nplus != (1.0 if fs > 0 else 0.0) or nminus != (1.0 if fs < 0 else 0.0):
                bad.append(f"sample {k} s={s:.5g}: N+ {nplus} N- {nminus} for F_s={fs}")
            if bridge:
                seen["bridged"] += 1
                if s > 0:
                    seen["tail"] += 1
            elif 0 < s <= d_c_of(case):
                seen["apart_in_range"] += 1
        if len(rows) != len(samples):
            bad.append(f"{len(rows)} samples written, {len(samples)} expected")
        # the curve must exercise both branches of the hysteresis when wet
        if case["gamma_s"] > 0 and (seen["tail"] == 0 or seen["apart_in_range"] == 0):
            bad.append(f"path does not show the hysteresis: {seen}")
        if bad:
            failed += 1
            print(f"FAIL {case['name']}:\n  " + "\n  ".join(bad[:10]))
        else:
            passed += 1
            print(f"ok   {case['name']}: {len(rows)} samples, {seen}")
    print(f"{passed} passed, {failed} failed")
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
