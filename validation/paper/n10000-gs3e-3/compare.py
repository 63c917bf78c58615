"""The N = 10000 run (Gamma_s = 3e-3, seed 1) state by state against the 5 seeds of the N = 3000
run: python3 validation/paper/n10000-gs3e-3/compare.py (from the repository root, with
runs/n10000 and runs/paper-full present)."""
import csv, glob, math, statistics as st, sys
rows = {}
for f in sorted(glob.glob('runs/n10000/units/gs3e-3_seed1/rows/*.csv')):
    r = next(csv.DictReader(open(f)))
    rows[round(float(r['phi']), 4)] = r
ref = {}
for r in csv.DictReader(open('runs/paper-full/summary.csv')):
    if r['gamma_s'] == '3e-3':
        ref.setdefault(round(float(r['phi']), 4), []).append(r)
qs = ['G', 'P', 'Z', 'psi_plus', 'voronoi_var', 'B_linear']
print('| phi | ' + ' | '.join(f'{q} N=10000 | {q} N=3000 (mean ± sd)' for q in qs) + ' |')
print('| --- ' * (1 + 2 * len(qs)) + '|')
for phi in sorted(rows):
    cells = [f'{phi:.3f}']
    for q in qs:
        v = float(rows[phi][q])
        xs = [float(r[q]) for r in ref.get(phi, [])]
        m, s = (st.mean(xs), st.stdev(xs)) if len(xs) > 1 else (math.nan, math.nan)
        z = (v - m) / s if s > 0 else math.nan
        cells += [f'{v:.4g}', f'{m:.4g} ± {s:.2g} ({z:+.1f} sd)']
    print('| ' + ' | '.join(cells) + ' |')
