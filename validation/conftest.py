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
