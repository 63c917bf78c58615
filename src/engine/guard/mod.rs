//! Runtime guards of the time integration, beyond the per-step checks of
//! [`crate::engine::integrate`] (non-finite state, more than `d/4` per step):
//!
//! * **overlap**: a pair overlapping by more than `max_overlap sigma_ij`. A stable run of
//!   the linear law reaches large overlaps only through the capillary attraction or heavy
//!   compression: the zero-force overlap `delta_0 = f0 / k_n` is 18% of `d` at
//!   `Gamma_s = 3e-2`, an undamped pair captured from rest overshoots to `2 delta_0`, and
//!   the largest overlap of a relaxed dry packing at `phi = 0.85` is 0.13 `d` at `N = 64`,
//!   0.19 `d` at `N = 256`. The default limit is `0.35 + 2 delta_0 / sigma`, capped at
//!   [`MAX_OVERLAP_CAP`] (beyond it the centres nearly coincide and the pair direction is
//!   meaningless: at `Gamma_s = 0.1`, `2 delta_0 = 1.18 d`, the law itself breaks down).
//! * **energy**: the mechanical energy `E = K + U` (kinetic + pair potentials: spring,
//!   capillary `-f0 D` in contact and the tail's integral, see [`pair_potential`]) rising
//!   between two checks by more than the physics allows. `E` is conserved by the exact
//!   undamped dynamics, lowered by damping and by ruptures (the stretched bridge's energy
//!   `U(d_c) > 0` is lost), and raised only by the drive; a bridge forms at `D = 0` where
//!   `U` is continuous. The allowed rise is
//!   `E_now <= E_prev + (F - 1) K_prev + W_drive + N e_floor + 1e-10 sum|U|`: `F` (default
//!   10) allows the integrator's own bounded energy error (in units of `K`), `W_drive = 2 S |dgamma|`
//!   bounds the work of the imposed shear over the window
//!   (`S = sum_pairs |r_ij| |F_ij| >= V |sigma_xy|`, `dgamma` from the strain and the rates
//!   at both checks), the last terms are round-off. A numerical instability grows `K`
//!   exponentially and trips within a check or two; relaxation, compression (the baseline
//!   restarts at every affine step) and shear do not.
//!
//! The checks run every `check_every` steps (default 100) with one pass over the list
//! entries and one over the particles: 0.3 force evaluations at `N = 3000`, 0.3% of the
//! run (`cargo run --release --example guard_overhead`). When [`Guard::keep_last_good`] is
//! set, the state at a passed check (the first, then every [`SNAPSHOT_EVERY_CHECKS`]th) is
//! kept so that a protocol can save it when a guard trips.

pub mod check;

use crate::engine::law::PairCoeffs;
use crate::engine::params::ParamError;
use crate::engine::state::{BridgeSet, State};

/// Overlap limit (fraction of `sigma_ij`) beyond twice the zero-force overlap.
pub const DEFAULT_MAX_OVERLAP: f64 = 0.35;
/// Largest default overlap limit (fraction of `sigma_ij`).
pub const MAX_OVERLAP_CAP: f64 = 0.9;
/// Allowed factor `F`: the energy may rise by `(F - 1) K` between checks. A stable
/// integrator's energy error is bounded; velocity Verlet's, at `w dt` on a contact mode, by
/// a factor `1 / (1 - (w dt / 2)^2)` of the oscillation energy: 10 at `w dt = 1.9`, so the
/// guard stays quiet up to 95% of Verlet's limit and trips on growth.
pub const DEFAULT_ENERGY_FACTOR: f64 = 10.0;
/// Steps between two checks.
pub const DEFAULT_CHECK_EVERY: u64 = 100;
/// A kept state is refreshed every this many passed checks (a copy of the state costs
/// about 1.4 force evaluations at `N = 3000`, see `examples/guard_overhead.rs`).
pub const SNAPSHOT_EVERY_CHECKS: u64 = 10;
/// Energy floor per particle (units `k_n d^2`): below it nothing is judged.
pub const ENERGY_FLOOR: f64 = 1e-12;

/// Settings of the guards (scene table `[guard]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuardConfig {
    /// Largest overlap as a fraction of `sigma_ij`; `None`: `min(DEFAULT_MAX_OVERLAP +
    /// 2 delta_0 / sigma, MAX_OVERLAP_CAP)` of the law in use. `f64::INFINITY` disables it.
    pub max_overlap: Option<f64>,
    /// Energy factor `F`; `f64::INFINITY` disables the check.
    pub energy_factor: f64,
    /// Steps between checks (0 disables both guards).
    pub check_every: u64,
}

impl Default for GuardConfig {
    fn default() -> Self {
        Self {
            max_overlap: None,
            energy_factor: DEFAULT_ENERGY_FACTOR,
            check_every: DEFAULT_CHECK_EVERY,
        }
    }
}

impl GuardConfig {
    pub fn validate(&self) -> Result<(), ParamError> {
        if let Some(x) = self.max_overlap {
            if x.is_nan() || x <= 0.0 {
                return Err(ParamError::new(
                    "guard.max_overlap",
                    x,
                    "max_overlap > 0 (fraction of the contact distance)",
                ));
            }
        }
        if self.energy_factor.is_nan() || self.energy_factor < 1.0 {
            return Err(ParamError::new(
                "guard.energy_factor",
                self.energy_factor,
                "energy_factor >= 1",
            ));
        }
        Ok(())
    }
}

/// A state that passed a check, with its bridges.
#[derive(Debug, Clone)]
pub struct Snapshot {
    pub state: State,
    pub bridges: BridgeSet,
    pub step: u64,
}

/// The guards' settings and their memory between checks.
#[derive(Debug, Clone, Default)]
pub struct Guard {
    pub config: GuardConfig,
    /// Keep the state of the last passed check (see [`Guard::last_good`]).
    pub keep_last_good: bool,
    baseline: Option<Baseline>,
    last_good: Option<Box<Snapshot>>,
    /// Checks passed so far.
    passed: u64,
}

#[derive(Debug, Clone, Copy)]
struct Baseline {
    energy: f64,
    kinetic: f64,
    stress_scale: f64,
    gamma: f64,
    gammadot: f64,
    time: f64,
}

impl Guard {
    pub fn new(config: GuardConfig) -> Self {
        Self {
            config,
            ..Default::default()
        }
    }

    /// Is a check due after step number `step`?
    #[inline(always)]
    pub fn due(&self, step: u64) -> bool {
        self.config.check_every > 0 && step.is_multiple_of(self.config.check_every)
    }

    /// Forget the energy baseline (the state was changed from outside: affine step, new
    /// law, new velocities).
    pub fn reset(&mut self) {
        self.baseline = None;
    }

    /// The state at the last passed check, if kept.
    pub fn last_good(&self) -> Option<&Snapshot> {
        self.last_good.as_deref()
    }
}

/// `int_0^x dy / (1 + 1.05 y + 2.5 y^2)` (closed form), the shape of the tail potential.
pub fn tail_integral(x: f64) -> f64 {
    let q = (4.0 * 2.5 - 1.05f64 * 1.05).sqrt();
    2.0 / q * (((5.0 * x + 1.05) / q).atan() - (1.05 / q).atan())
}

/// Pair potential `U(D)` of the static force, `F_s = dU/dD` (SPEC §2), zero at `D = 0`:
/// `k_n D^2 / 2 - f0 D` in contact (the bridge is formed there), the tail's integral
/// `(f0 / a) I(a s)` for a stretched bridge (`a = sqrt(ell / V_b)`, `s = -D <= d_c`), 0
/// otherwise. A rupture at `s = d_c` loses `(f0 / a) I(a d_c)`.
pub fn pair_potential(c: &PairCoeffs, k_n: f64, delta: f64, bridge: bool) -> f64 {
    if delta >= 0.0 {
        0.5 * k_n * delta * delta - c.f0 * delta
    } else if bridge && -delta <= c.d_c {
        c.f0 / c.sh_scale * tail_integral(-delta * c.sh_scale)
    } else {
        0.0
    }
}
