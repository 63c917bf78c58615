//! Time integration of the SLLOD equations (SPEC §1, paper Eqs. 1–2):
//!
//! `dr/dt = u + gammadot(t) y e_x`,  `du/dt = F/m - gammadot(t) u_y e_x`  (u = p/m peculiar).
//!
//! Two schemes:
//! * [`Integrator::Adams`] — the paper's: second-order Adams–Bashforth for the momenta and
//!   second-order Adams–Moulton (the trapezoidal rule) for the positions. Forces are evaluated
//!   at `(r_n, u_n)`, both known, so the damping force is exact in time and the scheme is
//!   second order with or without damping. The first step (or the first after a change of
//!   state such as an affine compression) uses forward Euler for the momenta (`a_{-1} = a_0`),
//!   a local error `O(dt^2)` once, which keeps global order 2.
//! * [`Integrator::VelocityVerlet`] — kick–drift–kick as LAMMPS `fix nve`: the force at the
//!   end of a step is evaluated with the half-step velocities, so the damping force lags by
//!   half a step. Second order for conservative forces (`xi_n = 0`), first order in the
//!   damping term. Used to compare step for step with LAMMPS. Under shear it is the same map
//!   as LAMMPS integrating the lab velocity `v = u + gammadot y e_x` (SPEC §1 written for `v`:
//!   `dv/dt = F/m + (d gammadot/dt) y e_x`), kick, drift `r += dt v`, kick, with the box at
//!   `gamma(t_{n+1})` and rate `gammadot(t_{n+1})` for the force evaluation of the step
//!   (`fix wet/shear`, lammps/src/fix_wet_shear.cpp), written in peculiar velocities: the
//!   kicks carry no SLLOD term, and `u` changes by `gammadot_n y_n - gammadot_{n+1} y_{n+1}` in
//!   `x` at the drift, which is `-gammadot dt u_y` at a steady rate.
//!
//! The SLLOD terms are compiled in only when the strain rate is non-zero in the step.

use rayon::prelude::*;

use crate::engine::force::{gather_pass, Measure};
use crate::engine::neighbor::CHUNK;
use crate::engine::scheme::{Drive, Integrator};
use crate::engine::space::Vec3;
use crate::engine::system::{EvalOpts, SimError, System};

/// Largest displacement per step (in `d`) before a run is declared unstable.
pub const MAX_STEP_DISPLACEMENT: f64 = 0.25;

/// Particles per parallel work item of the update loops.
const UPDATE_CHUNK: usize = 1024;

impl System {
    fn apply_drive(&mut self, drive: &Drive) {
        if let Some((g, gd)) = drive.at(self.state.time) {
            self.state.bx.gamma = g;
            self.state.bx.gammadot = gd;
        }
    }

    /// One step of length `dt`. Returns the measurement of the force evaluation made in the
    /// step when `measure` is set: at the start of the step (Adams) or at its end (Verlet).
    pub fn step(
        &mut self,
        integ: Integrator,
        dt: f64,
        drive: &Drive,
        measure: bool,
    ) -> Result<Option<Measure>, SimError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(crate::engine::params::ParamError::new("dt", dt, "dt > 0").into());
        }
        let m = match integ {
            Integrator::Adams => self.step_adams(dt, drive, measure)?,
            Integrator::VelocityVerlet => self.step_verlet(dt, drive, measure)?,
        };
        self.step += 1;
        if self.guard.due(self.step) {
            self.guard_check(integ, dt)?;
        }
        Ok(m)
    }

    /// A particle moving more than `MAX_STEP_DISPLACEMENT` (in `d`) in one step, or a
    /// non-finite velocity, means the integration has lost stability.
    fn check_speed(&self, max_u2: f64, dt: f64) -> Result<(), SimError> {
        if max_u2.is_finite() && max_u2.sqrt() * dt <= MAX_STEP_DISPLACEMENT {
            return Ok(());
        }
        let st = &self.state;
        let i = (0..st.len())
            .find(|&i| {
                let u = st.vel[i].norm();
                !u.is_finite() || u * dt > MAX_STEP_DISPLACEMENT
            })
            .unwrap_or(0);
        Err(SimError::Unstable {
            step: self.step,
            id: st.id[i],
            time: st.time,
            speed: st.vel[i].norm(),
            dt,
        })
    }

    /// Run `steps` steps.
    pub fn run(
        &mut self,
        integ: Integrator,
        dt: f64,
        drive: &Drive,
        steps: u64,
    ) -> Result<(), SimError> {
        if integ == Integrator::VelocityVerlet && steps > 1 {
            if !(dt.is_finite() && dt > 0.0) {
                return Err(crate::engine::params::ParamError::new("dt", dt, "dt > 0").into());
            }
            return self.run_verlet(dt, drive, steps);
        }
        for _ in 0..steps {
            self.step(integ, dt, drive, false)?;
        }
        Ok(())
    }

    /// `steps` velocity-Verlet steps. Each step's forces, second kick and the next step's
    /// first kick and drift are one sweep over the chunks ([`System::sweep`], as the Adams
    /// step): pass 2 and the updates find their data in cache. At N = 1e5 the separate
    /// passes of [`Self::step`] (pass 1 of all pairs, then the gather with the kick, then
    /// the kick and drift) cost 1.5 times an Adams step (validation/PERFORMANCE.md). The
    /// arithmetic per particle is [`Self::step`]'s, and the sweep's forces are the two
    /// passes', so the result is bitwise the same. The state between two steps is a full
    /// step's wherever something looks at it: a step is not fused with the next when the
    /// guards check after it, when one of the two is sheared and the other not, and the
    /// last step is not fused.
    fn run_verlet(&mut self, dt: f64, drive: &Drive, steps: u64) -> Result<(), SimError> {
        let mut drifted = false;
        for s in 0..steps {
            if !drifted {
                self.verlet_first_half(dt, drive)?;
            }
            // the step from t to t + dt, its drift made
            let t = self.state.time;
            let gd0 = self.state.bx.gammadot;
            let gd1 = drive.gammadot(t + dt, gd0);
            let shear = gd0 != 0.0 || gd1 != 0.0;
            self.state.time = t + dt;
            self.apply_drive(drive);
            let opts = EvalOpts {
                damping: true,
                measure: false,
            };
            // the next step's rates, from t + dt
            let t1 = self.state.time;
            let ngd0 = self.state.bx.gammadot;
            let ngd1 = drive.gammadot(t1 + dt, ngd0);
            let next_shear = ngd0 != 0.0 || ngd1 != 0.0;
            let fuse = s + 1 < steps && !self.guard.due(self.step + 1) && next_shear == shear;
            let gdd1 = drive.gammaddot(t + dt);
            let u2 = if fuse {
                // forces, second kick, next kick and drift in one sweep over the chunks (as
                // the Adams step): pass 2 and the updates find their data in cache;
                // `state.force` is not kept, the next step needs only the drift made here
                let k = FusedKick {
                    inv_m: inv_masses(self),
                    dt,
                    gdd1,
                    gd0: ngd0,
                    gd1: ngd1,
                    gdd0: gdd1,
                };
                let u2 = self.sweep(true, |pos, vel, f, _, species| {
                    if shear {
                        k.update::<true>(pos, vel, f, species)
                    } else {
                        k.update::<false>(pos, vel, f, species)
                    }
                })?;
                self.commit_bridges();
                self.forces_current = false;
                u2
            } else {
                self.pair_forces(opts)?;
                self.commit_bridges();
                self.forces_current = true;
                if shear {
                    verlet_kick::<true>(self, dt, gdd1)
                } else {
                    verlet_kick::<false>(self, dt, 0.0)
                }
            };
            drifted = fuse;
            self.check_speed(u2, dt)?;
            self.step += 1;
            if self.guard.due(self.step) {
                self.guard_check(Integrator::VelocityVerlet, dt)?;
            }
        }
        Ok(())
    }

    fn step_adams(
        &mut self,
        dt: f64,
        drive: &Drive,
        measure: bool,
    ) -> Result<Option<Measure>, SimError> {
        self.apply_drive(drive);
        let opts = EvalOpts {
            damping: true,
            measure,
        };
        let t = self.state.time;
        let gd0 = self.state.bx.gammadot;
        let gd1 = drive.gammadot(t + dt, gd0);
        let shear = gd0 != 0.0 || gd1 != 0.0;
        let (gd0, gd1) = if shear { (gd0, gd1) } else { (0.0, 0.0) };
        let k = AdamsStep {
            inv_m: inv_masses(self),
            dt,
            gd0,
            gd1,
            first: !self.state.history_valid,
        };
        let (m, u2) = if !measure {
            // forces and update in one sweep over the chunks, so that pass 2 and the update
            // find their data in cache (bitwise the same result as the two passes below)
            let u2 = self.sweep(opts.damping, |pos, vel, f, hist, species| {
                if shear {
                    k.update::<true>(pos, vel, f, hist, species)
                } else {
                    k.update::<false>(pos, vel, f, hist, species)
                }
            })?;
            self.commit_bridges();
            (Measure::default(), u2)
        } else {
            // pass 1 of the forces (with the measurements) here; their gather (pass 2) is
            // fused with the update
            let m = self.pair_forces(opts)?;
            self.commit_bridges();
            let u2 = if shear {
                adams_update::<true>(self, &k)
            } else {
                adams_update::<false>(self, &k)
            };
            (m, u2)
        };
        self.check_speed(u2, dt)?;
        self.state.history_valid = true;
        self.forces_current = false;
        self.state.time = t + dt;
        self.apply_drive(drive);
        Ok(measure.then_some(m))
    }

    /// The first half of a Verlet step from `t`: the forces at the start if they are not
    /// current (`F(r_0, u_0)`), then the first kick and the drift. Returns `(t, shear)`.
    fn verlet_first_half(&mut self, dt: f64, drive: &Drive) -> Result<(f64, bool), SimError> {
        if !self.forces_current {
            // forces at the start: F(r_0, u_0)
            self.apply_drive(drive);
            self.evaluate_committed(EvalOpts::MD)?;
            self.forces_current = true;
        }
        let t = self.state.time;
        let gd0 = self.state.bx.gammadot;
        let gd1 = drive.gammadot(t + dt, gd0);
        let shear = gd0 != 0.0 || gd1 != 0.0;
        if shear {
            verlet_kick_drift::<true>(self, dt, gd0, gd1, drive.gammaddot(t));
        } else {
            verlet_kick_drift::<false>(self, dt, 0.0, 0.0, 0.0);
        }
        Ok((t, shear))
    }

    fn step_verlet(
        &mut self,
        dt: f64,
        drive: &Drive,
        measure: bool,
    ) -> Result<Option<Measure>, SimError> {
        let (t, shear) = self.verlet_first_half(dt, drive)?;
        self.state.time = t + dt;
        self.apply_drive(drive);
        let opts = EvalOpts {
            damping: true,
            measure,
        };
        // pass 1 here, the gather fused with the second kick
        let m = self.pair_forces(opts)?;
        self.commit_bridges();
        self.forces_current = true;
        let u2 = if shear {
            verlet_kick::<true>(self, dt, drive.gammaddot(t + dt))
        } else {
            verlet_kick::<false>(self, dt, 0.0)
        };
        self.check_speed(u2, dt)?;
        Ok(measure.then_some(m))
    }
}

/// Inverse masses per species.
fn inv_masses(sys: &System) -> [f64; crate::engine::law::MAX_SPECIES] {
    let mut m = [1.0; crate::engine::law::MAX_SPECIES];
    for (k, s) in sys.state.species_table.iter().enumerate() {
        m[k] = 1.0 / s.mass;
    }
    m
}

/// `u_{n+1} = u_n + dt (3/2 a_n - 1/2 a_{n-1})` (AB2),
/// `r_{n+1} = r_n + dt/2 (dr/dt|_n + dr/dt|_{n+1})` (AM2, explicit since `u_{n+1}` is known;
/// `y` is advanced before `x` because the streaming term `gammadot y` needs `y_{n+1}`).
/// Fused with pass 2 of the force loop: each chunk first completes its particles' forces
/// (the pair forces of pass 1 no longer depend on positions, so moving a particle before
/// another chunk's gather is safe), then updates them while they are in cache.
/// Returns the largest `|u_{n+1}|^2`.
fn adams_update<const SHEAR: bool>(sys: &mut System, k: &AdamsStep) -> f64 {
    let pass = sys.kernel.pass(sys.n());
    let (nl, pair_f) = (&sys.nlist, sys.pair_f.as_slice());
    let st = &mut sys.state;
    st.pos
        .par_chunks_mut(CHUNK)
        .zip(st.vel.par_chunks_mut(CHUNK))
        .zip(st.history.par_chunks_mut(CHUNK))
        .zip(st.force.par_chunks_mut(CHUNK))
        .zip(st.species.par_chunks(CHUNK))
        .enumerate()
        .map(|(c, ((((pos, vel), hist), force), species))| {
            gather_pass(nl, pair_f, c * CHUNK, force, pass);
            k.update::<SHEAR>(pos, vel, force, hist, species)
        })
        .reduce(|| 0.0, f64::max)
}

/// The Adams update of one step (SPEC §1, paper Eqs. 1–2) on a run of particles.
struct AdamsStep {
    inv_m: [f64; crate::engine::law::MAX_SPECIES],
    dt: f64,
    gd0: f64,
    gd1: f64,
    first: bool,
}

impl AdamsStep {
    /// `u_{n+1} = u_n + dt (3/2 a_n - 1/2 a_{n-1})`, `r_{n+1} = r_n + dt/2 (u_n + u_{n+1})`
    /// plus the SLLOD streaming terms; `hist` takes `a_n`. Returns the largest `|u_{n+1}|^2`.
    #[inline(always)]
    fn update<const SHEAR: bool>(
        &self,
        pos: &mut [Vec3],
        vel: &mut [Vec3],
        force: &[Vec3],
        hist: &mut [Vec3],
        species: &[u8],
    ) -> f64 {
        let (dt, gd0, gd1) = (self.dt, self.gd0, self.gd1);
        let mut umax: f64 = 0.0;
        for k in 0..pos.len() {
            let mut a = force[k] * self.inv_m[species[k] as usize];
            let u0 = vel[k];
            if SHEAR {
                a.x -= gd0 * u0.y;
            }
            let a_old = if self.first { a } else { hist[k] };
            let u1 = u0 + (1.5 * a - 0.5 * a_old) * dt;
            let r = &mut pos[k];
            let y0 = r.y;
            r.y += 0.5 * dt * (u0.y + u1.y);
            r.z += 0.5 * dt * (u0.z + u1.z);
            r.x += if SHEAR {
                0.5 * dt * (u0.x + gd0 * y0 + u1.x + gd1 * r.y)
            } else {
                0.5 * dt * (u0.x + u1.x)
            };
            vel[k] = u1;
            hist[k] = a;
            umax = umax.max(u1.norm_squared());
        }
        umax
    }
}

/// One particle's kick `u += dt/2 (F/m + gammaddot y e_x)` (`gdd` the rate's derivative at
/// the kick's time): the arithmetic of every Verlet kick, shared so that the fused and the
/// separate passes stay bitwise the same.
#[inline(always)]
fn kick_one<const SHEAR: bool>(u: &mut Vec3, r: &Vec3, f: Vec3, m_inv: f64, dt: f64, gdd: f64) {
    let mut a = f * m_inv;
    if SHEAR {
        a.x += gdd * r.y;
    }
    *u += 0.5 * dt * a;
}

/// One particle's drift `r += dt v`, then `u = v - gammadot_{n+1} y_{n+1} e_x` (after its
/// first kick; `gd0`, `gd1` the rates at the step's two ends).
#[inline(always)]
fn drift_one<const SHEAR: bool>(u: &mut Vec3, r: &mut Vec3, dt: f64, gd0: f64, gd1: f64) {
    let y0 = r.y;
    r.y += dt * u.y;
    r.z += dt * u.z;
    if SHEAR {
        r.x += dt * (u.x + gd0 * y0);
        u.x += gd0 * y0 - gd1 * r.y;
    } else {
        r.x += dt * u.x;
    }
}

/// Kick then drift of the lab velocity `v = u + gammadot y e_x`, in peculiar velocities:
/// `v += dt/2 (F/m + gammaddot_n y_n e_x)`, `r += dt v`, then `u = v - gammadot_{n+1} y_{n+1} e_x`
/// for the force evaluation at `t_{n+1}` (module doc; SPEC §1).
fn verlet_kick_drift<const SHEAR: bool>(sys: &mut System, dt: f64, gd0: f64, gd1: f64, gdd0: f64) {
    let inv_m = inv_masses(sys);
    let st = &mut sys.state;
    st.pos
        .par_chunks_mut(UPDATE_CHUNK)
        .zip(st.vel.par_chunks_mut(UPDATE_CHUNK))
        .zip(st.force.par_chunks(UPDATE_CHUNK))
        .zip(st.species.par_chunks(UPDATE_CHUNK))
        .for_each(|(((pos, vel), force), species)| {
            for k in 0..pos.len() {
                let (u, r) = (&mut vel[k], &mut pos[k]);
                kick_one::<SHEAR>(u, r, force[k], inv_m[species[k] as usize], dt, gdd0);
                drift_one::<SHEAR>(u, r, dt, gd0, gd1);
            }
        });
}

/// [`verlet_kick`]'s second kick, then at once the next step's [`verlet_kick_drift`], on one
/// chunk whose forces the sweep has completed: the next step's rates are `gd0` (at
/// `t_{n+1}`), `gd1` (at `t_{n+2}`) and `gdd0` (at `t_{n+1}`). The arithmetic per particle is
/// those two functions'. Returns the largest `|u_{n+1}|^2` (before the next kick).
struct FusedKick {
    inv_m: [f64; crate::engine::law::MAX_SPECIES],
    dt: f64,
    gdd1: f64,
    gd0: f64,
    gd1: f64,
    gdd0: f64,
}

impl FusedKick {
    fn update<const SHEAR: bool>(
        &self,
        pos: &mut [Vec3],
        vel: &mut [Vec3],
        force: &[Vec3],
        species: &[u8],
    ) -> f64 {
        let (dt, gdd1, gd0, gd1, gdd0) = (self.dt, self.gdd1, self.gd0, self.gd1, self.gdd0);
        let mut umax: f64 = 0.0;
        for k in 0..pos.len() {
            let m_inv = self.inv_m[species[k] as usize];
            let (u, r) = (&mut vel[k], &mut pos[k]);
            // the second kick of this step, then the first kick and drift of the next
            kick_one::<SHEAR>(u, r, force[k], m_inv, dt, gdd1);
            umax = umax.max(u.norm_squared());
            kick_one::<SHEAR>(u, r, force[k], m_inv, dt, gdd0);
            drift_one::<SHEAR>(u, r, dt, gd0, gd1);
        }
        umax
    }
}

/// Second kick `v += dt/2 (F(r_{n+1}, v_{n+1/2})/m + gammaddot_{n+1} y_{n+1} e_x)` (the same
/// for `u`, the rate being that of `t_{n+1}` on both sides), fused with pass 2 of the force
/// loop (the gather completes each chunk's forces first). Returns the largest `|u|^2`.
fn verlet_kick<const SHEAR: bool>(sys: &mut System, dt: f64, gdd1: f64) -> f64 {
    let inv_m = inv_masses(sys);
    let pass = sys.kernel.pass(sys.n());
    let (nl, pair_f) = (&sys.nlist, sys.pair_f.as_slice());
    let st = &mut sys.state;
    st.vel
        .par_chunks_mut(CHUNK)
        .zip(st.force.par_chunks_mut(CHUNK))
        .zip(st.species.par_chunks(CHUNK))
        .zip(st.pos.par_chunks(CHUNK))
        .enumerate()
        .map(|(c, (((vel, force), species), pos))| {
            gather_pass(nl, pair_f, c * CHUNK, force, pass);
            let mut umax: f64 = 0.0;
            for k in 0..vel.len() {
                let u = &mut vel[k];
                kick_one::<SHEAR>(u, &pos[k], force[k], inv_m[species[k] as usize], dt, gdd1);
                umax = umax.max(u.norm_squared());
            }
            umax
        })
        .reduce(|| 0.0, f64::max)
}
