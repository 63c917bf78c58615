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

use rayon::prelude::*;

use crate::engine::integrate::Integrator;
use crate::engine::law::PairCoeffs;
use crate::engine::params::ParamError;
use crate::engine::state::{BridgeSet, State};
use crate::engine::system::{SimError, System};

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

/// What one scan of the pairs found.
#[derive(Debug, Clone, Copy, Default)]
pub struct PairScan {
    /// Largest `D / sigma_ij` and its pair (ids).
    pub max_rel_overlap: f64,
    pub pair: (u32, u32),
    /// Pair potential energy `sum U(D)` ([`pair_potential`]) and `sum |U|`.
    pub potential: f64,
    pub potential_abs: f64,
    /// `sum |r_ij| |F_s|` over interacting pairs (bounds `V |sigma_ab|`).
    pub stress_scale: f64,
    /// Bridged pairs (committed flags).
    pub bridges: u64,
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

/// The overlap limit (fraction of `sigma`) for the system's law.
pub fn overlap_limit(sys: &System) -> f64 {
    sys.guard.config.max_overlap.unwrap_or_else(|| {
        let n_sp = sys.state.species_table.len();
        let mut rel: f64 = 0.0;
        if sys.params.is_wet() {
            for a in 0..n_sp {
                for b in 0..n_sp {
                    let c = sys.law.coeffs(a, b);
                    rel = rel.max(c.f0 / sys.params.k_n / c.sigma);
                }
            }
        }
        (DEFAULT_MAX_OVERLAP + 2.0 * rel).min(MAX_OVERLAP_CAP)
    })
}

/// One pass over the list entries: largest relative overlap, elastic energy, stress scale.
/// In parallel over fixed chunks of particles whose partial results are combined in
/// chunk order, so that the sums do not depend on the number of threads.
pub fn scan_pairs(sys: &System) -> PairScan {
    let st = &sys.state;
    let nl = &sys.nlist;
    let none = PairScan {
        max_rel_overlap: f64::NEG_INFINITY,
        ..Default::default()
    };
    if nl.start().len() != st.len() + 1 {
        return none;
    }
    let offsets = nl.offsets(&st.bx);
    let wet = sys.law.is_wet() && nl.bridge.len() == nl.j().len();
    let k_n = sys.law.k_n();
    let scan = |particles: std::ops::Range<usize>| {
        let mut out = none;
        for i in particles {
            let si = st.species[i] as usize;
            for e in nl.start()[i] as usize..nl.start()[i + 1] as usize {
                let j = nl.j()[e] as usize;
                let c = sys.law.coeffs(si, st.species[j] as usize);
                let r = st.pos[i] - st.pos[j] - offsets[nl.img()[e] as usize];
                let r2 = r.norm_squared();
                if r2 > c.range2_guard {
                    continue;
                }
                let rl = r2.sqrt();
                let delta = c.sigma - rl;
                let bridged = wet && nl.bridge[e];
                out.bridges += bridged as u64;
                let u = pair_potential(&c, k_n, delta, bridged);
                out.potential += u;
                out.potential_abs += u.abs();
                if delta >= 0.0 {
                    out.stress_scale += rl * (k_n * delta + c.f0 * bridged as u8 as f64);
                    let rel = delta / c.sigma;
                    if rel > out.max_rel_overlap {
                        out.max_rel_overlap = rel;
                        out.pair = (st.id[i].min(st.id[j]), st.id[i].max(st.id[j]));
                    }
                } else if bridged {
                    out.stress_scale += rl * c.f0;
                }
            }
        }
        out
    };
    let n = st.len();
    let parts: Vec<PairScan> = (0..n.div_ceil(SCAN_CHUNK))
        .into_par_iter()
        .map(|k| scan(k * SCAN_CHUNK..((k + 1) * SCAN_CHUNK).min(n)))
        .collect();
    parts.iter().fold(none, |mut all, p| {
        all.bridges += p.bridges;
        all.potential += p.potential;
        all.potential_abs += p.potential_abs;
        all.stress_scale += p.stress_scale;
        // the first largest, as one pass in slot order would find it
        if p.max_rel_overlap > all.max_rel_overlap {
            all.max_rel_overlap = p.max_rel_overlap;
            all.pair = p.pair;
        }
        all
    })
}

/// Particles per work item of [`scan_pairs`].
const SCAN_CHUNK: usize = 1024;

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

/// Kinetic energy `sum m u^2 / 2` (peculiar) and the particle with the largest speed.
fn kinetic(st: &State) -> (f64, usize) {
    let mut k = 0.0;
    let (mut best, mut u2max) = (0, -1.0);
    for i in 0..st.len() {
        let u2 = st.vel[i].norm_squared();
        k += 0.5 * st.mass(i) * u2;
        if u2 > u2max {
            u2max = u2;
            best = i;
        }
    }
    (k, best)
}

/// The likely cause of a trip, with the numbers of the preflight check at this `dt`.
pub fn likely_cause(sys: &System, integ: Integrator, dt: f64) -> String {
    let pf = crate::engine::stability::preflight(&[sys.params], &sys.state.diameters(), integ, dt);
    let contact = if pf.dt_contact_max > 0.0 {
        format!(
            "contact limit of {} dt_max = {:.3e} (w = sqrt(2 k_n/m) = {:.3}, damping 2 xi_n/m = {:.3})",
            integ.name(),
            pf.dt_contact_max,
            pf.omega_contact,
            pf.damping_rate
        )
    } else {
        format!(
            "{} is weakly unstable on the undamped contact (xi_n = 0)",
            integ.name()
        )
    };
    let tail = if pf.tail_rate > 0.0 {
        format!(", bridge-tail growth rate x dt = {:.3}", pf.tail_rate * dt)
    } else {
        String::new()
    };
    format!(
        "likely cause: dt = {dt:e} too large ({contact}{tail}); suggested dt = {:.3e}",
        pf.dt_suggested
    )
}

impl System {
    /// Run the guards now (called every `check_every` steps by [`System::step`]).
    pub fn guard_check(&mut self, integ: Integrator, dt: f64) -> Result<(), SimError> {
        let scan = scan_pairs(self);
        let limit = overlap_limit(self);
        if scan.max_rel_overlap > limit {
            return Err(SimError::Overlap {
                step: self.step,
                time: self.state.time,
                id_i: scan.pair.0,
                id_j: scan.pair.1,
                overlap: scan.max_rel_overlap,
                limit,
                cause: likely_cause(self, integ, dt),
            });
        }
        let (kin, fastest) = kinetic(&self.state);
        let energy = kin + scan.potential;
        let st = &self.state;
        let now = Baseline {
            energy,
            kinetic: kin,
            stress_scale: scan.stress_scale,
            gamma: st.bx.gamma,
            gammadot: st.bx.gammadot,
            time: st.time,
        };
        if let Some(b) = self.guard.baseline {
            let f = self.guard.config.energy_factor;
            let dgamma = (now.gamma - b.gamma)
                .abs()
                .max(b.gammadot.abs().max(now.gammadot.abs()) * (now.time - b.time));
            let w_drive = 2.0 * b.stress_scale.max(now.stress_scale) * dgamma;
            let floor = ENERGY_FLOOR * st.len() as f64 + 1e-10 * scan.potential_abs;
            let allowed = b.energy + (f - 1.0) * b.kinetic + w_drive + floor;
            if energy > allowed {
                return Err(SimError::EnergyJump {
                    step: self.step,
                    time: st.time,
                    steps: self.guard.config.check_every,
                    from: b.energy,
                    to: energy,
                    allowed,
                    id: st.id[fastest],
                    speed: st.vel[fastest].norm(),
                    cause: likely_cause(self, integ, dt),
                });
            }
        }
        self.guard.baseline = Some(now);
        self.guard.passed += 1;
        let snapshot_due = self.guard.last_good.is_none()
            || self.guard.passed.is_multiple_of(SNAPSHOT_EVERY_CHECKS);
        if self.guard.keep_last_good && snapshot_due {
            let bridges = self.bridges();
            self.guard.last_good = Some(Box::new(Snapshot {
                state: self.state.clone(),
                bridges,
                step: self.step,
            }));
        }
        Ok(())
    }

    /// A system holding the last good state (same law and skin), to save or continue.
    pub fn last_good_system(&self) -> Option<System> {
        let snap = self.guard.last_good()?;
        let mut sys = System::new(snap.state.clone(), self.params, self.nlist.skin).ok()?;
        sys.set_bridges(snap.bridges.clone());
        sys.step = snap.step;
        sys.guard.config = self.guard.config;
        Some(sys)
    }
}
