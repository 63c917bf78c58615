"""Shared fixtures: the states every comparison starts from, made once per session.

`wetjam run` on the small scene `scene_ci.toml` (dry and wet, two jammed phi) gives the
relaxed states; `derived_states` adds sheared copies (affine strain, a shear rate for the
Lees–Edwards velocity jump, random velocities, stretched bridges) written in the state
format of src/io/state_file.rs.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import wj  # noqa: E402

SCENE = wj.VALIDATION / "scene_ci.toml"


def pytest_sessionstart(session):
    """Each session reports afresh: drop the rows of an earlier one."""
    import shutil

    shutil.rmtree(wj.RESULTS, ignore_errors=True)


def _run_scene() -> Path:
    out = wj.WORK / "run"
    stamp = out / "scene.used"
    text = SCENE.read_text()
    if (out / "summary.csv").exists() and stamp.exists() and stamp.read_text() == text:
        return out
    wj.fresh_dir(out)
    wj.wetjam("run", SCENE, "--out", out, "--quiet")
    stamp.write_text(text)
    return out


@pytest.fixture(scope="session")
def run_dir() -> Path:
    return _run_scene()


def unit_state(run_dir: Path, gamma_s: float, phi: float) -> Path:
    tag = {0.0: "gs0e0", 3e-3: "gs3e-3"}[gamma_s]  # Rust's `{:e}` of gamma_s
    d = run_dir / "states" / f"{tag}_seed1"
    return d / f"phi{phi:.5f}.state"


PHIS = (0.655, 0.70)


@pytest.fixture(scope="session")
def base_states(run_dir) -> dict[str, Path]:
    """name -> relaxed state (zero strain, zero velocities)."""
    out = {}
    for gs, tag in ((0.0, "dry"), (3e-3, "wet")):
        for phi in PHIS:
            p = unit_state(run_dir, gs, phi)
            assert p.exists(), f"missing state {p}"
            out[f"{tag}_phi{phi:.3f}"] = p
    return out


def shear_state(src: Path, dst: Path, gamma: float, gammadot: float, v_rms: float,
                seed: int, dilate: float = 0.0) -> Path:
    """An affinely strained copy of `src` (x += gamma y, y in [0, L)) with Lees–Edwards
    strain `gamma`, shear rate `gammadot`, random peculiar velocities of rms `v_rms` per
    component, and positions and box dilated by `1 + dilate`. Bridges are kept: the pairs
    pulled apart by less than d_c are stretched bridges; those pulled beyond d_c rupture at
    the next evaluation."""
    st = wj.read_state(src)
    L = st.L
    y = np.mod(st.pos[:, 1], L)
    st.pos = st.pos.copy()
    st.pos[:, 1] = y
    st.pos[:, 0] = st.pos[:, 0] + gamma * y
    rng = np.random.default_rng(seed)
    st.vel = rng.normal(0.0, v_rms, st.pos.shape)
    st.acc = np.zeros_like(st.acc)
    st.pos *= 1.0 + dilate
    st.set("box_l", wj.fmt(L * (1.0 + dilate)))
    st.set("gamma", wj.fmt(gamma))
    st.set("gammadot", wj.fmt(gammadot))
    st.set("history_valid", "0")
    wj.write_state(st, dst)
    return dst


def kick_state(src: Path, dst: Path, v_rms: float, seed: int) -> Path:
    """A copy of `src` with random peculiar velocities (zero strain)."""
    st = wj.read_state(src)
    rng = np.random.default_rng(seed)
    st.vel = rng.normal(0.0, v_rms, st.pos.shape)
    st.vel -= st.vel.mean(axis=0)
    st.acc = np.zeros_like(st.acc)
    st.set("history_valid", "0")
    wj.write_state(st, dst)
    return dst


@pytest.fixture(scope="session")
def derived_states(base_states) -> dict[str, Path]:
    d = wj.WORK / "states"
    d.mkdir(parents=True, exist_ok=True)
    return {
        # strain 0.02 and a dilation by 1.5 %: contacts pulled apart by less than d_c keep
        # a stretched bridge (about 30), those pulled farther rupture (about 300)
        "wet_phi0.655_sheared": shear_state(base_states["wet_phi0.655"],
                                            d / "wet_sheared.state", 2e-2, 1e-2, 1e-3, 11,
                                            dilate=0.015),
        # large strain: large overlaps, tilt 0.3 L, damping across the boundary
        "dry_phi0.700_sheared": shear_state(base_states["dry_phi0.700"],
                                            d / "dry_sheared.state", 0.3, 5e-2, 1e-3, 12),
    }


def export(state: Path, stem: Path) -> tuple[Path, Path]:
    """`wetjam export-lammps`; returns (data, bridges)."""
    stem.parent.mkdir(parents=True, exist_ok=True)
    wj.wetjam("export-lammps", state, "--out", stem)
    data = stem.with_suffix(".data")
    return data, stem.with_suffix(".bridges")


# Coverage (report section 1c): states beyond the two of scene_ci.toml, each a run of that
# scene with these overrides (one phi, 0.70; G by the quasi-static method), run side by
# side: every Gamma_s of the paper (at 3e-2 with the time step the preflight check
# accepts), the Willett convention, a bidisperse packing, and the paper's N = 3000.
COVERAGE_RUNS = {
    "gammas": ["contact.gamma_s=[3e-4, 1.5e-3, 1.5e-2, 3e-2]",
               "protocol.dt=[0.005, 0.005, 0.005, 2.4e-3]"],
    "willett": ["contact.gamma_s=[3e-3]", 'contact.convention="willett"'],
    "bidisperse": ["contact.gamma_s=[3e-3]", "system.diameters=[1.0, 1.4]",
                   "system.fractions=[0.5, 0.5]"],
    "n3000": ["contact.gamma_s=[3e-3]", "system.n=3000"],
}
COVERAGE_COMMON = ['shear.g_method="quasistatic"', "observe.gr=false", "observe.voronoi=false",
                   "observe.configs=false", "protocol.phi=[0.70]", "protocol.dphi=1e-2"]
# name -> (run, unit folder): the states section 1c compares
COVERAGE = {
    "gs3e-4_phi0.700": ("gammas", "gs3e-4_seed1"),
    "gs1.5e-3_phi0.700": ("gammas", "gs1.5e-3_seed1"),
    "gs1.5e-2_phi0.700": ("gammas", "gs1.5e-2_seed1"),
    "gs3e-2_phi0.700": ("gammas", "gs3e-2_seed1"),
    "willett_gs3e-3_phi0.700": ("willett", "gs3e-3_seed1"),
    "bidisperse_gs3e-3_phi0.700": ("bidisperse", "gs3e-3_seed1"),
    "n3000_gs3e-3_phi0.700": ("n3000", "gs3e-3_seed1"),
}


@pytest.fixture(scope="session")
def coverage_states() -> dict[str, Path]:
    import subprocess

    procs = {}
    for run, sets in COVERAGE_RUNS.items():
        out = wj.WORK / "coverage" / run
        stamp = out / "scene.used"
        args = [str(wj.wetjam_bin()), "--threads", "1", "run", str(SCENE), "--out", str(out),
                "--quiet"] + [x for kv in COVERAGE_COMMON + sets for x in ("--set", kv)]
        text = SCENE.read_text() + "\n".join(args[4:])
        if (out / "summary.csv").exists() and stamp.exists() and stamp.read_text() == text:
            continue
        wj.fresh_dir(out)
        procs[run] = (subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                       text=True), stamp, text)
    for run, (p, stamp, text) in procs.items():
        so, se = p.communicate()
        assert p.returncode == 0, f"coverage run {run} failed:\n{se[-3000:]}"
        stamp.write_text(text)
    out = {}
    for name, (run, unit) in COVERAGE.items():
        p = wj.WORK / "coverage" / run / "states" / unit / "phi0.70000.state"
        assert p.exists(), f"missing state {p}"
        out[name] = p
    return out
