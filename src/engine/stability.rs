//! Preflight check of the time step against the stiffest force of a scene.
//!
//! Three rates bound `dt` (reduced units, pair of equal masses `m`, reduced mass `m/2`):
//! * the contact oscillation `w_c = sqrt(2 k_n / m)`, damped at the rate `c = 2 xi_n / m`
//!   (relative normal motion of a pair in contact);
//! * the bridge tail: a stretched bridge has the *negative* stiffness
//!   `k_tail = 1.05 f0 sqrt(ell / V_b)` at `s = 0+` (SPEC §2), a physical instability of
//!   growth rate `l_t = sqrt(2 k_tail / m)` with no damping (damping acts only in contact);
//!   an explicit scheme follows it only while `l_t dt` is well below 1.
//! * the integrator's own limit on the damped contact oscillator, from the spectral radius
//!   of its amplification matrix (computed here for the scheme as implemented).
//!
//! The paper's Adams–Bashforth/Adams–Moulton pair is *weakly unstable* on an undamped
//! oscillator at any `dt` (spectral radius `1 + O((w dt)^4)`), and stable with damping up
//! to a limit that grows with `c / w`; velocity Verlet is stable for `w dt < 2` undamped.
//! Undamped, Adams is refused where amplitudes grow by `e` in fewer than
//! `1 / ADAMS_GROWTH_REFUSE` steps.
//!
//! **Packings.** A particle pressed by `z` neighbours is stiffer than a pair: the stiffest
//! normal mode of a packing has `lambda_max = z_eff 2 k_n / m` (Gershgorin: `z_eff <= z_max`),
//! and since the damping matrix of the linear law is `xi_n / k_n` times the contact
//! Hessian, the same mode is damped at `z_eff 2 xi_n / m`. The contact limits are therefore
//! those of the oscillator `w = sqrt(z_eff 2 k_n / m)`, `c = z_eff 2 xi_n / m` (and of every
//! softer mode, `1 <= z <= z_eff`). The stability suite (`wetjam stability`,
//! `validation/stability/README.md`) measures `z_eff` of 3.4–4 in packings at
//! `phi = 0.70–0.85`, where the pair limits accepted time steps 1.5–3.3 times the measured
//! ones; [`PACKING_MODE_FACTOR`] `= 6` covers them with a margin.

use crate::engine::params::ContactParams;
use crate::engine::scheme::Integrator;

/// `l_t dt` above which a run is refused: the tail's growth over one step exceeds `e`.
pub const TAIL_REFUSE: f64 = 1.0;
/// `l_t dt` above which a warning is given.
pub const TAIL_WARN: f64 = 0.5;
/// `z_eff`: the stiffest mode of a packing relative to a pair's (see the module docs).
pub const PACKING_MODE_FACTOR: f64 = 6.0;
/// Growth per step (spectral radius - 1) above which undamped Adams is refused.
pub const ADAMS_GROWTH_REFUSE: f64 = 1e-3;

/// The outcome of a preflight check.
#[derive(Debug, Clone, PartialEq)]
pub struct Preflight {
    pub dt: f64,
    /// Frequency `w_c = sqrt(z_eff 2 k_n / m)` of the stiffest contact mode.
    pub omega_contact: f64,
    /// Its damping rate `c = z_eff 2 xi_n / m`.
    pub damping_rate: f64,
    /// Largest stable `dt` of the integrator on the damped contact oscillator (0 when
    /// unstable at every `dt`).
    pub dt_contact_max: f64,
    /// Growth rate of a stretched bridge (0 when dry).
    pub tail_rate: f64,
    /// Suggested time step: within every limit with a margin of 2.
    pub dt_suggested: f64,
    pub warnings: Vec<String>,
    /// Reasons to refuse the run.
    pub errors: Vec<String>,
}

/// Spectral radius of the scheme's amplification matrix for `x'' = -x - c x'` at step `h`
/// (unit frequency): the matrix is built by stepping the unit vectors, and its eigenvalues
/// are computed exactly.
pub fn spectral_radius(integ: Integrator, h: f64, c: f64) -> f64 {
    // state: (x, v, a_prev) for Adams; (x, v, a) for Verlet
    let step = |s: [f64; 3]| -> [f64; 3] {
        match integ {
            Integrator::Adams => {
                let (x, v, ap) = (s[0], s[1], s[2]);
                let a = -x - c * v;
                let v1 = v + h * (1.5 * a - 0.5 * ap);
                let x1 = x + 0.5 * h * (v + v1);
                [x1, v1, a]
            }
            Integrator::VelocityVerlet => {
                // a = force at (x, v_half of the previous step), as in `fix nve`
                let (x, v, a) = (s[0], s[1], s[2]);
                let vh = v + 0.5 * h * a;
                let x1 = x + h * vh;
                let a1 = -x1 - c * vh;
                [x1, vh + 0.5 * h * a1, a1]
            }
        }
    };
    let mut m = nalgebra::Matrix3::<f64>::zeros();
    for k in 0..3 {
        let mut e = [0.0; 3];
        e[k] = 1.0;
        let col = step(e);
        for r in 0..3 {
            m[(r, k)] = col[r];
        }
    }
    m.complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}

/// Largest `h = w dt` with spectral radius `<= 1 + 1e-12` (bisection on `[h_0, 4]`), or 0
/// when the scheme is already unstable at `h_0 = min(0.05, 0.01 w / c)`, the smallest step
/// of practical use (at `h -> 0` every consistent scheme's growth per step vanishes; with
/// strong damping the explicit limit `~ 1 / c` can lie below 0.05).
pub fn max_stable_h(integ: Integrator, c: f64) -> f64 {
    let stable = |h: f64| spectral_radius(integ, h, c) <= 1.0 + 1e-12;
    let h0 = if c > 0.0 { (0.01 / c).min(0.05) } else { 0.05 };
    let (mut lo, mut hi) = (h0, 4.0);
    if !stable(lo) {
        return 0.0;
    }
    if stable(hi) {
        return hi;
    }
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if stable(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Check `dt` for the given laws (e.g. every `Gamma_s` of a sweep) and particle diameters.
pub fn preflight(
    params: &[ContactParams],
    diameters: &[f64],
    integ: Integrator,
    dt: f64,
) -> Preflight {
    let d_min = diameters.iter().copied().fold(f64::INFINITY, f64::min);
    let m = d_min.powi(3); // lightest particle (mass ~ d^3)
    let k_n = params.iter().map(|p| p.k_n).fold(0.0, f64::max);
    let xi = params.iter().map(|p| p.xi_n).fold(f64::INFINITY, f64::min);
    let z = PACKING_MODE_FACTOR;
    let w = (z * 2.0 * k_n / m).sqrt();
    let c = z * 2.0 * xi / m;
    // every mode from a pair's (z = 1) to the stiffest must be stable
    let dt_contact_max = [1.0, 0.25 * z, 0.5 * z, z]
        .iter()
        .map(|&zz: &f64| {
            let (wz, cz) = ((zz * 2.0 * k_n / m).sqrt(), zz * 2.0 * xi / m);
            max_stable_h(integ, cz / wz) / wz
        })
        .fold(f64::INFINITY, f64::min);
    let k_tail = params
        .iter()
        .filter(|p| p.is_wet())
        .flat_map(|p| {
            diameters
                .iter()
                .flat_map(move |&a| diameters.iter().map(move |&b| p.tail_stiffness(a, b)))
        })
        .fold(0.0, f64::max);
    let tail_rate = (2.0 * k_tail / m).sqrt();
    let mut limits = vec![];
    if dt_contact_max > 0.0 {
        limits.push(0.5 * dt_contact_max);
    }
    if tail_rate > 0.0 {
        limits.push(TAIL_WARN / tail_rate);
    }
    limits.push(0.1 / (2.0 * k_n / m).sqrt());
    let mut warnings = Vec::new();
    let mut errors = Vec::new();
    if dt_contact_max == 0.0 {
        let rho = spectral_radius(integ, w * dt, c / w);
        let growth = rho.ln() / dt;
        let msg = format!(
            "the {} integrator is weakly unstable on an undamped contact (xi_n = {xi:e}): \
             amplitudes of the stiffest packing mode (w = sqrt({z} x 2 k_n/m) = {w:.4}) grow \
             by a factor e every {:.3e} time units ({:.3e} steps) at dt = {dt:e}",
            integ.name(),
            1.0 / growth.max(f64::MIN_POSITIVE),
            1.0 / rho.ln().max(f64::MIN_POSITIVE)
        );
        if rho - 1.0 > ADAMS_GROWTH_REFUSE {
            errors.push(msg);
        } else {
            warnings.push(msg);
        }
        // suggestion: 1/4 of the growth threshold, ~ (1/4)^(1/4) of the dt reaching it
        let mut lo = 1e-6 / w;
        let mut hi = 4.0 / w;
        for _ in 0..60 {
            let mid = (lo * hi).sqrt();
            if spectral_radius(integ, w * mid, c / w) - 1.0 > 0.25 * ADAMS_GROWTH_REFUSE {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        limits.push(lo);
    } else if dt > dt_contact_max {
        errors.push(format!(
            "dt = {dt:e} exceeds the stability limit {dt_contact_max:.4e} of the {} integrator \
             on the stiffest contact mode of a packing (w = sqrt({z} x 2 k_n/m) = {w:.4}, \
             damping {z} x 2 xi_n/m = {c:.4})",
            integ.name()
        ));
    }
    if tail_rate > 0.0 {
        let h = tail_rate * dt;
        if h > TAIL_REFUSE {
            errors.push(format!(
                "dt = {dt:e} does not resolve the bridge tail: its slope 1.05 f0 sqrt(ell/V_b) = \
                 {k_tail:.4e} k_n gives a growth rate {tail_rate:.4e}, rate x dt = {h:.3} > {TAIL_REFUSE}"
            ));
        } else if h > TAIL_WARN {
            warnings.push(format!(
                "the bridge tail (slope {k_tail:.4e} k_n, growth rate {tail_rate:.4e}) is resolved \
                 coarsely: rate x dt = {h:.3} > {TAIL_WARN}; a damped-MD relaxation may then stall \
                 above t_th with the Adams integrator (a smaller dt or integrator = \"verlet\" \
                 relaxes it; validation/paper/README.md)"
            ));
        }
    }
    let dt_suggested = limits.iter().copied().fold(f64::INFINITY, f64::min);
    Preflight {
        dt,
        omega_contact: w,
        damping_rate: c,
        dt_contact_max,
        tail_rate,
        dt_suggested,
        warnings,
        errors,
    }
}

impl Preflight {
    /// `Err` with every reason and the suggested `dt` when the run should be refused.
    pub fn check(&self) -> Result<(), String> {
        if self.errors.is_empty() {
            Ok(())
        } else {
            Err(format!(
                "time step refused: {}; suggested dt = {:.3e} (pass --force-dt to run anyway)",
                self.errors.join("; "),
                self.dt_suggested
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn verlet_undamped_limit_is_two() {
        let h = max_stable_h(Integrator::VelocityVerlet, 0.0);
        assert!((h - 2.0).abs() < 1e-3, "{h}");
    }

    #[test]
    fn adams_is_weakly_unstable_without_damping_and_stable_with_it() {
        assert_eq!(max_stable_h(Integrator::Adams, 0.0), 0.0);
        let r = spectral_radius(Integrator::Adams, 0.1, 0.0);
        // growth 1 + O(h^4): about 1.26e-5 per step at h = 0.1
        assert!(r > 1.0 + 5e-6 && r < 1.0 + 5e-5, "{r}");
        let h = max_stable_h(Integrator::Adams, 1.0);
        assert!(h > 0.9 && h < 1.1, "{h}");
    }

    #[test]
    fn stiff_tails_are_refused_with_a_suggestion() {
        let p = ContactParams {
            gamma_s: 3e-2,
            ..Default::default()
        };
        let pf = preflight(&[p], &[1.0], Integrator::Adams, 0.005);
        let e = pf.check().unwrap_err();
        assert!(
            e.contains("bridge tail") && e.contains("suggested dt"),
            "{e}"
        );
        let ok = preflight(&[p], &[1.0], Integrator::Adams, pf.dt_suggested);
        assert!(ok.check().is_ok(), "{:?}", ok.errors);
        // 1.5e-2 at the paper's dt: accepted, with the warning that names the stall
        let p = ContactParams {
            gamma_s: 1.5e-2,
            ..Default::default()
        };
        let pf = preflight(&[p], &[1.0], Integrator::Adams, 0.005);
        assert!(pf.check().is_ok(), "{:?}", pf.errors);
        assert!(
            pf.warnings
                .iter()
                .any(|w| w.contains("coarsely") && w.contains("stall")),
            "{:?}",
            pf.warnings
        );
        let dry = preflight(
            &[ContactParams::default()],
            &[1.0],
            Integrator::Adams,
            0.005,
        );
        assert!(dry.check().is_ok() && dry.warnings.is_empty());
        let undamped = ContactParams {
            xi_n: 0.0,
            ..Default::default()
        };
        let w = preflight(&[undamped], &[1.0], Integrator::Adams, 0.005);
        assert!(w.check().is_ok() && w.warnings[0].contains("weakly unstable"));
    }
}
