//! Tests of the observables (SPEC §3.4) against hand-built cases, brute-force oracles,
//! statistics of ideal gases and the analytic shear modulus of an FCC crystal.

mod common;

use common::fcc;
use std::f64::consts::PI;

use wetjam::engine::force::Contact;
use wetjam::engine::rng::Rng;
use wetjam::measure::observe::contacts::{contact_stats, rattlers};
use wetjam::measure::observe::curves::{bulk_modulus, inflections, mean_stderr, phi_c};
use wetjam::measure::observe::gr::pair_correlation;
use wetjam::measure::observe::modulus::{fcc_pressure, fcc_shear_modulus, fourier_moduli};
use wetjam::measure::observe::voronoi::{cell_volumes, reduced_volume_stats};
use wetjam::{ContactParams, Drive, Integrator, LeBox, Species, State, System, Vec3};

// ---------------------------------------------------------------- helpers

fn contact(i: u32, j: u32, f_static: f64) -> Contact {
    Contact {
        i,
        j,
        f_static,
        delta: 0.0,
        r: Vec3::new(1.0, 0.0, 0.0),
    }
}

fn random_positions(n: usize, l: f64, seed: u64) -> Vec<Vec3> {
    let mut rng = Rng::new(seed);
    (0..n)
        .map(|_| Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * l)
        .collect()
}

/// Shortest periodic image of `d` under Lees–Edwards shift `gamma L`, by search over the
/// image lattice `(nx L + ny gamma L, ny L, nz L)` (independent of `LeBox::min_image`).
fn brute_min_dist(d: Vec3, l: f64, gamma: f64) -> f64 {
    let mut best = f64::INFINITY;
    // images of positions up to 2 L outside the box under shifts up to 2.5 L
    for ny in -3..=3 {
        for nx in -10..=10 {
            for nz in -3..=3 {
                let (nx, ny, nz) = (nx as f64, ny as f64, nz as f64);
                let img = Vec3::new(nx * l + ny * gamma * l, ny * l, nz * l);
                best = best.min((d - img).norm());
            }
        }
    }
    best
}

// ---------------------------------------------------------------- contacts

/// A 4-regular core (the complete graph on 0..5) with one attractive bridge in it, and a
/// chain hanging off it: 5 touches the core three times and 6 once; 6 touches 5, 7, 8.
/// 6 has 3 contacts and goes first; then 5 drops to 3 and goes; 7, 8 (one contact) and 9
/// (none, its only pair has F_s = 0) are rattlers from the start.
fn peeling_chain() -> Vec<Contact> {
    let mut c = Vec::new();
    for i in 0..5 {
        for j in i + 1..5 {
            let f = if (i, j) == (0, 1) { -1e-3 } else { 0.01 };
            c.push(contact(i, j, f));
        }
    }
    for (i, j) in [(0, 5), (1, 5), (2, 5), (5, 6), (6, 8)] {
        c.push(contact(i, j, 0.02));
    }
    c.push(contact(6, 7, -2e-3));
    c.push(contact(3, 9, 0.0)); // no force: not a contact
    c
}

#[test]
fn rattlers_peel_off_a_chain_and_bridges_count_as_contacts() {
    let c = peeling_chain();
    let s = contact_stats(10, &c);
    assert_eq!(s.n_con, 16);
    assert_eq!((s.n_plus, s.n_minus), (14, 2));
    assert_eq!(s.z, 3.2);
    assert_eq!(s.n_rattlers, 5);
    // the 5 core particles keep their 10 contacts: 2 * 10 / 5
    assert_eq!(s.z_no_rattlers, 4.0);
    assert_eq!((s.psi_plus, s.psi_minus), (14.0 / 16.0, 2.0 / 16.0));
    let r = rattlers(10, &c);
    assert_eq!(
        r,
        [false, false, false, false, false, true, true, true, true, true]
    );

    // if the attractive core bridge did not count, 0 and 1 would have 3 contacts and the
    // whole core would peel off: the rule must see it
    let mut dry = c.clone();
    dry[0].f_static = 0.0;
    assert!(rattlers(10, &dry).iter().all(|&x| x));
    // order of the list does not matter
    let mut rev = c.clone();
    rev.reverse();
    rev.swap(2, 11);
    assert_eq!(contact_stats(10, &rev), s);
}

#[test]
fn enough_contacts_to_the_core_save_the_chain() {
    // 6 also touches 2, 3, 4: once 7 and 8 peel off it keeps 4 (2, 3, 4, 5), and so does 5
    let mut c = peeling_chain();
    for i in [2, 3, 4] {
        c.push(contact(i, 6, 0.01));
    }
    let s = contact_stats(10, &c);
    assert_eq!(s.n_con, 19);
    assert_eq!(s.n_rattlers, 3); // 7, 8, 9
                                 // among 0..=6: 10 core + 4 of particle 5 + 3 more of 6 = 17 contacts, over 7 particles
    assert_eq!(s.z_no_rattlers, 2.0 * 17.0 / 7.0);
    // two contacts to the core are not enough: after 7, 8 go, 6 has 3
    let mut c = peeling_chain();
    for i in [3, 4] {
        c.push(contact(i, 6, 0.01));
    }
    assert_eq!(contact_stats(10, &c).n_rattlers, 5);
}

#[test]
fn no_contacts_gives_zeros_not_nan() {
    let s = contact_stats(3, &[]);
    assert_eq!((s.n_con, s.n_rattlers), (0, 3));
    assert_eq!(
        (s.z, s.z_no_rattlers, s.psi_plus, s.psi_minus),
        (0.0, 0.0, 0.0, 0.0)
    );
}

/// An FCC crystal with every nearest-neighbour bond overlapped, built as a `System`.
fn fcc_system(r0: f64, xi_n: f64) -> System {
    let a = 2f64.sqrt() * r0;
    let l = 3.0 * a;
    let pos = fcc(3, a, Vec3::new(0.1, 0.2, 0.3) * a);
    let state = State::new(pos, LeBox::cubic(l), Species::sphere(1.0)).unwrap();
    let params = ContactParams {
        xi_n,
        ..Default::default()
    };
    System::new(state, params, 0.15).unwrap()
}

#[test]
fn fcc_contact_list_has_twelve_contacts_per_particle_and_no_rattlers() {
    let mut sys = fcc_system(0.98, 0.1);
    sys.evaluate_committed(wetjam::EvalOpts::STATIC).unwrap();
    let c = sys.contacts().unwrap();
    let s = contact_stats(sys.n(), &c);
    assert_eq!(s.n_con, 108 * 6);
    assert_eq!((s.z, s.z_no_rattlers, s.n_rattlers), (12.0, 12.0, 0));
    assert_eq!((s.psi_plus, s.psi_minus), (1.0, 0.0));
}

// ---------------------------------------------------------------- g(r)

#[test]
fn pair_counts_match_brute_force_at_any_strain() {
    let l = 7.0;
    for (seed, gamma) in [
        (1, 0.0),
        (2, 0.137),
        (3, 0.5),
        (4, -1.37),
        (5, 2.0),
        (6, 0.93),
    ] {
        let mut pos = random_positions(300, l, seed);
        // a few particles outside the primary box (images): the result must not change
        pos[0].y += l;
        pos[1].x -= 2.0 * l;
        pos[2].z += l;
        let bx = LeBox {
            l,
            gamma,
            gammadot: 0.0,
        };
        let mut dist = Vec::new();
        for i in 0..pos.len() {
            for j in 0..pos.len() {
                if i != j {
                    dist.push(brute_min_dist(pos[i] - pos[j], l, gamma));
                }
            }
        }
        for (r_max, n_bins) in [(3.4, 34), (1.0, 10), (2.3, 7)] {
            let gr = pair_correlation(&pos, &bx, r_max, n_bins).unwrap();
            let dr = r_max / n_bins as f64;
            let mut brute = vec![0u64; n_bins];
            for &r in dist.iter().filter(|&&r| r < r_max) {
                brute[(r / dr) as usize] += 1;
            }
            assert_eq!(gr.counts, brute, "gamma {gamma} r_max {r_max}");
            assert!(
                brute.iter().sum::<u64>() > 1000,
                "the test must count pairs"
            );
            // normalisation of SPEC §3.4, bin by bin
            let n = pos.len() as f64;
            for (k, &c) in brute.iter().enumerate() {
                let shell = 4.0 * PI / 3.0 * (gr.r_hi[k].powi(3) - gr.r_lo[k].powi(3));
                let g = l.powi(3) / (n * n) * c as f64 / shell;
                assert!((gr.g[k] - g).abs() <= 1e-12 * g.max(1.0));
            }
        }
    }
}

#[test]
fn ideal_gas_has_g_of_n_minus_one_over_n_within_its_statistical_error() {
    // For independent uniform points the indicator of "pair (i,j) in shell k" has no
    // covariance between different pairs, so the unordered count in shell k is a sum of
    // M = N(N-1)/2 uncorrelated Bernoulli(p_k = V_k / L^3) variables: the relative error of
    // g_k is 1/sqrt(M p_k (1 - p_k)) and its mean is (N-1)/N with the N^2 normalisation.
    let (n, l) = (4000, 20.0);
    for (seed, gamma) in [(11, 0.0), (12, 0.31)] {
        let pos = random_positions(n, l, seed);
        let bx = LeBox {
            l,
            gamma,
            gammadot: 0.0,
        };
        let gr = pair_correlation(&pos, &bx, 6.0, 24).unwrap();
        let expect = (n as f64 - 1.0) / n as f64;
        let m = n as f64 * (n as f64 - 1.0) / 2.0;
        let mut chi2 = 0.0;
        for k in 0..gr.g.len() {
            let p = 4.0 * PI / 3.0 * (gr.r_hi[k].powi(3) - gr.r_lo[k].powi(3)) / l.powi(3);
            let sigma = expect / (m * p * (1.0 - p)).sqrt();
            let z = (gr.g[k] - expect) / sigma;
            assert!(
                z.abs() < 4.0,
                "bin {k}: g = {} is {z:.1} sigma off",
                gr.g[k]
            );
            chi2 += z * z;
        }
        // chi^2 with 24 degrees of freedom: mean 24, sd 7; 3 sd either side
        assert!((3.0..45.0).contains(&chi2), "chi2 = {chi2}");
    }
}

#[test]
fn fcc_lattice_has_its_neighbour_shells_in_the_right_bins() {
    // shells of an FCC lattice: 12 at a/sqrt2, 6 at a, 24 at a sqrt(3/2); at strain 1 the
    // Lees-Edwards box is the same lattice, so nothing may change (a puts every shell at
    // least 0.05 bin widths from a bin edge)
    let a = 1.433;
    let pos = fcc(3, a, Vec3::new(0.05, 0.1, 0.15));
    for gamma in [0.0, 1.0] {
        let bx = LeBox {
            l: 3.0 * a,
            gamma,
            gammadot: 0.0,
        };
        let gr = pair_correlation(&pos, &bx, 1.8, 180).unwrap();
        let bin = |r: f64| (r / 0.01) as usize;
        let mut expect = vec![0u64; 180];
        for (r, z) in [(a / 2f64.sqrt(), 12), (a, 6), (a * 1.5f64.sqrt(), 24)] {
            expect[bin(r)] += 108 * z;
        }
        assert_eq!(gr.counts, expect, "gamma {gamma}");
    }
}

#[test]
fn gr_rejects_r_max_beyond_half_the_box() {
    let pos = random_positions(10, 4.0, 1);
    let bx = LeBox::cubic(4.0);
    let e = pair_correlation(&pos, &bx, 2.0, 10).unwrap_err();
    assert_eq!(
        e.to_string(),
        "invalid parameter `r_max` = 2: allowed range is 0 < r_max < L/2"
    );
    assert_eq!(
        pair_correlation(&pos, &bx, 1.0, 0).unwrap_err().name,
        "n_bins"
    );
    assert_eq!(
        pair_correlation(&pos[..1], &bx, 1.0, 5).unwrap_err().name,
        "N"
    );
}

// ---------------------------------------------------------------- Voronoi

#[test]
fn voronoi_volumes_tile_the_box() {
    let l = 6.0;
    let mut pos = random_positions(200, l, 21);
    pos[3] += Vec3::new(l, -l, 2.0 * l); // an image: wrapped
    for gamma in [0.0, 2.0, -1.0 + 1e-12] {
        let bx = LeBox {
            l,
            gamma,
            gammadot: 0.0,
        };
        let v = cell_volumes(&pos, &bx).unwrap();
        assert_eq!(v.len(), 200);
        let sum: f64 = v.iter().sum();
        assert!((sum - l.powi(3)).abs() < 1e-9 * l.powi(3), "sum {sum}");
        assert!(v.iter().all(|&x| x > 0.0));
    }
}

#[test]
fn lattices_have_equal_cells_of_the_known_volume() {
    // simple cubic: cubes a^3; one lattice with sites on the box faces (degenerate)
    let a = 1.3;
    for origin in [Vec3::zeros(), Vec3::new(0.2, 0.45, 0.7)] {
        let mut pos = Vec::new();
        for ix in 0..4 {
            for iy in 0..4 {
                for iz in 0..4 {
                    pos.push(Vec3::new(ix as f64, iy as f64, iz as f64) * a + origin);
                }
            }
        }
        let v = cell_volumes(&pos, &LeBox::cubic(4.0 * a)).unwrap();
        for x in &v {
            assert!((x - a.powi(3)).abs() < 1e-9 * a.powi(3), "SC cell {x}");
        }
    }
    // FCC: rhombic dodecahedra of a^3 / 4
    let a = 1.4;
    let pos = fcc(3, a, Vec3::new(0.05, 0.1, 0.15));
    let v = cell_volumes(&pos, &LeBox::cubic(3.0 * a)).unwrap();
    assert_eq!(v.len(), 108);
    for x in &v {
        assert!(
            (x - a.powi(3) / 4.0).abs() < 1e-9 * a.powi(3),
            "FCC cell {x}"
        );
    }
    let st = reduced_volume_stats(&v, 3.0 * a, 5).unwrap();
    assert!((st.mean - 1.0).abs() < 1e-12 && st.var < 1e-18);
}

#[test]
fn voronoi_volumes_match_monte_carlo_nearest_site_assignment() {
    // Oracle: M uniform points, each assigned to its nearest site over the 27 periodic
    // images; the fraction of points of site i estimates V_i / L^3 with binomial error
    // sqrt(p (1 - p) / M). 4.5 sigma per cell over 12 cells: a false alarm has odds ~1e-4.
    let (n, l, m) = (12, 2.5, 400_000);
    let pos = random_positions(n, l, 31);
    let v = cell_volumes(&pos, &LeBox::cubic(l)).unwrap();
    let mut rng = Rng::new(32);
    let mut hits = vec![0u64; n];
    for _ in 0..m {
        let q = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * l;
        let nearest = (0..n)
            .map(|i| {
                // nearest image in an unstrained cubic box: round each component
                let d = (q - pos[i]).map(|c| c - (c / l).round() * l);
                (d.norm(), i)
            })
            .fold((f64::INFINITY, 0), |a, b| if b.0 < a.0 { b } else { a })
            .1;
        hits[nearest] += 1;
    }
    for i in 0..n {
        let p = hits[i] as f64 / m as f64;
        let sigma = (p * (1.0 - p) / m as f64).sqrt() * l.powi(3);
        let diff = v[i] - p * l.powi(3);
        assert!(
            diff.abs() < 4.5 * sigma,
            "cell {i}: {} vs MC {}",
            v[i],
            p * l.powi(3)
        );
    }
}

#[test]
fn voronoi_rejects_a_strained_box() {
    let pos = random_positions(20, 3.0, 1);
    let bx = LeBox {
        l: 3.0,
        gamma: 1e-4,
        gammadot: 0.0,
    };
    let e = cell_volumes(&pos, &bx).unwrap_err();
    assert_eq!(e.name, "gamma");
    assert!(e.to_string().contains("integer strain"), "{e}");
}

#[test]
fn reduced_volume_statistics_by_hand() {
    // L^3 = 8, N = 4: V* = V / 2 = [0.5, 1, 1.5, 1]
    let st = reduced_volume_stats(&[1.0, 2.0, 3.0, 2.0], 2.0, 2).unwrap();
    assert_eq!(st.mean, 1.0);
    assert_eq!(st.var, 0.125);
    assert_eq!(st.v_star_bin_centres, vec![0.75, 1.25]);
    assert_eq!(st.pdf, vec![0.5, 1.5]);
    assert_eq!(
        reduced_volume_stats(&[1.0], 2.0, 0).unwrap_err().name,
        "n_bins"
    );
}

// ---------------------------------------------------------------- moduli

fn synthetic(t: &[f64], omega: f64, t0: f64, g: (f64, f64, f64, f64)) -> Vec<f64> {
    let (gamma_0, gs, gl, c) = g;
    t.iter()
        .map(|&t| {
            let ph = omega * (t - t0);
            gamma_0 * (gs * ph.sin() + gl * ph.cos()) + c
        })
        .collect()
}

#[test]
fn fourier_moduli_recover_a_synthetic_response() {
    let (omega, t0, gamma_0) = (0.37, 1.3, 1e-5);
    let (gs, gl, c) = (0.7, 0.05, 3e-3); // offset 400 times the oscillation amplitude
    let period = 2.0 * PI / omega;
    // uniform samples over exactly one period: the trapezoid rule is exact for harmonics
    // below Nyquist, so only round-off remains (~1e-16 c T sqrt(n) / (gamma_0 pi/omega))
    let n = 1000;
    let t: Vec<f64> = (0..=n)
        .map(|k| 5.0 + period * k as f64 / n as f64)
        .collect();
    let s = synthetic(&t, omega, t0, (gamma_0, gs, gl, c));
    let (g1, g2) = fourier_moduli(&t, &s, omega, gamma_0, t0).unwrap();
    assert!(
        (g1 - gs).abs() < 1e-9 && (g2 - gl).abs() < 1e-9,
        "{g1} {g2}"
    );

    // jittered spacing and a last sample past the period end (linear interpolation there):
    // trapezoid error <= T h^2 max|f''| / 12 per projection; with f = sigma sin or cos,
    // max|f''| <= omega^2 (|c| + 3 gamma_0 (|G'| + |G''|)), scaled by omega / (pi gamma_0)
    let mut rng = Rng::new(41);
    let mut t = vec![5.0];
    while *t.last().unwrap() < 5.0 + period {
        let last = *t.last().unwrap();
        t.push(last + period / n as f64 * (0.5 + rng.uniform()));
    }
    let h: f64 = 1.5 * period / n as f64;
    let s = synthetic(&t, omega, t0, (gamma_0, gs, gl, c));
    let (g1, g2) = fourier_moduli(&t, &s, omega, gamma_0, t0).unwrap();
    let f2 = omega * omega * (c + 3.0 * gamma_0 * (gs + gl));
    let bound = period * h * h * f2 / 12.0 * omega / (PI * gamma_0);
    assert!(bound < 0.01, "the test needs a tight bound: {bound}");
    assert!(
        (g1 - gs).abs() < bound && (g2 - gl).abs() < bound,
        "{g1} {g2} > {bound}"
    );
}

#[test]
fn fourier_moduli_reject_a_partial_cycle() {
    let omega = 1.0;
    let period = 2.0 * PI;
    let short: Vec<f64> = (0..=99).map(|k| period * k as f64 / 100.0).collect();
    let s = vec![0.0; short.len()];
    let e = fourier_moduli(&short, &s, omega, 1e-5, 0.0).unwrap_err();
    assert_eq!(e.name, "t");
    // two intervals beyond the end
    let long: Vec<f64> = (0..=102).map(|k| period * k as f64 / 100.0).collect();
    let s = vec![0.0; long.len()];
    assert_eq!(
        fourier_moduli(&long, &s, omega, 1e-5, 0.0)
            .unwrap_err()
            .name,
        "t"
    );
    // ending on the period end, or with the last interval straddling it, is fine
    assert!(fourier_moduli(&long[..101], &s[..101], omega, 1e-5, 0.0).is_ok());
    let straddle: Vec<f64> = (0..=100).map(|k| period * k as f64 / 99.5).collect();
    assert!(fourier_moduli(&straddle, &s[..101], omega, 1e-5, 0.0).is_ok());
    assert_eq!(
        fourier_moduli(&long, &s[1..], omega, 1e-5, 0.0)
            .unwrap_err()
            .name,
        "sigma_xy"
    );
    assert_eq!(
        fourier_moduli(&long, &s, 0.0, 1e-5, 0.0).unwrap_err().name,
        "omega"
    );
}

#[test]
fn dry_fcc_crystal_has_the_born_shear_modulus_with_pre_stress() {
    // Quasi-static oscillatory shear of a crystal compressed to r0 = 0.98 d. Expected
    // errors: nonlinearity O(gamma_0^2) = 1e-12 (sigma_xy(gamma) is odd in gamma by the
    // mirror x -> -x of the crystal); integrator and quadrature O((omega dt)^2) = 1e-8;
    // inertia none at leading order, since the affine motion is an exact solution and by
    // inversion symmetry no force excites non-affine modes (were they excited, the lowest,
    // at omega_min ~ 2 pi c / L ~ 1, would add O((omega / omega_min)^2) = 1e-4). The
    // tolerance 1e-5 is 1000x the largest expected error and 6000x below the pre-stress
    // term (6% of G), so dropping that term, or any non-affine relaxation, fails the test.
    let (r0, xi_n) = (0.98, 0.1);
    let mut sys = fcc_system(r0, xi_n);
    let vol = sys.state.bx.volume();
    let m0 = sys.evaluate(wetjam::EvalOpts::STATIC_MEASURE).unwrap();
    let p_exact = fcc_pressure(r0, 1.0, 1.0);
    assert!((m0.pressure(vol) - p_exact).abs() < 1e-12 * p_exact);

    let (gamma_0, omega) = (1e-6, 0.01);
    let period = 2.0 * PI / omega;
    let steps = 62_832; // dt ~ 0.01 dividing the period
    let dt = period / steps as f64;
    let drive = Drive::Oscillatory {
        gamma_0,
        omega,
        t0: 0.0,
    };
    sys.run(Integrator::Adams, dt, &drive, steps).unwrap();
    let (mut t, mut s) = (Vec::new(), Vec::new());
    for _ in 0..=steps {
        let time = sys.state.time;
        let m = sys
            .step(Integrator::Adams, dt, &drive, true)
            .unwrap()
            .unwrap();
        t.push(time);
        s.push(m.sigma_xy(vol));
    }
    let (g1, g2) = fourier_moduli(&t, &s, omega, gamma_0, 0.0).unwrap();
    let g_exact = fcc_shear_modulus(r0, 1.0, 1.0);
    let g_no_prestress = 2f64.sqrt() / (2.0 * r0);
    assert!((g_no_prestress - g_exact) / g_exact > 0.05);
    assert!(
        (g1 - g_exact).abs() < 1e-5 * g_exact,
        "G' = {g1}, analytic {g_exact}"
    );
    // loss modulus of the affine flow: F_d = -xi_n gammadot r_y n_x on each bond, so
    // sigma_xy gains xi_n gammadot r0^2 (N/V) sum_b n_x^2 n_y^2 / N = xi_n gammadot sqrt2/(2 r0)
    let g2_exact = omega * xi_n * 2f64.sqrt() / (2.0 * r0);
    assert!(
        (g2 - g2_exact).abs() < 1e-5 * g2_exact,
        "G'' = {g2}, analytic {g2_exact}"
    );
}

// ---------------------------------------------------------------- curves

#[test]
fn phi_c_is_the_lowest_sampled_fraction_above_threshold() {
    let phi = [0.63, 0.60, 0.61, 0.62, 0.64];
    let g = [2e-3, 0.0, 5e-5, 2e-4, 1e-2];
    assert_eq!(phi_c(&phi, &g, 1e-4), Some(0.62));
    assert_eq!(phi_c(&phi, &g, 1.0), None);
    // strictly greater: equal to the threshold does not count
    assert_eq!(phi_c(&[0.6, 0.7], &[1e-4, 1e-3], 1e-4), Some(0.7));
}

#[test]
fn bulk_modulus_is_exact_for_quadratic_pressure_on_a_nonuniform_grid() {
    let phi = [0.64, 0.641, 0.6435, 0.644, 0.6475, 0.65, 0.6502];
    let (a, b, c) = (-3.0, 2.0, 7.5);
    let p: Vec<f64> = phi.iter().map(|x| a + b * x + c * x * x).collect();
    let bm = bulk_modulus(&phi, &p).unwrap();
    for (x, bx) in phi.iter().zip(&bm) {
        let exact = x * (b + 2.0 * c * x);
        assert!(
            (bx - exact).abs() < 1e-9 * exact.abs(),
            "{x}: {bx} vs {exact}"
        );
    }
    let two = bulk_modulus(&[0.6, 0.7], &[1.0, 2.0]).unwrap();
    assert!((two[0] - 6.0).abs() < 1e-12 && (two[1] - 7.0).abs() < 1e-12);
    assert_eq!(
        bulk_modulus(&[0.6, 0.6], &[1.0, 2.0]).unwrap_err().name,
        "phi"
    );
    assert_eq!(bulk_modulus(&[0.6], &[1.0]).unwrap_err().name, "phi");
}

fn grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
        .collect()
}

fn noisy(y: impl Fn(f64) -> f64, phi: &[f64], sigma: f64, seed: u64) -> Vec<f64> {
    let mut rng = Rng::new(seed);
    phi.iter().map(|&x| y(x) + sigma * rng.normal()).collect()
}

/// Zeros of `f` on `[lo, hi]` by a fine scan and bisection.
fn zeros(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> Vec<f64> {
    let xs = grid(lo, hi, 20_001);
    let mut out = Vec::new();
    for w in xs.windows(2) {
        let (mut a, mut b) = (w[0], w[1]);
        if (f(a) >= 0.0) == (f(b) >= 0.0) {
            continue;
        }
        for _ in 0..60 {
            let m = 0.5 * (a + b);
            if (f(a) >= 0.0) == (f(m) >= 0.0) {
                a = m;
            } else {
                b = m;
            }
        }
        out.push(0.5 * (a + b));
    }
    out
}

#[test]
fn a_noise_free_cubic_has_its_inflection_exactly() {
    // a local cubic fit reproduces a cubic: y'' is exact and linear, so is its zero
    let phi = grid(0.58, 0.70, 61);
    let y: Vec<f64> = phi
        .iter()
        .map(|x| 3.0 + (x - 0.6317).powi(3) - 0.2 * x)
        .collect();
    let p = inflections(&phi, &y, 0.006).unwrap();
    assert_eq!(p.len(), 1, "{p:?}");
    assert!((p[0] - 0.6317).abs() < 1e-9, "{p:?}");
}

#[test]
fn a_square_root_law_has_no_inflection_under_noise() {
    // G ~ (phi - phi_c)^(1/2) (dry, O'Hern et al.): y'' < 0 everywhere
    let phi = grid(0.645, 0.72, 76);
    for seed in 0..10 {
        let y = noisy(|x| 0.8 * (x - 0.64f64).sqrt(), &phi, 2e-3, seed);
        let p = inflections(&phi, &y, 0.005).unwrap();
        assert!(p.is_empty(), "seed {seed}: {p:?}");
    }
}

#[test]
fn pure_noise_has_no_inflection() {
    let phi = grid(0.60, 0.70, 101);
    let mut found = 0;
    for seed in 100..120 {
        let y = noisy(|x| 0.1 + 0.5 * x, &phi, 1e-3, seed);
        found += inflections(&phi, &y, 0.004).unwrap().len();
    }
    assert_eq!(found, 0);
}

#[test]
fn a_sigmoid_plus_ramp_has_two_inflections_where_y2_changes_sign() {
    // y = A tanh((phi - phi1)/w1) + B w2 softplus((phi - phi2)/w2): the sigmoid's inflection
    // near phi1, and one between phi1 and phi2 where the sigmoid's negative curvature gives
    // way to the ramp's bend (the wet G(phi) of the paper has this shape)
    let (a, p1, w1, b, p2, w2) = (0.5, 0.63, 0.01, 20.0, 0.665, 0.01);
    let y = move |x: f64| {
        let u2: f64 = (x - p2) / w2;
        a * ((x - p1) / w1).tanh() + b * w2 * (1.0 + u2.exp()).ln()
    };
    let y2 = move |x: f64| {
        let (t, u2) = (((x - p1) / w1).tanh(), (x - p2) / w2);
        let sig = 1.0 / (1.0 + (-u2).exp());
        -2.0 * a / (w1 * w1) * t * (1.0 - t * t) + b / w2 * sig * (1.0 - sig)
    };
    let truth = zeros(y2, 0.60, 0.70);
    assert_eq!(truth.len(), 2, "{truth:?}");
    let phi = grid(0.60, 0.70, 101);
    let h = 0.004;
    for seed in 0..10 {
        let yy = noisy(y, &phi, 1e-3, seed);
        let p = inflections(&phi, &yy, h).unwrap();
        assert_eq!(p.len(), 2, "seed {seed}: {p:?} vs {truth:?}");
        for (found, exact) in p.iter().zip(&truth) {
            // the fit sees y'' averaged over about one bandwidth, which is its resolution
            // (the upper zero, where y'' is skewed, comes out ~h/3 high without noise)
            assert!((found - exact).abs() < h, "seed {seed}: {p:?} vs {truth:?}");
        }
    }
}

#[test]
fn inflections_reject_a_bandwidth_below_the_spacing() {
    let phi = grid(0.6, 0.7, 11);
    let y = phi.clone();
    let e = inflections(&phi, &y, 0.005).unwrap_err();
    assert_eq!(e.name, "bandwidth");
}

#[test]
fn mean_and_standard_error_over_seeds() {
    let (m, e) = mean_stderr(&[1.0, 2.0, 3.0, 4.0]);
    assert_eq!(m, 2.5);
    // s^2 = 5/3, stderr = sqrt(5/12)
    assert!((e - (5.0f64 / 12.0).sqrt()).abs() < 1e-15);
    let (m, e) = mean_stderr(&[7.0]);
    assert!(m == 7.0 && e.is_nan());
}

#[test]
fn the_resolved_part_of_a_grid_starts_where_every_spacing_is_within_the_bandwidth() {
    use wetjam::measure::observe::curves::resolved_from;
    // coarse below 0.52 (0.02 apart), 0.005 apart above: a bandwidth of 0.015 resolves
    // from 0.52 on, whatever state below it the fit was asked to start from
    let mut phi = vec![0.46, 0.48, 0.50, 0.52];
    phi.extend((1..=36).map(|k| 0.52 + 0.005 * k as f64));
    assert_eq!(resolved_from(&phi, 0, 0.015), 3);
    assert_eq!(resolved_from(&phi, 1, 0.015), 3);
    assert_eq!(resolved_from(&phi, 10, 0.015), 10);
    assert_eq!(resolved_from(&phi, 0, 0.02), 0);
    // and the fit on that part runs (it would refuse the whole grid)
    let y: Vec<f64> = phi.iter().map(|x| (x - 0.5f64).max(0.0).sqrt()).collect();
    assert!(inflections(&phi, &y, 0.015).is_err());
    let k = resolved_from(&phi, 0, 0.015);
    assert!(inflections(&phi[k..], &y[k..], 0.015).is_ok());
}
