//! Tests of the linear response of the contact network (`wetjam::measure::linear`): the Hessian
//! against finite differences of the force loop, FCC moduli against the analytic values,
//! the static limit of the frequency-domain solve, the sign of the loss modulus, and the
//! agreement with the time-domain oscillatory protocol.

mod common;

use common::{fcc_system, relaxed_wet_state};

use wetjam::measure::linear::{
    self, hessian, shear_response, static_moduli, BlockMatrix, LinearOpts, LinearSolver, Moduli,
    Network,
};
use wetjam::measure::observe::modulus::{fcc_pressure, fcc_shear_modulus};
use wetjam::prepare::jammed_state;
use wetjam::protocol::oscillate::{oscillate, ShearSpec};
use wetjam::{ContactParams, EvalOpts, Integrator, System, Vec3};

// ---------------------------------------------------------------- helpers

fn wet_params(v_b: f64) -> ContactParams {
    ContactParams {
        gamma_s: 3e-3,
        v_b,
        ..Default::default()
    }
}

/// Smallest distance of any pair to a branch boundary of the law (`D = 0`, and `s = d_c`
/// for bridged pairs), by brute force over all pairs: a finite-difference step below it
/// cannot switch a branch (create or break a contact or a bridge).
fn branch_margin(sys: &System) -> f64 {
    let st = &sys.state;
    let (l, gamma) = (st.bx.l, st.bx.gamma);
    let bridges = sys.bridges();
    let dc = sys.params.rupture_distance();
    let mut m = f64::INFINITY;
    for i in 0..st.len() {
        for j in i + 1..st.len() {
            let (r, _) = common::le_image(st.pos[i], st.pos[j], l, gamma);
            let delta = 1.0 - r.norm();
            m = m.min(delta.abs());
            if sys.params.is_wet() && bridges.contains(st.id[i], st.id[j]) {
                m = m.min((-delta - dc).abs());
            }
        }
    }
    m
}

/// Largest `|H_fd - H|` over all entries, `H_fd` the central difference of the forces of
/// [`System::evaluate`] (static, bridge flags fixed: the evaluations are never committed).
fn fd_mismatch(sys: &mut System, h: &BlockMatrix, step: f64) -> (f64, f64) {
    let n = sys.n();
    let ids = sys.state.id.clone();
    let dense = h.to_dense();
    let mut worst: f64 = 0.0;
    let mut scale: f64 = 0.0;
    for p in 0..n {
        for a in 0..3 {
            let x0 = sys.state.pos[p][a];
            sys.state.pos[p][a] = x0 + step;
            sys.touch();
            sys.evaluate(EvalOpts::STATIC).unwrap();
            let fp = sys.state.force.clone();
            sys.state.pos[p][a] = x0 - step;
            sys.touch();
            sys.evaluate(EvalOpts::STATIC).unwrap();
            let fm = sys.state.force.clone();
            sys.state.pos[p][a] = x0;
            sys.touch();
            for q in 0..n {
                for b in 0..3 {
                    let fd = -(fp[q][b] - fm[q][b]) / (2.0 * step);
                    let an = dense[3 * q + b][3 * p + a];
                    worst = worst.max((fd - an).abs());
                    scale = scale.max(an.abs());
                }
            }
        }
    }
    assert_eq!(
        sys.state.id, ids,
        "slots were reordered during the differences"
    );
    (worst, scale)
}

/// The Hessian without the transverse term `-F/r (I - n n^T)`: a control that the finite
/// difference test must reject.
fn hessian_without_tension(net: &Network) -> BlockMatrix {
    BlockMatrix::assemble(net.n, &net.bonds, |b| {
        let n = b.r / b.r.norm();
        n * n.transpose() * b.k
    })
}

// ---------------------------------------------------------------- Hessian

#[test]
fn dry_hessian_matches_finite_differences_of_the_forces() {
    // A jammed packing under Lees-Edwards strain 0.07 (bonds across the shifted boundary).
    // Linear springs: F is linear in r on the contact branch, so the central difference
    // has no truncation error from the normal part and O(h^2 F/r^3) = 1e-16 from the
    // transverse part; the round-off is eps |x| k / h ~ 1e-15 * 4 / 1e-7 = 4e-8.
    // Tolerance 1e-6: 25x the round-off, 1e4x below the transverse terms F/r ~ 1e-2.
    let mut sys = jammed_state(48, 0.68, 11, 1e-10, 100_000).unwrap();
    sys.state.bx.gamma = 0.07;
    sys.touch();
    sys.evaluate_committed(EvalOpts::STATIC).unwrap();
    let h = step_hessian(&mut sys);
    let net = Network::from_system(&mut sys).unwrap();
    let step = 1e-7;
    let margin = branch_margin(&sys);
    assert!(
        margin > 20.0 * step,
        "a pair lies {margin} from a branch switch"
    );
    let across = net.bonds.iter().filter(|b| b.r.y.abs() > 0.0).count();
    assert!(across > 0);
    let (err, scale) = fd_mismatch(&mut sys, &h, step);
    assert!(
        err < 1e-6,
        "dry Hessian vs finite differences: {err} (scale {scale})"
    );
    let (err_ctl, _) = fd_mismatch(&mut sys, &hessian_without_tension(&net), step);
    assert!(
        err_ctl > 100.0 * 1e-6,
        "control without tension term passed: {err_ctl}"
    );
}

/// The Hessian of `sys`, with a check that all slots are already sorted (so the slots of
/// the Hessian are those the finite differences use).
fn step_hessian(sys: &mut System) -> BlockMatrix {
    let ids = sys.state.id.clone();
    let h = hessian(sys).unwrap();
    assert_eq!(sys.state.id, ids);
    h
}

#[test]
fn wet_hessian_with_stretched_bridges_matches_finite_differences() {
    // Stretched bridges (negative normal stiffness), contacts in tension and compression,
    // Lees-Edwards strain 0.137. Tail scale c = sqrt(d/V_b) = 1000: the central difference
    // errs by h^2 |F'''| / 6 ~ 1e-14 * f0 c^3 * 30 / 6 ~ 1e-6, round-off ~ 1e-15 * 20 / 1e-7
    // = 2e-7. Tolerance 1e-4: 100x those, and 100x below the transverse terms f0 = 1.8e-2.
    let mut sys = common::sheared_wet_system(48, 5);
    sys.evaluate_committed(EvalOpts::STATIC).unwrap();
    let h = step_hessian(&mut sys);
    let net = Network::from_system(&mut sys).unwrap();
    let stretched = net.bonds.iter().filter(|b| !b.contact).count();
    let tense = net.bonds.iter().filter(|b| b.contact && b.f < 0.0).count();
    assert!(
        stretched > 0 && tense > 0,
        "stretched {stretched}, tense {tense}"
    );
    assert!(net.bonds.iter().any(|b| b.k < 0.0));
    let step = 1e-7;
    let margin = branch_margin(&sys);
    assert!(
        margin > 20.0 * step,
        "a pair lies {margin} from a branch switch"
    );
    let (err, scale) = fd_mismatch(&mut sys, &h, step);
    assert!(
        err < 1e-4,
        "wet Hessian vs finite differences: {err} (scale {scale})"
    );
    let (err_ctl, _) = fd_mismatch(&mut sys, &hessian_without_tension(&net), step);
    assert!(
        err_ctl > 1e-3,
        "control without tension term passed: {err_ctl}"
    );
}

#[test]
fn hessian_annihilates_translations() {
    let mut sys = common::sheared_wet_system(64, 9);
    sys.evaluate_committed(EvalOpts::STATIC).unwrap();
    let h = hessian(&mut sys).unwrap();
    for a in 0..3 {
        let mut t = Vec3::zeros();
        t[a] = 1.0;
        let u = vec![t; sys.n()];
        let hu = h.apply(&u);
        let worst = hu.iter().map(|v| v.norm()).fold(0.0, f64::max);
        assert!(worst < 1e-9, "translation {a}: |H t| = {worst}");
    }
}

// ---------------------------------------------------------------- FCC

/// Born moduli of an FCC crystal with bond stiffness `k` and force `F` at distance `r0`
/// (6 bonds per site, `N/V = sqrt2 / r0^3`; the sums over the 12 directions are
/// `sum n_x^2 n_y^2 = 1`, `sum n_y^2 (1 - n_x^2) = 3`; see `fcc_shear_modulus`):
/// `G = sqrt2 (k r0^2 - 3 F r0) / (2 r0^3)`, `B = (2/3) sqrt2 (k r0^2 + 2 F r0) / r0^3`.
fn fcc_moduli(r0: f64, k: f64, f: f64) -> (f64, f64) {
    let s2 = 2f64.sqrt();
    (
        s2 * (k * r0 * r0 - 3.0 * f * r0) / (2.0 * r0.powi(3)),
        2.0 / 3.0 * s2 * (k * r0 * r0 + 2.0 * f * r0) / r0.powi(3),
    )
}

#[test]
fn dry_fcc_static_moduli_are_the_analytic_ones() {
    // Inversion symmetry: Xi = 0, so G and B are the Born terms, exact to round-off.
    // B is checked against -V dP/dV = -(r0/3) dP/dr0 of `fcc_pressure` by a central
    // difference (error h^2 P''' ~ 1e-10), independent of the Born formula.
    let r0 = 0.985;
    let mut sys = fcc_system(r0, ContactParams::default());
    let m = static_moduli(&mut sys, &LinearOpts::default()).unwrap();
    let g = fcc_shear_modulus(r0, 1.0, 1.0);
    assert!((m.g - g).abs() < 1e-10 * g, "G {} vs {g}", m.g);
    assert!((m.g - m.g_affine).abs() < 1e-12 * g);
    let h = 1e-5;
    let b =
        -(r0 / 3.0) * (fcc_pressure(r0 + h, 1.0, 1.0) - fcc_pressure(r0 - h, 1.0, 1.0)) / (2.0 * h);
    assert!((m.b - b).abs() < 1e-8 * b, "B {} vs {b}", m.b);
    assert!((m.pressure - fcc_pressure(r0, 1.0, 1.0)).abs() < 1e-12);
    assert_eq!(m.n_rattlers, 0);
    assert!(m.positive_definite);
}

#[test]
fn wet_fcc_moduli_in_tension_and_with_stretched_bridges() {
    let p = wet_params(1e-6);
    let f0 = p.f0(1.0, 1.0);
    // contacts in tension: overlap 0.005 < delta_0 = f0/k_n = 0.0177, so F = D - f0 < 0;
    // fcc_shear_modulus with the zero-force distance d - delta_0 in place of d
    let r0 = 0.995;
    let mut sys = fcc_system(r0, p);
    let m = static_moduli(&mut sys, &LinearOpts::default()).unwrap();
    let g = fcc_shear_modulus(r0, 1.0 - f0, 1.0);
    assert!((m.g - g).abs() < 1e-10 * g.abs(), "G {} vs {g}", m.g);
    let (_, b) = fcc_moduli(r0, 1.0, (1.0 - r0) - f0);
    assert!((m.b - b).abs() < 1e-10 * b.abs(), "B {} vs {b}", m.b);
    assert!(m.pressure < 0.0);
    // stretched bridges at s = 0.002 < d_c: negative stiffness, an unstable crystal whose
    // Born moduli use the tail derivative; H is indefinite (LU path)
    let r0 = 1.002;
    let mut sys = fcc_system(r0, p);
    let net = Network::from_system(&mut sys).unwrap();
    assert_eq!(net.bonds.len(), 6 * sys.n());
    let sh = 0.002 * (1.0 / p.v_b).sqrt();
    let q = 1.0 + 1.05 * sh + 2.5 * sh * sh;
    let f = -f0 / q;
    let k = -f0 * (1.0 / p.v_b).sqrt() * (1.05 + 5.0 * sh) / (q * q);
    // no particle is held by such bonds: the default rattler rule removes them all
    assert!(static_moduli(&mut sys, &LinearOpts::default()).is_err());
    let keep_all = LinearOpts {
        min_bonds: 1,
        local_stability: false,
        ..Default::default()
    };
    let m = static_moduli(&mut sys, &keep_all).unwrap();
    let (g, b) = fcc_moduli(r0, k, f);
    assert!(!m.positive_definite);
    assert!((m.g - g).abs() < 1e-9 * g.abs(), "G {} vs {g}", m.g);
    assert!((m.b - b).abs() < 1e-9 * b.abs(), "B {} vs {b}", m.b);
}

#[test]
fn fcc_loss_modulus_is_the_affine_dissipation() {
    // Xi = Xi_C = 0 by symmetry: G* = G + i omega xi_n sqrt2 / (2 r0) exactly, up to the
    // inertia of no mode (none is excited). Same value as the time-domain FCC test.
    let (r0, xi_n) = (0.98, 0.1);
    let mut sys = fcc_system(
        r0,
        ContactParams {
            xi_n,
            ..Default::default()
        },
    );
    for w in [1e-3, 0.1, 1.0] {
        let r = shear_response(&mut sys, &[w], &LinearOpts::default()).unwrap()[0];
        let g = fcc_shear_modulus(r0, 1.0, 1.0);
        let g2 = w * xi_n * 2f64.sqrt() / (2.0 * r0);
        assert!(
            (r.storage - g).abs() < 1e-10 * g,
            "omega {w}: G' {}",
            r.storage
        );
        assert!(
            (r.loss - g2).abs() < 1e-10 * g2,
            "omega {w}: G'' {}",
            r.loss
        );
    }
}

// ---------------------------------------------------------------- frequency domain

/// The states of the frequency-domain tests: dry jammed, wet relaxed, and the wet
/// non-equilibrium state of the engine tests (indefinite Hessian allowed).
fn test_states() -> Vec<(&'static str, System)> {
    let mut s = vec![
        (
            "dry jammed",
            jammed_state(128, 0.68, 3, 1e-11, 100_000).unwrap(),
        ),
        ("wet relaxed", relaxed_wet_state(128, 4, 1e-11, 200_000)),
        ("wet sheared", common::sheared_wet_system(128, 7)),
    ];
    for (_, sys) in &mut s {
        sys.evaluate_committed(EvalOpts::STATIC).unwrap();
    }
    s
}

#[test]
fn storage_modulus_tends_to_the_static_modulus() {
    // At omega = 1e-8 the frequency terms shift G' by O((omega xi / lambda_min)^2) and
    // O(omega^2 m / lambda_min): below 1e-8 relative for soft modes lambda_min > 1e-4.
    // Tolerance 1e-6 relative.
    for (name, mut sys) in test_states() {
        let opts = LinearOpts::default();
        let st = static_moduli(&mut sys, &opts).unwrap();
        let r = shear_response(&mut sys, &[1e-8], &opts).unwrap()[0];
        eprintln!(
            "{name}: G = {:.6e} (affine {:.6e}), B = {:.6e}, P = {:.3e}, rattlers {}, pd {}, \
             G'(1e-8) = {:.6e}, G'' = {:.3e}",
            st.g,
            st.g_affine,
            st.b,
            st.pressure,
            st.n_rattlers,
            st.positive_definite,
            r.storage,
            r.loss
        );
        assert!(
            (r.storage - st.g).abs() < 1e-6 * st.g.abs(),
            "{name}: G'(omega -> 0) = {} vs static G = {}",
            r.storage,
            st.g
        );
        assert!(
            st.g < st.g_affine,
            "{name}: non-affine relaxation must soften"
        );
    }
}

/// The static moduli of `sys` by the given solver and moduli selection.
fn moduli_by(sys: &mut System, solver: LinearSolver, moduli: Moduli) -> linear::StaticModuli {
    let opts = LinearOpts {
        solver,
        moduli,
        ..Default::default()
    };
    static_moduli(sys, &opts).unwrap()
}

#[test]
fn conjugate_gradients_give_the_cholesky_moduli() {
    // The error of Xi^T H^+ Xi is the energy norm of the error of u, quadratic in the
    // residual (iterative's doc): at rtol 1e-10 the moduli agree with the Cholesky's to
    // round-off. Tolerance 1e-8 relative, far above round-off and far below any physics.
    let cg = LinearSolver::Cg {
        rtol: 1e-10,
        max_iter: 100_000,
    };
    for (name, mut sys) in test_states() {
        let d = moduli_by(&mut sys, LinearSolver::Direct, Moduli::Both);
        let c = moduli_by(&mut sys, cg, Moduli::Both);
        eprintln!(
            "{name}: direct G = {:.10e} B = {:.10e} ({}); cg G = {:.10e} B = {:.10e}, {} \
             products, backward error {:.1e}, pd {}",
            d.g, d.b, d.solver, c.g, c.b, c.iterations, c.residual, c.positive_definite
        );
        assert_eq!(c.solver, "cg");
        assert!(c.iterations > 0 && c.residual < 1e-8, "{name}");
        for (what, a, b) in [("G", c.g, d.g), ("B", c.b, d.b)] {
            assert!(
                (a - b).abs() < 1e-8 * b.abs(),
                "{name}: {what} by CG {a} against the Cholesky's {b}"
            );
        }
        assert_eq!(
            c.g_affine, d.g_affine,
            "{name}: the affine part needs no solve"
        );
        // an indefinite Hessian is seen by both (the sheared state's may be either)
        if d.solver == "cholesky" {
            assert!(c.positive_definite, "{name}: CG met negative curvature");
        }
        // one modulus asked, one solve: the other is not computed, the asked one unchanged
        let b = moduli_by(&mut sys, cg, Moduli::Bulk);
        assert!(b.g.is_nan() && b.g_affine.is_nan(), "{name}");
        assert_eq!(b.b, c.b, "{name}: the B-only solve is the same solve");
        assert!(b.iterations < c.iterations, "{name}: one solve, not two");
        let g = moduli_by(&mut sys, LinearSolver::Direct, Moduli::Shear);
        assert!(g.b.is_nan() && g.g == d.g, "{name}");
    }
}

#[test]
fn auto_uses_the_cholesky_below_its_limit() {
    let (_, mut sys) = test_states().remove(0);
    let a = moduli_by(&mut sys, LinearSolver::Auto, Moduli::Both);
    let d = moduli_by(&mut sys, LinearSolver::Direct, Moduli::Both);
    assert_eq!((a.solver, a.g, a.b), (d.solver, d.g, d.b));
    assert_eq!(
        LinearSolver::Auto.resolve(linear::AUTO_DIRECT_MAX_KEPT + 1),
        LinearSolver::Cg {
            rtol: linear::CG_RTOL,
            max_iter: linear::CG_MAX_ITER
        }
    );
}

#[test]
fn conjugate_gradients_that_cannot_converge_say_so() {
    // Too few iterations for the residual asked: an error naming the limit, not a number.
    let (_, mut sys) = test_states().remove(0);
    let opts = LinearOpts {
        solver: LinearSolver::Cg {
            rtol: 1e-12,
            max_iter: 5,
        },
        ..Default::default()
    };
    let e = static_moduli(&mut sys, &opts).unwrap_err().to_string();
    assert!(
        e.contains("did not reach") && e.contains("in 5 products"),
        "{e}"
    );
}

#[test]
fn loss_modulus_is_never_negative() {
    // Mean dissipated power = omega gamma_0^2 G'' / 2 = time average of u'^T C u' >= 0:
    // G'' >= 0 for any H, including the indefinite one of the non-equilibrium state.
    let omegas = [1e-4, 1e-3, 1e-2, 0.1, 0.5, 1.0, 3.0, 10.0];
    for (name, mut sys) in test_states() {
        let r = shear_response(&mut sys, &omegas, &LinearOpts::default()).unwrap();
        for c in &r {
            assert!(c.loss >= 0.0, "{name}: G''({}) = {}", c.omega, c.loss);
            assert!(c.residual < 1e-8, "{name}: residual {}", c.residual);
        }
    }
}

#[test]
fn rattler_removal_is_iterative() {
    // K5 (slots 0..5, four bonds each), slot 5 bonded to 0, 1, 2 and 6, slot 6 only to 5:
    // removing 6 (one bond) leaves 5 with three, so 5 goes in the second pass; K5 stays.
    let bond = |i: u32, j: u32| linear::Bond {
        i,
        j,
        r: Vec3::new(1.0, 0.0, 0.0),
        f: 0.0,
        k: 1.0,
        contact: true,
    };
    let mut bonds = Vec::new();
    for i in 0..5 {
        for j in i + 1..5 {
            bonds.push(bond(i, j));
        }
    }
    bonds.extend([bond(0, 5), bond(1, 5), bond(2, 5), bond(5, 6)]);
    let net = Network {
        n: 7,
        bonds,
        mass: vec![1.0; 7],
        volume: 1.0,
        xi_n: 1.0,
    };
    let removed = net.rattlers(4, false);
    assert_eq!(removed, [false, false, false, false, false, true, true]);
    assert_eq!(net.without(&removed).bonds.len(), 10);
    assert!(net.rattlers(1, false).iter().all(|&r| !r));
}

#[test]
fn a_particle_is_a_rattler_when_its_bonds_cannot_hold_it() {
    // particle 0 between 1 and 2 on the x axis; 1 and 2 are pinned by a stiff cage of
    // their own (three orthogonal bonds each to particles 3..8, which the test keeps)
    let bond = |i: u32, j: u32, r: Vec3, f: f64, k: f64| linear::Bond {
        i,
        j,
        r,
        f,
        k,
        contact: f >= 0.0,
    };
    let cage = |p: u32, first: u32| {
        [Vec3::x(), Vec3::y(), Vec3::z()]
            .into_iter()
            .enumerate()
            .map(move |(m, e)| bond(p, first + m as u32, e, 0.0, 1.0))
    };
    let network = |f: f64, k: f64| {
        let mut bonds = vec![
            bond(0, 1, Vec3::new(-1.0, 0.0, 0.0), f, k),
            bond(0, 2, Vec3::new(1.0, 0.0, 0.0), f, k),
        ];
        bonds.extend(cage(1, 3));
        bonds.extend(cage(2, 6));
        Network {
            n: 9,
            bonds,
            mass: vec![1.0; 9],
            volume: 1.0,
            xi_n: 1.0,
        }
    };
    // two bridges in line, in tension (F < 0): held transversally by the tension term,
    // along the line by their stiffness, like a bead on a taut string
    let taut = network(-0.05, 1.0);
    assert!(
        !taut.rattlers(1, true)[0],
        "a particle on a taut string is held"
    );
    assert!(
        taut.rattlers(4, false)[0],
        "a count of bonds calls it a rattler"
    );
    // the same two contacts unloaded: nothing holds it transversally
    assert!(network(0.0, 1.0).rattlers(1, true)[0]);
    // compressed (F > 0): the transverse term destabilises it
    assert!(network(0.05, 1.0).rattlers(1, true)[0]);
}

// ---------------------------------------------------------------- time domain

#[test]
fn frequency_domain_matches_the_oscillatory_protocol() {
    // Dry jammed state, N = 256, phi = 0.68; gamma_0 = 1e-6 (nonlinearity ~ gamma_0 / the
    // smallest overlap, and no contact opens or closes: checked below), omega = 0.1 and
    // 0.05. The drive starts at rest, so the transient of the slowest relaxation mode must
    // decay before the last cycle: 30 and 20 cycles (t = 1885 and 2513). dt = 0.01:
    // integrator error O((omega_max dt)^2) ~ 1e-3 at omega_max ~ 3. Agreement required
    // within 1% (the target of the linear-response method); the observed difference is
    // ~1e-7 relative.
    let state = jammed_state(256, 0.68, 2, 1e-12, 200_000).unwrap();
    for (omega, n_cyc) in [(0.1, 30), (0.05, 20)] {
        let mut sys = state.clone();
        sys.evaluate_committed(EvalOpts::STATIC).unwrap();
        let lin = shear_response(
            &mut sys,
            &[omega],
            &LinearOpts {
                min_bonds: 1,
                local_stability: false,
                ..Default::default()
            },
        )
        .unwrap()[0];
        let lin_r = shear_response(&mut sys, &[omega], &LinearOpts::default()).unwrap()[0];
        let n_before = sys.contacts().unwrap().len();
        let spec = ShearSpec {
            gamma_0: 1e-6,
            omega,
            n_cyc,
            dt: 0.01,
            integrator: Integrator::Adams,
        };
        let res = oscillate(&mut sys, &spec, |_| {}).unwrap();
        let n_after = sys.contacts().unwrap().len();
        eprintln!(
            "omega {omega}: time domain G' = {:.6e} G'' = {:.6e}; frequency domain (all \
             bonded) G' = {:.6e} G'' = {:.6e}; (rattlers removed) G' = {:.6e} G'' = {:.6e}; \
             contacts {n_before} -> {n_after}",
            res.g, res.g_loss, lin.storage, lin.loss, lin_r.storage, lin_r.loss
        );
        assert_eq!(n_before, n_after, "a contact formed or broke");
        assert!(
            (res.g - lin.storage).abs() < 0.01 * lin.storage,
            "omega {omega}: G' time {} vs frequency {}",
            res.g,
            lin.storage
        );
        assert!(
            (res.g_loss - lin.loss).abs() < 0.01 * lin.loss,
            "omega {omega}: G'' time {} vs frequency {}",
            res.g_loss,
            lin.loss
        );
    }
}
