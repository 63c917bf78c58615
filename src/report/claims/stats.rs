//! Verdicts, deciding intervals and shares of resamples, the bootstrap over seeds, and
//! the curve, fit and peak helpers the statements are computed with.

use crate::engine::rng::Rng;
use crate::measure::observe::curves::{inflections, phi_c, phi_c_stable};

/// Share of resamples in which a statistic must be defined for any decision.
pub const MIN_DEFINED: f64 = 0.95;

/// Lower and upper percentiles of the deciding interval (two-sided 95 %).
pub const Q_LO: f64 = 0.025;
pub const Q_HI: f64 = 0.975;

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
