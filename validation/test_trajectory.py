"""Trajectories: the same kicked jammed state, velocity Verlet with damping, 10^4 steps, in
both codes (`wetjam md --integrator verlet`, validation/lammps/md.lmp with fix nve).
Positions must agree to 1e-8 and the final bridge sets must be identical; when they do
not, the first step where they part is found by bisection and recorded."""

from __future__ import annotations

import numpy as np
import pytest

import wj
from conftest import export, kick_state
from test_forces import law_vars

STEPS = 10_000
DT = 0.005
TOL = 1e-8
CASES = {"wet_phi0.655": 2e-2, "dry_phi0.655": 2e-2}  # state -> rms kick per component


def final_rust(state, d, n):
    out = d / f"rust_{n}.state"
    wj.wetjam("md", state, "--steps", n, "--dt", DT, "--integrator", "verlet", "--out", out)
    st = wj.read_state(out).sorted_by_id()
    return st.pos, st.bridges


def final_lammps(state, d, st, n, ranks=1):
    data, bridges = export(state, d / "export")
    wj.lammps(wj.OWN_INPUTS / "md.lmp", d, ranks=ranks, data=data, bridges=bridges, nsteps=n,
              dt=wj.fmt(DT), out=f"lmp_{n}", **law_vars(st))
    dump = wj.read_dump(d / f"lmp_{n}.dump")
    pos = np.stack([dump["x"], dump["y"], dump["z"]], axis=1)
    return pos, wj.read_bridges(d / f"lmp_{n}.bridges")


def compare(state, d, st, n, ranks=1):
    pa, ba = final_rust(state, d, n)
    pb, bb = final_lammps(state, d, st, n, ranks)
    L = st.L
    dx = pa - pb
    dx -= L * np.round(dx / L)  # zero strain: plain periodic images
    return float(np.max(np.abs(dx))), len(ba ^ bb), ba, bb


def trajectory_rows(group, name, state, d, ranks=1):
    """Both codes from the kicked `state` for STEPS steps (LAMMPS on `ranks` ranks): the rows
    and preconditions of `group`; returns the failures."""
    st = wj.read_state(state).sorted_by_id()
    dpos, nb, ba, bb = compare(state, d, st, STEPS, ranks)
    b0 = st.bridges
    formed, broken = len(ba - b0), len(b0 - ba)
    first = None
    if dpos > TOL or nb:
        lo, hi = 0, STEPS  # lo agrees, hi does not
        while hi - lo > 1:
            mid = (lo + hi) // 2
            dm, nm, _, _ = compare(state, d, st, mid, ranks)
            if dm > TOL or nm:
                hi = mid
            else:
                lo = mid
        first = hi
    wj.record(group, f"{name}: max |dr| after {STEPS} steps", f"<= {TOL:.0e}",
              wj.e(dpos), dpos <= TOL, value=dpos, first_divergence=first, formed=formed,
              broken=broken, state=name)
    wj.record(group, f"{name}: bridge sets after {STEPS} steps", "identical",
              f"{len(ba)} / {len(bb)} pairs, {nb} differ (net {formed} formed, {broken} "
              f"broken since step 0)", nb == 0, value=nb, uncounted=wj.zero_if(ba, bb))
    ok = True
    if st.contact_params["gamma_s"] > 0:
        # the wet run must form and break bridges, or its bridge rows test nothing
        ok &= wj.require(group, f"{name}: bridges formed", formed, 10,
                         "bridges in the final set that were not in the first")
        ok &= wj.require(group, f"{name}: bridges broken", broken, 10,
                         "bridges of the first set gone from the final one")
    fails = [] if ok else ["a precondition is missing"]
    if dpos > TOL or nb:
        fails.append(f"first divergence at step {first}")
    return fails


@pytest.mark.parametrize("name", list(CASES))
def test_trajectory(name, base_states):
    d = wj.fresh_dir(wj.WORK / "trajectory" / name)
    state = kick_state(base_states[name], d / "kicked.state", CASES[name], 5)
    fails = trajectory_rows("trajectory", name, state, d)
    assert not fails, "\n".join(fails)
