//! Initial states (SPEC §3.1): random placement, then removal of overlaps by minimising
//! the purely repulsive energy with no bridges.

use crate::engine::fire::{minimize, FireParams, FireReport};
use crate::engine::params::{check_min, ContactParams, ParamError};
use crate::engine::rng::Rng;
use crate::engine::space::{LeBox, Vec3};
use crate::engine::state::{BridgeSet, Species, State};
use crate::engine::system::{SimError, System};

/// Box side for `n` spheres of diameter `d` at packing fraction `phi`.
pub fn box_side(n: usize, d: f64, phi: f64) -> f64 {
    (n as f64 * std::f64::consts::PI * d * d * d / (6.0 * phi)).cbrt()
}

/// `n` unit spheres placed uniformly at random at packing fraction `phi` (overlaps allowed).
pub fn random_state(n: usize, phi: f64, seed: u64) -> Result<State, ParamError> {
    random_mixture(n, phi, seed, &[1.0], &[1.0])
}

/// `n` spheres of the given species (diameters, number fractions) placed uniformly at
/// random at packing fraction `phi`; species are assigned in blocks by the fractions.
pub fn random_mixture(
    n: usize,
    phi: f64,
    seed: u64,
    diameters: &[f64],
    fractions: &[f64],
) -> Result<State, ParamError> {
    if !(phi.is_finite() && phi > 0.0 && phi < 1.0) {
        return Err(ParamError::new("phi", phi, "0 < phi < 1"));
    }
    if n < 2 {
        return Err(ParamError::new("n", n, "n >= 2"));
    }
    if diameters.len() != fractions.len() || diameters.is_empty() {
        return Err(ParamError::new(
            "fractions",
            fractions.len(),
            "one fraction per diameter",
        ));
    }
    let mut species = Vec::with_capacity(n);
    let mut acc = 0.0;
    for (k, f) in fractions.iter().enumerate() {
        acc += f;
        let upto = if k + 1 == fractions.len() {
            n
        } else {
            (acc * n as f64).round() as usize
        };
        while species.len() < upto.min(n) {
            species.push(k as u8);
        }
    }
    let table: Vec<Species> = diameters.iter().map(|&d| Species::sphere(d)).collect();
    let vol: f64 = species
        .iter()
        .map(|&s| std::f64::consts::PI * diameters[s as usize].powi(3) / 6.0)
        .sum();
    let l = (vol / phi).cbrt();
    let mut rng = Rng::new(seed);
    let pos = (0..n)
        .map(|_| Vec3::new(rng.uniform() * l, rng.uniform() * l, rng.uniform() * l))
        .collect();
    State::with_species(pos, species, table, LeBox::cubic(l))
}

/// The largest overlap `D` (units of d) that counts as removed. FIRE stops at
/// `max|F| < 1e-14`, where the pairs still touching overlap by `D = |F| / k_n`, a few ulps
/// of a coordinate (5.7e-14 at most at N = 1e4, phi = 0.55; none at phi = 0.45): above
/// phi ~ 0.5 at N >= 1e4 thousands of pairs end so, and counting them as overlaps refused
/// every preparation there.
pub const OVERLAP_TOL: f64 = 1e-12;

/// The FIRE of the overlap removal (SPEC §3.1), the same on both engines
/// (`lammps/inputs/prepare.lmp` takes these values from `wetjam run --engine lammps`):
/// the initial step, the tolerance on `max_i |F_i|` and the iteration budget.
pub const PREPARE_FIRE_DT: f64 = 0.05;
pub const PREPARE_F_TOL: f64 = 1e-14;
pub const PREPARE_MAX_ITER: u64 = 200_000;

/// Remove all overlaps (SPEC §3.1): FIRE on the dry repulsive law, then clear bridges and
/// velocities. Fails if a pair overlaps by more than [`OVERLAP_TOL`] (the packing fraction
/// is too high to unjam).
pub fn remove_overlaps(sys: &mut System, dt: f64) -> Result<FireReport, SimError> {
    let wet_params = sys.params;
    sys.set_params(dry(wet_params))?;
    let mut fp = FireParams::new(dt, PREPARE_F_TOL);
    fp.max_iter = PREPARE_MAX_ITER;
    let rep = minimize(sys, &fp)?;
    check_removed(sys, rep.iterations, "FIRE")?;
    sys.set_params(wet_params)?;
    sys.set_bridges(BridgeSet::default());
    sys.touch();
    Ok(rep)
}

/// The law of `p` without bridges: the purely repulsive one of the overlap removal.
pub fn dry(p: ContactParams) -> ContactParams {
    ContactParams { gamma_s: 0.0, ..p }
}

/// The overlap removal's verdict, the same for both engines: no pair of `sys` (evaluated
/// with its current law) overlaps by more than [`OVERLAP_TOL`]. `iterations` of `by` (the
/// minimiser that ran) are named in the error.
pub fn check_removed(sys: &mut System, iterations: u64, by: &str) -> Result<(), SimError> {
    let m = sys.evaluate_committed(crate::engine::system::EvalOpts::STATIC_MEASURE)?;
    if m.n_con > 0 && m.max_overlap > OVERLAP_TOL {
        return Err(SimError::Failed(format!(
            "overlap removal left {} overlapping pairs, the largest by {:.3e} (more than \
             {OVERLAP_TOL:e}), after {iterations} {by} iterations (phi = {:.4}); lower phi_ini",
            m.n_con,
            m.max_overlap,
            sys.state.phi()
        )));
    }
    Ok(())
}

/// A jammed dry state: random placement at `phi` minimised with FIRE to `max|F| < f_tol`
/// (or `max_iter` iterations). Used by the benchmark and tests.
pub fn jammed_state(
    n: usize,
    phi: f64,
    seed: u64,
    f_tol: f64,
    max_iter: u64,
) -> Result<System, SimError> {
    check_min("f_tol", f_tol, 0.0, false, "f_tol > 0")?;
    let st = random_state(n, phi, seed)?;
    let mut sys = System::new(
        st,
        ContactParams::default(),
        crate::engine::system::DEFAULT_SKIN,
    )?;
    let mut fp = FireParams::new(0.05, f_tol);
    fp.max_iter = max_iter;
    minimize(&mut sys, &fp)?;
    Ok(sys)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// At phi = 0.55 FIRE ends with ~1300 pairs touching by a few ulps (N = 1000): they are
    /// removed overlaps, the state is force-free, and its pressure is round-off.
    #[test]
    fn overlap_removal_accepts_pairs_touching_at_round_off() {
        let st = random_state(1000, 0.55, 1).unwrap();
        let params = ContactParams {
            gamma_s: 3e-3,
            ..ContactParams::default()
        };
        let mut sys = System::new(st, params, crate::engine::system::DEFAULT_SKIN).unwrap();
        let rep = remove_overlaps(&mut sys, 0.05).unwrap();
        assert!(rep.converged, "{rep:?}");
        assert_eq!(sys.params, params, "the wet law is restored");
        sys.set_params(ContactParams {
            gamma_s: 0.0,
            ..params
        })
        .unwrap();
        let m = sys
            .evaluate_committed(crate::engine::system::EvalOpts::STATIC_MEASURE)
            .unwrap();
        assert!(m.n_con > 0, "the case must leave touching pairs");
        assert!(m.max_overlap <= OVERLAP_TOL, "{}", m.max_overlap);
        let p = m.pressure(sys.state.bx.volume());
        assert!(p.abs() < 1e-12, "P = {p:e}");
    }

    /// 500 unit spheres placed at random at phi = 0.70, too dense to unjam (dry law).
    fn jammed_placement() -> System {
        let st = random_state(500, 0.70, 1).unwrap();
        System::new(
            st,
            ContactParams::default(),
            crate::engine::system::DEFAULT_SKIN,
        )
        .unwrap()
    }

    /// The verdict on a state another minimiser prepared (the LAMMPS engine's): a placement
    /// at phi = 0.70, not minimised at all, is refused, naming the minimiser and phi_ini.
    #[test]
    fn the_overlap_verdict_refuses_an_unjammed_state_from_any_minimiser() {
        let mut sys = jammed_placement();
        let e = check_removed(&mut sys, 7, "LAMMPS FIRE")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("after 7 LAMMPS FIRE iterations") && e.contains("phi_ini"),
            "{e}"
        );
    }

    /// Where the packing cannot unjam, the error names the overlap and phi_ini.
    #[test]
    fn overlap_removal_refuses_a_jammed_placement() {
        let mut sys = jammed_placement();
        let e = remove_overlaps(&mut sys, 0.05).unwrap_err().to_string();
        assert!(
            e.contains("overlap removal left") && e.contains("phi_ini"),
            "{e}"
        );
    }
}
