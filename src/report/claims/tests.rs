//! The statements on synthetic runs with known answers.

use super::*;
use crate::engine::params::{ContactParams, Convention};
use crate::engine::rng::Rng;
use crate::io::table::f;
use crate::measure::observe::curves::mean_stderr;

// ----- helpers: synthetic runs with known answers

fn grid(a: f64, b: f64, step: f64) -> Vec<f64> {
    let n = ((b - a) / step).round() as usize;
    (0..=n)
        .map(|k| ((a + k as f64 * step) * 1e9).round() / 1e9)
        .collect()
}

/// A deterministic standard normal per (seed, phi, salt).
fn noise(seed: u64, phi: f64, salt: u64) -> f64 {
    let mut r = Rng::new(
        seed.wrapping_mul(1_000_003)
            ^ ((phi * 1e6).round() as u64).wrapping_mul(7919)
            ^ salt.wrapping_mul(104_729),
    );
    r.normal()
}

type Model = dyn Fn(f64, u64, f64) -> Vec<(&'static str, f64)>;

fn run(gammas: &[f64], seeds: &[u64], phi: &[f64], f: &Model) -> RunData {
    let mut rows = Vec::new();
    for &gs in gammas {
        for &s in seeds {
            for &p in phi {
                let vals = f(gs, s, p)
                    .into_iter()
                    .map(|(k, v)| (k.to_string(), v))
                    .collect();
                rows.push((gs, s, p, vals));
            }
        }
    }
    RunData::from_rows(&rows, 1e-4, 0.01, ContactParams::default())
}

fn claim_of(d: &RunData, f: impl Fn(&Ctx) -> Claim) -> Claim {
    let boot = Boot::new(d.seeds.len(), 200, 7);
    let ctx = Ctx::new(d, &boot);
    f(&ctx)
}

/// Dry-like shear modulus: `0.3 sqrt(phi − pc + 0.005)` from the state below `pc` (where
/// it is 0), concave throughout: no inflection.
fn g_sqrt(phi: f64, pc: f64) -> f64 {
    0.3 * (phi - pc + 0.005).max(0.0).sqrt()
}

/// Wet-like shear modulus with `G'' ∝ (phi − a)(phi − b)`, `a = pc + 0.015`: inflections at
/// `a` and `b`; 0 from the state below `pc` down.
fn g_two(phi: f64, pc: f64, b: f64) -> f64 {
    let x0 = pc - 0.005;
    if phi <= x0 {
        return 0.0;
    }
    let (u, a, bb) = (phi - x0, pc + 0.015 - x0, b - x0);
    let p4 = u.powi(4) / 12.0 - (a + bb) * u.powi(3) / 6.0 + a * bb * u * u / 2.0;
    0.5 * u + 1e4 * p4
}

fn seeds4() -> Vec<u64> {
    vec![1, 2, 3, 4]
}

// ----- statistics

#[test]
fn percentile_interpolates_between_order_statistics() {
    let v = [1.0, 2.0, 3.0, 4.0, 5.0];
    assert_eq!(percentile(&v, 0.0), 1.0);
    assert_eq!(percentile(&v, 1.0), 5.0);
    assert_eq!(percentile(&v, 0.5), 3.0);
    assert!((percentile(&v, 0.1) - 1.4).abs() < 1e-12);
    assert!(percentile(&[], 0.5).is_nan());
}

#[test]
fn bootstrap_of_a_mean_matches_the_analytic_spread_and_is_deterministic() {
    // 50 "seeds" from N(5, 2): the bootstrap distribution of the mean has standard
    // deviation s sqrt((n-1)/n) / sqrt(n), and its 16/84 % percentiles sit one such
    // deviation either side of the sample mean
    let n = 50;
    let x: Vec<f64> = (0..n)
        .map(|k| 5.0 + 2.0 * noise(k as u64, 0.5, 1))
        .collect();
    let (m, se) = mean_stderr(&x);
    let sd = se * ((n as f64 - 1.0) / n as f64).sqrt();
    let boot = Boot::new(n, 4000, 11);
    let iv = boot.interval(|w| weighted_mean(&x, w));
    assert_eq!(iv.point, m);
    assert!((iv.mean - m).abs() < 0.1 * sd, "{} vs {m}", iv.mean);
    assert!(((m - iv.p16) / sd - 1.0).abs() < 0.12, "{} {}", iv.p16, sd);
    assert!(((iv.p84 - m) / sd - 1.0).abs() < 0.12, "{} {}", iv.p84, sd);
    assert!(((iv.hi - iv.lo) / (2.0 * 1.96 * sd) - 1.0).abs() < 0.12);
    // deterministic for a fixed seed, different for another
    assert_eq!(Boot::new(n, 50, 11), Boot::new(n, 50, 11));
    assert_ne!(Boot::new(n, 50, 11), Boot::new(n, 50, 12));
    // every resample draws n seeds
    assert!(boot.samples.iter().all(|c| c.iter().sum::<usize>() == n));
}

#[test]
fn interval_and_share_verdicts() {
    let s = |v: &[f64]| v.iter().map(|x| Some(*x)).collect::<Vec<_>>();
    let inside = Interval::new(0.5, &s(&[0.45, 0.5, 0.55]));
    assert_eq!(inside.verdict_in(0.4, 0.6), Verdict::Reproduced);
    assert_eq!(inside.verdict_in(0.6, 1.0), Verdict::NotReproduced);
    assert_eq!(inside.verdict_in(0.5, 1.0), Verdict::NotResolved);
    assert_eq!(inside.verdict_outside(0.6, 1.0), Verdict::Reproduced);
    assert_eq!(inside.verdict_outside(0.4, 0.6), Verdict::NotReproduced);
    // undefined in more than 5 % of the resamples: no decision
    let mut gappy = s(&[0.5; 10]);
    gappy.push(None);
    assert_eq!(
        Interval::new(0.5, &gappy).verdict_in(0.0, 1.0),
        Verdict::NotResolved
    );
    // widening by a fit error
    assert_eq!(inside.widen(0.2).verdict_in(0.4, 0.6), Verdict::NotResolved);
    let yes = Share::new(Some(true), &[Some(true); 100]);
    assert_eq!(yes.verdict(), Verdict::Reproduced);
    let mut mostly: Vec<Option<bool>> = vec![Some(true); 90];
    mostly.extend([Some(false); 10]);
    assert_eq!(
        Share::new(Some(true), &mostly).verdict(),
        Verdict::NotResolved
    );
    assert_eq!(
        Share::new(Some(false), &[Some(false); 100]).verdict(),
        Verdict::NotReproduced
    );
    assert_eq!(
        combine(&[Verdict::Reproduced, Verdict::NotResolved]),
        Verdict::NotResolved
    );
    assert_eq!(
        combine(&[Verdict::NotResolved, Verdict::NotReproduced]),
        Verdict::NotReproduced
    );
    assert_eq!(combine(&[]), Verdict::NotResolved);
}

#[test]
fn inflection_finder_on_curves_with_known_answers() {
    let phi = grid(0.50, 0.72, 0.005);
    let h = 0.01;
    // G = 1 everywhere: phi_c is the first state, the selection is the whole grid
    let flat = vec![1.0; phi.len()];
    // cubic: one inflection at 0.61
    let cubic: Vec<f64> = phi.iter().map(|x| (x - 0.61).powi(3) + 0.01 * x).collect();
    let v = inflections_from_phi_c(&phi, &flat, &cubic, 1e-4, h).unwrap();
    assert_eq!(v.len(), 1, "{v:?}");
    assert!((v[0] - 0.61).abs() < 0.003, "{v:?}");
    // tanh step: one inflection at its centre
    let step: Vec<f64> = phi.iter().map(|x| ((x - 0.6) / 0.03).tanh()).collect();
    let v = inflections_from_phi_c(&phi, &flat, &step, 1e-4, h).unwrap();
    assert_eq!(v.len(), 1, "{v:?}");
    assert!((v[0] - 0.6).abs() < 0.003, "{v:?}");
    // G'' = (x - 0.55)(x - 0.63): two, shifted by the smoothing (y'' + h^2) by < 0.003
    let two: Vec<f64> = phi.iter().map(|&x| g_two(x, 0.535, 0.63)).collect();
    let v = inflections_from_phi_c(&phi, &flat, &two, 1e-4, h).unwrap();
    assert_eq!(v.len(), 2, "{v:?}");
    assert!(
        (v[0] - 0.55).abs() < 0.003 && (v[1] - 0.63).abs() < 0.003,
        "{v:?}"
    );
    // a power law (phi - 0.49)^(1/2): none
    let pw: Vec<f64> = phi.iter().map(|x| (x - 0.49).sqrt()).collect();
    assert!(inflections_from_phi_c(&phi, &flat, &pw, 1e-4, h)
        .unwrap()
        .is_empty());
    // the selection starts one state below phi_c: G below g_th up to 0.6
    let g: Vec<f64> = phi.iter().map(|&x| g_sqrt(x, 0.60)).collect();
    let sel = inflections_from_phi_c(&phi, &g, &g, 1e-4, h).unwrap();
    assert!(sel.is_empty(), "{sel:?}");
    // too few states above phi_c
    let g: Vec<f64> = phi.iter().map(|&x| g_sqrt(x, 0.71)).collect();
    assert!(inflections_from_phi_c(&phi, &g, &g, 1e-4, h).is_err());
}

#[test]
fn fits_peaks_and_profiles() {
    let x = [1.0, 2.0, 3.0, 4.0];
    let y = [3.0, 5.0, 7.0, 9.0];
    let (b, a, se) = linear_fit(&x, &y).unwrap();
    assert!((b - 2.0).abs() < 1e-12 && (a - 1.0).abs() < 1e-12 && se.abs() < 1e-12);
    let y: Vec<f64> = x.iter().map(|v: &f64| 3.0 * v.powf(0.5)).collect();
    let (s, _) = loglog_slope(&x, &y).unwrap();
    assert!((s - 0.5).abs() < 1e-12);
    assert!(loglog_slope(&[1.0, -1.0, 2.0], &[1.0, 1.0, 2.0]).is_none());
    // profiles on the same bins average bin by bin, others are interpolated
    let p1 = Profile {
        x: vec![0.0, 1.0, 2.0],
        y: vec![0.0, 2.0, 0.0],
    };
    let p2 = Profile {
        x: vec![0.0, 1.0, 2.0],
        y: vec![0.0, 4.0, 2.0],
    };
    let m = mean_profile(&[(&p1, 1), (&p2, 3)]).unwrap();
    assert_eq!(m.y, vec![0.0, 3.5, 1.5]);
    let p3 = Profile {
        x: vec![0.5, 1.5],
        y: vec![1.0, 1.0],
    };
    let m = mean_profile(&[(&p1, 1), (&p3, 1)]).unwrap();
    assert_eq!(m.x.len(), 3);
    assert!((m.y[1] - 1.5).abs() < 1e-12, "{m:?}");
    assert_eq!(peak_position(&p2, 0.0, 2.0), Some(1.0));
    assert_eq!(peak_position(&p2, 1.5, 2.0), Some(2.0));
    assert!(mean_profile(&[(&p1, 0)]).is_none());
    // B dip: falls then rises
    assert!(b_dip(&[3.0, 1.0, 2.0], 1, 1.0).unwrap() > 0.9);
    assert_eq!(b_dip(&[1.0, 2.0, 3.0], 0, 1.0), Some(0.0));
    assert!((relative_spread(&[1.0, 1.1]).unwrap() - 0.1 / 1.05).abs() < 1e-12);
}

#[test]
fn jamming_scaling_recovers_the_exponents() {
    let phi = grid(0.60, 0.72, 0.005);
    let pc = 0.6425;
    let p: Vec<f64> = phi.iter().map(|x| 0.3 * (x - pc).max(0.0)).collect();
    let g: Vec<f64> = phi.iter().map(|x| 0.4 * (x - pc).max(0.0).sqrt()).collect();
    let z: Vec<f64> = phi.iter().map(|x| 3.0 * (x - pc).max(0.0).sqrt()).collect();
    let kc = first_at_or_above(&phi, 0.645).unwrap();
    let (c, e) = jamming_scaling(&phi, &p, &g, &z, kc, 3).unwrap();
    assert!((c - pc).abs() < 1e-9, "{c}");
    assert!((e[0].unwrap().0 - 1.0).abs() < 1e-6);
    assert!((e[1].unwrap().0 - 0.5).abs() < 1e-6);
    assert!((e[2].unwrap().0 - 0.5).abs() < 1e-6);
}

#[test]
fn formatting_and_the_investigation_section() {
    assert_eq!(g3(0.6349), "0.635");
    assert_eq!(g3(12.345), "12.3");
    assert_eq!(g3(3e-5), "3.00e-5");
    assert_eq!(g3(0.0), "0");
    assert_eq!(gs_label(0.0), "0");
    assert_eq!(gs_label(3e-3), "3e-3");
    let r = "# x\n\n<!-- investigation -->\nmy notes\n<!-- /investigation -->\ntail";
    assert_eq!(
        investigation_section(r).unwrap(),
        "<!-- investigation -->\nmy notes\n<!-- /investigation -->"
    );
    assert!(investigation_section("no markers").is_none());
}

// ----- claims on synthetic data that should pass and data that should fail

fn g_model(pc_dry: f64, pc_wet: f64) -> impl Fn(f64, u64, f64) -> Vec<(&'static str, f64)> {
    move |gs, s, p| {
        let pc = if gs > 0.0 { pc_wet } else { pc_dry };
        // per-seed jitter of phi_c by one grid step on odd seeds
        let pc = pc + 0.005 * (s % 2) as f64;
        vec![("G", g_sqrt(p, pc) * (1.0 + 0.002 * noise(s, p, 1)))]
    }
}

#[test]
fn claim_1_phi_c() {
    let phi = grid(0.55, 0.72, 0.005);
    let d = run(&[0.0, 3e-3], &seeds4(), &phi, &g_model(0.64, 0.60));
    let c = claim_of(&d, claim_phi_c);
    assert_eq!(c.verdict, Verdict::Reproduced, "{c:?}");
    let d = run(&[0.0, 3e-3], &seeds4(), &phi, &g_model(0.60, 0.64));
    assert_eq!(claim_of(&d, claim_phi_c).verdict, Verdict::NotReproduced);
    // not bracketed: the grid starts where the wet packing is already rigid
    let d = run(
        &[0.0, 3e-3],
        &seeds4(),
        &grid(0.61, 0.72, 0.005),
        &g_model(0.64, 0.60),
    );
    let c = claim_of(&d, claim_phi_c);
    assert_eq!(c.verdict, Verdict::NotResolved);
    assert!(c.note.contains("not bracketed"), "{}", c.note);
    // one seed: values reported, no verdict
    let d = run(&[0.0, 3e-3], &[1], &phi, &g_model(0.64, 0.60));
    let c = claim_of(&d, claim_phi_c);
    assert_eq!(c.verdict, Verdict::NotResolved);
    assert!(c.measured.contains("φc"), "{c:?}");
    // no dry run
    let d = run(&[3e-3], &seeds4(), &phi, &g_model(0.64, 0.60));
    assert_eq!(claim_of(&d, claim_phi_c).verdict, Verdict::NotResolved);
}

fn two_model(
    dry_two: bool,
    wet_two: bool,
    upper: f64,
) -> impl Fn(f64, u64, f64) -> Vec<(&'static str, f64)> {
    move |gs, s, p| {
        let (pc, two) = if gs > 0.0 {
            (0.55, wet_two)
        } else {
            (0.64, dry_two)
        };
        let b = if gs > 0.0 { upper } else { 0.69 };
        let g = if two { g_two(p, pc, b) } else { g_sqrt(p, pc) };
        let g = g * (1.0 + 0.001 * noise(s, p, 2));
        // Z - 6 follows G (same inflections)
        vec![("G", g), ("Z", 6.0 + 20.0 * g)]
    }
}

#[test]
fn claim_2_dry_g_has_no_inflection() {
    let phi = grid(0.50, 0.75, 0.005);
    let d = run(&[0.0, 3e-3], &seeds4(), &phi, &two_model(false, true, 0.63));
    let c = claim_of(&d, claim_dry_g_no_inflection);
    assert_eq!(c.verdict, Verdict::Reproduced, "{c:?}");
    let d = run(&[0.0, 3e-3], &seeds4(), &phi, &two_model(true, true, 0.63));
    let c = claim_of(&d, claim_dry_g_no_inflection);
    assert_eq!(c.verdict, Verdict::NotReproduced, "{c:?}");
    // a grid coarser than the bandwidth: no fit
    let d = run(
        &[0.0, 3e-3],
        &seeds4(),
        &grid(0.50, 0.74, 0.02),
        &two_model(false, true, 0.63),
    );
    assert_eq!(
        claim_of(&d, claim_dry_g_no_inflection).verdict,
        Verdict::NotResolved
    );
}

#[test]
fn claim_3_wet_g_has_two_inflections_near_0_63() {
    let phi = grid(0.50, 0.75, 0.005);
    let d = run(&[0.0, 3e-3], &seeds4(), &phi, &two_model(false, true, 0.63));
    let c = claim_of(&d, claim_wet_g_two_inflections);
    assert_eq!(c.verdict, Verdict::Reproduced, "{c:?}");
    // none
    let d = run(
        &[0.0, 3e-3],
        &seeds4(),
        &phi,
        &two_model(false, false, 0.63),
    );
    let c = claim_of(&d, claim_wet_g_two_inflections);
    assert_eq!(c.verdict, Verdict::NotReproduced, "{c:?}");
    // two, but the upper one at 0.68
    let d = run(&[0.0, 3e-3], &seeds4(), &phi, &two_model(false, true, 0.68));
    let c = claim_of(&d, claim_wet_g_two_inflections);
    assert_eq!(c.verdict, Verdict::NotReproduced, "{c:?}");
}

#[test]
fn claim_7_z_inflections_follow_g() {
    let phi = grid(0.50, 0.75, 0.005);
    let d = run(&[0.0, 3e-3], &seeds4(), &phi, &two_model(false, true, 0.63));
    let c = claim_of(&d, claim_z_inflections);
    assert_eq!(c.verdict, Verdict::Reproduced, "{c:?}");
    // Z - 6 concave: no inflection
    let m = two_model(false, true, 0.63);
    let f = move |gs: f64, s: u64, p: f64| {
        let mut v = m(gs, s, p);
        let pc = if gs > 0.0 { 0.55 } else { 0.64 };
        v[1].1 = 6.0 + 10.0 * g_sqrt(p, pc);
        v
    };
    let d = run(&[0.0, 3e-3], &seeds4(), &phi, &f);
    let c = claim_of(&d, claim_z_inflections);
    assert_eq!(c.verdict, Verdict::NotReproduced, "{c:?}");
}

fn p_model(offset: f64, rel: f64) -> impl Fn(f64, u64, f64) -> Vec<(&'static str, f64)> {
    move |gs, s, p| {
        let pc = if gs > 0.0 { 0.60 } else { 0.64 };
        let base = 0.3 * (p - pc + 0.001).max(0.0);
        let wet = if gs > 0.0 { offset } else { 0.0 };
        let scale = if gs > 0.0 { rel } else { 1.0 };
        let pp = if p >= pc { base * scale + wet } else { 0.0 };
        vec![
            ("G", g_sqrt(p, pc)),
            ("P", pp * (1.0 + 0.003 * noise(s, p, 3))),
        ]
    }
}

#[test]
fn claim_4_p_positive_and_small_near_phi_c() {
    let phi = grid(0.55, 0.80, 0.005);
    let d = run(&[0.0, 3e-3], &seeds4(), &phi, &p_model(0.0, 1.0));
    let c = claim_of(&d, claim_p_near_phi_c);
    assert_eq!(c.verdict, Verdict::Reproduced, "{c:?}");
    // negative wet P at phi_c
    let d = run(&[0.0, 3e-3], &seeds4(), &phi, &p_model(-0.002, 1.0));
    assert_eq!(
        claim_of(&d, claim_p_near_phi_c).verdict,
        Verdict::NotReproduced
    );
    // wet P far from 0 at phi_c
    let d = run(&[0.0, 3e-3], &seeds4(), &phi, &p_model(0.01, 1.0));
    assert_eq!(
        claim_of(&d, claim_p_near_phi_c).verdict,
        Verdict::NotReproduced
    );
}

#[test]
fn claim_5_p_independent_of_gamma_s_above_0_65() {
    // one P(phi) for every Gamma_s (times `rel` when wet), each from its own phi_c
    let model = |rel: f64| {
        move |gs: f64, s: u64, p: f64| {
            let pc = if gs > 0.0 { 0.60 } else { 0.64 };
            let scale = if gs > 0.0 { rel } else { 1.0 };
            let pp = 0.3 * (p - 0.595) * scale * (1.0 + 0.003 * noise(s, p, 3));
            vec![("G", g_sqrt(p, pc)), ("P", pp)]
        }
    };
    let phi = grid(0.55, 0.75, 0.005);
    let d = run(&[0.0, 3e-3], &seeds4(), &phi, &model(1.0));
    let c = claim_of(&d, claim_p_high_phi);
    assert_eq!(c.verdict, Verdict::Reproduced, "{c:?}");
    let d = run(&[0.0, 3e-3], &seeds4(), &phi, &model(1.5));
    assert_eq!(
        claim_of(&d, claim_p_high_phi).verdict,
        Verdict::NotReproduced
    );
}

fn b_model(wet_dip: bool, dry_dip: bool) -> impl Fn(f64, u64, f64) -> Vec<(&'static str, f64)> {
    move |gs, s, p| {
        let pc = if gs > 0.0 { 0.58 } else { 0.64 };
        let dip = if gs > 0.0 { wet_dip } else { dry_dip };
        let b = 0.3
            + 2.0 * (p - pc).max(0.0)
            + if dip {
                2.0 * (-(p - pc) / 0.01).exp()
            } else {
                0.0
            };
        vec![
            ("G", g_sqrt(p, pc)),
            ("B", b * (1.0 + 0.003 * noise(s, p, 4))),
        ]
    }
}

#[test]
fn claim_6_wet_b_non_monotonic_dry_not() {
    let phi = grid(0.55, 0.75, 0.005);
    let d = run(&[0.0, 3e-3], &seeds4(), &phi, &b_model(true, false));
    let c = claim_of(&d, |c| claim_b(c, "B", "6"));
    assert_eq!(c.verdict, Verdict::Reproduced, "{c:?}");
    let d = run(&[0.0, 3e-3], &seeds4(), &phi, &b_model(false, false));
    let c = claim_of(&d, |c| claim_b(c, "B", "6"));
    assert_eq!(c.verdict, Verdict::NotReproduced, "{c:?}");
    let d = run(&[0.0, 3e-3], &seeds4(), &phi, &b_model(true, true));
    let c = claim_of(&d, |c| claim_b(c, "B", "6"));
    assert_eq!(c.verdict, Verdict::NotReproduced, "{c:?}");
    // phi_c not bracketed: the grid starts at the wet phi_c
    let u = run(
        &[0.0, 3e-3],
        &seeds4(),
        &grid(0.58, 0.75, 0.005),
        &b_model(true, false),
    );
    let c = claim_of(&u, |c| claim_b(c, "B", "6"));
    assert_eq!(c.verdict, Verdict::NotResolved, "{c:?}");
    assert!(c.note.contains("not bracketed"), "{}", c.note);
    // no B_linear column
    let c = claim_of(&d, |c| claim_b(c, "B_linear", "6b"));
    assert_eq!(c.verdict, Verdict::NotResolved);
    assert!(c.note.contains("B_linear"), "{}", c.note);
}

#[test]
fn branch_chords_of_a_linear_branch_are_exact() {
    // P = 0.25 (phi - 0.6) from 0.55 to 0.70 at the compression step 1e-3: P > 0 from 0.601,
    // and every chord is 0.25 times the middle of its window
    let rows: Vec<(f64, f64)> = grid(0.55, 0.70, 0.001)
        .into_iter()
        .map(|p| (p, 0.25 * (p - 0.6).max(0.0)))
        .collect();
    let ch = branch_chords(&rows).unwrap();
    assert!((ch.phi_on - 0.601).abs() < 1e-12, "{ch:?}");
    assert!((ch.b_near - 0.25 * 0.6035).abs() < 1e-9, "{ch:?}");
    assert!((ch.b_next - 0.25 * 0.6135).abs() < 1e-9, "{ch:?}");
    assert!((ch.b_top - 0.25 * 0.6925).abs() < 1e-9, "{ch:?}");
    // a compression step as coarse as the measured grid cannot see inside the first window
    let coarse: Vec<(f64, f64)> = rows.iter().step_by(5).copied().collect();
    assert!(branch_chords(&coarse).unwrap_err().contains("coarser"));
    // never positive at the top; too short above the onset
    let neg: Vec<(f64, f64)> = rows.iter().map(|r| (r.0, -r.1)).collect();
    assert!(branch_chords(&neg).unwrap_err().contains("P ≤ 0"));
    let short: Vec<(f64, f64)> = rows.iter().filter(|r| r.0 <= 0.62).copied().collect();
    assert!(branch_chords(&short).unwrap_err().contains("ends"));
}

/// Compression branches from 0.451 to 0.70 at the step `step`, `P = f(gamma_s, seed, phi)`.
fn with_branches(mut d: RunData, step: f64, f: impl Fn(f64, u64, f64) -> f64) -> RunData {
    for gi in 0..d.gammas.len() {
        let gs = d.gammas[gi].gamma_s;
        for s in 0..d.gammas[gi].seeds.len() {
            let seed = d.gammas[gi].seeds[s];
            let rows = grid(0.451, 0.70, step)
                .into_iter()
                .map(|p| (p, f(gs, seed, p)))
                .collect();
            d.set_branch(gi, s, rows);
        }
    }
    d
}

#[test]
fn claim_6c_b_along_the_compression_branch() {
    // phi_c (from G) 0.64 dry and 0.58 wet, on a grid 0.005 apart
    let phi = grid(0.55, 0.70, 0.005);
    let d = run(&[0.0, 3e-3], &seeds4(), &phi, &b_model(false, false));
    let jitter = |s: u64, p: f64| 1.0 + 0.02 * noise(s, p, 9);
    // dry: P linear in phi - phi_c (O'Hern et al.); wet: P ~ sqrt(phi - phi_c) at first, so
    // that B diverges at phi_c, then a growing B
    let dry = |p: f64| 0.25 * (p - 0.637).max(0.0);
    let sharp = |gs: f64, s: u64, p: f64| {
        if gs == 0.0 {
            return dry(p);
        }
        let x = (p - 0.577).max(0.0);
        (2e-3 * x.sqrt() + 0.3 * x * x) * jitter(s, 0.0)
    };
    let c = claim_of(&with_branches(d.clone(), 0.001, sharp), claim_b_branch);
    assert_eq!(c.verdict, Verdict::Reproduced, "{c:?}");
    assert!(
        c.measured.contains("Γs = 3e-3: φ_on 0.578"),
        "{}",
        c.measured
    );
    // wet P linear too: B does not rise towards phi_c
    let linear = |gs: f64, s: u64, p: f64| {
        if gs == 0.0 {
            dry(p)
        } else {
            0.3 * (p - 0.577).max(0.0) * jitter(s, 0.0)
        }
    };
    let c = claim_of(&with_branches(d.clone(), 0.001, linear), claim_b_branch);
    assert_eq!(c.verdict, Verdict::NotReproduced, "{c:?}");
    // a dry B that rises towards phi_c fails the dry half
    let both = |gs: f64, s: u64, p: f64| {
        if gs == 0.0 {
            sharp(3e-3, s, p - 0.06)
        } else {
            sharp(gs, s, p)
        }
    };
    let c = claim_of(&with_branches(d.clone(), 0.001, both), claim_b_branch);
    assert_eq!(c.verdict, Verdict::NotReproduced, "{c:?}");
    // the wet P is negative where the packing becomes rigid: the onset of P > 0 (0.60) is not
    // phi_c (0.58), and the claim cannot be tested on the branch
    let tension = |gs: f64, s: u64, p: f64| {
        if gs == 0.0 {
            dry(p)
        } else if p < 0.6 {
            -1e-4
        } else {
            sharp(gs, s, p - 0.023)
        }
    };
    let c = claim_of(&with_branches(d.clone(), 0.001, tension), claim_b_branch);
    assert_eq!(c.verdict, Verdict::NotResolved, "{c:?}");
    assert!(c.note.contains("is not at φc"), "{}", c.note);
    // a compression step as coarse as the measured grid
    let c = claim_of(&with_branches(d.clone(), 0.005, sharp), claim_b_branch);
    assert_eq!(c.verdict, Verdict::NotResolved, "{c:?}");
    assert!(c.note.contains("coarser"), "{}", c.note);
    // no compression.csv in the run folder
    let c = claim_of(&d, claim_b_branch);
    assert_eq!(c.verdict, Verdict::NotResolved, "{c:?}");
    assert!(c.note.contains("compression.csv"), "{}", c.note);
}

#[test]
fn b_is_computed_along_the_branch_when_the_column_is_empty() {
    let phi = grid(0.60, 0.70, 0.01);
    let d = run(&[0.0], &[1], &phi, &|_, _, p| {
        vec![("G", 1.0), ("P", p * p)]
    });
    let b = d.gammas[0].mean("B", &[1]).unwrap();
    // B = phi dP/dphi = 2 phi^2, exact for a quadratic
    for (x, v) in phi.iter().zip(&b) {
        assert!((v - 2.0 * x * x).abs() < 1e-9, "{v} at {x}");
    }
    assert_eq!(d.notes.len(), 1);
}

fn gr_profile(peak: f64) -> Profile {
    let x: Vec<f64> = (0..40).map(|k| 0.9 + (k as f64 + 0.5) * 0.01).collect();
    let y = x
        .iter()
        .map(|r| 1.0 + 40.0 * (-((r - peak) / 0.004).powi(2)).exp())
        .collect();
    Profile { x, y }
}

fn with_gr(mut d: RunData, dry_peak: f64, wet_peak: f64) -> RunData {
    for gi in 0..d.gammas.len() {
        let wet = d.gammas[gi].gamma_s > 0.0;
        for s in 0..d.gammas[gi].seeds.len() {
            for k in 0..d.gammas[gi].phi.len() {
                let jitter = 0.001 * (s % 2) as f64;
                let pk = if wet { wet_peak } else { dry_peak } + jitter;
                d.set_profile(gi, s, k, true, gr_profile(pk));
            }
        }
    }
    d
}

#[test]
fn claim_8_gr_peak_moves_to_d_minus_delta_0() {
    let phi = grid(0.55, 0.75, 0.005);
    let d0 = ContactParams {
        gamma_s: 3e-3,
        ..ContactParams::default()
    }
    .delta_0(1.0, 1.0);
    let base = run(&[0.0, 3e-3], &seeds4(), &phi, &g_model(0.64, 0.60));
    let d = with_gr(base.clone(), 0.997, 1.0 - d0);
    let c = claim_of(&d, claim_gr_peak);
    assert_eq!(c.verdict, Verdict::Reproduced, "{c:?}");
    // the wet peak stays at d
    let d = with_gr(base.clone(), 0.997, 0.997);
    assert_eq!(claim_of(&d, claim_gr_peak).verdict, Verdict::NotReproduced);
    // the Willett convention halves delta_0 below the bin width: not told apart
    let mut d = with_gr(base.clone(), 0.997, 1.0 - 0.5 * d0);
    d.contact.convention = Convention::Willett;
    let c = claim_of(&d, claim_gr_peak);
    assert_eq!(c.verdict, Verdict::NotResolved);
    assert!(c.note.contains("bin width"), "{}", c.note);
    // no files
    assert_eq!(claim_of(&base, claim_gr_peak).verdict, Verdict::NotResolved);
}

fn psi_model(near: f64) -> impl Fn(f64, u64, f64) -> Vec<(&'static str, f64)> {
    move |gs, s, p| {
        let pc = if gs > 0.0 { 0.60 } else { 0.64 };
        let t = ((p - pc) / (0.72 - pc)).clamp(0.0, 1.0);
        let plus = if gs > 0.0 {
            near + (1.0 - near) * t
        } else {
            1.0
        };
        let plus = (plus + 0.005 * noise(s, p, 5)).min(1.0);
        vec![
            ("G", g_sqrt(p, pc)),
            ("psi_plus", plus),
            ("psi_minus", 1.0 - plus),
        ]
    }
}

#[test]
fn claim_9_psi() {
    let phi = grid(0.55, 0.72, 0.005);
    let d = run(&[0.0, 3e-3], &seeds4(), &phi, &psi_model(0.5));
    let c = claim_of(&d, claim_psi);
    assert_eq!(c.verdict, Verdict::Reproduced, "{c:?}");
    let d = run(&[0.0, 3e-3], &seeds4(), &phi, &psi_model(0.8));
    assert_eq!(claim_of(&d, claim_psi).verdict, Verdict::NotReproduced);
    // the sweep stops below "high phi"
    let d = run(
        &[0.0, 3e-3],
        &seeds4(),
        &grid(0.55, 0.66, 0.005),
        &psi_model(0.5),
    );
    assert_eq!(claim_of(&d, claim_psi).verdict, Verdict::NotResolved);
}

fn var_model(wet_factor: f64, rise: bool) -> impl Fn(f64, u64, f64) -> Vec<(&'static str, f64)> {
    move |gs, s, p| {
        let pc = if gs > 0.0 { 0.58 } else { 0.64 };
        let master = 0.002
            * (1.0
                + if rise {
                    3.0 * (0.63 - p).max(0.0) / 0.03
                } else {
                    0.0
                });
        let f = if gs > 0.0 { wet_factor } else { 1.0 };
        vec![
            ("G", g_sqrt(p, pc)),
            ("voronoi_var", master * f * (1.0 + 0.01 * noise(s, p, 6))),
        ]
    }
}

fn pdf_profile(peak: f64) -> Profile {
    let x: Vec<f64> = (0..60).map(|k| 0.7 + (k as f64 + 0.5) * 0.01).collect();
    let y = x
        .iter()
        .map(|v| (-((v - peak) / 0.05).powi(2)).exp())
        .collect();
    Profile { x, y }
}

fn with_pdf(mut d: RunData, wet_shift: f64) -> RunData {
    for gi in 0..d.gammas.len() {
        let gd = &d.gammas[gi];
        let wet = gd.gamma_s > 0.0;
        let pc = if wet { 0.58 } else { 0.64 };
        let phis = gd.phi.clone();
        for s in 0..gd.seeds.len() {
            for (k, &p) in phis.iter().enumerate() {
                let near = (0.01 - (p - pc)).max(0.0) / 0.01;
                let peak = 1.0 - if wet { wet_shift * near } else { 0.0 };
                d.set_profile(gi, s, k, false, pdf_profile(peak));
            }
        }
    }
    d
}

#[test]
fn claim_10_voronoi_pdf() {
    let phi = grid(0.55, 0.72, 0.005);
    let d = with_pdf(
        run(&[0.0, 3e-3], &seeds4(), &phi, &var_model(1.0, true)),
        0.05,
    );
    let c = claim_of(&d, claim_voronoi_pdf);
    assert_eq!(c.verdict, Verdict::Reproduced, "{c:?}");
    // wet like dry: no broadening, no shift
    let d = with_pdf(
        run(&[0.0, 3e-3], &seeds4(), &phi, &var_model(1.0, false)),
        0.0,
    );
    let c = claim_of(&d, claim_voronoi_pdf);
    assert_eq!(c.verdict, Verdict::NotReproduced, "{c:?}");
}

#[test]
fn claim_11_voronoi_variance_master_curve() {
    let phi = grid(0.55, 0.72, 0.005);
    let d = run(&[0.0, 3e-3], &seeds4(), &phi, &var_model(1.0, true));
    let c = claim_of(&d, claim_voronoi_var);
    assert_eq!(c.verdict, Verdict::Reproduced, "{c:?}");
    // wet twice the dry: no collapse
    let d = run(&[0.0, 3e-3], &seeds4(), &phi, &var_model(2.0, true));
    assert_eq!(
        claim_of(&d, claim_voronoi_var).verdict,
        Verdict::NotReproduced
    );
    // flat: no rise below 0.63
    let d = run(&[0.0, 3e-3], &seeds4(), &phi, &var_model(1.0, false));
    assert_eq!(
        claim_of(&d, claim_voronoi_var).verdict,
        Verdict::NotReproduced
    );
}

fn scaling_model(
    dry_alpha: f64,
    wet_break: bool,
) -> impl Fn(f64, u64, f64) -> Vec<(&'static str, f64)> {
    move |gs, s, p| {
        let pc = if gs > 0.0 { 0.58 } else { 0.64 };
        let n = 1.0 + 0.002 * noise(s, p, 7);
        if gs == 0.0 {
            let pr = 0.3 * (p - pc + 0.005).max(0.0);
            let g = 0.5 * pr.powf(dry_alpha);
            vec![
                ("G", g * n),
                ("P", pr),
                ("Z", 6.0 + 10.0 * g),
                ("Z_no_rattlers", 6.0 + 10.0 * g),
            ]
        } else {
            // broken: G vanishes at a finite P = 3e-3 and a finite Z - Z_iso = 0.5;
            // unbroken: the dry power laws
            let dp = 0.3 * (p - pc + 0.005).max(0.0);
            let (g, z, pr) = if wet_break {
                let g = 0.5 * dp.sqrt();
                (g, 6.0 + 0.5 + 10.0 * g, dp + 3e-3)
            } else {
                let g = 0.5 * dp.sqrt();
                (g, 6.0 + 10.0 * g, dp)
            };
            vec![("G", g * n), ("P", pr), ("Z", z), ("Z_no_rattlers", z)]
        }
    }
}

#[test]
fn claims_12_dry_power_laws_and_their_wet_breakdown() {
    let phi = grid(0.55, 0.75, 0.005);
    let d = run(&[0.0, 3e-3], &seeds4(), &phi, &scaling_model(0.5, true));
    for z in [false, true] {
        let c = claim_of(&d, |c| claim_dry_g_scaling(c, z));
        assert_eq!(c.verdict, Verdict::Reproduced, "{c:?}");
    }
    let c = claim_of(&d, claim_wet_scaling_broken);
    assert_eq!(c.verdict, Verdict::Reproduced, "{c:?}");
    let d = run(&[0.0, 3e-3], &seeds4(), &phi, &scaling_model(0.8, false));
    let c = claim_of(&d, |c| claim_dry_g_scaling(c, false));
    assert_eq!(c.verdict, Verdict::NotReproduced, "{c:?}");
    let c = claim_of(&d, claim_wet_scaling_broken);
    assert_eq!(c.verdict, Verdict::NotReproduced, "{c:?}");
}

fn ohern_model(pc: f64, g_exp: f64) -> impl Fn(f64, u64, f64) -> Vec<(&'static str, f64)> {
    move |_, s, p| {
        let dp = (p - pc).max(0.0);
        let n = 1.0 + 0.002 * noise(s, p, 8);
        vec![
            ("G", 0.4 * dp.powf(g_exp) * n),
            ("P", 0.3 * dp * n),
            ("Z", 6.0 + 3.0 * dp.sqrt()),
            ("Z_no_rattlers", 6.0 + 3.0 * dp.sqrt() * n),
        ]
    }
}

#[test]
fn claims_13_ohern_scaling() {
    let phi = grid(0.58, 0.72, 0.005);
    let d = run(&[0.0], &seeds4(), &phi, &ohern_model(0.6425, 0.5));
    let boot = Boot::new(4, 200, 3);
    let ctx = Ctx::new(&d, &boot);
    let cs = claims_ohern(&ctx);
    assert!(cs[0].note.contains("linear fit"), "{}", cs[0].note);
    assert!(
        cs.iter().all(|c| c.verdict == Verdict::Reproduced),
        "{cs:?}"
    );
    let d = run(&[0.0], &seeds4(), &phi, &ohern_model(0.60, 1.0));
    let ctx = Ctx::new(&d, &boot);
    let cs = claims_ohern(&ctx);
    assert_eq!(cs[0].verdict, Verdict::NotReproduced, "{:?}", cs[0]);
    assert_eq!(cs[1].verdict, Verdict::Reproduced, "{:?}", cs[1]);
    assert_eq!(cs[2].verdict, Verdict::NotReproduced, "{:?}", cs[2]);
}

#[test]
fn every_claim_has_a_row_and_the_tables_fill() {
    let phi = grid(0.50, 0.75, 0.005);
    let d = run(&[0.0, 3e-3], &seeds4(), &phi, &two_model(false, true, 0.63));
    let boot = Boot::new(d.seeds.len(), 50, 1);
    let ctx = Ctx::new(&d, &boot);
    let cs = all_claims(&ctx);
    let ids: Vec<&str> = cs.iter().map(|c| c.id.as_str()).collect();
    assert_eq!(
        ids,
        [
            "1", "2", "3", "4", "5", "6", "6b", "6c", "7", "8", "9", "10", "11", "12a", "12b",
            "12c", "13a", "13b", "13c", "13d"
        ]
    );
    for c in &cs {
        assert!(Verdict::NAMES.contains(&c.verdict.as_str()));
        assert!(c.paragraph.ends_with('.'), "{}", c.paragraph);
    }
    let t = inflections_table(&ctx);
    let cq = t.col("quantity").unwrap();
    let cn = t.col("n_inflections").unwrap();
    let wet_g: Vec<&Vec<String>> = t
        .rows
        .iter()
        .filter(|r| r[0] == f(3e-3) && r[cq] == "G")
        .collect();
    assert_eq!(wet_g.len(), 2);
    assert_eq!(wet_g[0][cn], "2");
    let p = phi_c_table(&ctx);
    assert_eq!(p.rows.len(), 2);
    assert_eq!(p.rows[0][p.col("n_bracketed").unwrap()], "4");
}
