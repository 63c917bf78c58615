"""The two-particle static force (paper Fig. 1): `wetjam force-curve` against LAMMPS.

LAMMPS evaluates many independent two-atom pairs at once (far apart in a large box), one
pair per overlap D: without bridges for the approach branch, with every pair bridged for
the separation branch (pairs beyond d_c rupture), which is the hysteresis of SPEC §2.
"""

from __future__ import annotations

import math

import numpy as np

import wj

GAMMA_S, THETA, V_B = 3e-3, 0.3490658503988659, 7.5e-11
SPACING = 3.0


def write_pairs(path, deltas):
    k = len(deltas)
    m = int(math.ceil(k ** (1 / 3)))
    L = SPACING * m
    dens = 6.0 / math.pi
    lines = ["two-atom pairs", "", f"{2 * k} atoms", "1 atom types", "",
             f"0 {L!r} xlo xhi", f"0 {L!r} ylo yhi", f"0 {L!r} zlo zhi", "0 0 0 xy xz yz", "",
             "Atoms # sphere", ""]
    for q, dl in enumerate(deltas):
        a, b, c = q % m, (q // m) % m, q // (m * m)
        x, y, z = SPACING * a + 0.5, SPACING * b + 1.0, SPACING * c + 1.0
        lines.append(f"{2 * q + 1} 1 1 {dens!r} {x!r} {y!r} {z!r}")
        lines.append(f"{2 * q + 2} 1 1 {dens!r} {float(x + (1.0 - dl))!r} {y!r} {z!r}")
    path.write_text("\n".join(lines) + "\n")


def lammps_curve(d, deltas, bridged, tag):
    data = d / f"{tag}.data"
    write_pairs(data, deltas)
    br = d / f"{tag}.bridges"
    br.write_text("".join(f"{2 * q + 1} {2 * q + 2}\n" for q in range(len(deltas)))
                  if bridged else "# none\n")
    wj.lammps(wj.OWN_INPUTS / "evaluate_full.lmp", d, data=data, bridges=br, gammadot="0.0",
              out=tag, gamma_s=wj.fmt(GAMMA_S), theta=wj.fmt(THETA), v_b=wj.fmt(V_B))
    dump = wj.read_dump(d / f"{tag}.dump")
    # force on the left atom of each pair is -F e_x (n_ij points from j to i, i.e. -x)
    return -dump["fx"][0::2]


def test_force_curve():
    d = wj.fresh_dir(wj.WORK / "force_curve")
    text = wj.wetjam("force-curve", "--gamma-s", GAMMA_S, "--theta", THETA, "--v-b", V_B,
                     "--samples", 400)
    rows = wj.csv_rows(text)
    D = np.array([float(r["D"]) for r in rows])
    F = np.array([float(r["F_static"]) for r in rows])
    sep = np.array([r["branch"] == "separation" for r in rows])
    cp = dict(k_n=1.0, gamma_s=GAMMA_S, theta=THETA, v_b=V_B, d_c=None, convention="paper")
    c = wj.law_constants(cp)
    # dense samples in the bridge tail in addition to Rust's
    tail = np.linspace(-1.5 * c["d_c"], -1e-7, 61)
    out = {}
    for tag, mask, br in (("approach", ~sep, False), ("separation", sep, True)):
        dl = np.concatenate([D[mask], tail])
        fl = lammps_curve(d, dl, br, tag)
        out[tag] = (dl, fl)
        np.savetxt(wj.WORK / f"force_curve_{tag}.csv",
                   np.stack([dl, fl, np.concatenate([F[mask], np.full(len(tail), np.nan)])],
                            axis=1), delimiter=",", header="D,F_lammps,F_rust", comments="")
    f0 = c["f0"]
    # Rust prints D and F with 10 significant digits: compare at that precision
    da = np.abs(out["approach"][1][: (~sep).sum()] - F[~sep])
    ds = np.abs(out["separation"][1][: sep.sum()] - F[sep])
    rel = float(max(da.max(), ds.max()) / f0)
    wj.record("force_curve", "F_static Rust vs LAMMPS, max |dF| / f0 at Rust's printed D "
              "(10 digits)", "<= 1e-06", wj.e(rel), rel <= 1e-6, value=rel)
    # LAMMPS against the float64 law on the dense tail samples
    lt = [np.max(np.abs(out[t][1][-len(tail):] - wj.static_force(tail, np.full(len(tail), b), cp)))
          for t, b in (("approach", False), ("separation", True))]
    rel2 = float(max(lt) / f0)
    wj.record("force_curve", "F_static LAMMPS vs the float64 law in the bridge tail, max |dF| / f0",
              "<= 1e-10", wj.e(rel2), rel2 <= 1e-10, value=rel2)
    assert rel <= 1e-6 and rel2 <= 1e-10
