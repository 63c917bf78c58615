"""Structure: Voronoi volumes and g(r) of the Rust code against freud, g(r) of the dump
LAMMPS writes read with MDAnalysis, contact counts against a scipy cKDTree query."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.spatial import cKDTree

import wj
from conftest import PHIS, export
from test_forces import law_vars

NAMES = ["dry_phi0.655", "dry_phi0.700", "wet_phi0.655", "wet_phi0.700"]
GR_BINS, GR_RMAX = 130, 2.99  # as in scene_ci.toml


def unit_files(run_dir, name):
    tag = {"dry": "gs0e0", "wet": "gs3e-3"}[name[:3]]
    phi = float(name.split("phi")[1])
    stem = f"{tag}_seed1_phi{phi:.5f}"
    return (run_dir / "gr" / f"gr_{stem}.csv", run_dir / "voronoi" / f"voronoi_{stem}.csv")


def read_csv(p):
    return np.genfromtxt(p, delimiter=",", names=True)


def f32_system(st: wj.State):
    """freud's box is centred at the origin and stores float32."""
    import freud

    L = st.L
    pts = (np.mod(st.pos, L) - 0.5 * L).astype(np.float32)
    return freud.box.Box.cube(L), pts


def pair_distances(st: wj.State, r_max: float) -> np.ndarray:
    """All unordered pair distances below r_max, float64 (zero strain)."""
    L = st.L
    p = np.mod(st.pos, L)
    t = cKDTree(p, boxsize=L)
    ij = t.query_pairs(r_max, output_type="ndarray")
    d = p[ij[:, 0]] - p[ij[:, 1]]
    d -= L * np.round(d / L)
    return np.sqrt((d * d).sum(axis=1))


def edge_explained(st, counts_a, counts_b, eps):
    """True when every per-bin count difference (ordered pairs) is covered by pairs whose
    float64 distance lies within `eps` of one of that bin's edges."""
    r = pair_distances(st, GR_RMAX + 1.0)
    edges = np.arange(GR_BINS + 1) * (GR_RMAX / GR_BINS)
    near = np.zeros(GR_BINS, int)
    for k in range(GR_BINS):
        near[k] = int(np.sum(np.abs(r - edges[k]) < eps) + np.sum(np.abs(r - edges[k + 1]) < eps))
    diff = np.abs(np.asarray(counts_a, float) - np.asarray(counts_b, float))
    return bool(np.all(diff <= 2 * near)), int(diff.sum() // 2)


@pytest.mark.parametrize("name", NAMES)
def test_voronoi_freud(name, run_dir, base_states):
    import freud

    st = wj.read_state(base_states[name]).sorted_by_id()
    _, vfile = unit_files(run_dir, name)
    rv = read_csv(vfile)
    assert np.all(rv["id"] == np.arange(st.n))
    box, pts = f32_system(st)
    vor = freud.locality.Voronoi()
    vor.compute((box, pts))
    fv = np.asarray(vor.volumes, float)
    rel = float(np.max(np.abs(rv["volume"] - fv) / fv))
    V = st.L ** 3
    s_rust = abs(rv["volume"].sum() - V) / V
    s_freud = abs(fv.sum() - V) / V
    ok = rel <= 1e-5
    wj.record("structure", f"{name}: Voronoi volumes Rust vs freud (float32), max relative",
              "<= 1e-05", wj.e(rel), ok, value=rel)
    wj.record("structure", f"{name}: sum of Rust Voronoi volumes vs L^3, relative", "<= 1e-12",
              wj.e(s_rust), s_rust <= 1e-12, value=s_rust)
    wj.record("structure", f"{name}: sum of freud Voronoi volumes vs L^3, relative",
              "<= 1e-05", wj.e(s_freud), s_freud <= 1e-5, value=s_freud)
    assert ok and s_rust <= 1e-12 and s_freud <= 1e-5


@pytest.mark.parametrize("name", NAMES)
def test_gr_counts_freud(name, run_dir, base_states):
    import freud

    st = wj.read_state(base_states[name]).sorted_by_id()
    gfile, _ = unit_files(run_dir, name)
    rg = read_csv(gfile)
    assert len(rg) == GR_BINS and abs(rg["r_hi"][-1] - GR_RMAX) < 1e-12
    box, pts = f32_system(st)
    rdf = freud.density.RDF(bins=GR_BINS, r_max=GR_RMAX)
    rdf.compute(system=(box, pts))
    fc = np.asarray(rdf.bin_counts, float)
    dmax = float(np.max(np.abs(fc - rg["count"]))) / 2.0  # ordered -> unordered pairs
    ok = dmax <= 1.0 and fc.sum() == rg["count"].sum()
    wj.record("structure", f"{name}: g(r) counts per bin Rust vs freud, max |d| in pairs",
              "<= 1 pair per bin, same total", f"{dmax:g} (totals {int(rg['count'].sum())} / "
              f"{int(fc.sum())} ordered)", ok, value=dmax)
    assert ok


@pytest.mark.parametrize("name", NAMES)
def test_gr_mdanalysis_lammps_dump(name, run_dir, base_states, tmp_path_factory):
    import MDAnalysis as mda
    from MDAnalysis.analysis.rdf import InterRDF

    st = wj.read_state(base_states[name]).sorted_by_id()
    gfile, _ = unit_files(run_dir, name)
    rg = read_csv(gfile)
    # the dump LAMMPS itself writes after reading the exported state
    d = wj.fresh_dir(wj.WORK / "gr_lammps" / name)
    data, bridges = export(base_states[name], d / "export")
    wj.lammps(wj.OWN_INPUTS / "evaluate_full.lmp", d, data=data, bridges=bridges,
              gammadot="0.0", out="lmp", **law_vars(st))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        u = mda.Universe(str(d / "lmp.dump"), topology_format="LAMMPSDUMP", format="LAMMPSDUMP")
        rdf = InterRDF(u.atoms, u.atoms, nbins=GR_BINS, range=(0.0, GR_RMAX),
                       exclusion_block=(1, 1)).run()
    n = u.atoms.n_atoms
    g_mda = rdf.results.rdf * (n - 1) / n  # InterRDF normalises by N(N-1), Rust by N^2
    same = rdf.results.count == rg["count"]
    nz = same & (rg["g"] > 0)
    rel = float(np.max(np.abs(g_mda[nz] - rg["g"][nz]) / rg["g"][nz])) if nz.any() else 0.0
    # MDAnalysis keeps float32 coordinates and computes minimum-image distances in float32:
    # a distance of 2.5 is resolved to 2.4e-7 and the image arithmetic on coordinates up to
    # L adds a few 1e-6 (largest offset seen: 3.3e-6), so a pair within 1e-5 of a bin edge
    # can change bins
    eps = 1e-5
    explained, moved = edge_explained(st, rdf.results.count, rg["count"], eps)
    ok = rel <= 1e-6 and explained
    wj.record("structure",
              f"{name}: g(r) Rust vs MDAnalysis on the LAMMPS dump, max relative (bins with equal counts)",
              "<= 1e-06", wj.e(rel), rel <= 1e-6, value=rel)
    wj.record("structure",
              f"{name}: g(r) Rust vs MDAnalysis, pairs in other bins (float32 within {eps:.1e} of an edge)",
              "only pairs at a bin edge", f"{moved} pair(s), {'all' if explained else 'NOT all'} at an edge",
              explained, value=moved)
    if name == "wet_phi0.655" or name == "dry_phi0.655":
        np.savetxt(wj.WORK / f"gr_overlay_{name}.csv",
                   np.stack([rg["r"], rg["g"], g_mda, np.asarray(
                       freud_g(st), float)], axis=1), delimiter=",",
                   header="r,g_rust,g_mdanalysis_lammps,g_freud", comments="")
    assert ok


def freud_g(st):
    import freud

    box, pts = f32_system(st)
    rdf = freud.density.RDF(bins=GR_BINS, r_max=GR_RMAX)
    rdf.compute(system=(box, pts))
    return rdf.rdf


@pytest.mark.parametrize("name", NAMES)
def test_contact_counts_ckdtree(name, base_states):
    state = base_states[name]
    st = wj.read_state(state).sorted_by_id()
    rust = wj.csv_rows(wj.wetjam("evaluate", state, "--static"))[0]
    cp = st.contact_params
    c = wj.law_constants(cp)
    wet = cp["gamma_s"] > 0
    L = st.L
    p = np.mod(st.pos, L)
    t = cKDTree(p, boxsize=L)
    ij = t.query_pairs(1.0 + (c["d_c"] if wet else 0.0), output_type="ndarray")
    d = p[ij[:, 0]] - p[ij[:, 1]]
    d -= L * np.round(d / L)
    delta = 1.0 - np.sqrt((d * d).sum(axis=1))
    old = np.array([(min(a, b), max(a, b)) in st.bridges for a, b in ij], bool)
    new = (delta >= 0) | (old & (-delta <= c["d_c"])) if wet else np.zeros_like(old)
    fs = wj.static_force(delta, new, cp)
    ours = dict(n_con=int((fs != 0).sum()), n_plus=int((fs > 0).sum()),
                n_minus=int((fs < 0).sum()), bridges=int(new.sum()))
    fails = []
    for k, v in ours.items():
        ok = int(rust[k]) == v
        wj.record("structure", f"{name}: {k} Rust vs cKDTree float64 query", "equal",
                  f"{rust[k]} / {v}", ok, uncounted=wj.zero_if(int(rust[k]), v))
        if not ok:
            fails.append(k)
    assert not fails
