"""The compression protocol (SPEC §3.2) in both codes from the same state: `wetjam compress`
against lammps/inputs/compress.lmp, the same dphi, t_th, test interval t_check_every and
velocity Verlet. Each step rescales the box and positions by (phi / (phi + dphi))^(1/3)
(LAMMPS about the box centre, wetjam about the origin: positions are compared relative to
the box corner), then runs damped MD until T < t_th, tested every t_check_every steps.

After the first step the positions must agree to round-off (1e-12); after every step the
two must have run the same number of MD steps (the same test of T ended each relaxation)
and hold the same bridges. Round-off grows where a relaxation is long (near marginal
rigidity, rattlers in flight): the step from which positions differ by more than 1e-8 is
reported, with the MD steps run until then. LAMMPS's data file of the first step is
imported into wetjam (`wetjam import-lammps`) and compared with Rust's first state.
"""

from __future__ import annotations

import numpy as np
import pytest

import wj
from conftest import export
from test_forces import law_vars

DPHI = 1e-3
T_TH = 1e-8
T_CHECK = 100
DT = 0.005
STEPS = 10
TOL = 1e-8
NAMES = ["dry_phi0.655", "wet_phi0.655"]


def read_data(path):
    """Positions relative to the box corner and velocities of a LAMMPS data file, by id."""
    lines = path.read_text().splitlines()
    n = int(next(ln.split()[0] for ln in lines if ln.endswith(" atoms")))
    lo = np.array([float(ln.split()[0]) for ln in lines
                   if ln.split()[-1:] in (["xhi"], ["yhi"], ["zhi"])])
    k = next(i for i, ln in enumerate(lines) if ln.startswith("Atoms"))
    a = np.array([lines[k + 2 + i].split()[:7] for i in range(n)], float)
    a = a[np.argsort(a[:, 0])]
    return a[:, 4:7] - lo


def run_rust(state, d):
    rows = wj.csv_rows(wj.wetjam("--threads", "1", "compress", state, "--steps", STEPS,
                                 "--dphi", DPHI, "--t-th", T_TH, "--t-check-every", T_CHECK,
                                 "--dt", DT, "--integrator", "verlet", "--out-prefix",
                                 d / "rust"))
    out = []
    for k, row in enumerate(rows, 1):
        st = wj.read_state(d / f"rust_{k}.state").sorted_by_id()
        out.append(dict(pos=st.pos, L=st.L, bridges=st.bridges, P=float(row["P"]),
                        md_steps=int(row["md_steps"])))
    return out


def run_lammps(state, d, st):
    data, bridges = export(state, d / "export")
    wj.lammps(wj.ROOT / "lammps" / "inputs" / "compress.lmp", d, data=data, bridges=bridges,
              nsteps=STEPS, dphi=wj.fmt(DPHI), T_th=wj.fmt(T_TH), t_check_every=T_CHECK,
              out="lmp", **law_vars(st))
    tab = np.loadtxt(d / "lmp.csv", comments="#", ndmin=2)
    steps = np.diff(np.concatenate([[0], tab[:, 7]])).astype(int)  # cumulative in the file
    return [dict(pos=read_data(d / f"lmp_{k}.data"), P=float(tab[k - 1, 1]),
                 md_steps=int(steps[k - 1]),
                 bridges=wj.read_bridges(d / f"lmp_{k}.bridges"))
            for k in range(1, STEPS + 1)]


@pytest.mark.parametrize("name", NAMES)
def test_compression_rust_vs_lammps(name, base_states):
    state = base_states[name]
    st = wj.read_state(state)
    d = wj.fresh_dir(wj.WORK / "compression" / name)
    r, lm = run_rust(state, d), run_lammps(state, d, st)
    dpos, dp, first = [], [], None
    for k, (a, b) in enumerate(zip(r, lm), 1):
        x = a["pos"] - b["pos"]
        x -= a["L"] * np.round(x / a["L"])
        dpos.append(float(np.abs(x).max()))
        dp.append(abs(a["P"] - b["P"]) / abs(b["P"]))
        apart = dpos[-1] > TOL or a["md_steps"] != b["md_steps"] or a["bridges"] != b["bridges"]
        if apart and first is None:
            first = k
    case = f"{name}, {STEPS} steps of dphi = {DPHI:g}"
    rs, ls = [a["md_steps"] for a in r], [b["md_steps"] for b in lm]
    # the first step: the same rescaling and relaxation, to round-off
    wj.record("compression", f"{case}: positions after the first step", "<= 1e-12",
              wj.e(dpos[0]), dpos[0] <= 1e-12, value=dpos[0])
    # later steps: round-off grows in the long relaxations near marginal rigidity (rattlers
    # in flight); where the two parted, and after how many MD steps, is reported
    at = int(np.cumsum(rs)[first - 1]) if first else None
    wj.record("compression", f"{case}: positions after every step, max", f"<= {TOL:.0e}",
              f"{wj.e(max(dpos))}" + (f", beyond {TOL:.0e} from step {first} (after {at} MD "
                                       "steps)" if first else ""),
              True, value=max(dpos), first_apart=first, per_step=dpos,
              uncounted="where round-off has grown, reported" if first else "")
    wj.record("compression", f"{case}: MD steps of every relaxation", "equal",
              f"{sum(rs)} / {sum(ls)} in all; {sum(x != y for x, y in zip(rs, ls))} of "
              f"{STEPS} differ", rs == ls, rust=rs, lammps=ls)
    wet = st.contact_params["gamma_s"] > 0
    if wet:
        nb = sum(len(a["bridges"] ^ b["bridges"]) for a, b in zip(r, lm))
        wj.record("compression", f"{case}: bridges after every step", "identical",
                  f"{len(r[-1]['bridges'])} / {len(lm[-1]['bridges'])} pairs at the end, "
                  f"{nb} differences over the steps", nb == 0)
    ok = wj.require("compression", f"{case}: tests of T per relaxation, fewest",
                    min(rs) // T_CHECK, 2, "each relaxation ran through several tests of T")
    if wet:
        b0 = st.bridges
        ok &= wj.require("compression", f"{case}: bridges formed", len(r[-1]["bridges"] - b0),
                         1, "bridges at the end that were not at the start (Rust)")
    # the road back from a file LAMMPS wrote itself (write_data; the box rescaled about its
    # centre, so its corner is not at 0): the first step's state imported into wetjam is
    # Rust's first state, and wetjam measures the same on both
    imp = d / "imported_1.state"
    wj.wetjam("import-lammps", d / "lmp_1.data", "--bridges", d / "lmp_1.bridges", "--like",
              state, "--out", imp)
    im = wj.read_state(imp).sorted_by_id()
    x = im.pos - r[0]["pos"]
    x -= r[0]["L"] * np.round(x / r[0]["L"])
    dr_i = float(np.abs(x).max())
    dl = abs(im.L - r[0]["L"]) / r[0]["L"]
    rel, same_counts, ev = wj.evaluate_pair(d / "rust_1.state", imp)
    ok_i = dr_i <= 1e-12 and dl <= 1e-12 and im.bridges == r[0]["bridges"] and rel <= 1e-9 \
        and same_counts
    wj.record("compression", f"{case}: LAMMPS's data file of the first step imported "
              "(`wetjam import-lammps`) vs Rust's state",
              "|dr|, |dL|/L <= 1e-12, bridges identical; `wetjam evaluate`: stress <= 1e-9 of "
              "P, counts equal",
              f"|dr| {wj.e(dr_i)}, |dL|/L {wj.e(dl)}, {len(im.bridges ^ r[0]['bridges'])} "
              f"bridges differ; stress {wj.e(rel)}, counts "
              + ("equal" if same_counts else f"differ ({ev})"), ok_i, value=dr_i)
    wj.record("compression_info", case, "", "", True, state=name, first_apart=first,
              md_steps=sum(rs), rust_steps=rs, per_step=dpos)
    assert ok, "a precondition is missing"
    assert dpos[0] <= 1e-12 and rs == ls, f"apart from step {first}"
    assert not wet or nb == 0, "bridges differ"
    assert ok_i, f"the imported LAMMPS state is not Rust's: |dr| {dr_i:.2e}, stress {rel:.2e}"
