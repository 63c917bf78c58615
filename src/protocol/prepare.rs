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

/// Remove all overlaps (SPEC §3.1): FIRE on the dry repulsive law, then clear bridges and
/// velocities. Fails if overlaps remain (the packing fraction is too high to unjam).
pub fn remove_overlaps(sys: &mut System, dt: f64) -> Result<FireReport, SimError> {
    let wet_params = sys.params;
    let dry = ContactParams {
        gamma_s: 0.0,
        ..wet_params
    };
    sys.set_params(dry)?;
    let mut fp = FireParams::new(dt, 1e-14);
    fp.max_iter = 200_000;
    let rep = minimize(sys, &fp)?;
    let m = sys.evaluate_committed(crate::engine::system::EvalOpts::STATIC_MEASURE)?;
    if m.n_con > 0 {
        return Err(SimError::Failed(format!(
            "overlap removal left {} overlapping pairs after {} FIRE iterations (phi = {:.4}); \
             lower phi_ini",
            m.n_con,
            rep.iterations,
            sys.state.phi()
        )));
    }
    sys.set_params(wet_params)?;
    sys.set_bridges(BridgeSet::default());
    sys.touch();
    Ok(rep)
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
