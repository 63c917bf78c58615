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
