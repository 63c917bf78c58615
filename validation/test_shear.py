"""Oscillatory shear (SPEC §3.3-3.4) in both codes from the same jammed states: G, G'', P.

Rust: `wetjam shear --integrator verlet` (velocity Verlet under shear). LAMMPS:
lammps/inputs/oscillate.lmp (fix wet/shear wiggle + fix nve + the d(gammadot)/dt force: step
for step the same map, the tilt and rate of each step set before its forces), its
sigma_xy series projected here with the trapezoid rule of src/measure/observe/modulus.rs over the
last cycle. Both use the same time step: Rust's, adjusted so that a cycle is a whole
number of steps.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

import wj
from test_forces import law_vars

GAMMA_0 = 1e-5
OMEGA = float(os.environ.get("WETJAM_VALIDATION_OMEGA", "0.05"))
N_CYC = int(os.environ.get("WETJAM_VALIDATION_NCYC", "3"))
DT = 0.005
TOL = 1e-6  # G, G'': the same discrete dynamics, apart by round-off grown over the run
TOL_P = 0.01  # P after the run (not counted: the static P of section 1 again)
NAMES = ["dry_phi0.655", "dry_phi0.700", "wet_phi0.655", "wet_phi0.700"]


def steps_per_cycle(omega, dt):
    return max(int(math.ceil(2 * math.pi / (omega * dt))), 8)


def fourier(t, s, omega, gamma_0):
    """(G', G'') by the trapezoid rule over samples spanning exactly one period."""
    ph = omega * t
    si, ci = s * np.sin(ph), s * np.cos(ph)
    h = np.diff(t)
    scale = omega / (math.pi * gamma_0)
    return (scale * float(np.sum(0.5 * h * (si[1:] + si[:-1]))),
            scale * float(np.sum(0.5 * h * (ci[1:] + ci[:-1]))))


def run_rust(state, d):
    out = wj.csv_rows(wj.wetjam("shear", state, "--gamma-0", GAMMA_0, "--omega", OMEGA,
                                "--n-cyc", N_CYC, "--dt", DT, "--integrator", "verlet",
                                "--series", d / "rust_series.csv"))[0]
    ser = np.loadtxt(d / "rust_series.csv", delimiter=",", skiprows=1)
    return dict(G=float(out["G"]), G_loss=float(out["G_loss"]), P=float(out["P"]),
                dt=float(out["dt_effective"]), t=ser[:, 0], s=ser[:, 1])


def run_lammps(state, d, st, dt, spc):
    from conftest import export

    data, bridges = export(state, d / "export")
    wj.lammps(wj.ROOT / "lammps" / "inputs" / "oscillate.lmp", d, data=data, bridges=bridges,
              gamma_0=wj.fmt(GAMMA_0), omega=wj.fmt(OMEGA), ncyc=N_CYC, nout=spc,
              dt=wj.fmt(dt), out="lmp", **law_vars(st))
    rows = np.loadtxt(d / "lmp.csv", comments="#")
    # fix print every step, from the set-up at step 0: row k is the end of step k
    assert len(rows) == N_CYC * spc + 1, (len(rows), N_CYC * spc + 1)
    last = rows[(N_CYC - 1) * spc:]  # steps (N-1) spc ... N spc
    t = np.arange(spc + 1) * dt
    G, Gl = fourier(t, last[:, 2], OMEGA, GAMMA_0)
    return dict(G=G, G_loss=Gl, P=float(rows[-1, 3]), t=t, s=last[:, 2],
                bridges=int(rows[-1, 4]))


@pytest.mark.parametrize("name", NAMES)
def test_shear_moduli(name, base_states):
    state = base_states[name]
    st = wj.read_state(state)
    d = wj.fresh_dir(wj.WORK / "shear" / name)
    spc = steps_per_cycle(OMEGA, DT)
    r = run_rust(state, d)
    assert abs(r["dt"] - 2 * math.pi / (OMEGA * spc)) < 1e-15
    lm = run_lammps(state, d, st, r["dt"], spc)
    # the Python projection reproduces Rust's on Rust's own series
    G_py, Gl_py = fourier(r["t"], r["s"], OMEGA, GAMMA_0)
    # (a check of this reimplementation: G'' is sensitive to the residual stress, ~50x the
    # oscillation, times the round-off of the sample times, so 1e-6 rather than 1e-12)
    self_rel = max(abs(G_py - r["G"]) / abs(r["G"]), abs(Gl_py - r["G_loss"]) / abs(r["G_loss"]))
    wj.record("shear_self", f"{name}: max of G, G'' relative", "<= 1e-06", wj.e(self_rel),
              self_rel <= 1e-6, value=self_rel)
    amp = GAMMA_0 * math.hypot(r["G"], r["G_loss"])
    n = min(len(r["s"]), len(lm["s"]))
    series = float(np.max(np.abs(r["s"][1:n] - lm["s"][1:n]))) / amp
    fails = []
    for q, a, b in (("G", r["G"], lm["G"]), ("G''", r["G_loss"], lm["G_loss"]),
                    ("P", r["P"], lm["P"])):
        rel = abs(a - b) / abs(b)
        tol = TOL_P if q == "P" else TOL
        ok = rel <= tol
        # P after the run: at gamma_0 = 1e-5 it is the static P of section 1 again
        wj.record("shear", f"{name}: {q}", f"<= {tol:g} relative", wj.e(rel), ok, state=name,
                  quantity=q, rust=a, lammps=b, value=rel,
                  uncounted="the static P again (section 1)" if q == "P" else "")
        if not ok:
            fails.append(f"{q}: Rust {a:.6e} LAMMPS {b:.6e} rel {rel:.2e}")
    wj.record("shear_info", name, "", "", True, state=name, phi=float(name.split("phi")[1][:5]),
              gamma_s=st.contact_params["gamma_s"], G_rust=r["G"], G_lammps=lm["G"],
              Gl_rust=r["G_loss"], Gl_lammps=lm["G_loss"], P_rust=r["P"], P_lammps=lm["P"],
              series_rel=series, omega=OMEGA, n_cyc=N_CYC, dt=r["dt"], spc=spc)
    assert not fails, "\n".join(fails)
