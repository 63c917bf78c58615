//! `wetjam paper-report`: the statements of Yoshii & Otsuki, "Mechanical and geometrical
//! properties of jammed wet granular materials", tested one by one against a finished run
//! folder of `wetjam run` (SPEC §5 lists them).
//!
//! | id | statement | paper |
//! | --- | --- | --- |
//! | 1 | `phi_c` decreases as `Gamma_s` increases | App. A, Fig. A1 |
//! | 2 | dry `G(phi)` has no inflection point | Sect. 3, Fig. 2 |
//! | 3 | wet `G(phi)` has two, the upper one at `phi ≈ 0.63` for every `Gamma_s` | Sect. 3, Fig. 2 |
//! | 4 | `P > 0` and close to 0 near `phi_c` | Sect. 3, Fig. 3 (inset) |
//! | 5 | for `phi > 0.65`, `P` hardly depends on `Gamma_s` | Sect. 3, Fig. 3 |
//! | 6, 6b | wet `B(phi)` non-monotonic, rising sharply towards `phi_c`; dry not (`B`, `B_linear`) | Sect. 3, Fig. 4 |
//! | 7 | `Z − Z_iso` has two inflections at about those of `G` (wet) | Sect. 4.1, Fig. 5 |
//! | 8 | the first peak of `g(r)` moves from `d` (dry) to `d − delta_0` (wet) near `phi_c` | Sect. 4.2, Fig. 6 |
//! | 9 | `Psi_+ → 1` at high `phi`, `Psi_± → 0.5` as `phi → phi_c` (wet) | Sect. 4.2, Fig. 7 |
//! | 10 | dry `p(V*)` nearly independent of `phi`; wet broadens, peak to lower `V*` | Sect. 4.3, Fig. 8 |
//! | 11 | `Var(V*)` of all `Gamma_s` on one curve, rising below `phi ≈ 0.63` | Sect. 4.3, Fig. 9 |
//! | 12a–c | dry `G ~ P^(1/2)`, `G ~ Z − Z_iso`; broken for wet near `phi_c` | App. B, Figs. B1, B2 |
//! | 13a–d | dry against O'Hern et al. 2003: `phi_c ≈ 0.64`, `P ~ Δphi`, `G, Z − Z_iso ~ Δphi^(1/2)` | SPEC §5 |
//!
//! Data: the seed-level rows of `summary.csv` (columns found by name) and the per-state
//! tables `gr/gr_<unit>_<phi>.csv` and `voronoi/pdf_<unit>_<phi>.csv`. Curves are seed means
//! at each `phi`; `phi_c` and the states used for inflections are chosen as `run.rs`'s
//! `finalize` chooses them ([`phi_c_stable`] of the seed-mean `G`, else the plain threshold;
//! inflections from one state below `phi_c` to the top).
//!
//! Uncertainty: a bootstrap over seeds. A resample draws as many seed ids as the run has,
//! with replacement, jointly for every `Gamma_s` (a seed names the same initial
//! configuration at every `Gamma_s`); every statistic is recomputed from the resampled
//! seed-mean curves. The states a statistic looks at (the first state at or above `phi_c`,
//! the top state) are those of the full data; `phi_c` itself (claims 1, 13) and the
//! inflections are recomputed per resample. Verdicts use the two-sided 95 % bootstrap
//! interval (percentiles 2.5 and 97.5): `reproduced` when the interval and the point
//! estimate lie inside the claimed range, `not reproduced` when the interval lies outside
//! it, `not resolved at this N` otherwise, when the statistic is undefined in more than 5 %
//! of the resamples, or when the data cannot decide (fewer than 2 seeds, `phi_c` not
//! bracketed, too few states, a required `Gamma_s` or file missing). Counting statistics
//! (inflections) use the share of resamples: at least 97.5 % with the claimed outcome (and
//! the point estimate) to reproduce, at most 2.5 % to fail. A claim over several
//! `Gamma_s` or parts is reproduced when every part is, not reproduced when any part is.

use std::collections::{BTreeMap, BTreeSet};
use std::error::Error;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::engine::params::{ContactParams, Convention};
use crate::engine::rng::Rng;
use crate::io::atomic_write;
use crate::io::table::{f, Table};
use crate::measure::observe::curves::{
    bulk_modulus, inflections, mean_stderr, phi_c, phi_c_bracketed, phi_c_stable,
};
use crate::scene::{phi_tag, Unit};

type Res<T> = Result<T, Box<dyn Error>>;

/// `Z_iso` of frictionless spheres in 3D (SPEC §3.4).
pub const Z_ISO: f64 = 6.0;

/// Share of resamples in which a statistic must be defined for any decision.
pub const MIN_DEFINED: f64 = 0.95;

/// Lower and upper percentiles of the deciding interval (two-sided 95 %).
pub const Q_LO: f64 = 0.025;
pub const Q_HI: f64 = 0.975;

// ---------------------------------------------------------------------------------------
// verdicts, intervals, shares

/// The three verdicts of `claims.csv`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    Reproduced,
    NotReproduced,
    NotResolved,
}

impl Verdict {
    /// Every verdict as written in `claims.csv`.
    pub const NAMES: [&'static str; 3] = ["reproduced", "not reproduced", "not resolved at this N"];

    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Reproduced => Self::NAMES[0],
            Verdict::NotReproduced => Self::NAMES[1],
            Verdict::NotResolved => Self::NAMES[2],
        }
    }
}

/// Reproduced when every part is, not reproduced when any part is, else not resolved.
/// No parts: not resolved.
pub fn combine(parts: &[Verdict]) -> Verdict {
    if parts.is_empty() {
        Verdict::NotResolved
    } else if parts.contains(&Verdict::NotReproduced) {
        Verdict::NotReproduced
    } else if parts.iter().all(|v| *v == Verdict::Reproduced) {
        Verdict::Reproduced
    } else {
        Verdict::NotResolved
    }
}

/// Percentile `q` in `[0, 1]` of sorted values, linear between order statistics
/// (Hyndman–Fan type 7). NaN for no values.
pub fn percentile(sorted: &[f64], q: f64) -> f64 {
    let n = sorted.len();
    if n == 0 {
        return f64::NAN;
    }
    let h = q.clamp(0.0, 1.0) * (n - 1) as f64;
    let k = h.floor() as usize;
    if k + 1 >= n {
        return sorted[n - 1];
    }
    sorted[k] + (h - k as f64) * (sorted[k + 1] - sorted[k])
}

/// A point estimate with its bootstrap distribution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    pub point: f64,
    pub mean: f64,
    /// Percentiles 2.5 and 97.5 (the deciding interval).
    pub lo: f64,
    pub hi: f64,
    /// Percentiles 16 and 84.
    pub p16: f64,
    pub p84: f64,
    /// Resamples in which the statistic was defined (finite), of `total`.
    pub defined: usize,
    pub total: usize,
}

impl Interval {
    pub fn new(point: f64, samples: &[Option<f64>]) -> Interval {
        let mut v: Vec<f64> = samples
            .iter()
            .flatten()
            .copied()
            .filter(|x| x.is_finite())
            .collect();
        v.sort_by(f64::total_cmp);
        let mean = if v.is_empty() {
            f64::NAN
        } else {
            v.iter().sum::<f64>() / v.len() as f64
        };
        Interval {
            point,
            mean,
            lo: percentile(&v, Q_LO),
            hi: percentile(&v, Q_HI),
            p16: percentile(&v, 0.16),
            p84: percentile(&v, 0.84),
            defined: v.len(),
            total: samples.len(),
        }
    }

    fn decidable(&self) -> bool {
        self.point.is_finite()
            && self.total > 0
            && self.defined as f64 >= MIN_DEFINED * self.total as f64
    }

    /// The claim `a <= x <= b` (use infinities for one-sided claims).
    pub fn verdict_in(&self, a: f64, b: f64) -> Verdict {
        if !self.decidable() {
            Verdict::NotResolved
        } else if self.lo >= a && self.hi <= b && self.point >= a && self.point <= b {
            Verdict::Reproduced
        } else if self.hi < a || self.lo > b {
            Verdict::NotReproduced
        } else {
            Verdict::NotResolved
        }
    }

    /// The claim `x < a or x > b`.
    pub fn verdict_outside(&self, a: f64, b: f64) -> Verdict {
        if !self.decidable() {
            Verdict::NotResolved
        } else if (self.hi < a && self.point < a) || (self.lo > b && self.point > b) {
            Verdict::Reproduced
        } else if self.lo >= a && self.hi <= b {
            Verdict::NotReproduced
        } else {
            Verdict::NotResolved
        }
    }

    /// The interval widened to contain `point ± half` (a fit's own standard error).
    pub fn widen(mut self, half: f64) -> Interval {
        if half.is_finite() {
            self.lo = self.lo.min(self.point - half);
            self.hi = self.hi.max(self.point + half);
        }
        self
    }

    /// "[lo, hi]" with 3 significant digits.
    pub fn text(&self) -> String {
        format!("[{}, {}]", g3(self.lo), g3(self.hi))
    }
}

/// The share of resamples with some outcome, and the outcome of the full data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Share {
    pub point: Option<bool>,
    pub share: f64,
    pub defined: usize,
    pub total: usize,
}

impl Share {
    pub fn new(point: Option<bool>, samples: &[Option<bool>]) -> Share {
        let defined = samples.iter().flatten().count();
        let yes = samples.iter().flatten().filter(|b| **b).count();
        Share {
            point,
            share: if defined > 0 {
                yes as f64 / defined as f64
            } else {
                f64::NAN
            },
            defined,
            total: samples.len(),
        }
    }

    /// Reproduced: the point estimate has the outcome and at least 97.5 % of the resamples
    /// do; not reproduced: the point estimate lacks it and at most 2.5 % have it.
    pub fn verdict(&self) -> Verdict {
        let Some(p) = self.point else {
            return Verdict::NotResolved;
        };
        if self.total == 0 || (self.defined as f64) < MIN_DEFINED * self.total as f64 {
            return Verdict::NotResolved;
        }
        if p && self.share >= Q_HI {
            Verdict::Reproduced
        } else if !p && self.share <= Q_LO {
            Verdict::NotReproduced
        } else {
            Verdict::NotResolved
        }
    }

    pub fn text(&self) -> String {
        format!("{:.1} % of {} resamples", 100.0 * self.share, self.defined)
    }
}

// ---------------------------------------------------------------------------------------
// bootstrap over seeds

/// Resamples of `n_seeds` seeds with replacement: each is the count of every seed.
#[derive(Debug, Clone, PartialEq)]
pub struct Boot {
    pub n_seeds: usize,
    pub samples: Vec<Vec<usize>>,
}

impl Boot {
    /// `b` resamples drawn with the in-tree generator seeded by `seed` (deterministic).
    pub fn new(n_seeds: usize, b: usize, seed: u64) -> Boot {
        let mut rng = Rng::new(seed);
        if n_seeds == 0 {
            return Boot {
                n_seeds,
                samples: vec![Vec::new(); b],
            };
        }
        let samples = (0..b)
            .map(|_| {
                let mut c = vec![0usize; n_seeds];
                for _ in 0..n_seeds {
                    let k = ((rng.uniform() * n_seeds as f64) as usize).min(n_seeds - 1);
                    c[k] += 1;
                }
                c
            })
            .collect();
        Boot { n_seeds, samples }
    }

    /// Every seed once (the full data).
    pub fn point(&self) -> Vec<usize> {
        vec![1; self.n_seeds]
    }

    /// A statistic on the full data and on every resample.
    pub fn eval<T>(&self, f: impl Fn(&[usize]) -> Option<T>) -> (Option<T>, Vec<Option<T>>) {
        (
            f(&self.point()),
            self.samples.iter().map(|w| f(w)).collect(),
        )
    }

    /// Bootstrap of a scalar statistic.
    pub fn interval(&self, f: impl Fn(&[usize]) -> Option<f64>) -> Interval {
        let (p, s) = self.eval(f);
        Interval::new(p.unwrap_or(f64::NAN), &s)
    }

    /// Bootstrap of an outcome.
    pub fn share(&self, f: impl Fn(&[usize]) -> Option<bool>) -> Share {
        let (p, s) = self.eval(f);
        Share::new(p, &s)
    }
}

/// Weighted mean with weights `w` (counts); `None` if no weight falls on a finite value.
pub fn weighted_mean(values: &[f64], w: &[usize]) -> Option<f64> {
    let (mut s, mut n) = (0.0, 0usize);
    for (v, &c) in values.iter().zip(w) {
        if c > 0 && v.is_finite() {
            s += c as f64 * v;
            n += c;
        }
    }
    (n > 0).then(|| s / n as f64)
}

// ---------------------------------------------------------------------------------------
// curves, fits, peaks

/// `phi_c` of a (seed-mean) `G` curve as `run.rs`'s `finalize` takes it (SPEC §3.4):
/// [`phi_c_stable`], else the plain threshold [`phi_c`].
pub fn phi_c_of_curve(phi: &[f64], g: &[f64], g_th: f64) -> Option<f64> {
    phi_c_stable(phi, g, g_th).or_else(|| phi_c(phi, g, g_th))
}

/// Index of the first state at or above `pc`.
pub fn first_at_or_above(phi: &[f64], pc: f64) -> Option<usize> {
    phi.iter().position(|&x| x >= pc)
}

/// Inflection points of `y(phi)` as `finalize` finds them (SPEC §3.4, paper Sect. 3):
/// `phi_c` of `g` by [`phi_c_of_curve`], then [`inflections`] over the states from one
/// below `phi_c` (or from where the grid is as fine as `h`, if it is coarser there) to the
/// top (NaN values of `y` left out), bandwidth `h`.
pub fn inflections_from_phi_c(
    phi: &[f64],
    g: &[f64],
    y: &[f64],
    g_th: f64,
    h: f64,
) -> Result<Vec<f64>, String> {
    let pc =
        phi_c_of_curve(phi, g, g_th).ok_or_else(|| format!("no state with G > G_th = {g_th:e}"))?;
    let k = first_at_or_above(phi, pc).expect("phi_c is a sampled phi");
    let k0 = crate::measure::observe::curves::resolved_from(phi, k.saturating_sub(1), h);
    let (x, yy): (Vec<f64>, Vec<f64>) = (k0..phi.len())
        .filter(|&i| y[i].is_finite())
        .map(|i| (phi[i], y[i]))
        .unzip();
    inflections(&x, &yy, h).map_err(|e| {
        format!(
            "{} states from φ = {} (φc = {}) to the top: {e}",
            x.len(),
            g3(phi[k0.min(phi.len() - 1)]),
            g3(pc)
        )
    })
}

/// Least squares `y = a + b x`: `(b, a, standard error of b)`; the error is NaN with 2
/// points. `None` for fewer than 2 finite points or no spread in `x`.
pub fn linear_fit(x: &[f64], y: &[f64]) -> Option<(f64, f64, f64)> {
    let pts: Vec<(f64, f64)> = x
        .iter()
        .zip(y)
        .map(|(a, b)| (*a, *b))
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .collect();
    let n = pts.len();
    if n < 2 {
        return None;
    }
    let nf = n as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / nf;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / nf;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let b = sxy / sxx;
    let a = my - b * mx;
    let se = if n > 2 {
        let rss: f64 = pts.iter().map(|p| (p.1 - a - b * p.0).powi(2)).sum();
        (rss / (nf - 2.0) / sxx).sqrt()
    } else {
        f64::NAN
    };
    Some((b, a, se))
}

/// Slope of `log y` against `log x` over the pairs with both positive: `(slope, standard
/// error)`. `None` for fewer than 3 such pairs.
pub fn loglog_slope(x: &[f64], y: &[f64]) -> Option<(f64, f64)> {
    let (lx, ly): (Vec<f64>, Vec<f64>) = x
        .iter()
        .zip(y)
        .filter(|(a, b)| **a > 0.0 && **b > 0.0 && a.is_finite() && b.is_finite())
        .map(|(a, b)| (a.ln(), b.ln()))
        .unzip();
    if lx.len() < 3 {
        return None;
    }
    linear_fit(&lx, &ly).map(|(b, _, se)| (b, se))
}

/// A curve read from a per-state table (`g(r)` or `p(V*)`).
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
}

impl Profile {
    /// Median spacing of `x` (the bin width of a histogram).
    pub fn spacing(&self) -> f64 {
        let mut d: Vec<f64> = self.x.windows(2).map(|w| w[1] - w[0]).collect();
        d.sort_by(f64::total_cmp);
        percentile(&d, 0.5)
    }

    fn at(&self, x: f64) -> f64 {
        let n = self.x.len();
        if n == 0 || x < self.x[0] || x > self.x[n - 1] {
            return 0.0;
        }
        let k = self.x.partition_point(|&v| v <= x).clamp(1, n.max(2) - 1);
        if n == 1 {
            return self.y[0];
        }
        let (x0, x1) = (self.x[k - 1], self.x[k]);
        let t = if x1 > x0 { (x - x0) / (x1 - x0) } else { 0.0 };
        self.y[k - 1] + t * (self.y[k] - self.y[k - 1])
    }
}

/// Weighted mean of profiles (weights: counts). On the common bins when every profile has
/// the same `x`, else on a uniform grid spanning all of them at the smallest spacing, each
/// interpolated linearly and taken as 0 outside its range.
pub fn mean_profile(profiles: &[(&Profile, usize)]) -> Option<Profile> {
    let used: Vec<(&Profile, usize)> = profiles
        .iter()
        .copied()
        .filter(|(p, c)| *c > 0 && !p.x.is_empty())
        .collect();
    let total: usize = used.iter().map(|u| u.1).sum();
    if total == 0 {
        return None;
    }
    let first = used[0].0;
    let same = used.iter().all(|(p, _)| {
        p.x.len() == first.x.len()
            && p.x
                .iter()
                .zip(&first.x)
                .all(|(a, b)| (a - b).abs() <= 1e-12 * b.abs().max(1.0))
    });
    let x: Vec<f64> = if same {
        first.x.clone()
    } else {
        let lo = used.iter().map(|u| u.0.x[0]).fold(f64::INFINITY, f64::min);
        let hi = used
            .iter()
            .map(|u| u.0.x[u.0.x.len() - 1])
            .fold(f64::NEG_INFINITY, f64::max);
        let h = used
            .iter()
            .map(|u| u.0.spacing())
            .filter(|s| s.is_finite() && *s > 0.0)
            .fold(f64::INFINITY, f64::min);
        if !h.is_finite() || hi <= lo {
            return None;
        }
        let n = ((hi - lo) / h).round() as usize + 1;
        (0..n).map(|k| lo + k as f64 * h).collect()
    };
    let y = x
        .iter()
        .enumerate()
        .map(|(k, &xv)| {
            used.iter()
                .map(|(p, c)| *c as f64 * if same { p.y[k] } else { p.at(xv) })
                .sum::<f64>()
                / total as f64
        })
        .collect();
    Some(Profile { x, y })
}

/// `x` of the largest `y` with `lo <= x <= hi` (the bin centre: no sub-bin refinement).
pub fn peak_position(p: &Profile, lo: f64, hi: f64) -> Option<f64> {
    p.x.iter()
        .zip(&p.y)
        .filter(|(x, y)| **x >= lo && **x <= hi && y.is_finite())
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(x, _)| *x)
}

/// The dip of `B` (paper Sect. 3, Fig. 4): `min(B_first − B_kmin, B_last − B_kmin) / scale`
/// over the states `b` (from `phi_c` up), with `kmin` fixed. Positive: `B` falls from
/// `phi_c` to `kmin`, then rises again (non-monotonic).
pub fn b_dip(b: &[f64], kmin: usize, scale: f64) -> Option<f64> {
    let n = b.len();
    if n < 3 || kmin >= n || scale.is_nan() || scale <= 0.0 {
        return None;
    }
    let v = (b[0] - b[kmin]).min(b[n - 1] - b[kmin]) / scale;
    v.is_finite().then_some(v)
}

/// Relative spread `(max − min) / mean` of values (`None` for fewer than 2 or a
/// non-positive mean).
pub fn relative_spread(v: &[f64]) -> Option<f64> {
    if v.len() < 2 || v.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    let (lo, hi) = v
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    (mean > 0.0).then(|| (hi - lo) / mean)
}

/// `(phi_c, [(exponent, standard error) of P, G, Z − Z_iso])`, see [`jamming_scaling`].
pub type Scaling = (f64, [Option<(f64, f64)>; 3]);

/// Scaling near jamming (SPEC §5, O'Hern et al. 2003): `phi_c` from a linear fit of `P`
/// over the first `n_lin` states at or above `k_c` with `P > 0` (`P = a (phi − phi_c)`),
/// then log–log exponents of `P`, `G`, `Z − Z_iso` against `phi − phi_c` over the states
/// at or above `k_c` beyond it. Returns `(phi_c, [(exponent, standard error); 3])`.
pub fn jamming_scaling(
    phi: &[f64],
    p: &[f64],
    g: &[f64],
    z_excess: &[f64],
    k_c: usize,
    n_lin: usize,
) -> Option<Scaling> {
    let lin: Vec<usize> = (k_c..phi.len())
        .filter(|&k| p[k] > 0.0 && p[k].is_finite())
        .take(n_lin)
        .collect();
    if lin.len() < n_lin.max(2) {
        return None;
    }
    let xs: Vec<f64> = lin.iter().map(|&k| phi[k]).collect();
    let ys: Vec<f64> = lin.iter().map(|&k| p[k]).collect();
    let (b, a, _) = linear_fit(&xs, &ys)?;
    if b.is_nan() || b <= 0.0 {
        return None;
    }
    let pc = -a / b;
    let ks: Vec<usize> = (k_c..phi.len()).filter(|&k| phi[k] > pc).collect();
    let dphi: Vec<f64> = ks.iter().map(|&k| phi[k] - pc).collect();
    let pick = |y: &[f64]| -> Vec<f64> { ks.iter().map(|&k| y[k]).collect() };
    Some((
        pc,
        [
            loglog_slope(&dphi, &pick(p)),
            loglog_slope(&dphi, &pick(g)),
            loglog_slope(&dphi, &pick(z_excess)),
        ],
    ))
}

// ---------------------------------------------------------------------------------------
// run data

/// One surface tension: per seed, per `phi`.
#[derive(Debug, Clone)]
pub struct GammaData {
    pub gamma_s: f64,
    /// The sorted union of the seeds' `phi`.
    pub phi: Vec<f64>,
    pub seeds: Vec<u64>,
    /// Index of each seed in [`RunData::seeds`].
    seed_idx: Vec<usize>,
    /// `cols[name][seed][phi]` (NaN where missing).
    cols: BTreeMap<String, Vec<Vec<f64>>>,
    /// `g(r)` and `p(V*)` per seed and `phi`, when their files exist.
    gr: Vec<Vec<Option<Profile>>>,
    pdf: Vec<Vec<Option<Profile>>>,
}

impl GammaData {
    fn w_of(&self, w: &[usize]) -> Vec<usize> {
        self.seed_idx.iter().map(|&i| w[i]).collect()
    }

    /// Whether the column has any finite value.
    pub fn has(&self, col: &str) -> bool {
        self.cols
            .get(col)
            .is_some_and(|v| v.iter().flatten().any(|x| x.is_finite()))
    }

    /// Seed-mean curve of a column under weights `w` (over [`RunData::seeds`]).
    pub fn mean(&self, col: &str, w: &[usize]) -> Option<Vec<f64>> {
        let v = self.cols.get(col)?;
        let ws = self.w_of(w);
        if ws.iter().all(|&c| c == 0) {
            return None;
        }
        Some(
            (0..self.phi.len())
                .map(|k| {
                    let at: Vec<f64> = v.iter().map(|s| s[k]).collect();
                    weighted_mean(&at, &ws).unwrap_or(f64::NAN)
                })
                .collect(),
        )
    }

    /// Weighted mean of a per-seed statistic; `None` if a weighted seed has none.
    pub fn mean_of_seeds(&self, per_seed: &[Option<f64>], w: &[usize]) -> Option<f64> {
        let ws = self.w_of(w);
        let mut vals = Vec::new();
        for (v, &c) in per_seed.iter().zip(&ws) {
            if c > 0 {
                vals.push((*v)?);
            }
        }
        let c: Vec<usize> = ws.iter().copied().filter(|&c| c > 0).collect();
        weighted_mean(&vals, &c)
    }

    /// Per seed: [`phi_c_stable`] and whether the sweep brackets it ([`phi_c_bracketed`]).
    pub fn per_seed_phi_c(&self, g_th: f64) -> Vec<(Option<f64>, bool)> {
        let Some(g) = self.cols.get("G") else {
            return vec![(None, false); self.seeds.len()];
        };
        g.iter()
            .map(|gs| {
                let (x, y): (Vec<f64>, Vec<f64>) = self
                    .phi
                    .iter()
                    .zip(gs)
                    .filter(|(_, v)| v.is_finite())
                    .map(|(a, b)| (*a, *b))
                    .unzip();
                let pc = phi_c_stable(&x, &y, g_th);
                (pc, phi_c_bracketed(&x, pc) == "true")
            })
            .collect()
    }

    /// `phi_c` of the seed-mean `G` under `w` and the index of the first state at or above.
    pub fn phi_c_index(&self, w: &[usize], g_th: f64) -> Option<(f64, usize)> {
        let g = self.mean("G", w)?;
        let pc = phi_c_of_curve(&self.phi, &g, g_th)?;
        Some((pc, first_at_or_above(&self.phi, pc)?))
    }

    fn mean_file_profile(&self, which: FileKind, k: usize, w: &[usize]) -> Option<Profile> {
        let ws = self.w_of(w);
        let store = match which {
            FileKind::Gr => &self.gr,
            FileKind::Pdf => &self.pdf,
        };
        let mut parts = Vec::new();
        for (s, &c) in store.iter().zip(&ws) {
            if c > 0 {
                parts.push((s.get(k)?.as_ref()?, c));
            }
        }
        mean_profile(&parts)
    }

    /// Seeds with the file of state `k`.
    fn seeds_with(&self, which: FileKind, k: usize) -> usize {
        let store = match which {
            FileKind::Gr => &self.gr,
            FileKind::Pdf => &self.pdf,
        };
        store
            .iter()
            .filter(|s| s.get(k).is_some_and(|p| p.is_some()))
            .count()
    }
}

#[derive(Debug, Clone, Copy)]
enum FileKind {
    Gr,
    Pdf,
}

/// Everything the claims read from a run folder.
#[derive(Debug, Clone)]
pub struct RunData {
    /// The union of the seeds of every `Gamma_s`, sorted.
    pub seeds: Vec<u64>,
    /// Sorted by `Gamma_s`.
    pub gammas: Vec<GammaData>,
    /// `G_th` of `phi_c` (scene `observe.g_th`).
    pub g_th: f64,
    /// Bandwidth of the inflection fit (scene `observe.inflection_bandwidth`).
    pub bandwidth: f64,
    /// Contact law without `Gamma_s` (for `delta_0`).
    pub contact: ContactParams,
    /// What was filled in or left out while reading.
    pub notes: Vec<String>,
}

/// One summary row: `(gamma_s, seed, phi, column values)`.
pub type Row = (f64, u64, f64, BTreeMap<String, f64>);

impl RunData {
    /// From seed-level rows (per-state files not read). `B` of a seed whose column is empty
    /// is computed along its branch with [`bulk_modulus`] (SPEC §3.4).
    pub fn from_rows(rows: &[Row], g_th: f64, bandwidth: f64, contact: ContactParams) -> RunData {
        let seeds: Vec<u64> = rows
            .iter()
            .map(|r| r.1)
            .collect::<BTreeSet<_>>()
            .into_iter()
            .collect();
        let mut gs_vals: Vec<f64> = Vec::new();
        for r in rows {
            if !gs_vals.contains(&r.0) {
                gs_vals.push(r.0);
            }
        }
        gs_vals.sort_by(f64::total_cmp);
        let mut notes = Vec::new();
        let names: BTreeSet<String> = rows.iter().flat_map(|r| r.3.keys().cloned()).collect();
        let gammas = gs_vals
            .iter()
            .map(|&gs| {
                let mine: Vec<&Row> = rows.iter().filter(|r| r.0 == gs).collect();
                let my_seeds: Vec<u64> = mine
                    .iter()
                    .map(|r| r.1)
                    .collect::<BTreeSet<_>>()
                    .into_iter()
                    .collect();
                let mut phi: Vec<f64> = mine.iter().map(|r| r.2).collect();
                phi.sort_by(f64::total_cmp);
                phi.dedup();
                let mut cols: BTreeMap<String, Vec<Vec<f64>>> = names
                    .iter()
                    .map(|n| (n.clone(), vec![vec![f64::NAN; phi.len()]; my_seeds.len()]))
                    .collect();
                for r in &mine {
                    let s = my_seeds.binary_search(&r.1).expect("own seed");
                    let k = phi
                        .binary_search_by(|x| x.total_cmp(&r.2))
                        .expect("own phi");
                    for (n, v) in &r.3 {
                        cols.get_mut(n).expect("known column")[s][k] = *v;
                    }
                }
                // B along the branch where the column is empty (b_method = "linear" puts
                // B_linear there; an old summary may lack it)
                if let Some(p) = cols.get("P").cloned() {
                    let b = cols
                        .entry("B".into())
                        .or_insert_with(|| vec![vec![f64::NAN; phi.len()]; my_seeds.len()]);
                    for (s, bs) in b.iter_mut().enumerate() {
                        if bs.iter().all(|x| !x.is_finite()) {
                            let (x, y): (Vec<f64>, Vec<f64>) = phi
                                .iter()
                                .zip(&p[s])
                                .filter(|(_, v)| v.is_finite())
                                .map(|(a, b)| (*a, *b))
                                .unzip();
                            if let Ok(bb) = bulk_modulus(&x, &y) {
                                for (xv, bv) in x.iter().zip(bb) {
                                    let k =
                                        phi.binary_search_by(|q| q.total_cmp(xv)).expect("own phi");
                                    bs[k] = bv;
                                }
                                notes.push(format!(
                                    "B of Γs = {}, seed {} computed from P along the branch \
                                     (summary.csv had none)",
                                    gs_label(gs),
                                    my_seeds[s]
                                ));
                            }
                        }
                    }
                }
                let seed_idx = my_seeds
                    .iter()
                    .map(|s| seeds.binary_search(s).expect("union"))
                    .collect();
                let empty = vec![vec![None; phi.len()]; my_seeds.len()];
                GammaData {
                    gamma_s: gs,
                    phi,
                    seeds: my_seeds,
                    seed_idx,
                    cols,
                    gr: empty.clone(),
                    pdf: empty,
                }
            })
            .collect();
        RunData {
            seeds,
            gammas,
            g_th,
            bandwidth,
            contact,
            notes,
        }
    }

    /// Read `gr/gr_<unit>_<phi>.csv` (`r`, `g`) and `voronoi/pdf_<unit>_<phi>.csv`
    /// (`v_star`, `pdf`) of every state that has them. Returns the number of files read.
    pub fn load_profiles(&mut self, run_dir: &Path) -> usize {
        let mut n = 0;
        for gd in &mut self.gammas {
            for (s, &seed) in gd.seeds.iter().enumerate() {
                let tag = Unit {
                    gamma_s: gd.gamma_s,
                    seed,
                }
                .tag();
                for (k, &phi) in gd.phi.iter().enumerate() {
                    let gr = run_dir
                        .join("gr")
                        .join(format!("gr_{tag}_{}.csv", phi_tag(phi)));
                    if let Some(p) = read_profile(&gr, "r", "g") {
                        gd.gr[s][k] = Some(p);
                        n += 1;
                    }
                    let pdf = run_dir
                        .join("voronoi")
                        .join(format!("pdf_{tag}_{}.csv", phi_tag(phi)));
                    if let Some(p) = read_profile(&pdf, "v_star", "pdf") {
                        gd.pdf[s][k] = Some(p);
                        n += 1;
                    }
                }
            }
        }
        n
    }

    /// Set the `g(r)` or `p(V*)` profile of one state (tests and callers with other files).
    pub fn set_profile(&mut self, gamma: usize, seed: usize, k: usize, gr: bool, p: Profile) {
        let gd = &mut self.gammas[gamma];
        if gr {
            gd.gr[seed][k] = Some(p);
        } else {
            gd.pdf[seed][k] = Some(p);
        }
    }

    pub fn dry(&self) -> Option<&GammaData> {
        self.gammas.iter().find(|g| g.gamma_s == 0.0)
    }

    pub fn wet(&self) -> Vec<&GammaData> {
        self.gammas.iter().filter(|g| g.gamma_s > 0.0).collect()
    }

    /// The data of `gamma_s` (relative match 1e-9).
    pub fn gamma(&self, gamma_s: f64) -> Option<&GammaData> {
        self.gammas
            .iter()
            .find(|g| (g.gamma_s - gamma_s).abs() <= 1e-9 * gamma_s.abs().max(1e-300))
    }

    /// `delta_0 = f0 / k_n` at `gamma_s` for two unit diameters (SPEC §2; halved by the
    /// "willett" convention).
    pub fn delta_0(&self, gamma_s: f64) -> f64 {
        ContactParams {
            gamma_s,
            ..self.contact
        }
        .delta_0(1.0, 1.0)
    }
}

fn read_profile(path: &Path, x: &str, y: &str) -> Option<Profile> {
    let t = Table::read(path).ok()?;
    let (cx, cy) = (t.col(x)?, t.col(y)?);
    let (x, y): (Vec<f64>, Vec<f64>) = t
        .rows
        .iter()
        .filter_map(|r| Some((r[cx].parse::<f64>().ok()?, r[cy].parse::<f64>().ok()?)))
        .filter(|(a, _)| a.is_finite())
        .unzip();
    (!x.is_empty()).then_some(Profile { x, y })
}

// ---------------------------------------------------------------------------------------
// claims

/// One row of `claims.csv` and its paragraph of the report.
#[derive(Debug, Clone, PartialEq)]
pub struct Claim {
    pub id: String,
    pub statement: String,
    pub test: String,
    pub measured: String,
    pub uncertainty: String,
    pub verdict: Verdict,
    pub note: String,
    /// Sentences computed from the numbers.
    pub paragraph: String,
    /// Figures (stems in `figures/`) that show it.
    pub figures: Vec<&'static str>,
    /// Why there is no uncertainty (fewer than 2 seeds): the verdict is then not resolved.
    few: Option<String>,
}

impl Claim {
    fn new(id: &str, statement: &str, test: impl Into<String>, figures: &[&'static str]) -> Claim {
        Claim {
            id: id.into(),
            statement: statement.into(),
            test: test.into(),
            measured: String::new(),
            uncertainty: String::new(),
            verdict: Verdict::NotResolved,
            note: String::new(),
            paragraph: String::new(),
            figures: figures.to_vec(),
            few: None,
        }
    }

    /// Not resolved, with the reason as note and paragraph.
    fn unresolved(mut self, why: impl Into<String>) -> Claim {
        let why = why.into();
        self.verdict = Verdict::NotResolved;
        self.paragraph = format!("{} The claim is not resolved at this N.", sentence(&why));
        self.note = why;
        self
    }

    fn finish(mut self, verdict: Verdict, paragraph: String) -> Claim {
        if let Some(w) = self.few.take() {
            self.verdict = Verdict::NotResolved;
            self.uncertainty = format!("none ({w})");
            self.note = if self.note.is_empty() {
                w.clone()
            } else {
                format!("{w}; {}", self.note)
            };
            self.paragraph = format!(
                "{} There is no uncertainty ({w}). Verdict: {}.",
                paragraph.trim_end(),
                self.verdict.as_str()
            );
            return self;
        }
        self.verdict = verdict;
        self.paragraph = format!("{} Verdict: {}.", paragraph.trim_end(), verdict.as_str());
        self
    }
}

fn sentence(s: &str) -> String {
    let s = s.trim();
    let mut c = s.chars();
    let mut out = match c.next() {
        Some(f) => f.to_uppercase().collect::<String>() + c.as_str(),
        None => String::new(),
    };
    if !out.ends_with('.') {
        out.push('.');
    }
    out
}

/// Three significant digits (plain for `1e-3 <= |x| < 1e4`, else exponent form).
pub fn g3(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if (1e-3..1e4).contains(&a) {
        let digits = (2 - a.log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    } else {
        format!("{x:.2e}")
    }
}

/// `Gamma_s` as written in the tables (`0`, `3e-3`).
pub fn gs_label(gs: f64) -> String {
    if gs == 0.0 {
        "0".into()
    } else {
        format!("{gs:e}")
    }
}

fn verdict_word(v: Verdict) -> &'static str {
    match v {
        Verdict::Reproduced => "inside",
        Verdict::NotReproduced => "outside",
        Verdict::NotResolved => "not decidably inside or outside",
    }
}

/// Inflections of `G` and `Z − Z_iso` of one `Gamma_s`, on the full data and per resample.
#[derive(Debug, Clone)]
pub struct InflSet {
    pub point: Result<Vec<f64>, String>,
    pub samples: Vec<Option<Vec<f64>>>,
}

/// What every claim reads: the data, the resamples and the inflections (computed once).
pub struct Ctx<'a> {
    pub d: &'a RunData,
    pub boot: &'a Boot,
    /// Per `Gamma_s` (index of [`RunData::gammas`]): `(G, Z − Z_iso)`.
    pub infl: Vec<(InflSet, InflSet)>,
}

impl<'a> Ctx<'a> {
    pub fn new(d: &'a RunData, boot: &'a Boot) -> Ctx<'a> {
        let infl = d
            .gammas
            .iter()
            .map(|gd| {
                let one = |z: bool| {
                    let f = |w: &[usize]| -> Result<Vec<f64>, String> {
                        let g = gd.mean("G", w).ok_or("no G values")?;
                        let y = if z {
                            gd.mean("Z", w)
                                .ok_or("summary.csv has no column Z")?
                                .iter()
                                .map(|v| v - Z_ISO)
                                .collect()
                        } else {
                            g.clone()
                        };
                        inflections_from_phi_c(&gd.phi, &g, &y, d.g_th, d.bandwidth)
                    };
                    InflSet {
                        point: f(&boot.point()),
                        samples: boot.samples.iter().map(|w| f(w).ok()).collect(),
                    }
                };
                (one(false), one(true))
            })
            .collect();
        Ctx { d, boot, infl }
    }

    fn index(&self, gd: &GammaData) -> usize {
        self.d
            .gammas
            .iter()
            .position(|g| g.gamma_s == gd.gamma_s)
            .expect("own gamma")
    }

    fn point(&self) -> Vec<usize> {
        self.boot.point()
    }
}

fn few_seeds(gds: &[&GammaData]) -> Option<String> {
    let few: Vec<String> = gds
        .iter()
        .filter(|g| g.seeds.len() < 2)
        .map(|g| format!("Γs = {} has {} seed(s)", gs_label(g.gamma_s), g.seeds.len()))
        .collect();
    (!few.is_empty()).then(|| format!("fewer than 2 seeds: {}", few.join(", ")))
}

fn fmt_list(v: &[f64]) -> String {
    if v.is_empty() {
        "none".into()
    } else {
        v.iter().map(|x| g3(*x)).collect::<Vec<_>>().join(", ")
    }
}

/// Claim 1 (App. A, Fig. A1): `phi_c` decreases as `Gamma_s` increases.
pub fn claim_phi_c(c: &Ctx) -> Claim {
    let d = c.d;
    let cl = Claim::new(
        "1",
        "φc decreases as Γs increases (App. A, Fig. A1)",
        "φc per seed by phi_c_stable (G > G_th at every higher φ), averaged over seeds per Γs; \
         every seed's φc must be bracketed by the φ grid. Reproduced: φc(max Γs) < φc(0) in \
         ≥ 97.5 % of resamples, the seed means non-increasing in Γs, and no consecutive pair \
         increasing in ≥ 97.5 % of resamples. Not reproduced: φc(max Γs) > φc(0), or a \
         consecutive increase, in ≥ 97.5 % of resamples",
        &["phi_c"],
    );
    let (Some(dry), Some(wmax)) = (d.dry(), d.wet().last().copied()) else {
        return cl.unresolved(format!(
            "the claim needs Γs = 0 and a Γs > 0; the run has Γs = {}",
            d.gammas
                .iter()
                .map(|g| gs_label(g.gamma_s))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    };
    let all: Vec<&GammaData> = d.gammas.iter().collect();
    let mut cl = cl;
    cl.few = few_seeds(&all);
    let per: Vec<Vec<(Option<f64>, bool)>> =
        d.gammas.iter().map(|g| g.per_seed_phi_c(d.g_th)).collect();
    let bad: Vec<String> = d
        .gammas
        .iter()
        .zip(&per)
        .flat_map(|(g, p)| {
            g.seeds
                .iter()
                .zip(p)
                .filter_map(move |(s, (pc, br))| match (pc, br) {
                    (None, _) => Some(format!("Γs = {} seed {s}: no φc", gs_label(g.gamma_s))),
                    (Some(v), false) => Some(format!(
                        "Γs = {} seed {s}: φc ≤ {} (the lowest φ is already rigid)",
                        gs_label(g.gamma_s),
                        g3(*v)
                    )),
                    _ => None,
                })
        })
        .collect();
    if !bad.is_empty() {
        return cl.unresolved(format!("φc not bracketed: {}", bad.join("; ")));
    }
    let stat = |w: &[usize]| -> Option<Vec<f64>> {
        d.gammas
            .iter()
            .zip(&per)
            .map(|(g, p)| g.mean_of_seeds(&p.iter().map(|x| x.0).collect::<Vec<_>>(), w))
            .collect()
    };
    let (point, samples) = c.boot.eval(stat);
    let Some(point) = point else {
        return cl.unresolved("φc undefined for some Γs");
    };
    let (k0, km) = (c.index(dry), c.index(wmax));
    let diff = |v: &Vec<f64>| v[km] - v[k0];
    let iv = Interval::new(
        diff(&point),
        &samples
            .iter()
            .map(|s| s.as_ref().map(diff))
            .collect::<Vec<_>>(),
    );
    let dec = Share::new(
        Some(diff(&point) < 0.0),
        &samples
            .iter()
            .map(|s| s.as_ref().map(|v| diff(v) < 0.0))
            .collect::<Vec<_>>(),
    );
    let inc = Share::new(
        Some(diff(&point) > 0.0),
        &samples
            .iter()
            .map(|s| s.as_ref().map(|v| diff(v) > 0.0))
            .collect::<Vec<_>>(),
    );
    let monotone = point.windows(2).all(|w| w[1] <= w[0] + 1e-12);
    let mut sig_inc = Vec::new();
    for k in 1..point.len() {
        let sh = Share::new(
            Some(point[k] > point[k - 1]),
            &samples
                .iter()
                .map(|s| s.as_ref().map(|v| v[k] > v[k - 1]))
                .collect::<Vec<_>>(),
        );
        if sh.share >= Q_HI {
            sig_inc.push(format!(
                "{} → {}",
                gs_label(d.gammas[k - 1].gamma_s),
                gs_label(d.gammas[k].gamma_s)
            ));
        }
    }
    let spacing = grid_spacing(&dry.phi);
    let verdict = if dec.share >= Q_HI && diff(&point) < 0.0 && monotone && sig_inc.is_empty() {
        Verdict::Reproduced
    } else if inc.share >= Q_HI || !sig_inc.is_empty() {
        Verdict::NotReproduced
    } else {
        Verdict::NotResolved
    };
    cl.measured = d
        .gammas
        .iter()
        .zip(&point)
        .map(|(g, v)| format!("φc(Γs = {}) = {}", gs_label(g.gamma_s), g3(*v)))
        .collect::<Vec<_>>()
        .join("; ");
    cl.uncertainty = format!(
        "φc(Γs = {}) − φc(0) = {}, 95 % interval {}; negative in {}",
        gs_label(wmax.gamma_s),
        g3(iv.point),
        iv.text(),
        dec.text()
    );
    let mut notes = Vec::new();
    if !sig_inc.is_empty() {
        notes.push(format!(
            "increasing in ≥ 97.5 % of resamples: {}",
            sig_inc.join(", ")
        ));
    }
    if verdict == Verdict::NotResolved && iv.point.abs() < spacing {
        notes.push(format!(
            "the change is smaller than the φ grid's spacing {}",
            g3(spacing)
        ));
    }
    cl.note = notes.join("; ");
    let p =
        format!(
        "Seed-mean φc is {} at Γs = {}. The change from Γs = 0 to Γs = {} is {} (95 % interval \
         {}), negative in {} and positive in {:.1} %. The seed means are {} in Γs.",
        fmt_list(&point),
        d.gammas
            .iter()
            .map(|g| gs_label(g.gamma_s))
            .collect::<Vec<_>>()
            .join(", "),
        gs_label(wmax.gamma_s),
        g3(iv.point),
        iv.text(),
        dec.text(),
        100.0 * inc.share,
        if monotone { "non-increasing" } else { "not monotone" }
    );
    cl.finish(verdict, p)
}

fn grid_spacing(phi: &[f64]) -> f64 {
    let mut d: Vec<f64> = phi.windows(2).map(|w| w[1] - w[0]).collect();
    d.sort_by(f64::total_cmp);
    percentile(&d, 0.5)
}

fn infl_text(set: &InflSet) -> String {
    match &set.point {
        Ok(v) => format!("{} at φ = [{}]", v.len(), fmt_list(v)),
        Err(e) => format!("no fit ({e})"),
    }
}

/// Claim 2 (Sect. 3, Fig. 2): dry `G(phi)` has no inflection point.
pub fn claim_dry_g_no_inflection(c: &Ctx) -> Claim {
    let d = c.d;
    let cl = Claim::new(
        "2",
        "Dry G(φ) has no inflection point (Sect. 3, Fig. 2)",
        format!(
            "inflections of the seed-mean G (observe::curves::inflections, bandwidth h = {}, \
             {}σ significance) from one state below φc to the top, as run.rs's finalize; \
             reproduced: none in the full data and in ≥ 97.5 % of resamples; not reproduced: \
             some in the full data and in ≥ 97.5 % of resamples",
            g3(d.bandwidth),
            crate::measure::observe::curves::INFLECTION_SIGMAS
        ),
        &["G_phi"],
    );
    let Some(dry) = d.dry() else {
        return cl.unresolved("the run has no Γs = 0");
    };
    let mut cl = cl;
    cl.few = few_seeds(&[dry]);
    let set = &c.infl[c.index(dry)].0;
    let point = match &set.point {
        Ok(v) => v.clone(),
        Err(e) => return cl.unresolved(format!("no inflection fit: {e}")),
    };
    let sh = Share::new(
        Some(point.is_empty()),
        &set.samples
            .iter()
            .map(|s| s.as_ref().map(|v| v.is_empty()))
            .collect::<Vec<_>>(),
    );
    cl.measured = format!("Γs = 0: {}", infl_text(set));
    cl.uncertainty = format!("no inflection in {}", sh.text());
    let p = format!(
        "The seed-mean dry G has {} inflection point(s){}; {} of the resamples have none.",
        point.len(),
        if point.is_empty() {
            String::new()
        } else {
            format!(" at φ = {}", fmt_list(&point))
        },
        sh.text()
    );
    cl.finish(sh.verdict(), p)
}

/// The window of the upper inflection of `G` (paper Sect. 3: `phi ≈ 0.63`).
pub const UPPER_INFLECTION: (f64, f64) = (0.61, 0.65);

/// Claim 3 (Sect. 3, Fig. 2): wet `G` has two inflections, the upper one near 0.63.
pub fn claim_wet_g_two_inflections(c: &Ctx) -> Claim {
    let d = c.d;
    let (a, b) = UPPER_INFLECTION;
    let cl = Claim::new(
        "3",
        "Wet G(φ) has two inflection points, the upper one at φ ≈ 0.63 for every Γs > 0 (Sect. 3, Fig. 2)",
        format!(
            "per Γs > 0: exactly 2 inflections of the seed-mean G (bandwidth h = {}, as claim 2) \
             and the upper one in [{a}, {b}]; reproduced per Γs: so in the full data and in \
             ≥ 97.5 % of resamples; not reproduced: not so in the full data and so in ≤ 2.5 % \
             (unless φc is not bracketed or the window is beyond the fit's reach); all Γs \
             must pass",
            g3(d.bandwidth)
        ),
        &["G_phi"],
    );
    let wet = d.wet();
    if wet.is_empty() {
        return cl.unresolved("the run has no Γs > 0");
    }
    let mut cl = cl;
    cl.few = few_seeds(&wet);
    let ok = |v: &Vec<f64>| v.len() == 2 && v[1] >= a && v[1] <= b;
    let mut parts = Vec::new();
    let mut measured = Vec::new();
    let mut unc = Vec::new();
    let mut notes = Vec::new();
    let mut para = Vec::new();
    for gd in &wet {
        let set = &c.infl[c.index(gd)].0;
        measured.push(format!("Γs = {}: {}", gs_label(gd.gamma_s), infl_text(set)));
        let point = match &set.point {
            Ok(v) => v.clone(),
            Err(e) => {
                parts.push(Verdict::NotResolved);
                notes.push(format!(
                    "Γs = {}: no inflection fit: {e}",
                    gs_label(gd.gamma_s)
                ));
                para.push(format!(
                    "At Γs = {} the inflection fit cannot run ({e}).",
                    gs_label(gd.gamma_s)
                ));
                continue;
            }
        };
        let sh = Share::new(
            Some(ok(&point)),
            &set.samples
                .iter()
                .map(|s| s.as_ref().map(ok))
                .collect::<Vec<_>>(),
        );
        let mut v = sh.verdict();
        if v == Verdict::NotReproduced && point.len() < 2 {
            if let Some(why) = lower_reach(gd, c, &point) {
                v = Verdict::NotResolved;
                notes.push(format!("Γs = {}: {why}", gs_label(gd.gamma_s)));
            }
        }
        parts.push(v);
        unc.push(format!(
            "Γs = {}: 2 inflections with the upper in [{a}, {b}] in {}",
            gs_label(gd.gamma_s),
            sh.text()
        ));
        para.push(format!(
            "At Γs = {} the seed-mean G has {} inflection point(s) ({}); {} of the resamples \
             have exactly two with the upper one in [{a}, {b}].",
            gs_label(gd.gamma_s),
            point.len(),
            fmt_list(&point),
            sh.text()
        ));
    }
    cl.measured = measured.join("; ");
    cl.uncertainty = unc.join("; ");
    cl.note = notes.join("; ");
    cl.finish(combine(&parts), para.join(" "))
}

/// Why fewer than two inflections may be the data's reach rather than the physics: `phi_c`
/// not bracketed (the lower inflection may lie below the grid), or the upper window beyond
/// the fit's reach (the fit reports nothing within `h` of the ends).
fn lower_reach(gd: &GammaData, c: &Ctx, _point: &[f64]) -> Option<String> {
    let (_, kc) = gd.phi_c_index(&c.point(), c.d.g_th)?;
    if kc == 0 {
        return Some("φc is not bracketed (the lowest φ is rigid): a lower inflection may lie below the grid".into());
    }
    let h = c.d.bandwidth;
    let lo = gd.phi[kc - 1] + h;
    let hi = gd.phi[gd.phi.len() - 1] - h;
    if UPPER_INFLECTION.0 < lo || UPPER_INFLECTION.1 > hi {
        return Some(format!(
            "the fit reaches φ in [{}, {}] only, not the whole window [{}, {}]",
            g3(lo),
            g3(hi),
            UPPER_INFLECTION.0,
            UPPER_INFLECTION.1
        ));
    }
    None
}

/// Tolerance of claim 4: `P(phi_c) / P(top)` below this.
pub const P_NEAR_ZERO: f64 = 0.05;

/// Claim 4 (Sect. 3, Fig. 3 inset): `P > 0` and close to 0 near `phi_c`.
pub fn claim_p_near_phi_c(c: &Ctx) -> Claim {
    let d = c.d;
    let cl = Claim::new(
        "4",
        "P is positive and almost 0 near φc, for every Γs (Sect. 3, Fig. 3 inset)",
        format!(
            "per Γs, at the first state at or above φc of the seed-mean G: seed-mean P > 0 \
             (95 % interval above 0) and P / P(top φ) < {P_NEAR_ZERO} (95 % interval below); a \
             ratio above the tolerance is not resolved when a P vanishing linearly at the \
             state below φc would exceed it too (grid too coarse)"
        ),
        &["P_phi"],
    );
    let all: Vec<&GammaData> = d.gammas.iter().collect();
    if all.is_empty() {
        return cl.unresolved("no data");
    }
    let mut cl = cl;
    cl.few = few_seeds(&all);
    let (mut parts, mut meas, mut unc, mut notes, mut para) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for gd in all {
        let gl = gs_label(gd.gamma_s);
        let Some((pc, kc)) = gd.phi_c_index(&c.point(), d.g_th) else {
            parts.push(Verdict::NotResolved);
            notes.push(format!("Γs = {gl}: no φc"));
            continue;
        };
        let top = gd.phi.len() - 1;
        if kc == 0 || kc == top {
            parts.push(Verdict::NotResolved);
            notes.push(format!(
                "Γs = {gl}: {}",
                if kc == 0 {
                    "φc not bracketed (the lowest φ is rigid)"
                } else {
                    "φc at the top φ"
                }
            ));
            continue;
        }
        let pk = c.boot.interval(|w| gd.mean("P", w).map(|p| p[kc]));
        let ratio = c.boot.interval(|w| {
            let p = gd.mean("P", w)?;
            (p[top] > 0.0).then(|| p[kc] / p[top])
        });
        let vp = pk.verdict_in(f64::MIN_POSITIVE, f64::INFINITY);
        let mut vr = ratio.verdict_in(f64::NEG_INFINITY, P_NEAR_ZERO);
        let bound = (gd.phi[kc] - gd.phi[kc - 1]) / (gd.phi[top] - gd.phi[kc - 1]);
        if vr != Verdict::Reproduced && bound >= P_NEAR_ZERO {
            vr = Verdict::NotResolved;
            notes.push(format!(
                "Γs = {gl}: a P vanishing linearly at φ = {} would give a ratio {} ≥ {P_NEAR_ZERO} \
                 at φ = {} (grid too coarse)",
                g3(gd.phi[kc - 1]),
                g3(bound),
                g3(gd.phi[kc])
            ));
        }
        parts.push(combine(&[vp, vr]));
        let at_kc: Vec<f64> = gd
            .cols
            .get("P")
            .into_iter()
            .flatten()
            .map(|s| s[kc])
            .filter(|x| x.is_finite())
            .collect();
        let (_, se) = mean_stderr(&at_kc);
        meas.push(format!(
            "Γs = {gl}: φc = {}, P({}) = {} ± {} (s.e. over seeds), P/P({}) = {}",
            g3(pc),
            g3(gd.phi[kc]),
            g3(pk.point),
            g3(se),
            g3(gd.phi[top]),
            g3(ratio.point)
        ));
        unc.push(format!(
            "Γs = {gl}: P {}, ratio {}",
            pk.text(),
            ratio.text()
        ));
        para.push(format!(
            "At Γs = {gl}, P at φ = {} (first state at or above φc = {}) is {} with 95 % \
             interval {} ({} the claimed P > 0), {} of P at φ = {} (interval {}, {} the \
             claimed < {P_NEAR_ZERO}).",
            g3(gd.phi[kc]),
            g3(pc),
            g3(pk.point),
            pk.text(),
            verdict_word(vp),
            g3(ratio.point),
            g3(gd.phi[top]),
            ratio.text(),
            verdict_word(vr)
        ));
    }
    cl.measured = meas.join("; ");
    cl.uncertainty = unc.join("; ");
    cl.note = notes.join("; ");
    let v = combine(&parts);
    if para.is_empty() {
        para.push(format!("No Γs could be tested ({}).", cl.note));
    }
    cl.finish(v, para.join(" "))
}

/// Tolerance of claim 5: relative spread of `P` across `Gamma_s` at `phi > 0.65`.
pub const P_SPREAD: f64 = 0.10;

/// Claim 5 (Sect. 3, Fig. 3): for `phi > 0.65`, `P` hardly depends on `Gamma_s`.
pub fn claim_p_high_phi(c: &Ctx) -> Claim {
    let d = c.d;
    let cl = Claim::new(
        "5",
        "For φ > 0.65, P hardly depends on Γs (Sect. 3, Fig. 3)",
        format!(
            "at every φ > 0.65 sampled for all Γs: (max − min) / mean over Γs of the seed-mean \
             P; the largest over those φ must be < {P_SPREAD} (95 % interval)"
        ),
        &["P_phi"],
    );
    let all: Vec<&GammaData> = d.gammas.iter().collect();
    if all.len() < 2 {
        return cl.unresolved("fewer than 2 Γs in the run");
    }
    let mut cl = cl;
    cl.few = few_seeds(&all);
    let phis: Vec<f64> = all[0]
        .phi
        .iter()
        .copied()
        .filter(|&p| {
            p > 0.65
                && all
                    .iter()
                    .all(|g| g.phi.iter().any(|q| (q - p).abs() < 1e-9))
        })
        .collect();
    if phis.is_empty() {
        return cl.unresolved("no φ > 0.65 sampled for every Γs");
    }
    let idx = |g: &GammaData, p: f64| {
        g.phi
            .iter()
            .position(|q| (q - p).abs() < 1e-9)
            .expect("common")
    };
    let spreads = |w: &[usize]| -> Option<Vec<f64>> {
        let curves: Vec<Vec<f64>> = all.iter().map(|g| g.mean("P", w)).collect::<Option<_>>()?;
        phis.iter()
            .map(|&p| {
                let v: Vec<f64> = all
                    .iter()
                    .zip(&curves)
                    .map(|(g, cv)| cv[idx(g, p)])
                    .collect();
                relative_spread(&v)
            })
            .collect()
    };
    let iv = c
        .boot
        .interval(|w| spreads(w).map(|v| v.iter().copied().fold(f64::NEG_INFINITY, f64::max)));
    let point = spreads(&c.point()).unwrap_or_default();
    let v = iv.verdict_in(f64::NEG_INFINITY, P_SPREAD);
    cl.measured = phis
        .iter()
        .zip(&point)
        .map(|(p, s)| format!("φ = {}: spread {}", g3(*p), g3(*s)))
        .collect::<Vec<_>>()
        .join("; ");
    cl.uncertainty = format!(
        "largest spread {}, 95 % interval {}",
        g3(iv.point),
        iv.text()
    );
    let p = format!(
        "Over the {} state(s) with φ > 0.65, the largest relative spread of P across the {} Γs \
         is {} (95 % interval {}), {} the claimed < {P_SPREAD}.",
        phis.len(),
        all.len(),
        g3(iv.point),
        iv.text(),
        verdict_word(v)
    );
    cl.finish(v, p)
}

/// Tolerance of claim 6: the dip of `B` in units of its median magnitude above `phi_c`.
pub const B_DIP: f64 = 0.10;

/// Claim 6 (Sect. 3, Fig. 4): wet `B` non-monotonic, rising sharply towards `phi_c`; dry
/// `B` not non-monotonic. `col` is `B` or `B_linear`.
pub fn claim_b(c: &Ctx, col: &str, id: &str) -> Claim {
    let d = c.d;
    let cl = Claim::new(
        id,
        &format!(
            "Wet B(φ) is non-monotonic and rises sharply as φ → φc; dry B is not non-monotonic \
             (Sect. 3, Fig. 4; column {col})"
        ),
        format!(
            "over the states at or above φc: kmin = argmin of the seed-mean {col} (full data), \
             dip = min(B(first) − B(kmin), B(top) − B(kmin)) / median |B| (full data); wet (every Γs > 0): dip \
             > {B_DIP}; dry: dip < {B_DIP} (95 % intervals); ≥ 3 states needed"
        ),
        &["B_phi"],
    );
    let Some(dry) = d.dry() else {
        return cl.unresolved("the run has no Γs = 0");
    };
    let wet = d.wet();
    if wet.is_empty() {
        return cl.unresolved("the run has no Γs > 0");
    }
    if !d.gammas.iter().any(|g| g.has(col)) {
        return cl.unresolved(format!("summary.csv has no {col} values"));
    }
    let mut gds = vec![dry];
    gds.extend(wet);
    let mut cl = cl;
    cl.few = few_seeds(&gds);
    let (mut parts, mut meas, mut unc, mut notes, mut para) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for gd in gds {
        let gl = gs_label(gd.gamma_s);
        let wet = gd.gamma_s > 0.0;
        let kc = match bracketed_kc(gd, c) {
            Ok(k) => k,
            Err(why) => {
                parts.push(Verdict::NotResolved);
                notes.push(format!("Γs = {gl}: {why}"));
                continue;
            }
        };
        let Some(bp) = gd.mean(col, &c.point()) else {
            parts.push(Verdict::NotResolved);
            notes.push(format!("Γs = {gl}: no {col}"));
            continue;
        };
        let ks: Vec<usize> = (kc..gd.phi.len()).filter(|&k| bp[k].is_finite()).collect();
        if ks.len() < 3 {
            parts.push(Verdict::NotResolved);
            notes.push(format!(
                "Γs = {gl}: {} state(s) with {col} above φc",
                ks.len()
            ));
            continue;
        }
        let bsel: Vec<f64> = ks.iter().map(|&k| bp[k]).collect();
        let kmin = (0..bsel.len())
            .min_by(|&a, &b| bsel[a].total_cmp(&bsel[b]))
            .expect("nonempty");
        let mut abs: Vec<f64> = bsel.iter().map(|v| v.abs()).collect();
        abs.sort_by(f64::total_cmp);
        let scale = percentile(&abs, 0.5);
        let iv = c.boot.interval(|w| {
            let b = gd.mean(col, w)?;
            let sel: Vec<f64> = ks.iter().map(|&k| b[k]).collect();
            b_dip(&sel, kmin, scale)
        });
        let v = if wet {
            iv.verdict_in(B_DIP, f64::INFINITY)
        } else {
            iv.verdict_in(f64::NEG_INFINITY, B_DIP)
        };
        if wet && v == Verdict::NotReproduced {
            notes.push(format!(
                "Γs = {gl}: a rise of {col} closer to φc than the φ spacing {} is not sampled",
                g3(grid_spacing(&gd.phi))
            ));
        }
        parts.push(v);
        meas.push(format!(
            "Γs = {gl}: {col}({}) = {}, min {} at φ = {}, {col}({}) = {}, dip {}",
            g3(gd.phi[ks[0]]),
            g3(bsel[0]),
            g3(bsel[kmin]),
            g3(gd.phi[ks[kmin]]),
            g3(gd.phi[ks[ks.len() - 1]]),
            g3(bsel[bsel.len() - 1]),
            g3(iv.point)
        ));
        unc.push(format!("Γs = {gl}: dip {}", iv.text()));
        para.push(format!(
            "At Γs = {gl}, {col} is {} at the first state above φc (φ = {}), {} at its minimum \
             (φ = {}) and {} at the top; the dip is {} of the median |{col}| (95 % interval {}), {} the \
             claimed {} {B_DIP}.",
            g3(bsel[0]),
            g3(gd.phi[ks[0]]),
            g3(bsel[kmin]),
            g3(gd.phi[ks[kmin]]),
            g3(bsel[bsel.len() - 1]),
            g3(iv.point),
            iv.text(),
            verdict_word(v),
            if wet { ">" } else { "<" }
        ));
    }
    cl.measured = meas.join("; ");
    cl.uncertainty = unc.join("; ");
    cl.note = notes.join("; ");
    if para.is_empty() {
        para.push(format!("No Γs could be tested ({}).", cl.note));
    }
    cl.finish(combine(&parts), para.join(" "))
}

/// Claim 7 (Sect. 4.1, Fig. 5): `Z − Z_iso` has two inflections at about those of `G`.
pub fn claim_z_inflections(c: &Ctx) -> Claim {
    let d = c.d;
    let h = d.bandwidth;
    let cl = Claim::new(
        "7",
        "Z − Z_iso has two inflection points at about the φ of those of G, for Γs > 0 (Sect. 4.1, Fig. 5)",
        format!(
            "per Γs > 0: inflections of the seed-mean Z − 6 and of G (as claim 2) on the same \
             resample; both exactly 2 and each pair within h = {} (the fit's bandwidth); \
             reproduced: so in the full data and ≥ 97.5 % of resamples; not reproduced: Z − 6 \
             has 2 inflections in ≤ 2.5 % of resamples (and not in the full data), or both \
             have 2 in ≥ 97.5 % but they are close in ≤ 2.5 %",
            g3(h)
        ),
        &["Z_phi", "G_phi"],
    );
    let wet = d.wet();
    if wet.is_empty() {
        return cl.unresolved("the run has no Γs > 0");
    }
    let mut cl = cl;
    cl.few = few_seeds(&wet);
    let close = |g: &Vec<f64>, z: &Vec<f64>| {
        g.len() == 2 && z.len() == 2 && (g[0] - z[0]).abs() <= h && (g[1] - z[1]).abs() <= h
    };
    let (mut parts, mut meas, mut unc, mut notes, mut para) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for gd in wet {
        let gl = gs_label(gd.gamma_s);
        let (gset, zset) = &c.infl[c.index(gd)];
        meas.push(format!(
            "Γs = {gl}: Z − 6 {}; G {}",
            infl_text(zset),
            infl_text(gset)
        ));
        let (Ok(gp), Ok(zp)) = (&gset.point, &zset.point) else {
            parts.push(Verdict::NotResolved);
            notes.push(format!("Γs = {gl}: no inflection fit (see measured)"));
            continue;
        };
        let pair = |k: usize| -> Option<(&Vec<f64>, &Vec<f64>)> {
            Some((gset.samples[k].as_ref()?, zset.samples[k].as_ref()?))
        };
        let n = c.boot.samples.len();
        let sh_close = Share::new(
            Some(close(gp, zp)),
            &(0..n)
                .map(|k| pair(k).map(|(g, z)| close(g, z)))
                .collect::<Vec<_>>(),
        );
        let sh_z2 = Share::new(
            Some(zp.len() == 2),
            &zset
                .samples
                .iter()
                .map(|s| s.as_ref().map(|v| v.len() == 2))
                .collect::<Vec<_>>(),
        );
        let sh_both = Share::new(
            Some(zp.len() == 2 && gp.len() == 2),
            &(0..n)
                .map(|k| pair(k).map(|(g, z)| g.len() == 2 && z.len() == 2))
                .collect::<Vec<_>>(),
        );
        let mut v = if sh_close.verdict() == Verdict::Reproduced {
            Verdict::Reproduced
        } else if sh_z2.verdict() == Verdict::NotReproduced
            || (sh_both.verdict() == Verdict::Reproduced
                && sh_close.verdict() == Verdict::NotReproduced)
        {
            Verdict::NotReproduced
        } else {
            Verdict::NotResolved
        };
        if v == Verdict::NotReproduced && zp.len() < 2 {
            if let Some(why) = lower_reach(gd, c, zp) {
                v = Verdict::NotResolved;
                notes.push(format!("Γs = {gl}: {why}"));
            }
        }
        parts.push(v);
        unc.push(format!(
            "Γs = {gl}: both 2 and within h in {}; Z − 6 with 2 in {}",
            sh_close.text(),
            sh_z2.text()
        ));
        para.push(format!(
            "At Γs = {gl}, Z − Z_iso has {} inflection point(s) ({}) and G has {} ({}); {} of the \
             resamples have two of each within h = {} of one another, and {} have two for Z − Z_iso.",
            zp.len(),
            fmt_list(zp),
            gp.len(),
            fmt_list(gp),
            sh_close.text(),
            g3(h),
            sh_z2.text()
        ));
    }
    cl.measured = meas.join("; ");
    cl.uncertainty = unc.join("; ");
    cl.note = notes.join("; ");
    if para.is_empty() {
        para.push(format!("No Γs could be tested ({}).", cl.note));
    }
    cl.finish(combine(&parts), para.join(" "))
}

/// The wet `Gamma_s` of the paper's panels (Figs. 6, 8).
pub const PANEL_GAMMA_S: f64 = 3e-3;

/// Claim 8 (Sect. 4.2, Fig. 6): the first peak of `g(r)` near `phi_c` is at `r = d` dry and
/// at `r = d − delta_0` wet (`Gamma_s = 3e-3`).
pub fn claim_gr_peak(c: &Ctx) -> Claim {
    let d = c.d;
    let cl = Claim::new(
        "8",
        "The first peak of g(r) is at r = d (dry) and moves to r = d − δ0 (wet, Γs = 3e-3) as φ → φc (Sect. 4.2, Fig. 6)",
        "at the first state at or above φc: the bin centre of the largest seed-mean g(r) in \
         [d − δ0 − 0.1, d + 0.1]; dry: within [d − w, d + w] (w the bin width); wet: within \
         [d − δ0 − w, d − δ0/2] (nearer d − δ0 than d), which needs δ0 ≥ w; 95 % intervals; \
         δ0 = f0 / k_n of the run's convention",
        &["gr_panels"],
    );
    let Some(dry) = d.dry() else {
        return cl.unresolved("the run has no Γs = 0");
    };
    let Some(wet) = d.gamma(PANEL_GAMMA_S) else {
        return cl.unresolved("the run has no Γs = 3e-3 (the paper's panel)");
    };
    let mut cl = cl;
    cl.few = few_seeds(&[dry, wet]);
    let (mut parts, mut meas, mut unc, mut notes, mut para) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for gd in [dry, wet] {
        let gl = gs_label(gd.gamma_s);
        let d0 = d.delta_0(gd.gamma_s);
        let Some((_, kc)) = gd.phi_c_index(&c.point(), d.g_th) else {
            parts.push(Verdict::NotResolved);
            notes.push(format!("Γs = {gl}: no φc"));
            continue;
        };
        if kc == 0 {
            parts.push(Verdict::NotResolved);
            notes.push(format!(
                "Γs = {gl}: φc not bracketed (the lowest φ is rigid)"
            ));
            continue;
        }
        let have = gd.seeds_with(FileKind::Gr, kc);
        if have < gd.seeds.len() || have < 2 {
            parts.push(Verdict::NotResolved);
            notes.push(format!(
                "Γs = {gl}: g(r) files of {have} of {} seeds at φ = {} (observe.gr off?)",
                gd.seeds.len(),
                g3(gd.phi[kc])
            ));
            continue;
        }
        let range = (1.0 - d0 - 0.1, 1.1);
        let peak = |w: &[usize], k: usize| {
            gd.mean_file_profile(FileKind::Gr, k, w)
                .and_then(|p| peak_position(&p, range.0, range.1))
        };
        let bin = gd
            .mean_file_profile(FileKind::Gr, kc, &c.point())
            .map(|p| p.spacing())
            .unwrap_or(f64::NAN);
        let iv = c.boot.interval(|w| peak(w, kc));
        let top = gd.phi.len() - 1;
        let top_peak = peak(&c.point(), top);
        let (a, b) = if gd.gamma_s > 0.0 {
            (1.0 - d0 - bin, 1.0 - 0.5 * d0)
        } else {
            (1.0 - bin, 1.0 + bin)
        };
        let v = if gd.gamma_s > 0.0 && d0 < bin {
            notes.push(format!(
                "Γs = {gl}: δ0 = {} is smaller than the bin width {}: d and d − δ0 are not told apart",
                g3(d0),
                g3(bin)
            ));
            Verdict::NotResolved
        } else {
            iv.verdict_in(a, b)
        };
        parts.push(v);
        meas.push(format!(
            "Γs = {gl}: peak at r = {} (φ = {}; r = {} at φ = {}), δ0 = {}, bin {}",
            g3(iv.point),
            g3(gd.phi[kc]),
            top_peak.map_or("-".into(), g3),
            g3(gd.phi[top]),
            g3(d0),
            g3(bin)
        ));
        unc.push(format!("Γs = {gl}: peak {}", iv.text()));
        para.push(format!(
            "At Γs = {gl} (δ0 = {}), the first peak of the seed-mean g(r) at φ = {} is at r = {} \
             (95 % interval {}), {} the claimed window [{}, {}] around r = {}; at the top φ = {} \
             it is at r = {}.",
            g3(d0),
            g3(gd.phi[kc]),
            g3(iv.point),
            iv.text(),
            verdict_word(v),
            g3(a),
            g3(b),
            g3(1.0 - d0),
            g3(gd.phi[top]),
            top_peak.map_or("-".into(), g3)
        ));
    }
    cl.measured = meas.join("; ");
    cl.uncertainty = unc.join("; ");
    cl.note = notes.join("; ");
    if para.is_empty() {
        para.push(format!("No Γs could be tested ({}).", cl.note));
    }
    cl.finish(combine(&parts), para.join(" "))
}

/// Tolerances of claim 9.
pub const PSI_HIGH: f64 = 0.9;
pub const PSI_HALF: (f64, f64) = (0.4, 0.6);
/// The lowest top `phi` that counts as "high `phi`" in claim 9.
pub const HIGH_PHI: f64 = 0.68;

/// Claim 9 (Sect. 4.2, Fig. 7): `Psi_+ → 1` at high `phi`; `Psi_±` → 0.5 as `phi → phi_c`.
pub fn claim_psi(c: &Ctx) -> Claim {
    let d = c.d;
    let cl = Claim::new(
        "9",
        "Ψ+ → 1 at high φ; Ψ+ and Ψ− → 0.5 as φ → φc, for Γs > 0 (Sect. 4.2, Fig. 7)",
        format!(
            "per Γs > 0, seed means: Ψ+ at the top φ (≥ {HIGH_PHI}) ≥ {PSI_HIGH}; Ψ+ and Ψ− at the \
             first state at or above φc in [{}, {}]; 95 % intervals",
            PSI_HALF.0, PSI_HALF.1
        ),
        &["psi_phi"],
    );
    let wet = d.wet();
    if wet.is_empty() {
        return cl.unresolved("the run has no Γs > 0");
    }
    let mut cl = cl;
    cl.few = few_seeds(&wet);
    if !wet.iter().all(|g| g.has("psi_plus") && g.has("psi_minus")) {
        return cl.unresolved("summary.csv lacks psi_plus or psi_minus values");
    }
    let (mut parts, mut meas, mut unc, mut notes, mut para) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for gd in wet {
        let gl = gs_label(gd.gamma_s);
        let top = gd.phi.len() - 1;
        let at =
            |col: &'static str, k: usize| c.boot.interval(move |w| gd.mean(col, w).map(|v| v[k]));
        let hi = at("psi_plus", top);
        let v_hi = if gd.phi[top] < HIGH_PHI {
            notes.push(format!(
                "Γs = {gl}: the top φ = {} is below {HIGH_PHI}",
                g3(gd.phi[top])
            ));
            Verdict::NotResolved
        } else {
            hi.verdict_in(PSI_HIGH, f64::INFINITY)
        };
        let kc = match gd.phi_c_index(&c.point(), d.g_th) {
            Some((_, k)) if k > 0 => Some(k),
            Some(_) => {
                notes.push(format!(
                    "Γs = {gl}: φc not bracketed (the lowest φ is rigid)"
                ));
                None
            }
            None => {
                notes.push(format!("Γs = {gl}: no φc"));
                None
            }
        };
        let (v_lo, lo_text) = match kc {
            Some(k) => {
                let pp = at("psi_plus", k);
                let pm = at("psi_minus", k);
                let v = combine(&[
                    pp.verdict_in(PSI_HALF.0, PSI_HALF.1),
                    pm.verdict_in(PSI_HALF.0, PSI_HALF.1),
                ]);
                meas.push(format!(
                    "Γs = {gl}: Ψ+({}) = {}; Ψ+({}) = {}, Ψ−({}) = {}",
                    g3(gd.phi[top]),
                    g3(hi.point),
                    g3(gd.phi[k]),
                    g3(pp.point),
                    g3(gd.phi[k]),
                    g3(pm.point)
                ));
                unc.push(format!(
                    "Γs = {gl}: Ψ+(top) {}, Ψ+(φc) {}, Ψ−(φc) {}",
                    hi.text(),
                    pp.text(),
                    pm.text()
                ));
                (
                    v,
                    format!(
                        "at φ = {} (first state at or above φc) Ψ+ = {} (interval {}) and Ψ− = {} \
                         (interval {}), {} the claimed [{}, {}]",
                        g3(gd.phi[k]),
                        g3(pp.point),
                        pp.text(),
                        g3(pm.point),
                        pm.text(),
                        verdict_word(v),
                        PSI_HALF.0,
                        PSI_HALF.1
                    ),
                )
            }
            None => {
                meas.push(format!(
                    "Γs = {gl}: Ψ+({}) = {}",
                    g3(gd.phi[top]),
                    g3(hi.point)
                ));
                unc.push(format!("Γs = {gl}: Ψ+(top) {}", hi.text()));
                (Verdict::NotResolved, "near φc it cannot be tested".into())
            }
        };
        parts.push(combine(&[v_hi, v_lo]));
        para.push(format!(
            "At Γs = {gl}, Ψ+ at the top φ = {} is {} (95 % interval {}, {} the claimed ≥ \
             {PSI_HIGH}); {lo_text}.",
            g3(gd.phi[top]),
            g3(hi.point),
            hi.text(),
            verdict_word(v_hi)
        ));
    }
    cl.measured = meas.join("; ");
    cl.uncertainty = unc.join("; ");
    cl.note = notes.join("; ");
    cl.finish(combine(&parts), para.join(" "))
}

/// Tolerance of claim 10: the ratio of the widths of `p(V*)` near `phi_c` and at the top.
pub const WIDTH_RATIO: f64 = 0.10;

/// Claim 10 (Sect. 4.3, Fig. 8): dry `p(V*)` nearly independent of `phi`; wet broadens and
/// its peak moves to lower `V*` as `phi → phi_c`.
pub fn claim_voronoi_pdf(c: &Ctx) -> Claim {
    let d = c.d;
    let cl = Claim::new(
        "10",
        "Dry p(V*) is nearly independent of φ; wet p(V*) (Γs = 3e-3) broadens and its peak moves to lower V* as φ → φc (Sect. 4.3, Fig. 8)",
        format!(
            "between the first state at or above φc and the top φ: width ratio √(Var(V*)_φc / \
             Var(V*)_top) from voronoi_var, and the shift of the peak (bin centre of the \
             largest seed-mean p(V*)) with tolerance one bin (the larger of the two); dry: \
             ratio in [{}, {}] and |shift| ≤ one bin; wet: ratio > {} and shift < −one bin; \
             95 % intervals",
            1.0 - WIDTH_RATIO,
            1.0 + WIDTH_RATIO,
            1.0 + WIDTH_RATIO
        ),
        &["voronoi_pdf", "voronoi_var"],
    );
    let Some(dry) = d.dry() else {
        return cl.unresolved("the run has no Γs = 0");
    };
    let Some(wet) = d.gamma(PANEL_GAMMA_S) else {
        return cl.unresolved("the run has no Γs = 3e-3 (the paper's panel)");
    };
    let mut cl = cl;
    cl.few = few_seeds(&[dry, wet]);
    if !(dry.has("voronoi_var") && wet.has("voronoi_var")) {
        return cl.unresolved("summary.csv has no voronoi_var values (observe.voronoi off?)");
    }
    let (mut parts, mut meas, mut unc, mut notes, mut para) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for gd in [dry, wet] {
        let gl = gs_label(gd.gamma_s);
        let is_wet = gd.gamma_s > 0.0;
        let top = gd.phi.len() - 1;
        let kc = match gd.phi_c_index(&c.point(), d.g_th) {
            Some((_, k)) if k > 0 && k < top => k,
            Some((_, k)) => {
                parts.push(Verdict::NotResolved);
                notes.push(format!(
                    "Γs = {gl}: {}",
                    if k == 0 {
                        "φc not bracketed (the lowest φ is rigid)"
                    } else {
                        "φc at the top φ"
                    }
                ));
                continue;
            }
            None => {
                parts.push(Verdict::NotResolved);
                notes.push(format!("Γs = {gl}: no φc"));
                continue;
            }
        };
        let width = c.boot.interval(|w| {
            let v = gd.mean("voronoi_var", w)?;
            (v[top] > 0.0 && v[kc] >= 0.0).then(|| (v[kc] / v[top]).sqrt())
        });
        let vw = if is_wet {
            width.verdict_in(1.0 + WIDTH_RATIO, f64::INFINITY)
        } else {
            width.verdict_in(1.0 - WIDTH_RATIO, 1.0 + WIDTH_RATIO)
        };
        let files = gd
            .seeds_with(FileKind::Pdf, kc)
            .min(gd.seeds_with(FileKind::Pdf, top));
        let (vs, shift_text) = if files < gd.seeds.len() {
            notes.push(format!(
                "Γs = {gl}: p(V*) files of {files} of {} seeds",
                gd.seeds.len()
            ));
            (
                Verdict::NotResolved,
                "the p(V*) files are missing".to_string(),
            )
        } else {
            let prof = |w: &[usize], k: usize| gd.mean_file_profile(FileKind::Pdf, k, w);
            let bin = [kc, top]
                .iter()
                .filter_map(|&k| prof(&c.point(), k).map(|p| p.spacing()))
                .fold(0.0f64, f64::max);
            let shift = c.boot.interval(|w| {
                let lo = peak_position(&prof(w, kc)?, f64::NEG_INFINITY, f64::INFINITY)?;
                let hi = peak_position(&prof(w, top)?, f64::NEG_INFINITY, f64::INFINITY)?;
                Some(lo - hi)
            });
            let v = if is_wet {
                shift.verdict_in(f64::NEG_INFINITY, -bin)
            } else {
                shift.verdict_in(-bin, bin)
            };
            unc.push(format!(
                "Γs = {gl}: width ratio {}, peak shift {}",
                width.text(),
                shift.text()
            ));
            meas.push(format!(
                "Γs = {gl}: width ratio {} and peak shift {} (bin {}) between φ = {} and {}",
                g3(width.point),
                g3(shift.point),
                g3(bin),
                g3(gd.phi[kc]),
                g3(gd.phi[top])
            ));
            (
                v,
                format!(
                    "the peak of p(V*) moves by {} (95 % interval {}, one bin = {}), {} the \
                     claimed {}",
                    g3(shift.point),
                    shift.text(),
                    g3(bin),
                    verdict_word(v),
                    if is_wet {
                        "shift below −one bin"
                    } else {
                        "|shift| ≤ one bin"
                    }
                ),
            )
        };
        if vs == Verdict::NotResolved && files < gd.seeds.len() {
            meas.push(format!(
                "Γs = {gl}: width ratio {} between φ = {} and {}",
                g3(width.point),
                g3(gd.phi[kc]),
                g3(gd.phi[top])
            ));
            unc.push(format!("Γs = {gl}: width ratio {}", width.text()));
        }
        parts.push(combine(&[vw, vs]));
        para.push(format!(
            "At Γs = {gl}, from φ = {} down to φ = {} the width of p(V*) changes by a factor {} \
             (95 % interval {}, {} the claimed {}), and {shift_text}.",
            g3(gd.phi[top]),
            g3(gd.phi[kc]),
            g3(width.point),
            width.text(),
            verdict_word(vw),
            if is_wet {
                format!("> {}", 1.0 + WIDTH_RATIO)
            } else {
                format!("[{}, {}]", 1.0 - WIDTH_RATIO, 1.0 + WIDTH_RATIO)
            }
        ));
    }
    cl.measured = meas.join("; ");
    cl.uncertainty = unc.join("; ");
    cl.note = notes.join("; ");
    if para.is_empty() {
        para.push(format!("No Γs could be tested ({}).", cl.note));
    }
    cl.finish(combine(&parts), para.join(" "))
}

/// Tolerances of claim 11: relative spread across `Gamma_s`, and the rise below 0.63.
pub const VAR_COLLAPSE: f64 = 0.20;
pub const VAR_RISE: f64 = 0.20;
/// Where the variance starts to rise (paper Sect. 4.3: near the upper inflection of `G`).
pub const VAR_KNEE: f64 = 0.63;

/// Claim 11 (Sect. 4.3, Fig. 9): `Var(V*)` of all `Gamma_s` on one curve, rising below
/// `phi ≈ 0.63`.
pub fn claim_voronoi_var(c: &Ctx) -> Claim {
    let d = c.d;
    let cl = Claim::new(
        "11",
        "Var(V*) of all Γs collapses on one curve, which rises as φ decreases below about 0.63 (Sect. 4.3, Fig. 9)",
        format!(
            "seed-mean Var(V*) at states at or above each Γs's φc; (a) at every φ shared by ≥ 2 \
             Γs: (max − min)/mean < {VAR_COLLAPSE}, largest over φ; (b) every Γs with φc at least \
             one grid step below the state φ63 nearest {VAR_KNEE}: Var(φc)/Var(φ63) > {} ; (c) \
             every Γs: Var(max(φc, φ63))/Var(top) in [{}, {}]; 95 % intervals",
            1.0 + VAR_RISE,
            g3(1.0 / (1.0 + VAR_RISE)),
            1.0 + VAR_RISE
        ),
        &["voronoi_var"],
    );
    let gds: Vec<&GammaData> = d.gammas.iter().filter(|g| g.has("voronoi_var")).collect();
    if gds.is_empty() {
        return cl.unresolved("summary.csv has no voronoi_var values (observe.voronoi off?)");
    }
    if gds.len() < 2 {
        return cl.unresolved("fewer than 2 Γs with voronoi_var");
    }
    let mut cl = cl;
    cl.few = few_seeds(&gds);
    let mut kcs = Vec::new();
    for gd in &gds {
        match gd.phi_c_index(&c.point(), d.g_th) {
            Some((_, k)) if k > 0 => kcs.push(k),
            _ => {
                return cl.unresolved(format!(
                    "φc of Γs = {} not bracketed or absent",
                    gs_label(gd.gamma_s)
                ))
            }
        }
    }
    let (mut parts, mut meas, mut unc, mut notes, mut para) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    // (a) collapse
    let mut phis: Vec<f64> = Vec::new();
    for (gd, &kc) in gds.iter().zip(&kcs) {
        for &p in &gd.phi[kc..] {
            if !phis.iter().any(|q| (q - p).abs() < 1e-9) {
                phis.push(p);
            }
        }
    }
    phis.sort_by(f64::total_cmp);
    let members = |p: f64| -> Vec<(usize, usize)> {
        gds.iter()
            .zip(&kcs)
            .enumerate()
            .filter_map(|(i, (gd, &kc))| {
                let k = gd.phi.iter().position(|q| (q - p).abs() < 1e-9)?;
                (k >= kc).then_some((i, k))
            })
            .collect()
    };
    let shared: Vec<f64> = phis
        .iter()
        .copied()
        .filter(|&p| members(p).len() >= 2)
        .collect();
    if shared.is_empty() {
        parts.push(Verdict::NotResolved);
        notes.push("no φ above φc of 2 or more Γs".into());
    } else {
        let iv = c.boot.interval(|w| {
            let curves: Vec<Vec<f64>> = gds
                .iter()
                .map(|g| g.mean("voronoi_var", w))
                .collect::<Option<_>>()?;
            let mut worst = f64::NEG_INFINITY;
            for &p in &shared {
                let v: Vec<f64> = members(p).iter().map(|&(i, k)| curves[i][k]).collect();
                worst = worst.max(relative_spread(&v)?);
            }
            Some(worst)
        });
        let v = iv.verdict_in(f64::NEG_INFINITY, VAR_COLLAPSE);
        parts.push(v);
        meas.push(format!(
            "collapse: largest spread {} over {} φ",
            g3(iv.point),
            shared.len()
        ));
        unc.push(format!("spread {}", iv.text()));
        para.push(format!(
            "Over the {} φ shared by at least two Γs above their φc, the largest relative spread \
             of Var(V*) is {} (95 % interval {}), {} the claimed < {VAR_COLLAPSE}.",
            shared.len(),
            g3(iv.point),
            iv.text(),
            verdict_word(v)
        ));
    }
    // (b) rise below 0.63 and (c) flat above
    let mut rise_tested = false;
    for (gd, &kc) in gds.iter().zip(&kcs) {
        let gl = gs_label(gd.gamma_s);
        let top = gd.phi.len() - 1;
        let half = 0.5 * gd.phi.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max) + 1e-9;
        let k63 = (0..gd.phi.len())
            .filter(|&k| (gd.phi[k] - VAR_KNEE).abs() <= half)
            .min_by(|&a, &b| {
                (gd.phi[a] - VAR_KNEE)
                    .abs()
                    .total_cmp(&(gd.phi[b] - VAR_KNEE).abs())
                    .then(b.cmp(&a))
            });
        let Some(k63) = k63 else {
            notes.push(format!("Γs = {gl}: no state near φ = {VAR_KNEE}"));
            parts.push(Verdict::NotResolved);
            continue;
        };
        let ratio = |a: usize, b: usize| {
            c.boot.interval(move |w| {
                let v = gd.mean("voronoi_var", w)?;
                (v[b] > 0.0).then(|| v[a] / v[b])
            })
        };
        if k63 > 0 && kc < k63 && gd.phi[kc] <= gd.phi[k63] - (gd.phi[k63] - gd.phi[k63 - 1]) + 1e-9
        {
            rise_tested = true;
            let iv = ratio(kc, k63);
            let v = iv.verdict_in(1.0 + VAR_RISE, f64::INFINITY);
            parts.push(v);
            meas.push(format!(
                "Γs = {gl}: Var({})/Var({}) = {}",
                g3(gd.phi[kc]),
                g3(gd.phi[k63]),
                g3(iv.point)
            ));
            unc.push(format!("Γs = {gl} rise {}", iv.text()));
            para.push(format!(
                "At Γs = {gl}, Var(V*) at φ = {} is {} times that at φ = {} (95 % interval {}), \
                 {} the claimed > {}.",
                g3(gd.phi[kc]),
                g3(iv.point),
                g3(gd.phi[k63]),
                iv.text(),
                verdict_word(v),
                1.0 + VAR_RISE
            ));
        }
        let kf = kc.max(k63);
        if kf < top {
            let iv = ratio(kf, top);
            let v = iv.verdict_in(1.0 / (1.0 + VAR_RISE), 1.0 + VAR_RISE);
            parts.push(v);
            meas.push(format!(
                "Γs = {gl}: Var({})/Var({}) = {}",
                g3(gd.phi[kf]),
                g3(gd.phi[top]),
                g3(iv.point)
            ));
            unc.push(format!("Γs = {gl} above {}", iv.text()));
            para.push(format!(
                "At Γs = {gl}, Var(V*) at φ = {} is {} times that at the top φ = {} (95 % \
                 interval {}), {} the claimed [{}, {}].",
                g3(gd.phi[kf]),
                g3(iv.point),
                g3(gd.phi[top]),
                iv.text(),
                verdict_word(v),
                g3(1.0 / (1.0 + VAR_RISE)),
                1.0 + VAR_RISE
            ));
        }
    }
    if !rise_tested {
        parts.push(Verdict::NotResolved);
        notes.push(format!(
            "no Γs has φc at least one grid step below {VAR_KNEE}: the rise cannot be seen"
        ));
    }
    cl.measured = meas.join("; ");
    cl.uncertainty = unc.join("; ");
    cl.note = notes.join("; ");
    if para.is_empty() {
        para.push(format!("Nothing could be tested ({}).", cl.note));
    }
    cl.finish(combine(&parts), para.join(" "))
}

/// Index of the first state at or above `phi_c` of the seed-mean `G` (full data), or why
/// near-`phi_c` statements cannot be tested: no `phi_c`, or `phi_c` not bracketed (the lowest
/// sampled `phi` already rigid, so the true `phi_c` lies below the grid).
fn bracketed_kc(gd: &GammaData, c: &Ctx) -> Result<usize, String> {
    match gd.phi_c_index(&c.point(), c.d.g_th) {
        None => Err("no φc".into()),
        Some((_, 0)) => Err("φc not bracketed (the lowest φ is rigid)".into()),
        Some((_, k)) => Ok(k),
    }
}

/// Log–log slope of `G` against `x_col` (minus `shift`) over states `ks` of seed means.
fn slope_over(
    gd: &GammaData,
    x_col: &str,
    shift: f64,
    ks: &[usize],
    w: &[usize],
) -> Option<(f64, f64)> {
    let g = gd.mean("G", w)?;
    let x = gd.mean(x_col, w)?;
    let xs: Vec<f64> = ks.iter().map(|&k| x[k] - shift).collect();
    let ys: Vec<f64> = ks.iter().map(|&k| g[k]).collect();
    loglog_slope(&xs, &ys)
}

/// States at or above `phi_c` (full data) where `G > 0` and `x_col − shift > 0`.
fn positive_states(gd: &GammaData, x_col: &str, shift: f64, c: &Ctx) -> Result<Vec<usize>, String> {
    let kc = bracketed_kc(gd, c)?;
    let g = gd.mean("G", &c.point()).ok_or("no G values")?;
    let x = gd
        .mean(x_col, &c.point())
        .ok_or_else(|| format!("summary.csv has no column {x_col}"))?;
    Ok((kc..gd.phi.len())
        .filter(|&k| g[k] > 0.0 && x[k] - shift > 0.0)
        .collect())
}

/// Claims 12a, 12b (App. B, Figs. B1, B2): dry `G ~ P^(1/2)`, `G ~ Z − Z_iso`.
pub fn claim_dry_g_scaling(c: &Ctx, z: bool) -> Claim {
    let d = c.d;
    let (id, x_col, shift, target, name) = if z {
        ("12b", "Z", Z_ISO, 1.0, "Z − Z_iso")
    } else {
        ("12a", "P", 0.0, 0.5, "P")
    };
    let tol = 0.2 * target;
    let cl = Claim::new(
        id,
        &format!(
            "Dry G ∝ {}{} (App. B, Fig. {})",
            name,
            if z { "" } else { "^(1/2)" },
            if z { "B2" } else { "B1" }
        ),
        format!(
            "log–log least-squares slope of the seed-mean G against {name} over the states at or \
             above φc with both positive (≥ 3); must be in [{}, {}] (±20 %); the deciding \
             interval is the 95 % bootstrap interval widened to ± 2 fit standard errors",
            g3(target - tol),
            g3(target + tol)
        ),
        &[if z { "G_Z" } else { "G_P" }],
    );
    let Some(dry) = d.dry() else {
        return cl.unresolved("the run has no Γs = 0");
    };
    let mut cl = cl;
    cl.few = few_seeds(&[dry]);
    let ks = match positive_states(dry, x_col, shift, c) {
        Ok(ks) => ks,
        Err(why) => return cl.unresolved(format!("Γs = 0: {why}")),
    };
    if ks.len() < 3 {
        return cl.unresolved(format!(
            "{} state(s) above φc with G > 0 and {name} > 0: the fit needs 3",
            ks.len()
        ));
    }
    let Some((s, se)) = slope_over(dry, x_col, shift, &ks, &c.point()) else {
        return cl.unresolved("the fit failed");
    };
    let iv = c
        .boot
        .interval(|w| slope_over(dry, x_col, shift, &ks, w).map(|x| x.0))
        .widen(2.0 * se);
    let v = iv.verdict_in(target - tol, target + tol);
    cl.measured = format!(
        "slope {} ± {} (fit) over {} states, φ = {} to {}",
        g3(s),
        g3(se),
        ks.len(),
        g3(dry.phi[ks[0]]),
        g3(dry.phi[ks[ks.len() - 1]])
    );
    cl.uncertainty = format!("95 % interval {} (with ± 2 fit errors)", iv.text());
    let p = format!(
        "Over the {} dry states from φ = {} to {}, the log–log slope of G against {name} is {} \
         (fit standard error {}; deciding interval {}), {} the claimed [{}, {}].",
        ks.len(),
        g3(dry.phi[ks[0]]),
        g3(dry.phi[ks[ks.len() - 1]]),
        g3(s),
        g3(se),
        iv.text(),
        verdict_word(v),
        g3(target - tol),
        g3(target + tol)
    );
    cl.finish(v, p)
}

/// States near `phi_c` and far from it used by claim 12c.
pub const NEAR_FAR_STATES: usize = 3;

/// Claim 12c (App. B, Figs. B1, B2): for wet spheres the dry scalings break near `phi_c`.
pub fn claim_wet_scaling_broken(c: &Ctx) -> Claim {
    let d = c.d;
    let n = NEAR_FAR_STATES;
    let cl = Claim::new(
        "12c",
        "For Γs > 0 the power laws G ∝ P^α and G ∝ Z − Z_iso break down near φc (App. B, Figs. B1, B2)",
        format!(
            "per Γs > 0, log–log slopes of the seed-mean G against P and against Z − 6 over the \
             {n} states nearest φc and the {n} highest (positive values, disjoint); the break \
             Δ = slope(near) − slope(far) must exceed 0.2 (G–P) and 0.4 (G–Z) in magnitude (40 % \
             of the dry exponent); 95 % bootstrap interval widened to ± 2 combined fit errors; \
             both relations, every Γs"
        ),
        &["G_P", "G_Z"],
    );
    let wet = d.wet();
    if wet.is_empty() {
        return cl.unresolved("the run has no Γs > 0");
    }
    let mut cl = cl;
    cl.few = few_seeds(&wet);
    let (mut parts, mut meas, mut unc, mut notes, mut para) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for gd in wet {
        let gl = gs_label(gd.gamma_s);
        for (x_col, shift, tol, name) in [("P", 0.0, 0.2, "P"), ("Z", Z_ISO, 0.4, "Z − Z_iso")] {
            let ks = match positive_states(gd, x_col, shift, c) {
                Ok(ks) => ks,
                Err(why) => {
                    parts.push(Verdict::NotResolved);
                    notes.push(format!("Γs = {gl}, G–{name}: {why}"));
                    continue;
                }
            };
            if ks.len() < 2 * n {
                parts.push(Verdict::NotResolved);
                notes.push(format!(
                    "Γs = {gl}, G–{name}: {} positive states above φc, {} needed",
                    ks.len(),
                    2 * n
                ));
                continue;
            }
            let near = &ks[..n];
            let far = &ks[ks.len() - n..];
            let fit = |w: &[usize]| -> Option<(f64, f64, f64, f64)> {
                let a = slope_over(gd, x_col, shift, near, w)?;
                let b = slope_over(gd, x_col, shift, far, w)?;
                Some((a.0, a.1, b.0, b.1))
            };
            let Some((sn, sen, sf, sef)) = fit(&c.point()) else {
                parts.push(Verdict::NotResolved);
                notes.push(format!("Γs = {gl}, G–{name}: fit failed"));
                continue;
            };
            let se = (sen * sen + sef * sef).sqrt();
            let iv = c
                .boot
                .interval(|w| fit(w).map(|f| f.0 - f.2))
                .widen(2.0 * se);
            let v = iv.verdict_outside(-tol, tol);
            parts.push(v);
            meas.push(format!(
                "Γs = {gl}, G–{name}: slope {} near φc (φ ≤ {}), {} far (φ ≥ {}), Δ = {}",
                g3(sn),
                g3(gd.phi[near[n - 1]]),
                g3(sf),
                g3(gd.phi[far[0]]),
                g3(iv.point)
            ));
            unc.push(format!("Γs = {gl}, G–{name}: Δ {}", iv.text()));
            para.push(format!(
                "At Γs = {gl}, the log–log slope of G against {name} is {} over the {n} states \
                 nearest φc and {} over the {n} highest; the difference {} (deciding interval {}) \
                 is {} the claimed |Δ| > {}.",
                g3(sn),
                g3(sf),
                g3(iv.point),
                iv.text(),
                match v {
                    Verdict::Reproduced => "inside",
                    Verdict::NotReproduced => "outside",
                    Verdict::NotResolved => "not decidably inside or outside",
                },
                tol
            ));
        }
    }
    cl.measured = meas.join("; ");
    cl.uncertainty = unc.join("; ");
    cl.note = notes.join("; ");
    if para.is_empty() {
        para.push(format!("Nothing could be tested ({}).", cl.note));
    }
    cl.finish(combine(&parts), para.join(" "))
}

/// States of the linear fit of `P` that gives `phi_c` in claims 13.
pub const LINEAR_P_STATES: usize = 3;

/// Claims 13a–d (SPEC §5, O'Hern et al. 2003): dry `phi_c ≈ 0.64`, `P ~ Δphi`,
/// `G ~ Δphi^(1/2)`, `Z − Z_iso ~ Δphi^(1/2)`.
pub fn claims_ohern(c: &Ctx) -> Vec<Claim> {
    let d = c.d;
    type Spec<'a> = (&'a str, &'a str, (f64, f64), &'a [&'static str]);
    let specs: [Spec; 4] = [
        (
            "13a",
            "Dry φc ≈ 0.64 (O'Hern et al. 2003, monodisperse 3D)",
            (0.63, 0.65),
            &["phi_c", "P_phi"],
        ),
        (
            "13b",
            "Dry P ∝ (φ − φc) (O'Hern et al. 2003)",
            (0.8, 1.2),
            &["P_phi"],
        ),
        (
            "13c",
            "Dry G ∝ (φ − φc)^(1/2) (O'Hern et al. 2003)",
            (0.4, 0.6),
            &["G_phi"],
        ),
        (
            "13d",
            "Dry Z − Z_iso ∝ (φ − φc)^(1/2) (O'Hern et al. 2003)",
            (0.4, 0.6),
            &["Z_phi"],
        ),
    ];
    let zc = d.dry().map_or("Z", |g| {
        if g.has("Z_no_rattlers") {
            "Z_no_rattlers"
        } else {
            "Z"
        }
    });
    let tests = [
        format!(
            "φc from a least-squares line through the seed-mean P of the first {LINEAR_P_STATES} \
             states at or above phi_c_stable with P > 0 (P = a (φ − φc)); must be in [0.63, 0.65]; \
             95 % interval"
        ),
        "log–log slope of P against φ − φc (φc of 13a) over the states at or above phi_c_stable; \
         in [0.8, 1.2]; 95 % bootstrap interval widened to ± 2 fit errors"
            .to_string(),
        "log–log slope of G against φ − φc (as 13b); in [0.4, 0.6]".to_string(),
        format!(
            "log–log slope of {zc} − 6 against φ − φc (as 13b, positive values); in [0.4, 0.6]"
        ),
    ];
    let mut out: Vec<Claim> = specs
        .iter()
        .zip(&tests)
        .map(|(s, t)| Claim::new(s.0, s.1, t.clone(), s.3))
        .collect();
    let Some(dry) = d.dry() else {
        return out
            .into_iter()
            .map(|c| c.unresolved("the run has no Γs = 0"))
            .collect();
    };
    let few = few_seeds(&[dry]);
    for c in &mut out {
        c.few.clone_from(&few);
    }
    let stat = |w: &[usize]| -> Option<Scaling> {
        let g = dry.mean("G", w)?;
        let p = dry.mean("P", w)?;
        let z: Vec<f64> = dry.mean(zc, w)?.iter().map(|v| v - Z_ISO).collect();
        let pc = phi_c_of_curve(&dry.phi, &g, d.g_th)?;
        let kc = first_at_or_above(&dry.phi, pc)?;
        jamming_scaling(&dry.phi, &p, &g, &z, kc, LINEAR_P_STATES)
    };
    if let Err(why) = bracketed_kc(dry, c) {
        return out
            .into_iter()
            .map(|c| c.unresolved(format!("Γs = 0: {why}")))
            .collect();
    }
    let (point, samples) = c.boot.eval(stat);
    let Some((pc0, exps)) = point else {
        return out
            .into_iter()
            .map(|c| {
                c.unresolved(format!(
                    "fewer than {LINEAR_P_STATES} dry states at or above φc with P > 0 for the \
                     linear fit"
                ))
            })
            .collect();
    };
    let notes_common = "φc from the linear fit of P near jamming (not phi_c_stable); P's exponent \
                        is close to 1 by construction over the states of that fit";
    // 13a
    let iv = Interval::new(
        pc0,
        &samples
            .iter()
            .map(|s| s.as_ref().map(|x| x.0))
            .collect::<Vec<_>>(),
    );
    let v = iv.verdict_in(specs[0].2 .0, specs[0].2 .1);
    let c0 = std::mem::replace(&mut out[0], Claim::new("", "", "", &[]));
    let mut c0 = c0;
    c0.measured = format!("φc = {}", g3(pc0));
    c0.uncertainty = format!("95 % interval {}", iv.text());
    c0.note = "φc from the linear fit of P near jamming (not phi_c_stable)".into();
    let para = format!(
        "A line through the dry seed-mean P of the first {LINEAR_P_STATES} states above φc \
         vanishes at φc = {} (95 % interval {}), {} the claimed [{}, {}].",
        g3(pc0),
        iv.text(),
        verdict_word(v),
        specs[0].2 .0,
        specs[0].2 .1
    );
    out[0] = c0.finish(v, para);
    // 13b-d
    let names = ["P", "G", &format!("{zc} − 6")];
    for i in 0..3 {
        let cl = std::mem::replace(&mut out[i + 1], Claim::new("", "", "", &[]));
        let Some((e, se)) = exps[i] else {
            out[i + 1] = cl.unresolved(format!(
                "fewer than 3 dry states above φc = {} with {} > 0",
                g3(pc0),
                names[i]
            ));
            continue;
        };
        let iv = Interval::new(
            e,
            &samples
                .iter()
                .map(|s| s.as_ref().and_then(|x| x.1[i]).map(|x| x.0))
                .collect::<Vec<_>>(),
        )
        .widen(2.0 * se);
        let (a, b) = specs[i + 1].2;
        let v = iv.verdict_in(a, b);
        let mut cl = cl;
        cl.measured = format!("exponent {} ± {} (fit), φc = {}", g3(e), g3(se), g3(pc0));
        cl.uncertainty = format!("95 % interval {} (with ± 2 fit errors)", iv.text());
        cl.note = notes_common.into();
        let para = format!(
            "Against φ − φc with φc = {}, the dry seed-mean {} grows with exponent {} (fit \
             standard error {}; deciding interval {}), {} the claimed [{a}, {b}].",
            g3(pc0),
            names[i],
            g3(e),
            g3(se),
            iv.text(),
            verdict_word(v)
        );
        out[i + 1] = cl.finish(v, para);
    }
    out
}

/// Every claim, in order.
pub fn all_claims(c: &Ctx) -> Vec<Claim> {
    let mut v = vec![
        claim_phi_c(c),
        claim_dry_g_no_inflection(c),
        claim_wet_g_two_inflections(c),
        claim_p_near_phi_c(c),
        claim_p_high_phi(c),
        claim_b(c, "B", "6"),
        claim_b(c, "B_linear", "6b"),
        claim_z_inflections(c),
        claim_gr_peak(c),
        claim_psi(c),
        claim_voronoi_pdf(c),
        claim_voronoi_var(c),
        claim_dry_g_scaling(c, false),
        claim_dry_g_scaling(c, true),
        claim_wet_scaling_broken(c),
    ];
    v.extend(claims_ohern(c));
    v
}

// ---------------------------------------------------------------------------------------
// bootstrap tables

/// `inflections_bootstrap.csv`: per `Gamma_s` and quantity, each inflection of the full data
/// with the mean and 16/84 % percentiles of the same-rank inflection over the resamples with
/// as many inflections, and the shares of resamples with 0, 1, 2, ≥ 3.
pub fn inflections_table(c: &Ctx) -> Table {
    let mut t = Table::new(&[
        "gamma_s",
        "quantity",
        "n_seeds",
        "n_inflections",
        "rank",
        "phi_inflection",
        "boot_mean",
        "boot_p16",
        "boot_p84",
        "n_resamples_same_count",
        "share_0",
        "share_1",
        "share_2",
        "share_3plus",
        "n_resamples_defined",
        "bandwidth",
        "note",
    ]);
    for (gd, (g, z)) in c.d.gammas.iter().zip(&c.infl) {
        for (name, set) in [("G", g), ("Z_minus_Z_iso", z)] {
            let defined: Vec<&Vec<f64>> = set.samples.iter().flatten().collect();
            let nd = defined.len().max(1) as f64;
            let share = |pred: &dyn Fn(usize) -> bool| {
                f(defined.iter().filter(|v| pred(v.len())).count() as f64 / nd)
            };
            let shares = [
                share(&|n| n == 0),
                share(&|n| n == 1),
                share(&|n| n == 2),
                share(&|n| n >= 3),
            ];
            let base =
                |n_pt: String, rank: String, phi: String, stats: [String; 4], note: String| {
                    let mut r = vec![
                        f(gd.gamma_s),
                        name.to_string(),
                        gd.seeds.len().to_string(),
                        n_pt,
                        rank,
                        phi,
                    ];
                    r.extend(stats);
                    r.extend(shares.iter().cloned());
                    r.push(defined.len().to_string());
                    r.push(f(c.d.bandwidth));
                    r.push(note);
                    r
                };
            let empty4 = || [String::new(), String::new(), String::new(), String::new()];
            match &set.point {
                Err(e) => t.push(base(
                    String::new(),
                    String::new(),
                    String::new(),
                    empty4(),
                    e.clone(),
                )),
                Ok(v) if v.is_empty() => t.push(base(
                    "0".into(),
                    String::new(),
                    String::new(),
                    empty4(),
                    String::new(),
                )),
                Ok(v) => {
                    let same: Vec<&&Vec<f64>> =
                        defined.iter().filter(|s| s.len() == v.len()).collect();
                    for (k, &x) in v.iter().enumerate() {
                        let samples: Vec<Option<f64>> = same.iter().map(|s| Some(s[k])).collect();
                        let iv = Interval::new(x, &samples);
                        let stats = if same.is_empty() {
                            empty4()
                        } else {
                            [f(iv.mean), f(iv.p16), f(iv.p84), same.len().to_string()]
                        };
                        t.push(base(
                            v.len().to_string(),
                            (k + 1).to_string(),
                            f(x),
                            stats,
                            String::new(),
                        ));
                    }
                }
            }
        }
    }
    t
}

/// `phi_c_bootstrap.csv`: per `Gamma_s`, the seed mean of the per-seed [`phi_c_stable`],
/// [`phi_c_stable`] of the seed-mean `G`, and the bootstrap of the former.
pub fn phi_c_table(c: &Ctx) -> Table {
    let mut t = Table::new(&[
        "gamma_s",
        "n_seeds",
        "n_bracketed",
        "phi_c_seed_mean",
        "phi_c_of_mean_G",
        "boot_mean",
        "boot_p2.5",
        "boot_p16",
        "boot_p84",
        "boot_p97.5",
        "n_resamples_defined",
        "g_th",
    ]);
    for gd in &c.d.gammas {
        let per = gd.per_seed_phi_c(c.d.g_th);
        let vals: Vec<Option<f64>> = per.iter().map(|x| x.0).collect();
        let iv = c.boot.interval(|w| gd.mean_of_seeds(&vals, w));
        let of_mean = gd
            .mean("G", &c.point())
            .and_then(|g| phi_c_stable(&gd.phi, &g, c.d.g_th));
        let opt = |x: f64| if x.is_finite() { f(x) } else { String::new() };
        t.push(vec![
            f(gd.gamma_s),
            gd.seeds.len().to_string(),
            per.iter().filter(|x| x.1).count().to_string(),
            opt(iv.point),
            of_mean.map_or(String::new(), f),
            opt(iv.mean),
            opt(iv.lo),
            opt(iv.p16),
            opt(iv.p84),
            opt(iv.hi),
            iv.defined.to_string(),
            f(c.d.g_th),
        ]);
    }
    t
}

// ---------------------------------------------------------------------------------------
// the report

/// How to run the report.
#[derive(Debug, Clone)]
pub struct ReportOptions {
    pub run_dir: PathBuf,
    pub out: PathBuf,
    /// Bootstrap resamples.
    pub bootstrap: usize,
    /// Seed of the resampling.
    pub seed: u64,
}

/// What the report wrote.
#[derive(Debug, Clone)]
pub struct ReportSummary {
    pub claims: Vec<Claim>,
    pub files: Vec<PathBuf>,
}

const INVESTIGATION_OPEN: &str = "<!-- investigation -->";
const INVESTIGATION_CLOSE: &str = "<!-- /investigation -->";

/// The investigation section of an existing README (markers included), if any.
pub fn investigation_section(readme: &str) -> Option<String> {
    let a = readme.find(INVESTIGATION_OPEN)?;
    let b = readme[a..].find(INVESTIGATION_CLOSE)? + a + INVESTIGATION_CLOSE.len();
    Some(readme[a..b].to_string())
}

fn toml_get<'a>(v: &'a toml::Value, path: &[&str]) -> Option<&'a toml::Value> {
    path.iter().try_fold(v, |v, k| v.get(k))
}

fn toml_f64(v: &toml::Value, path: &[&str]) -> Option<f64> {
    toml_get(v, path).and_then(|x| x.as_float().or_else(|| x.as_integer().map(|i| i as f64)))
}

fn toml_text(v: &toml::Value, path: &[&str]) -> String {
    match toml_get(v, path) {
        None => "-".into(),
        Some(toml::Value::String(s)) => s.clone(),
        Some(toml::Value::Float(x)) => format!("{x}"),
        Some(other) => other.to_string(),
    }
}

fn phi_grid_text(scene: &toml::Value) -> String {
    match toml_get(scene, &["protocol", "phi"]) {
        Some(toml::Value::Array(a)) => {
            let v: Vec<String> = a
                .iter()
                .filter_map(|x| x.as_float().or_else(|| x.as_integer().map(|i| i as f64)))
                .map(g3)
                .collect();
            format!("{} ({} states)", v.join(", "), v.len())
        }
        Some(t @ toml::Value::Table(_)) => format!(
            "{} to {} step {}",
            toml_text(t, &["from"]),
            toml_text(t, &["to"]),
            toml_text(t, &["step"])
        ),
        _ => "-".into(),
    }
}

fn md_escape(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

fn distinct(summary: &Table, col: &str) -> String {
    let Some(k) = summary.col(col) else {
        return "(no column)".into();
    };
    let v: BTreeSet<&str> = summary.rows.iter().map(|r| r[k].as_str()).collect();
    v.into_iter().collect::<Vec<_>>().join(", ")
}

/// Parse `summary.csv` into rows; `gamma_s`, `phi`, `seed`, `G`, `P` are required.
pub fn summary_rows(summary: &Table, path: &Path) -> Res<Vec<Row>> {
    let need = |c: &str| -> Res<usize> {
        summary
            .col(c)
            .ok_or_else(|| format!("{}: no column `{c}`", path.display()).into())
    };
    let (cg, cp, cs) = (need("gamma_s")?, need("phi")?, need("seed")?);
    need("G")?;
    need("P")?;
    let numeric: Vec<(usize, &String)> = summary
        .header
        .iter()
        .enumerate()
        .filter(|(k, h)| {
            ![cg, cp, cs].contains(k)
                && summary
                    .rows
                    .iter()
                    .any(|r| r[*k].trim().parse::<f64>().is_ok())
                && !matches!(
                    h.as_str(),
                    "g_method" | "b_method" | "convention" | "integrator" | "relaxation"
                )
        })
        .collect();
    let mut rows = Vec::new();
    for (line, r) in summary.rows.iter().enumerate() {
        let num = |k: usize, what: &str| -> Res<f64> {
            r[k].trim().parse::<f64>().map_err(|_| {
                format!(
                    "{}, row {}: `{what}` = `{}` is not a number",
                    path.display(),
                    line + 2,
                    r[k]
                )
                .into()
            })
        };
        let seed = r[cs].trim().parse::<u64>().map_err(|_| {
            format!(
                "{}, row {}: seed `{}` is not an integer",
                path.display(),
                line + 2,
                r[cs]
            )
        })?;
        let vals = numeric
            .iter()
            .map(|(k, h)| {
                (
                    (*h).clone(),
                    r[*k].trim().parse::<f64>().unwrap_or(f64::NAN),
                )
            })
            .collect();
        rows.push((num(cg, "gamma_s")?, seed, num(cp, "phi")?, vals));
    }
    if rows.is_empty() {
        return Err(format!("{}: no rows", path.display()).into());
    }
    Ok(rows)
}

/// Figures and the paper's figure each reproduces.
const FIGURES: &[(&str, &str)] = &[
    (
        "force_curve",
        "Fig. 1: static force along approach and separation",
    ),
    ("G_phi", "Fig. 2: G against φ, inflection points open"),
    ("P_phi", "Fig. 3: P against φ, inset near φc"),
    ("B_phi", "Fig. 4: B against φ"),
    (
        "Z_phi",
        "Fig. 5: Z − Z_iso against φ, inflection points open",
    ),
    ("gr_panels", "Fig. 6: g(r), Γs = 0 and 3e-3"),
    ("psi_phi", "Fig. 7: Ψ+ (open) and Ψ− (filled)"),
    ("voronoi_pdf", "Fig. 8: p(V*), Γs = 0 and 3e-3"),
    ("voronoi_var", "Fig. 9: Var(V*)"),
    ("phi_c", "Fig. A1: φc against Γs"),
    ("G_P", "Fig. B1: G against P with P^(1/2)"),
    ("G_Z", "Fig. B2: G against Z − Z_iso with slope 1"),
];

/// Write the report of `opts.run_dir` into `opts.out` (see the module documentation).
pub fn paper_report(opts: &ReportOptions) -> Res<ReportSummary> {
    if opts.bootstrap < 20 {
        return Err(format!(
            "--bootstrap {}: at least 20 resamples are needed for 95 % intervals",
            opts.bootstrap
        )
        .into());
    }
    let run = &opts.run_dir;
    let scene_path = run.join("scene.toml");
    let scene_text = std::fs::read_to_string(&scene_path).map_err(|e| {
        format!(
            "{}: {e} (RUN_DIR must be a folder written by `wetjam run`)",
            scene_path.display()
        )
    })?;
    let scene: toml::Value = toml::from_str(&scene_text)
        .map_err(|e| format!("{}: not a TOML scene: {e}", scene_path.display()))?;
    let summary_path = run.join("summary.csv");
    if !summary_path.exists() {
        return Err(format!(
            "{}: not found (the run is unfinished or sharded: `wetjam merge {}` writes it)",
            summary_path.display(),
            run.display()
        )
        .into());
    }
    let summary = Table::read(&summary_path)?;
    let rows = summary_rows(&summary, &summary_path)?;

    let g_th = toml_f64(&scene, &["observe", "g_th"]).unwrap_or(1e-4);
    let bandwidth = toml_f64(&scene, &["observe", "inflection_bandwidth"]).unwrap_or(0.01);
    let conv_name = summary
        .col("convention")
        .and_then(|k| summary.rows.first().map(|r| r[k].clone()))
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| toml_text(&scene, &["contact", "convention"]));
    let convention: Convention = conv_name.parse().unwrap_or_default();
    let contact = ContactParams {
        k_n: toml_f64(&scene, &["contact", "k_n"]).unwrap_or(1.0),
        theta: toml_f64(&scene, &["contact", "theta"]).unwrap_or(std::f64::consts::PI / 9.0),
        v_b: toml_f64(&scene, &["contact", "v_b"]).unwrap_or(7.5e-11),
        convention,
        ..ContactParams::default()
    };
    let mut data = RunData::from_rows(&rows, g_th, bandwidth, contact);
    let n_files = data.load_profiles(run);
    let boot = Boot::new(data.seeds.len(), opts.bootstrap, opts.seed);
    let ctx = Ctx::new(&data, &boot);
    let claims = all_claims(&ctx);

    let out = &opts.out;
    let mut files = Vec::new();
    // claims.csv
    let mut t = Table::new(&[
        "id",
        "statement",
        "test",
        "measured",
        "uncertainty",
        "verdict",
        "note",
    ]);
    for c in &claims {
        t.push(vec![
            c.id.clone(),
            c.statement.clone(),
            c.test.clone(),
            c.measured.clone(),
            c.uncertainty.clone(),
            c.verdict.as_str().into(),
            c.note.clone(),
        ]);
    }
    t.write(&out.join("claims.csv"))?;
    files.push(out.join("claims.csv"));
    // tables
    let tables = out.join("tables");
    for name in [
        "summary.csv",
        "summary_mean.csv",
        "phi_c.csv",
        "inflections.csv",
        "units.csv",
    ] {
        let src = run.join(name);
        if let Ok(bytes) = std::fs::read(&src) {
            atomic_write(&tables.join(name), &bytes)?;
            files.push(tables.join(name));
        }
    }
    inflections_table(&ctx).write(&tables.join("inflections_bootstrap.csv"))?;
    phi_c_table(&ctx).write(&tables.join("phi_c_bootstrap.csv"))?;
    files.push(tables.join("inflections_bootstrap.csv"));
    files.push(tables.join("phi_c_bootstrap.csv"));
    // figures
    let (figs, fig_note) = copy_or_draw_figures(run, &out.join("figures"))?;
    files.extend(figs.iter().cloned());

    let readme_path = out.join("README.md");
    let investigation = std::fs::read_to_string(&readme_path)
        .ok()
        .and_then(|s| investigation_section(&s));
    let readme = readme_text(&ReadmeInput {
        opts,
        scene: &scene,
        summary: &summary,
        data: &data,
        claims: &claims,
        n_files,
        figures: &figs,
        fig_note: &fig_note,
        investigation: investigation.as_deref(),
    });
    atomic_write(&readme_path, readme.as_bytes())?;
    files.push(readme_path);
    Ok(ReportSummary { claims, files })
}

/// Copy `run/figures/*.png|svg` into `dir`; when the run has none, draw them from its
/// tables with [`crate::report::figures::figures_into`] (needs a scene this version reads).
fn copy_or_draw_figures(run: &Path, dir: &Path) -> Res<(Vec<PathBuf>, String)> {
    let src = run.join("figures");
    let mut out = Vec::new();
    if let Ok(rd) = std::fs::read_dir(&src) {
        let mut names: Vec<PathBuf> = rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| matches!(p.extension().and_then(|e| e.to_str()), Some("png" | "svg")))
            .collect();
        names.sort();
        for p in names {
            let name = p.file_name().expect("a file").to_owned();
            let bytes = std::fs::read(&p).map_err(|e| format!("{}: {e}", p.display()))?;
            atomic_write(&dir.join(&name), &bytes)?;
            out.push(dir.join(name));
        }
    }
    if !out.is_empty() {
        return Ok((out, format!("copied from {}", src.display())));
    }
    let drawn = (|| -> Res<Vec<PathBuf>> {
        let scene = crate::scene::Scene::from_file(&run.join("scene.toml"))?;
        let summary = Table::read(&run.join("summary.csv"))?;
        let phic = Table::read(&run.join("phi_c.csv"))?;
        let infl = Table::read(&run.join("inflections.csv"))?;
        crate::report::figures::figures_into(run, dir, &scene, &summary, &phic, &infl, true)
    })();
    Ok(match drawn {
        Ok(v) => (
            v,
            format!(
                "drawn by paper-report from the run's tables ({} has no figures: observe.figures = false)",
                src.display()
            ),
        ),
        Err(e) => (Vec::new(), format!("none: {} has no figures and drawing them failed: {e}", src.display())),
    })
}

struct ReadmeInput<'a> {
    opts: &'a ReportOptions,
    scene: &'a toml::Value,
    summary: &'a Table,
    data: &'a RunData,
    claims: &'a [Claim],
    n_files: usize,
    figures: &'a [PathBuf],
    fig_note: &'a str,
    investigation: Option<&'a str>,
}

fn readme_text(r: &ReadmeInput) -> String {
    let mut s = String::new();
    let sc = r.scene;
    let d = r.data;
    let _ = writeln!(
        s,
        "# Paper report: {} ({})\n",
        toml_text(sc, &["name"]),
        r.opts.run_dir.display()
    );
    let _ = writeln!(
        s,
        "The statements of Yoshii & Otsuki, \"Mechanical and geometrical properties of jammed wet \
         granular materials\" (Sect. 3, 4, App. A, B; SPEC §5), tested against the run folder \
         `{}` by `wetjam paper-report`. Reduced units: d = m = k_n = 1.\n",
        r.opts.run_dir.display()
    );
    let _ = writeln!(s, "## Run\n");
    let seeds_scene = toml_text(sc, &["system", "seeds"]);
    let _ = writeln!(s, "- N = {}", toml_text(sc, &["system", "n"]));
    let _ = writeln!(
        s,
        "- seeds: scene {seeds_scene}; in summary.csv {} ({})",
        d.seeds
            .iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join(", "),
        d.seeds.len()
    );
    let _ = writeln!(
        s,
        "- Γs: scene {}; in summary.csv {}",
        toml_text(sc, &["contact", "gamma_s"]),
        d.gammas
            .iter()
            .map(|g| format!(
                "{} ({} seeds, {} φ)",
                gs_label(g.gamma_s),
                g.seeds.len(),
                g.phi.len()
            ))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let _ = writeln!(s, "- φ grid: {}", phi_grid_text(sc));
    let _ = writeln!(
        s,
        "\n| setting | scene.toml | summary.csv |\n| --- | --- | --- |"
    );
    for (key, path) in [
        ("relaxation", &["protocol", "relaxation"][..]),
        ("dphi", &["protocol", "dphi"]),
        ("t_th", &["protocol", "t_th"]),
        ("t_check_every", &["protocol", "t_check_every"]),
        ("g_method", &["shear", "g_method"]),
        ("qs_events", &["shear", "qs_events"]),
        ("b_method", &["shear", "b_method"]),
        ("convention", &["contact", "convention"]),
        ("integrator", &["protocol", "integrator"]),
        ("dt", &["protocol", "dt"]),
        ("omega", &["shear", "omega"]),
        ("gamma_0", &["shear", "gamma_0"]),
        ("n_cyc", &["shear", "n_cyc"]),
    ] {
        let _ = writeln!(
            s,
            "| {key} | {} | {} |",
            md_escape(&toml_text(sc, path)),
            md_escape(&distinct(r.summary, key))
        );
    }
    let _ = writeln!(
        s,
        "\nAnalysis: G_th = {}, inflection bandwidth h = {}, δ0(3e-3) = {} ({} convention), {} \
         bootstrap resamples of the seeds (seed {}), 95 % intervals; {} per-state g(r) / p(V*) \
         files read.",
        g3(d.g_th),
        g3(d.bandwidth),
        g3(d.delta_0(PANEL_GAMMA_S)),
        d.contact.convention.name(),
        r.opts.bootstrap,
        r.opts.seed,
        r.n_files
    );
    match Table::read(&r.opts.run_dir.join("units.csv")) {
        Ok(u) => {
            let (cs, cg, cseed, cm) = (
                u.col("status"),
                u.col("gamma_s"),
                u.col("seed"),
                u.col("message"),
            );
            if let (Some(cs), Some(cg), Some(cseed)) = (cs, cg, cseed) {
                let bad: Vec<String> = u
                    .rows
                    .iter()
                    .filter(|row| row[cs] != "done")
                    .map(|row| {
                        format!(
                            "Γs = {} seed {} {}{}",
                            row[cg],
                            row[cseed],
                            row[cs],
                            cm.map_or(String::new(), |m| if row[m].is_empty() {
                                String::new()
                            } else {
                                format!(" ({})", row[m])
                            })
                        )
                    })
                    .collect();
                let _ = writeln!(
                    s,
                    "\nUnits (units.csv): {} done of {}{}",
                    u.rows.len() - bad.len(),
                    u.rows.len(),
                    if bad.is_empty() {
                        ".".to_string()
                    } else {
                        format!("; not done: {}.", md_escape(&bad.join("; ")))
                    }
                );
            }
        }
        Err(_) => {
            let _ = writeln!(s, "\nUnits: the run has no units.csv.");
        }
    }
    for n in &d.notes {
        let _ = writeln!(s, "\nNote: {n}.");
    }

    let count = |v: Verdict| r.claims.iter().filter(|c| c.verdict == v).count();
    let _ = writeln!(
        s,
        "\n## Claims\n\n{} reproduced, {} not reproduced, {} not resolved at this N (of {}).\n",
        count(Verdict::Reproduced),
        count(Verdict::NotReproduced),
        count(Verdict::NotResolved),
        r.claims.len()
    );
    let _ = writeln!(
        s,
        "| id | statement | test | measured | uncertainty | verdict | note |\n| --- | --- | --- | --- | --- | --- | --- |"
    );
    for c in r.claims {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | **{}** | {} |",
            c.id,
            md_escape(&c.statement),
            md_escape(&c.test),
            md_escape(&c.measured),
            md_escape(&c.uncertainty),
            c.verdict.as_str(),
            md_escape(&c.note)
        );
    }
    let _ = writeln!(s, "\n## The claims one by one\n");
    let have = |stem: &str| {
        r.figures.iter().find(|p| {
            p.file_name()
                .is_some_and(|n| n.to_string_lossy() == format!("{stem}.png"))
        })
    };
    for c in r.claims {
        let _ = writeln!(s, "### {}. {}\n\n{}", c.id, c.statement, c.paragraph);
        let links: Vec<String> = c
            .figures
            .iter()
            .filter(|f| have(f).is_some())
            .map(|f| format!("[{f}](figures/{f}.png)"))
            .collect();
        if !links.is_empty() {
            let _ = writeln!(s, "\nFigures: {}.", links.join(", "));
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(s, "## Figures\n\nFigures: {}.\n", r.fig_note);
    for (stem, what) in FIGURES {
        if have(stem).is_some() {
            let _ = writeln!(
                s,
                "- [{stem}](figures/{stem}.png) ([svg](figures/{stem}.svg)): {what}"
            );
        }
    }
    let _ = writeln!(
        s,
        "\n## Tables\n\n- `tables/`: the run's summary.csv, summary_mean.csv, phi_c.csv, \
         inflections.csv, units.csv (those present)\n- `tables/inflections_bootstrap.csv`: each \
         inflection of the seed-mean G and Z − Z_iso with its bootstrap mean and 16/84 % \
         percentiles, and the shares of resamples with 0, 1, 2, ≥ 3 inflections\n- \
         `tables/phi_c_bootstrap.csv`: seed-mean φc (phi_c_stable per seed) with its bootstrap \
         percentiles\n- `claims.csv`: the table above\n"
    );
    match r.investigation {
        Some(inv) => {
            let _ = writeln!(s, "{inv}");
        }
        None => {
            let _ = writeln!(
                s,
                "{INVESTIGATION_OPEN}\n## Investigation\n\n(Hand-written notes; `wetjam \
                 paper-report` keeps this section as it is.)\n{INVESTIGATION_CLOSE}"
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    // ----- helpers: synthetic runs with known answers

    fn grid(a: f64, b: f64, step: f64) -> Vec<f64> {
        let n = ((b - a) / step).round() as usize;
        (0..=n)
            .map(|k| ((a + k as f64 * step) * 1e9).round() / 1e9)
            .collect()
    }

    /// A deterministic standard normal per (seed, phi, salt).
    fn noise(seed: u64, phi: f64, salt: u64) -> f64 {
        let mut r = Rng::new(
            seed.wrapping_mul(1_000_003)
                ^ ((phi * 1e6).round() as u64).wrapping_mul(7919)
                ^ salt.wrapping_mul(104_729),
        );
        r.normal()
    }

    type Model = dyn Fn(f64, u64, f64) -> Vec<(&'static str, f64)>;

    fn run(gammas: &[f64], seeds: &[u64], phi: &[f64], f: &Model) -> RunData {
        let mut rows = Vec::new();
        for &gs in gammas {
            for &s in seeds {
                for &p in phi {
                    let vals = f(gs, s, p)
                        .into_iter()
                        .map(|(k, v)| (k.to_string(), v))
                        .collect();
                    rows.push((gs, s, p, vals));
                }
            }
        }
        RunData::from_rows(&rows, 1e-4, 0.01, ContactParams::default())
    }

    fn claim_of(d: &RunData, f: impl Fn(&Ctx) -> Claim) -> Claim {
        let boot = Boot::new(d.seeds.len(), 200, 7);
        let ctx = Ctx::new(d, &boot);
        f(&ctx)
    }

    /// Dry-like shear modulus: `0.3 sqrt(phi − pc + 0.005)` from the state below `pc` (where
    /// it is 0), concave throughout: no inflection.
    fn g_sqrt(phi: f64, pc: f64) -> f64 {
        0.3 * (phi - pc + 0.005).max(0.0).sqrt()
    }

    /// Wet-like shear modulus with `G'' ∝ (phi − a)(phi − b)`, `a = pc + 0.015`: inflections at
    /// `a` and `b`; 0 from the state below `pc` down.
    fn g_two(phi: f64, pc: f64, b: f64) -> f64 {
        let x0 = pc - 0.005;
        if phi <= x0 {
            return 0.0;
        }
        let (u, a, bb) = (phi - x0, pc + 0.015 - x0, b - x0);
        let p4 = u.powi(4) / 12.0 - (a + bb) * u.powi(3) / 6.0 + a * bb * u * u / 2.0;
        0.5 * u + 1e4 * p4
    }

    fn seeds4() -> Vec<u64> {
        vec![1, 2, 3, 4]
    }

    // ----- statistics

    #[test]
    fn percentile_interpolates_between_order_statistics() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(percentile(&v, 0.0), 1.0);
        assert_eq!(percentile(&v, 1.0), 5.0);
        assert_eq!(percentile(&v, 0.5), 3.0);
        assert!((percentile(&v, 0.1) - 1.4).abs() < 1e-12);
        assert!(percentile(&[], 0.5).is_nan());
    }

    #[test]
    fn bootstrap_of_a_mean_matches_the_analytic_spread_and_is_deterministic() {
        // 50 "seeds" from N(5, 2): the bootstrap distribution of the mean has standard
        // deviation s sqrt((n-1)/n) / sqrt(n), and its 16/84 % percentiles sit one such
        // deviation either side of the sample mean
        let n = 50;
        let x: Vec<f64> = (0..n)
            .map(|k| 5.0 + 2.0 * noise(k as u64, 0.5, 1))
            .collect();
        let (m, se) = mean_stderr(&x);
        let sd = se * ((n as f64 - 1.0) / n as f64).sqrt();
        let boot = Boot::new(n, 4000, 11);
        let iv = boot.interval(|w| weighted_mean(&x, w));
        assert_eq!(iv.point, m);
        assert!((iv.mean - m).abs() < 0.1 * sd, "{} vs {m}", iv.mean);
        assert!(((m - iv.p16) / sd - 1.0).abs() < 0.12, "{} {}", iv.p16, sd);
        assert!(((iv.p84 - m) / sd - 1.0).abs() < 0.12, "{} {}", iv.p84, sd);
        assert!(((iv.hi - iv.lo) / (2.0 * 1.96 * sd) - 1.0).abs() < 0.12);
        // deterministic for a fixed seed, different for another
        assert_eq!(Boot::new(n, 50, 11), Boot::new(n, 50, 11));
        assert_ne!(Boot::new(n, 50, 11), Boot::new(n, 50, 12));
        // every resample draws n seeds
        assert!(boot.samples.iter().all(|c| c.iter().sum::<usize>() == n));
    }

    #[test]
    fn interval_and_share_verdicts() {
        let s = |v: &[f64]| v.iter().map(|x| Some(*x)).collect::<Vec<_>>();
        let inside = Interval::new(0.5, &s(&[0.45, 0.5, 0.55]));
        assert_eq!(inside.verdict_in(0.4, 0.6), Verdict::Reproduced);
        assert_eq!(inside.verdict_in(0.6, 1.0), Verdict::NotReproduced);
        assert_eq!(inside.verdict_in(0.5, 1.0), Verdict::NotResolved);
        assert_eq!(inside.verdict_outside(0.6, 1.0), Verdict::Reproduced);
        assert_eq!(inside.verdict_outside(0.4, 0.6), Verdict::NotReproduced);
        // undefined in more than 5 % of the resamples: no decision
        let mut gappy = s(&[0.5; 10]);
        gappy.push(None);
        assert_eq!(
            Interval::new(0.5, &gappy).verdict_in(0.0, 1.0),
            Verdict::NotResolved
        );
        // widening by a fit error
        assert_eq!(inside.widen(0.2).verdict_in(0.4, 0.6), Verdict::NotResolved);
        let yes = Share::new(Some(true), &[Some(true); 100]);
        assert_eq!(yes.verdict(), Verdict::Reproduced);
        let mut mostly: Vec<Option<bool>> = vec![Some(true); 90];
        mostly.extend([Some(false); 10]);
        assert_eq!(
            Share::new(Some(true), &mostly).verdict(),
            Verdict::NotResolved
        );
        assert_eq!(
            Share::new(Some(false), &[Some(false); 100]).verdict(),
            Verdict::NotReproduced
        );
        assert_eq!(
            combine(&[Verdict::Reproduced, Verdict::NotResolved]),
            Verdict::NotResolved
        );
        assert_eq!(
            combine(&[Verdict::NotResolved, Verdict::NotReproduced]),
            Verdict::NotReproduced
        );
        assert_eq!(combine(&[]), Verdict::NotResolved);
    }

    #[test]
    fn inflection_finder_on_curves_with_known_answers() {
        let phi = grid(0.50, 0.72, 0.005);
        let h = 0.01;
        // G = 1 everywhere: phi_c is the first state, the selection is the whole grid
        let flat = vec![1.0; phi.len()];
        // cubic: one inflection at 0.61
        let cubic: Vec<f64> = phi.iter().map(|x| (x - 0.61).powi(3) + 0.01 * x).collect();
        let v = inflections_from_phi_c(&phi, &flat, &cubic, 1e-4, h).unwrap();
        assert_eq!(v.len(), 1, "{v:?}");
        assert!((v[0] - 0.61).abs() < 0.003, "{v:?}");
        // tanh step: one inflection at its centre
        let step: Vec<f64> = phi.iter().map(|x| ((x - 0.6) / 0.03).tanh()).collect();
        let v = inflections_from_phi_c(&phi, &flat, &step, 1e-4, h).unwrap();
        assert_eq!(v.len(), 1, "{v:?}");
        assert!((v[0] - 0.6).abs() < 0.003, "{v:?}");
        // G'' = (x - 0.55)(x - 0.63): two, shifted by the smoothing (y'' + h^2) by < 0.003
        let two: Vec<f64> = phi.iter().map(|&x| g_two(x, 0.535, 0.63)).collect();
        let v = inflections_from_phi_c(&phi, &flat, &two, 1e-4, h).unwrap();
        assert_eq!(v.len(), 2, "{v:?}");
        assert!(
            (v[0] - 0.55).abs() < 0.003 && (v[1] - 0.63).abs() < 0.003,
            "{v:?}"
        );
        // a power law (phi - 0.49)^(1/2): none
        let pw: Vec<f64> = phi.iter().map(|x| (x - 0.49).sqrt()).collect();
        assert!(inflections_from_phi_c(&phi, &flat, &pw, 1e-4, h)
            .unwrap()
            .is_empty());
        // the selection starts one state below phi_c: G below g_th up to 0.6
        let g: Vec<f64> = phi.iter().map(|&x| g_sqrt(x, 0.60)).collect();
        let sel = inflections_from_phi_c(&phi, &g, &g, 1e-4, h).unwrap();
        assert!(sel.is_empty(), "{sel:?}");
        // too few states above phi_c
        let g: Vec<f64> = phi.iter().map(|&x| g_sqrt(x, 0.71)).collect();
        assert!(inflections_from_phi_c(&phi, &g, &g, 1e-4, h).is_err());
    }

    #[test]
    fn fits_peaks_and_profiles() {
        let x = [1.0, 2.0, 3.0, 4.0];
        let y = [3.0, 5.0, 7.0, 9.0];
        let (b, a, se) = linear_fit(&x, &y).unwrap();
        assert!((b - 2.0).abs() < 1e-12 && (a - 1.0).abs() < 1e-12 && se.abs() < 1e-12);
        let y: Vec<f64> = x.iter().map(|v: &f64| 3.0 * v.powf(0.5)).collect();
        let (s, _) = loglog_slope(&x, &y).unwrap();
        assert!((s - 0.5).abs() < 1e-12);
        assert!(loglog_slope(&[1.0, -1.0, 2.0], &[1.0, 1.0, 2.0]).is_none());
        // profiles on the same bins average bin by bin, others are interpolated
        let p1 = Profile {
            x: vec![0.0, 1.0, 2.0],
            y: vec![0.0, 2.0, 0.0],
        };
        let p2 = Profile {
            x: vec![0.0, 1.0, 2.0],
            y: vec![0.0, 4.0, 2.0],
        };
        let m = mean_profile(&[(&p1, 1), (&p2, 3)]).unwrap();
        assert_eq!(m.y, vec![0.0, 3.5, 1.5]);
        let p3 = Profile {
            x: vec![0.5, 1.5],
            y: vec![1.0, 1.0],
        };
        let m = mean_profile(&[(&p1, 1), (&p3, 1)]).unwrap();
        assert_eq!(m.x.len(), 3);
        assert!((m.y[1] - 1.5).abs() < 1e-12, "{m:?}");
        assert_eq!(peak_position(&p2, 0.0, 2.0), Some(1.0));
        assert_eq!(peak_position(&p2, 1.5, 2.0), Some(2.0));
        assert!(mean_profile(&[(&p1, 0)]).is_none());
        // B dip: falls then rises
        assert!(b_dip(&[3.0, 1.0, 2.0], 1, 1.0).unwrap() > 0.9);
        assert_eq!(b_dip(&[1.0, 2.0, 3.0], 0, 1.0), Some(0.0));
        assert!((relative_spread(&[1.0, 1.1]).unwrap() - 0.1 / 1.05).abs() < 1e-12);
    }

    #[test]
    fn jamming_scaling_recovers_the_exponents() {
        let phi = grid(0.60, 0.72, 0.005);
        let pc = 0.6425;
        let p: Vec<f64> = phi.iter().map(|x| 0.3 * (x - pc).max(0.0)).collect();
        let g: Vec<f64> = phi.iter().map(|x| 0.4 * (x - pc).max(0.0).sqrt()).collect();
        let z: Vec<f64> = phi.iter().map(|x| 3.0 * (x - pc).max(0.0).sqrt()).collect();
        let kc = first_at_or_above(&phi, 0.645).unwrap();
        let (c, e) = jamming_scaling(&phi, &p, &g, &z, kc, 3).unwrap();
        assert!((c - pc).abs() < 1e-9, "{c}");
        assert!((e[0].unwrap().0 - 1.0).abs() < 1e-6);
        assert!((e[1].unwrap().0 - 0.5).abs() < 1e-6);
        assert!((e[2].unwrap().0 - 0.5).abs() < 1e-6);
    }

    #[test]
    fn formatting_and_the_investigation_section() {
        assert_eq!(g3(0.6349), "0.635");
        assert_eq!(g3(12.345), "12.3");
        assert_eq!(g3(3e-5), "3.00e-5");
        assert_eq!(g3(0.0), "0");
        assert_eq!(gs_label(0.0), "0");
        assert_eq!(gs_label(3e-3), "3e-3");
        let r = "# x\n\n<!-- investigation -->\nmy notes\n<!-- /investigation -->\ntail";
        assert_eq!(
            investigation_section(r).unwrap(),
            "<!-- investigation -->\nmy notes\n<!-- /investigation -->"
        );
        assert!(investigation_section("no markers").is_none());
    }

    // ----- claims on synthetic data that should pass and data that should fail

    fn g_model(pc_dry: f64, pc_wet: f64) -> impl Fn(f64, u64, f64) -> Vec<(&'static str, f64)> {
        move |gs, s, p| {
            let pc = if gs > 0.0 { pc_wet } else { pc_dry };
            // per-seed jitter of phi_c by one grid step on odd seeds
            let pc = pc + 0.005 * (s % 2) as f64;
            vec![("G", g_sqrt(p, pc) * (1.0 + 0.002 * noise(s, p, 1)))]
        }
    }

    #[test]
    fn claim_1_phi_c() {
        let phi = grid(0.55, 0.72, 0.005);
        let d = run(&[0.0, 3e-3], &seeds4(), &phi, &g_model(0.64, 0.60));
        let c = claim_of(&d, claim_phi_c);
        assert_eq!(c.verdict, Verdict::Reproduced, "{c:?}");
        let d = run(&[0.0, 3e-3], &seeds4(), &phi, &g_model(0.60, 0.64));
        assert_eq!(claim_of(&d, claim_phi_c).verdict, Verdict::NotReproduced);
        // not bracketed: the grid starts where the wet packing is already rigid
        let d = run(
            &[0.0, 3e-3],
            &seeds4(),
            &grid(0.61, 0.72, 0.005),
            &g_model(0.64, 0.60),
        );
        let c = claim_of(&d, claim_phi_c);
        assert_eq!(c.verdict, Verdict::NotResolved);
        assert!(c.note.contains("not bracketed"), "{}", c.note);
        // one seed: values reported, no verdict
        let d = run(&[0.0, 3e-3], &[1], &phi, &g_model(0.64, 0.60));
        let c = claim_of(&d, claim_phi_c);
        assert_eq!(c.verdict, Verdict::NotResolved);
        assert!(c.measured.contains("φc"), "{c:?}");
        // no dry run
        let d = run(&[3e-3], &seeds4(), &phi, &g_model(0.64, 0.60));
        assert_eq!(claim_of(&d, claim_phi_c).verdict, Verdict::NotResolved);
    }

    fn two_model(
        dry_two: bool,
        wet_two: bool,
        upper: f64,
    ) -> impl Fn(f64, u64, f64) -> Vec<(&'static str, f64)> {
        move |gs, s, p| {
            let (pc, two) = if gs > 0.0 {
                (0.55, wet_two)
            } else {
                (0.64, dry_two)
            };
            let b = if gs > 0.0 { upper } else { 0.69 };
            let g = if two { g_two(p, pc, b) } else { g_sqrt(p, pc) };
            let g = g * (1.0 + 0.001 * noise(s, p, 2));
            // Z - 6 follows G (same inflections)
            vec![("G", g), ("Z", 6.0 + 20.0 * g)]
        }
    }

    #[test]
    fn claim_2_dry_g_has_no_inflection() {
        let phi = grid(0.50, 0.75, 0.005);
        let d = run(&[0.0, 3e-3], &seeds4(), &phi, &two_model(false, true, 0.63));
        let c = claim_of(&d, claim_dry_g_no_inflection);
        assert_eq!(c.verdict, Verdict::Reproduced, "{c:?}");
        let d = run(&[0.0, 3e-3], &seeds4(), &phi, &two_model(true, true, 0.63));
        let c = claim_of(&d, claim_dry_g_no_inflection);
        assert_eq!(c.verdict, Verdict::NotReproduced, "{c:?}");
        // a grid coarser than the bandwidth: no fit
        let d = run(
            &[0.0, 3e-3],
            &seeds4(),
            &grid(0.50, 0.74, 0.02),
            &two_model(false, true, 0.63),
        );
        assert_eq!(
            claim_of(&d, claim_dry_g_no_inflection).verdict,
            Verdict::NotResolved
        );
    }

    #[test]
    fn claim_3_wet_g_has_two_inflections_near_0_63() {
        let phi = grid(0.50, 0.75, 0.005);
        let d = run(&[0.0, 3e-3], &seeds4(), &phi, &two_model(false, true, 0.63));
        let c = claim_of(&d, claim_wet_g_two_inflections);
        assert_eq!(c.verdict, Verdict::Reproduced, "{c:?}");
        // none
        let d = run(
            &[0.0, 3e-3],
            &seeds4(),
            &phi,
            &two_model(false, false, 0.63),
        );
        let c = claim_of(&d, claim_wet_g_two_inflections);
        assert_eq!(c.verdict, Verdict::NotReproduced, "{c:?}");
        // two, but the upper one at 0.68
        let d = run(&[0.0, 3e-3], &seeds4(), &phi, &two_model(false, true, 0.68));
        let c = claim_of(&d, claim_wet_g_two_inflections);
        assert_eq!(c.verdict, Verdict::NotReproduced, "{c:?}");
    }

    #[test]
    fn claim_7_z_inflections_follow_g() {
        let phi = grid(0.50, 0.75, 0.005);
        let d = run(&[0.0, 3e-3], &seeds4(), &phi, &two_model(false, true, 0.63));
        let c = claim_of(&d, claim_z_inflections);
        assert_eq!(c.verdict, Verdict::Reproduced, "{c:?}");
        // Z - 6 concave: no inflection
        let m = two_model(false, true, 0.63);
        let f = move |gs: f64, s: u64, p: f64| {
            let mut v = m(gs, s, p);
            let pc = if gs > 0.0 { 0.55 } else { 0.64 };
            v[1].1 = 6.0 + 10.0 * g_sqrt(p, pc);
            v
        };
        let d = run(&[0.0, 3e-3], &seeds4(), &phi, &f);
        let c = claim_of(&d, claim_z_inflections);
        assert_eq!(c.verdict, Verdict::NotReproduced, "{c:?}");
    }

    fn p_model(offset: f64, rel: f64) -> impl Fn(f64, u64, f64) -> Vec<(&'static str, f64)> {
        move |gs, s, p| {
            let pc = if gs > 0.0 { 0.60 } else { 0.64 };
            let base = 0.3 * (p - pc + 0.001).max(0.0);
            let wet = if gs > 0.0 { offset } else { 0.0 };
            let scale = if gs > 0.0 { rel } else { 1.0 };
            let pp = if p >= pc { base * scale + wet } else { 0.0 };
            vec![
                ("G", g_sqrt(p, pc)),
                ("P", pp * (1.0 + 0.003 * noise(s, p, 3))),
            ]
        }
    }

    #[test]
    fn claim_4_p_positive_and_small_near_phi_c() {
        let phi = grid(0.55, 0.80, 0.005);
        let d = run(&[0.0, 3e-3], &seeds4(), &phi, &p_model(0.0, 1.0));
        let c = claim_of(&d, claim_p_near_phi_c);
        assert_eq!(c.verdict, Verdict::Reproduced, "{c:?}");
        // negative wet P at phi_c
        let d = run(&[0.0, 3e-3], &seeds4(), &phi, &p_model(-0.002, 1.0));
        assert_eq!(
            claim_of(&d, claim_p_near_phi_c).verdict,
            Verdict::NotReproduced
        );
        // wet P far from 0 at phi_c
        let d = run(&[0.0, 3e-3], &seeds4(), &phi, &p_model(0.01, 1.0));
        assert_eq!(
            claim_of(&d, claim_p_near_phi_c).verdict,
            Verdict::NotReproduced
        );
    }

    #[test]
    fn claim_5_p_independent_of_gamma_s_above_0_65() {
        // one P(phi) for every Gamma_s (times `rel` when wet), each from its own phi_c
        let model = |rel: f64| {
            move |gs: f64, s: u64, p: f64| {
                let pc = if gs > 0.0 { 0.60 } else { 0.64 };
                let scale = if gs > 0.0 { rel } else { 1.0 };
                let pp = 0.3 * (p - 0.595) * scale * (1.0 + 0.003 * noise(s, p, 3));
                vec![("G", g_sqrt(p, pc)), ("P", pp)]
            }
        };
        let phi = grid(0.55, 0.75, 0.005);
        let d = run(&[0.0, 3e-3], &seeds4(), &phi, &model(1.0));
        let c = claim_of(&d, claim_p_high_phi);
        assert_eq!(c.verdict, Verdict::Reproduced, "{c:?}");
        let d = run(&[0.0, 3e-3], &seeds4(), &phi, &model(1.5));
        assert_eq!(
            claim_of(&d, claim_p_high_phi).verdict,
            Verdict::NotReproduced
        );
    }

    fn b_model(wet_dip: bool, dry_dip: bool) -> impl Fn(f64, u64, f64) -> Vec<(&'static str, f64)> {
        move |gs, s, p| {
            let pc = if gs > 0.0 { 0.58 } else { 0.64 };
            let dip = if gs > 0.0 { wet_dip } else { dry_dip };
            let b = 0.3
                + 2.0 * (p - pc).max(0.0)
                + if dip {
                    2.0 * (-(p - pc) / 0.01).exp()
                } else {
                    0.0
                };
            vec![
                ("G", g_sqrt(p, pc)),
                ("B", b * (1.0 + 0.003 * noise(s, p, 4))),
            ]
        }
    }

    #[test]
    fn claim_6_wet_b_non_monotonic_dry_not() {
        let phi = grid(0.55, 0.75, 0.005);
        let d = run(&[0.0, 3e-3], &seeds4(), &phi, &b_model(true, false));
        let c = claim_of(&d, |c| claim_b(c, "B", "6"));
        assert_eq!(c.verdict, Verdict::Reproduced, "{c:?}");
        let d = run(&[0.0, 3e-3], &seeds4(), &phi, &b_model(false, false));
        let c = claim_of(&d, |c| claim_b(c, "B", "6"));
        assert_eq!(c.verdict, Verdict::NotReproduced, "{c:?}");
        let d = run(&[0.0, 3e-3], &seeds4(), &phi, &b_model(true, true));
        let c = claim_of(&d, |c| claim_b(c, "B", "6"));
        assert_eq!(c.verdict, Verdict::NotReproduced, "{c:?}");
        // phi_c not bracketed: the grid starts at the wet phi_c
        let u = run(
            &[0.0, 3e-3],
            &seeds4(),
            &grid(0.58, 0.75, 0.005),
            &b_model(true, false),
        );
        let c = claim_of(&u, |c| claim_b(c, "B", "6"));
        assert_eq!(c.verdict, Verdict::NotResolved, "{c:?}");
        assert!(c.note.contains("not bracketed"), "{}", c.note);
        // no B_linear column
        let c = claim_of(&d, |c| claim_b(c, "B_linear", "6b"));
        assert_eq!(c.verdict, Verdict::NotResolved);
        assert!(c.note.contains("B_linear"), "{}", c.note);
    }

    #[test]
    fn b_is_computed_along_the_branch_when_the_column_is_empty() {
        let phi = grid(0.60, 0.70, 0.01);
        let d = run(&[0.0], &[1], &phi, &|_, _, p| {
            vec![("G", 1.0), ("P", p * p)]
        });
        let b = d.gammas[0].mean("B", &[1]).unwrap();
        // B = phi dP/dphi = 2 phi^2, exact for a quadratic
        for (x, v) in phi.iter().zip(&b) {
            assert!((v - 2.0 * x * x).abs() < 1e-9, "{v} at {x}");
        }
        assert_eq!(d.notes.len(), 1);
    }

    fn gr_profile(peak: f64) -> Profile {
        let x: Vec<f64> = (0..40).map(|k| 0.9 + (k as f64 + 0.5) * 0.01).collect();
        let y = x
            .iter()
            .map(|r| 1.0 + 40.0 * (-((r - peak) / 0.004).powi(2)).exp())
            .collect();
        Profile { x, y }
    }

    fn with_gr(mut d: RunData, dry_peak: f64, wet_peak: f64) -> RunData {
        for gi in 0..d.gammas.len() {
            let wet = d.gammas[gi].gamma_s > 0.0;
            for s in 0..d.gammas[gi].seeds.len() {
                for k in 0..d.gammas[gi].phi.len() {
                    let jitter = 0.001 * (s % 2) as f64;
                    let pk = if wet { wet_peak } else { dry_peak } + jitter;
                    d.set_profile(gi, s, k, true, gr_profile(pk));
                }
            }
        }
        d
    }

    #[test]
    fn claim_8_gr_peak_moves_to_d_minus_delta_0() {
        let phi = grid(0.55, 0.75, 0.005);
        let d0 = ContactParams {
            gamma_s: 3e-3,
            ..ContactParams::default()
        }
        .delta_0(1.0, 1.0);
        let base = run(&[0.0, 3e-3], &seeds4(), &phi, &g_model(0.64, 0.60));
        let d = with_gr(base.clone(), 0.997, 1.0 - d0);
        let c = claim_of(&d, claim_gr_peak);
        assert_eq!(c.verdict, Verdict::Reproduced, "{c:?}");
        // the wet peak stays at d
        let d = with_gr(base.clone(), 0.997, 0.997);
        assert_eq!(claim_of(&d, claim_gr_peak).verdict, Verdict::NotReproduced);
        // the Willett convention halves delta_0 below the bin width: not told apart
        let mut d = with_gr(base.clone(), 0.997, 1.0 - 0.5 * d0);
        d.contact.convention = Convention::Willett;
        let c = claim_of(&d, claim_gr_peak);
        assert_eq!(c.verdict, Verdict::NotResolved);
        assert!(c.note.contains("bin width"), "{}", c.note);
        // no files
        assert_eq!(claim_of(&base, claim_gr_peak).verdict, Verdict::NotResolved);
    }

    fn psi_model(near: f64) -> impl Fn(f64, u64, f64) -> Vec<(&'static str, f64)> {
        move |gs, s, p| {
            let pc = if gs > 0.0 { 0.60 } else { 0.64 };
            let t = ((p - pc) / (0.72 - pc)).clamp(0.0, 1.0);
            let plus = if gs > 0.0 {
                near + (1.0 - near) * t
            } else {
                1.0
            };
            let plus = (plus + 0.005 * noise(s, p, 5)).min(1.0);
            vec![
                ("G", g_sqrt(p, pc)),
                ("psi_plus", plus),
                ("psi_minus", 1.0 - plus),
            ]
        }
    }

    #[test]
    fn claim_9_psi() {
        let phi = grid(0.55, 0.72, 0.005);
        let d = run(&[0.0, 3e-3], &seeds4(), &phi, &psi_model(0.5));
        let c = claim_of(&d, claim_psi);
        assert_eq!(c.verdict, Verdict::Reproduced, "{c:?}");
        let d = run(&[0.0, 3e-3], &seeds4(), &phi, &psi_model(0.8));
        assert_eq!(claim_of(&d, claim_psi).verdict, Verdict::NotReproduced);
        // the sweep stops below "high phi"
        let d = run(
            &[0.0, 3e-3],
            &seeds4(),
            &grid(0.55, 0.66, 0.005),
            &psi_model(0.5),
        );
        assert_eq!(claim_of(&d, claim_psi).verdict, Verdict::NotResolved);
    }

    fn var_model(
        wet_factor: f64,
        rise: bool,
    ) -> impl Fn(f64, u64, f64) -> Vec<(&'static str, f64)> {
        move |gs, s, p| {
            let pc = if gs > 0.0 { 0.58 } else { 0.64 };
            let master = 0.002
                * (1.0
                    + if rise {
                        3.0 * (0.63 - p).max(0.0) / 0.03
                    } else {
                        0.0
                    });
            let f = if gs > 0.0 { wet_factor } else { 1.0 };
            vec![
                ("G", g_sqrt(p, pc)),
                ("voronoi_var", master * f * (1.0 + 0.01 * noise(s, p, 6))),
            ]
        }
    }

    fn pdf_profile(peak: f64) -> Profile {
        let x: Vec<f64> = (0..60).map(|k| 0.7 + (k as f64 + 0.5) * 0.01).collect();
        let y = x
            .iter()
            .map(|v| (-((v - peak) / 0.05).powi(2)).exp())
            .collect();
        Profile { x, y }
    }

    fn with_pdf(mut d: RunData, wet_shift: f64) -> RunData {
        for gi in 0..d.gammas.len() {
            let gd = &d.gammas[gi];
            let wet = gd.gamma_s > 0.0;
            let pc = if wet { 0.58 } else { 0.64 };
            let phis = gd.phi.clone();
            for s in 0..gd.seeds.len() {
                for (k, &p) in phis.iter().enumerate() {
                    let near = (0.01 - (p - pc)).max(0.0) / 0.01;
                    let peak = 1.0 - if wet { wet_shift * near } else { 0.0 };
                    d.set_profile(gi, s, k, false, pdf_profile(peak));
                }
            }
        }
        d
    }

    #[test]
    fn claim_10_voronoi_pdf() {
        let phi = grid(0.55, 0.72, 0.005);
        let d = with_pdf(
            run(&[0.0, 3e-3], &seeds4(), &phi, &var_model(1.0, true)),
            0.05,
        );
        let c = claim_of(&d, claim_voronoi_pdf);
        assert_eq!(c.verdict, Verdict::Reproduced, "{c:?}");
        // wet like dry: no broadening, no shift
        let d = with_pdf(
            run(&[0.0, 3e-3], &seeds4(), &phi, &var_model(1.0, false)),
            0.0,
        );
        let c = claim_of(&d, claim_voronoi_pdf);
        assert_eq!(c.verdict, Verdict::NotReproduced, "{c:?}");
    }

    #[test]
    fn claim_11_voronoi_variance_master_curve() {
        let phi = grid(0.55, 0.72, 0.005);
        let d = run(&[0.0, 3e-3], &seeds4(), &phi, &var_model(1.0, true));
        let c = claim_of(&d, claim_voronoi_var);
        assert_eq!(c.verdict, Verdict::Reproduced, "{c:?}");
        // wet twice the dry: no collapse
        let d = run(&[0.0, 3e-3], &seeds4(), &phi, &var_model(2.0, true));
        assert_eq!(
            claim_of(&d, claim_voronoi_var).verdict,
            Verdict::NotReproduced
        );
        // flat: no rise below 0.63
        let d = run(&[0.0, 3e-3], &seeds4(), &phi, &var_model(1.0, false));
        assert_eq!(
            claim_of(&d, claim_voronoi_var).verdict,
            Verdict::NotReproduced
        );
    }

    fn scaling_model(
        dry_alpha: f64,
        wet_break: bool,
    ) -> impl Fn(f64, u64, f64) -> Vec<(&'static str, f64)> {
        move |gs, s, p| {
            let pc = if gs > 0.0 { 0.58 } else { 0.64 };
            let n = 1.0 + 0.002 * noise(s, p, 7);
            if gs == 0.0 {
                let pr = 0.3 * (p - pc + 0.005).max(0.0);
                let g = 0.5 * pr.powf(dry_alpha);
                vec![
                    ("G", g * n),
                    ("P", pr),
                    ("Z", 6.0 + 10.0 * g),
                    ("Z_no_rattlers", 6.0 + 10.0 * g),
                ]
            } else {
                // broken: G vanishes at a finite P = 3e-3 and a finite Z - Z_iso = 0.5;
                // unbroken: the dry power laws
                let dp = 0.3 * (p - pc + 0.005).max(0.0);
                let (g, z, pr) = if wet_break {
                    let g = 0.5 * dp.sqrt();
                    (g, 6.0 + 0.5 + 10.0 * g, dp + 3e-3)
                } else {
                    let g = 0.5 * dp.sqrt();
                    (g, 6.0 + 10.0 * g, dp)
                };
                vec![("G", g * n), ("P", pr), ("Z", z), ("Z_no_rattlers", z)]
            }
        }
    }

    #[test]
    fn claims_12_dry_power_laws_and_their_wet_breakdown() {
        let phi = grid(0.55, 0.75, 0.005);
        let d = run(&[0.0, 3e-3], &seeds4(), &phi, &scaling_model(0.5, true));
        for z in [false, true] {
            let c = claim_of(&d, |c| claim_dry_g_scaling(c, z));
            assert_eq!(c.verdict, Verdict::Reproduced, "{c:?}");
        }
        let c = claim_of(&d, claim_wet_scaling_broken);
        assert_eq!(c.verdict, Verdict::Reproduced, "{c:?}");
        let d = run(&[0.0, 3e-3], &seeds4(), &phi, &scaling_model(0.8, false));
        let c = claim_of(&d, |c| claim_dry_g_scaling(c, false));
        assert_eq!(c.verdict, Verdict::NotReproduced, "{c:?}");
        let c = claim_of(&d, claim_wet_scaling_broken);
        assert_eq!(c.verdict, Verdict::NotReproduced, "{c:?}");
    }

    fn ohern_model(pc: f64, g_exp: f64) -> impl Fn(f64, u64, f64) -> Vec<(&'static str, f64)> {
        move |_, s, p| {
            let dp = (p - pc).max(0.0);
            let n = 1.0 + 0.002 * noise(s, p, 8);
            vec![
                ("G", 0.4 * dp.powf(g_exp) * n),
                ("P", 0.3 * dp * n),
                ("Z", 6.0 + 3.0 * dp.sqrt()),
                ("Z_no_rattlers", 6.0 + 3.0 * dp.sqrt() * n),
            ]
        }
    }

    #[test]
    fn claims_13_ohern_scaling() {
        let phi = grid(0.58, 0.72, 0.005);
        let d = run(&[0.0], &seeds4(), &phi, &ohern_model(0.6425, 0.5));
        let boot = Boot::new(4, 200, 3);
        let ctx = Ctx::new(&d, &boot);
        let cs = claims_ohern(&ctx);
        assert!(cs[0].note.contains("linear fit"), "{}", cs[0].note);
        assert!(
            cs.iter().all(|c| c.verdict == Verdict::Reproduced),
            "{cs:?}"
        );
        let d = run(&[0.0], &seeds4(), &phi, &ohern_model(0.60, 1.0));
        let ctx = Ctx::new(&d, &boot);
        let cs = claims_ohern(&ctx);
        assert_eq!(cs[0].verdict, Verdict::NotReproduced, "{:?}", cs[0]);
        assert_eq!(cs[1].verdict, Verdict::Reproduced, "{:?}", cs[1]);
        assert_eq!(cs[2].verdict, Verdict::NotReproduced, "{:?}", cs[2]);
    }

    #[test]
    fn every_claim_has_a_row_and_the_tables_fill() {
        let phi = grid(0.50, 0.75, 0.005);
        let d = run(&[0.0, 3e-3], &seeds4(), &phi, &two_model(false, true, 0.63));
        let boot = Boot::new(d.seeds.len(), 50, 1);
        let ctx = Ctx::new(&d, &boot);
        let cs = all_claims(&ctx);
        let ids: Vec<&str> = cs.iter().map(|c| c.id.as_str()).collect();
        assert_eq!(
            ids,
            [
                "1", "2", "3", "4", "5", "6", "6b", "7", "8", "9", "10", "11", "12a", "12b", "12c",
                "13a", "13b", "13c", "13d"
            ]
        );
        for c in &cs {
            assert!(Verdict::NAMES.contains(&c.verdict.as_str()));
            assert!(c.paragraph.ends_with('.'), "{}", c.paragraph);
        }
        let t = inflections_table(&ctx);
        let cq = t.col("quantity").unwrap();
        let cn = t.col("n_inflections").unwrap();
        let wet_g: Vec<&Vec<String>> = t
            .rows
            .iter()
            .filter(|r| r[0] == f(3e-3) && r[cq] == "G")
            .collect();
        assert_eq!(wet_g.len(), 2);
        assert_eq!(wet_g[0][cn], "2");
        let p = phi_c_table(&ctx);
        assert_eq!(p.rows.len(), 2);
        assert_eq!(p.rows[0][p.col("n_bracketed").unwrap()], "4");
    }
}
