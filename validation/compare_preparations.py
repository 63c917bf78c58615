#!/usr/bin/env python3
"""Do two preparations give the same observables? Two runs of one scene that differ only in
their compression's relaxation (e.g. the paper's damped MD to T < t_th against FIRE), each
over several seeds: at each (Gamma_s, phi) the per-seed distributions of P, Z, G, Var(V*),
Psi_+ are compared with the two-sample Kolmogorov-Smirnov and Mann-Whitney U tests, and
phi_c (phi_c_stable per seed) likewise. A row "differs" when both tests give p < alpha
after a Holm correction over all rows of the table.

    validation/.venv/bin/python validation/compare_preparations.py RUN_A RUN_B \
        --phi 0.60 0.64 0.66 0.70 --out validation/paper/preparation.md

Writes OUT (markdown) and OUT with .csv; prints the markdown.
"""
import argparse
import csv
import math
import os
import sys

import numpy as np
from scipy import stats

from wj import read_csv

COLUMNS = ["P", "Z", "G", "voronoi_var", "psi_plus"]


def num(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return math.nan


def per_seed(rows, gamma_s, phi, col):
    v = [num(r[col]) for r in rows
         if math.isclose(num(r["gamma_s"]), gamma_s, rel_tol=1e-9, abs_tol=1e-15)
         and math.isclose(num(r["phi"]), phi, rel_tol=1e-9)]
    return np.array([x for x in v if math.isfinite(x)])


def phi_c_seeds(run, gamma_s):
    path = os.path.join(run, "phi_c.csv")
    out = []
    for r in read_csv(path):
        if r["seed"] == "mean" or r.get("status", "done") == "failed":
            continue
        if math.isclose(num(r["gamma_s"]), gamma_s, rel_tol=1e-9, abs_tol=1e-15):
            out.append(num(r["phi_c_stable"]))
    return np.array([x for x in out if math.isfinite(x)])


def compare(a, b):
    if len(a) < 2 or len(b) < 2:
        return math.nan, math.nan
    if np.all(a == a[0]) and np.all(b == b[0]) and a[0] == b[0]:
        return 1.0, 1.0
    ks = stats.ks_2samp(a, b).pvalue
    mw = stats.mannwhitneyu(a, b, alternative="two-sided").pvalue
    return float(ks), float(mw)


def holm(pvals, alpha):
    """Holm step-down: which of the p-values are significant at family-wise level alpha."""
    order = sorted(range(len(pvals)), key=lambda k: pvals[k])
    sig = [False] * len(pvals)
    m = len(pvals)
    for rank, k in enumerate(order):
        if not math.isfinite(pvals[k]) or pvals[k] > alpha / (m - rank):
            break
        sig[k] = True
    return sig


def fmt(x):
    return "" if not math.isfinite(x) else f"{x:.4g}"


def mean_se(v):
    if len(v) == 0:
        return math.nan, math.nan
    return float(np.mean(v)), (float(np.std(v, ddof=1) / math.sqrt(len(v))) if len(v) > 1 else math.nan)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run_a")
    ap.add_argument("run_b")
    ap.add_argument("--phi", type=float, nargs="+", required=True)
    ap.add_argument("--alpha", type=float, default=0.05)
    ap.add_argument("--label-a", default=None)
    ap.add_argument("--label-b", default=None)
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    ra = read_csv(os.path.join(a.run_a, "summary.csv"))
    rb = read_csv(os.path.join(a.run_b, "summary.csv"))
    la = a.label_a or (ra[0].get("relaxation", "A") if ra else "A")
    lb = a.label_b or (rb[0].get("relaxation", "B") if rb else "B")
    gammas = sorted({num(r["gamma_s"]) for r in ra} & {num(r["gamma_s"]) for r in rb})
    rows = []
    for g in gammas:
        pa, pb = phi_c_seeds(a.run_a, g), phi_c_seeds(a.run_b, g)
        rows.append((g, "phi_c", "phi_c_stable", pa, pb))
        for phi in a.phi:
            for col in COLUMNS:
                rows.append((g, phi, col, per_seed(ra, g, phi, col), per_seed(rb, g, phi, col)))
    tests = [compare(x, y) for (_, _, _, x, y) in rows]
    # a row differs when both tests reject; Holm over the larger of the two p-values
    pmax = [max(k, m) if math.isfinite(k) and math.isfinite(m) else math.nan for k, m in tests]
    sig = holm(pmax, a.alpha)
    table = []
    for (g, phi, col, x, y), (ks, mw), s in zip(rows, tests, sig):
        ma, sa = mean_se(x)
        mb, sb = mean_se(y)
        verdict = ("too few seeds" if not math.isfinite(ks)
                   else ("differs" if s else "same within the seeds"))
        table.append({
            "gamma_s": g, "phi": phi, "quantity": col, "n_a": len(x), "n_b": len(y),
            "mean_a": ma, "se_a": sa, "mean_b": mb, "se_b": sb,
            "ks_p": ks, "mw_p": mw, "verdict": verdict,
        })
    n_diff = sum(1 for t in table if t["verdict"] == "differs")
    n_test = sum(1 for t in table if t["verdict"] != "too few seeds")
    lines = [
        f"# Preparation A (`{la}`) against B (`{lb}`)",
        "",
        f"Runs: A = `{a.run_a}`, B = `{a.run_b}`. Two-sample Kolmogorov-Smirnov and Mann-Whitney U "
        f"tests over seeds per row; a row differs when both reject at family-wise "
        f"alpha = {a.alpha} (Holm over the {n_test} tested rows).",
        "",
        f"**{n_diff} of {n_test} rows differ.**",
        "",
        "| Gamma_s | phi | quantity | seeds A/B | A mean ± s.e. | B mean ± s.e. | KS p | MW p | verdict |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for t in table:
        lines.append(
            f"| {t['gamma_s']:g} | {t['phi'] if isinstance(t['phi'], str) else format(t['phi'], '.3f')} "
            f"| {t['quantity']} | {t['n_a']}/{t['n_b']} | {fmt(t['mean_a'])} ± {fmt(t['se_a'])} "
            f"| {fmt(t['mean_b'])} ± {fmt(t['se_b'])} | {fmt(t['ks_p'])} | {fmt(t['mw_p'])} | {t['verdict']} |")
    md = "\n".join(lines) + "\n"
    print(md)
    if a.out:
        os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
        tmp = a.out + ".tmp"
        with open(tmp, "w") as f:
            f.write(md)
        os.replace(tmp, a.out)
        base = os.path.splitext(a.out)[0] + ".csv"
        with open(base + ".tmp", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(table[0].keys()) if table else ["gamma_s"])
            w.writeheader()
            for t in table:
                w.writerow(t)
        os.replace(base + ".tmp", base)
    return 0


if __name__ == "__main__":
    sys.exit(main())
