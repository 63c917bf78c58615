"""check_report.py finds every way a committed report can disagree with a fresh one."""

from __future__ import annotations

import check_report as cr

REPORT = """# wetjam validation report

**3 of 3 comparisons pass**. 1 more rows compare zero with zero or repeat another row and \
are not counted; 2 of 2 preconditions hold. Row counts as expected. pytest exit status 0. \
Code fingerprint: `0123456789ab` (`validation/check_report.py`).

## Preconditions

| precondition | what | required | found | result |
| --- | --- | --- | --- | --- |
| forces: wet: bridges | bridges | >= 1000 | 1916 | pass |
| forces: wet: n_minus | pulled | >= 100 | 493 | pass |

## 1. Forces

| comparison | tolerance | reached | result |
| --- | --- | --- | --- |
| wet: forces, max_i \\|dF_i\\| | <= 1e-10 | 4.23e-13 | pass |
| wet: P | <= 1e-10 | 1e-15 | pass |
| dry: n_minus | equal | 0 / 0 | pass (zero = zero; not counted) |

| state | G Rust | G LAMMPS |
| --- | --- | --- |
| wet | 1 | 1 |

## 2. Trajectories

| comparison | tolerance | reached | result |
| --- | --- | --- | --- |
| wet: max \\|dr\\| | <= 1e-08 | 3.55e-15 | pass |
"""


def diff(after: str) -> list[str]:
    return cr.differences(cr.parse(REPORT), cr.parse(after))


def test_parse_reads_every_verdict_the_counts_and_the_fingerprint():
    p = cr.parse(REPORT)
    assert p["fingerprint"] == "0123456789ab"
    assert p["counts"] == [3, 3, 1, 2, 2]
    assert len(p["verdicts"]) == 6
    assert p["verdicts"][("1. Forces", "wet: forces, max_i \\|dF_i\\|")] == "pass"
    assert p["verdicts"][("1. Forces", "dry: n_minus")] == "pass (zero = zero; not counted)"


def test_a_report_agrees_with_itself_whatever_the_digits_reached():
    assert diff(REPORT) == []
    assert diff(REPORT.replace("4.23e-13", "5.01e-13")) == []


def test_each_kind_of_disagreement_is_found():
    flipped = REPORT.replace("| 1e-15 | pass |", "| 1e-15 | **FAIL** |")
    assert [d for d in diff(flipped) if d.startswith("verdict: 1. Forces / wet: P")]
    gone = REPORT.replace("| wet: max \\|dr\\| | <= 1e-08 | 3.55e-15 | pass |\n", "")
    assert [d for d in diff(gone) if d.startswith("row gone: 2. Trajectories")]
    counted = REPORT.replace("**3 of 3", "**2 of 3")
    assert [d for d in diff(counted) if d.startswith("summary counts")]
    other_code = REPORT.replace("0123456789ab", "ba9876543210")
    assert [d for d in diff(other_code) if d.startswith("code fingerprint")]
    now_zero = REPORT.replace("| 4.23e-13 | pass |", "| 4.23e-13 | pass (zero = zero; not counted) |")
    assert [d for d in diff(now_zero) if d.startswith("verdict: 1. Forces / wet: forces")]
