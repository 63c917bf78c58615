"""Does the committed validation/REPORT.md say what a fresh run of the harness says?

    python validation/check_report.py BEFORE AFTER

BEFORE is the report as it was before the run (in a clean clone: the committed one), AFTER
the regenerated one. They must agree in the summary's counts, in the verdict of every row
of every table (by its name), and in the code fingerprint (report.py: a hash of src/,
lammps/ and the harness), so that a committed report generated from other code, or one
whose verdicts a fresh run would change, fails. The numbers reached may differ in their
last digits from machine to machine and are not compared.
Exit status 0 when they agree, 1 (with the differences listed) when not.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path


def parse(text: str) -> dict:
    """Counts of the summary line, the fingerprint, and {(section, row name): verdict}."""
    summary = next((ln for ln in text.splitlines() if ln.startswith("**")), "")
    counts = [int(x) for x in re.findall(r"\b(\d+)\b", summary.split("pytest")[0])]
    fp = re.search(r"Code fingerprint: `([0-9a-f]+)`", text)
    verdicts, section, cols = {}, "", None
    for ln in text.splitlines():
        if ln.startswith("## "):
            section, cols = ln[3:].strip(), None
            continue
        if not ln.startswith("|"):
            cols = None
            continue
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", ln)[1:-1]]
        if cols is None:
            cols = cells
            continue
        if set("".join(cells)) <= set("- "):
            continue
        if "result" in cols:
            verdicts[(section, cells[0])] = cells[cols.index("result")]
    return dict(counts=counts, fingerprint=fp.group(1) if fp else None, verdicts=verdicts)


def differences(before: dict, after: dict) -> list[str]:
    out = []
    if before["fingerprint"] != after["fingerprint"]:
        out.append(f"code fingerprint: the report was generated from code "
                   f"{before['fingerprint']}, the code is now {after['fingerprint']}")
    if before["counts"] != after["counts"]:
        out.append(f"summary counts: {before['counts']} before, {after['counts']} now")
    vb, va = before["verdicts"], after["verdicts"]
    for k in sorted(vb.keys() - va.keys()):
        out.append(f"row gone: {k[0]} / {k[1]} ({vb[k]})")
    for k in sorted(va.keys() - vb.keys()):
        out.append(f"row new: {k[0]} / {k[1]} ({va[k]})")
    for k in sorted(vb.keys() & va.keys()):
        if vb[k] != va[k]:
            out.append(f"verdict: {k[0]} / {k[1]}: {vb[k]} before, {va[k]} now")
    return out


def main(argv: list[str]) -> int:
    if len(argv) != 3:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    before, after = (Path(a) for a in argv[1:])
    if not before.is_file():
        print(f"check_report: no report before the run ({before})", file=sys.stderr)
        return 1
    diff = differences(parse(before.read_text()), parse(after.read_text()))
    if diff:
        print("check_report: the committed validation/REPORT.md disagrees with the "
              "regenerated one:", file=sys.stderr)
        for d in diff:
            print(f"  {d}", file=sys.stderr)
        print("check_report: review the regenerated report and commit it", file=sys.stderr)
        return 1
    n = len(parse(after.read_text())["verdicts"])
    print(f"check_report: the committed report agrees with the regenerated one "
          f"({n} verdicts, the counts and the code fingerprint)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
