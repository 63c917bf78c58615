#!/usr/bin/env python3
"""The bulk modulus along the compression branch at the compression's own step: B = phi dP/dphi
(paper Sect. 2, SPEC §4) from the relaxed P of every compression step (`compression.csv` of
each unit, `protocol.dphi` apart), not from the measured states (`protocol.phi`, 0.005 apart
in the reproduction). It tests whether B rises towards phi_c closer to it than the measured
grid can see (claim 6: "as phi decreases, B rapidly increases near phi_c").

    validation/.venv/bin/python validation/branch_modulus.py RUN [--below 0.005] [--above 0.03]
        [--window 3] [--out FILE.csv]

Per Gamma_s: the seed-mean P at each compression phi (the compression steps of all seeds of a
Gamma_s fall on the same phi: phi_ini + k dphi), B from its centred differences, and the
standard error of B from the seed-to-seed spread of each seed's own B. B is then averaged
over `--window` consecutive steps (a running mean; 1 for none). The rows printed are those from
`--below` under to `--above` over the seed-mean phi_c of `phi_c.csv` (phi_c_stable, else
phi_c). Also per Gamma_s: the smallest windowed B in that range, and the largest B between
phi_c and the minimum (a rise towards phi_c is a maximum there well above the minimum).

Per seed (`--per-seed`), free of the averaging over seeds whose phi_c differ: the onset
phi_on, the first compression phi from which P stays above `--p-frac` times P at the top of
the branch, and the chord moduli B_near = phi (P(phi_on + a) - P(phi_on)) / a and
B_next = phi (P(phi_on + b) - P(phi_on + a)) / (b - a), with a, b = `--near`, `--next`
(0.005, 0.02: the measured grid's spacing, and the range where claim 6's minimum would lie).
B_near / B_next > 1 is a rise of B towards phi_c closer to it than the measured grid sees;
a P linear in phi - phi_c (dry, O'Hern et al.) gives about 1.
Reduced units d = m = k_n = 1.
"""
import argparse
import glob
import math
import os
import sys

from wj import read_csv, write_text_atomic


def phi_c_means(run):
    path = os.path.join(run, "phi_c.csv")
    if not os.path.exists(path):
        sys.exit(f"branch_modulus: no phi_c.csv in {run} (run `wetjam merge {run}` first)")
    out = {}
    for r in read_csv(path):
        if r["seed"] != "mean":
            continue
        for k in ("phi_c_stable", "phi_c"):
            try:
                out[float(r["gamma_s"])] = float(r[k])
                break
            except (KeyError, ValueError):
                pass
    return out


def branches(run):
    """{gamma_s: {seed: [(phi, P)]}} from units/gs*_seed*/compression.csv."""
    out = {}
    for path in sorted(glob.glob(os.path.join(run, "units", "*", "compression.csv"))):
        tag = os.path.basename(os.path.dirname(path))
        gs_tag, _, seed = tag.partition("_seed")
        gs = float(gs_tag[2:])
        rows = [(float(r["phi"]), float(r["P"])) for r in read_csv(path)]
        out.setdefault(gs, {})[int(seed)] = rows
    if not out:
        sys.exit(f"branch_modulus: no units/*/compression.csv in {run}")
    return out


def mean_se(v):
    n = len(v)
    m = sum(v) / n
    if n < 2:
        return m, float("nan")
    return m, math.sqrt(sum((x - m) ** 2 for x in v) / (n - 1) / n)


def centred_b(rows):
    """{round(phi, 9): B} by centred differences of one branch."""
    b = {}
    for k in range(1, len(rows) - 1):
        (p0, P0), (p1, _), (p2, P2) = rows[k - 1], rows[k], rows[k + 1]
        b[round(p1, 9)] = p1 * (P2 - P0) / (p2 - p0)
    return b


def analyse(run, below=0.005, above=0.03, window=3):
    """Per Gamma_s: (phi_c, rows, low, high). rows: (phi, B, se, n_seeds) of the running mean
    from `below` under to `above` over phi_c; low: the row with the smallest B at or above
    phi_c; high: the row with the largest B between phi_c and low (None when low is the
    first row at or above phi_c)."""
    if window < 1:
        sys.exit(f"branch_modulus: --window must be >= 1, not {window}")
    pcs = phi_c_means(run)
    out = {}
    for gs, seeds in sorted(branches(run).items()):
        pc = pcs.get(gs)
        if pc is None or math.isnan(pc):
            print(f"Gamma_s = {gs:g}: no phi_c in phi_c.csv, skipped", file=sys.stderr)
            continue
        per_seed = [centred_b(rows) for rows in seeds.values()]
        table = []
        for p in sorted(set().union(*per_seed)):
            vals = [b[p] for b in per_seed if p in b]
            if len(vals) == len(per_seed):
                table.append((p, *mean_se(vals), len(vals)))
        smooth = []
        for k in range(len(table) - window + 1):
            part = table[k:k + window]
            p = sum(t[0] for t in part) / window
            m = sum(t[1] for t in part) / window
            se = math.sqrt(sum(t[2] ** 2 for t in part)) / window
            smooth.append((p, m, se, part[0][3]))
        rows = [t for t in smooth if pc - below - 1e-9 <= t[0] <= pc + above + 1e-9]
        at_or_above = [t for t in rows if t[0] >= pc - 1e-9]
        low = high = None
        if at_or_above:
            kmin = min(range(len(at_or_above)), key=lambda k: at_or_above[k][1])
            low = at_or_above[kmin]
            if kmin > 0:
                high = max(at_or_above[:kmin], key=lambda t: t[1])
        out[gs] = (pc, rows, low, high)
    return out


def onset_chords(rows, p_frac=1e-4, near=0.005, nxt=0.02):
    """(phi_on, B_near, B_next) of one branch (see the module text), or None when P never
    stays above p_frac P(top) or the branch ends before phi_on + nxt."""
    if not rows or not rows[-1][1] > 0.0:
        return None
    floor = p_frac * rows[-1][1]
    k_on = None
    for k in range(len(rows) - 1, -1, -1):
        if rows[k][1] > floor:
            k_on = k
        else:
            break
    if k_on is None:
        return None
    on = rows[k_on][0]

    def at(phi):
        k = min(range(len(rows)), key=lambda j: abs(rows[j][0] - phi))
        return rows[k] if abs(rows[k][0] - phi) < 1e-6 else None

    a, b = at(on + near), at(on + nxt)
    if a is None or b is None:
        return None
    p0 = rows[k_on][1]
    b_near = 0.5 * (on + a[0]) * (a[1] - p0) / (a[0] - on)
    b_next = 0.5 * (a[0] + b[0]) * (b[1] - a[1]) / (b[0] - a[0])
    return on, b_near, b_next


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run")
    ap.add_argument("--below", type=float, default=0.005)
    ap.add_argument("--above", type=float, default=0.03)
    ap.add_argument("--window", type=int, default=3)
    ap.add_argument("--per-seed", action="store_true")
    ap.add_argument("--p-frac", type=float, default=1e-4)
    ap.add_argument("--near", type=float, default=0.005)
    ap.add_argument("--next", type=float, default=0.02)
    ap.add_argument("--out")
    a = ap.parse_args()
    if a.per_seed:
        if not 0.0 < a.near < a.next:
            sys.exit(f"branch_modulus: need 0 < --near < --next, not {a.near}, {a.next}")
        for gs, seeds in sorted(branches(a.run).items()):
            print(f"Gamma_s = {gs:g}: per seed, onset phi_on (P > {a.p_frac:g} P(top) from "
                  f"there up), B_near over [phi_on, +{a.near:g}], B_next over "
                  f"[+{a.near:g}, +{a.next:g}]")
            ratios = []
            for seed, rows in sorted(seeds.items()):
                c = onset_chords(rows, a.p_frac, a.near, a.next)
                if c is None:
                    print(f"  seed {seed}: no onset on the branch")
                    continue
                on, bn, bx = c
                ratio = bn / bx if bx != 0.0 else float("nan")
                ratios.append(ratio)
                print(f"  seed {seed}: phi_on {on:.4f}, B_near {bn:.4g}, B_next {bx:.4g}, "
                      f"ratio {ratio:.3g}")
            if ratios:
                print(f"  ratio B_near / B_next: median {sorted(ratios)[len(ratios) // 2]:.3g}, "
                      f"range [{min(ratios):.3g}, {max(ratios):.3g}] over {len(ratios)} seeds")
        return
    lines = ["gamma_s,phi,phi_minus_phi_c,n_seeds,B_branch,B_branch_stderr"]
    for gs, (pc, rows, low, high) in analyse(a.run, a.below, a.above, a.window).items():
        if not rows:
            continue
        print(f"Gamma_s = {gs:g}: phi_c = {pc:.4f} (seed mean), {rows[0][3]} seeds, "
              f"running mean over {a.window} steps")
        for p, m, se, n in rows:
            print(f"  phi {p:.4f} (phi - phi_c {p - pc:+.4f}): B = {m:.4g} ± {se:.2g}")
            lines.append(f"{gs:g},{p:.6f},{p - pc:.6f},{n},{m:.6g},{se:.6g}")
        if low is not None:
            print(f"  smallest B at or above phi_c: {low[1]:.4g} ± {low[2]:.2g} at {low[0]:.4f}")
            if high is not None:
                print(f"  largest B between phi_c and it: {high[1]:.4g} ± {high[2]:.2g} at "
                      f"{high[0]:.4f}")
            else:
                print("  the smallest is the state nearest phi_c: no rise towards phi_c")
    if a.out:
        write_text_atomic(a.out, "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
