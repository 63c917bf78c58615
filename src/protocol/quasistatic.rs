//! Quasi-static shear: the `omega -> 0` limit of the oscillatory protocol (SPEC §3.3) by
//! energy minimisation instead of time stepping.
//!
//! From a state, relaxed first to mechanical equilibrium at `gamma = 0` (FIRE, [`crate::engine::fire`]),
//! two strained copies are made by an affine simple shear `x -> x ± delta y` with the
//! Lees–Edwards strain set to `gamma = ± delta` (so that pair vectors across the `y` boundary
//! shear with the rest: every minimum-image pair vector changes by `± delta r_y e_x`), and each
//! is relaxed again with FIRE at fixed box. Bridges may form or break during these relaxations;
//! FIRE commits them only in configurations it keeps. The shear modulus is the central
//! difference of the static shear stress `sigma_xy = -W_xy / V` (SPEC §3.4):
//!
//! `G = (sigma_xy(+delta) - sigma_xy(-delta)) / (2 delta)`,
//!
//! the same sign as the storage modulus of [`crate::measure::observe::modulus::fourier_moduli`]
//! (`sigma_xy = gamma_0 (G' sin + G'' cos)` for `gamma = gamma_0 sin`, i.e. `G' = d sigma/d gamma`
//! at `omega -> 0`) and as the static linear-response `G` of [`crate::measure::linear`]. For a fixed
//! network the central difference differs from the linear `G` by `O(delta^2)`; when a bridge
//! forms or breaks the two differ by that event (the counts are reported). There is no loss
//! modulus at zero frequency: it is reported as NaN by the pipeline.
//!
//! The pressure is that of the relaxed unstrained state, which is what the system holds on
//! return.

use crate::engine::fire::{minimize, FireParams, FireReport};
use crate::engine::state::BridgeSet;
use crate::engine::system::{EvalOpts, SimError, System};

/// Asymmetry of the one-sided slopes above which a strain step is taken to have crossed a
/// rearrangement ([`QuasiStaticResult::has_event`]); in the linear regime it is ~1e-5
/// (`validation/paper/qs-events/`: median 5.6e-6 over 665 jammed states at N = 3000).
pub const EVENT_ASYMMETRY: f64 = 0.5;

/// Largest relative distance of a one-sided slope from the linear-response `G` for that
/// slope to be taken as the state's elastic `G` ([`QuasiStaticResult::elastic_g`]).
pub const EVENT_LINEAR_TOL: f64 = 0.2;

/// Settings of the quasi-static measurement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuasiStaticSpec {
    /// Strain step `delta` on each side.
    pub strain: f64,
    /// FIRE force tolerance `max |F_i| < f_tol` of every relaxation.
    pub f_tol: f64,
    /// FIRE base time step.
    pub fire_dt: f64,
    /// Largest number of FIRE iterations of one relaxation.
    pub max_iter: u64,
}

/// The measurement of one state.
#[derive(Debug, Clone, PartialEq)]
pub struct QuasiStaticResult {
    /// The strain step `delta` of each side.
    pub strain: f64,
    /// `G = (sigma_xy(+delta) - sigma_xy(-delta)) / (2 delta)`.
    pub g: f64,
    /// Static shear stress of the relaxed states at `-delta`, `0`, `+delta`.
    pub sigma: [f64; 3],
    /// Contact pressure of the relaxed unstrained state (SPEC §3.4).
    pub pressure: f64,
    /// Bridges formed and broken, relative to the relaxed unstrained state, at `-delta` and
    /// `+delta`.
    pub formed: [usize; 2],
    pub broken: [usize; 2],
    /// Bridges formed and broken while relaxing the unstrained state itself.
    pub formed_ref: usize,
    pub broken_ref: usize,
    /// FIRE iterations (one force evaluation each) of the relaxations at `-delta`, `0`,
    /// `+delta`.
    pub iterations: [u64; 3],
    /// `max_i |F_i|` at the end of each of those relaxations (each below `f_tol`).
    pub max_force: [f64; 3],
    /// The bridges of the relaxed states at `-delta`, `0`, `+delta` (particle ids).
    pub bridges: [BridgeSet; 3],
}

impl QuasiStaticResult {
    /// Force evaluations in total.
    pub fn total_iterations(&self) -> u64 {
        self.iterations.iter().sum()
    }

    /// The one-sided slopes `((sigma_0 - sigma_-) / delta, (sigma_+ - sigma_0) / delta)`.
    /// In the linear regime they agree with `G` to `O(delta)`; a rearrangement inside one
    /// strain step drops the stress on that side and lowers its slope.
    pub fn one_sided(&self) -> (f64, f64) {
        (
            (self.sigma[1] - self.sigma[0]) / self.strain,
            (self.sigma[2] - self.sigma[1]) / self.strain,
        )
    }

    /// `|G_+ - G_-| / (|G_+| + |G_-|)`: 0 for a linear response, near 1 when one side
    /// rearranged.
    pub fn asymmetry(&self) -> f64 {
        let (m, p) = self.one_sided();
        (p - m).abs() / (p.abs() + m.abs())
    }

    /// Whether a strain step crossed a rearrangement: the one-sided slopes disagree
    /// (asymmetry above [`EVENT_ASYMMETRY`]) and the larger exceeds `g_th` (below it the
    /// state counts as unjammed whatever its slopes, whose asymmetry is then the FIRE
    /// residual's).
    pub fn has_event(&self, g_th: f64) -> bool {
        let (m, p) = self.one_sided();
        self.asymmetry() > EVENT_ASYMMETRY && m.max(p) > g_th
    }

    /// The elastic `G` of a state whose measurement has an event, given the static
    /// linear-response `G` of the relaxed state (the limit of a vanishing strain step, in
    /// which nothing rearranges): the one-sided slope nearer to it, the side that did not
    /// rearrange (an event can lower its side's slope, a stress drop, or raise it, a contact
    /// or bridge closing); `g_linear` itself when neither slope is within
    /// [`EVENT_LINEAR_TOL`] of it (both sides rearranged). `validation/qs_events.py` applies
    /// the same rule to a finished run.
    pub fn elastic_g(&self, g_linear: f64) -> f64 {
        let (m, p) = self.one_sided();
        let near = if (m - g_linear).abs() <= (p - g_linear).abs() {
            m
        } else {
            p
        };
        if (near - g_linear).abs() > EVENT_LINEAR_TOL * g_linear.abs() {
            g_linear
        } else {
            near
        }
    }
}

/// Affine simple shear by `dgamma`: `x += dgamma y` for every particle and the
/// Lees–Edwards strain `gamma += dgamma`; velocities are left as they are.
pub fn affine_shear(sys: &mut System, dgamma: f64) {
    for p in &mut sys.state.pos {
        p.x += dgamma * p.y;
    }
    sys.state.bx.gamma += dgamma;
    sys.touch();
}

/// Relax `sys` at fixed box to `max |F_i| < spec.f_tol` with FIRE; FIRE's report (the
/// iterations it took, the final `max |F_i|`).
/// Also the preparation of the `"linear"` method: a Hessian expansion is only meaningful
/// about a state in force balance (`validation/error-vs-runtime`: on the saved, still
/// creeping states the static linear `G` was up to 137% off).
pub fn relax(sys: &mut System, spec: &QuasiStaticSpec, what: &str) -> Result<FireReport, SimError> {
    let mut fp = FireParams::new(spec.fire_dt, spec.f_tol);
    fp.max_iter = spec.max_iter;
    let rep = minimize(sys, &fp)?;
    if !rep.converged {
        return Err(SimError::Failed(format!(
            "relaxation to equilibrium: FIRE did not reach max|F| < {:e} ({what}) within {} \
             iterations at phi = {:.5} (max|F| = {:.3e}); raise shear.qs_f_tol or \
             protocol.max_relax_steps",
            spec.f_tol,
            spec.max_iter,
            sys.state.phi(),
            rep.max_force
        )));
    }
    Ok(rep)
}

/// Measure `G` quasi-statically from the current state (module doc). On return `sys` is the
/// relaxed unstrained state (`gamma = gammadot = 0`, velocities zero).
pub fn quasistatic(
    sys: &mut System,
    spec: &QuasiStaticSpec,
) -> Result<QuasiStaticResult, SimError> {
    if !(spec.strain.is_finite() && spec.strain > 0.0) {
        return Err(SimError::Failed(format!(
            "quasi-static shear: strain step {} must be > 0",
            spec.strain
        )));
    }
    sys.state.bx.gammadot = 0.0;
    let before: BridgeSet = sys.bridges();
    let rep0 = relax(sys, spec, "unstrained state")?;
    let vol = sys.state.bx.volume();
    let m0 = sys.evaluate_committed(EvalOpts::STATIC_MEASURE)?;
    let reference: BridgeSet = sys.bridges();
    let mut sigma = [0.0, m0.sigma_xy(vol), 0.0];
    let mut formed = [0; 2];
    let mut broken = [0; 2];
    let mut iterations = [0, rep0.iterations, 0];
    let mut max_force = [0.0, rep0.max_force, 0.0];
    let mut bridges = [
        BridgeSet::default(),
        reference.clone(),
        BridgeSet::default(),
    ];
    for (k, sign) in [(0usize, -1.0), (1, 1.0)] {
        let mut s = sys.clone();
        affine_shear(&mut s, sign * spec.strain);
        let rep = relax(
            &mut s,
            spec,
            if k == 0 { "at -strain" } else { "at +strain" },
        )?;
        iterations[2 * k] = rep.iterations;
        max_force[2 * k] = rep.max_force;
        let m = s.evaluate_committed(EvalOpts::STATIC_MEASURE)?;
        sigma[2 * k] = m.sigma_xy(vol);
        let b = s.bridges();
        formed[k] = b.difference(&reference).len();
        broken[k] = reference.difference(&b).len();
        bridges[2 * k] = b;
    }
    Ok(QuasiStaticResult {
        strain: spec.strain,
        g: (sigma[2] - sigma[0]) / (2.0 * spec.strain),
        sigma,
        pressure: m0.pressure(vol),
        formed,
        broken,
        formed_ref: reference.difference(&before).len(),
        broken_ref: before.difference(&reference).len(),
        iterations,
        max_force,
        bridges,
    })
}
