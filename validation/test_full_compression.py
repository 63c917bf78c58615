"""The statistics of the full mode (validation/full_compression.py) on samples with known
answers: Holm's step-down correction, and the two-sample verdicts."""

from __future__ import annotations

import math

import numpy as np

from full_compression import compare, holm


def test_holm_matches_the_step_down_rule():
    # sorted p: 0.01, 0.02, 0.03, 0.5 -> 4*0.01, max(0.04, 3*0.02), max(., 2*0.03), 0.5
    adj = holm([0.03, 0.01, 0.5, 0.02])
    assert np.allclose(adj, [0.06, 0.04, 0.5, 0.06])
    assert holm([0.9, 0.8]) == [1.0, 1.0]  # 2 x 0.8 capped at 1, then monotone


def rows_of(a, b, q="G", phi=0.7):
    out = []
    for code, vals in (("rust", a), ("lammps", b)):
        for s, v in enumerate(vals, 1):
            out.append(dict(code=code, gamma_s=0.0, seed=s, phi=phi, quantity=q, value=v))
    return out


def test_identical_samples_are_the_same_and_shifted_ones_differ():
    rng = np.random.default_rng(3)
    a = rng.normal(1.0, 0.01, 8)
    same = compare(rows_of(a, a + 1e-12))
    assert same[0]["verdict"] == "same" and same[0]["seed_max_rel"] < 1e-10
    apart = compare(rows_of(a, a + 0.1))  # ten spreads apart: every rank test separates them
    assert apart[0]["verdict"] == "differ"
    assert math.isclose(apart[0]["mean_lammps"] - apart[0]["mean_rust"], 0.1, rel_tol=1e-9)


def test_rows_read_back_from_a_file_give_one_test_per_quantity(tmp_path):
    # phi_c rows carry phi = NaN; read back from a file each NaN is a new float that equals
    # nothing, and the grid phi of the two codes print differently (0.6049999999999998
    # against 0.605): neither may split a distribution into several rows or separate it
    from full_compression import read_rows, write_csv
    rows = []
    for code, pc in (("rust", 0.6049999999999998), ("lammps", 0.605)):
        for s in range(1, 9):
            rows.append(dict(protocol="fire", code=code, gamma_s=3e-3, seed=s, phi=math.nan,
                             quantity="phi_c", value=pc, seconds=1.0))
            rows.append(dict(protocol="fire", code=code, gamma_s=3e-3, seed=s, phi=0.62,
                             quantity="P", value=1e-3 * s, seconds=""))
    write_csv(tmp_path / "rows.csv", rows)
    tests = compare(read_rows(tmp_path / "rows.csv"))
    assert len(tests) == 2
    pc = next(t for t in tests if t["quantity"] == "phi_c")
    assert pc["n"] == 8 and pc["seed_max_abs"] == 0.0 and pc["verdict"] == "same"


def test_a_phi_c_the_protocol_cannot_measure_is_not_a_row():
    # the md protocol starts the wet units at 0.60, where they are rigid already
    rows = [dict(protocol="md", code=c, gamma_s=3e-3, seed=s, phi=math.nan, quantity="phi_c",
                 value=0.605) for c in ("rust", "lammps") for s in range(1, 9)]
    assert compare(rows) == []
