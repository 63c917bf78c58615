//! Pair correlation function (SPEC §3.4):
//! `g(r) = L^3 / N^2 < sum_i sum_{j != i} delta^3(r - r_ij) >`, binned in shells:
//! `g_k = L^3 / N^2 * C_k / V_k` with `C_k` the number of ordered pairs `(i, j)`, `i != j`,
//! with `r_lo,k <= |r_ij| < r_hi,k` (twice the unordered pairs) and
//! `V_k = 4 pi (r_hi,k^3 - r_lo,k^3) / 3`.
//!
//! With this `N^2` normalisation an ideal gas gives `g = (N - 1) / N`, not exactly 1.
//! Distances are Lees–Edwards minimum images (SPEC §1), found with a cell list in `O(N)`.

use std::f64::consts::PI;

use crate::engine::params::ParamError;
use crate::engine::space::{LeBox, Vec3};

/// A binned `g(r)`: bins `[r_lo[k], r_hi[k])` of equal width covering `[0, r_max)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Gr {
    pub r_lo: Vec<f64>,
    pub r_hi: Vec<f64>,
    /// Ordered pairs `i != j` per bin.
    pub counts: Vec<u64>,
    pub g: Vec<f64>,
}

impl Gr {
    /// Bin centres `(r_lo + r_hi) / 2`.
    pub fn r_mid(&self) -> Vec<f64> {
        self.r_lo
            .iter()
            .zip(&self.r_hi)
            .map(|(a, b)| 0.5 * (a + b))
            .collect()
    }
}

/// `g(r)` of the positions `pos` in the box `bx` (any strain) on `n_bins` bins up to `r_max`.
///
/// Errors: `N < 2`, `n_bins = 0`, or `r_max` outside `(0, L/2)` (beyond `L/2` a pair has
/// more than one image in range and the minimum image no longer counts them all).
pub fn pair_correlation(
    pos: &[Vec3],
    bx: &LeBox,
    r_max: f64,
    n_bins: usize,
) -> Result<Gr, ParamError> {
    let n = pos.len();
    let l = bx.l;
    if n < 2 {
        return Err(ParamError::new("N", n, "N >= 2 particles"));
    }
    if n_bins == 0 {
        return Err(ParamError::new("n_bins", n_bins, "n_bins >= 1"));
    }
    if !(r_max.is_finite() && r_max > 0.0 && r_max < 0.5 * l) {
        return Err(ParamError::new("r_max", r_max, "0 < r_max < L/2"));
    }
    let dr = r_max / n_bins as f64;
    let mut counts = vec![0u64; n_bins];
    let g_ref = bx.gamma_ref();
    let cells = CellList::new(pos, bx, r_max);
    for (c, members) in cells.members.iter().enumerate() {
        let near = cells.neighbours(c);
        for &i in members {
            for &cj in &near {
                for &j in &cells.members[cj] {
                    if j == i {
                        continue;
                    }
                    let (r, _) = bx.min_image(cells.wrapped[i] - cells.wrapped[j], g_ref);
                    let r = r.norm();
                    if r < r_max {
                        // r / dr < n_bins since r < r_max; min() guards the round-off at the edge
                        counts[((r / dr) as usize).min(n_bins - 1)] += 1;
                    }
                }
            }
        }
    }
    let r_lo: Vec<f64> = (0..n_bins).map(|k| k as f64 * dr).collect();
    let r_hi: Vec<f64> = (0..n_bins).map(|k| (k + 1) as f64 * dr).collect();
    let norm = bx.volume() / (n as f64 * n as f64);
    let g = (0..n_bins)
        .map(|k| {
            let shell = 4.0 * PI * (r_hi[k].powi(3) - r_lo[k].powi(3)) / 3.0;
            norm * counts[k] as f64 / shell
        })
        .collect();
    Ok(Gr {
        r_lo,
        r_hi,
        counts,
        g,
    })
}

/// Cubic cells of side `w = L / nc >= r_max` over the wrapped positions.
struct CellList {
    nc: usize,
    w: f64,
    /// `x` shift of the image above, relative to the integer strain `gamma_ref`.
    shift: f64,
    wrapped: Vec<Vec3>,
    members: Vec<Vec<usize>>,
}

impl CellList {
    fn new(pos: &[Vec3], bx: &LeBox, r_max: f64) -> Self {
        let n = pos.len();
        // at least r_max wide; no more cells than about one per particle
        let nc_range = ((bx.l / r_max).floor() as usize).max(1);
        let nc_count = ((n as f64).cbrt().ceil() as usize).max(1);
        let nc = nc_range.min(nc_count);
        let w = bx.l / nc as f64;
        let wrapped: Vec<Vec3> = pos.iter().map(|&p| bx.wrap(p)).collect();
        let mut members = vec![Vec::new(); nc * nc * nc];
        let idx = |x: f64| ((x / w) as usize).min(nc - 1);
        for (i, p) in wrapped.iter().enumerate() {
            members[(idx(p.x) * nc + idx(p.y)) * nc + idx(p.z)].push(i);
        }
        Self {
            nc,
            w,
            shift: bx.shift_rel(bx.gamma_ref()),
            wrapped,
            members,
        }
    }

    /// Distinct cells that can hold a partner within `w` of a particle in cell `c`.
    /// Across the `y` boundary the neighbouring row is displaced by `±shift` in `x`
    /// (Lees–Edwards, SPEC §1), so four `x` cells starting at `cx - 1 - ceil(±shift / w)`
    /// are scanned there instead of three.
    fn neighbours(&self, c: usize) -> Vec<usize> {
        let nc = self.nc as i64;
        let (cx, cy, cz) = (c as i64 / (nc * nc), (c as i64 / nc) % nc, c as i64 % nc);
        let mut out = Vec::with_capacity(36);
        for dy in -1..=1 {
            let y = cy + dy;
            // a partner in the row above the top sits at x_j + shift; below the bottom, x_j - shift
            let s = if y >= nc {
                self.shift
            } else if y < 0 {
                -self.shift
            } else {
                0.0
            };
            let (x_lo, x_hi) = if s == 0.0 {
                (cx - 1, cx + 1)
            } else {
                // x_j in (x_i - s - w, x_i - s + w) with x_i in [cx w, (cx + 1) w)
                let k = (-s / self.w).floor() as i64;
                (cx - 1 + k, cx + 2 + k)
            };
            for x in x_lo..=x_hi {
                for dz in -1..=1 {
                    let (xw, yw, zw) =
                        (x.rem_euclid(nc), y.rem_euclid(nc), (cz + dz).rem_euclid(nc));
                    out.push(((xw * nc + yw) * nc + zw) as usize);
                }
            }
        }
        out.sort_unstable();
        out.dedup();
        out
    }
}
