"""The quasi-static shear modulus, the default measurement of G (`g_method =
"quasistatic"`), in both codes from the same states: `wetjam shear --method quasistatic`
(src/protocol/quasistatic.rs) against lammps/inputs/quasistatic.lmp (min_style fire to the
same max_i |F_i| < f_tol, change_box xy delta ... remap for the +/- strain steps). Bridges
form and break freely during every relaxation in both.

At the paper's strain step (1e-5) nothing rearranges and the two must agree: G to 1e-4
relative, P, N_con and the bridge sets of the three relaxed states exactly. At the larger
steps bridges form and break (a precondition: they must), and a strain step can cross a
rearrangement; where the two minimisers then reach different minima, the row says so, is
not counted as an agreement, and the case must show that both are minima (every relaxed
state of both codes below f_tol).
"""

from __future__ import annotations

import re

import numpy as np
import pytest

import wj
from conftest import export
from test_forces import law_vars

F_TOL = 1e-10
FIRE_DT = 0.05
G_TOL = 1e-4
SIDES = ("minus", "ref", "plus")
# (state, strain step): the paper's step on every state; larger steps where bridges form and
# break (wet) or where the dry packing may rearrange
CASES = [("dry_phi0.655", 1e-5), ("dry_phi0.700", 1e-5), ("wet_phi0.655", 1e-5),
         ("wet_phi0.700", 1e-5), ("wet_phi0.655", 3e-3), ("wet_phi0.700", 1e-2),
         ("dry_phi0.700", 1e-2), ("dry_phi0.655", 1e-2)]
LINEAR = 1e-5  # the step at which the two must reach the same minima


def run_rust(state, d, delta):
    row = wj.csv_rows(wj.wetjam("shear", state, "--method", "quasistatic", "--qs-strain", delta,
                                "--qs-f-tol", F_TOL, "--qs-fire-dt", FIRE_DT,
                                "--bridges", d / "rust"))[0]
    f = {k: float(v) for k, v in row.items() if k not in ("positive_definite", "linear_solver")}
    return dict(G=f["G"], P=f["P"], n_con=int(f["n_con"]),
                sigma={s: f[f"sigma_{'0' if s == 'ref' else s}"] for s in SIDES},
                max_force={s: f[f"max_force_{'0' if s == 'ref' else s}"] for s in SIDES},
                bridges={s: wj.read_bridges(d / f"rust_{s}.bridges") for s in SIDES})


def run_lammps(state, d, st, delta, ranks=1):
    data, bridges = export(state, d / "export")
    return run_lammps_files(data, bridges, d, st, delta, ranks)


def run_lammps_files(data, bridges, d, st, delta, ranks=1):
    """quasistatic.lmp on a LAMMPS data file and its bridges file (law of the state `st`)."""
    v = law_vars(st)
    v.pop("xi_n")  # the input relaxes without damping (the minima do not depend on it)
    wj.lammps(wj.ROOT / "lammps" / "inputs" / "quasistatic.lmp", d, ranks=ranks, data=data,
              bridges=bridges, delta=wj.fmt(delta), f_tol=wj.fmt(F_TOL),
              fire_dt=wj.fmt(FIRE_DT), out="lmp", **v)
    log = (d / "log.lammps").read_text()
    sides = {}
    for m in re.finditer(r"^QS_STATE side (\w+) iterations (\d+) max_force (\S+) sigma_xy "
                         r"(\S+) P (\S+) n_con (\d+) bridges (\d+)", log, re.M):
        sides[m.group(1)] = dict(max_force=float(m.group(3)), sigma=float(m.group(4)),
                                 P=float(m.group(5)), n_con=int(m.group(6)))
    g = re.search(r"^QS_RESULT G (\S+)", log, re.M)
    assert g and set(sides) == set(SIDES), "quasistatic.lmp did not finish:\n" + log[-2000:]
    return dict(G=float(g.group(1)), P=sides["ref"]["P"], n_con=sides["ref"]["n_con"],
                sigma={s: sides[s]["sigma"] for s in SIDES},
                max_force={s: sides[s]["max_force"] for s in SIDES},
                bridges={s: wj.read_bridges(d / f"lmp_{s}.bridges") for s in SIDES})


def qs_rows(group, name, state, delta, ranks=1):
    """Both codes' quasi-static G of `state` at the strain step `delta` (LAMMPS on `ranks`
    ranks): the rows and preconditions of `group`; returns the failures."""
    st = wj.read_state(state)
    d = wj.fresh_dir(wj.WORK / group / f"{name}_{delta:g}")
    r = run_rust(state, d, delta)
    lm = run_lammps(state, d, st, delta, ranks)
    case = f"{name}, strain step {delta:g}"
    fails = []

    def row(q, tol, reached, ok, **kw):
        wj.record(group, f"{case}: {q}", tol, reached, ok, state=name, delta=delta,
                  quantity=q, **kw)
        if not ok:
            fails.append(f"{q}: {reached}")

    # which sides reached the same minimum: the same bridges and the same stress (to what
    # G_TOL asks of G)
    scale = abs(lm["G"]) * delta
    same = {s: r["bridges"][s] == lm["bridges"][s]
            and abs(r["sigma"][s] - lm["sigma"][s]) <= G_TOL * scale for s in SIDES}
    apart = [s for s in SIDES if not same[s]]
    worst_f = max(max(r["max_force"].values()), max(lm["max_force"].values()))
    row("every relaxed state a minimum, max_i |F_i| of both codes", f"< {F_TOL:g}",
        wj.e(worst_f), worst_f < F_TOL, value=worst_f)
    rel = abs(r["G"] - lm["G"]) / abs(lm["G"])
    if apart and delta > LINEAR and same["ref"]:
        row("G", f"<= {G_TOL:g} relative, or different minima", f"{wj.e(rel)}: different "
            f"minima at {', '.join(apart)} (G {r['G']:.6g} Rust, {lm['G']:.6g} LAMMPS)",
            worst_f < F_TOL, value=rel, rust=r["G"], lammps=lm["G"], apart=apart,
            uncounted="different minima, both minima")
    else:
        row("G", f"<= {G_TOL:g} relative", wj.e(rel), rel <= G_TOL, value=rel, rust=r["G"],
            lammps=lm["G"], apart=apart)
    rp = abs(r["P"] - lm["P"]) / abs(lm["P"])
    row("P of the relaxed unstrained state", "<= 1e-08 relative", wj.e(rp), rp <= 1e-8,
        value=rp)
    row("N_con of the relaxed unstrained state", "equal", f"{r['n_con']} / {lm['n_con']}",
        r["n_con"] == lm["n_con"])
    for s in SIDES if st.contact_params["gamma_s"] > 0 else ():
        if s in apart and s != "ref" and delta > LINEAR:
            continue  # another minimum: its bridges need not agree
        nb = len(r["bridges"][s] ^ lm["bridges"][s])
        row(f"bridges at {s}", "identical", f"{len(r['bridges'][s])} / "
            f"{len(lm['bridges'][s])} pairs, {nb} differ", nb == 0,
            uncounted=wj.zero_if(r["bridges"][s], lm["bridges"][s]))
    formed = sum(len(r["bridges"][s] - r["bridges"]["ref"]) for s in ("minus", "plus"))
    broken = sum(len(r["bridges"]["ref"] - r["bridges"][s]) for s in ("minus", "plus"))
    wj.record(f"{group}_info", case, "", "", True, state=name, delta=delta, G_rust=r["G"],
              G_lammps=lm["G"], formed=formed, broken=broken, apart=apart,
              sigma_rust=[r["sigma"][s] for s in SIDES],
              sigma_lammps=[lm["sigma"][s] for s in SIDES])
    if st.contact_params["gamma_s"] > 0 and delta > LINEAR:
        ok = wj.require(group, f"{case}: bridges formed", formed, 1,
                        "bridges at -/+ strain not in the unstrained state (Rust)")
        ok &= wj.require(group, f"{case}: bridges broken", broken, 1,
                         "bridges of the unstrained state gone at -/+ strain (Rust)")
        if not ok:
            fails.append("a precondition is missing")
    if not (np.isfinite(r["G"]) and np.isfinite(lm["G"])):
        fails.append(f"G not finite: {r['G']} {lm['G']}")
    return fails


@pytest.mark.parametrize("name,delta", CASES, ids=[f"{n}-{d:g}" for n, d in CASES])
def test_quasistatic_rust_vs_lammps(name, delta, base_states):
    fails = qs_rows("quasistatic", name, base_states[name], delta)
    assert not fails, "\n".join(fails)
