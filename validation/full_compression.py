"""The compression protocol in both codes over many seeds (issue item 2(b) of the harness's
full mode): the distributions of P, Z and G at four phi per Gamma_s, and of the dry phi_c,
from `wetjam compress` and `lammps/inputs/compress.lmp` started from the same prepared
states, compared with two-sample tests.

    validation/.venv/bin/python validation/full_compression.py [--n 1000] [--seeds 8]
        [--jobs 2] [--out validation/work/full]

Protocol (SPEC §3.2, the literal relaxation): from a FIRE-prepared state at phi = 0.60 per
(Gamma_s, seed) (`wetjam run validation/scene_ci.toml` with N, seeds and phi = [0.60]), 20
steps of dphi = 5e-3 to phi = 0.70, each an affine rescaling then damped MD (velocity
Verlet, dt = 0.005) until T < 1e-8, tested every 100 steps, in both codes. At phi = 0.62,
0.64, 0.67 and 0.70 the state each code reached is measured by its own quasi-static G
(`wetjam shear --method quasistatic`, `lammps/inputs/quasistatic.lmp`, strain step 1e-5).
The dry phi_c is the lowest phi of the branch from which P > 1e-5 at every later step; a
wet state prepared at 0.60 is already rigid, so the wet phi_c is not measured here (the
literal relaxation below it costs 1e5-2e6 MD steps per compression step).

Writes OUT/rows.csv (one row per seed, Gamma_s, phi and code), OUT/tests.csv and
validation/REPORT-full.md (the tables; computed from the numbers).
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import csv
import math
import sys
import time
from pathlib import Path

import numpy as np
from scipy import stats

sys.path.insert(0, str(Path(__file__).resolve().parent))
import wj  # noqa: E402
from conftest import export  # noqa: E402
from test_forces import law_vars  # noqa: E402
from test_quasistatic import run_lammps_files as qs_lammps_files  # noqa: E402
from test_quasistatic import run_rust as qs_rust  # noqa: E402

PHI0, DPHI, STEPS = 0.60, 5e-3, 20
T_TH, T_CHECK, DT = 1e-8, 100, 0.005
MEASURE = {4: 0.62, 8: 0.64, 14: 0.67, 20: 0.70}  # step -> phi
GAMMAS = (0.0, 3e-3)
P_TH = 1e-5
ALPHA = 0.05
QS_DELTA = 1e-5


def prepare(out: Path, n: int, seeds: list[int]) -> Path:
    run = out / "prepared"
    if (run / "summary.csv").exists():
        return run
    wj.fresh_dir(run)
    sets = [f"system.n={n}", f"system.seeds={seeds}", f"contact.gamma_s={list(GAMMAS)}",
            f"protocol.phi=[{PHI0}]", "observe.gr=false", "observe.voronoi=false",
            "observe.configs=false", "observe.figures=false"]
    args = ["run", wj.VALIDATION / "scene_ci.toml", "--out", run, "--quiet"]
    for s in sets:
        args += ["--set", s]
    wj.wetjam(*args)
    return run


def state_of(run: Path, gs: float, seed: int) -> Path:
    tag = {0.0: "gs0e0", 3e-3: "gs3e-3"}[gs]
    return run / "states" / f"{tag}_seed{seed}" / f"phi{PHI0:.5f}.state"


def unit(state: Path, d: Path, gs: float, seed: int) -> list[dict]:
    """One (Gamma_s, seed): both codes' branches, and G at the measured phi."""
    d.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    rust = wj.csv_rows(wj.wetjam("--threads", "1", "compress", state, "--steps", STEPS,
                                 "--dphi", DPHI, "--t-th", T_TH, "--t-check-every", T_CHECK,
                                 "--dt", DT, "--integrator", "verlet", "--out-prefix",
                                 d / "rust"))
    t_rust = time.time() - t0
    st = wj.read_state(state)
    data, bridges = export(state, d / "export")
    t0 = time.time()
    wj.lammps(wj.ROOT / "lammps" / "inputs" / "compress.lmp", d, data=data, bridges=bridges,
              nsteps=STEPS, dphi=wj.fmt(DPHI), T_th=wj.fmt(T_TH), t_check_every=T_CHECK,
              out="lmp", **law_vars(st))
    t_lmp = time.time() - t0
    tab = np.loadtxt(d / "lmp.csv", comments="#", ndmin=2)
    branch = {"rust": [(float(r["phi"]), float(r["P"]), float(r["Z"])) for r in rust],
              "lammps": [(float(r[0]), float(r[1]), float(r[2])) for r in tab]}
    rows = []
    for code, br in branch.items():
        phi_c = math.nan
        for k in range(len(br)):
            if all(p > P_TH for _, p, _ in br[k:]):
                phi_c = br[k][0]
                break
        rows.append(dict(code=code, gamma_s=gs, seed=seed, phi=math.nan, quantity="phi_c",
                         value=phi_c, seconds=t_rust if code == "rust" else t_lmp))
    for k, phi in MEASURE.items():
        qd = d / f"qs_{k}"
        qd.mkdir(exist_ok=True)
        g_r = qs_rust(d / f"rust_{k}.state", qd, QS_DELTA)["G"]
        # the LAMMPS state of step k, as a wetjam state for the exporter: the data and
        # bridges files of compress.lmp go straight to quasistatic.lmp
        g_l = qs_lammps_files(d / f"lmp_{k}.data", d / f"lmp_{k}.bridges", qd, st, QS_DELTA)["G"]
        for code, br, g in (("rust", branch["rust"], g_r), ("lammps", branch["lammps"], g_l)):
            _, p, z = br[k - 1]
            for q, v in (("P", p), ("Z", z), ("G", g)):
                rows.append(dict(code=code, gamma_s=gs, seed=seed, phi=phi, quantity=q,
                                 value=v, seconds=""))
    return rows


def holm(p: list[float]) -> list[float]:
    o = np.argsort(p)
    m = len(p)
    adj = [0.0] * m
    run = 0.0
    for r, i in enumerate(o):
        run = max(run, min(1.0, (m - r) * p[i]))
        adj[i] = run
    return adj


def compare(rows: list[dict]) -> list[dict]:
    keys = sorted({(r["gamma_s"], r["phi"], r["quantity"]) for r in rows},
                  key=lambda k: (k[0], -1 if math.isnan(k[1]) else k[1], k[2]))
    out = []
    for gs, phi, q in keys:
        if q == "phi_c" and gs > 0:
            continue
        sel = [r for r in rows if r["gamma_s"] == gs and r["quantity"] == q and
               (r["phi"] == phi or (math.isnan(phi) and math.isnan(r["phi"])))]
        by = {c: {r["seed"]: r["value"] for r in sel if r["code"] == c} for c in ("rust", "lammps")}
        seeds = sorted(set(by["rust"]) & set(by["lammps"]))
        a = np.array([by["rust"][s] for s in seeds])
        b = np.array([by["lammps"][s] for s in seeds])
        ok = np.isfinite(a) & np.isfinite(b)
        a, b = a[ok], b[ok]
        ks = stats.ks_2samp(a, b).pvalue if len(a) > 1 else math.nan
        mw = stats.mannwhitneyu(a, b).pvalue if len(a) > 1 else math.nan
        spread = float(np.std(np.concatenate([a, b]), ddof=1)) if len(a) > 1 else math.nan
        out.append(dict(gamma_s=gs, phi=phi, quantity=q, n=len(a),
                        mean_rust=float(np.mean(a)), se_rust=float(np.std(a, ddof=1) / math.sqrt(len(a))),
                        mean_lammps=float(np.mean(b)), se_lammps=float(np.std(b, ddof=1) / math.sqrt(len(b))),
                        seed_max_rel=float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300)),
                        seed_max_abs=float(np.max(np.abs(a - b))),
                        spread=spread, p_ks=ks, p_mw=mw))
    for name in ("p_ks", "p_mw"):
        adj = holm([r[name] for r in out])
        for r, x in zip(out, adj):
            r[name + "_holm"] = x
    for r in out:
        r["verdict"] = "differ" if min(r["p_ks_holm"], r["p_mw_holm"]) < ALPHA else "same"
    return out


def write_csv(path: Path, rows: list[dict]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    with open(tmp, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    tmp.replace(path)


def report(tests: list[dict], rows: list[dict], n: int, seeds: list[int], wall: float) -> str:
    n_diff = sum(t["verdict"] == "differ" for t in tests)
    t_r = np.median([r["seconds"] for r in rows if r["quantity"] == "phi_c" and r["code"] == "rust"])
    t_l = np.median([r["seconds"] for r in rows if r["quantity"] == "phi_c" and r["code"] == "lammps"])
    L = ["# wetjam validation, full mode: the compression protocol over seeds", "",
         "Generated by `validation/full_compression.py` (`scripts/validate.sh --full`); do not "
         "edit by hand.", "",
         f"**{len(tests) - n_diff} of {len(tests)} distributions are the same in both codes, "
         f"{n_diff} differ** (two-sample Kolmogorov–Smirnov and Mann–Whitney tests, Holm's "
         f"correction over the {len(tests)} rows, a row differs when either corrected p < "
         f"{ALPHA}).", "",
         "## Set-up", "",
         f"N = {n}, seeds {seeds[0]}–{seeds[-1]} ({len(seeds)}), Γs = 0 and 3e-3 (paper "
         "convention). Each (Γs, seed) starts from the FIRE-prepared state at φ = 0.60 of "
         "`wetjam run validation/scene_ci.toml` with these N, seeds and φ; then, in each code "
         f"from that same state, {STEPS} steps of dφ = {DPHI:g} to φ = 0.70, each an affine "
         f"rescaling then damped MD (velocity Verlet, dt = {DT:g}) until T < {T_TH:g}, tested "
         f"every {T_CHECK} steps: `wetjam compress` and `lammps/inputs/compress.lmp`. At φ = "
         f"{', '.join(f'{p:g}' for p in MEASURE.values())} each code's state is measured by its "
         f"own quasi-static G (strain step {QS_DELTA:g}; `wetjam shear --method quasistatic`, "
         "`lammps/inputs/quasistatic.lmp`). The dry φc is the lowest φ of the branch from which "
         f"P > {P_TH:g} at every later step; the wet states are rigid at 0.60 already, and the "
         "literal relaxation below their φc (1e5–2e6 MD steps a compression step) is out of "
         "this mode's budget.", "",
         f"Cost: the compression of one unit took {t_r:.0f} s in Rust and {t_l:.0f} s in "
         f"LAMMPS (medians, one core each); the whole mode {wall / 60:.0f} min of wall time.",
         "",
         "## Distributions", "",
         "| Γs | φ | quantity | Rust mean ± s.e. | LAMMPS mean ± s.e. | seed-to-seed spread | "
         "largest per-seed difference (relative) | p KS (Holm) | p MW (Holm) | verdict |",
         "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for t in tests:
        phi = "—" if math.isnan(t["phi"]) else f"{t['phi']:g}"
        L.append(f"| {t['gamma_s']:g} | {phi} | {t['quantity']} | {t['mean_rust']:.5g} ± "
                 f"{t['se_rust']:.2g} | {t['mean_lammps']:.5g} ± {t['se_lammps']:.2g} | "
                 f"{t['spread']:.3g} | {t['seed_max_rel']:.2e} | {t['p_ks_holm']:.3g} | "
                 f"{t['p_mw_holm']:.3g} | {t['verdict']} |")
    for gs in sorted({t["gamma_s"] for t in tests}):
        ts = [t for t in tests if t["gamma_s"] == gs and t["spread"] > 0]
        w = max(ts, key=lambda t: t["seed_max_abs"] / t["spread"])
        r = w["seed_max_abs"] / w["spread"]
        phi = "φc" if math.isnan(w["phi"]) else f"{w['quantity']} at φ = {w['phi']:g}"
        if r < 0.01:
            L += ["", f"Γs = {gs:g}: the two codes followed the same branch seed by seed: the "
                  f"largest per-seed difference is {r:.1e} of the seed-to-seed spread ({phi}), "
                  "and the tests compare each sample with itself."]
        else:
            L += ["", f"Γs = {gs:g}: the branches of the two codes parted (per-seed differences "
                  f"up to {r:.2g} times the seed-to-seed spread, {phi}: the unjammed steps are "
                  "chaotic, and the round-off of the two codes grows there), so the tests "
                  "compare two samples of the same protocol."]
    L += ["",
          "Reproduce: `scripts/validate.sh --full` (or the command at the top of "
          "`validation/full_compression.py`).", ""]
    return "\n".join(L)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--seeds", type=int, default=8)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", type=Path, default=wj.WORK / "full")
    ap.add_argument("--report-only", action="store_true",
                    help="write REPORT-full.md again from OUT/rows.csv, without running")
    a = ap.parse_args()
    if a.report_only:
        with open(a.out / "rows.csv") as fh:
            rows = [dict(r, gamma_s=float(r["gamma_s"]), seed=int(r["seed"]),
                         phi=float(r["phi"]), value=float(r["value"]),
                         seconds=float(r["seconds"]) if r["seconds"] else "")
                    for r in csv.DictReader(fh)]
        tests = compare(rows)
        write_csv(a.out / "tests.csv", tests)
        wall = float((a.out / "wall_seconds").read_text())
        wj.write_text_atomic(wj.VALIDATION / "REPORT-full.md",
                             report(tests, rows, a.n, sorted({r["seed"] for r in rows}), wall))
        return 0
    if a.n < 100 or a.seeds < 2 or a.jobs < 1:
        print("full_compression: --n >= 100, --seeds >= 2 and --jobs >= 1", file=sys.stderr)
        return 2
    start = time.time()
    seeds = list(range(1, a.seeds + 1))
    run = prepare(a.out, a.n, seeds)
    print(f"full_compression: prepared states in {run} ({time.time() - start:.0f} s)", flush=True)
    units = [(gs, s) for s in seeds for gs in GAMMAS]
    rows = []
    with cf.ThreadPoolExecutor(a.jobs) as ex:
        fut = {ex.submit(unit, state_of(run, gs, s), a.out / f"gs{gs:g}_seed{s}", gs, s): (gs, s)
               for gs, s in units}
        for k, f in enumerate(cf.as_completed(fut), 1):
            rows += f.result()
            gs, s = fut[f]
            el = time.time() - start
            print(f"full_compression: {k} of {len(units)} units (Γs {gs:g}, seed {s}); "
                  f"{el / 60:.1f} min", flush=True)
    rows.sort(key=lambda r: (r["gamma_s"], r["seed"], r["code"], r["quantity"], r["phi"]))
    write_csv(a.out / "rows.csv", rows)
    tests = compare(rows)
    write_csv(a.out / "tests.csv", tests)
    wall = time.time() - start
    (a.out / "wall_seconds").write_text(f"{wall:.0f}\n")
    wj.write_text_atomic(wj.VALIDATION / "REPORT-full.md", report(tests, rows, a.n, seeds, wall))
    print(f"full_compression: validation/REPORT-full.md written "
          f"({sum(t['verdict'] == 'differ' for t in tests)} of {len(tests)} rows differ)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
