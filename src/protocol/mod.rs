//! The paper's protocol (SPEC §3): prepare, compress with relaxation, oscillatory shear
//! (or its quasi-static limit), and the whole run of a scene.

pub mod compress;
pub mod lammps_engine;
pub mod oscillate;
pub mod prepare;
pub mod quasistatic;
pub mod run;

use crate::engine::fire::{minimize, FireParams};
use crate::engine::scheme::{Drive, Integrator};
use crate::engine::system::{SimError, System};

/// How a relaxation ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RelaxReport {
    /// MD steps or FIRE iterations.
    pub steps: u64,
    /// Relaxed by FIRE (else damped MD).
    pub fire: bool,
    /// Kinetic temperature at the end (0 after FIRE).
    pub temperature: f64,
}

/// Relax with the equations of motion at `gammadot = 0` until `T < t_th` (SPEC §3.2),
/// testing every `check_every` steps (so at least that many steps are taken: right after
/// an affine step the particles are at rest but not in balance).
pub fn relax_md(
    sys: &mut System,
    integ: Integrator,
    dt: f64,
    t_th: f64,
    check_every: u64,
    max_steps: u64,
) -> Result<RelaxReport, SimError> {
    sys.state.bx.gammadot = 0.0;
    let check_every = check_every.max(1);
    let mut steps = 0;
    loop {
        sys.run(integ, dt, &Drive::Fixed, check_every)?;
        steps += check_every;
        let t = sys.state.kinetic_temperature();
        if t < t_th {
            return Ok(RelaxReport {
                steps,
                fire: false,
                temperature: t,
            });
        }
        if steps >= max_steps {
            return Err(SimError::Failed(format!(
                "relaxation did not reach T < t_th = {t_th:e} within {max_steps} steps at \
                 phi = {:.5} (T = {t:.3e}); raise protocol.max_relax_steps or use \
                 protocol.relaxation = \"fire\"",
                sys.state.phi()
            )));
        }
    }
}

/// Relax with FIRE to `max |F| < f_tol`; bridges form only in configurations it keeps.
pub fn relax_fire(
    sys: &mut System,
    dt: f64,
    f_tol: f64,
    max_iter: u64,
) -> Result<RelaxReport, SimError> {
    let mut fp = FireParams::new(dt, f_tol);
    fp.max_iter = max_iter;
    let rep = minimize(sys, &fp)?;
    if !rep.converged {
        return Err(SimError::Failed(format!(
            "FIRE did not reach max|F| < f_tol = {f_tol:e} within {max_iter} iterations at \
             phi = {:.5} (max|F| = {:.3e}); raise protocol.max_relax_steps or f_tol",
            sys.state.phi(),
            rep.max_force
        )));
    }
    Ok(RelaxReport {
        steps: rep.iterations,
        fire: true,
        temperature: 0.0,
    })
}
