//! The scaling statements: App. B (claims 12a–c, `G` against `P` and `Z − Z_iso`) and the
//! dry jamming exponents of O'Hern et al. 2003 (claims 13a–d).

use super::claim::*;
use super::data::*;
use super::stats::*;

/// Log–log slope of `G` against `x_col` (minus `shift`) over states `ks` of seed means.
fn slope_over(
    gd: &GammaData,
    x_col: &str,
    shift: f64,
    ks: &[usize],
    w: &[usize],
) -> Option<(f64, f64)> {
    let g = gd.mean("G", w)?;
    let x = gd.mean(x_col, w)?;
    let xs: Vec<f64> = ks.iter().map(|&k| x[k] - shift).collect();
    let ys: Vec<f64> = ks.iter().map(|&k| g[k]).collect();
    loglog_slope(&xs, &ys)
}

/// States at or above `phi_c` (full data) where `G > 0` and `x_col − shift > 0`.
fn positive_states(gd: &GammaData, x_col: &str, shift: f64, c: &Ctx) -> Result<Vec<usize>, String> {
    let kc = bracketed_kc(gd, c)?;
    let g = gd.mean("G", &c.point()).ok_or("no G values")?;
    let x = gd
        .mean(x_col, &c.point())
        .ok_or_else(|| format!("summary.csv has no column {x_col}"))?;
    Ok((kc..gd.phi.len())
        .filter(|&k| g[k] > 0.0 && x[k] - shift > 0.0)
        .collect())
}

/// Claims 12a, 12b (App. B, Figs. B1, B2): dry `G ~ P^(1/2)`, `G ~ Z − Z_iso`.
pub fn claim_dry_g_scaling(c: &Ctx, z: bool) -> Claim {
    let d = c.d;
    let (id, x_col, shift, target, name) = if z {
        ("12b", "Z", Z_ISO, 1.0, "Z − Z_iso")
    } else {
        ("12a", "P", 0.0, 0.5, "P")
    };
    let tol = 0.2 * target;
    let cl = Claim::new(
        id,
        &format!(
            "Dry G ∝ {}{} (App. B, Fig. {})",
            name,
            if z { "" } else { "^(1/2)" },
            if z { "B2" } else { "B1" }
        ),
        format!(
            "log–log least-squares slope of the seed-mean G against {name} over the states at or \
             above φc with both positive (≥ 3); must be in [{}, {}] (±20 %); the deciding \
             interval is the 95 % bootstrap interval widened to ± 2 fit standard errors",
            g3(target - tol),
            g3(target + tol)
        ),
        &[if z { "G_Z" } else { "G_P" }],
    );
    let Some(dry) = d.dry() else {
        return cl.unresolved("the run has no Γs = 0");
    };
    let mut cl = cl;
    cl.few = few_seeds(&[dry]);
    let ks = match positive_states(dry, x_col, shift, c) {
        Ok(ks) => ks,
        Err(why) => return cl.unresolved(format!("Γs = 0: {why}")),
    };
    if ks.len() < 3 {
        return cl.unresolved(format!(
            "{} state(s) above φc with G > 0 and {name} > 0: the fit needs 3",
            ks.len()
        ));
    }
    let Some((s, se)) = slope_over(dry, x_col, shift, &ks, &c.point()) else {
        return cl.unresolved("the fit failed");
    };
    let iv = c
        .boot
        .interval(|w| slope_over(dry, x_col, shift, &ks, w).map(|x| x.0))
        .widen(2.0 * se);
    let v = iv.verdict_in(target - tol, target + tol);
    cl.measured = format!(
        "slope {} ± {} (fit) over {} states, φ = {} to {}",
        g3(s),
        g3(se),
        ks.len(),
        g3(dry.phi[ks[0]]),
        g3(dry.phi[ks[ks.len() - 1]])
    );
    cl.uncertainty = format!("95 % interval {} (with ± 2 fit errors)", iv.text());
    let p = format!(
        "Over the {} dry states from φ = {} to {}, the log–log slope of G against {name} is {} \
         (fit standard error {}; deciding interval {}), {} the claimed [{}, {}].",
        ks.len(),
        g3(dry.phi[ks[0]]),
        g3(dry.phi[ks[ks.len() - 1]]),
        g3(s),
        g3(se),
        iv.text(),
        verdict_word(v),
        g3(target - tol),
        g3(target + tol)
    );
    cl.finish(v, p)
}

/// States near `phi_c` and far from it used by claim 12c.
pub const NEAR_FAR_STATES: usize = 3;

/// Claim 12c (App. B, Figs. B1, B2): for wet spheres the dry scalings break near `phi_c`.
pub fn claim_wet_scaling_broken(c: &Ctx) -> Claim {
    let d = c.d;
    let n = NEAR_FAR_STATES;
    let cl = Claim::new(
        "12c",
        "For Γs > 0 the power laws G ∝ P^α and G ∝ Z − Z_iso break down near φc (App. B, Figs. B1, B2)",
        format!(
            "per Γs > 0, log–log slopes of the seed-mean G against P and against Z − 6 over the \
             {n} states nearest φc and the {n} highest (positive values, disjoint); the break \
             Δ = slope(near) − slope(far) must exceed 0.2 (G–P) and 0.4 (G–Z) in magnitude (40 % \
             of the dry exponent); 95 % bootstrap interval widened to ± 2 combined fit errors; \
             both relations, every Γs"
        ),
        &["G_P", "G_Z"],
    );
    let wet = d.wet();
    if wet.is_empty() {
        return cl.unresolved("the run has no Γs > 0");
    }
    let mut cl = cl;
    cl.few = few_seeds(&wet);
    let (mut parts, mut meas, mut unc, mut notes, mut para) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for gd in wet {
        let gl = gs_label(gd.gamma_s);
        for (x_col, shift, tol, name) in [("P", 0.0, 0.2, "P"), ("Z", Z_ISO, 0.4, "Z − Z_iso")] {
            let ks = match positive_states(gd, x_col, shift, c) {
                Ok(ks) => ks,
                Err(why) => {
                    parts.push(Verdict::NotResolved);
                    notes.push(format!("Γs = {gl}, G–{name}: {why}"));
                    continue;
                }
            };
            if ks.len() < 2 * n {
                parts.push(Verdict::NotResolved);
                notes.push(format!(
                    "Γs = {gl}, G–{name}: {} positive states above φc, {} needed",
                    ks.len(),
                    2 * n
                ));
                continue;
            }
            let near = &ks[..n];
            let far = &ks[ks.len() - n..];
            let fit = |w: &[usize]| -> Option<(f64, f64, f64, f64)> {
                let a = slope_over(gd, x_col, shift, near, w)?;
                let b = slope_over(gd, x_col, shift, far, w)?;
                Some((a.0, a.1, b.0, b.1))
            };
            let Some((sn, sen, sf, sef)) = fit(&c.point()) else {
                parts.push(Verdict::NotResolved);
                notes.push(format!("Γs = {gl}, G–{name}: fit failed"));
                continue;
            };
            let se = (sen * sen + sef * sef).sqrt();
            let iv = c
                .boot
                .interval(|w| fit(w).map(|f| f.0 - f.2))
                .widen(2.0 * se);
            let v = iv.verdict_outside(-tol, tol);
            parts.push(v);
            meas.push(format!(
                "Γs = {gl}, G–{name}: slope {} near φc (φ ≤ {}), {} far (φ ≥ {}), Δ = {}",
                g3(sn),
                g3(gd.phi[near[n - 1]]),
                g3(sf),
                g3(gd.phi[far[0]]),
                g3(iv.point)
            ));
            unc.push(format!("Γs = {gl}, G–{name}: Δ {}", iv.text()));
            para.push(format!(
                "At Γs = {gl}, the log–log slope of G against {name} is {} over the {n} states \
                 nearest φc and {} over the {n} highest; the difference {} (deciding interval {}) \
                 is {} the claimed |Δ| > {}.",
                g3(sn),
                g3(sf),
                g3(iv.point),
                iv.text(),
                match v {
                    Verdict::Reproduced => "inside",
                    Verdict::NotReproduced => "outside",
                    Verdict::NotResolved => "not decidably inside or outside",
                },
                tol
            ));
        }
    }
    cl.finish_parts(&meas, &unc, &notes, &parts, para, "Nothing")
}

/// States of the linear fit of `P` that gives `phi_c` in claims 13.
pub const LINEAR_P_STATES: usize = 3;

/// Claims 13a–d (SPEC §5, O'Hern et al. 2003): dry `phi_c ≈ 0.64`, `P ~ Δphi`,
/// `G ~ Δphi^(1/2)`, `Z − Z_iso ~ Δphi^(1/2)`.
pub fn claims_ohern(c: &Ctx) -> Vec<Claim> {
    let d = c.d;
    type Spec<'a> = (&'a str, &'a str, (f64, f64), &'a [&'static str]);
    let specs: [Spec; 4] = [
        (
            "13a",
            "Dry φc ≈ 0.64 (O'Hern et al. 2003, monodisperse 3D)",
            (0.63, 0.65),
            &["phi_c", "P_phi"],
        ),
        (
            "13b",
            "Dry P ∝ (φ − φc) (O'Hern et al. 2003)",
            (0.8, 1.2),
            &["P_phi"],
        ),
        (
            "13c",
            "Dry G ∝ (φ − φc)^(1/2) (O'Hern et al. 2003)",
            (0.4, 0.6),
            &["G_phi"],
        ),
        (
            "13d",
            "Dry Z − Z_iso ∝ (φ − φc)^(1/2) (O'Hern et al. 2003)",
            (0.4, 0.6),
            &["Z_phi"],
        ),
    ];
    let zc = d.dry().map_or("Z", |g| {
        if g.has("Z_no_rattlers") {
            "Z_no_rattlers"
        } else {
            "Z"
        }
    });
    let tests = [
        format!(
            "φc from a least-squares line through the seed-mean P of the first {LINEAR_P_STATES} \
             states at or above phi_c_stable with P > 0 (P = a (φ − φc)); must be in [0.63, 0.65]; \
             95 % interval"
        ),
        "log–log slope of P against φ − φc (φc of 13a) over the states at or above phi_c_stable; \
         in [0.8, 1.2]; 95 % bootstrap interval widened to ± 2 fit errors"
            .to_string(),
        "log–log slope of G against φ − φc (as 13b); in [0.4, 0.6]".to_string(),
        format!(
            "log–log slope of {zc} − 6 against φ − φc (as 13b, positive values); in [0.4, 0.6]"
        ),
    ];
    let mut out: Vec<Claim> = specs
        .iter()
        .zip(&tests)
        .map(|(s, t)| Claim::new(s.0, s.1, t.clone(), s.3))
        .collect();
    let Some(dry) = d.dry() else {
        return out
            .into_iter()
            .map(|c| c.unresolved("the run has no Γs = 0"))
            .collect();
    };
    let few = few_seeds(&[dry]);
    for c in &mut out {
        c.few.clone_from(&few);
    }
    let stat = |w: &[usize]| -> Option<Scaling> {
        let g = dry.mean("G", w)?;
        let p = dry.mean("P", w)?;
        let z: Vec<f64> = dry.mean(zc, w)?.iter().map(|v| v - Z_ISO).collect();
        let pc = phi_c_of_curve(&dry.phi, &g, d.g_th)?;
        let kc = first_at_or_above(&dry.phi, pc)?;
        jamming_scaling(&dry.phi, &p, &g, &z, kc, LINEAR_P_STATES)
    };
    if let Err(why) = bracketed_kc(dry, c) {
        return out
            .into_iter()
            .map(|c| c.unresolved(format!("Γs = 0: {why}")))
            .collect();
    }
    let (point, samples) = c.boot.eval(stat);
    let Some((pc0, exps)) = point else {
        return out
            .into_iter()
            .map(|c| {
                c.unresolved(format!(
                    "fewer than {LINEAR_P_STATES} dry states at or above φc with P > 0 for the \
                     linear fit"
                ))
            })
            .collect();
    };
    let notes_common = "φc from the linear fit of P near jamming (not phi_c_stable); P's exponent \
                        is close to 1 by construction over the states of that fit";
    // 13a
    let iv = Interval::new(
        pc0,
        &samples
            .iter()
            .map(|s| s.as_ref().map(|x| x.0))
            .collect::<Vec<_>>(),
    );
    let v = iv.verdict_in(specs[0].2 .0, specs[0].2 .1);
    let c0 = std::mem::replace(&mut out[0], Claim::new("", "", "", &[]));
    let mut c0 = c0;
    c0.measured = format!("φc = {}", g3(pc0));
    c0.uncertainty = format!("95 % interval {}", iv.text());
    c0.note = "φc from the linear fit of P near jamming (not phi_c_stable)".into();
    let para = format!(
        "A line through the dry seed-mean P of the first {LINEAR_P_STATES} states above φc \
         vanishes at φc = {} (95 % interval {}), {} the claimed [{}, {}].",
        g3(pc0),
        iv.text(),
        verdict_word(v),
        specs[0].2 .0,
        specs[0].2 .1
    );
    out[0] = c0.finish(v, para);
    // 13b-d
    let names = ["P", "G", &format!("{zc} − 6")];
    for i in 0..3 {
        let cl = std::mem::replace(&mut out[i + 1], Claim::new("", "", "", &[]));
        let Some((e, se)) = exps[i] else {
            out[i + 1] = cl.unresolved(format!(
                "fewer than 3 dry states above φc = {} with {} > 0",
                g3(pc0),
                names[i]
            ));
            continue;
        };
        let iv = Interval::new(
            e,
            &samples
                .iter()
                .map(|s| s.as_ref().and_then(|x| x.1[i]).map(|x| x.0))
                .collect::<Vec<_>>(),
        )
        .widen(2.0 * se);
        let (a, b) = specs[i + 1].2;
        let v = iv.verdict_in(a, b);
        let mut cl = cl;
        cl.measured = format!("exponent {} ± {} (fit), φc = {}", g3(e), g3(se), g3(pc0));
        cl.uncertainty = format!("95 % interval {} (with ± 2 fit errors)", iv.text());
        cl.note = notes_common.into();
        let para = format!(
            "Against φ − φc with φc = {}, the dry seed-mean {} grows with exponent {} (fit \
             standard error {}; deciding interval {}), {} the claimed [{a}, {b}].",
            g3(pc0),
            names[i],
            g3(e),
            g3(se),
            iv.text(),
            verdict_word(v)
        );
        out[i + 1] = cl.finish(v, para);
    }
    out
}
