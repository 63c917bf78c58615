"""LAMMPS on 2 MPI ranks against Rust (report section 6): one force evaluation of the
sheared wet state (stretched bridges across the boundary, bridges ruptured) and of the
Gamma_s = 3e-2 state, the trajectory of the kicked wet state, the sheared trajectory at
gammadot = 1e-2 (fix wet/shear sets the tilt of every rank's box), and the quasi-static G with
bridges forming and breaking. Atoms and their bridge histories migrate between the ranks
(lammps/README.md)."""

from __future__ import annotations

import wj
from conftest import kick_state
from test_forces import forces_rows
from test_quasistatic import qs_rows
from test_sheared_trajectory import sheared_rows
from test_trajectory import CASES, trajectory_rows

RANKS = 2


def test_mpi_forces(base_states, derived_states, coverage_states):
    states = {"wet_phi0.655_sheared": derived_states["wet_phi0.655_sheared"],
              "gs3e-2_phi0.700": coverage_states["gs3e-2_phi0.700"]}
    fails = []
    for name, state in states.items():
        f, *_ = forces_rows("mpi", name, state, ranks=RANKS)
        fails += f
    assert not fails, "\n".join(fails)


def test_mpi_trajectory(base_states):
    name = "wet_phi0.655"
    d = wj.fresh_dir(wj.WORK / "mpi" / "trajectory")
    state = kick_state(base_states[name], d / "kicked.state", CASES[name], 5)
    fails = trajectory_rows("mpi", name, state, d, ranks=RANKS)
    assert not fails, "\n".join(fails)


def test_mpi_sheared_trajectory(base_states):
    name = "wet_phi0.655_gd1e-2"
    d = wj.fresh_dir(wj.WORK / "mpi" / "sheared_trajectory")
    fails = sheared_rows("mpi", name, base_states["wet_phi0.655"], d, ranks=RANKS)
    assert not fails, "\n".join(fails)


def test_mpi_quasistatic(base_states):
    fails = qs_rows("mpi", "wet_phi0.700", base_states["wet_phi0.700"], 1e-2, ranks=RANKS)
    assert not fails, "\n".join(fails)
