//! Storage and loss moduli from one cycle of the shear stress (SPEC §3.4):
//!
//! `G' = (omega / pi) * integral sigma_xy(t) sin(omega (t - t0)) dt / gamma_0`,
//! `G'' = (omega / pi) * integral sigma_xy(t) cos(omega (t - t0)) dt / gamma_0`,
//!
//! over one period `T = 2 pi / omega`, for the drive `gamma(t) = gamma_0 sin(omega (t - t0))`
//! ([`crate::Drive::Oscillatory`]). For `sigma_xy = gamma_0 (G' sin + G'' cos) + c` the
//! projections return `G'` and `G''` exactly; the constant `c` (a residual stress) drops out.
//!
//! Quadrature: the trapezoid rule on the samples over `[t_first, t_first + T]`. The samples
//! must start the window and reach its end; when the last sample lies past `t_first + T`
//! (a time step that does not divide `T`), the integrand in the last interval is linearly
//! interpolated to the window end. The error is `O(h^2)` for spacing `h`, and for uniform
//! samples spanning exactly `T` the rule is exact for the harmonics below Nyquist.

use std::cmp::Ordering;
use std::f64::consts::PI;

use crate::engine::params::ParamError;

/// Relative slack in `t_last >= t_first + T` allowed for the round-off of sampled times.
pub const SPAN_ROUNDOFF: f64 = 1e-9;

/// `(G', G'')` (storage, loss) from the samples `(t[k], sigma_xy[k])` of one cycle of
/// `gamma(t) = gamma_0 sin(omega (t - t0))`; see the module doc for the quadrature.
///
/// Errors: lengths differ or fewer than 3 samples; `t` not strictly increasing; `omega` or
/// `gamma_0` not positive; the samples not covering one period `T` from `t[0]`, or reaching
/// past it by more than their last interval.
pub fn fourier_moduli(
    t: &[f64],
    sigma_xy: &[f64],
    omega: f64,
    gamma_0: f64,
    t0: f64,
) -> Result<(f64, f64), ParamError> {
    if sigma_xy.len() != t.len() {
        return Err(ParamError::new(
            "sigma_xy",
            format!("{} samples for {} times", sigma_xy.len(), t.len()),
            "one sample per time in t",
        ));
    }
    let n = t.len();
    if n < 3 {
        return Err(ParamError::new(
            "t",
            format!("{n} samples"),
            "at least 3 samples",
        ));
    }
    if !(omega.is_finite() && omega > 0.0) {
        return Err(ParamError::new("omega", omega, "omega > 0"));
    }
    if !(gamma_0.is_finite() && gamma_0 > 0.0) {
        return Err(ParamError::new("gamma_0", gamma_0, "gamma_0 > 0"));
    }
    if let Some(k) = (1..n)
        .find(|&k| !t[k].is_finite() || t[k].partial_cmp(&t[k - 1]) != Some(Ordering::Greater))
    {
        return Err(ParamError::new(
            "t",
            format!("t[{k}] = {} after t[{}] = {}", t[k], k - 1, t[k - 1]),
            "strictly increasing finite times",
        ));
    }
    let period = 2.0 * PI / omega;
    let t_end = t[0] + period;
    let span = t[n - 1] - t[0];
    if t[n - 1] < t_end - SPAN_ROUNDOFF * period || t[n - 2] >= t_end {
        return Err(ParamError::new(
            "t",
            format!("samples spanning {span} (one period 2 pi/omega = {period})"),
            "samples from the start of one period to its end, at most one interval beyond",
        ));
    }
    let (mut s_int, mut c_int) = (0.0, 0.0);
    let f = |k: usize| {
        let ph = omega * (t[k] - t0);
        (sigma_xy[k] * ph.sin(), sigma_xy[k] * ph.cos())
    };
    let mut prev = f(0);
    for k in 1..n {
        let mut cur = f(k);
        let mut h = t[k] - t[k - 1];
        if k == n - 1 && t[k] > t_end {
            // integrand interpolated linearly to the window end
            let a = (t_end - t[k - 1]) / h;
            cur = (prev.0 + a * (cur.0 - prev.0), prev.1 + a * (cur.1 - prev.1));
            h = t_end - t[k - 1];
        }
        s_int += 0.5 * h * (prev.0 + cur.0);
        c_int += 0.5 * h * (prev.1 + cur.1);
        prev = cur;
    }
    let scale = omega / (PI * gamma_0);
    Ok((scale * s_int, scale * c_int))
}

/// Shear modulus of an FCC crystal of spheres with linear contacts (spring `k_n`, diameter
/// `d`) at nearest-neighbour distance `r0 < d`, for `xy` shear along the cubic axes.
///
/// Derivation. Each nearest-neighbour bond has energy `U(r) = k_n (d - r)^2 / 2` and force
/// `F = -U'(r) = k_n (d - r) > 0`; next neighbours, at `sqrt(2) r0 > d`, do not touch.
/// Under simple shear `r -> r + gamma r_y e_x` at fixed volume `V`, `E(gamma) = sum_b U(r_b)`
/// and `sigma_xy = (1/V) dE/dgamma = -W_xy / V` (the sign of SPEC §3.4). Every FCC site is an
/// inversion centre, so the bond forces on a site cancel at any homogeneous strain: the
/// affine motion is an equilibrium and there is no non-affine relaxation. Hence `G` is the
/// Born term with the pre-stress (tension) term,
///
/// `G = (1/V) d^2E/dgamma^2 = (1/V) sum_b [U'' r^2 n_x^2 n_y^2 + U' r n_y^2 (1 - n_x^2)]`
///   ` = (1/V) sum_b [k_n r0^2 n_x^2 n_y^2 - F r0 n_y^2 (1 - n_x^2)]`,
///
/// using `d|r'|/dgamma = r'_x r_y / |r'|`. Over the 12 directions `(±1, ±1, 0)/sqrt 2` and
/// permutations, `sum n_x^2 n_y^2 = 1` and `sum n_y^2 (1 - n_x^2) = 3`; each site owns 6
/// bonds, and the number density is `N/V = 4/a^3 = sqrt(2) / r0^3` (`a = sqrt(2) r0`):
///
/// `G = (sqrt(2) / r0^3) (k_n r0^2 - 3 F r0) / 2 = sqrt(2) k_n (4 r0 - 3 d) / (2 r0^2)`.
pub fn fcc_shear_modulus(r0: f64, d: f64, k_n: f64) -> f64 {
    2f64.sqrt() * k_n * (4.0 * r0 - 3.0 * d) / (2.0 * r0 * r0)
}

/// Contact pressure of the same crystal (SPEC §3.4, `P = (1/3V) sum_b r . F`): six bonds per
/// site, `P = 2 (N/V) r0 F = 2 sqrt(2) k_n (d - r0) / r0^2`.
pub fn fcc_pressure(r0: f64, d: f64, k_n: f64) -> f64 {
    2.0 * 2f64.sqrt() * k_n * (d - r0) / (r0 * r0)
}
