//! Voronoi cell volumes of the periodic cubic box and the statistics of the reduced volume
//! `V* = V / (L^3 / N)` (SPEC §3.4; the paper used voro++).
//!
//! The tessellation is built by `meshless_voronoi` (Ray et al., "Meshless Voronoi on the
//! GPU", ACM TOG 37 (2018)), which handles periodic cuboids and resolves degenerate
//! (co-spherical) generators such as crystal lattices with exact arithmetic.
//!
//! Volumes are measured in the unstrained box: the protocol measures after whole cycles,
//! where the Lees–Edwards strain is an integer (a lattice vector of the periodic box, so the
//! box is the plain cubic one). A strained box is rejected.

use glam::DVec3;
use meshless_voronoi::{Dimensionality, Voronoi};

use crate::engine::params::ParamError;
use crate::engine::space::{LeBox, Vec3};

/// Largest Lees–Edwards image shift `|gamma - round(gamma)| L` treated as zero strain.
/// A residual shift `s` moves the images seen across the `y` faces by `s`, which changes
/// the volumes of the cells there by about `s` times their face area (`~ d^2`), i.e. by a
/// relative `~ 1e-6` at most: far below the spread of `V*`, and above the strain a
/// sampled oscillation leaves after whole cycles (`gamma_0 omega dt`, `< 1e-8`).
pub const MAX_RESIDUAL_SHIFT: f64 = 1e-6;

/// Voronoi cell volume of every particle (same order as `pos`) in the periodic cubic box.
/// Positions may lie outside `[0, L)`; they are wrapped.
///
/// Errors: `gamma` not an integer (see [`MAX_RESIDUAL_SHIFT`]), a non-positive `L`, no
/// particles, or a non-finite position.
pub fn cell_volumes(pos: &[Vec3], bx: &LeBox) -> Result<Vec<f64>, ParamError> {
    let l = bx.l;
    if !(l.is_finite() && l > 0.0) {
        return Err(ParamError::new("L", l, "L > 0"));
    }
    let residual_shift = (bx.gamma - bx.gamma.round()).abs() * l;
    if residual_shift.is_nan() || residual_shift > MAX_RESIDUAL_SHIFT {
        return Err(ParamError::new(
            "gamma",
            bx.gamma,
            "an integer strain (|gamma - round(gamma)| L <= 1e-6): Voronoi volumes are \
             measured in the unstrained box, after whole cycles",
        ));
    }
    if pos.is_empty() {
        return Err(ParamError::new("N", 0, "N >= 1 particles"));
    }
    if let Some(i) = pos.iter().position(|p| !p.iter().all(|x| x.is_finite())) {
        return Err(ParamError::new(
            "pos",
            format!("slot {i}"),
            "finite positions",
        ));
    }
    let generators: Vec<DVec3> = pos
        .iter()
        .map(|&p| {
            let w = bx.wrap(p);
            DVec3::new(w.x, w.y, w.z)
        })
        .collect();
    let dim = Dimensionality::ThreeD;
    let vor = Voronoi::build(&generators, DVec3::ZERO, DVec3::splat(l), dim, true);
    Ok(vor.cells().iter().map(|c| c.volume()).collect())
}

/// Distribution of `V* = V / (L^3 / N)`.
#[derive(Debug, Clone, PartialEq)]
pub struct VoronoiStats {
    /// Centres of `n_bins` equal bins spanning `[min V*, max V*]` (widened to `1 ± 1e-6`
    /// times the value when all cells are equal).
    pub v_star_bin_centres: Vec<f64>,
    /// Probability density `p(V*)`: count / (N * bin width), so `sum pdf * width = 1`.
    pub pdf: Vec<f64>,
    /// Mean of `V*` (1 when the volumes tile the box).
    pub mean: f64,
    /// Variance of `V*` over the cells, `(1/N) sum (V* - mean)^2`.
    pub var: f64,
}

/// Histogram, mean and variance of the reduced volumes (SPEC §3.4) of `volumes` in a box
/// of side `l`. Errors: no volumes, `n_bins = 0`, non-positive `l`.
pub fn reduced_volume_stats(
    volumes: &[f64],
    l: f64,
    n_bins: usize,
) -> Result<VoronoiStats, ParamError> {
    let n = volumes.len();
    if n == 0 {
        return Err(ParamError::new("N", 0, "N >= 1 volumes"));
    }
    if n_bins == 0 {
        return Err(ParamError::new("n_bins", 0, "n_bins >= 1"));
    }
    if !(l.is_finite() && l > 0.0) {
        return Err(ParamError::new("L", l, "L > 0"));
    }
    let v_mean = l * l * l / n as f64;
    let vs: Vec<f64> = volumes.iter().map(|v| v / v_mean).collect();
    let mean = vs.iter().sum::<f64>() / n as f64;
    let var = vs.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n as f64;
    let (mut lo, mut hi) = vs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    if hi - lo <= 1e-12 * hi.abs() {
        (lo, hi) = (lo * (1.0 - 1e-6), hi * (1.0 + 1e-6));
    }
    let w = (hi - lo) / n_bins as f64;
    let mut counts = vec![0usize; n_bins];
    for v in &vs {
        counts[(((v - lo) / w) as usize).min(n_bins - 1)] += 1;
    }
    Ok(VoronoiStats {
        v_star_bin_centres: (0..n_bins).map(|k| lo + (k as f64 + 0.5) * w).collect(),
        pdf: counts.iter().map(|&c| c as f64 / (n as f64 * w)).collect(),
        mean,
        var,
    })
}
