"""The compression protocol in both codes over many seeds (issue item 2(b) of the harness's
full mode): the distributions of phi_c, P, Z and G at four phi per Gamma_s, from
`wetjam compress` and `lammps/inputs/compress.lmp` started from the same prepared states,
compared with two-sample tests.

    validation/.venv/bin/python validation/full_compression.py [--n 1000] [--seeds 8]
        [--jobs 2] [--protocols md,fire] [--out validation/work-full] [--report-only]

Two protocols (SPEC §3.2), each from a FIRE-prepared state per (Gamma_s, seed) (`wetjam
run validation/scene_ci.toml` with N, seeds and phi = [phi0]), run in both codes with the
same steps of dphi = 5e-3, each an affine rescaling then a relaxation:

* `md`, the paper's relaxation: from phi0 = 0.60, 20 steps to 0.70, damped MD (velocity
  Verlet, dt = 0.005) until T < 1e-8, tested every 100 steps. A wet state prepared at 0.60
  is already rigid, so only the dry phi_c is measured (the literal relaxation below the wet
  phi_c costs 1e5-2e6 MD steps per compression step).
* `fire`, the relaxation of the reproduction scene (`protocol.relaxation = "fire"`, what
  `scripts/reproduce-paper.sh` runs): from phi0 = 0.54 (below every FIRE phi_c), 32 steps
  to 0.70, FIRE to max_i |F_i| < 1e-9 with the base step 0.02; phi_c of both Gamma_s.

At four phi per Gamma_s the state each code reached is measured by its own quasi-static G
(`wetjam shear --method quasistatic`, `lammps/inputs/quasistatic.lmp`, strain step 1e-5).
phi_c is the lowest phi of the branch from which P > 1e-5 at every later step. A jammed
state whose G comes out negative is measured again by both codes at the step 1e-5 and 1e-6
(a rearrangement inside the strain step, or a difference of the codes?).

Writes OUT/rows.csv (one row per protocol, seed, Gamma_s, phi and code; the rows of a
protocol not run are kept), OUT/tests.csv and validation/REPORT-full.md (computed from the
numbers).
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import csv
import json
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import stats

sys.path.insert(0, str(Path(__file__).resolve().parent))
import wj  # noqa: E402
from conftest import export  # noqa: E402
from test_forces import law_vars  # noqa: E402
from test_quasistatic import run_lammps_files as qs_lammps_files  # noqa: E402
from test_quasistatic import F_TOL as QS_F_TOL  # noqa: E402
from test_quasistatic import run_rust as qs_rust  # noqa: E402

DPHI = 5e-3
T_TH, T_CHECK, DT = 1e-8, 100, 0.005
F_TOL, FIRE_DT = 1e-9, 0.02  # scenes/paper-reproduction.toml
GAMMAS = (0.0, 3e-3)
P_TH = 1e-5
ALPHA = 0.05
QS_DELTA = 1e-5


@dataclass(frozen=True)
class Protocol:
    name: str
    phi0: float
    steps: int
    relaxation: str
    measure: dict  # gamma_s -> {step: phi}
    phi_c_gammas: tuple


def _at(phi0: float, phis: tuple) -> dict:
    return {round((p - phi0) / DPHI): p for p in phis}


PROTOCOLS = {
    "md": Protocol("md", 0.60, 20, "md",
                   {gs: _at(0.60, (0.62, 0.64, 0.67, 0.70)) for gs in GAMMAS}, (0.0,)),
    "fire": Protocol("fire", 0.54, 32, "fire",
                     {0.0: _at(0.54, (0.65, 0.66, 0.68, 0.70)),
                      3e-3: _at(0.54, (0.58, 0.62, 0.66, 0.70))}, GAMMAS),
}


def prepare(out: Path, n: int, seeds: list[int], phi0: float) -> Path:
    run = out / "prepared"
    if (run / "summary.csv").exists():
        return run
    wj.fresh_dir(run)
    sets = [f"system.n={n}", f"system.seeds={seeds}", f"contact.gamma_s={list(GAMMAS)}",
            f"protocol.phi=[{phi0}]", "observe.gr=false", "observe.voronoi=false",
            "observe.configs=false", "observe.figures=false"]
    args = ["run", wj.VALIDATION / "scene_ci.toml", "--out", run, "--quiet"]
    for s in sets:
        args += ["--set", s]
    wj.wetjam(*args)
    return run


def state_of(run: Path, gs: float, seed: int, phi0: float) -> Path:
    tag = {0.0: "gs0e0", 3e-3: "gs3e-3"}[gs]
    return run / "states" / f"{tag}_seed{seed}" / f"phi{phi0:.5f}.state"


def phi_c_of(branch: list[tuple]) -> float:
    """The lowest phi from which P > P_TH at every later step (NaN if none)."""
    for k in range(len(branch)):
        if all(p > P_TH for _, p, _ in branch[k:]):
            return branch[k][0]
    return math.nan


def unit(pr: Protocol, state: Path, d: Path, gs: float, seed: int) -> list[dict]:
    """One (protocol, Gamma_s, seed): both codes' branches, and G at the measured phi."""
    d.mkdir(parents=True, exist_ok=True)
    relax_rust = ["--relaxation", pr.relaxation]
    relax_lmp = dict(relaxation=pr.relaxation)
    if pr.relaxation == "fire":
        relax_rust += ["--f-tol", F_TOL, "--fire-dt", FIRE_DT]
        relax_lmp.update(f_tol=wj.fmt(F_TOL), fire_dt=wj.fmt(FIRE_DT))
    t0 = time.time()
    rust = wj.csv_rows(wj.wetjam("--threads", "1", "compress", state, "--steps", pr.steps,
                                 "--dphi", DPHI, "--t-th", T_TH, "--t-check-every", T_CHECK,
                                 "--dt", DT, "--integrator", "verlet", *relax_rust,
                                 "--out-prefix", d / "rust"))
    t_rust = time.time() - t0
    st = wj.read_state(state)
    data, bridges = export(state, d / "export")
    t0 = time.time()
    wj.lammps(wj.ROOT / "lammps" / "inputs" / "compress.lmp", d, data=data, bridges=bridges,
              nsteps=pr.steps, dphi=wj.fmt(DPHI), T_th=wj.fmt(T_TH), t_check_every=T_CHECK,
              out="lmp", **relax_lmp, **law_vars(st))
    t_lmp = time.time() - t0
    tab = np.loadtxt(d / "lmp.csv", comments="#", ndmin=2)
    branch = {"rust": [(float(r["phi"]), float(r["P"]), float(r["Z"])) for r in rust],
              "lammps": [(float(r[0]), float(r[1]), float(r[2])) for r in tab]}
    base = dict(protocol=pr.name, gamma_s=gs, seed=seed)
    rows = []
    for code, br in branch.items():
        if len(br) != pr.steps:
            raise RuntimeError(f"{d}: {code} made {len(br)} of {pr.steps} compression steps")
        rows.append(dict(base, code=code, phi=math.nan, quantity="phi_c", value=phi_c_of(br),
                         seconds=t_rust if code == "rust" else t_lmp))
    for k, phi in pr.measure[gs].items():
        qd = d / f"qs_{k}"
        qd.mkdir(exist_ok=True)
        g_r = qs_rust(d / f"rust_{k}.state", qd, QS_DELTA)["G"]
        # the LAMMPS state of step k, as a wetjam state for the exporter: the data and
        # bridges files of compress.lmp go straight to quasistatic.lmp
        g_l = qs_lammps_files(d / f"lmp_{k}.data", d / f"lmp_{k}.bridges", qd, st, QS_DELTA)["G"]
        for code, g in (("rust", g_r), ("lammps", g_l)):
            _, p, z = branch[code][k - 1]
            for q, v in (("P", p), ("Z", z), ("G", g)):
                rows.append(dict(base, code=code, phi=phi, quantity=q, value=v, seconds=""))
    return rows


def rearranging(rows: list[dict], out: Path) -> list[dict]:
    """Every jammed state (P > P_TH) whose quasi-static G came out negative: a strain step
    that crossed a rearrangement, or a difference of the codes? The state is measured again
    by both codes, at the step QS_DELTA and at QS_DELTA / 10."""
    found = []
    for r in rows:
        if r["quantity"] != "G" or not r["value"] < 0:
            continue
        p = next(x["value"] for x in rows if x["quantity"] == "P" and x["code"] == r["code"]
                 and x["protocol"] == r["protocol"] and x["gamma_s"] == r["gamma_s"]
                 and x["seed"] == r["seed"] and x["phi"] == r["phi"])
        if not p > P_TH:
            continue
        pr = PROTOCOLS[r["protocol"]]
        k = next(k for k, phi in pr.measure[r["gamma_s"]].items() if round(phi, 6) == round(r["phi"], 6))
        d = out / r["protocol"] / f"gs{r['gamma_s']:g}_seed{r['seed']}"
        st = wj.read_state(state_of(d.parent / "prepared", r["gamma_s"], r["seed"], pr.phi0))
        entry = dict(protocol=r["protocol"], gamma_s=r["gamma_s"], seed=r["seed"], phi=r["phi"],
                     state_of=r["code"])
        for delta in (QS_DELTA, QS_DELTA / 10):
            qd = wj.fresh_dir(d / f"recheck_{r['code']}_{k}_{delta:g}")
            if r["code"] == "rust":
                state = d / f"rust_{k}.state"
                q_r = qs_rust(state, qd, delta)
                data, bridges = export(state, qd / "export")
                q_l = qs_lammps_files(data, bridges, qd, st, delta)
            else:
                q_l = qs_lammps_files(d / f"lmp_{k}.data", d / f"lmp_{k}.bridges", qd, st,
                                      delta)
                # the LAMMPS state as a wetjam state, its law and masses the prepared one's
                state = qd / "imported.state"
                wj.wetjam("import-lammps", d / f"lmp_{k}.data", "--bridges",
                          d / f"lmp_{k}.bridges", "--like",
                          state_of(d.parent / "prepared", r["gamma_s"], r["seed"], pr.phi0),
                          "--out", state)
                q_r = qs_rust(state, qd, delta)
            tag = "" if delta == QS_DELTA else "_small"
            entry[f"G_rust{tag}"], entry[f"G_lammps{tag}"] = q_r["G"], q_l["G"]
        # the reference minimum each code relaxed the state to (the same for both steps)
        entry.update(ncon_rust=q_r["n_con"], ncon_lammps=q_l["n_con"],
                     sigma0_rust=q_r["sigma"]["ref"], sigma0_lammps=q_l["sigma"]["ref"],
                     fmax_rust=max(q_r["max_force"].values()),
                     fmax_lammps=max(q_l["max_force"].values()))
        found.append(entry)
    return found


def holm(p: list[float]) -> list[float]:
    o = np.argsort(p)
    m = len(p)
    adj = [0.0] * m
    run = 0.0
    for r, i in enumerate(o):
        run = max(run, min(1.0, (m - r) * p[i]))
        adj[i] = run
    return adj


def key_of(r: dict) -> tuple:
    """(protocol, Gamma_s, phi, quantity), with phi None for phi_c and rounded otherwise:
    NaN is not equal to itself and a phi read back from a file is not always the same float,
    so neither may key a comparison."""
    phi = None if math.isnan(r["phi"]) else round(r["phi"], 6)
    return (r.get("protocol", "md"), round(r["gamma_s"], 9), phi, r["quantity"])


def compare(rows: list[dict]) -> list[dict]:
    groups: dict[tuple, dict] = {}
    for r in rows:
        key = key_of(r)
        v = r["value"]
        if r["quantity"] == "phi_c":
            pr = PROTOCOLS.get(key[0])
            if pr is not None and key[1] not in pr.phi_c_gammas:
                continue  # rigid from the first step: not a phi_c of this protocol
            # a phi of the grid: the two codes print it differently (0.6049999999999998
            # against 0.605), which a rank test would call a difference
            v = round(v, 6)
        groups.setdefault(key, {"rust": {}, "lammps": {}})[r["code"]][r["seed"]] = v
    order = sorted(groups, key=lambda k: (k[0], k[1], -1.0 if k[2] is None else k[2], k[3]))
    out = []
    for key in order:
        protocol, gs, phi, q = key
        by = groups[key]
        seeds = sorted(set(by["rust"]) & set(by["lammps"]))
        a = np.array([by["rust"][s] for s in seeds])
        b = np.array([by["lammps"][s] for s in seeds])
        ok = np.isfinite(a) & np.isfinite(b)
        a, b = a[ok], b[ok]
        if len(a) < 2:
            continue
        ks = stats.ks_2samp(a, b).pvalue
        mw = stats.mannwhitneyu(a, b).pvalue
        spread = float(np.std(np.concatenate([a, b]), ddof=1))
        out.append(dict(protocol=protocol, gamma_s=gs, phi=math.nan if phi is None else phi,
                        quantity=q, n=len(a), n_missing=len(seeds) - len(a),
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


def read_rows(path: Path) -> list[dict]:
    with open(path) as fh:
        return [dict(r, protocol=r.get("protocol") or "md", gamma_s=float(r["gamma_s"]),
                     seed=int(r["seed"]), phi=float(r["phi"]), value=float(r["value"]),
                     seconds=float(r["seconds"]) if r["seconds"] else "")
                for r in csv.DictReader(fh)]


def _phis(pr: Protocol, gs: float) -> str:
    return ", ".join(f"{p:g}" for p in pr.measure[gs].values())


def setup_text(pr: Protocol) -> str:
    start = (f"from the FIRE-prepared state at φ = {pr.phi0:.2f} of `wetjam run "
             "validation/scene_ci.toml` with these N, seeds and φ")
    steps = f"{pr.steps} steps of dφ = {DPHI:g} to φ = {pr.phi0 + pr.steps * DPHI:.2f}"
    at = "; ".join(f"Γs = {gs:g}: φ = {_phis(pr, gs)}" for gs in GAMMAS)
    if pr.relaxation == "md":
        return (f"**`md`, the paper's relaxation.** Each (Γs, seed) starts {start}; then, in "
                f"each code from that same state, {steps}, each an affine rescaling then damped "
                f"MD (velocity Verlet, dt = {DT:g}) until T < {T_TH:g}, tested every {T_CHECK} "
                f"steps. Measured at {at}. Only the dry φc is measured: the wet states are "
                "rigid at 0.60 already, and the literal relaxation below their φc (1e5–2e6 MD "
                "steps a compression step) is out of this mode's budget.")
    return (f"**`fire`, the relaxation of the reproduction scene** (`protocol.relaxation = "
            f"\"fire\"`, what `scripts/reproduce-paper.sh` runs). Each (Γs, seed) starts "
            f"{start}, below the φc of both Γs; then, in each code, {steps}, each an affine "
            f"rescaling then FIRE 2.0 to max_i |F_i| < {F_TOL:g} with the base step "
            f"{FIRE_DT:g} (`wetjam compress --relaxation fire`, `compress.lmp` with "
            f"`relaxation fire`: `min_style fire`, `min_modify norm max`). Measured at {at}; "
            "the φc of both Γs. The two FIRE 2.0 minimisers differ in details: LAMMPS's "
            "evaluates the forces again after a half step back, takes |v| of the mixing "
            "before the velocity update, caps a move at `dmax` = 0.1 and keeps the bridges "
            "formed in a configuration it abandons; wetjam's (`src/engine/fire.rs`) commits "
            "bridges only in configurations it keeps. Their minima are the same only where "
            "the basin is (a jammed state strained by 1e-5, section 3c of REPORT.md); along a "
            "compression they are two samples of the same protocol.")


def report(tests: list[dict], rows: list[dict], n: int, seeds: list[int],
           wall: dict[str, float], recheck: list[dict] | None = None) -> str:
    n_diff = sum(t["verdict"] == "differ" for t in tests)
    protocols = [p for p in PROTOCOLS.values() if any(r["protocol"] == p.name for r in rows)]
    L = ["# wetjam validation, full mode: the compression protocol over seeds", "",
         "Generated by `validation/full_compression.py` (`scripts/validate.sh --full`); do not "
         "edit by hand.", "",
         f"**{len(tests) - n_diff} of {len(tests)} distributions are the same in both codes, "
         f"{n_diff} differ** (two-sample Kolmogorov–Smirnov and Mann–Whitney tests, Holm's "
         f"correction over the {len(tests)} rows, a row differs when either corrected p < "
         f"{ALPHA}).", "",
         "## Set-up", "",
         f"N = {n}, seeds {seeds[0]}–{seeds[-1]} ({len(seeds)}), Γs = 0 and 3e-3 (paper "
         "convention), `wetjam compress` against `lammps/inputs/compress.lmp` from the same "
         "states. At each measured φ the state each code reached is measured by its own "
         f"quasi-static G (strain step {QS_DELTA:g}; `wetjam shear --method quasistatic`, "
         "`lammps/inputs/quasistatic.lmp`). φc is the lowest φ of the branch from which "
         f"P > {P_TH:g} at every later step.", ""]
    for pr in protocols:
        sel = [r for r in rows if r["protocol"] == pr.name and r["quantity"] == "phi_c"]
        t_r = np.median([r["seconds"] for r in sel if r["code"] == "rust"])
        t_l = np.median([r["seconds"] for r in sel if r["code"] == "lammps"])
        L += [setup_text(pr), "",
              f"Cost: the compression of one unit took {t_r:.0f} s in Rust and {t_l:.0f} s in "
              f"LAMMPS (medians, one core each); this protocol's units "
              f"{wall.get(pr.name, math.nan) / 60:.0f} min of wall time on the cores given.", ""]
    L += ["## Distributions", "",
          "| protocol | Γs | φ | quantity | Rust mean ± s.e. | LAMMPS mean ± s.e. | "
          "seed-to-seed spread | largest per-seed difference (relative) | p KS (Holm) | "
          "p MW (Holm) | verdict |",
          "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for t in tests:
        phi = "—" if math.isnan(t["phi"]) else f"{t['phi']:g}"
        L.append(f"| {t['protocol']} | {t['gamma_s']:g} | {phi} | {t['quantity']} | "
                 f"{t['mean_rust']:.5g} ± {t['se_rust']:.2g} | {t['mean_lammps']:.5g} ± "
                 f"{t['se_lammps']:.2g} | {t['spread']:.3g} | {t['seed_max_rel']:.2e} | "
                 f"{t['p_ks_holm']:.3g} | {t['p_mw_holm']:.3g} | {t['verdict']} |")
    L += ["", "## What the numbers say", ""]
    for pr in protocols:
        for gs in GAMMAS:
            ts = [t for t in tests if t["protocol"] == pr.name and t["gamma_s"] == gs
                  and t["spread"] > 0]
            if not ts:
                continue
            w = max(ts, key=lambda t: t["seed_max_abs"] / t["spread"])
            r = w["seed_max_abs"] / w["spread"]
            at = "φc" if math.isnan(w["phi"]) else f"{w['quantity']} at φ = {w['phi']:g}"
            diff = [t for t in ts if t["verdict"] == "differ"]
            verdict = (f"{len(ts) - len(diff)} of {len(ts)} distributions are the same"
                       + ("" if not diff else " (differ: " + ", ".join(
                           ("φc" if math.isnan(t["phi"]) else f"{t['quantity']} at {t['phi']:g}")
                           for t in diff) + ")"))
            if r < 0.01:
                how = (f"the two codes followed the same branch seed by seed: the largest "
                       f"per-seed difference is {r:.1e} of the seed-to-seed spread ({at}), and "
                       "the tests compare each sample with itself")
            else:
                how = (f"the branches of the two codes parted (per-seed differences up to "
                       f"{r:.2g} times the seed-to-seed spread, {at}: the unjammed steps are "
                       "chaotic, and the small differences of the two codes grow there), so "
                       "the tests compare two samples of the same protocol")
            L.append(f"- `{pr.name}`, Γs = {gs:g}: {verdict}; {how}.")
            if gs in pr.phi_c_gammas:
                for code in ("rust", "lammps"):
                    pc = [r["value"] for r in rows if r["protocol"] == pr.name
                          and r["gamma_s"] == gs and r["quantity"] == "phi_c"
                          and r["code"] == code]
                    low = pr.phi0 + DPHI
                    unb = sum(1 for v in pc if not math.isnan(v) and v <= low + 1e-9)
                    none = sum(1 for v in pc if math.isnan(v))
                    name = "Rust" if code == "rust" else "LAMMPS"
                    L.append(f"  - {name}: φc from {min(pc):.3f} to {max(pc):.3f} over "
                             f"{len(pc)} seeds; "
                             + (f"{unb} rigid from the first step (φc an upper bound)"
                                if unb else "every one bracketed (unjammed at the first step)")
                             + (f", {none} never jammed" if none else "") + ".")
    recheck = recheck or []
    L += ["", "## Jammed states with a negative G", ""]
    if not recheck:
        L.append(f"No jammed state (P > {P_TH:g}) has a negative quasi-static G in either code.")
    else:
        L.append(f"{len(recheck)} jammed state(s) (P > {P_TH:g}) have a negative quasi-static "
                 "G. Each is measured again by both codes (a LAMMPS state imported into "
                 f"wetjam by `wetjam import-lammps`), at the step {QS_DELTA:g} and at "
                 f"{QS_DELTA / 10:g}:")
        L += ["", "| protocol | Γs | seed | φ | state of | G Rust | G LAMMPS | "
              f"G Rust (step {QS_DELTA / 10:g}) | G LAMMPS (step {QS_DELTA / 10:g}) | reading |",
              "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
        for e in recheck:
            same = math.isclose(e["G_rust"], e["G_lammps"], rel_tol=1e-4)
            pos = e["G_lammps_small"] > 0 and e["G_rust_small"] > 0
            minima = max(e["fmax_rust"], e["fmax_lammps"]) < QS_F_TOL
            apart = e["ncon_rust"] != e["ncon_lammps"] or not math.isclose(
                e["sigma0_rust"], e["sigma0_lammps"], rel_tol=1e-3, abs_tol=1e-12)
            if same and pos:
                reading = ("the same in both codes, and positive at the smaller step: the "
                           "strain step crossed a rearrangement of this state")
            elif apart and minima:
                reading = (f"the two minimisers relaxed this state to different minima "
                           f"(contacts {e['ncon_rust']} and {e['ncon_lammps']}, sigma_xy "
                           f"{e['sigma0_rust']:.3g} and {e['sigma0_lammps']:.3g}; every "
                           f"relaxed state below max_i |F_i| = {QS_F_TOL:g} in both): a "
                           "marginal state, and G is each minimum's")
            elif not same:
                reading = "**the codes disagree on this state**"
            else:
                reading = "**negative at the smaller step too**"
            L.append(f"| {e['protocol']} | {e['gamma_s']:g} | {e['seed']} | {e['phi']:g} | "
                     f"{e['state_of']} | {e['G_rust']:.6g} | {e['G_lammps']:.6g} | "
                     f"{e['G_rust_small']:.6g} | {e['G_lammps_small']:.6g} | {reading} |")
    L += ["",
          "Reproduce: `scripts/validate.sh --full` (or the command at the top of "
          "`validation/full_compression.py`; `--protocols fire` runs one protocol and keeps "
          "the other's rows).", ""]
    return "\n".join(L)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--seeds", type=int, default=8)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--protocols", default="md,fire",
                    help="comma-separated, of: " + ", ".join(PROTOCOLS))
    ap.add_argument("--out", type=Path, default=wj.WORK / "full")
    ap.add_argument("--report-only", action="store_true",
                    help="write REPORT-full.md again from OUT/rows.csv, without running")
    a = ap.parse_args()
    a.out = a.out.resolve()  # LAMMPS runs in each unit's folder
    wall_path = a.out / "wall_seconds.json"
    if a.report_only:
        rows = read_rows(a.out / "rows.csv")
        tests = compare(rows)
        write_csv(a.out / "tests.csv", tests)
        wall = json.loads(wall_path.read_text())
        if not (a.out / "recheck.json").exists():
            wj.write_text_atomic(a.out / "recheck.json",
                                 json.dumps(rearranging(rows, a.out), indent=1) + "\n")
        recheck = json.loads((a.out / "recheck.json").read_text())
        wj.write_text_atomic(wj.VALIDATION / "REPORT-full.md",
                             report(tests, rows, a.n, sorted({r["seed"] for r in rows}), wall,
                                    recheck))
        return 0
    chosen = [p.strip() for p in a.protocols.split(",") if p.strip()]
    bad = [p for p in chosen if p not in PROTOCOLS]
    if bad or not chosen:
        print(f"full_compression: invalid --protocols {a.protocols!r}: allowed are "
              f"{', '.join(PROTOCOLS)} (comma-separated)", file=sys.stderr)
        return 2
    if a.n < 100 or a.seeds < 2 or a.jobs < 1:
        print("full_compression: --n >= 100, --seeds >= 2 and --jobs >= 1", file=sys.stderr)
        return 2
    seeds = list(range(1, a.seeds + 1))
    kept = [r for r in read_rows(a.out / "rows.csv") if r["protocol"] not in chosen] \
        if (a.out / "rows.csv").exists() else []
    wall = json.loads(wall_path.read_text()) if wall_path.exists() else {}
    rows = []
    for name in chosen:
        pr = PROTOCOLS[name]
        start = time.time()
        pdir = a.out / name
        run = prepare(pdir, a.n, seeds, pr.phi0)
        print(f"full_compression: {name}: prepared states in {run} "
              f"({time.time() - start:.0f} s)", flush=True)
        units = [(gs, s) for s in seeds for gs in GAMMAS]
        with cf.ThreadPoolExecutor(a.jobs) as ex:
            fut = {ex.submit(unit, pr, state_of(run, gs, s, pr.phi0),
                             pdir / f"gs{gs:g}_seed{s}", gs, s): (gs, s) for gs, s in units}
            for k, f in enumerate(cf.as_completed(fut), 1):
                rows += f.result()
                gs, s = fut[f]
                el = time.time() - start
                eta = el / k * (len(units) - k)
                print(f"full_compression: {name}: {k} of {len(units)} units (Γs {gs:g}, seed "
                      f"{s}); {el / 60:.1f} min, about {eta / 60:.0f} min to go", flush=True)
        wall[name] = round(time.time() - start)
    rows = kept + rows
    rows.sort(key=lambda r: (r["protocol"], r["gamma_s"], r["seed"], r["code"], r["quantity"],
                             -1.0 if math.isnan(r["phi"]) else r["phi"]))
    write_csv(a.out / "rows.csv", rows)
    wj.write_text_atomic(wall_path, json.dumps(wall, indent=1) + "\n")
    tests = compare(rows)
    write_csv(a.out / "tests.csv", tests)
    recheck = rearranging(rows, a.out)
    wj.write_text_atomic(a.out / "recheck.json", json.dumps(recheck, indent=1) + "\n")
    wj.write_text_atomic(wj.VALIDATION / "REPORT-full.md",
                         report(tests, rows, a.n, sorted({r["seed"] for r in rows}), wall,
                                recheck))
    print(f"full_compression: validation/REPORT-full.md written "
          f"({sum(t['verdict'] == 'differ' for t in tests)} of {len(tests)} rows differ)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
