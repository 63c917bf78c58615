"""Sheared trajectories (SPEC §1): steady Lees–Edwards shear of a wet jammed state at
gammadot = 1e-3 and 1e-2 for 2e4 steps of velocity Verlet in both codes
(`wetjam md --integrator verlet --gammadot R --save-every K`, validation/lammps/shear_md.lmp
with fix nve and fix wet/shear), compared at 10 intermediate times: positions (to the image
the tilt of that time gives), peculiar velocities and the bridge sets. Each saved time is a
restart in both codes (the force evaluated again with the full-step velocity). The LAMMPS
dump of the last time is imported into wetjam (`wetjam import-lammps`) and compared with
Rust's state there, and by `wetjam evaluate` on both.

Each case starts from a state that has been sheared at the same rate by Rust for a while
(so the flow is developed, and at 1e-2 so that the tilt runs over [-L/2, L/2] without a
flip), with bridges forming and breaking across the sheared boundary; those, the y-boundary
crossings and the neighbour-list rebuilds are preconditions."""

from __future__ import annotations

import re

import numpy as np
import pytest

import wj
from conftest import export
from oracle import le_min_image
from test_forces import law_vars

DT = 0.005
TOL_R = 1e-8  # positions, in d
TOL_U = 1e-8  # peculiar velocities, in d (m/k_n)^(-1/2)
# the stress of the imported state against Rust's, relative to P: positions within TOL_R
# move a contact force by k_n TOL_R against overlaps of ~1e-2 (k_n = 1)
TOL_EVAL = 1e-6
# name -> (gammadot, steps of the Rust preparation at that rate from the relaxed state,
# steps compared, steps between the times compared). At 1e-3 the run is 4e4 steps (strain
# 0.2): over 2e4 steps too few bridges break across the boundary of this N = 500 box.
CASES = {"wet_phi0.655_gd1e-3": (1e-3, 2_000, 40_000, 2_000),
         "wet_phi0.655_gd1e-2": (1e-2, 10_100, 20_000, 1_000)}


def across(pairs, pos, L):
    """The pairs of `pairs` whose two atoms lie on either side of the y boundary (their
    wrapped y differ by more than L / 2: the bond goes through the sheared boundary)."""
    y = np.mod(pos[:, 1], L)
    return {(i, j) for i, j in pairs if abs(y[i] - y[j]) > 0.5 * L}


def rust_frames(prep, d, rate, steps, every):
    out = d / "rust.state"
    wj.wetjam("md", prep, "--steps", steps, "--dt", DT, "--integrator", "verlet",
              "--gammadot", rate, "--save-every", every, "--out", out)
    return {k: wj.read_state(d / f"rust_{k}.state").sorted_by_id()
            for k in range(every, steps + 1, every)}


def lammps_frames(prep, d, st, rate, steps, every, ranks=1):
    data, bridges = export(prep, d / "export")
    wj.lammps(wj.OWN_INPUTS / "shear_md.lmp", d, ranks=ranks, data=data, bridges=bridges,
              gammadot=wj.fmt(rate), nsteps=steps, every=every, dt=wj.fmt(DT), out="lmp",
              **law_vars(st))
    builds = re.findall(r"Neighbor list builds = (\d+)", (d / "log.lammps").read_text())
    frames = {k: (wj.read_dump(d / f"lmp_{k}.dump"), wj.read_bridges(d / f"lmp_{k}.bridges"))
              for k in range(every, steps + 1, every)}
    return frames, sum(int(b) for b in builds)


def frame_diff(rs, dump, rate):
    """max |dr| (the Rust position moved to the LAMMPS one's image under the dump's tilt)
    and max |du| (LAMMPS's lab v_x less gammadot (y - ylo))."""
    L = rs.L
    (_, _, tilt), (ylo, _, _), _ = dump["bounds"]  # triclinic: xlo_bound xhi_bound xy
    x = np.stack([dump["x"], dump["y"], dump["z"]], axis=1)
    dr, _ = le_min_image(rs.pos - x, L, tilt / L)
    u = np.stack([dump["vx"] - rate * (dump["y"] - ylo), dump["vy"], dump["vz"]], axis=1)
    return float(np.max(np.abs(dr))), float(np.max(np.abs(rs.vel - u)))


def sheared_rows(g, name, base, d, ranks=1):
    """Case `name` of CASES from the relaxed state `base` (LAMMPS on `ranks` ranks): the
    rows and preconditions of group `g`; returns the failures."""
    rate, prep_steps, steps, every = CASES[name]
    prep = d / "prep.state"
    wj.wetjam("md", base, "--steps", prep_steps, "--dt", DT, "--integrator", "verlet",
              "--gammadot", rate, "--out", prep)
    st0 = wj.read_state(prep).sorted_by_id()
    rust = rust_frames(prep, d, rate, steps, every)
    lmp, builds = lammps_frames(prep, d, st0, rate, steps, every, ranks)
    L = st0.L
    worst_r = worst_u = 0.0
    n_diff = 0
    first_r = first_b = None
    formed_across = broken_across = formed = broken = 0
    crossings = 0
    prev_b, prev_pos = st0.bridges, st0.pos
    prev_iy = 0  # the exported data file has no image flags
    times = []
    for k, rs in rust.items():
        dump, bl = lmp[k]
        dr, du = frame_diff(rs, dump, rate)
        nb = len(rs.bridges ^ bl)
        times.append(dict(step=k, dr=dr, du=du, bridges_differ=nb))
        if dr > TOL_R and first_r is None:
            first_r = k
        if nb and first_b is None:
            first_b = k
        worst_r, worst_u, n_diff = max(worst_r, dr), max(worst_u, du), n_diff + nb
        new, gone = rs.bridges - prev_b, prev_b - rs.bridges
        formed, broken = formed + len(new), broken + len(gone)
        formed_across += len(across(new, rs.pos, L))
        broken_across += len(across(gone, prev_pos, L))
        crossings += int(np.count_nonzero(dump["iy"] != prev_iy))
        prev_b, prev_pos, prev_iy = rs.bridges, rs.pos, dump["iy"]
    nt = len(rust)
    strain = rate * steps * DT
    wj.record(g, f"{name}: max |dr| at {nt} times over {steps} steps (strain {strain:g})", f"<= {TOL_R:.0e}",
              wj.e(worst_r), worst_r <= TOL_R, value=worst_r, first_divergence=first_r,
              times=times, strain=strain, state=name)
    wj.record(g, f"{name}: max |du| (peculiar) at {nt} times", f"<= {TOL_U:.0e}",
              wj.e(worst_u), worst_u <= TOL_U, value=worst_u, state=name)
    wj.record(g, f"{name}: bridge sets at {nt} times", "identical",
              f"{n_diff} pairs differ over {nt} times ({formed} formed, {broken} broken "
              f"between them)", n_diff == 0, value=n_diff, first_divergence=first_b,
              state=name)
    # the road back: LAMMPS's dump of the last time imported into wetjam (a sheared box, a
    # flipped tilt, stretched bridges, atoms that crossed the boundaries) is Rust's state,
    # and wetjam measures the same on it
    last = max(rust)
    rs = rust[last]
    imp = d / "imported.state"
    wj.wetjam("import-lammps", d / f"lmp_{last}.dump", "--bridges", d / f"lmp_{last}.bridges",
              "--like", prep, "--gamma", rs.get("gamma"), "--gammadot", rate, "--out", imp)
    im = wj.read_state(imp).sorted_by_id()
    dr_i = float(np.max(np.abs(le_min_image(im.pos - rs.pos, L, rs.gamma)[0])))
    du_i = float(np.max(np.abs(im.vel - rs.vel)))
    nb_i = len(im.bridges ^ rs.bridges)
    ok_i = dr_i <= TOL_R and du_i <= TOL_U and nb_i == 0 and im.gamma == rs.gamma
    wj.record(g, f"{name}: LAMMPS's last dump imported (`wetjam import-lammps`) vs Rust's state",
              f"|dr| <= {TOL_R:.0e}, |du| <= {TOL_U:.0e}, bridges identical",
              f"|dr| {wj.e(dr_i)}, |du| {wj.e(du_i)}, {nb_i} bridges differ", ok_i, value=dr_i,
              state=name)
    rel, same_counts, (ev_rust, ev_imp) = wj.evaluate_pair(d / f"rust_{last}.state", imp)
    counts = {q: (ev_imp[q], ev_rust[q]) for q in wj.COUNTS}
    wj.record(g, f"{name}: `wetjam evaluate` of the imported state vs of Rust's: stress, counts",
              f"stress <= {TOL_EVAL:.0e} of P, counts equal",
              f"{wj.e(rel)}; n_con {counts['n_con'][0]}, bridges {counts['bridges'][0]} "
              + ("equal" if same_counts else f"differ: {counts}"),
              rel <= TOL_EVAL and same_counts, value=rel, state=name)
    ok = wj.require(g, f"{name}: bridges formed across the sheared boundary", formed_across, 10,
                    "bridges new at a time that join atoms on either side of y = 0")
    ok &= wj.require(g, f"{name}: bridges broken across the sheared boundary", broken_across, 10,
                     "bridges gone at a time that joined atoms on either side of y = 0")
    ok &= wj.require(g, f"{name}: y-boundary crossings", crossings, 10,
                     "atoms whose LAMMPS y image changed between two times")
    ok &= wj.require(g, f"{name}: neighbour-list rebuilds", builds, 10,
                     "LAMMPS neighbour-list builds over the run")
    fails = [] if ok else [f"{name}: a precondition is missing"]
    if not (ok_i and rel <= TOL_EVAL and same_counts):
        fails.append(f"{name}: the imported LAMMPS state is not Rust's: |dr| {dr_i:.2e}, "
                     f"|du| {du_i:.2e}, {nb_i} bridges differ, stress {rel:.2e}, {counts}")
    if not (worst_r <= TOL_R and worst_u <= TOL_U and n_diff == 0):
        fails.append(f"{name} parted: |dr| {worst_r:.2e} (first above {TOL_R:.0e} at step "
                     f"{first_r}), |du| {worst_u:.2e}, {n_diff} bridge differences (first at "
                     f"step {first_b})")
    return fails


@pytest.mark.parametrize("name", list(CASES))
def test_sheared_trajectory(name, base_states):
    d = wj.fresh_dir(wj.WORK / "sheared_trajectory" / name)
    fails = sheared_rows("sheared_trajectory", name, base_states["wet_phi0.655"], d)
    assert not fails, "\n".join(fails)
