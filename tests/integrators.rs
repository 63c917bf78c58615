//! Integrators: energy conservation, convergence order against an analytic solution,
//! FIRE convergence and the rule that bridges form only in configurations reached.

mod common;

use wetjam::engine::fire::{minimize, minimize_observed, FireParams};
use wetjam::engine::rng::Rng;
use wetjam::prepare::random_state;
use wetjam::{ContactParams, Drive, EvalOpts, Integrator, LeBox, Species, State, System, Vec3};

fn energy(sys: &mut System) -> f64 {
    let m = sys.evaluate(EvalOpts::STATIC_MEASURE).unwrap();
    let st = &sys.state;
    let ke: f64 = (0..st.len())
        .map(|i| 0.5 * st.mass(i) * st.vel[i].norm_squared())
        .sum();
    ke + m.energy
}

/// Velocity Verlet with `xi_n = 0`, `Gamma_s = 0` conserves energy. For a linear contact of
/// frequency `w = sqrt(2 k_n / m)` the shadow-energy oscillation is `O((w dt)^2)`; we require
/// the largest relative deviation over 10^4 steps of a colliding fluid to stay below
/// `(w dt)^2 / 4`, and the drift (mean of the last tenth minus mean of the first tenth)
/// below a tenth of that.
#[test]
fn velocity_verlet_conserves_energy_without_damping() {
    let st = random_state(500, 0.55, 4).unwrap();
    let p = ContactParams {
        xi_n: 0.0,
        ..Default::default()
    };
    let mut sys = System::new(st, p, 0.15).unwrap();
    let mut fp = FireParams::new(0.05, 1e-10);
    fp.max_iter = 50_000;
    minimize(&mut sys, &fp).unwrap();
    sys.rescale(0.99); // make contacts
    let mut rng = Rng::new(99);
    for v in &mut sys.state.vel {
        *v = Vec3::new(rng.normal(), rng.normal(), rng.normal()) * 0.03;
    }
    sys.touch();
    let dt = 0.01;
    let e0 = energy(&mut sys);
    sys.touch();
    let (mut worst, mut head, mut tail, mut n_avg) = (0.0f64, 0.0, 0.0, 0);
    for k in 0..10_000 {
        sys.step(Integrator::VelocityVerlet, dt, &Drive::Fixed, false)
            .unwrap();
        if k % 10 == 9 {
            let e = energy(&mut sys);
            sys.forces_current = true; // evaluate() recomputed the same forces (no damping)
            let rel = (e - e0) / e0;
            worst = worst.max(rel.abs());
            if k < 1_000 {
                head += rel;
                n_avg += 1;
            } else if k >= 9_000 {
                tail += rel;
            }
        }
    }
    let w_dt2 = 2.0 * dt * dt;
    let drift = (tail - head) / n_avg as f64;
    eprintln!(
        "energy: max relative deviation {worst:.3e}, late mean {drift:.3e}, bound {:.3e}",
        w_dt2 / 4.0
    );
    assert!(worst < w_dt2 / 4.0, "energy deviation {worst:e}");
    assert!(drift.abs() < w_dt2 / 40.0, "energy drift {drift:e}");
}

/// Two unit spheres pressed together and released, never separating: the relative
/// coordinate is a damped oscillator about `r_eq = d - delta_0`,
/// `u'' + 2 (xi/m) u' + (2 k_n / m) u = 0`, solved exactly.
fn pair_error(integ: Integrator, xi_n: f64, dt: f64, t_end: f64) -> f64 {
    let p = ContactParams {
        xi_n,
        gamma_s: 3e-3,
        ..Default::default()
    };
    let l = 5.0;
    let d0 = 0.03;
    let pos = vec![Vec3::new(2.0, 2.5, 2.5), Vec3::new(3.0 - d0, 2.5, 2.5)];
    let st = State::new(pos, LeBox::cubic(l), Species::sphere(1.0)).unwrap();
    let mut sys = System::new(st, p, 0.3).unwrap();
    let steps = (t_end / dt).round() as u64;
    sys.run(integ, dt, &Drive::Fixed, steps).unwrap();
    let slot = sys.state.slots_by_id();
    let r = (sys.state.pos[slot[1] as usize] - sys.state.pos[slot[0] as usize]).norm();

    let r_eq = 1.0 - p.delta_0(1.0, 1.0);
    let u0 = (1.0 - d0) - r_eq;
    let g = xi_n; // xi / m
    let wd = (2.0 - g * g).sqrt();
    let t = steps as f64 * dt;
    let exact = r_eq + (-g * t).exp() * (u0 * (wd * t).cos() + g * u0 / wd * (wd * t).sin());
    (r - exact).abs()
}

fn observed_order(integ: Integrator, xi_n: f64) -> f64 {
    let e1 = pair_error(integ, xi_n, 0.02, 10.0);
    let e2 = pair_error(integ, xi_n, 0.01, 10.0);
    let e3 = pair_error(integ, xi_n, 0.005, 10.0);
    let (o1, o2) = ((e1 / e2).log2(), (e2 / e3).log2());
    eprintln!("{integ:?} xi_n={xi_n}: errors {e1:.3e} {e2:.3e} {e3:.3e}, orders {o1:.2} {o2:.2}");
    0.5 * (o1 + o2)
}

#[test]
fn adams_scheme_is_second_order_with_damping() {
    let o = observed_order(Integrator::Adams, 0.1);
    assert!((1.8..2.3).contains(&o), "order {o}");
}

#[test]
fn velocity_verlet_is_second_order_without_damping() {
    let o = observed_order(Integrator::VelocityVerlet, 0.0);
    assert!((1.8..2.3).contains(&o), "order {o}");
}

#[test]
fn velocity_verlet_with_half_step_damping_is_first_order() {
    // the damping force is evaluated from half-step velocities (as LAMMPS fix nve)
    let o = observed_order(Integrator::VelocityVerlet, 0.1);
    assert!((0.8..1.3).contains(&o), "order {o}");
}

#[test]
fn fire_converges_to_the_force_tolerance() {
    let st = random_state(500, 0.66, 2).unwrap();
    let mut sys = System::new(st, ContactParams::default(), 0.15).unwrap();
    let rep = minimize(&mut sys, &FireParams::new(0.05, 1e-10)).unwrap();
    assert!(rep.converged, "{rep:?}");
    let m = sys.evaluate(EvalOpts::STATIC_MEASURE).unwrap();
    assert!(sys.max_force() < 1e-10);
    assert!(m.n_con > 500, "a jammed state at phi = 0.66 has contacts");
    assert!(sys.state.vel.iter().all(|v| *v == Vec3::zeros()));
}

/// FIRE updates bridges only in configurations it keeps: an independent bridge set, updated
/// by the oracle at kept configurations only, equals the engine's at the end; and some
/// abandoned configurations would have changed the bridges (so the rule was exercised).
#[test]
fn fire_forms_bridges_only_in_configurations_it_keeps() {
    let st = random_state(200, 0.62, 8).unwrap();
    let wet = ContactParams {
        gamma_s: 3e-3,
        ..Default::default()
    };
    let mut sys = System::new(st, wet, 0.15).unwrap();
    let mut shadow = wetjam::BridgeSet::default();
    let mut would_change = 0;
    let rep = minimize_observed(&mut sys, &FireParams::new(0.05, 1e-9), |s, keep| {
        let next = common::oracle(s, &wet, &shadow, false).bridges;
        if keep {
            shadow = next;
        } else if next != shadow {
            would_change += 1;
        }
    })
    .unwrap();
    assert!(
        rep.rejected > 0,
        "the run must abandon some configurations: {rep:?}"
    );
    assert!(
        would_change > 0,
        "no abandoned configuration would have changed the bridges"
    );
    assert!(!shadow.is_empty());
    assert_eq!(sys.bridges(), shadow);
}

/// Under steady shear the velocity-Verlet step is the map LAMMPS integrates (`fix nve` on
/// the lab velocity `v = u + gammadot y e_x`, the box at `gamma(t + dt)` for the step's
/// forces; src/engine/integrate.rs): `v' = v + dt/2 F(r, v)/m`, `r' = r + dt v'`,
/// `v'' = v' + dt/2 F(r', v')/m`. Rebuilt here step by step from two force evaluations of
/// copies of the system, on a wet packing with bridges and pairs across the sheared
/// boundary.
#[test]
fn velocity_verlet_under_shear_is_the_lab_frame_map() {
    let mut sys = common::sheared_wet_system(300, 5);
    let (rate, dt) = (0.02, 0.01);
    sys.state.bx.gammadot = rate;
    let drive = Drive::Steady {
        rate,
        gamma_start: sys.state.bx.gamma,
        t0: sys.state.time,
    };
    // a few steps first, so that the step checked starts from forces of the previous one
    sys.run(Integrator::VelocityVerlet, dt, &drive, 20).unwrap();
    let before = sys.clone();
    sys.step(Integrator::VelocityVerlet, dt, &drive, false)
        .unwrap();

    // F(r_n, v_{n-1/2}), as left by the previous step
    let st0 = &before.state;
    let n = st0.len();
    let mut half = before.clone();
    let (g0, t0) = (st0.bx.gamma, st0.time);
    for i in 0..n {
        let m = st0.mass(i);
        let y0 = st0.pos[i].y;
        let mut v = st0.vel[i] + Vec3::new(rate * y0, 0.0, 0.0); // lab velocity
        v += st0.force[i] * (0.5 * dt / m);
        let r1 = st0.pos[i] + v * dt;
        half.state.pos[i] = r1;
        half.state.vel[i] = v - Vec3::new(rate * r1.y, 0.0, 0.0); // peculiar, at t + dt
    }
    half.state.bx.gamma = g0 + rate * dt;
    half.state.time = t0 + dt;
    half.touch();
    half.evaluate_committed(EvalOpts::MD).unwrap();
    let (mut dr, mut du) = (0.0f64, 0.0f64);
    let by_id = |s: &System| {
        let mut ix: Vec<usize> = (0..s.state.len()).collect();
        ix.sort_by_key(|&i| s.state.id[i]);
        ix
    };
    let (ia, ib) = (by_id(&sys), by_id(&half));
    for (&a, &b) in ia.iter().zip(&ib) {
        let hs = &half.state;
        let u1 = hs.vel[b] + hs.force[b] * (0.5 * dt / hs.mass(b));
        let (r_lib, _) = common::le_image(
            sys.state.pos[a],
            hs.pos[b],
            sys.state.bx.l,
            sys.state.bx.gamma,
        );
        dr = dr.max(r_lib.norm());
        du = du.max((sys.state.vel[a] - u1).norm());
    }
    eprintln!("sheared Verlet step against the lab-frame map: |dr| {dr:.2e}, |du| {du:.2e}");
    assert!(dr < 1e-13, "positions differ by {dr:e}");
    assert!(du < 1e-13, "velocities differ by {du:e}");
    assert!((sys.state.bx.gamma - half.state.bx.gamma).abs() < 1e-15);
}

/// `run` fuses each velocity-Verlet step's second kick with the next step's first kick and
/// drift; it must give bitwise the state that as many calls of `step` give, at rest and
/// under steady and oscillatory shear, through neighbour rebuilds and guard checks.
#[test]
fn a_fused_verlet_run_is_bitwise_the_steps_it_fuses() {
    for (name, drive_of) in [
        ("at rest", 0usize),
        ("steady shear", 1),
        ("oscillatory shear", 2),
    ] {
        let mut a = common::sheared_wet_system(300, 9);
        let t0 = a.state.time;
        let drive = match drive_of {
            0 => {
                a.state.bx.gammadot = 0.0;
                Drive::Fixed
            }
            1 => Drive::Steady {
                rate: a.state.bx.gammadot,
                gamma_start: a.state.bx.gamma,
                t0,
            },
            _ => Drive::Oscillatory {
                gamma_0: 0.05,
                omega: 0.3,
                t0,
            },
        };
        a.guard.config.check_every = 7; // guard checks between fused steps
        let mut b = a.clone();
        a.run(Integrator::VelocityVerlet, 0.005, &drive, 300)
            .unwrap();
        for _ in 0..300 {
            b.step(Integrator::VelocityVerlet, 0.005, &drive, false)
                .unwrap();
        }
        assert_eq!(a.step, b.step, "{name}");
        assert_eq!(a.state.time, b.state.time, "{name}");
        assert_eq!(a.state.bx, b.state.bx, "{name}");
        assert!(a.state.pos == b.state.pos, "{name}: positions differ");
        assert!(a.state.vel == b.state.vel, "{name}: velocities differ");
        assert!(a.state.force == b.state.force, "{name}: forces differ");
        assert_eq!(a.bridges(), b.bridges(), "{name}");
    }
}
