//! The guards' checks of a [`System`] (module doc of [`crate::engine::guard`]): one scan of
//! the list's pairs for the largest overlap, the pair energy and the drive's bound, the
//! energy balance against the last check, and the likely cause named when one trips.

use rayon::prelude::*;

use super::{pair_potential, Baseline, Snapshot, ENERGY_FLOOR, SNAPSHOT_EVERY_CHECKS};
use super::{DEFAULT_MAX_OVERLAP, MAX_OVERLAP_CAP};
use crate::engine::scheme::Integrator;
use crate::engine::state::State;
use crate::engine::system::{SimError, System};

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
