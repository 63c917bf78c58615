#!/usr/bin/env python3
"""Where a run's time went: per Gamma_s (medians over seeds), the compression's seconds and
relaxation steps, the share of the slowest 0.01 of phi and the single slowest compression
step, and the measurements' seconds with the slowest state. Read from the run folder's
units/<unit>/compression.csv (a `seconds` column per step) and units/<unit>/rows/*.csv
(`run_seconds` per state), so it works on a finished run and on one in progress.

    validation/.venv/bin/python validation/run_cost.py RUN [--out FILE.md]

Prints a markdown table (and writes it to --out).
"""
import argparse
import glob
import math
import os
import statistics
import sys

from wj import read_csv, write_text_atomic


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run")
    ap.add_argument("--out")
    a = ap.parse_args()
    units = sorted(glob.glob(os.path.join(a.run, "units", "gs*_seed*")))
    if not units:
        sys.exit(f"run_cost: no units in {a.run}/units")
    per = {}
    for u in units:
        gs = os.path.basename(u).split("_seed")[0][2:]
        br = read_csv(os.path.join(u, "compression.csv")) if os.path.exists(
            os.path.join(u, "compression.csv")) else []
        secs = [float(r["seconds"]) for r in br]
        steps = [int(r["relax_steps"]) for r in br]
        bins = {}
        for r in br:
            b = math.floor((float(r["phi"]) - 1e-9) * 100) / 100  # the 0.01 a step ends in
            bins[b] = bins.get(b, 0.0) + float(r["seconds"])
        rows = [read_csv(f)[0] for f in glob.glob(os.path.join(u, "rows", "*.csv"))]
        meas = [(float(r["run_seconds"]), float(r["phi"])) for r in rows]
        done = os.path.exists(os.path.join(u, "done"))
        d = per.setdefault(gs, [])
        top_bin = max(bins.items(), key=lambda t: t[1]) if bins else (float("nan"), 0.0)
        slow = max(range(len(secs)), key=lambda k: secs[k]) if secs else None
        d.append({
            "done": done,
            "compress": sum(secs),
            "steps": sum(steps),
            "bin": top_bin,
            "slowest_step": (secs[slow], float(br[slow]["phi"]), steps[slow]) if slow is not None else (0, float("nan"), 0),
            "measure": sum(s for s, _ in meas),
            "n_states": len(meas),
            "slowest_state": max(meas) if meas else (0.0, float("nan")),
        })
    med = statistics.median
    lines = [
        f"Run `{a.run}`: {sum(len(v) for v in per.values())} units "
        f"({sum(x['done'] for v in per.values() for x in v)} finished). Medians over the units of each Γs; "
        "seconds of one core.",
        "",
        "| Γs | units | compression s | relaxation steps | slowest 0.01 of φ (share) | slowest step: s at φ (steps) | measurement s (states) | slowest state: s at φ | unit s |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    total = 0.0
    for gs in sorted(per, key=float):
        v = per[gs]
        c = med(x["compress"] for x in v)
        m = med(x["measure"] for x in v)
        total += sum(x["compress"] + x["measure"] for x in v)
        # the unit whose compression is the median one, for the slowest-bin and -step columns
        mid = sorted(v, key=lambda x: x["compress"])[len(v) // 2]
        b, bs = mid["bin"]
        ss, sp, sn = mid["slowest_step"]
        st, sphi = max((x["slowest_state"] for x in v))
        lines.append(
            f"| {gs} | {len(v)} | {c:.0f} | {med(x['steps'] for x in v):.3g} | "
            f"{b:.2f}–{b + 0.01:.2f} ({bs / mid['compress']:.0%}) | {ss:.0f} at {sp:.3f} ({sn}) | "
            f"{m:.0f} ({med(x['n_states'] for x in v):.0f}) | {st:.0f} at {sphi:.3f} (slowest of all seeds) | "
            f"{med(x['compress'] + x['measure'] for x in v):.0f} |")
    lines += ["", f"Sum over all units: {total:.0f} s of one core ({total / 3600:.2f} h)."]
    text = "\n".join(lines) + "\n"
    print(text)
    if a.out:
        write_text_atomic(a.out, text)


if __name__ == "__main__":
    main()
