"""Write validation/REPORT.md and the PNG plots from the rows the harness recorded.

    python validation/report.py --seconds S --pytest-exit C
Exit status: 1 when any recorded comparison failed or pytest failed, else 0.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import subprocess
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
import wj  # noqa: E402

PLOTS = wj.VALIDATION / "plots"

SECTIONS = [
    ("forces", "1. Forces, stress, counts, bridges: Rust vs LAMMPS",
     "One force evaluation (`wetjam evaluate` vs `validation/lammps/evaluate_full.lmp`), "
     "damping included. Per-particle differences are taken relative to the sum over the "
     "particle's pairs of the terms each pair force is made of, max(|F_s|, k_n D + f0) + "
     "|F_d| (a relaxed packing has net forces ~1e-11, far below its contact forces, so a "
     "difference relative to the net force would measure only cancellation, and so would "
     "one relative to |F_s| = |k_n D - f0| of a contact at D near delta_0); the stress "
     "tensor relative to its largest component. LAMMPS's dump of `wet_phi0.655_sheared` "
     "(written by LAMMPS: its tilted cell, lab velocities, stretched bridges) is imported "
     "back (`wetjam import-lammps`) and compared with the state, and `wetjam evaluate` "
     "measures both."),
    ("forces_oracle", "1b. The same, Rust vs an independent float64 evaluation (Python, all pairs)",
     "`validation/oracle.py`: SPEC §1-2 written again in numpy, O(N²) Lees–Edwards minimum image."),
    ("coverage", "1c. Coverage: every Γs of the paper, the Willett convention, a bidisperse "
     "packing, N = 3000",
     "States made by `wetjam run validation/scene_ci.toml` with overrides "
     "(`validation/conftest.py`, COVERAGE_RUNS): N = 500 at phi = 0.70 for Γs = 3e-4, 1.5e-3, "
     "1.5e-2 and 3e-2 (dt = 2.4e-3 there, as the preflight check asks; 0 and 3e-3 are "
     "sections 1 and 3c), Γs = 3e-3 in the Willett convention, Γs = 3e-3 with diameters 1 "
     "and 1.4 (half each), and Γs = 3e-3 at N = 3000. For each: one force evaluation as in "
     "section 1, and the quasi-static G at the strain step 1e-5 as in section 3c."),
    ("trajectory", "2. Trajectories: velocity Verlet, 10⁴ steps, damping, bridges forming and breaking",
     "`wetjam md --integrator verlet` vs `validation/lammps/md.lmp` (fix nve), dt = 0.005, "
     "from a relaxed state at phi = 0.655 given random velocities (rms 0.02 per component)."),
    ("sheared_trajectory", "2a. Sheared trajectories: steady Lees–Edwards shear, bridges "
     "forming and breaking across the boundary",
     "`wetjam md --integrator verlet --gammadot R --save-every K` vs "
     "`validation/lammps/shear_md.lmp` (fix nve and fix wet/shear, which sets the tilt "
     "xy = xy0 + R L t after each drift, before the step's forces, as the Rust integrator "
     "does; fix deform would set it at the end of the step, and the forces would see the "
     "images one step late), dt = 0.005, from the relaxed wet phi = 0.655 state sheared at "
     "the same rate by Rust first: R = 1e-3 for 4e4 steps (strain 0.2) and R = 1e-2 for 2e4 "
     "steps (strain 1, the tilt from -L/2 to L/2), compared at 20 times each. Positions go "
     "to the image under the tilt of that time; velocities are compared as peculiar ones "
     "(LAMMPS's lab v_x less R y). Each compared time is a restart in both codes (the force "
     "evaluated again with the full-step velocity, as a reload of a saved state and "
     "`run … pre yes`). LAMMPS's dump of the last time is imported into wetjam "
     "(`wetjam import-lammps`, with the starting state as the template and Rust's strain) and "
     "compared with Rust's state, and `wetjam evaluate` measures both."),
    ("compression", "2b. The compression protocol: `wetjam compress` vs `lammps/inputs/compress.lmp`",
     "From the same state, 10 steps of dphi = 1e-3, each an affine rescaling then damped MD "
     "(velocity Verlet, dt = 0.005) until T < 1e-8, tested every 100 steps, in both codes. "
     "The LAMMPS inputs continue each relaxation across the tests of T (`run N pre no`): a "
     "set-up at every test would evaluate the damping with the full-step velocity instead "
     "of the half-step one, and the states would differ by ~1e-8 after the first step."),
    ("shear", "3. Oscillatory shear: G, G'', P, Rust vs LAMMPS",
     "`wetjam shear --integrator verlet` vs `lammps/inputs/oscillate.lmp` (fix wet/shear "
     "wiggle, which sets the tilt and box rate of each step before its forces, fix nve, the "
     "d(gammadot)/dt force: step for step the Rust map), same time step; G and G'' of LAMMPS "
     "from its sigma_xy series by the trapezoid rule of src/measure/observe/modulus.rs over "
     "the last cycle."),
    ("shear_self", "3b. The Python Fourier projection on Rust's own series vs Rust's G, G''",
     "A check that the projection applied to the LAMMPS series is Rust's. The tolerance "
     "is 1e-6, not round-off, for G'': the residual shear stress of a jammed state (~50 "
     "times the oscillating part) meets the round-off of the sample times (~1e-13) in the "
     "cos projection; the LAMMPS series is projected on exact uniform times k dt."),
    ("quasistatic", "3c. Quasi-static G (the default measurement), Rust vs LAMMPS",
     "`wetjam shear --method quasistatic` vs `lammps/inputs/quasistatic.lmp`: FIRE to "
     "max_i |F_i| < 1e-10 (LAMMPS `min_style fire`, `min_modify norm max`), then the "
     "+/- strain steps (`change_box xy delta ... remap`), each relaxed again; G = "
     "(sigma_xy(+) - sigma_xy(-)) / (2 delta); bridges form and break freely. At the paper's "
     "step 1e-5 the two must reach the same minima; at the larger steps a side that crossed "
     "a rearrangement may reach another minimum in each code, which is then said and not "
     "counted, and every relaxed state of both codes must be a minimum. At the step 1e-5 "
     "the agreement is limited by FIRE's residual: a state relaxed to max_i |F_i| < 1e-10 "
     "has its stress to about 1e-11, against G·delta ≈ 1e-6."),
    ("structure", "4. Structure: freud, MDAnalysis, scipy", ""),
    ("force_curve", "5. Two-particle force curve: `wetjam force-curve` vs LAMMPS pairs", ""),
    ("mpi", "6. LAMMPS on 2 MPI ranks against Rust",
     "`mpirun -np 2 wetlmp` against the serial Rust code, with the inputs and tolerances of "
     "sections 1, 2 and 3c: one force evaluation of `wet_phi0.655_sheared` (stretched "
     "bridges across the boundary, bridges ruptured) and of the Γs = 3e-2 state of section "
     "1c; 10⁴ velocity-Verlet steps from the kicked `wet_phi0.655`; the sheared trajectory at "
     "gammadot = 1e-2 of section 2a; the quasi-static G of "
     "`wet_phi0.700` at the strain step 1e-2 (bridges formed and broken). Atoms and their "
     "bridges migrate between the two ranks."),
    ("engine", "7. The LAMMPS engine: `wetjam run --engine lammps --np 2`",
     "A tiny scene (N = 128, Γs = 0 and 3e-3, FIRE relaxation, φ = 0.64 and 0.68) run by both "
     "engines: LAMMPS removes the overlaps of wetjam's random placement of each unit "
     "(`lammps/inputs/prepare.lmp`), compresses it (`lammps/inputs/compress.lmp` through the "
     "scene's φ, on 2 ranks) and measures its quasi-static G (`lammps/inputs/quasistatic.lmp`), "
     "and wetjam imports each state and measures the rest. The two engines follow different "
     "branches (their FIRE minimisers differ in details), so the values of the two runs are "
     "compared in the full mode only (`REPORT-full.md`); the LAMMPS engine's G is compared "
     "with wetjam's quasi-static G of the same saved states."),
]


# The number of rows each table must have (preconditions included). A comparison that
# silently stops being made (a parametrisation dropped, a test skipped) changes a count,
# and the report fails; change a number here only together with the tests.
EXPECTED = {
    "preconditions": 72,
    "forces": 43,
    "forces_oracle": 42,
    "trajectory": 4,
    "sheared_trajectory": 10,
    "compression": 9,
    "shear": 12,
    "shear_self": 4,
    "quasistatic": 44,
    "coverage": 98,
    "mpi": 29,
    "structure": 40,
    "force_curve": 2,
    "engine": 12,
}


def fingerprint() -> str:
    """sha256 (12 hex digits) of the code the report depends on: src/, lammps/, the
    harness and its inputs, Cargo.lock, as in the working tree. A report generated from
    other code has another fingerprint (check_report.py compares them)."""
    import hashlib

    root = wj.ROOT
    files = []
    for pat in ("src/**/*", "lammps/**/*", "validation/*.py", "validation/lammps/**/*",
                "validation/scene_ci.toml", "validation/requirements.txt", "Cargo.lock",
                "Cargo.toml"):
        files += [f for f in root.glob(pat) if f.is_file()]
    h = hashlib.sha256()
    for f in sorted(set(files)):
        h.update(str(f.relative_to(root)).encode() + b"\0" + f.read_bytes() + b"\0")
    return h.hexdigest()[:12]


def result(r) -> str:
    if not r["passed"]:
        return "**FAIL**"
    return f"pass ({r['uncounted']}; not counted)" if r.get("uncounted") else "pass"


def load_rows():
    rows = []
    for p in sorted(wj.RESULTS.glob("*.json")):
        rows.append(json.loads(p.read_text()))
    return rows


def sh(cmd):
    try:
        return subprocess.run(cmd, shell=True, capture_output=True, text=True).stdout.strip()
    except Exception:  # noqa: BLE001
        return ""


def versions():
    import freud
    import MDAnalysis
    import scipy

    lmp = ""
    logs = sorted(wj.WORK.rglob("log.lammps"))
    if logs:
        m = re.search(r"LAMMPS \((.*?)\)", logs[0].read_text())
        lmp = m.group(1) if m else ""
    deb = sh("dpkg-query -W -f='${Version}' liblammps-dev")
    cpu = sh("grep -m1 'model name' /proc/cpuinfo | cut -d: -f2").strip()
    mem = sh("awk '/MemTotal/ {printf \"%.0f GiB\", $2/1048576}' /proc/meminfo")
    return [
        ("LAMMPS", f"{lmp} (Debian liblammps-dev {deb})"),
        ("freud", freud.__version__),
        ("MDAnalysis", MDAnalysis.__version__),
        ("numpy / scipy", f"{np.__version__} / {scipy.__version__}"),
        ("Python", platform.python_version()),
        ("Rust", sh("rustc --version") or "?"),
        ("wetjam", f"{sh(f'{wj.wetjam_bin()} --version') or 'wetjam'} at commit "
                   f"{sh(f'git -C {wj.ROOT} rev-parse --short HEAD')}"),
        ("machine", f"{platform.system()} {platform.release()} {platform.machine()}, {cpu}, "
                    f"{os.cpu_count()} cores, {mem}"),
    ]


def plot_g(info):
    fig, ax = plt.subplots(figsize=(5, 3.6))
    for gs, col in ((0.0, "C0"), (3e-3, "C3")):
        r = sorted((x for x in info if x["gamma_s"] == gs), key=lambda x: x["phi"])
        if not r:
            continue
        phi = [x["phi"] for x in r]
        lab = "dry" if gs == 0 else f"Γs = {gs:g}"
        ax.plot(phi, [x["G_rust"] for x in r], "o-", color=col, label=f"Rust, {lab}")
        ax.plot(phi, [x["G_lammps"] for x in r], "x--", color=col, ms=9,
                label=f"LAMMPS, {lab}")
    if info:
        ax.set_title(f"G(φ), N = 500, γ0 = 1e-5, ω = {info[0]['omega']:g}, "
                     f"{info[0]['n_cyc']} cycles", fontsize=9)
    ax.set_xlabel("φ")
    ax.set_ylabel("G")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(PLOTS / "g_phi.png", dpi=120)
    plt.close(fig)


def plot_force_curve():
    fa, fs = wj.WORK / "force_curve_approach.csv", wj.WORK / "force_curve_separation.csv"
    if not (fa.exists() and fs.exists()):
        return False
    a = np.genfromtxt(fa, delimiter=",", names=True)
    s = np.genfromtxt(fs, delimiter=",", names=True)
    fig, axs = plt.subplots(1, 2, figsize=(9, 3.6))
    for ax, zoom in zip(axs, (False, True)):
        for t, col in ((a, "C0"), (s, "C3")):
            o = np.argsort(t["D"])
            name = "approach" if t is a else "separation"
            ax.plot(t["D"][o], t["F_lammps"][o], "-", color=col, lw=1, label=f"LAMMPS, {name}")
            ok = ~np.isnan(t["F_rust"])
            ax.plot(t["D"][ok], t["F_rust"][ok], ".", color=col, ms=3, label=f"Rust, {name}")
        ax.axhline(0, color="k", lw=0.5)
        ax.set_xlabel("overlap D")
        ax.set_ylabel("static force F_s")
        if zoom:
            ax.set_xlim(-8e-4, 2e-4)
            ax.set_ylim(-0.02, 0.002)
            ax.set_title("bridge tail (zoom)", fontsize=9)
        else:
            ax.set_title("Γs = 3e-3, V_b = 7.5e-11, paper convention", fontsize=9)
            ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(PLOTS / "force_curve.png", dpi=120)
    plt.close(fig)
    return True


def plot_gr():
    files = sorted(wj.WORK.glob("gr_overlay_*.csv"))
    if not files:
        return False
    fig, axs = plt.subplots(1, len(files), figsize=(4.5 * len(files), 3.6), squeeze=False)
    for ax, f in zip(axs[0], files):
        t = np.genfromtxt(f, delimiter=",", names=True)
        ax.plot(t["r"], t["g_rust"], "-", color="k", lw=1.5, label="Rust")
        ax.plot(t["r"], t["g_freud"], "--", color="C1", lw=1, label="freud")
        ax.plot(t["r"], t["g_mdanalysis_lammps"] , ":", color="C2", lw=2,
                label="MDAnalysis on the LAMMPS dump × (N−1)/N")
        ax.set_xlabel("r")
        ax.set_ylabel("g(r)")
        ax.set_title(f.stem.replace("gr_overlay_", ""), fontsize=9)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(PLOTS / "gr.png", dpi=120)
    plt.close(fig)
    return True


def esc(x) -> str:
    return str(x).replace("|", "\\|")


def table(rows):
    out = ["| comparison | tolerance | reached | result |", "| --- | --- | --- | --- |"]
    for r in rows:
        out.append(f"| {esc(r['name'])} | {esc(r['tolerance'])} | {esc(r['reached'])} | "
                   f"{result(r)} |")
    return out


def shear_prose(rows, info) -> list[str]:
    """The outcome of section 3, from its numbers."""
    def worst(q):
        v = [(r["value"], r["state"]) for r in rows if r.get("quantity") == q]
        return max(v) if v else (float("nan"), "-")
    (g, gs), (gl, gls), (pp, ps) = worst("G"), worst("G''"), worst("P")
    ser = max((r["series_rel"], r["state"]) for r in info) if info else (float("nan"), "-")
    n_bad = sum(not r["passed"] for r in rows)
    out = (f"G agrees to {g:.1e} relative at worst ({gs}), G'' to {gl:.1e} ({gls}) and P "
           f"to {pp:.1e} ({ps}); the σxy series of the last cycle to {ser[0]:.1e} of "
           f"γ0·|G*| ({ser[1]}). ")
    out += ("Every row is within its tolerance." if n_bad == 0 else
            f"**{n_bad} row(s) miss their tolerance**.")
    return [out]


def quasistatic_prose(rows, info) -> list[str]:
    """The outcome of section 3c, from its numbers, and a table of the cases."""
    g = [r for r in rows if r.get("quantity") == "G"]
    agree = [r for r in g if not r.get("uncounted")]
    apart = [r for r in g if r.get("uncounted")]
    out = ["| case | G Rust | G LAMMPS | bridges formed / broken (Rust, both sides) | "
           "sides at another minimum |", "| --- | --- | --- | --- | --- |"]
    for r in sorted(info, key=lambda r: (r["state"], r["delta"])):
        out.append(f"| {r['name']} | {r['G_rust']:.9e} | {r['G_lammps']:.9e} | "
                   f"{r['formed']} / {r['broken']} | {', '.join(r['apart']) or '-'} |")
    w = max(agree, key=lambda r: r["value"]) if agree else None
    text = (f"Where both reach the same minima ({len(agree)} of {len(g)} cases), G agrees to "
            f"{w['value']:.1e} relative at worst ({w['name'].split(': ')[0]})" if w else
            "No case reached the same minima in both codes")
    n_bad = sum(not r["passed"] for r in rows)
    text += ("; every row is within its tolerance." if n_bad == 0 else
             f"; **{n_bad} row(s) fail**.")
    for r in apart:
        text += (f" {r['name'].split(': ')[0]}: the side(s) {', '.join(r['apart'])} reached "
                 f"different minima (G {r['rust']:.4g} in Rust, {r['lammps']:.4g} in LAMMPS), "
                 "each a minimum of its code (max_i |F_i| < 1e-10), as a strain step that "
                 "crosses a rearrangement can.")
    return out + ["", text]


def compression_prose(info) -> list[str]:
    out = []
    for r in sorted(info, key=lambda r: r["state"]):
        ps = r["per_step"]
        if r["first_apart"] is None:
            out.append(f"{r['name']}: together to {max(ps):.1e} after every step "
                       f"({r['md_steps']} MD steps).")
        else:
            k = r["first_apart"]
            at = sum(r["rust_steps"][:k])
            out.append(f"{r['name']}: {ps[0]:.1e} after the first step, beyond 1e-8 from step "
                       f"{k} (after {at} MD steps; {max(ps):.1e} at most), the same relaxation "
                       "lengths throughout.")
    return [" ".join(out)] if out else []


def sheared_prose(rows) -> list[str]:
    pos = [r for r in rows if "max |dr|" in r["name"] and r.get("times")]
    if not pos:
        return []
    parted = [r for r in pos if r.get("first_divergence") is not None]
    worst = max(r["value"] for r in pos)
    if not parted:
        return [f"Both codes stay together at every compared time, through strains up to "
                f"{max(r['strain'] for r in pos):g}: positions to {worst:.1e} at worst, "
                "bridge sets identical."]
    return ["**The codes part**: " + "; ".join(
        f"{r['state']} first at step {r['first_divergence']}" for r in parted) +
        " (the first compared time with positions beyond the tolerance)."]


def trajectory_prose(rows) -> list[str]:
    rows = [r for r in rows if not r.get("times")]
    pos = [r for r in rows if "max |dr|" in r["name"]]
    if not pos:
        return []
    parted = [r for r in pos if r.get("first_divergence") is not None]
    worst = max(r["value"] for r in pos)
    if not parted:
        return [f"Both codes stay together over the whole run: positions to {worst:.1e} at "
                "worst, bridge sets identical (the first divergence is searched for, by "
                "bisection, only when they part)."]
    return ["**The codes part**: " + "; ".join(
        f"{r['state'] if 'state' in r else r['name'].split(':')[0]} at step "
        f"{r['first_divergence']}" for r in parted) + " (first step where positions differ "
        "by more than the tolerance or the bridge sets differ, by bisection)."]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=float("nan"))
    ap.add_argument("--pytest-exit", type=int, default=0)
    ap.add_argument("--mode", default="ci")
    a = ap.parse_args()
    PLOTS.mkdir(exist_ok=True)
    rows = load_rows()
    by = {}
    for r in rows:
        by.setdefault(r["group"], []).append(r)
    checks = [r for r in rows if not r["group"].endswith("_info")]
    n_fail = sum(not r["passed"] for r in checks)
    pre = by.get("preconditions", [])
    cmp_rows = [r for r in checks if r["group"] != "preconditions"]
    counted = [r for r in cmp_rows if not r.get("uncounted")]
    n_pass = sum(r["passed"] for r in counted)
    n_unc = len(cmp_rows) - len(counted)
    count_errors = [f"{g}: {len(by.get(g, []))} rows, expected {n}"
                    for g, n in EXPECTED.items() if len(by.get(g, [])) != n]
    count_errors += [f"{g}: {len(v)} rows, not expected" for g, v in by.items()
                     if g not in EXPECTED and not g.endswith("_info")]
    info = by.get("shear_info", [])
    plot_g(info)
    plot_force_curve()
    plot_gr()
    L = ["# wetjam validation report", "",
         "Generated by `scripts/validate.sh` (the harness in `validation/`); do not edit by hand.",
         "", f"**{n_pass} of {len(counted)} comparisons pass**"
         + (f", **{n_fail} rows fail**." if n_fail else ".")
         + f" {n_unc} more rows compare zero with zero or repeat another row and are not "
         f"counted; {sum(r['passed'] for r in pre)} of {len(pre)} preconditions hold. "
         + ("Row counts as expected. " if not count_errors else
            f"**Row counts differ from the harness's: {'; '.join(count_errors)}.** ")
         + f"pytest exit status {a.pytest_exit}. Mode: {a.mode}. "
         f"Run time of the whole command: {a.seconds:.0f} s. "
         f"Code fingerprint: `{fingerprint()}` (`validation/check_report.py`).", "",
         "## Set-up", "",
         "States: `wetjam run validation/scene_ci.toml` — N = 500 monodisperse spheres, "
         "compression from phi = 0.45 with dphi = 5e-3 and FIRE relaxation, saved at phi = "
         "0.655 and 0.70, dry (Γs = 0) and wet (Γs = 3e-3, θ = π/9, V_b = 7.5e-11, paper "
         "convention, ξn = 1). Derived states (written in the state format of "
         "`src/io/state_file.rs`): `wet_phi0.655_sheared` (affine strain γ = 0.02, dilation "
         "1.5 %, γ̇ = 0.01, random velocities) and `dry_phi0.700_sheared` (γ = 0.3, "
         "γ̇ = 0.05, random velocities).", ""]
    fi = by.get("forces_info", [])
    if fi:
        L += ["| state | γ | γ̇ | N_con | pairs across the y boundary | stretched bridges (of "
              "which across) | bridges ruptured by the evaluation | P |",
              "| --- | --- | --- | --- | --- | --- | --- | --- |"]
        for r in sorted(fi, key=lambda r: r["state"]):
            L.append(f"| {r['state']} | {r['gamma']:g} | {r['gammadot']:g} | {r['n_con']} | "
                     f"{r['crossing']} | {r['stretched']} ({r.get('stretched_crossing', 0)}) | "
                     f"{r['ruptured']} | {r['P']:.4e} |")
        L.append("")
    if pre:
        L += ["## Preconditions", "",
              "What the cases must exercise for their rows to test what they claim; a "
              "missing one fails the harness.", "",
              "| precondition | what | required | found | result |",
              "| --- | --- | --- | --- | --- |"]
        for r in sorted(pre, key=lambda r: r["name"]):
            L.append(f"| {esc(r['name'])} | {esc(r['what'])} | {esc(r['tolerance'])} | "
                     f"{esc(r['reached'])} | {result(r)} |")
        L.append("")
    for g, title, text in SECTIONS:
        if g not in by:
            continue
        L += [f"## {title}", ""]
        if text:
            L += [text, ""]
        L += table(sorted(by[g], key=lambda r: r["name"])) + [""]
        if g == "shear" and info:
            L += ["| state | G Rust | G LAMMPS | G'' Rust | G'' LAMMPS | P Rust | P LAMMPS | "
                  "max \\|Δσxy(t)\\| / (γ0 \\|G*\\|), last cycle |", "| --- " * 8 + "|"]
            for r in sorted(info, key=lambda r: r["state"]):
                L.append(f"| {r['state']} | {r['G_rust']:.6e} | {r['G_lammps']:.6e} | "
                         f"{r['Gl_rust']:.6e} | {r['Gl_lammps']:.6e} | {r['P_rust']:.8e} | "
                         f"{r['P_lammps']:.8e} | {r['series_rel']:.2e} |")
            r0 = info[0]
            L += ["", f"ω = {r0['omega']:g}, γ0 = 1e-5, {r0['n_cyc']} cycles, "
                  f"dt = {r0['dt']:.10g} ({r0['spc']} steps per cycle).", ""]
            L += shear_prose(by[g], info) + ["", "![G(phi)](plots/g_phi.png)", ""]
        if g in ("quasistatic", "coverage", "mpi") and by.get(f"{g}_info"):
            L += quasistatic_prose(by[g], by[f"{g}_info"]) + [""]
        if g == "shear_self":
            w = max(by[g], key=lambda r: r["value"])
            L += [f"Largest relative difference: {w['value']:.1e} "
                  f"({w['name'].split(':')[0]}).", ""]
        if g == "compression":
            L += compression_prose(by.get("compression_info", [])) + [""]
        if g in ("trajectory", "mpi"):
            L += trajectory_prose(by[g]) + [""]
        if g in ("sheared_trajectory", "mpi"):
            L += sheared_prose(by[g]) + [""]
        if g == "structure":
            L += ["freud: box centred at the origin, float32 positions; its RDF counts are "
                  "ordered pairs, as Rust's. MDAnalysis reads the dump written by LAMMPS "
                  "(`format=\"LAMMPSDUMP\"`) and keeps float32 coordinates: its "
                  "minimum-image distances are good to a few 1e-6, so a pair that close to a "
                  "bin edge can land in the neighbouring bin; such moves are listed and each "
                  "is checked to be a pair within 1e-5 of an edge (in float64). Bins "
                  "(130 on [0, 2.99)) avoid edges at r = 1 and r = 1 - δ0.", "",
                  "![g(r)](plots/gr.png)", ""]
        if g == "force_curve":
            L += ["`wetjam force-curve` prints D and F with 10 significant digits, so "
                  "LAMMPS is evaluated at the printed D (hence 1e-6). In the bridge tail "
                  "the slope is about 2150 k_n, so the round-off of the atom positions "
                  "(~1e-15) gives ~1e-10 f0.", "", "![force curve](plots/force_curve.png)",
                  ""]
    L += ["## Versions and machine", "", "| | |", "| --- | --- |"]
    L += [f"| {k} | {v} |" for k, v in versions()]
    L += ["", "Reproduce: `bash scripts/validate.sh --ci` (needs root once for the apt "
          "packages of `scripts/setup-lammps.sh` and `scripts/setup-python.sh`).", ""]
    wj.write_text_atomic(wj.VALIDATION / "REPORT.md", "\n".join(L))
    print("validation: report written to validation/REPORT.md, plots to validation/plots/")
    print(f"validation: {n_pass} of {len(counted)} comparisons passed ({n_unc} not counted), "
          f"{n_fail} rows failed")
    for e in count_errors:
        print(f"validation: row count: {e}")
    return 1 if (n_fail or count_errors or a.pytest_exit != 0) else 0


if __name__ == "__main__":
    sys.exit(main())
