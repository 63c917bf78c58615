"""Forces, stress tensor, contact counts and bridges of one evaluation: Rust against LAMMPS
(and both against the float64 oracle of oracle.py)."""

from __future__ import annotations

import numpy as np
import pytest

import oracle
import wj
from oracle import le_min_image
from conftest import export

TOL = 1e-10
NAMES = ["dry_phi0.655", "dry_phi0.700", "wet_phi0.655", "wet_phi0.700",
         "wet_phi0.655_sheared", "dry_phi0.700_sheared"]


def law_vars(st: wj.State) -> dict:
    cp = st.contact_params
    v = dict(gamma_s=wj.fmt(cp["gamma_s"]), xi_n=wj.fmt(cp["xi_n"]), theta=wj.fmt(cp["theta"]),
             v_b=wj.fmt(cp["v_b"]), convention=cp["convention"])
    assert cp["k_n"] == 1.0 and cp["d_c"] is None
    return v


def rust_eval(state, d):
    out = wj.csv_rows(wj.wetjam("evaluate", state, "--forces", d / "rust_forces.csv",
                                "--bridges", d / "rust.bridges"))[0]
    f = np.loadtxt(d / "rust_forces.csv", delimiter=",", skiprows=1)
    f = f[np.argsort(f[:, 0])]
    sig = np.array([[out["sxx"], out["sxy"], out["sxz"]],
                    [out["sxy"], out["syy"], out["syz"]],
                    [out["sxz"], out["syz"], out["szz"]]], dtype=float)
    return dict(force=f[:, 1:4], sigma=sig, P=float(out["P"]), n_con=int(out["n_con"]),
                n_plus=int(out["n_plus"]), n_minus=int(out["n_minus"]),
                n_bridges=int(out["bridges"]), energy=float(out["energy"]),
                bridges=wj.read_bridges(d / "rust.bridges"))


def lammps_eval(state, d, st, ranks=1):
    data, bridges = export(state, d / "export")
    wj.lammps(wj.OWN_INPUTS / "evaluate_full.lmp", d, ranks=ranks, data=data, bridges=bridges,
              gammadot=st.get("gammadot"), out="lmp", **law_vars(st))
    v = (d / "lmp.txt").read_text().split()
    p = np.array(v[1:7], dtype=float)  # pxx pyy pzz pxy pxz pyz = W/V
    sig = -np.array([[p[0], p[3], p[4]], [p[3], p[1], p[5]], [p[4], p[5], p[2]]])
    dump = wj.read_dump(d / "lmp.dump")
    return dict(force=np.stack([dump["fx"], dump["fy"], dump["fz"]], axis=1), sigma=sig,
                P=float(v[0]), n_bridges=int(v[7]), n_con=int(v[8]), n_plus=int(v[9]),
                n_minus=int(v[10]), energy=float(v[11]),
                bridges=wj.read_bridges(d / "lmp.bridges"))


# What each state must exercise for its rows to test what they claim (wj.require): every
# state has pairs across the Lees-Edwards boundary; the wet ones bridges and attractive
# contacts; the sheared wet one stretched bridges (some across the boundary) and bridges
# that the evaluation ruptures.
def require(name, o, gamma_s, group="forces"):
    ok = wj.require(group, f"{name}: pairs across the y boundary", o["crossing"], 50,
                    "pairs whose minimum image crosses the sheared boundary")
    if gamma_s > 0:
        ok &= wj.require(group, f"{name}: bridges", len(o["bridges"]), 1000, "bridges")
        ok &= wj.require(group, f"{name}: n_minus", o["n_minus"], 100,
                         "contacts pulled by their bridge (F_s < 0)")
    if name == "wet_phi0.655_sheared":
        for k, m in (("stretched", 20), ("stretched_crossing", 1), ("ruptured", 100)):
            ok &= wj.require(group, f"{name}: {k}", o[k], m,
                             {"stretched": "bridges past contact (D < 0)",
                              "stretched_crossing": "stretched bridges across the boundary",
                              "ruptured": "bridges the evaluation ruptures (D < -d_c)"}[k])
    return ok


@pytest.fixture(scope="module")
def all_states(base_states, derived_states):
    return {**base_states, **derived_states}


def compare(group, name, a, b, scale, la, lb):
    """Rows comparing evaluation `a` against `b`; returns the failures."""
    fails = []

    def row(q, tol, reached, ok, **kw):
        wj.record(group, f"{name}: {q}", tol, reached, ok, state=name, quantity=q,
                  uncounted=kw.pop("uncounted", ""), **kw)
        if not ok:
            fails.append(f"{name} {q}: {reached}")

    dF = np.sqrt(((a["force"] - b["force"]) ** 2).sum(axis=1))
    rel_i = float(np.max(dF / np.where(scale > 0, scale, 1.0)))
    fmax = float(np.max(np.sqrt((b["force"] ** 2).sum(axis=1))))
    row("forces, max_i |dF_i| / sum_j |terms of F_ij|", f"<= {TOL:.0e}", wj.e(rel_i), rel_i <= TOL,
        value=rel_i, abs_max=float(dF.max()), rel_to_max=float(dF.max() / fmax))
    rs = float(np.max(np.abs(a["sigma"] - b["sigma"])) / np.max(np.abs(b["sigma"])))
    row("stress tensor (6 comp.), max |d sigma_ab| / max |sigma_ab|", f"<= {TOL:.0e}",
        wj.e(rs), rs <= TOL, value=rs)
    rp = abs(a["P"] - b["P"]) / abs(b["P"])
    row("pressure P", f"<= {TOL:.0e}", wj.e(rp), rp <= TOL, value=rp)
    for k in ("n_con", "n_plus", "n_minus"):
        row(k, "equal", f"{a[k]} / {b[k]}", a[k] == b[k], uncounted=wj.zero_if(a[k], b[k]))
    same = a["bridges"] == b["bridges"]
    sym = len(a["bridges"] ^ b["bridges"])
    row("bridge set", "identical", f"{len(a['bridges'])} / {len(b['bridges'])} pairs, "
        f"{sym} differ", same, uncounted=wj.zero_if(a["bridges"], b["bridges"]))
    return fails


def forces_rows(group, name, state, ranks=1, require_fn=None):
    """One evaluation of `state` in Rust and in LAMMPS (on `ranks` ranks): the rows of
    `group` and its preconditions `require_fn(name, oracle's evaluation, gamma_s, group)`.
    Returns the failures, the oracle's evaluation, the state and Rust's evaluation."""
    d = wj.fresh_dir(wj.WORK / group / name)
    st = wj.read_state(state)
    r = rust_eval(state, d)
    lm = lammps_eval(state, d, st, ranks)
    o = oracle.evaluate(st)
    assert r["n_bridges"] == len(r["bridges"]) and lm["n_bridges"] == len(lm["bridges"])
    ok = (require_fn or require)(name, o, st.contact_params["gamma_s"], group)
    fails = [] if ok else ["a precondition"]
    fails += compare(group, name, r, lm, o["scale"], "Rust", "LAMMPS")
    if name == IMPORTED:
        fails += import_rows(group, name, state, st, d)
    return fails, o, st, r


# The state whose LAMMPS dump is imported back into wetjam (`wetjam import-lammps`): sheared,
# with stretched bridges across the boundary and lab-frame velocities.
IMPORTED = "wet_phi0.655_sheared"


def import_rows(group, name, state, st, d):
    """LAMMPS's dump of the evaluated state (written by LAMMPS: positions in its tilted cell,
    lab velocities) and its bridges imported into wetjam: the same particles as the state,
    and `wetjam evaluate` measures the same on both. Returns the failures."""
    imp = d / "imported.state"
    wj.wetjam("import-lammps", d / "lmp.dump", "--bridges", d / "lmp.bridges", "--like", state,
              "--out", imp)
    im, s0 = wj.read_state(imp).sorted_by_id(), st.sorted_by_id()
    dr = float(np.max(np.abs(le_min_image(im.pos - s0.pos, s0.L, s0.gamma)[0])))
    du = float(np.max(np.abs(im.vel - s0.vel)))
    rel, same_counts, ev = wj.evaluate_pair(state, imp)
    # bridges kept by LAMMPS's evaluation whose atoms are apart
    diam = np.array([float(sp[0]) for sp in im.species])[im.spc]
    pairs = np.array(sorted(im.bridges))
    sep = np.linalg.norm(le_min_image(im.pos[pairs[:, 0]] - im.pos[pairs[:, 1]], im.L,
                                      im.gamma)[0], axis=1) \
        - 0.5 * (diam[pairs[:, 0]] + diam[pairs[:, 1]])
    ok = wj.require(group, f"{name}: stretched bridges in the imported LAMMPS dump",
                    int(np.count_nonzero(sep > 0)), 10,
                    "bridges of LAMMPS's dump whose atoms are apart (s > 0)")
    passed = dr <= 1e-12 * s0.L and du <= 1e-12 and rel <= 1e-12 and same_counts
    wj.record(group, f"{name}: LAMMPS's dump imported (`wetjam import-lammps`) vs the state",
              "|dr| <= 1e-12 L, |du| <= 1e-12; `wetjam evaluate`: stress <= 1e-12 of P, "
              "counts equal",
              f"|dr| {wj.e(dr)}, |du| {wj.e(du)}; stress {wj.e(rel)}, counts "
              + ("equal" if same_counts else f"differ ({ev})"), passed, value=dr)
    fails = [] if ok else ["a precondition of the import"]
    return fails + ([] if passed else [f"{name}: the imported LAMMPS dump is not the state: "
                                      f"|dr| {dr:.2e}, |du| {du:.2e}, stress {rel:.2e}"])


@pytest.mark.parametrize("name", NAMES)
def test_forces_rust_vs_lammps(name, all_states):
    state = all_states[name]
    fails, o, st, r = forces_rows("forces", name, state)
    wj.record("forces_info", name, "", "", True, state=name, n=st.n, gamma=st.gamma,
              gammadot=float(st.get("gammadot")), gamma_s=st.contact_params["gamma_s"],
              n_con=o["n_con"], crossing=o["crossing"], stretched=o["stretched"],
              stretched_crossing=o["stretched_crossing"],
              ruptured=o["ruptured"], bridges=len(o["bridges"]), P=o["P"])
    fails += compare("forces_oracle", name, r, o, o["scale"], "Rust", "float64 oracle")
    assert not fails, "\n".join(fails)
