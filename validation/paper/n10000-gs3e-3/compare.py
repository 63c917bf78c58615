"""The N = 10000 runs (Gamma_s = 3e-3, seeds 1 and 2) state by state against the 5 seeds of the
N = 3000 run: validation/.venv/bin/python validation/paper/n10000-gs3e-3/compare.py (from the
repository root, with runs/n10000-2 and runs/paper-full present; runs/n10000-2 joins the two
one-seed runs, see README). Per quantity: each N = 10000 seed, the N = 3000 mean ± sd over its
seeds, and the N = 10000 seed mean's distance from the N = 3000 mean in N = 3000 sd."""
import csv, math, statistics as st
big, ref = {}, {}
for r in csv.DictReader(open('runs/n10000-2/summary.csv')):
    big.setdefault(round(float(r['phi']), 4), {})[int(r['seed'])] = r
for r in csv.DictReader(open('runs/paper-full/summary.csv')):
    if r['gamma_s'] == '3e-3':
        ref.setdefault(round(float(r['phi']), 4), []).append(r)
seeds = sorted({s for v in big.values() for s in v})
qs = ['G', 'P', 'Z', 'psi_plus', 'voronoi_var', 'B_linear']
head = ['phi']
for q in qs:
    head += [f'{q} N=10000 seed {s}' for s in seeds] + [f'{q} N=3000 (mean ± sd)', f'{q} (mean − mean) / sd']
print('| ' + ' | '.join(head) + ' |')
print('| --- ' * len(head) + '|')
for phi in sorted(big):
    cells = [f'{phi:.3f}']
    for q in qs:
        vs = [float(big[phi][s][q]) for s in seeds if s in big[phi]]
        xs = [float(r[q]) for r in ref.get(phi, [])]
        m, sd = (st.mean(xs), st.stdev(xs)) if len(xs) > 1 else (math.nan, math.nan)
        z = (st.mean(vs) - m) / sd if sd > 0 else math.nan
        cells += [f'{v:.4g}' for v in vs] + [f'{m:.4g} ± {sd:.2g}', f'{z:+.1f}']
    print('| ' + ' | '.join(cells) + ' |')
