#!/usr/bin/env python3
"""Check a report folder written by `scripts/reproduce-paper.sh` against a reference one:
every file the reference holds (its tables, figures, claims and README) must be present
and non-empty, and the claims table must be complete: every claim of the reference, each
with a verdict among the three allowed.

    validation/.venv/bin/python validation/check_paper_outputs.py SMOKE_DIR [REFERENCE_DIR]

REFERENCE_DIR defaults to validation/paper-quick (the checked-in quick reproduction).
Exit status 1 with the missing items listed.
"""
import csv
import os
import sys

VERDICTS = {"reproduced", "not reproduced", "not resolved at this N"}
# written by the report of a checked-in run but not by every run
OPTIONAL = {"preparation.md", "preparation.csv"}
# folders of analyses made on a checked-in run afterwards (validation/qs_events.py)
ANALYSES = {"qs-events"}


def listing(root):
    out = set()
    for d, _, files in os.walk(root):
        rel = os.path.relpath(d, root)
        if rel.split(os.sep)[0] == "run":  # the smoke run's simulation folder
            continue
        if rel.split(os.sep)[0] in ANALYSES:
            continue
        for f in files:
            if rel == "." and f.startswith("run."):  # its scene and log
                continue
            out.add(os.path.normpath(os.path.join(rel, f)))
    return out


def claims(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def main():
    if len(sys.argv) < 2:
        print(__doc__)
        return 64
    got_dir = sys.argv[1]
    ref_dir = sys.argv[2] if len(sys.argv) > 2 else os.path.join(
        os.path.dirname(os.path.abspath(__file__)), "paper-quick")
    problems = []
    want, got = listing(ref_dir), listing(got_dir)
    for f in sorted(want - got):
        if os.path.basename(f) not in OPTIONAL:
            problems.append(f"missing: {f}")
    for f in sorted(got):
        if os.path.getsize(os.path.join(got_dir, f)) == 0 and not f.endswith(".csv"):
            problems.append(f"empty: {f}")
    ref_claims = claims(os.path.join(ref_dir, "claims.csv"))
    got_path = os.path.join(got_dir, "claims.csv")
    got_claims = claims(got_path) if os.path.exists(got_path) else []
    ids = {c["id"] for c in got_claims}
    for c in ref_claims:
        if c["id"] not in ids:
            problems.append(f"claim {c['id']} missing from {got_path}")
    for c in got_claims:
        if c.get("verdict") not in VERDICTS:
            problems.append(f"claim {c['id']}: verdict {c.get('verdict')!r} not one of {sorted(VERDICTS)}")
        for k in ("statement", "test"):
            if not c.get(k):
                problems.append(f"claim {c['id']}: empty {k}")
        if not c.get("measured") and c.get("verdict") != "not resolved at this N":
            problems.append(f"claim {c['id']}: a verdict without a measured value")
    readme = os.path.join(got_dir, "README.md")
    if os.path.exists(readme):
        text = open(readme).read()
        for c in got_claims:
            if c["id"] not in text:
                problems.append(f"README.md does not mention claim {c['id']}")
    if problems:
        print("\n".join(problems))
        return 1
    print(f"check_paper_outputs: {len(got)} files, {len(got_claims)} claims, all present "
          f"(reference {ref_dir})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
