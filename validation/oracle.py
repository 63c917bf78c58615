"""An independent float64 evaluation of the contact law (SPEC §1-2) on all pairs, O(N^2).

Used for the normalisation of per-particle force differences (the sum of the magnitudes
of the pair forces on a particle: a relaxed packing has net forces many orders below its
contact forces, so a difference relative to the net force measures only cancellation) and
as a third opinion beside the two codes.
"""

from __future__ import annotations

import numpy as np

import wj


def le_min_image(d: np.ndarray, L: float, gamma: float) -> tuple[np.ndarray, np.ndarray]:
    """Displacements `d` (n, 3) to their Lees–Edwards minimum image (the image above shifted
    by gamma L in x), in place; returns them and the image index in y of each."""
    ny = np.round(d[:, 1] / L)
    d[:, 1] -= ny * L
    d[:, 0] -= ny * gamma * L
    d[:, 0] -= np.round(d[:, 0] / L) * L
    d[:, 2] -= np.round(d[:, 2] / L) * L
    return d, ny


def le_pairs(pos: np.ndarray, L: float, gamma: float, cutoff: float):
    """All pairs i < j within `cutoff` under Lees–Edwards minimum image.
    Returns i, j, r_ij (vectors, r_i - r_j), crossings ny (image index in y)."""
    n = len(pos)
    i, j = np.triu_indices(n, 1)
    d, ny = le_min_image(pos[i] - pos[j], L, gamma)
    r = np.sqrt((d * d).sum(axis=1))
    keep = r < cutoff
    return i[keep], j[keep], d[keep], ny[keep]


def evaluate(st: wj.State, damping=True) -> dict:
    """Forces (by id order of `st`), stress -W/V, counts and the updated bridge set."""
    st = st.sorted_by_id()
    cp = st.contact_params
    L, gamma = st.L, st.gamma
    gammadot = float(st.get("gammadot"))
    wet = cp["gamma_s"] > 0
    diam = np.array([float(st.species[k][0]) for k in st.spc])
    d_c = wj.law_constants(cp)["d_c"] if wet else 0.0
    i, j, d, ny = le_pairs(st.pos, L, gamma, diam.max() + d_c + 1e-12)
    r = np.sqrt((d * d).sum(axis=1))
    sigma_ij = 0.5 * (diam[i] + diam[j])
    keep = r < sigma_ij + d_c + 1e-12
    i, j, d, ny, r, sigma_ij = i[keep], j[keep], d[keep], ny[keep], r[keep], sigma_ij[keep]
    d_pair = 2.0 * diam[i] * diam[j] / (diam[i] + diam[j])  # 2 R* (SPEC §2)
    f0 = wj.law_constants(cp, d_pair)["f0"]
    n_ij = d / r[:, None]
    delta = sigma_ij - r
    old = np.array([(a, b) in st.bridges for a, b in zip(i, j)], dtype=bool)
    if wet:
        new = (delta >= 0.0) | (old & (-delta <= d_c))
    else:
        new = np.zeros_like(old)
    fs = wj.static_force(delta, new, cp, d_pair)
    # lab-frame relative velocity: peculiar difference plus the streaming difference
    dv = st.vel[i] - st.vel[j]
    dv[:, 0] += gammadot * d[:, 1]
    vn = (dv * n_ij).sum(axis=1)
    fd = np.where(delta >= 0.0, -cp["xi_n"] * vn, 0.0) if damping else np.zeros_like(fs)
    f = fs + fd
    fv = f[:, None] * n_ij
    n = st.n
    force = np.zeros((n, 3))
    np.add.at(force, i, fv)
    np.add.at(force, j, -fv)
    # the scale of a particle's force: the sum over its pairs of the terms each pair force
    # is made of (k_n D and f0 in a contact, f0 in the tail, the damping), so that a pair
    # whose k_n D - f0 cancels to nearly 0 contributes what its round-off is relative to
    term = np.maximum(np.abs(fs), np.where(delta >= 0.0, cp["k_n"] * delta, 0.0)
                      + np.where(new, f0, 0.0)) + np.abs(fd)
    mag = np.zeros(n)
    np.add.at(mag, i, term)
    np.add.at(mag, j, term)
    V = L ** 3
    W = np.einsum("ka,kb->ab", d, fv)
    sigma = -W / V
    nz = (fs != 0.0) | (fd != 0.0)
    return dict(
        force=force, scale=mag, sigma=sigma, P=np.trace(W) / (3 * V),
        n_con=int(nz.sum()), n_plus=int((fs > 0).sum()), n_minus=int((fs < 0).sum()),
        bridges={(int(a), int(b)) for a, b, k in zip(i, j, new) if k},
        crossing=int(((ny != 0) & nz).sum()),
        stretched=int((new & (delta < 0)).sum()),
        stretched_crossing=int((new & (delta < 0) & (ny != 0)).sum()),
        ruptured=len(st.bridges) - int((old & new).sum()),
    )
