//! Extremes of the parameter space at small N that must hold: the stiffest bridge tail,
//! violent collisions, contact angles at both ends of their range, a very compressed state.

mod common;

use std::f64::consts::{FRAC_PI_2, PI};

use common::{head_on_pair, pair_distance};
use wetjam::engine::guard::check::overlap_limit;
use wetjam::engine::guard::GuardConfig;
use wetjam::engine::stability::preflight;
use wetjam::prepare::jammed_state;
use wetjam::protocol::relax_md;
use wetjam::{ContactParams, Drive, EvalOpts, Integrator, SimError, System};

/// Static pair force of the pair system from the law (id 0 and 1), and the new flag.
fn pair_force(sys: &System, bridged: bool) -> (f64, bool) {
    let delta = 1.0 - pair_distance(sys);
    sys.law.static_force(0, 0, delta, bridged)
}

fn is_bridged(sys: &System) -> bool {
    sys.bridges().contains(0, 1)
}

/// Two spheres bridged at the zero-force overlap with the stiffest tail of the suite
/// (`Gamma_s = 0.1`, `V_b = 7.5e-11`: slope 7e4 k_n), pulled apart fast enough to escape
/// the capillary well: they separate, the bridge breaks once at `s = d_c` and the force
/// stays within the law's Lipschitz bound except for the rupture jump.
#[test]
fn stiffest_tail_pair_separates_and_ruptures_once() {
    let p = ContactParams {
        gamma_s: 0.1,
        v_b: 7.5e-11,
        xi_n: 0.0,
        ..Default::default()
    };
    let d0 = p.delta_0(1.0, 1.0);
    let dc = p.rupture_distance();
    let k_tail = p.tail_stiffness(1.0, 1.0);
    // well depth f0^2 / (2 k_n) = 0.174; escape needs mu v^2 / 2 above it (mu = 1/2)
    let depth = 0.5 * p.f0(1.0, 1.0) * d0;
    let v_rel = 1.2;
    assert!(0.25 * v_rel * v_rel > depth);
    let dt = 1e-4;
    let pf = preflight(&[p], &[1.0], Integrator::VelocityVerlet, dt);
    assert!(pf.check().is_ok(), "{:?}", pf.errors);
    // unsafe dt: the tail growth rate x dt exceeds 1 and the run is refused, naming the tail
    let bad = preflight(&[p], &[1.0], Integrator::VelocityVerlet, 5e-3);
    let msg = bad.check().unwrap_err();
    assert!(msg.contains("bridge tail"), "{msg}");

    let mut sys = head_on_pair(p, 4.0, 1.0 - d0, -v_rel);
    sys.guard.config = GuardConfig::default();
    sys.evaluate_committed(EvalOpts::MD).unwrap();
    assert!(is_bridged(&sys));
    let mut bridged = true;
    let mut ruptures = Vec::new();
    let (mut f_prev, mut d_prev) = (pair_force(&sys, true).0, 1.0 - pair_distance(&sys));
    let slope = p.k_n.max(k_tail);
    for _ in 0..20_000 {
        sys.step(Integrator::VelocityVerlet, dt, &Drive::Fixed, false)
            .expect("no guard trips at a safe dt");
        let now = is_bridged(&sys);
        let delta = 1.0 - pair_distance(&sys);
        let (f, _) = pair_force(&sys, bridged);
        assert!(f.is_finite() && f.abs() <= p.f0(1.0, 1.0) + p.k_n * 0.6);
        if bridged && !now {
            ruptures.push(-delta);
            // the jump at rupture is the tail force at d_c
            let sh = dc * (1.0 / p.v_b).sqrt();
            let f_dc = p.f0(1.0, 1.0) / (1.0 + 1.05 * sh + 2.5 * sh * sh);
            assert!((f - f_prev).abs() <= f_dc * 1.01 + slope * (delta - d_prev).abs());
        } else {
            assert!(
                (f - f_prev).abs() <= 1.001 * slope * (delta - d_prev).abs() + 1e-15,
                "force jump {} over dD = {}",
                f - f_prev,
                delta - d_prev
            );
        }
        bridged = now;
        f_prev = f;
        d_prev = delta;
        if -delta > 0.1 {
            break;
        }
    }
    assert_eq!(ruptures.len(), 1, "ruptures at s = {ruptures:?}");
    let s = ruptures[0];
    // the first step beyond d_c: s in (d_c, d_c + v dt]
    assert!(
        s > dc && s <= dc + v_rel * dt,
        "rupture at s = {s}, d_c = {dc}"
    );
    assert!(!is_bridged(&sys) && pair_distance(&sys) > 1.1);
    // escape speed from energy conservation: mu v^2/2 = mu v0^2/2 - depth - U_tail(d_c)
    let slot = sys.state.slots_by_id();
    let v = (sys.state.vel[slot[1] as usize] - sys.state.vel[slot[0] as usize]).x;
    let v_expect = (v_rel * v_rel - 4.0 * depth).sqrt();
    assert!(
        (v - v_expect).abs() < 1e-3 * v_expect,
        "{v} vs {v_expect} (tail energy is ~4e-6)"
    );

    // beyond the integrator's limit on the contact (w dt > 2) the run is stopped
    let mut sys = head_on_pair(p, 4.0, 1.0 - d0, -0.01);
    let err = sys
        .run(Integrator::VelocityVerlet, 1.5, &Drive::Fixed, 200)
        .unwrap_err();
    assert!(err.is_instability(), "{err}");
}

/// Restitution of the linear damped spring for a pair of reduced mass `mu = m/2`:
/// `mu D'' = -k_n D - xi_n D'` in contact, so with `beta = xi_n / (2 mu)` and
/// `w_d = sqrt(k_n/mu - beta^2)` the contact lasts `pi / w_d` and
/// `e = exp(-beta pi / w_d)`; the largest overlap is `(v0/w_d) e^(-beta t*) sin(w_d t*)`
/// at `tan(w_d t*) = w_d / beta`.
fn restitution(k_n: f64, xi_n: f64, v0: f64) -> (f64, f64) {
    let mu = 0.5;
    let beta = xi_n / (2.0 * mu);
    let wd = (k_n / mu - beta * beta).sqrt();
    let e = (-beta * PI / wd).exp();
    let t = if beta > 0.0 {
        (wd / beta).atan() / wd
    } else {
        FRAC_PI_2 / wd
    };
    (e, v0 / wd * (-beta * t).exp() * (wd * t).sin())
}

fn collide(
    xi_n: f64,
    v0: f64,
    integ: Integrator,
    guard: GuardConfig,
) -> (Result<(), SimError>, f64, f64) {
    let p = ContactParams {
        xi_n,
        ..Default::default()
    };
    let mut sys = head_on_pair(p, 6.0, 1.05, v0);
    sys.guard.config = guard;
    let dt = 1e-4;
    let mut d_max: f64 = 0.0;
    let mut res = Ok(());
    for _ in 0..60_000 {
        if let Err(e) = sys.step(integ, dt, &Drive::Fixed, false) {
            res = Err(e);
            break;
        }
        let delta = 1.0 - pair_distance(&sys);
        d_max = d_max.max(delta);
        if delta < -0.04 && d_max > 0.0 {
            break;
        }
    }
    let slot = sys.state.slots_by_id();
    let v = (sys.state.vel[slot[1] as usize] - sys.state.vel[slot[0] as usize]).x;
    (res, d_max, v / v0)
}

/// A head-on collision at a speed that overlaps the pair by ~40% of d: finite, the
/// restitution and the largest overlap of the damped linear spring, for both integrators.
#[test]
fn violent_collision_matches_the_damped_spring() {
    let v0 = 0.4 / 0.5f64.sqrt(); // undamped largest overlap 0.4
    for integ in [Integrator::Adams, Integrator::VelocityVerlet] {
        for xi in [0.0, 0.1, 1.0] {
            // the default overlap limit (0.35 d) would stop this collision (see below)
            let guard = GuardConfig {
                max_overlap: Some(0.6),
                ..Default::default()
            };
            let (res, d_max, ratio) = collide(xi, v0, integ, guard);
            res.unwrap_or_else(|e| panic!("{} xi={xi}: {e}", integ.name()));
            let (e, d_expect) = restitution(1.0, xi, v0);
            assert!(
                (ratio - e).abs() < 1e-3 * e,
                "{} xi={xi}: e = {ratio} vs {e}",
                integ.name()
            );
            assert!(
                (d_max - d_expect).abs() < 1e-3 * d_expect,
                "{} xi={xi}: D_max = {d_max} vs {d_expect}",
                integ.name()
            );
        }
    }
}

/// The overlap guard trips only when set below the overlap the collision reaches, and
/// names both particles.
#[test]
fn overlap_guard_trips_only_below_the_reached_overlap() {
    let v0 = 0.4 / 0.5f64.sqrt();
    let (_, d_max) = restitution(1.0, 0.1, v0);
    let at = |limit: f64| GuardConfig {
        max_overlap: Some(limit),
        ..Default::default()
    };
    let (res, reached, _) = collide(0.1, v0, Integrator::Adams, at(1.05 * d_max));
    assert!(
        res.is_ok() && reached > 0.99 * d_max,
        "{res:?} {reached} {d_max}"
    );
    let (res, _, _) = collide(0.1, v0, Integrator::Adams, at(0.9 * d_max));
    match res {
        Err(SimError::Overlap {
            id_i,
            id_j,
            overlap,
            ..
        }) => {
            assert_eq!((id_i, id_j), (0, 1));
            assert!(overlap > 0.9 * d_max);
        }
        other => panic!("expected the overlap guard, got {other:?}"),
    }
    // the default limit of a dry law, 0.35 d, is below this violent collision's 0.39 d
    let (res, _, _) = collide(0.1, v0, Integrator::Adams, GuardConfig::default());
    assert!(
        matches!(res, Err(SimError::Overlap { limit, .. }) if limit == 0.35),
        "{res:?}"
    );
    // and above a collision at half the speed
    let (res, reached, _) = collide(0.1, 0.5 * v0, Integrator::Adams, GuardConfig::default());
    assert!(res.is_ok() && reached < 0.35, "{res:?}");
}

/// `theta -> 0` and `theta -> pi/2`: the force scale `2 pi Gamma_s d cos(theta)` goes from
/// its largest value to nearly zero; the law stays finite and continuous, bridges form at
/// contact and break at `s = d_c`, and nothing divides by the vanishing force scale.
#[test]
fn contact_angles_at_both_ends() {
    for theta in [0.0, 1e-9, 85f64.to_radians(), FRAC_PI_2 - 1e-9] {
        let p = ContactParams {
            gamma_s: 3e-2,
            v_b: 1e-6,
            theta,
            xi_n: 0.0,
            ..Default::default()
        };
        let law = wetjam::Law::new(&p, &[1.0]).unwrap();
        let f0 = p.f0(1.0, 1.0);
        let dc = p.rupture_distance();
        assert!(f0 >= 0.0 && f0.is_finite() && dc > 0.0);
        // continuity across contact and finiteness on a fine grid
        let eps = 1e-12;
        let (fin, b) = law.static_force(0, 0, eps, false);
        let (fout, _) = law.static_force(0, 0, -eps, b);
        let slope = p.k_n + p.tail_stiffness(1.0, 1.0);
        assert!((fin - fout).abs() <= 2.0 * eps * slope * 1.01 + 1e-18);
        for k in 0..2000 {
            let delta = -2.0 * dc + k as f64 * 1e-5;
            let (f, _) = law.static_force(0, 0, delta, true);
            assert!(f.is_finite());
        }
        // preflight and guard limits are finite and positive
        let pf = preflight(&[p], &[1.0], Integrator::VelocityVerlet, 1e-3);
        assert!(
            pf.dt_suggested.is_finite() && pf.dt_suggested > 0.0,
            "{pf:?}"
        );
        // a slow collision: the bridge forms at contact, breaks once at s = d_c
        let v0 = 0.3;
        let mut sys = head_on_pair(p, 4.0, 1.02, v0);
        assert!(overlap_limit(&sys).is_finite() && overlap_limit(&sys) > 0.3);
        let dt = 1e-4;
        let (mut formed, mut broken, mut was) = (0, Vec::new(), false);
        let mut d_max: f64 = 0.0;
        for _ in 0..40_000 {
            sys.step(Integrator::VelocityVerlet, dt, &Drive::Fixed, false)
                .unwrap_or_else(|e| panic!("theta = {theta}: {e}"));
            let now = is_bridged(&sys);
            let delta = 1.0 - pair_distance(&sys);
            d_max = d_max.max(delta);
            if now && !was {
                formed += 1;
                assert!(delta >= -v0 * dt, "formed at D = {delta}");
            }
            if was && !now {
                broken.push(-delta);
            }
            was = now;
            if -delta > 2.0 * dc + 0.01 {
                break;
            }
        }
        // the capillary well f0^2 / (2 k_n) < mu v0^2 / 2 for all these angles: escapes
        assert_eq!(formed, 1, "theta = {theta}");
        assert_eq!(broken.len(), 1, "theta = {theta}: {broken:?}");
        assert!(
            broken[0] > dc && broken[0] <= dc + v0 * dt * 1.01,
            "{broken:?} vs {dc}"
        );
        if theta > 1.5 {
            // nearly forceless bridge: the collision is the dry one (largest overlap v0/w)
            let dry = v0 * 0.5f64.sqrt();
            assert!((d_max - dry).abs() < 1e-3 * dry, "{d_max} vs {dry}");
        }
    }
}

/// A very compressed state (`phi = 0.85`): forces finite, MD relaxation converges, the
/// pressure is positive and lowered by the bridges' pull as a mean-field estimate says,
/// `Z` well above the isostatic 6, and the largest overlap below the guard's default.
#[test]
fn very_compressed_state_relaxes_below_the_guard_limit() {
    let n = 64;
    let mut sys = jammed_state(n, 0.85, 3, 1e-10, 200_000).unwrap();
    let dry = sys.evaluate_committed(EvalOpts::STATIC_MEASURE).unwrap();
    let v = sys.state.bx.volume();
    let p_dry = dry.pressure(v);
    assert!(
        sys.max_force() < 1e-8,
        "FIRE left max|F| = {}",
        sys.max_force()
    );
    sys.set_params(ContactParams {
        gamma_s: 3e-3,
        ..Default::default()
    })
    .unwrap();
    let rep = relax_md(&mut sys, Integrator::Adams, 0.005, 1e-12, 100, 400_000).unwrap();
    assert!(rep.temperature < 1e-12);
    let m = sys.evaluate_committed(EvalOpts::STATIC_MEASURE).unwrap();
    assert!(sys
        .state
        .force
        .iter()
        .all(|f| f.iter().all(|x| x.is_finite())));
    let (p, z) = (m.pressure(v), m.z(n));
    // the bridges' pull -f0 on every contact lowers P by about N_con f0 d / (3V) (same
    // contact network, r ~ d); the relaxed network differs a little: within 50%
    let dp_mf = m.n_con as f64 * 3e-3 * 2.0 * PI * (PI / 9.0).cos() / (3.0 * v);
    let dp = p_dry - p;
    assert!(p > 0.0, "P = {p}");
    assert!(
        dp > 0.5 * dp_mf && dp < 1.5 * dp_mf,
        "P = {p}, dry {p_dry}: drop {dp} vs mean-field {dp_mf}"
    );
    assert!(z > 7.0 && z < 12.0, "Z = {z}");
    let limit = overlap_limit(&sys);
    assert!(
        m.max_overlap > 0.05 && m.max_overlap < limit,
        "largest overlap {} vs guard limit {limit}",
        m.max_overlap
    );
}

/// Slightly beyond the measured stability limit of a packing (Adams, `xi_n = 1`: 0.15),
/// the growth is slow: the energy guard stops the run long before a particle moves `d/4`
/// in a step, naming the step, the fastest particle and the preflight's suggestion.
#[test]
fn energy_guard_catches_a_slow_instability() {
    let mut sys = jammed_state(32, 0.70, 1, 1e-10, 200_000).unwrap();
    let mut rng = wetjam::engine::rng::Rng::new(5);
    for v in &mut sys.state.vel {
        *v = wetjam::Vec3::new(rng.normal(), rng.normal(), rng.normal()) * 1e-3;
    }
    sys.touch();
    let mut stable = sys.clone();
    stable
        .run(Integrator::Adams, 0.1, &Drive::Fixed, 5000)
        .expect("stable below the limit");
    let err = sys
        .run(Integrator::Adams, 0.155, &Drive::Fixed, 100_000)
        .unwrap_err();
    let msg = err.to_string();
    assert!(
        matches!(err, SimError::EnergyJump { .. }),
        "expected the energy guard: {msg}"
    );
    assert!(
        msg.contains("energy guard at step") && msg.contains("suggested dt"),
        "{msg}"
    );
}

/// A run whose time step is unstable (forced past the preflight) stops at a guard, saves
/// the state of the last passed check atomically beside the unit's states and names it.
#[test]
fn a_tripped_run_saves_and_names_the_last_good_state() {
    let text = r#"
name = "unstable"
[system]
n = 40
seeds = [1]
[contact]
gamma_s = [0.0]
theta = 0.3490658503988659
v_b = 7.5e-11
[protocol]
phi_ini = 0.45
dphi = 0.01
t_th = 1e-7
dt = 0.2
phi = [0.66]
[shear]
gamma_0 = 1e-5
omega = 0.1
n_cyc = 1
[observe]
gr = false
voronoi = false
configs = false
figures = false
"#;
    let scene = wetjam::scene::Scene::from_toml(text, "unstable.toml").unwrap();
    let dir = tempfile::tempdir().unwrap();
    let mut opts = wetjam::protocol::run::RunOptions::quiet(dir.path().join("out"));
    // refused by the preflight, with a suggestion
    let e = wetjam::protocol::run::run(&scene, &opts)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("time step refused") && e.contains("suggested dt"),
        "{e}"
    );
    opts.force_dt = true;
    let e = wetjam::protocol::run::run(&scene, &opts)
        .unwrap_err()
        .to_string();
    assert!(e.contains("the last good state (step"), "{e}");
    let path = e.rsplit("is saved in ").next().unwrap().trim();
    let saved = wetjam::io::state_file::load(std::path::Path::new(path), 0.15).unwrap();
    assert_eq!(saved.system.n(), 40);
    assert!(path.contains("last_good_step") && path.ends_with(".state"));
}
