"""validation/scaling.py: the power law it extrapolates with recovers a known exponent, and
the committed SCALING.md is what its inputs give (it cannot go stale)."""

from __future__ import annotations

import numpy as np

import scaling
import wj


def test_the_fit_recovers_a_known_exponent():
    rng = np.random.default_rng(5)
    ns = np.repeat([1e3, 3e3, 1e4], 5)
    its = 40.0 * ns ** 0.7 * np.exp(rng.normal(0.0, 0.05, ns.size))
    a, b, se = scaling.fit(ns, its)
    assert abs(b - 0.7) < 3 * se and se < 0.05
    assert abs(a - np.log(40.0)) < 0.5


def test_the_committed_report_is_what_its_inputs_give():
    assert (wj.VALIDATION / "SCALING.md").read_text() == scaling.report(), \
        "validation/SCALING.md is stale: run validation/.venv/bin/python validation/scaling.py"
