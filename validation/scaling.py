"""What a study at N = 1e6 and 1e7 costs on a cluster (issue: beyond one machine), from what
was measured on this machine: validation/SCALING.md.

    validation/.venv/bin/python validation/scaling.py --collect RUN [RUN ...]
        # adds each finished run folder's units to validation/scaling-iterations.csv
    validation/.venv/bin/python validation/scaling.py --collect-lammps-fire validation/work-full
        # LAMMPS's FIRE iterations and seconds of the full mode: validation/scaling-lammps-fire.csv
    validation/.venv/bin/python validation/scaling.py --collect-fire-vs-md MD.log FIRE.log ...
        # LAMMPS's FIRE iteration against its MD step, back to back at N = 1e5
        # (lammps/bench/fire_vs_md.lmp): validation/scaling-lammps-fire-large.csv
    validation/.venv/bin/python validation/scaling.py
        # writes validation/SCALING.md from those files and validation/performance.csv

Measured: the FIRE iterations of one unit's compression (the reproduction scene's protocol,
0.45 to 0.70 in steps of 1e-3) and the seconds of its measurements, at N = 1e3, 3e3, 1e4
(`--collect`); LAMMPS's cost per atom-step on 1 rank, its 2-rank efficiency and its memory
per particle at N = 1e3 .. 1e5 (`scripts/bench`, validation/performance.csv). Extrapolated:
the iterations to N = 1e6, 1e7 by a power law fitted over the measured sizes, and the wall
time on R ranks at an assumed parallel efficiency. Every number of the tables says which.
"""

from __future__ import annotations

import argparse
import csv
import math
import re
import sys
import tomllib
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import wj  # noqa: E402

ITER_CSV = wj.VALIDATION / "scaling-iterations.csv"
FIRE_CSV = wj.VALIDATION / "scaling-lammps-fire.csv"
LARGE_CSV = wj.VALIDATION / "scaling-lammps-fire-large.csv"
PERF_CSV = wj.VALIDATION / "performance.csv"
FIELDS = ["n", "gamma_s", "seed", "compression_steps", "fire_iterations",
          "compression_seconds", "states", "measure_seconds", "source"]
ATOMS_PER_RANK = 5e4  # the decomposition the estimates use (LAMMPS's 1e5 rate holds there)
EFFICIENCIES = (0.9, 0.5)  # assumed parallel efficiencies at R ranks: a band, not a measurement
UNITS = 30  # the paper's study: 6 Gamma_s x 5 seeds


def write_csv(path: Path, rows: list[dict], fields: list[str]) -> None:
    """`rows` as a CSV file, written atomically (a temporary beside it, then renamed)."""
    tmp = path.with_suffix(".tmp")
    with open(tmp, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=fields)
        w.writeheader()
        w.writerows(rows)
    tmp.replace(path)


def collect(runs: list[Path]) -> int:
    rows = {}
    if ITER_CSV.exists():
        with open(ITER_CSV) as fh:
            for r in csv.DictReader(fh):
                rows[(r["n"], r["gamma_s"], r["seed"], r["source"])] = r
    for run in runs:
        scene = tomllib.loads((run / "scene.toml").read_text())
        n = scene["system"]["n"]
        for unit in sorted((run / "units").iterdir()):
            if not (unit / "done").exists() or not (unit / "compression.csv").exists():
                continue
            with open(unit / "compression.csv") as fh:
                br = list(csv.DictReader(fh))
            meas = []
            for p in sorted((unit / "rows").glob("*.csv")):
                with open(p) as fh:
                    meas += [float(r["run_seconds"]) for r in csv.DictReader(fh)]
            gs, seed = unit.name.removeprefix("gs").split("_seed")
            gs = f"{float(gs):g}"
            key = (str(n), gs, seed, run.name)
            rows[key] = dict(n=n, gamma_s=gs, seed=seed, compression_steps=len(br),
                             fire_iterations=sum(int(r["relax_steps"]) for r in br),
                             compression_seconds=round(sum(float(r["seconds"]) for r in br), 1),
                             states=len(meas), measure_seconds=round(sum(meas), 1),
                             source=run.name)
    out = sorted(rows.values(), key=lambda r: (int(r["n"]), float(r["gamma_s"]), int(r["seed"])))
    write_csv(ITER_CSV, out, FIELDS)
    print(f"scaling: {len(out)} units in {ITER_CSV}")
    return 0


def collect_fire(full: Path) -> int:
    """The LAMMPS FIRE compressions of the full mode (OUT/fire/*/lmp.csv and the seconds of
    OUT/rows.csv): LAMMPS's cost per FIRE iteration, against its cost per MD step."""
    with open(full / "rows.csv") as fh:
        rows = [r for r in csv.DictReader(fh) if r["protocol"] == "fire"
                and r["quantity"] == "phi_c" and r["code"] == "lammps"]
    out = []
    for r in rows:
        gs = float(r["gamma_s"])
        tab = np.loadtxt(full / "fire" / f"gs{gs:g}_seed{r['seed']}" / "lmp.csv", comments="#",
                         ndmin=2)
        out.append(dict(n=1000, gamma_s=f"{gs:g}", seed=r["seed"],
                        fire_iterations=int(tab[-1, 7]), seconds=round(float(r["seconds"]), 2)))
    write_csv(FIRE_CSV, out, list(out[0]))
    print(f"scaling: {len(out)} LAMMPS FIRE compressions in {FIRE_CSV}")
    return 0


def collect_fire_vs_md(logs: list[Path]) -> int:
    """LAMMPS's FIRE iterations against its MD steps, back to back on one state
    (`lammps/bench/fire_vs_md.lmp`): the logs in run order, each MD log followed by its FIRE
    log; per pair, the last loop of each (the timed one)."""
    loop = re.compile(r"Loop time of ([\d.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")
    timed = []
    for log in logs:
        text = log.read_text()
        mode = re.search(r"FIRE_VS_MD mode (\w+)", text)
        last = list(loop.finditer(text))[-1].groups()
        timed.append((mode.group(1) if mode else "?", last))
    out = []
    for k in range(0, len(timed) - 1, 2):
        (m1, a), (m2, b) = timed[k], timed[k + 1]
        if (m1, m2) != ("md", "fire"):
            print(f"scaling: expected an md log then a fire log, got {m1}, {m2}")
            return 1
        out.append(dict(n=int(a[3]), ranks=int(a[1]), md_steps=int(a[2]),
                        md_seconds=float(a[0]), fire_iterations=int(b[2]),
                        fire_seconds=float(b[0]), pair=k // 2 + 1))
    write_csv(LARGE_CSV, out, list(out[0]))
    print(f"scaling: {len(out)} back-to-back pairs in {LARGE_CSV}")
    return 0


def med(x):
    return float(np.median(x)) if len(x) else math.nan


def lammps_measured(code: str = "lammps") -> list[dict]:
    with open(PERF_CSV) as fh:
        perf = [r for r in csv.DictReader(fh) if r["code"] == code]
    out = []
    for n in sorted({int(r["n"]) for r in perf}):
        for case in ("dry", "wet"):
            sel = [r for r in perf if int(r["n"]) == n and r["case"] == case]
            r1 = {r["repeat"]: float(r["rate"]) for r in sel if r["threads"] == "1"}
            r2 = {r["repeat"]: float(r["rate"]) for r in sel if r["threads"] == "2"}
            eff = med([r2[k] / (2 * r1[k]) for k in r1 if k in r2])
            rss = med([float(r["peak_rss_kib"]) for r in sel if r["threads"] == "1"])
            out.append(dict(n=n, case=case, rate1=med(list(r1.values())), eff2=eff,
                            rss_mib=rss / 1024))
    base = {m["case"]: m for m in out if m["n"] == min(x["n"] for x in out)}
    for m in out:
        b = base[m["case"]]
        m["bytes_per_particle"] = ((m["rss_mib"] - b["rss_mib"]) * 2**20 / (m["n"] - b["n"])
                                   if m["n"] > b["n"] else math.nan)
    return out


def fit(ns, its):
    """log it = a + b log n by least squares over the units; b and its standard error."""
    x, y = np.log(ns), np.log(its)
    A = np.vstack([np.ones_like(x), x]).T
    coef, res, *_ = np.linalg.lstsq(A, y, rcond=None)
    dof = max(len(x) - 2, 1)
    s2 = float(np.sum((y - A @ coef) ** 2)) / dof
    cov = s2 * np.linalg.inv(A.T @ A)
    return float(coef[0]), float(coef[1]), math.sqrt(cov[1, 1])


def hours(s):
    return f"{s / 3600:.3g} h" if s >= 3600 else f"{s / 60:.3g} min"


def cg_sentence():
    """The conjugate-gradient linear response at the largest N measured
    (validation/error-vs-runtime/linear-cg.csv, examples/cg_bench.rs): its cost per state,
    and how the products per solve of a wet jammed state grow with N."""
    with open(wj.VALIDATION / "error-vs-runtime" / "linear-cg.csv", newline="") as fh:
        cg = [r for r in csv.DictReader(fh)
              if r["solver"] == "cg" and float(r["rtol"]) == 1e-10]
    big = max(int(r["n"]) for r in cg)
    at = [r for r in cg if int(r["n"]) == big]
    secs = [float(r["seconds_median"]) for r in at]
    prods = [int(r["products"]) for r in at]
    wet70 = {int(r["n"]): int(r["products"]) for r in cg
             if "gs3e-3_" in r["state"] and "phi0.70000" in r["state"]}
    n0, n1 = min(wet70), max(wet70)
    b = math.log(wet70[n1] / wet70[n0]) / math.log(n1 / n0)
    return (f"Above 30000 kept particles it is solved by conjugate gradients instead "
            f"(rtol 1e-10): {min(secs):.1f}-{max(secs):.1f} s a state (G and B) at N = {big} "
            f"on one thread, {min(prods)}-{max(prods)} products with the Hessian, a peak of "
            "173 MB for the process (measured, validation/error-vs-runtime/linear-cg.csv and "
            "validation/engine-demo/NOTES.md). The products per solve of the wet state at "
            f"phi = 0.70 grow as N^{b:.2f} ({wet70[n0]} at N = {n0}, {wet70[n1]} at N = {n1}), "
            f"each product O(N): at N = 1e6 a state would take about "
            f"{10 ** b * 10:.0f} times as long as at N = {big} (extrapolated).")


def report() -> str:
    with open(ITER_CSV) as fh:
        units = list(csv.DictReader(fh))
    lmp = lammps_measured()
    big = max(m["n"] for m in lmp)
    with open(FIRE_CSV) as fh:
        fire = list(csv.DictReader(fh))
    fire_rate = med([int(r["fire_iterations"]) * int(r["n"]) / float(r["seconds"]) for r in fire])
    md_rate = med([m["rate1"] for m in lmp if m["n"] == int(fire[0]["n"])])
    per_iter_small = md_rate / fire_rate  # MD steps a FIRE iteration costs at that N
    per_iter, large = per_iter_small, []
    if LARGE_CSV.exists():
        with open(LARGE_CSV) as fh:
            large = list(csv.DictReader(fh))
    for r in large:
        r["per_iter"] = (float(r["fire_seconds"]) / int(r["fire_iterations"])) / (
            float(r["md_seconds"]) / int(r["md_steps"]))
    if large:
        # the extrapolation is to N >= 1e5: it takes the cost measured there
        per_iter = med([r["per_iter"] for r in large])
    # atom-iterations per second of one rank at the largest N: its MD rate over that factor
    rate = {m["case"]: m["rate1"] / per_iter for m in lmp if m["n"] == big}
    bpp = {m["case"]: m["bytes_per_particle"] for m in lmp if m["n"] == big}
    base_mib = {m["case"]: m["rss_mib"] for m in lmp if m["n"] == min(x["n"] for x in lmp)}
    L = ["# What a study beyond one machine costs", "",
         "Generated by `validation/scaling.py` from `validation/scaling-iterations.csv` and "
         "`validation/performance.csv`; do not edit by hand. **Measured** numbers were taken on "
         "this 2-core machine; **extrapolated** ones follow from them by the rule stated beside "
         "them. A study is the paper's: 6 Γs × 5 seeds = 30 units, each compressed from "
         "φ = 0.45 to 0.70 in steps of 1e-3 with FIRE (the reproduction scene) and measured at "
         "38 φ.", "",
         "## Measured: LAMMPS on this machine", "",
         "`scripts/bench` (PERFORMANCE.md): a jammed packing at φ = 0.66, `wetlmp` on 1 and 2 "
         "ranks. The 2-rank efficiency is rate(2) / (2 rate(1)) of runs a few seconds apart "
         "(median over the repeats); the memory is the peak RSS of one rank.", "",
         "| N | case | atom-steps/s, 1 rank | 2-rank efficiency | peak RSS, 1 rank | bytes per particle |",
         "| ---: | --- | ---: | ---: | ---: | ---: |"]
    for m in lmp:
        bp = "—" if math.isnan(m["bytes_per_particle"]) else f"{m['bytes_per_particle']:.0f}"
        L.append(f"| {m['n']} | {m['case']} | {m['rate1']:.3e} | {100 * m['eff2']:.0f} % | "
                 f"{m['rss_mib']:.1f} MiB | {bp} |")
    L += ["", "## Measured: the compression's FIRE iterations per unit", "",
          "One unit of the reproduction scene (`scenes/paper-reproduction.toml`) at each N, "
          "by `wetjam run` (`--collect` takes them from the run folders' `compression.csv`). A "
          "FIRE iteration is one force evaluation plus vector updates. In LAMMPS it costs "
          f"**{per_iter_small:.2f} MD steps** at N = {fire[0]['n']} (measured: {len(fire)} FIRE "
          f"compressions of the full mode, {fire_rate:.3g} atom-iterations/s against "
          f"{md_rate:.3g} atom-steps/s of MD on 1 rank, `validation/scaling-lammps-fire.csv`)"
          + ("" if not large else
             f"; at N = {int(large[0]['n']):.0e} on {large[0]['ranks']} ranks, measured back "
             f"to back on one state (`lammps/bench/fire_vs_md.lmp`, {len(large)} pairs of "
             f"{large[0]['md_steps']} MD steps and as many FIRE iterations, "
             f"`validation/scaling-lammps-fire-large.csv`), **"
             + ", ".join(f"{r['per_iter']:.2f}" for r in large)
             + f" MD steps**; the extrapolation below takes their median, {per_iter:.2f}. Rates "
               "measured at different times do not give this ratio on this machine: LAMMPS's "
               "MD rate at N = 1e5 on 2 ranks fell from 7.0e6 to 2.9e6 atom-steps/s between "
               "02:55 and 04:52 UTC of one day, with the same input") + ".",
          "",
          "| N | case | units | FIRE iterations (median, min–max) | measurement s per state (median) | run |",
          "| ---: | --- | ---: | ---: | ---: | --- |"]
    fits = {}
    # the power law over one Gamma_s (the sizes were run for 0 and 3e-3)
    for case, sel in (("dry", lambda g: g == 0), ("wet", lambda g: g == 3e-3)):
        us = [u for u in units if sel(float(u["gamma_s"]))]
        for n in sorted({int(u["n"]) for u in us}):
            un = [u for u in us if int(u["n"]) == n]
            it = [int(u["fire_iterations"]) for u in un]
            ms = [float(u["measure_seconds"]) / max(int(u["states"]), 1) for u in un]
            src = ", ".join(sorted({u["source"] for u in un}))
            L.append(f"| {n} | {case} (Γs {', '.join(sorted({u['gamma_s'] for u in un}))}) | "
                     f"{len(un)} | {med(it):.3g} ({min(it):.3g}–{max(it):.3g}) | "
                     f"{med(ms):.3g} | {src} |")
        ns = np.array([int(u["n"]) for u in us], float)
        if len(set(ns)) >= 2:
            fits[case] = fit(ns, np.array([int(u["fire_iterations"]) for u in us], float)) + (
                sorted(set(int(x) for x in ns)),)
    L += ["", "Power law over the units, iterations = A N^b (least squares in log–log; the "
          "standard error of b from the scatter of the units):", ""]
    for case, (a, b, se, sizes) in fits.items():
        L.append(f"- {case}: b = {b:.2f} ± {se:.2f} over N = {', '.join(map(str, sizes))}")
    L += ["", "## Extrapolated: one unit and the study on a cluster", "",
          f"Rule: ranks R = N / {ATOMS_PER_RANK:.0e} (the atoms per rank at which the 1-rank "
          f"rate of N = {big} was measured); the compression's wall time = iterations(N) × N / "
          f"(rate × R × E), with rate the 1-rank MD rate of N = {big} measured here over the "
          f"{per_iter:.2f} MD steps of a FIRE iteration, and E an **assumed** "
          f"parallel efficiency at R ranks, given at E = {EFFICIENCIES[0]} and "
          f"{EFFICIENCIES[1]} (this machine measured the 2-rank E only; LAMMPS's own weak-"
          "scaling benchmarks of short-range pair styles, https://www.lammps.org/bench.html, "
          "are the reason to expect the upper end). Memory per rank = the measured bytes per "
          "particle × N / R + the 1-rank base. The iterations per unit are the power law "
          "above; its exponent's error is carried as a range (b ± 1 s.e.).", "",
          "| N | case | ranks R | FIRE iterations (range) | compression wall per unit, E = "
          f"{EFFICIENCIES[0]} / {EFFICIENCIES[1]} | core-hours per unit (E = {EFFICIENCIES[0]}) | "
          f"the study, {UNITS} units: core-hours (E = {EFFICIENCIES[0]}) | memory per rank |",
          "| ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for n in (1e5, 1e6, 1e7):
        for case, (a, b, se, _) in fits.items():
            r = max(1, round(n / ATOMS_PER_RANK))
            it = math.exp(a) * n ** b
            lo, hi = math.exp(a) * n ** (b - se), math.exp(a) * n ** (b + se)
            walls = [it * n / (rate[case] * r * e) for e in EFFICIENCIES]
            ch = it * n / (rate[case] * EFFICIENCIES[0]) / 3600
            mem = bpp[case] * n / r / 2**20 + base_mib[case]
            L.append(f"| {n:.0e} | {case} | {r} | {it:.3g} ({lo:.3g}–{hi:.3g}) | "
                     f"{hours(walls[0])} / {hours(walls[1])} | {ch:.3g} | {UNITS * ch:.3g} | "
                     f"{mem:.0f} MiB |")
    L += ["", f"The wall time falls as 1/R while E holds: R ranks at fewer atoms each divide "
          f"the times above by R / (N / {ATOMS_PER_RANK:.0e}) and keep the core-hours (how far "
          "below 5e4 atoms a rank E holds is not measured here). Most of a "
          "unit's iterations are spent in the few steps next to φc (at N = 3000, 62 % of a "
          "dry unit's compression in the 0.01 of φ below 0.64; validation/paper/README.md): a "
          "grid that is coarse away from φc would cut them, and is a protocol change to be "
          "shown harmless first (issue: the reproduction's preparation)."]
    meas = {case: [u for u in units if (float(u["gamma_s"]) > 0) == (case == "wet")]
            for case in ("dry", "wet")}
    L += ["", "## What stays on one node: the measurement", "",
          "`--engine lammps` removes the overlaps of the initial placement "
          "(`lammps/inputs/prepare.lmp`) and compresses on LAMMPS, and measures the "
          "quasi-static G there; the random placement itself is drawn by wetjam (O(N), one "
          "placement per seed on both engines); the "
          "rest of the measurement of each state (linear B, g(r), Voronoi) is wetjam's, on the "
          "threads of one node. The cost of the whole measurement by wetjam, measured here per "
          "state (the units as run, 1–2 threads; a study has 38 states a unit):", ""]
    for case, us in meas.items():
        for n in sorted({int(u["n"]) for u in us}):
            sel = [u for u in us if int(u["n"]) == n]
            ms = [float(u["measure_seconds"]) / max(int(u["states"]), 1) for u in sel]
            L.append(f"- N = {n}, {case}: {med(ms):.3g} s a state (median over {len(ms)} "
                     f"units, {sum(int(u['states']) for u in sel)} states)")
    rust = [m for m in lammps_measured("rust") if m["n"] == big]
    rb = max(m["bytes_per_particle"] for m in rust)
    L += ["", f"Its memory on that node: {rb:.0f} bytes per particle measured for wetjam at "
          f"N = {big} (PERFORMANCE.md), i.e. about {rb * 1e6 / 2**30:.1f} GiB at N = 1e6 and "
          f"{rb * 1e7 / 2**30:.0f} GiB at 1e7 for a state (extrapolated linearly), plus the "
          "measurement's network and sparse solves. The linear-response B by a sparse "
          "Cholesky of the reduced Hessian does not scale so: at N = 1e5 its fill took the "
          "process to 16.5 GB and it had not finished one state in 16 min "
          f"(validation/engine-demo/). {cg_sentence()} "
          "The quasi-static G's strain step must shrink with N: at N = 1e5 the step 1e-5 "
          "crossed small rearrangements in 3 of 6 states, and 1e-6 did not "
          "(validation/engine-demo/)."]
    big_u = [u for u in units if int(u["n"]) == max(int(x["n"]) for x in units)]
    share = (sum(float(u["measure_seconds"]) for u in big_u)
             / sum(float(u["compression_seconds"]) for u in big_u))
    L += ["",
          f"At N = {big_u[0]['n']} the measurement took {100 * share:.0f} % of the time of the "
          "compression (both by wetjam, on the same threads). Both are FIRE relaxations and grow "
          "alike; with the compression spread over R ranks and the measurement on one node, "
          "the measurement's share of the wall time would grow about R-fold; so on the LAMMPS "
          "engine the quasi-static G runs in LAMMPS too, on the same R ranks "
          "(`lammps/inputs/quasistatic.lmp`, validated against wetjam's in report sections 3c "
          "and 7), and what stays on the node is the rest: the structure, and B where it is "
          "measured by linear response.", "",
          "## The job layout", "",
          "`scripts/slurm-array.sh` runs one array task per share of the units; with "
          "`WETJAM_ENGINE=lammps` each task compresses on `srun -n $SLURM_NTASKS wetlmp` and "
          "measures on the task's CPUs:", "",
          "```sh",
          "# N = 1e6: 20 ranks per unit, 30 units, one unit per task",
          "WETJAM_ENGINE=lammps sbatch --array=1-30 --ntasks=20 --cpus-per-task=1 \\",
          "    scripts/slurm-array.sh scenes/my-1e6.toml /scratch/$USER/wetjam-1e6",
          "wetjam merge /scratch/$USER/wetjam-1e6     # after the last task",
          "```", "",
          "A killed task resubmitted continues from its last saved state (`--resume`). A "
          "compression step that takes longer than the queue's time limit never reaches one "
          "(near phi_c a single step of a unit above takes hours to days): with "
          "`WETJAM_CHECKPOINT_EVERY=K` each FIRE step on LAMMPS is a chain of checkpointed "
          "chunks of at most K iterations (`wetjam run --checkpoint-every K`, "
          "`lammps/inputs/fire_chunk.lmp`), and a resubmitted task continues from the last "
          "chunk, the same computation as a task that was not killed (report section 7). "
          "FIRE restarts from rest at every chunk, so K belongs to the protocol (the engine "
          "column records it) and must be large against the iterations a step needs: at "
          "N = 128, dry, K = 5000 cost 40 % more iterations than unchunked steps and "
          "K = 20000 none (`lammps/README.md`). Not "
          "measured here: anything above 2 ranks, the interconnect, and the FIRE iterations "
          f"above N = {max(int(u['n']) for u in units)}.", ""]
    return "\n".join(L)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--collect", nargs="+", type=Path, metavar="RUN")
    ap.add_argument("--collect-lammps-fire", type=Path, metavar="FULL",
                    help="the full mode's output folder (validation/work-full)")
    ap.add_argument("--collect-fire-vs-md", nargs="+", type=Path, metavar="LOG",
                    help="logs of lammps/bench/fire_vs_md.lmp, md then fire, pair by pair")
    a = ap.parse_args()
    if a.collect:
        return collect(a.collect)
    if a.collect_lammps_fire:
        return collect_fire(a.collect_lammps_fire)
    if a.collect_fire_vs_md:
        return collect_fire_vs_md(a.collect_fire_vs_md)
    wj.write_text_atomic(wj.VALIDATION / "SCALING.md", report())
    print("scaling: validation/SCALING.md written")
    return 0


if __name__ == "__main__":
    sys.exit(main())
