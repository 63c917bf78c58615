//! Stepwise compression (SPEC §3.2): raise `phi` by `dphi` with an affine rescaling of
//! positions and box, relax, repeat. One pass visits every requested `phi` (each reached
//! exactly: the last step before a target is shortened to land on it).

use crate::engine::force::Measure;
use crate::engine::scheme::Integrator;
use crate::engine::system::{EvalOpts, SimError, System};
use crate::scene::Relaxation;

use super::{relax_fire, relax_md, RelaxReport};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompressSpec {
    pub dphi: f64,
    pub relaxation: Relaxation,
    pub integrator: Integrator,
    pub dt: f64,
    /// FIRE base step (`dt_max = 10 fire_dt`).
    pub fire_dt: f64,
    pub t_th: f64,
    /// MD steps between two tests of `T < t_th`.
    pub t_check_every: u64,
    /// With MD relaxation: FIRE instead below this `phi`.
    pub fire_below: Option<f64>,
    /// With MD relaxation: finish with FIRE a relaxation still at `T >= t_th` after this
    /// many MD steps.
    pub fire_after: Option<u64>,
    pub f_tol: f64,
    pub max_relax_steps: u64,
}

/// One relaxed point of the compression branch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BranchPoint {
    pub phi: f64,
    pub pressure: f64,
    pub z: f64,
    pub n_con: u64,
    pub bridges: u64,
    pub relax: RelaxReport,
}

/// Relative tolerance for "at the target packing fraction".
const PHI_TOL: f64 = 1e-9;

/// Relax once at the current packing fraction: damped MD to `T < t_th` (the paper's), or
/// FIRE to `max|F| < f_tol` (`relaxation = "fire"`, or below `fire_below`).
pub fn relax(sys: &mut System, spec: &CompressSpec) -> Result<RelaxReport, SimError> {
    let fire_here = spec
        .fire_below
        .is_some_and(|p| sys.state.phi() < p * (1.0 - PHI_TOL));
    match spec.relaxation {
        Relaxation::Md if !fire_here => {
            let Some(budget) = spec.fire_after else {
                return relax_md(
                    sys,
                    spec.integrator,
                    spec.dt,
                    spec.t_th,
                    spec.t_check_every,
                    spec.max_relax_steps,
                );
            };
            match relax_md(
                sys,
                spec.integrator,
                spec.dt,
                spec.t_th,
                spec.t_check_every,
                budget,
            ) {
                Ok(r) => Ok(r),
                Err(SimError::Failed(_)) => {
                    let f = relax_fire(sys, spec.fire_dt, spec.f_tol, spec.max_relax_steps)?;
                    Ok(RelaxReport {
                        steps: budget + f.steps,
                        fire: true,
                        temperature: 0.0,
                    })
                }
                Err(e) => Err(e),
            }
        }
        _ => relax_fire(sys, spec.fire_dt, spec.f_tol, spec.max_relax_steps),
    }
}

fn branch_point(sys: &mut System, relax: RelaxReport) -> Result<BranchPoint, SimError> {
    let m: Measure = sys.evaluate_committed(EvalOpts::MD_MEASURE)?;
    Ok(BranchPoint {
        phi: sys.state.phi(),
        pressure: m.pressure(sys.state.bx.volume()),
        z: m.z(sys.n()),
        n_con: m.n_con,
        bridges: m.n_bridges,
        relax,
    })
}

/// Compress through `targets` (ascending). `on_point` sees every relaxed point;
/// `on_target` is called with the system at each target reached (to save it).
pub fn compress(
    sys: &mut System,
    spec: &CompressSpec,
    targets: &[f64],
    mut on_point: impl FnMut(&BranchPoint),
    mut on_target: impl FnMut(&mut System, f64) -> Result<(), Box<dyn std::error::Error>>,
) -> Result<(), Box<dyn std::error::Error>> {
    for &target in targets {
        if sys.state.phi() > target * (1.0 + PHI_TOL) {
            continue; // already beyond (a resumed run)
        }
        loop {
            let phi = sys.state.phi();
            if phi >= target * (1.0 - PHI_TOL) {
                break;
            }
            let next = (phi + spec.dphi).min(target);
            sys.rescale((phi / next).cbrt());
            let rep = relax(sys, spec)?;
            let p = branch_point(sys, rep)?;
            on_point(&p);
        }
        on_target(sys, target)?;
    }
    Ok(())
}
