//! Analysis of curves over the packing fraction (SPEC §3.4): the critical fraction `phi_c`,
//! the bulk modulus `B = phi dP/dphi`, inflection points of `G(phi)` and `Z(phi)`, and the
//! mean and standard error over seeds.

use nalgebra::{Matrix4, Vector4};

use crate::engine::params::ParamError;

/// The lowest sampled `phi` at which `G > G_th` (SPEC §3.4), `None` if there is none.
///
/// No interpolation: `phi_c` is defined by a threshold on the sampled states, so its
/// resolution is the spacing of the saved fractions. The samples need not be sorted.
///
/// # Panics
/// If `phi` and `g` differ in length.
pub fn phi_c(phi: &[f64], g: &[f64], g_th: f64) -> Option<f64> {
    assert_eq!(phi.len(), g.len(), "phi and G must have the same length");
    phi.iter()
        .zip(g)
        .filter(|(_, &gi)| gi > g_th)
        .map(|(&p, _)| p)
        .reduce(f64::min)
}

/// The lowest `phi` from which `G > g_th` holds at every higher `phi` of the sweep: the
/// SPEC §3.4 definition made robust to the noisy `G` of unjammed states, whose stress
/// fluctuations divided by a small `gamma_0` can exceed `g_th` by chance.
pub fn phi_c_stable(phi: &[f64], g: &[f64], g_th: f64) -> Option<f64> {
    let mut best = None;
    for k in (0..phi.len()).rev() {
        if g[k] > g_th {
            best = Some(phi[k]);
        } else {
            break;
        }
    }
    best
}

/// Is `phi_c` (from [`phi_c_stable`]) bracketed by the sweep, i.e. was some scanned `phi`
/// below it unjammed (`"true"`)? `"false"` when it is the lowest scanned `phi`: the state
/// was already rigid there and the true `phi_c` is at or below it (an upper bound); empty
/// when there is no `phi_c`.
pub fn phi_c_bracketed(phi: &[f64], phi_c: Option<f64>) -> &'static str {
    let lowest = phi.iter().copied().fold(f64::INFINITY, f64::min);
    match phi_c {
        Some(pc) if pc > lowest => "true",
        Some(_) => "false",
        None => "",
    }
}

fn check_grid(phi: &[f64], y: &[f64], y_name: &'static str) -> Result<(), ParamError> {
    if y.len() != phi.len() {
        return Err(ParamError::new(
            y_name,
            format!("{} values for {} fractions", y.len(), phi.len()),
            "one value per phi",
        ));
    }
    if let Some(k) = (1..phi.len())
        .find(|&k| phi[k].partial_cmp(&phi[k - 1]) != Some(std::cmp::Ordering::Greater))
    {
        return Err(ParamError::new(
            "phi",
            format!(
                "phi[{k}] = {} after phi[{}] = {}",
                phi[k],
                k - 1,
                phi[k - 1]
            ),
            "strictly increasing fractions",
        ));
    }
    Ok(())
}

/// Bulk modulus `B = phi dP/dphi` at every sample of the compression branch (SPEC §3.4).
///
/// `dP/dphi` by the three-point finite differences of a non-uniform grid, exact for
/// quadratic `P(phi)` (second order): central in the interior,
/// `P'_i = [h1^2 P_{i+1} - h2^2 P_{i-1} + (h2^2 - h1^2) P_i] / (h1 h2 (h1 + h2))` with
/// `h1 = phi_i - phi_{i-1}`, `h2 = phi_{i+1} - phi_i`; one-sided three-point at the two ends;
/// the two-point slope when there are only two samples.
///
/// Errors: fewer than 2 samples, lengths differ, `phi` not strictly increasing.
pub fn bulk_modulus(phi: &[f64], p: &[f64]) -> Result<Vec<f64>, ParamError> {
    check_grid(phi, p, "P")?;
    let n = phi.len();
    if n < 2 {
        return Err(ParamError::new(
            "phi",
            format!("{n} samples"),
            "at least 2 samples",
        ));
    }
    if n == 2 {
        let s = (p[1] - p[0]) / (phi[1] - phi[0]);
        return Ok(vec![phi[0] * s, phi[1] * s]);
    }
    let mut b = vec![0.0; n];
    for i in 1..n - 1 {
        let (h1, h2) = (phi[i] - phi[i - 1], phi[i + 1] - phi[i]);
        let d = (h1 * h1 * p[i + 1] - h2 * h2 * p[i - 1] + (h2 * h2 - h1 * h1) * p[i])
            / (h1 * h2 * (h1 + h2));
        b[i] = phi[i] * d;
    }
    let (h1, h2) = (phi[1] - phi[0], phi[2] - phi[1]);
    let d0 = -(2.0 * h1 + h2) / (h1 * (h1 + h2)) * p[0] + (h1 + h2) / (h1 * h2) * p[1]
        - h1 / (h2 * (h1 + h2)) * p[2];
    b[0] = phi[0] * d0;
    let (h1, h2) = (phi[n - 2] - phi[n - 3], phi[n - 1] - phi[n - 2]);
    let dn = h2 / (h1 * (h1 + h2)) * p[n - 3] - (h1 + h2) / (h1 * h2) * p[n - 2]
        + (h1 + 2.0 * h2) / (h2 * (h1 + h2)) * p[n - 1];
    b[n - 1] = phi[n - 1] * dn;
    Ok(b)
}

/// Significance, in standard errors of the fitted `y''`, that a stretch of one sign of `y''`
/// must reach somewhere to count (see [`inflections`]). Noise alone makes `y''` change sign
/// about once per bandwidth, and any two counted stretches of opposite sign yield an
/// inflection however far apart, so the level must keep the chance of a stretch counting by
/// accident small over the tens of bandwidths a curve spans: two-sided `P(|z| > 4) = 6e-5`
/// per stretch (3 sigma, 3e-3, gave false inflections in about 5% of pure-noise curves).
pub const INFLECTION_SIGMAS: f64 = 4.0;

/// Kernel cut-off in bandwidths: points beyond it weigh less than `exp(-12.5) = 4e-6`.
const KERNEL_CUTOFF: f64 = 5.0;

/// One local weighted cubic fit at `x0`.
struct LocalFit {
    /// Smoothed value at `x0`.
    y0: f64,
    /// Second derivative at `x0`.
    d2: f64,
    /// `Var(d2) / sigma^2` for independent noise of variance `sigma^2` on every sample.
    d2_var: f64,
    /// Weight of the sample at `x0` in `y0` (the diagonal of the smoother matrix `S`).
    leverage: f64,
    /// Sum of the squared weights of all samples in `y0` (the diagonal of `S S^T`).
    weight2: f64,
}

/// Fit `y ≈ b0 + b1 u + b2 u^2 + b3 u^3`, `u = (x - x0)/h`, with weights `exp(-u^2/2)`.
fn local_cubic(x: &[f64], y: &[f64], x0: f64, h: f64) -> Option<LocalFit> {
    let mut a = Matrix4::<f64>::zeros();
    let mut b2m = Matrix4::<f64>::zeros();
    let mut rhs = Vector4::<f64>::zeros();
    for (&xj, &yj) in x.iter().zip(y) {
        let u = (xj - x0) / h;
        if u.abs() > KERNEL_CUTOFF {
            continue;
        }
        let w = (-0.5 * u * u).exp();
        let v = Vector4::new(1.0, u, u * u, u * u * u);
        let vv = v * v.transpose();
        a += w * vv;
        b2m += w * w * vv;
        rhs += (w * yj) * v;
    }
    let ai = a.try_inverse()?;
    let e0 = ai.row(0).transpose();
    let mut weight2 = 0.0;
    for &xj in x {
        let u = (xj - x0) / h;
        if u.abs() <= KERNEL_CUTOFF {
            let v = Vector4::new(1.0, u, u * u, u * u * u);
            weight2 += ((-0.5 * u * u).exp() * e0.dot(&v)).powi(2);
        }
    }
    let coef = ai * rhs;
    let cov = ai * b2m * ai;
    let h2 = h * h;
    let fit = LocalFit {
        y0: coef[0],
        d2: 2.0 * coef[2] / h2,
        d2_var: 4.0 * cov[(2, 2)] / (h2 * h2),
        leverage: ai[(0, 0)],
        weight2,
    };
    (fit.d2.is_finite() && fit.d2_var.is_finite()).then_some(fit)
}

/// The `phi` at which the second derivative of a smoothing fit of `y(phi)` changes sign.
///
/// Fit: at each sample `phi_i`, a local cubic regression with Gaussian weights
/// `exp(-(phi - phi_i)^2 / (2 h^2))`, `h = bandwidth` (in units of `phi`); `y''(phi_i)` is
/// twice its quadratic coefficient. For polynomial data this is `y''` convolved with a
/// Gaussian of width `h`. Only samples at least `h` from both ends of the data are used (the
/// fit is one-sided there), so inflections within `h` of the ends are not reported.
///
/// Noise floor: the noise variance `sigma^2` of `y` is estimated from the residuals `r` of
/// the fit, `sum r_i^2 / (n - 2 tr S + tr S^T S)` with `S` the smoother matrix (Cleveland);
/// each `y''(phi_i)` then has a standard error `e_i` from the weighted least squares. A
/// maximal stretch of samples where `y''` keeps one sign counts only if somewhere in it
/// `|y''| > INFLECTION_SIGMAS * e_i + 1e-9 max|y| / h^2` (the last term absorbs round-off of
/// noise-free data). Stretches that never do are treated as noise and skipped; an
/// inflection is reported between consecutive counted stretches of opposite sign, at the
/// zero of `y''` interpolated linearly between samples (the mean of the zeros when noise
/// makes `y''` cross several times between them). Sorted increasingly.
///
/// Errors: lengths differ, `phi` not strictly increasing, fewer than 6 samples, or a
/// bandwidth that is not finite or is smaller than the largest spacing of `phi` (the local
/// cubic needs several samples under the kernel).
pub fn inflections(phi: &[f64], y: &[f64], bandwidth: f64) -> Result<Vec<f64>, ParamError> {
    inflections_checked(phi, y, bandwidth)
}

/// The first index at or after `k` from which every spacing of `phi` (increasing) is at
/// most `h`: the part of the grid a fit of bandwidth `h` resolves (a grid may be coarse
/// far below `phi_c` and fine near it and above).
pub fn resolved_from(phi: &[f64], k: usize, h: f64) -> usize {
    let mut start = k;
    for i in k..phi.len().saturating_sub(1) {
        if phi[i + 1] - phi[i] > h * (1.0 + 1e-9) {
            start = i + 1;
        }
    }
    start
}

fn inflections_checked(phi: &[f64], y: &[f64], bandwidth: f64) -> Result<Vec<f64>, ParamError> {
    check_grid(phi, y, "y")?;
    let n = phi.len();
    if n < 6 {
        return Err(ParamError::new(
            "phi",
            format!("{n} samples"),
            "at least 6 samples",
        ));
    }
    let max_gap = phi.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
    if !(bandwidth.is_finite() && bandwidth >= max_gap) {
        return Err(ParamError::new(
            "bandwidth",
            bandwidth,
            "finite, at least the largest spacing of phi",
        ));
    }
    let h = bandwidth;
    let fits: Vec<Option<LocalFit>> = phi.iter().map(|&x0| local_cubic(phi, y, x0, h)).collect();
    // E[RSS] = sigma^2 (n - 2 tr S + tr S^T S) for independent noise
    let (mut rss, mut dof) = (0.0, 0.0);
    for (f, &yi) in fits.iter().zip(y) {
        if let Some(f) = f {
            rss += (yi - f.y0).powi(2);
            dof += 1.0 - 2.0 * f.leverage + f.weight2;
        }
    }
    let sigma2 = if dof > 0.5 { rss / dof } else { 0.0 };
    let y_scale = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let abs_floor = 1e-9 * y_scale / (h * h);

    // (phi, y'', significant) at the interior samples
    let pts: Vec<(f64, f64, bool)> = phi
        .iter()
        .zip(&fits)
        .filter(|(&x, _)| x >= phi[0] + h && x <= phi[n - 1] - h)
        .filter_map(|(&x, f)| f.as_ref().map(|f| (x, f)))
        .map(|(x, f)| {
            let floor = INFLECTION_SIGMAS * (sigma2 * f.d2_var).sqrt() + abs_floor;
            (x, f.d2, f.d2.abs() > floor)
        })
        .collect();

    // maximal runs of one sign: (sign, first index, last index, significant)
    let mut runs: Vec<(bool, usize, usize, bool)> = Vec::new();
    for (k, &(_, s, sig)) in pts.iter().enumerate() {
        let pos = s >= 0.0;
        match runs.last_mut() {
            Some(r) if r.0 == pos => {
                r.2 = k;
                r.3 |= sig;
            }
            _ => runs.push((pos, k, k, sig)),
        }
    }
    let kept: Vec<_> = runs.into_iter().filter(|r| r.3).collect();
    let mut out = Vec::new();
    for pair in kept.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        if a.0 == b.0 {
            continue;
        }
        let zeros: Vec<f64> = (a.2..b.1)
            .filter(|&k| (pts[k].1 >= 0.0) != (pts[k + 1].1 >= 0.0))
            .map(|k| {
                let ((x0, s0, _), (x1, s1, _)) = (pts[k], pts[k + 1]);
                x0 + (x1 - x0) * s0 / (s0 - s1)
            })
            .collect();
        out.push(zeros.iter().sum::<f64>() / zeros.len() as f64);
    }
    Ok(out)
}

/// Mean and standard error of the mean, `s / sqrt(n)` with the sample standard deviation
/// `s` (denominator `n - 1`), of values over seeds. The error is NaN for fewer than two
/// values; both are NaN for none.
pub fn mean_stderr(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    if values.len() < 2 {
        return (mean, f64::NAN);
    }
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phi_c_is_bracketed_only_when_a_lower_scanned_phi_was_unjammed() {
        let phi = [0.50, 0.52, 0.54, 0.56];
        let g_th = 1e-3;
        // unjammed at 0.50 and 0.52: phi_c = 0.54, bracketed
        let g = [1e-5, 2e-4, 5e-3, 1e-2];
        let pc = phi_c_stable(&phi, &g, g_th);
        assert_eq!(pc, Some(0.54));
        assert_eq!(phi_c_bracketed(&phi, pc), "true");
        // rigid from the first scanned phi: phi_c <= 0.50, an upper bound
        let g = [3e-3, 4e-3, 5e-3, 1e-2];
        let pc = phi_c_stable(&phi, &g, g_th);
        assert_eq!(pc, Some(0.50));
        assert_eq!(phi_c_bracketed(&phi, pc), "false");
        // never rigid at the top: no phi_c
        let g = [3e-3, 4e-3, 5e-3, 1e-4];
        assert_eq!(phi_c_bracketed(&phi, phi_c_stable(&phi, &g, g_th)), "");
    }
}
