//! FIRE 2.0 energy minimisation (Guénolé et al., Comput. Mater. Sci. 175, 109584 (2020)),
//! with the semi-implicit Euler integrator and the recommended parameters.
//!
//! The minimiser sees only the static forces (no damping). Bridges are updated only in
//! configurations the minimiser keeps: the flags computed at a configuration are
//! committed when its power `P = F . v` is positive (the step is accepted) or when the
//! run ends there; when `P <= 0` the configuration is abandoned (the half-step
//! back-off of FIRE 2.0) and the bridges it would have formed or broken are discarded.

use crate::engine::space::Vec3;
use crate::engine::system::{EvalOpts, SimError, System};

/// FIRE 2.0 parameters, in units of the MD time step `dt`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FireParams {
    /// Initial time step.
    pub dt: f64,
    /// `dt_max = 10 dt`.
    pub dt_max: f64,
    /// `dt_min = 0.02 dt`.
    pub dt_min: f64,
    pub n_delay: u32,
    pub n_neg_max: u32,
    pub f_inc: f64,
    pub f_dec: f64,
    pub alpha_0: f64,
    pub f_alpha: f64,
    /// No time-step decrease during the first `n_delay` steps.
    pub initial_delay: bool,
    /// Converged when `max_i |F_i| < f_tol`.
    pub f_tol: f64,
    pub max_iter: u64,
}

impl FireParams {
    /// The parameters recommended by Guénolé et al. (2020), Table 1, for a base step `dt`.
    pub fn new(dt: f64, f_tol: f64) -> Self {
        Self {
            dt,
            dt_max: 10.0 * dt,
            dt_min: 0.02 * dt,
            n_delay: 20,
            n_neg_max: 2000,
            f_inc: 1.1,
            f_dec: 0.5,
            alpha_0: 0.25,
            f_alpha: 0.99,
            initial_delay: true,
            f_tol,
            max_iter: 1_000_000,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FireReport {
    pub iterations: u64,
    pub max_force: f64,
    pub converged: bool,
    /// Configurations abandoned with `P <= 0`.
    pub rejected: u64,
}

/// Minimise to `max |F| < f_tol`. Velocities are zero on return.
pub fn minimize(sys: &mut System, p: &FireParams) -> Result<FireReport, SimError> {
    minimize_observed(sys, p, |_, _| {})
}

/// As [`minimize`], calling `observe(sys, kept)` at every evaluated configuration when the
/// minimiser decides to keep it (`kept = true`) or abandon it.
pub fn minimize_observed(
    sys: &mut System,
    p: &FireParams,
    mut observe: impl FnMut(&System, bool),
) -> Result<FireReport, SimError> {
    let n = sys.n();
    for v in &mut sys.state.vel {
        *v = Vec3::zeros();
    }
    sys.touch();
    sys.evaluate(EvalOpts::STATIC)?;
    observe(sys, true); // the starting configuration is reached by definition
    sys.commit_bridges();
    let mut dt = p.dt;
    let mut alpha = p.alpha_0;
    let mut n_pos: u32 = 0;
    let mut n_neg: u32 = 0;
    let mut rejected = 0;
    let mut it: u64 = 0;
    let mut fmax = sys.max_force();
    let mut converged = fmax < p.f_tol;
    while !converged && it < p.max_iter {
        let st = &mut sys.state;
        let power: f64 = st.force.iter().zip(&st.vel).map(|(f, v)| f.dot(v)).sum();
        if power > 0.0 {
            observe(sys, true);
            sys.commit_bridges();
            n_pos += 1;
            n_neg = 0;
            if n_pos > p.n_delay {
                dt = (dt * p.f_inc).min(p.dt_max);
                alpha *= p.f_alpha;
            }
        } else {
            if it > 0 {
                observe(sys, false);
                rejected += 1;
            }
            n_pos = 0;
            n_neg += 1;
            if n_neg > p.n_neg_max {
                break;
            }
            if !(p.initial_delay && it < p.n_delay as u64) {
                dt = (dt * p.f_dec).max(p.dt_min);
                alpha = p.alpha_0;
            }
            let st = &mut sys.state;
            for (x, v) in st.pos.iter_mut().zip(st.vel.iter_mut()) {
                *x -= 0.5 * dt * *v;
                *v = Vec3::zeros();
            }
        }
        // semi-implicit Euler with velocity mixing
        let st = &mut sys.state;
        for i in 0..n {
            let m_inv = 1.0 / st.mass(i);
            st.vel[i] += dt * m_inv * st.force[i];
        }
        let vnorm = st.vel.iter().map(|v| v.norm_squared()).sum::<f64>().sqrt();
        let fnorm = st
            .force
            .iter()
            .map(|f| f.norm_squared())
            .sum::<f64>()
            .sqrt();
        if fnorm > 0.0 {
            let scale = alpha * vnorm / fnorm;
            for (v, f) in st.vel.iter_mut().zip(&st.force) {
                *v = (1.0 - alpha) * *v + scale * f;
            }
        }
        for (x, v) in st.pos.iter_mut().zip(&st.vel) {
            *x += dt * v;
        }
        it += 1;
        sys.evaluate(EvalOpts::STATIC)?;
        fmax = sys.max_force();
        converged = fmax < p.f_tol;
    }
    // the configuration handed back is one actually reached
    observe(sys, true);
    sys.commit_bridges();
    for v in &mut sys.state.vel {
        *v = Vec3::zeros();
    }
    sys.touch();
    Ok(FireReport {
        iterations: it,
        max_force: fmax,
        converged,
        rejected,
    })
}
