#!/usr/bin/env python3
"""The verdicts of several paper reports side by side (e.g. the same scene at N = 1000 and
3000, or one run with and without a correction): one row per claim, one column per report,
and the number of verdicts each report changes against the first.

    validation/.venv/bin/python validation/compare_reports.py DIR:LABEL DIR:LABEL ... [--out FILE]

Each DIR holds a claims.csv written by `wetjam paper-report`. Prints a markdown table (and
writes it to --out).
"""
import argparse
import csv
import os
import sys

from wj import write_text_atomic


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("reports", nargs="+", help="DIR:LABEL")
    ap.add_argument("--out")
    a = ap.parse_args()
    cols = []
    for spec in a.reports:
        d, _, label = spec.partition(":")
        path = os.path.join(d, "claims.csv")
        if not os.path.exists(path):
            sys.exit(f"compare_reports: no claims.csv in {d}")
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
        cols.append((label or d, {r["id"]: r["verdict"] for r in rows}))
    ids = list(cols[0][1])
    for _, v in cols[1:]:
        ids += [k for k in v if k not in ids]
    lines = ["| claim | " + " | ".join(l for l, _ in cols) + " |",
             "| --- |" + " --- |" * len(cols)]
    for k in ids:
        cells = []
        for j, (_, v) in enumerate(cols):
            x = v.get(k, "—")
            cells.append(f"**{x}**" if j > 0 and x != cols[0][1].get(k) else x)
        lines.append(f"| {k} | " + " | ".join(cells) + " |")
    count = lambda v, w: sum(1 for x in v.values() if x == w)
    lines.append("| reproduced / not / not resolved | " + " | ".join(
        f"{count(v, 'reproduced')} / {count(v, 'not reproduced')} / {count(v, 'not resolved at this N')}"
        for _, v in cols) + " |")
    changed = [sum(1 for k in ids if v.get(k) != cols[0][1].get(k)) for _, v in cols[1:]]
    text = "\n".join(lines) + "\n\n" + "; ".join(
        f"{cols[j + 1][0]}: {c} of {len(ids)} verdicts differ from {cols[0][0]}"
        for j, c in enumerate(changed)) + " (in bold).\n"
    print(text)
    if a.out:
        write_text_atomic(a.out, text)


if __name__ == "__main__":
    main()
