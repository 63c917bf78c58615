"""validation/engine_demo.py: the verdict of a row follows from the spread as its docstring
says, and a partial run (units still to run) is read from its per-state rows."""

from __future__ import annotations

import csv
import math

import engine_demo


def state(g, phi, seed, **obs):
    r = {"gamma_s": g, "phi": phi, "seed": str(seed), "engine": "x"}
    r.update({k: str(v) for k, v in obs.items()})
    return r


def table(rows):
    out = {}
    for r in rows:
        out.setdefault(engine_demo.key(r), []).append(r)
    return out


def test_a_row_agrees_within_k_standard_deviations_of_the_difference():
    # 4 seeds at N/10 with P = 1 +- sd; the difference sd is sqrt(sd^2/10 + sd^2/4)
    ps = [0.9, 1.1, 0.9, 1.1]
    sd = math.sqrt(sum((p - 1.0) ** 2 for p in ps) / 3)
    s_diff = math.sqrt(sd ** 2 * 0.1 + sd ** 2 / 4)
    spread = table([state("3e-3", "0.66", k + 1, P=p) for k, p in enumerate(ps)])
    inside = 1.0 + 0.99 * engine_demo.K * s_diff
    outside = 1.0 + 1.01 * engine_demo.K * s_diff
    for x, verdict in ((inside, "agree"), (outside, "differ")):
        rows = engine_demo.compare(table([state("3e-3", "0.66", 1, P=x)]), {}, spread, 0.1)
        row = next(r for r in rows if r["observable"] == "P")
        assert row["verdict"] == verdict, (x, row)
        assert math.isclose(row["diff_in_sd"], abs(x - 1.0) / s_diff)
    # an observable the LAMMPS rows lack (B_branch before the merge) is not compared
    row = next(r for r in rows if r["observable"] == "B_branch")
    assert row["verdict"] == "not compared"


def test_a_partial_run_is_read_from_its_units_rows(tmp_path):
    rows = tmp_path / "units" / "gs3e-3_seed1" / "rows"
    rows.mkdir(parents=True)
    for phi, p in (("0.66", 1e-2), ("0.70", 2e-2)):
        with open(rows / f"phi{phi}.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=["gamma_s", "phi", "seed", "P"])
            w.writeheader()
            w.writerow({"gamma_s": "3e-3", "phi": phi, "seed": "1", "P": p})
    got = engine_demo.rows_by_state(str(tmp_path))
    assert sorted(got) == [(3e-3, 0.66), (3e-3, 0.7)]
    assert engine_demo.value(got[(3e-3, 0.7)][0], "P") == 2e-2
    assert engine_demo.value(got[(3e-3, 0.7)][0], "B_branch") != engine_demo.value(
        got[(3e-3, 0.7)][0], "B_branch")  # absent: NaN
