"""Coverage (report section 1c): one force evaluation and the quasi-static G at the paper's
strain step, Rust against LAMMPS, on states beyond the two of scene_ci.toml: every Gamma_s
of the paper (3e-4, 1.5e-3, 1.5e-2, 3e-2 here; 0 and 3e-3 in sections 1 and 3c), the
Willett convention, a bidisperse packing (diameters 1 and 1.4) and N = 3000 (conftest
COVERAGE)."""

from __future__ import annotations

import pytest

import wj
from conftest import COVERAGE
from test_forces import forces_rows
from test_quasistatic import LINEAR, qs_rows


def require(name, o, gamma_s, group):
    """Every state has pairs across the boundary; a wet one bridges on most contacts and
    some contacts its bridge pulls (F_s < 0)."""
    ok = wj.require(group, f"{name}: pairs across the y boundary", o["crossing"], 50,
                    "pairs whose minimum image crosses the sheared boundary")
    if gamma_s > 0:
        ok &= wj.require(group, f"{name}: bridges", len(o["bridges"]), o["n_con"] // 2,
                         "bridges (at least half the contacts)")
        ok &= wj.require(group, f"{name}: n_minus", o["n_minus"], 1,
                         "contacts pulled by their bridge (F_s < 0)")
    return ok


@pytest.mark.parametrize("name", list(COVERAGE))
def test_coverage_forces(name, coverage_states):
    fails, *_ = forces_rows("coverage", name, coverage_states[name], require_fn=require)
    assert not fails, "\n".join(fails)


@pytest.mark.parametrize("name", list(COVERAGE))
def test_coverage_quasistatic(name, coverage_states):
    fails = qs_rows("coverage", name, coverage_states[name], LINEAR)
    assert not fails, "\n".join(fails)
