#!/usr/bin/env python3
"""Smoke test of the protocol inputs (lammps/inputs) on a small exported state, and a
check of the oscillatory-shear equations of motion on a free particle.

relax -> compress (2 affine steps) -> oscillate (nve and sllod integrators) run to
completion and write what they promise; evaluate.lmp applies the Lees-Edwards velocity
jump to the damping of a pair across the y boundary. The free particle under xy wiggle must follow
SPEC §1 with integrator nve: over one cycle the lab velocity changes by
gamma_0 omega p_y T (p_y the peculiar y momentum, T the period).
"""
import argparse
import math
import os
import random
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bridgesio import read_bridges  # noqa: E402
from statefiles import fcc_state, separation, write_bridges, write_data  # noqa: E402

LAW = ["-var", "gamma_s", "1e-2", "-var", "v_b", "1e-4"]


def section(path, name, cols):
    """{id: [values of columns cols]} of a section (`Atoms`, `Velocities`) of a data file."""
    lines = open(path).read().splitlines()
    k = next(i for i, l in enumerate(lines) if l.split("#")[0].strip() == name)
    out = {}
    for l in lines[k + 2:]:
        t = l.split()
        if not t:
            break
        out[int(t[0])] = [float(t[c]) for c in cols]
    return out


def velocities(path):
    return section(path, "Velocities", range(1, 4))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--wetlmp", required=True)
    ap.add_argument("--mpirun", required=True)
    ap.add_argument("--inputs", required=True)
    ap.add_argument("--workdir", required=True)
    a = ap.parse_args()
    wd = a.workdir
    os.makedirs(wd, exist_ok=True)
    passed = failed = 0

    def check(ok, what, detail=""):
        nonlocal passed, failed
        print(("ok   " if ok else "FAIL ") + what + ("" if ok else "\n" + detail[-3000:]))
        passed, failed = (passed + 1, failed) if ok else (passed, failed + 1)

    def lmp(script, extra, np=1, log="log"):
        pre = [a.mpirun, "-np", str(np)] if np > 1 else []
        cmd = pre + [a.wetlmp, "-in", os.path.join(a.inputs, script), "-var", "wetjam_inputs",
                     a.inputs, "-log", log + ".log", "-screen", "none"] + extra
        return subprocess.run(cmd, cwd=wd, capture_output=True, text=True)

    st = fcc_state(cells=3, phi=0.66, tilt_strain=0.0, jitter=0.05, seed=5)
    n = len(st["pos"])
    write_data(st, os.path.join(wd, "state.data"))
    pairs = [(i + 1, j + 1) for i in range(n) for j in range(i + 1, n) if separation(st, i, j) <= 0]
    write_bridges(pairs, os.path.join(wd, "state.bridges"))

    # prepare.lmp: the overlaps of a random placement at phi = 0.45 removed on 2 ranks, with
    # the dry undamped law whatever the law variables say (LAW is wet); no pair overlaps by
    # more than the round-off wetjam accepts (prepare.rs, OVERLAP_TOL = 1e-12)
    rng = random.Random(3)
    n_r = 200
    L_r = (n_r * math.pi / (6.0 * 0.45)) ** (1.0 / 3.0)
    placed = {"L": L_r, "xy": 0.0, "diam": [1.0] * n_r,
              "pos": [[rng.random() * L_r for _ in range(3)] for _ in range(n_r)],
              "vel": [[0.0, 0.0, 0.0]] * n_r}
    write_data(placed, os.path.join(wd, "placed.data"))
    overlaps0 = sum(separation(placed, i, j) < 0 for i in range(n_r) for j in range(i + 1, n_r))
    r = lmp("prepare.lmp", ["-var", "data", "placed.data", "-var", "out", "prepared"] + LAW,
            np=2, log="prepare")
    log = open(os.path.join(wd, "prepare.log")).read() if os.path.exists(
        os.path.join(wd, "prepare.log")) else ""
    line = next((l for l in log.splitlines() if l.startswith("PREPARED ")), "")
    worst = float("nan")
    if r.returncode == 0 and os.path.exists(os.path.join(wd, "prepared.data")):
        got = section(os.path.join(wd, "prepared.data"), "Atoms", range(4, 7))
        done = dict(placed, pos=[got[k + 1] for k in range(n_r)])
        worst = min(separation(done, i, j) for i in range(n_r) for j in range(i + 1, n_r))
    check(r.returncode == 0 and " converged 1 " in line and overlaps0 > 50 and worst >= -1e-12
          and any(l.startswith("pair_style wet/capillary 1.0 0.0 0.0 ") for l in log.splitlines()),
          f"prepare.lmp (np 2): {overlaps0} overlaps of a random placement removed "
          f"(min separation {worst:.3g}), dry and undamped: {line}", r.stdout + r.stderr)

    r = lmp("relax.lmp", ["-var", "data", "state.data", "-var", "bridges", "state.bridges",
                          "-var", "T_th", "1e-7", "-var", "t_check_every", "200", "-var", "max_checks",
                          "100", "-var", "out", "relaxed"] + LAW, log="relax")
    check(r.returncode == 0 and os.path.exists(os.path.join(wd, "relaxed.bridges")),
          "relax.lmp writes the relaxed state", r.stdout + r.stderr)

    r = lmp("compress.lmp", ["-var", "data", "relaxed.data", "-var", "bridges", "relaxed.bridges",
                             "-var", "nsteps", "2", "-var", "dphi", "1e-3", "-var", "T_th",
                             "1e-7", "-var", "t_check_every", "200", "-var", "max_checks", "100",
                             "-var", "out", "comp"] + LAW, np=2, log="compress")
    rows = []
    if os.path.exists(os.path.join(wd, "comp.csv")):
        rows = [l.split() for l in open(os.path.join(wd, "comp.csv")) if not l.startswith("#")]
    ok = r.returncode == 0 and len(rows) == 2 and float(rows[1][0]) > float(rows[0][0])
    check(ok, f"compress.lmp (np 2): 2 affine steps, phi {[row[0] for row in rows]}",
          r.stdout + r.stderr)

    # the FIRE relaxation (the reproduction scene's): each step converged to max_i |F_i| <
    # f_tol, and the row's flag says so; an unknown relaxation is refused by name
    r = lmp("compress.lmp", ["-var", "data", "relaxed.data", "-var", "bridges", "relaxed.bridges",
                             "-var", "nsteps", "2", "-var", "dphi", "1e-3", "-var",
                             "relaxation", "fire", "-var", "f_tol", "1e-9", "-var", "fire_dt",
                             "0.02", "-var", "out", "fire"] + LAW, np=2, log="compress_fire")
    rows = []
    if os.path.exists(os.path.join(wd, "fire.csv")):
        rows = [l.split() for l in open(os.path.join(wd, "fire.csv")) if not l.startswith("#")]
    ok = (r.returncode == 0 and len(rows) == 2 and float(rows[1][0]) > float(rows[0][0])
          and all(row[8] == "1" for row in rows))
    check(ok, f"compress.lmp relaxation fire (np 2): 2 steps, converged {[row[8] for row in rows]}",
          r.stdout + r.stderr)
    # a scene's d_c (the reproduction scene sets 5e-4) reaches the pair: state.lmp's test
    # of "none" must also parse when d_c is a number
    r = lmp("compress.lmp", ["-var", "data", "relaxed.data", "-var", "bridges", "relaxed.bridges",
                             "-var", "nsteps", "1", "-var", "dphi", "1e-3", "-var",
                             "relaxation", "fire", "-var", "f_tol", "1e-9", "-var", "fire_dt",
                             "0.02", "-var", "d_c", "5e-4", "-var", "out", "fire_dc"] + LAW, np=1,
            log="compress_dc")
    log = open(os.path.join(wd, "compress_dc.log")).read() if os.path.exists(
        os.path.join(wd, "compress_dc.log")) else ""
    check(r.returncode == 0 and os.path.exists(os.path.join(wd, "fire_dc.csv"))
          and any(l.startswith("pair_style wet/capillary") and " d_c 5e-4 " in l
                  for l in log.splitlines()),
          "compress.lmp with -var d_c 5e-4: the pair is defined with that d_c",
          r.stdout + r.stderr + log)
    r = lmp("compress.lmp", ["-var", "data", "relaxed.data", "-var", "nsteps", "1", "-var",
                             "relaxation", "sd", "-var", "out", "bad"] + LAW, np=1,
            log="compress_bad")
    log = open(os.path.join(wd, "compress_bad.log")).read() if os.path.exists(
        os.path.join(wd, "compress_bad.log")) else ""
    check(r.returncode != 0 and "invalid parameter relaxation = sd:" in log
          and not os.path.exists(os.path.join(wd, "bad.csv")),
          "compress.lmp refuses relaxation sd by name", r.stdout + r.stderr)

    for integ in ["nve", "sllod"]:
        r = lmp("oscillate.lmp", ["-var", "data", "comp_2.data", "-var", "bridges",
                                  "comp_2.bridges", "-var", "gamma_0", "1e-2", "-var", "omega",
                                  "0.05", "-var", "ncyc", "1", "-var", "nout", "40",
                                  "-var", "integrator", integ, "-var", "out", "shear_" + integ]
                + LAW, np=2, log="shear_" + integ)
        series = []
        path = os.path.join(wd, f"shear_{integ}.csv")
        if os.path.exists(path):
            series = [list(map(float, l.split())) for l in open(path) if not l.startswith("#")]
        # storage modulus from the cycle: G = (omega/pi) int sigma sin(omega t) dt / gamma_0
        g = float("nan")
        if len(series) > 10:
            dt = series[1][0] - series[0][0]
            g = 0.05 / math.pi * sum(s[2] * math.sin(0.05 * s[0]) * dt for s in series) / 1e-2
        check(r.returncode == 0 and len(series) >= 39 and g > 0,
              f"oscillate.lmp integrator {integ} (np 2): {len(series)} rows, G ~ {g:.4g}",
              r.stdout + r.stderr)

    # free particle: one atom, no neighbours
    free = dict(L=10.0, xy=0.0, pos=[[5.0, 4.5, 5.0]], vel=[[0.003, 0.01, 0.0]], diam=[1.0])
    write_data(free, os.path.join(wd, "free.data"))
    g0, om = 0.1, 0.05
    period = 2 * math.pi / om
    for integ in ["nve", "sllod"]:
        r = lmp("oscillate.lmp", ["-var", "data", "free.data", "-var", "gamma_0", str(g0),
                                  "-var", "omega", str(om), "-var", "ncyc", "1", "-var", "nout",
                                  "10", "-var", "integrator", integ, "-var", "out",
                                  "free_" + integ] + LAW, log="free_" + integ)
        if r.returncode != 0:
            check(False, f"free particle {integ} runs", r.stdout + r.stderr)
            continue
        v = velocities(os.path.join(wd, f"free_{integ}_final.data"))[1]
        px0, py = 0.003, 0.01
        steps = round(period / 0.005)
        t_end = steps * 0.005
        y_end = 4.5 + py * t_end
        want = px0 - py * g0 * math.sin(om * t_end) + g0 * om * math.cos(om * t_end) * y_end
        err = abs(v[0] - want)
        change = want - (px0 + g0 * om * 4.5)
        if integ == "nve":
            check(err < 0.02 * abs(change),
                  f"free particle, nve: lab v_x after one cycle {v[0]:.6g}, SPEC §1 {want:.6g} "
                  f"(change {change:.3g}, error {err:.2g})")
        else:
            print(f"info free particle, sllod: lab v_x {v[0]:.6g}, SPEC §1 {want:.6g}, "
                  f"difference {v[0] - want:.3g}")
    # fix wet/shear: a free atom crossing the y boundary upwards keeps its peculiar velocity
    # u_x = v_x - gammadot (y - ylo) (its lab v_x drops by gammadot L when it is remapped),
    # and the tilt is xy0 + gammadot L t; an orthogonal box is refused
    sheared = dict(L=10.0, xy=-2.0, pos=[[5.0, 9.9, 5.0]], vel=[[0.003, 0.01, 0.0]],
                   diam=[1.0])
    write_data(sheared, os.path.join(wd, "free_shear.data"))
    gd, nsteps = 0.02, 4000
    with open(os.path.join(wd, "wet_shear.lmp"), "w") as fh:
        fh.write(f"""units lj
atom_style sphere
boundary p p p
comm_modify vel yes
read_data ${{data}}
${{ortho}}
pair_style wet/capillary 1.0 1.0 1e-2 0.3490658503988659 1e-4 convention paper
pair_coeff * *
fix br all wet/bridges
neighbor 0.1 bin
neigh_modify every 1 delay 0 check yes
timestep 0.005
fix integ all nve
fix shear all wet/shear {gd}
run {nsteps}
write_data ${{out}}.data
""")
    for np_ in (1, 2):
        pre = [a.mpirun, "-np", str(np_)] if np_ > 1 else []
        r = subprocess.run(pre + [a.wetlmp, "-in", "wet_shear.lmp", "-var", "data",
                                  "free_shear.data", "-var", "ortho", "", "-var", "out",
                                  f"free_shear_out{np_}", "-log", f"free_shear{np_}.log",
                                  "-screen", "none"], cwd=wd, capture_output=True, text=True)
        if r.returncode != 0:
            check(False, f"fix wet/shear on a free atom runs (np {np_})", r.stdout + r.stderr)
            continue
        out = open(os.path.join(wd, f"free_shear_out{np_}.data")).read().splitlines()
        xy = float(next(l for l in out if l.endswith("xy xz yz")).split()[0])
        k = out.index("Atoms # sphere")
        y = float(out[k + 2].split()[5])
        v = velocities(os.path.join(wd, f"free_shear_out{np_}.data"))[1]
        t = nsteps * 0.005
        want_u = 0.003 - gd * (9.9 + 0.01 * t)  # lab v constant, y unwrapped
        u = v[0] - gd * y
        xy_want = -2.0 + gd * 10.0 * t
        check(abs(u - want_u) < 1e-12 and abs(xy - xy_want) < 1e-12 and y < 1.0,
              f"fix wet/shear, free atom across y (np {np_}): u_x {u:.12g} (want {want_u:.12g}), "
              f"tilt {xy:.12g} (want {xy_want:.12g}), y {y:.4g} (remapped)")
    r = subprocess.run([a.wetlmp, "-in", "wet_shear.lmp", "-var", "data", "free.data", "-var",
                        "ortho", "change_box all ortho", "-var", "out", "free_ortho_out",
                        "-log", "free_ortho.log", "-screen", "none"], cwd=wd,
                       capture_output=True, text=True)
    log = open(os.path.join(wd, "free_ortho.log")).read() if os.path.exists(
        os.path.join(wd, "free_ortho.log")) else ""
    check(r.returncode != 0 and "needs a triclinic box" in (log + r.stdout + r.stderr),
          "fix wet/shear refuses an orthogonal box", log + r.stdout + r.stderr)
    # evaluate.lmp: lab-frame damping across the y boundary sees the jump gammadot L
    pair = dict(L=10.0, xy=0.0, pos=[[5.0, 0.2, 5.0], [5.5, 9.5, 5.0]],
                vel=[[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]], diam=[1.0, 1.0])
    write_data(pair, os.path.join(wd, "pair.data"))
    gd = 0.01
    r = lmp("evaluate.lmp", ["-var", "data", "pair.data", "-var", "gamma_s", "0", "-var",
                             "gammadot", str(gd), "-var", "out", "pair_eval"], log="pair_eval")
    if r.returncode != 0:
        check(False, "evaluate.lmp runs", r.stdout + r.stderr)
    else:
        rows = {}
        lines = open(os.path.join(wd, "pair_eval.dump")).read().splitlines()
        k = next(k for k, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
        for l in lines[k + 1:]:
            t = l.split()
            rows[int(t[0])] = [float(v) for v in t[1:]]
        rij = [5.0 - 5.5, 0.2 - (9.5 - 10.0), 0.0]
        rr = math.sqrt(sum(c * c for c in rij))
        n12 = [c / rr for c in rij]
        # image of atom 2 below the box moves with v_x = -gammadot L
        vn = (0.0 - (-gd * 10.0)) * n12[0]
        f = (1.0 - rr) - 1.0 * vn
        want = [f * c for c in n12]
        got = rows[1][3:6]
        check(all(abs(g - w) < 1e-12 for g, w in zip(got, want)),
              f"evaluate.lmp: damping across the y boundary uses the jump gammadot L "
              f"(f_1 = {got[0]:.6g}, {got[1]:.6g}; SPEC {want[0]:.6g}, {want[1]:.6g})")
    print(f"{passed} passed, {failed} failed")
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
