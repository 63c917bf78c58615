//! Tests of the quasi-static shear modulus (`wetjam::protocol::quasistatic`): FCC crystals
//! against the analytic `G`, and jammed dry and wet states against the static
//! linear-response `G` of the same network when no contact or bridge changes.

mod common;

use common::{fcc_system, relaxed_wet_state};

use wetjam::measure::linear::{static_moduli, LinearOpts, Network};
use wetjam::measure::observe::modulus::{fcc_pressure, fcc_shear_modulus};
use wetjam::prepare::jammed_state;
use wetjam::protocol::quasistatic::{affine_shear, quasistatic, QuasiStaticSpec};
use wetjam::{ContactParams, EvalOpts, Vec3};

fn spec(strain: f64, f_tol: f64) -> QuasiStaticSpec {
    QuasiStaticSpec {
        strain,
        f_tol,
        fire_dt: 0.05,
        max_iter: 200_000,
    }
}

#[test]
fn affine_shear_moves_every_pair_vector_by_the_strain() {
    // every minimum-image pair vector, including those across the sheared y boundary,
    // changes by delta r_y e_x
    let mut sys = jammed_state(64, 0.66, 4, 1e-10, 50_000).unwrap();
    sys.evaluate_committed(EvalOpts::STATIC).unwrap();
    let before = Network::from_system(&mut sys).unwrap();
    let id_before: Vec<u32> = sys.state.id.clone();
    let delta = 3e-6;
    affine_shear(&mut sys, delta);
    sys.evaluate(EvalOpts::STATIC).unwrap();
    let after = Network::from_system(&mut sys).unwrap();
    assert_eq!(sys.state.id, id_before, "slots reordered");
    assert_eq!(before.bonds.len(), after.bonds.len());
    let mut across = 0;
    for (b, a) in before.bonds.iter().zip(&after.bonds) {
        assert_eq!((b.i, b.j), (a.i, a.j));
        let want = b.r + Vec3::new(delta * b.r.y, 0.0, 0.0);
        assert!((a.r - want).norm() < 1e-13, "{:?} vs {want:?}", a.r);
        let (yi, yj) = (sys.state.pos[b.i as usize].y, sys.state.pos[b.j as usize].y);
        if (yi - yj - b.r.y).abs() > 1.0 {
            across += 1;
        }
    }
    assert!(across > 0, "no bond across the y boundary was tested");
}

#[test]
fn fcc_quasistatic_modulus_is_the_analytic_one() {
    // The affine motion of FCC is an equilibrium (inversion symmetry), so FIRE makes no
    // iteration and G is the central difference of the exact sigma_xy(gamma): error
    // O(delta^2 G) ~ 1e-10 relative, round-off 1e-17 / 1e-5 ~ 1e-12.
    // Tolerance 1e-8 relative.
    for (r0, params, d_eff) in [
        (0.985, ContactParams::default(), 1.0),
        // wet, contacts in tension (overlap 0.005 < delta_0 = f0 / k_n): zero-force
        // distance d - f0 in place of d in the analytic formula
        (
            0.995,
            ContactParams {
                gamma_s: 3e-3,
                v_b: 1e-6,
                ..Default::default()
            },
            1.0 - ContactParams {
                gamma_s: 3e-3,
                v_b: 1e-6,
                ..Default::default()
            }
            .f0(1.0, 1.0),
        ),
    ] {
        let mut sys = fcc_system(r0, params);
        let r = quasistatic(&mut sys, &spec(1e-5, 1e-12)).unwrap();
        let g = fcc_shear_modulus(r0, d_eff, 1.0);
        let lin = static_moduli(&mut sys, &LinearOpts::default()).unwrap();
        assert!(
            (r.g - g).abs() < 1e-8 * g.abs(),
            "r0 {r0}: G {} vs {g}",
            r.g
        );
        assert!((r.g - lin.g).abs() < 1e-8 * g.abs());
        assert_eq!(
            r.iterations,
            [0, 0, 0],
            "FCC is in equilibrium at any strain"
        );
        assert_eq!((r.formed, r.broken), ([0, 0], [0, 0]));
        if d_eff == 1.0 {
            assert!((r.pressure - fcc_pressure(r0, 1.0, 1.0)).abs() < 1e-12);
        }
        assert_eq!(
            sys.state.bx.gamma, 0.0,
            "the unstrained state is handed back"
        );
    }
}

#[test]
fn jammed_quasistatic_modulus_matches_the_static_linear_response() {
    // Dry, and wet with bonds in tension; relaxed to max|F| < 1e-13 first, then +-delta = 1e-6 each relaxed to 1e-13. With no
    // contact or bridge switching (checked: same bonds before and after, no bridge
    // formed or broken), sigma(+-delta) is the static response of one fixed network; the
    // central difference differs from the linear G by O(delta^2 G''') (~1e-10 relative
    // for overlaps ~1e-3 >> delta) plus the stress error of the FIRE residual,
    // ~ f_tol / (lambda_min delta) per bond. Required agreement: 1e-4 relative.
    let mut dry = jammed_state(128, 0.68, 3, 1e-13, 400_000).unwrap();
    dry.evaluate_committed(EvalOpts::STATIC).unwrap();
    for (name, mut sys) in [
        ("dry", dry),
        ("wet", relaxed_wet_state(128, 4, 1e-13, 400_000)),
    ] {
        let bonds_before = Network::from_system(&mut sys).unwrap().bonds.len();
        // pairs in tension (F < 0: bridged contacts inside delta_0 or stretched bridges)
        let tense = Network::from_system(&mut sys)
            .unwrap()
            .bonds
            .iter()
            .filter(|b| b.f < 0.0)
            .count();
        let r = quasistatic(&mut sys, &spec(1e-6, 1e-13)).unwrap();
        let bonds_after = Network::from_system(&mut sys).unwrap().bonds.len();
        // the linear G of all bonded particles (the quasi-static relaxation keeps every
        // particle, rattlers included) and with rattlers removed
        let all = static_moduli(
            &mut sys,
            &LinearOpts {
                min_bonds: 1,
                local_stability: false,
                ..Default::default()
            },
        );
        let lin = static_moduli(&mut sys, &LinearOpts::default()).unwrap();
        eprintln!(
            "{name}: G_qs = {:.9e}, G_lin = {:.9e} (all bonded {:?}), P = {:.4e}, \
             pairs in tension {tense}, FIRE iterations {:?}, formed {:?} broken {:?} \
             (relaxing the reference: {} {})",
            r.g,
            lin.g,
            all.as_ref().map(|m| m.g).ok(),
            r.pressure,
            r.iterations,
            r.formed,
            r.broken,
            r.formed_ref,
            r.broken_ref
        );
        assert_eq!(bonds_before, bonds_after, "{name}: a contact changed");
        assert_eq!(
            (r.formed, r.broken),
            ([0, 0], [0, 0]),
            "{name}: a bridge changed"
        );
        assert!(
            r.iterations[0] > 0 && r.iterations[2] > 0,
            "non-affine relaxation"
        );
        // every relaxed state is a minimum, and the reference's bridges are the returned state's
        assert!(r.max_force.iter().all(|&f| f < 1e-13), "{:?}", r.max_force);
        assert_eq!(
            r.bridges[1],
            sys.bridges(),
            "{name}: bridges of the reference"
        );
        assert_eq!(
            r.bridges[0], r.bridges[1],
            "{name}: a bridge changed at -delta"
        );
        assert!(
            (r.g - lin.g).abs() < 1e-4 * lin.g,
            "{name}: quasi-static G {} vs linear {}",
            r.g,
            lin.g
        );
        // both one-sided slopes are the linear G too, to O(delta) (no event on either side)
        let (gm, gp) = r.one_sided();
        for g1 in [gm, gp] {
            assert!(
                (g1 - lin.g).abs() < 1e-3 * lin.g,
                "{name}: one-sided {g1} vs {}",
                lin.g
            );
        }
        assert!(r.asymmetry() < 1e-3, "{name}: asymmetry {}", r.asymmetry());
        if name == "wet" {
            assert!(tense > 0, "the wet state has pairs in tension");
        }
    }
}

/// A quasi-static result with the given `sigma(-delta), sigma(0), sigma(+delta)` and their
/// central difference as `G`.
fn measured(delta: f64, sigma: [f64; 3]) -> wetjam::protocol::quasistatic::QuasiStaticResult {
    wetjam::protocol::quasistatic::QuasiStaticResult {
        strain: delta,
        g: (sigma[2] - sigma[0]) / (2.0 * delta),
        sigma,
        pressure: 1e-2,
        formed: [0, 0],
        broken: [0, 0],
        formed_ref: 0,
        broken_ref: 0,
        iterations: [0, 0, 0],
        max_force: [0.0; 3],
        bridges: Default::default(),
    }
}

#[test]
fn a_stress_drop_on_one_side_shows_in_the_one_sided_slopes() {
    // sigma(-delta), sigma(0), sigma(+delta) of a state with G = 0.05 whose +delta step
    // released 3e-6 of stress (a rearrangement): the central difference is negative, the
    // elastic side keeps 0.05
    let delta = 1e-5;
    let r = measured(
        delta,
        [1e-3 - 0.05 * delta, 1e-3, 1e-3 + 0.05 * delta - 3e-6],
    );
    let (gm, gp) = r.one_sided();
    assert!(
        (gm - 0.05).abs() < 1e-12 && (gp - (0.05 - 0.3)).abs() < 1e-12,
        "{gm} {gp}"
    );
    assert!(r.g < 0.0);
    // 0.3 / (0.25 + 0.05)
    assert!((r.asymmetry() - 1.0).abs() < 1e-9, "{}", r.asymmetry());
    // an event, and the elastic G is the side that agrees with the linear response
    assert!(r.has_event(1e-4));
    assert!((r.elastic_g(0.0501) - 0.05).abs() < 1e-12);
    // neither side within 20 % of the linear G: both rearranged, the linear G is taken
    assert_eq!(r.elastic_g(0.2), 0.2);
}

#[test]
fn an_event_that_raises_a_slope_is_found_and_the_other_side_kept() {
    // the -delta step closed a contact: sigma(-delta) lower than elastic, G_- too large
    let delta = 1e-5;
    let (s0, g) = (1e-3, 0.066);
    let r = measured(delta, [s0 - 0.25 * delta, s0, s0 + g * delta]);
    assert!(r.has_event(1e-4));
    assert!((r.elastic_g(0.0662) - g).abs() < 1e-12);
    // a linear response is no event; nor are slopes of an unjammed state below G_th
    let lin = measured(delta, [s0 - g * delta, s0, s0 + g * delta * (1.0 + 1e-5)]);
    assert!(!lin.has_event(1e-4));
    let loose = measured(delta, [s0 - 5e-6 * delta, s0, s0 + 1e-6 * delta]);
    assert!(loose.asymmetry() > 0.5 && !loose.has_event(1e-4));
}

/// `shear.qs_events = "elastic"` in a whole run: a state whose strain step crossed a
/// rearrangement reports the elastic `G` (the rule above, on the state's own one-sided slopes
/// and linear `G`) and says so in `g_method`; every other state the central difference. A
/// strain step of 1e-2 on N = 64 packings makes events common (3 of 9 states).
#[test]
fn a_run_with_elastic_events_reports_the_elastic_g_where_a_step_rearranged() {
    use wetjam::io::state_file;
    use wetjam::io::table::Table;
    use wetjam::protocol::run::{run, RunOptions};
    use wetjam::scene::{Scene, DEFAULT_SCENE};
    let set: Vec<String> = [
        "system.n=64",
        "system.seeds=[1, 2, 3]",
        "contact.gamma_s=[0.0]",
        "protocol.dt=0.005",
        "protocol.phi=[0.66, 0.68, 0.70]",
        "protocol.dphi=0.01",
        "protocol.relaxation=\"fire\"",
        "shear.g_method=\"quasistatic\"",
        "shear.qs_strain=0.01",
        "shear.qs_events=\"elastic\"",
        "observe.figures=false",
        "observe.gr=false",
        "observe.voronoi=false",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let scene = Scene::from_toml_with(DEFAULT_SCENE, "events", &set).unwrap();
    let out = std::env::temp_dir().join(format!("wetjam-qs-events-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| run(&scene, &RunOptions::quiet(&out)).unwrap());
    let t = Table::read(&out.join("summary.csv")).unwrap();
    let col = |n: &str| t.col(n).unwrap();
    let (mut events, mut plain) = (0, 0);
    for r in &t.rows {
        let phi: f64 = r[col("phi")].parse().unwrap();
        let state = out.join(format!(
            "states/gs0e0_seed{}/phi{phi:.5}.state",
            r[col("seed")]
        ));
        let mut saved = state_file::load(&state, scene.system.skin).unwrap();
        let f_tol = scene.shear.qs_f_tol.unwrap_or(scene.protocol.f_tol);
        let q = quasistatic(
            &mut saved.system,
            &QuasiStaticSpec {
                strain: 1e-2,
                f_tol,
                fire_dt: scene.qs_fire_dt(0.0),
                max_iter: scene.protocol.max_relax_steps,
            },
        )
        .unwrap();
        let g_row: f64 = r[col("G")].parse().unwrap();
        if q.has_event(scene.observe.g_th) {
            let lin = static_moduli(&mut saved.system, &LinearOpts::default()).unwrap();
            assert_eq!(r[col("g_method")], "quasistatic;elastic", "phi {phi}");
            assert_eq!(g_row, q.elastic_g(lin.g), "phi {phi}");
            assert_ne!(g_row, q.g);
            events += 1;
        } else {
            assert_eq!(r[col("g_method")], "quasistatic", "phi {phi}");
            assert_eq!(g_row, q.g, "phi {phi}");
            plain += 1;
        }
    }
    // the test needs both kinds of state
    assert!(events > 0 && plain > 0, "events {events}, others {plain}");
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn strongly_wet_linear_modulus_keeps_the_particles_bridges_hold() {
    // Gamma_s = 3e-2 (the paper's largest): particles hang on two or three stretched
    // bridges in tension. The linear G of the held particles is the quasi-static G; a count
    // of bonds (fewer than d + 1 = 4 removed) drops their share.
    // compressed wet from phi = 0.50 to 0.62 as the protocol does (FIRE at every step of
    // 0.01): a bridged network, not a dry packing wetted afterwards
    let st = wetjam::prepare::random_state(256, 0.50, 5).unwrap();
    let params = ContactParams {
        gamma_s: 3e-2,
        ..Default::default()
    };
    let mut sys = wetjam::System::new(st, params, 0.15).unwrap();
    wetjam::protocol::relax_fire(&mut sys, 0.02, 1e-10, 2_000_000).unwrap();
    for _ in 0..12 {
        let phi = sys.state.phi();
        sys.rescale((phi / (phi + 0.01)).cbrt());
        wetjam::protocol::relax_fire(&mut sys, 0.02, 1e-10, 2_000_000).unwrap();
    }
    sys.evaluate_committed(EvalOpts::STATIC).unwrap();
    let r = quasistatic(
        &mut sys,
        &QuasiStaticSpec {
            fire_dt: 0.02,
            ..spec(1e-6, 1e-12)
        },
    )
    .unwrap();
    let held = static_moduli(&mut sys, &LinearOpts::default()).unwrap();
    let counted = static_moduli(
        &mut sys,
        &LinearOpts {
            min_bonds: 4,
            local_stability: false,
            ..Default::default()
        },
    )
    .unwrap();
    eprintln!(
        "G quasi-static {:.10e}, linear (held) {:.10e} ({} rattlers), linear (>= 4 bonds) {:.10e} ({} rattlers)",
        r.g, held.g, held.n_rattlers, counted.g, counted.n_rattlers
    );
    assert!((held.g - r.g).abs() < 1e-6 * r.g, "{} vs {}", held.g, r.g);
    assert!(counted.n_rattlers > held.n_rattlers);
    assert!(
        (counted.g - r.g).abs() > 1e-4 * r.g,
        "the count rule loses nothing here"
    );
}
