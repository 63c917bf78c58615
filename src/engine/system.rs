//! A simulated system: particles, the law, and the neighbour list that carries bridges.
//!
//! [`System::evaluate`] computes forces at the current configuration and writes the pairs'
//! new bridge flags as *tentative*; [`System::commit_bridges`] accepts them. MD commits every
//! evaluation; FIRE commits only configurations it keeps, so a bridge never forms in a
//! trial configuration that the minimiser rejects.

use crate::engine::force::{pair_forces, sweep, Inputs, Measure, Motion};
use crate::engine::guard::Guard;
use crate::engine::law::{ContactLaw, Law};
use crate::engine::neighbor::{NeighborList, CHUNK};
use crate::engine::params::{check_min, ContactParams, ParamError};
use crate::engine::space::Vec3;
use crate::engine::state::{BridgeSet, State};

/// Default Verlet skin (in units of `d`).
pub const DEFAULT_SKIN: f64 = 0.15;

#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error(transparent)]
    Param(#[from] ParamError),
    #[error(
        "the state blew up at step {step} (t = {time}): particle id {id} has a non-finite \
         position or velocity; the likely cause is a time step too large for the stiffest \
         force (contact k_n, bridge tail slope 1.05 f0 sqrt(d/V_b), or damping xi_n/m)"
    )]
    NonFinite { step: u64, id: u32, time: f64 },
    #[error(
        "the integration lost stability at step {step} (t = {time}): particle id {id} moves \
         at speed {speed:.3e}, more than d/4 per step of dt = {dt}; reduce dt below the \
         stability limit of the stiffest force (contact k_n, bridge tail slope \
         1.05 f0 sqrt(d/V_b), damping xi_n/m)"
    )]
    Unstable {
        step: u64,
        id: u32,
        time: f64,
        speed: f64,
        dt: f64,
    },
    #[error(
        "overlap guard at step {step} (t = {time}): particles {id_i} and {id_j} overlap by \
         {overlap:.4} of their contact distance, beyond guard.max_overlap = {limit:.4}; {cause}"
    )]
    Overlap {
        step: u64,
        time: f64,
        id_i: u32,
        id_j: u32,
        overlap: f64,
        limit: f64,
        cause: String,
    },
    #[error(
        "energy guard at step {step} (t = {time}): kinetic + pair potential energy rose from \
         {from:.4e} to {to:.4e} in {steps} steps, above the {allowed:.4e} allowed (start value, \
         guard.energy_factor x kinetic energy, work of the drive); fastest particle id {id} at \
         speed {speed:.3e}; {cause}"
    )]
    EnergyJump {
        step: u64,
        time: f64,
        steps: u64,
        from: f64,
        to: f64,
        allowed: f64,
        id: u32,
        speed: f64,
        cause: String,
    },
    #[error("{source}; the last good state (step {step}) is saved in {path}")]
    Checkpointed {
        source: Box<SimError>,
        step: u64,
        path: std::path::PathBuf,
    },
    #[error("{0}")]
    Failed(String),
}

impl SimError {
    /// Did the integration lose stability (a guard or a per-step check tripped)?
    pub fn is_instability(&self) -> bool {
        match self {
            SimError::NonFinite { .. }
            | SimError::Unstable { .. }
            | SimError::Overlap { .. }
            | SimError::EnergyJump { .. } => true,
            SimError::Checkpointed { source, .. } => source.is_instability(),
            _ => false,
        }
    }
}

/// Which terms an evaluation includes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EvalOpts {
    /// Include the viscous force (skipped anyway when `xi_n = 0`).
    pub damping: bool,
    /// Compute stress, energy and contact counts.
    pub measure: bool,
}

impl EvalOpts {
    pub const MD: EvalOpts = EvalOpts {
        damping: true,
        measure: false,
    };
    pub const MD_MEASURE: EvalOpts = EvalOpts {
        damping: true,
        measure: true,
    };
    pub const STATIC: EvalOpts = EvalOpts {
        damping: false,
        measure: false,
    };
    pub const STATIC_MEASURE: EvalOpts = EvalOpts {
        damping: false,
        measure: true,
    };
}

#[derive(Debug, Clone)]
pub struct System {
    pub state: State,
    pub params: ContactParams,
    pub law: Law,
    pub nlist: NeighborList,
    /// Steps taken by the integrators.
    pub step: u64,
    /// Does `state.force` hold the forces of the current positions and velocities?
    /// (Velocity Verlet reuses them; anything that moves particles clears it.)
    pub forces_current: bool,
    /// Runtime guards checked every few steps ([`crate::engine::guard`]).
    pub guard: Guard,
    /// Scratch: one force vector per list entry (pass 1 of the force loop writes it, the
    /// gather of pass 2 reads it).
    pub(crate) pair_f: Vec<Vec3>,
    /// Implementation of the force loop's pass 1 (results are bitwise the same).
    pub kernel: crate::engine::simd::Kernel,
    /// How the sweep's workers store what another reads next (results are bitwise the
    /// same; [`crate::engine::parallel::handoff`]).
    pub handoff: crate::engine::parallel::handoff::Handoff,
    /// How many of the pool's threads a sweep may run on (results are bitwise the same;
    /// [`crate::engine::parallel::tune`]).
    pub workers: crate::engine::parallel::tune::Workers,
    /// Whether a sweep on several workers uses a halo (results are bitwise the same;
    /// [`crate::engine::parallel::halo`]).
    pub halo: crate::engine::parallel::halo::HaloSetting,
    /// The choices of [`crate::engine::parallel::handoff::Handoff::Auto`], [`crate::engine::parallel::tune::Workers::Auto`]
    /// and [`crate::engine::parallel::halo::HaloSetting::Auto`], from the sweeps' times.
    pub tuner: crate::engine::parallel::tune::Tuner,
    /// The halos laid out for the list's current build.
    pub halos: crate::engine::parallel::halo::Halos,
}

impl System {
    /// Build a system; rejects a box shorter than two interaction ranges. The skin is
    /// reduced if needed so that the list cutoff stays below `L/2`.
    pub fn new(state: State, params: ContactParams, skin: f64) -> Result<Self, ParamError> {
        let law = Law::new(&params, &state.diameters())?;
        check_min("skin", skin, 0.0, false, "skin > 0")?;
        let range = law.max_range();
        let l = state.bx.l;
        if l <= 2.0 * range {
            return Err(ParamError::new(
                "L",
                l,
                "L > 2 x interaction range (largest diameter + d_c)",
            ));
        }
        let skin = skin.min(0.999 * (0.5 * l - range));
        Ok(Self {
            state,
            params,
            law,
            nlist: NeighborList::new(skin),
            step: 0,
            forces_current: false,
            guard: Guard::default(),
            pair_f: Vec::new(),
            kernel: crate::engine::simd::Kernel::Auto,
            handoff: crate::engine::parallel::handoff::Handoff::Auto,
            workers: crate::engine::parallel::tune::Workers::Auto,
            halo: crate::engine::parallel::halo::HaloSetting::On,
            tuner: crate::engine::parallel::tune::Tuner::default(),
            halos: Default::default(),
        })
    }

    pub fn n(&self) -> usize {
        self.state.len()
    }

    /// Change the contact parameters (e.g. dry to wet); bridges are kept if the new law is wet.
    pub fn set_params(&mut self, params: ContactParams) -> Result<(), ParamError> {
        let law = Law::new(&params, &self.state.diameters())?;
        if self.state.bx.l <= 2.0 * law.max_range() {
            return Err(ParamError::new(
                "L",
                self.state.bx.l,
                "L > 2 x interaction range (largest diameter + d_c)",
            ));
        }
        let keep = if law.is_wet() {
            self.bridges()
        } else {
            BridgeSet::default()
        };
        self.params = params;
        self.law = law;
        self.nlist.set_bridges(keep);
        self.forces_current = false;
        self.guard.reset();
        Ok(())
    }

    /// Rebuild the neighbour list if any pair may have moved by more than the skin.
    /// Returns whether it was rebuilt; reports a non-finite position by particle id.
    pub fn ensure_neighbors(&mut self) -> Result<bool, SimError> {
        match self.nlist.needs_rebuild(&self.state) {
            Ok(false) => Ok(false),
            Ok(true) => {
                self.rebuild_neighbors()?;
                Ok(true)
            }
            Err(slot) => Err(SimError::NonFinite {
                step: self.step,
                id: self.state.id[slot],
                time: self.state.time,
            }),
        }
    }

    fn rebuild_neighbors(&mut self) -> Result<(), SimError> {
        self.check_finite()?;
        let range = self.law.max_range();
        let wet = self.law.is_wet();
        self.nlist.build(&mut self.state, range, wet);
        Ok(())
    }

    fn check_finite(&self) -> Result<(), SimError> {
        let s = &self.state;
        if let Some(i) = (0..s.len()).find(|&i| {
            !(s.pos[i].iter().all(|x| x.is_finite()) && s.vel[i].iter().all(|x| x.is_finite()))
        }) {
            return Err(SimError::NonFinite {
                step: self.step,
                id: s.id[i],
                time: s.time,
            });
        }
        Ok(())
    }

    /// Forces at the current configuration into `state.force`; the bridge flags it implies
    /// are tentative until [`System::commit_bridges`].
    pub fn evaluate(&mut self, opts: EvalOpts) -> Result<Measure, SimError> {
        let m = self.pair_forces(opts)?;
        let pass = self.kernel.pass(self.n());
        crate::engine::force::gather_all(&self.nlist, &self.pair_f, &mut self.state.force, pass);
        Ok(m)
    }

    /// Pass 1 of [`System::evaluate`] ([`crate::engine::force::pair_forces`]) with the neighbour
    /// list kept valid: a list that is stale, or already beyond its skin through strain or
    /// deformation, is rebuilt first; otherwise the pass itself measures the displacements
    /// since the build, and in the (rare) step where they exceed the skin the list is
    /// rebuilt and the pass repeated. Leaves `state.force` without the second particles'
    /// share, which [`crate::engine::force::gather_pass`] adds from `pair_f`.
    pub(crate) fn pair_forces(&mut self, opts: EvalOpts) -> Result<Measure, SimError> {
        // the positions may have been moved before this call (another integrator, FIRE)
        self.nlist.drop_displacement_hint();
        let fresh = self.nlist.is_stale(&self.state);
        if fresh {
            self.rebuild_neighbors()?;
        }
        let (m, motion) = self.pass1(opts);
        if !motion.finite {
            self.check_finite()?;
        }
        if fresh
            || !self
                .nlist
                .exceeds_skin(&self.state, motion.max_disp2.sqrt())
        {
            return Ok(m);
        }
        self.rebuild_neighbors()?;
        Ok(self.pass1(opts).0)
    }

    fn pass1(&mut self, opts: EvalOpts) -> (Measure, crate::engine::force::Motion) {
        let damp = opts.damping && self.law.xi_n() > 0.0;
        let shear = self.state.bx.gammadot != 0.0;
        let mut flags = std::mem::take(&mut self.nlist.bridge_next);
        let inp = Inputs {
            pos: &self.state.pos,
            vel: &self.state.vel,
            species: &self.state.species,
            bx: self.state.bx,
            nlist: &self.nlist,
            kernel: self.kernel,
        };
        let force = &mut self.state.force;
        let pf = &mut self.pair_f;
        let r = match &self.law {
            Law::Dry(l) => eval_law(l, damp, shear, opts.measure, &inp, force, &mut flags, pf),
            Law::Wet(l) => eval_law(l, damp, shear, opts.measure, &inp, force, &mut flags, pf),
        };
        self.nlist.bridge_next = flags;
        r
    }

    /// One step's forces and update in a single sweep over the chunks, on the current
    /// thread pool ([`crate::engine::force::sweep`]): `update(pos, vel, force, history, species)`
    /// is called on each chunk's slices once its forces are complete, and returns a value
    /// of which the largest is returned. `state.force` is not kept (most chunks' forces are
    /// summed in a worker's buffer, [`crate::engine::force::sweep`]). The list is brought up to date
    /// first (the sweep cannot rebuild it midway). The new bridge flags are tentative until
    /// [`System::commit_bridges`].
    pub(crate) fn sweep(
        &mut self,
        damping: bool,
        update: impl Fn(&mut [Vec3], &mut [Vec3], &mut [Vec3], &mut [Vec3], &[u8]) -> f64 + Sync,
    ) -> Result<f64, SimError> {
        // the list brought up to date: from the displacements the last sweep left, if
        // nothing has moved the particles since (checked below), else by a pass over them
        match self.nlist.take_displacement_hint() {
            Some(d2) if !self.nlist.is_stale(&self.state) => {
                if self.nlist.exceeds_skin(&self.state, d2.sqrt()) {
                    self.rebuild_neighbors()?;
                }
            }
            _ => {
                self.ensure_neighbors()?;
            }
        }
        let damp = damping && self.law.xi_n() > 0.0;
        let shear = self.state.bx.gammadot != 0.0;
        let mut flags = std::mem::take(&mut self.nlist.bridge_next);
        let st = &mut self.state;
        let species = &st.species;
        let upd = |c: usize, pos: &mut [Vec3], vel: &mut [Vec3], f: &mut [Vec3], h: &mut [Vec3]| {
            let i0 = c * CHUNK;
            update(pos, vel, f, h, &species[i0..i0 + pos.len()])
        };
        let (pos, vel, force, hist) = (&mut st.pos, &mut st.vel, &mut st.force, &mut st.history);
        let (bx, nl, kernel, pf) = (st.bx, &self.nlist, self.kernel, &mut self.pair_f);
        let halos = &self.halos;
        // on how many workers, the stores of what one hands on to another, and with a halo
        // or not (where one can be laid out): timed for the tuner
        let threads = rayon::current_num_threads();
        let halo_possible = self.law.single_species()
            && crate::engine::force::halo_applies(kernel.pass(pos.len()), threads)
            && self.halo != crate::engine::parallel::halo::HaloSetting::Off
            && self.halos.get(nl, threads).is_some();
        let settings = crate::engine::parallel::tune::Settings {
            handoff: self.handoff,
            workers: self.workers,
            halo: if halo_possible {
                self.halo
            } else {
                crate::engine::parallel::halo::HaloSetting::Off
            },
        };
        let plan = self.tuner.choose(settings, threads);
        let clock = std::time::Instant::now();
        macro_rules! go {
            ($l:expr) => {
                match (damp, shear) {
                    (false, false) => sweep::<_, _, false, false>(
                        $l, pos, vel, species, bx, nl, halos, kernel, plan, force, &mut flags, pf,
                        hist, upd,
                    ),
                    (false, true) => sweep::<_, _, false, true>(
                        $l, pos, vel, species, bx, nl, halos, kernel, plan, force, &mut flags, pf,
                        hist, upd,
                    ),
                    (true, false) => sweep::<_, _, true, false>(
                        $l, pos, vel, species, bx, nl, halos, kernel, plan, force, &mut flags, pf,
                        hist, upd,
                    ),
                    (true, true) => sweep::<_, _, true, true>(
                        $l, pos, vel, species, bx, nl, halos, kernel, plan, force, &mut flags, pf,
                        hist, upd,
                    ),
                }
            };
        }
        let swept = match &self.law {
            Law::Dry(l) => go!(l),
            Law::Wet(l) => go!(l),
        };
        let time = clock.elapsed();
        self.tuner.record(settings, threads, plan, time);
        self.nlist.bridge_next = flags;
        // pass 1 measured the displacements it read: beyond the skin only if the particles
        // were moved since the last step without `System::touch` (the hint was stale)
        if !swept.before.finite {
            self.check_finite()?;
        }
        if self
            .nlist
            .exceeds_skin(&self.state, swept.before.max_disp2.sqrt())
        {
            return Err(SimError::Failed(
                "particles were moved between two steps without System::touch(): the \
                 neighbour list was out of date for this step's forces"
                    .into(),
            ));
        }
        if swept.after.finite {
            self.nlist.set_displacement_hint(swept.after.max_disp2);
        }
        Ok(swept.most)
    }

    /// Accept the bridge flags of the last evaluation.
    pub fn commit_bridges(&mut self) {
        if self.law.is_wet() {
            self.nlist.commit();
        }
    }

    /// Evaluate and commit: the configuration is one the dynamics actually reached.
    pub fn evaluate_committed(&mut self, opts: EvalOpts) -> Result<Measure, SimError> {
        let m = self.evaluate(opts)?;
        self.commit_bridges();
        Ok(m)
    }

    /// The committed bridge set, by particle id.
    pub fn bridges(&self) -> BridgeSet {
        self.nlist.bridges(&self.state)
    }

    /// Replace the bridge set (ids); it takes effect at the next evaluation.
    pub fn set_bridges(&mut self, set: BridgeSet) {
        self.nlist.set_bridges(set);
        self.forces_current = false;
    }

    /// Declare that positions or velocities were changed from outside: forces are stale and
    /// the multistep history restarts.
    pub fn touch(&mut self) {
        self.nlist.drop_displacement_hint();
        self.forces_current = false;
        self.state.history_valid = false;
        self.guard.reset();
    }

    /// Affine rescaling of positions and box by `factor` (compression when < 1).
    pub fn rescale(&mut self, factor: f64) {
        for p in &mut self.state.pos {
            *p *= factor;
        }
        self.state.bx.l *= factor;
        self.nlist.rescaled(factor);
        self.touch();
    }

    /// Pairs with a non-zero static force at the current configuration, by slot, from the
    /// committed bridges (evaluate and commit first so that bridges are up to date).
    pub fn contacts(&mut self) -> Result<Vec<crate::engine::force::Contact>, SimError> {
        self.ensure_neighbors()?;
        let inp = Inputs {
            pos: &self.state.pos,
            vel: &self.state.vel,
            species: &self.state.species,
            bx: self.state.bx,
            nlist: &self.nlist,
            kernel: self.kernel,
        };
        Ok(match &self.law {
            Law::Dry(l) => crate::engine::force::contact_list(l, &inp),
            Law::Wet(l) => crate::engine::force::contact_list(l, &inp),
        })
    }

    /// Largest `|F_i|` of the last evaluation.
    pub fn max_force(&self) -> f64 {
        self.state
            .force
            .iter()
            .map(|f| f.norm_squared())
            .fold(0.0, f64::max)
            .sqrt()
    }

    /// Sum of all forces (zero by Newton's third law).
    pub fn net_force(&self) -> Vec3 {
        self.state.force.iter().sum()
    }
}

#[allow(clippy::too_many_arguments)]
fn eval_law<L: ContactLaw>(
    law: &L,
    damp: bool,
    shear: bool,
    measure: bool,
    inp: &Inputs,
    force: &mut [Vec3],
    flags: &mut [bool],
    pf: &mut Vec<Vec3>,
) -> (Measure, Motion) {
    match (damp, shear, measure) {
        (false, false, false) => pair_forces::<L, false, false, false>(law, inp, force, flags, pf),
        (false, false, true) => pair_forces::<L, false, false, true>(law, inp, force, flags, pf),
        (false, true, false) => pair_forces::<L, false, true, false>(law, inp, force, flags, pf),
        (false, true, true) => pair_forces::<L, false, true, true>(law, inp, force, flags, pf),
        (true, false, false) => pair_forces::<L, true, false, false>(law, inp, force, flags, pf),
        (true, false, true) => pair_forces::<L, true, false, true>(law, inp, force, flags, pf),
        (true, true, false) => pair_forces::<L, true, true, false>(law, inp, force, flags, pf),
        (true, true, true) => pair_forces::<L, true, true, true>(law, inp, force, flags, pf),
    }
}
