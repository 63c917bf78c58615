//! The mechanical statements (Sect. 3, Figs. 2–5, App. A): claims 1–7 (`phi_c`, the
//! inflections of `G` and `Z − Z_iso`, `P`, `B`).

use super::claim::*;
use super::data::*;
use super::stats::*;
use crate::measure::observe::curves::mean_stderr;

/// Claim 1 (App. A, Fig. A1): `phi_c` decreases as `Gamma_s` increases.
pub fn claim_phi_c(c: &Ctx) -> Claim {
    let d = c.d;
    let cl = Claim::new(
        "1",
        "φc decreases as Γs increases (App. A, Fig. A1)",
        "φc per seed by phi_c_stable (G > G_th at every higher φ), averaged over seeds per Γs; \
         every seed's φc must be bracketed by the φ grid. Reproduced: φc(max Γs) < φc(0) in \
         ≥ 97.5 % of resamples, the seed means non-increasing in Γs, and no consecutive pair \
         increasing in ≥ 97.5 % of resamples. Not reproduced: φc(max Γs) > φc(0), or a \
         consecutive increase, in ≥ 97.5 % of resamples",
        &["phi_c"],
    );
    let (Some(dry), Some(wmax)) = (d.dry(), d.wet().last().copied()) else {
        return cl.unresolved(format!(
            "the claim needs Γs = 0 and a Γs > 0; the run has Γs = {}",
            d.gammas
                .iter()
                .map(|g| gs_label(g.gamma_s))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    };
    let all: Vec<&GammaData> = d.gammas.iter().collect();
    let mut cl = cl;
    cl.few = few_seeds(&all);
    let per: Vec<Vec<(Option<f64>, bool)>> =
        d.gammas.iter().map(|g| g.per_seed_phi_c(d.g_th)).collect();
    let bad: Vec<String> = d
        .gammas
        .iter()
        .zip(&per)
        .flat_map(|(g, p)| {
            g.seeds
                .iter()
                .zip(p)
                .filter_map(move |(s, (pc, br))| match (pc, br) {
                    (None, _) => Some(format!("Γs = {} seed {s}: no φc", gs_label(g.gamma_s))),
                    (Some(v), false) => Some(format!(
                        "Γs = {} seed {s}: φc ≤ {} (the lowest φ is already rigid)",
                        gs_label(g.gamma_s),
                        g3(*v)
                    )),
                    _ => None,
                })
        })
        .collect();
    if !bad.is_empty() {
        return cl.unresolved(format!("φc not bracketed: {}", bad.join("; ")));
    }
    let stat = |w: &[usize]| -> Option<Vec<f64>> {
        d.gammas
            .iter()
            .zip(&per)
            .map(|(g, p)| g.mean_of_seeds(&p.iter().map(|x| x.0).collect::<Vec<_>>(), w))
            .collect()
    };
    let (point, samples) = c.boot.eval(stat);
    let Some(point) = point else {
        return cl.unresolved("φc undefined for some Γs");
    };
    let (k0, km) = (c.index(dry), c.index(wmax));
    let diff = |v: &Vec<f64>| v[km] - v[k0];
    let iv = Interval::new(
        diff(&point),
        &samples
            .iter()
            .map(|s| s.as_ref().map(diff))
            .collect::<Vec<_>>(),
    );
    let dec = Share::new(
        Some(diff(&point) < 0.0),
        &samples
            .iter()
            .map(|s| s.as_ref().map(|v| diff(v) < 0.0))
            .collect::<Vec<_>>(),
    );
    let inc = Share::new(
        Some(diff(&point) > 0.0),
        &samples
            .iter()
            .map(|s| s.as_ref().map(|v| diff(v) > 0.0))
            .collect::<Vec<_>>(),
    );
    let monotone = point.windows(2).all(|w| w[1] <= w[0] + 1e-12);
    let mut sig_inc = Vec::new();
    for k in 1..point.len() {
        let sh = Share::new(
            Some(point[k] > point[k - 1]),
            &samples
                .iter()
                .map(|s| s.as_ref().map(|v| v[k] > v[k - 1]))
                .collect::<Vec<_>>(),
        );
        if sh.share >= Q_HI {
            sig_inc.push(format!(
                "{} → {}",
                gs_label(d.gammas[k - 1].gamma_s),
                gs_label(d.gammas[k].gamma_s)
            ));
        }
    }
    let spacing = grid_spacing(&dry.phi);
    let verdict = if dec.share >= Q_HI && diff(&point) < 0.0 && monotone && sig_inc.is_empty() {
        Verdict::Reproduced
    } else if inc.share >= Q_HI || !sig_inc.is_empty() {
        Verdict::NotReproduced
    } else {
        Verdict::NotResolved
    };
    cl.measured = d
        .gammas
        .iter()
        .zip(&point)
        .map(|(g, v)| format!("φc(Γs = {}) = {}", gs_label(g.gamma_s), g3(*v)))
        .collect::<Vec<_>>()
        .join("; ");
    cl.uncertainty = format!(
        "φc(Γs = {}) − φc(0) = {}, 95 % interval {}; negative in {}",
        gs_label(wmax.gamma_s),
        g3(iv.point),
        iv.text(),
        dec.text()
    );
    let mut notes = Vec::new();
    if !sig_inc.is_empty() {
        notes.push(format!(
            "increasing in ≥ 97.5 % of resamples: {}",
            sig_inc.join(", ")
        ));
    }
    if verdict == Verdict::NotResolved && iv.point.abs() < spacing {
        notes.push(format!(
            "the change is smaller than the φ grid's spacing {}",
            g3(spacing)
        ));
    }
    cl.note = notes.join("; ");
    let p =
        format!(
        "Seed-mean φc is {} at Γs = {}. The change from Γs = 0 to Γs = {} is {} (95 % interval \
         {}), negative in {} and positive in {:.1} %. The seed means are {} in Γs.",
        fmt_list(&point),
        d.gammas
            .iter()
            .map(|g| gs_label(g.gamma_s))
            .collect::<Vec<_>>()
            .join(", "),
        gs_label(wmax.gamma_s),
        g3(iv.point),
        iv.text(),
        dec.text(),
        100.0 * inc.share,
        if monotone { "non-increasing" } else { "not monotone" }
    );
    cl.finish(verdict, p)
}

fn grid_spacing(phi: &[f64]) -> f64 {
    let mut d: Vec<f64> = phi.windows(2).map(|w| w[1] - w[0]).collect();
    d.sort_by(f64::total_cmp);
    percentile(&d, 0.5)
}

fn infl_text(set: &InflSet) -> String {
    match &set.point {
        Ok(v) => format!("{} at φ = [{}]", v.len(), fmt_list(v)),
        Err(e) => format!("no fit ({e})"),
    }
}

/// Claim 2 (Sect. 3, Fig. 2): dry `G(phi)` has no inflection point.
pub fn claim_dry_g_no_inflection(c: &Ctx) -> Claim {
    let d = c.d;
    let cl = Claim::new(
        "2",
        "Dry G(φ) has no inflection point (Sect. 3, Fig. 2)",
        format!(
            "inflections of the seed-mean G (observe::curves::inflections, bandwidth h = {}, \
             {}σ significance) from one state below φc to the top, as run.rs's finalize; \
             reproduced: none in the full data and in ≥ 97.5 % of resamples; not reproduced: \
             some in the full data and in ≥ 97.5 % of resamples",
            g3(d.bandwidth),
            crate::measure::observe::curves::INFLECTION_SIGMAS
        ),
        &["G_phi"],
    );
    let Some(dry) = d.dry() else {
        return cl.unresolved("the run has no Γs = 0");
    };
    let mut cl = cl;
    cl.few = few_seeds(&[dry]);
    let set = &c.infl[c.index(dry)].0;
    let point = match &set.point {
        Ok(v) => v.clone(),
        Err(e) => return cl.unresolved(format!("no inflection fit: {e}")),
    };
    let sh = Share::new(
        Some(point.is_empty()),
        &set.samples
            .iter()
            .map(|s| s.as_ref().map(|v| v.is_empty()))
            .collect::<Vec<_>>(),
    );
    cl.measured = format!("Γs = 0: {}", infl_text(set));
    cl.uncertainty = format!("no inflection in {}", sh.text());
    let p = format!(
        "The seed-mean dry G has {} inflection point(s){}; {} of the resamples have none.",
        point.len(),
        if point.is_empty() {
            String::new()
        } else {
            format!(" at φ = {}", fmt_list(&point))
        },
        sh.text()
    );
    cl.finish(sh.verdict(), p)
}

/// The window of the upper inflection of `G` (paper Sect. 3: `phi ≈ 0.63`).
pub const UPPER_INFLECTION: (f64, f64) = (0.61, 0.65);

/// Claim 3 (Sect. 3, Fig. 2): wet `G` has two inflections, the upper one near 0.63.
pub fn claim_wet_g_two_inflections(c: &Ctx) -> Claim {
    let d = c.d;
    let (a, b) = UPPER_INFLECTION;
    let cl = Claim::new(
        "3",
        "Wet G(φ) has two inflection points, the upper one at φ ≈ 0.63 for every Γs > 0 (Sect. 3, Fig. 2)",
        format!(
            "per Γs > 0: exactly 2 inflections of the seed-mean G (bandwidth h = {}, as claim 2) \
             and the upper one in [{a}, {b}]; reproduced per Γs: so in the full data and in \
             ≥ 97.5 % of resamples; not reproduced: not so in the full data and so in ≤ 2.5 % \
             (unless φc is not bracketed or the window is beyond the fit's reach); all Γs \
             must pass",
            g3(d.bandwidth)
        ),
        &["G_phi"],
    );
    let wet = d.wet();
    if wet.is_empty() {
        return cl.unresolved("the run has no Γs > 0");
    }
    let mut cl = cl;
    cl.few = few_seeds(&wet);
    let ok = |v: &Vec<f64>| v.len() == 2 && v[1] >= a && v[1] <= b;
    let mut parts = Vec::new();
    let mut measured = Vec::new();
    let mut unc = Vec::new();
    let mut notes = Vec::new();
    let mut para = Vec::new();
    for gd in &wet {
        let set = &c.infl[c.index(gd)].0;
        measured.push(format!("Γs = {}: {}", gs_label(gd.gamma_s), infl_text(set)));
        let point = match &set.point {
            Ok(v) => v.clone(),
            Err(e) => {
                parts.push(Verdict::NotResolved);
                notes.push(format!(
                    "Γs = {}: no inflection fit: {e}",
                    gs_label(gd.gamma_s)
                ));
                para.push(format!(
                    "At Γs = {} the inflection fit cannot run ({e}).",
                    gs_label(gd.gamma_s)
                ));
                continue;
            }
        };
        let sh = Share::new(
            Some(ok(&point)),
            &set.samples
                .iter()
                .map(|s| s.as_ref().map(ok))
                .collect::<Vec<_>>(),
        );
        let mut v = sh.verdict();
        if v == Verdict::NotReproduced && point.len() < 2 {
            if let Some(why) = lower_reach(gd, c, &point) {
                v = Verdict::NotResolved;
                notes.push(format!("Γs = {}: {why}", gs_label(gd.gamma_s)));
            }
        }
        parts.push(v);
        unc.push(format!(
            "Γs = {}: 2 inflections with the upper in [{a}, {b}] in {}",
            gs_label(gd.gamma_s),
            sh.text()
        ));
        para.push(format!(
            "At Γs = {} the seed-mean G has {} inflection point(s) ({}); {} of the resamples \
             have exactly two with the upper one in [{a}, {b}].",
            gs_label(gd.gamma_s),
            point.len(),
            fmt_list(&point),
            sh.text()
        ));
    }
    cl.measured = measured.join("; ");
    cl.uncertainty = unc.join("; ");
    cl.note = notes.join("; ");
    cl.finish(combine(&parts), para.join(" "))
}

/// Why fewer than two inflections may be the data's reach rather than the physics: `phi_c`
/// not bracketed (the lower inflection may lie below the grid), or the upper window beyond
/// the fit's reach (the fit reports nothing within `h` of the ends).
fn lower_reach(gd: &GammaData, c: &Ctx, _point: &[f64]) -> Option<String> {
    let (_, kc) = gd.phi_c_index(&c.point(), c.d.g_th)?;
    if kc == 0 {
        return Some("φc is not bracketed (the lowest φ is rigid): a lower inflection may lie below the grid".into());
    }
    let h = c.d.bandwidth;
    let lo = gd.phi[kc - 1] + h;
    let hi = gd.phi[gd.phi.len() - 1] - h;
    if UPPER_INFLECTION.0 < lo || UPPER_INFLECTION.1 > hi {
        return Some(format!(
            "the fit reaches φ in [{}, {}] only, not the whole window [{}, {}]",
            g3(lo),
            g3(hi),
            UPPER_INFLECTION.0,
            UPPER_INFLECTION.1
        ));
    }
    None
}

/// Tolerance of claim 4: `P(phi_c) / P(top)` below this.
pub const P_NEAR_ZERO: f64 = 0.05;

/// Claim 4 (Sect. 3, Fig. 3 inset): `P > 0` and close to 0 near `phi_c`.
pub fn claim_p_near_phi_c(c: &Ctx) -> Claim {
    let d = c.d;
    let cl = Claim::new(
        "4",
        "P is positive and almost 0 near φc, for every Γs (Sect. 3, Fig. 3 inset)",
        format!(
            "per Γs, at the first state at or above φc of the seed-mean G: seed-mean P > 0 \
             (95 % interval above 0) and P / P(top φ) < {P_NEAR_ZERO} (95 % interval below); a \
             ratio above the tolerance is not resolved when a P vanishing linearly at the \
             state below φc would exceed it too (grid too coarse)"
        ),
        &["P_phi"],
    );
    let all: Vec<&GammaData> = d.gammas.iter().collect();
    if all.is_empty() {
        return cl.unresolved("no data");
    }
    let mut cl = cl;
    cl.few = few_seeds(&all);
    let (mut parts, mut meas, mut unc, mut notes, mut para) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for gd in all {
        let gl = gs_label(gd.gamma_s);
        let Some((pc, kc)) = gd.phi_c_index(&c.point(), d.g_th) else {
            parts.push(Verdict::NotResolved);
            notes.push(format!("Γs = {gl}: no φc"));
            continue;
        };
        let top = gd.phi.len() - 1;
        if kc == 0 || kc == top {
            parts.push(Verdict::NotResolved);
            notes.push(format!(
                "Γs = {gl}: {}",
                if kc == 0 {
                    "φc not bracketed (the lowest φ is rigid)"
                } else {
                    "φc at the top φ"
                }
            ));
            continue;
        }
        let pk = c.boot.interval(|w| gd.mean("P", w).map(|p| p[kc]));
        let ratio = c.boot.interval(|w| {
            let p = gd.mean("P", w)?;
            (p[top] > 0.0).then(|| p[kc] / p[top])
        });
        let vp = pk.verdict_in(f64::MIN_POSITIVE, f64::INFINITY);
        let mut vr = ratio.verdict_in(f64::NEG_INFINITY, P_NEAR_ZERO);
        let bound = (gd.phi[kc] - gd.phi[kc - 1]) / (gd.phi[top] - gd.phi[kc - 1]);
        if vr != Verdict::Reproduced && bound >= P_NEAR_ZERO {
            vr = Verdict::NotResolved;
            notes.push(format!(
                "Γs = {gl}: a P vanishing linearly at φ = {} would give a ratio {} ≥ {P_NEAR_ZERO} \
                 at φ = {} (grid too coarse)",
                g3(gd.phi[kc - 1]),
                g3(bound),
                g3(gd.phi[kc])
            ));
        }
        parts.push(combine(&[vp, vr]));
        let at_kc: Vec<f64> = gd
            .cols
            .get("P")
            .into_iter()
            .flatten()
            .map(|s| s[kc])
            .filter(|x| x.is_finite())
            .collect();
        let (_, se) = mean_stderr(&at_kc);
        meas.push(format!(
            "Γs = {gl}: φc = {}, P({}) = {} ± {} (s.e. over seeds), P/P({}) = {}",
            g3(pc),
            g3(gd.phi[kc]),
            g3(pk.point),
            g3(se),
            g3(gd.phi[top]),
            g3(ratio.point)
        ));
        unc.push(format!(
            "Γs = {gl}: P {}, ratio {}",
            pk.text(),
            ratio.text()
        ));
        para.push(format!(
            "At Γs = {gl}, P at φ = {} (first state at or above φc = {}) is {} with 95 % \
             interval {} ({} the claimed P > 0), {} of P at φ = {} (interval {}, {} the \
             claimed < {P_NEAR_ZERO}).",
            g3(gd.phi[kc]),
            g3(pc),
            g3(pk.point),
            pk.text(),
            verdict_word(vp),
            g3(ratio.point),
            g3(gd.phi[top]),
            ratio.text(),
            verdict_word(vr)
        ));
    }
    cl.finish_parts(&meas, &unc, &notes, &parts, para, "No Γs")
}

/// Tolerance of claim 5: relative spread of `P` across `Gamma_s` at `phi > 0.65`.
pub const P_SPREAD: f64 = 0.10;

/// Claim 5 (Sect. 3, Fig. 3): for `phi > 0.65`, `P` hardly depends on `Gamma_s`.
pub fn claim_p_high_phi(c: &Ctx) -> Claim {
    let d = c.d;
    let cl = Claim::new(
        "5",
        "For φ > 0.65, P hardly depends on Γs (Sect. 3, Fig. 3)",
        format!(
            "at every φ > 0.65 sampled for all Γs: (max − min) / mean over Γs of the seed-mean \
             P; the largest over those φ must be < {P_SPREAD} (95 % interval)"
        ),
        &["P_phi"],
    );
    let all: Vec<&GammaData> = d.gammas.iter().collect();
    if all.len() < 2 {
        return cl.unresolved("fewer than 2 Γs in the run");
    }
    let mut cl = cl;
    cl.few = few_seeds(&all);
    let phis: Vec<f64> = all[0]
        .phi
        .iter()
        .copied()
        .filter(|&p| {
            p > 0.65
                && all
                    .iter()
                    .all(|g| g.phi.iter().any(|q| (q - p).abs() < 1e-9))
        })
        .collect();
    if phis.is_empty() {
        return cl.unresolved("no φ > 0.65 sampled for every Γs");
    }
    let idx = |g: &GammaData, p: f64| {
        g.phi
            .iter()
            .position(|q| (q - p).abs() < 1e-9)
            .expect("common")
    };
    let spreads = |w: &[usize]| -> Option<Vec<f64>> {
        let curves: Vec<Vec<f64>> = all.iter().map(|g| g.mean("P", w)).collect::<Option<_>>()?;
        phis.iter()
            .map(|&p| {
                let v: Vec<f64> = all
                    .iter()
                    .zip(&curves)
                    .map(|(g, cv)| cv[idx(g, p)])
                    .collect();
                relative_spread(&v)
            })
            .collect()
    };
    let iv = c
        .boot
        .interval(|w| spreads(w).map(|v| v.iter().copied().fold(f64::NEG_INFINITY, f64::max)));
    let point = spreads(&c.point()).unwrap_or_default();
    let v = iv.verdict_in(f64::NEG_INFINITY, P_SPREAD);
    cl.measured = phis
        .iter()
        .zip(&point)
        .map(|(p, s)| format!("φ = {}: spread {}", g3(*p), g3(*s)))
        .collect::<Vec<_>>()
        .join("; ");
    cl.uncertainty = format!(
        "largest spread {}, 95 % interval {}",
        g3(iv.point),
        iv.text()
    );
    let p = format!(
        "Over the {} state(s) with φ > 0.65, the largest relative spread of P across the {} Γs \
         is {} (95 % interval {}), {} the claimed < {P_SPREAD}.",
        phis.len(),
        all.len(),
        g3(iv.point),
        iv.text(),
        verdict_word(v)
    );
    cl.finish(v, p)
}

/// Tolerance of claim 6: the dip of `B` in units of its median magnitude above `phi_c`.
pub const B_DIP: f64 = 0.10;

/// Claim 6 (Sect. 3, Fig. 4): wet `B` non-monotonic, rising sharply towards `phi_c`; dry
/// `B` not non-monotonic. `col` is `B` or `B_linear`.
pub fn claim_b(c: &Ctx, col: &str, id: &str) -> Claim {
    let d = c.d;
    let cl = Claim::new(
        id,
        &format!(
            "Wet B(φ) is non-monotonic and rises sharply as φ → φc; dry B is not non-monotonic \
             (Sect. 3, Fig. 4; column {col})"
        ),
        format!(
            "over the states at or above φc: kmin = argmin of the seed-mean {col} (full data), \
             dip = min(B(first) − B(kmin), B(top) − B(kmin)) / median |B| (full data); wet (every Γs > 0): dip \
             > {B_DIP}; dry: dip < {B_DIP} (95 % intervals); ≥ 3 states needed"
        ),
        &["B_phi"],
    );
    let mut cl = cl;
    let gds = match dry_and_wet(d, &mut cl) {
        Ok(gds) => gds,
        Err(why) => return cl.unresolved(why),
    };
    if !d.gammas.iter().any(|g| g.has(col)) {
        return cl.unresolved(format!("summary.csv has no {col} values"));
    }
    let (mut parts, mut meas, mut unc, mut notes, mut para) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for gd in gds {
        let gl = gs_label(gd.gamma_s);
        let wet = gd.gamma_s > 0.0;
        let kc = match bracketed_kc(gd, c) {
            Ok(k) => k,
            Err(why) => {
                parts.push(Verdict::NotResolved);
                notes.push(format!("Γs = {gl}: {why}"));
                continue;
            }
        };
        let Some(bp) = gd.mean(col, &c.point()) else {
            parts.push(Verdict::NotResolved);
            notes.push(format!("Γs = {gl}: no {col}"));
            continue;
        };
        let ks: Vec<usize> = (kc..gd.phi.len()).filter(|&k| bp[k].is_finite()).collect();
        if ks.len() < 3 {
            parts.push(Verdict::NotResolved);
            notes.push(format!(
                "Γs = {gl}: {} state(s) with {col} above φc",
                ks.len()
            ));
            continue;
        }
        let bsel: Vec<f64> = ks.iter().map(|&k| bp[k]).collect();
        let kmin = (0..bsel.len())
            .min_by(|&a, &b| bsel[a].total_cmp(&bsel[b]))
            .expect("nonempty");
        let mut abs: Vec<f64> = bsel.iter().map(|v| v.abs()).collect();
        abs.sort_by(f64::total_cmp);
        let scale = percentile(&abs, 0.5);
        let iv = c.boot.interval(|w| {
            let b = gd.mean(col, w)?;
            let sel: Vec<f64> = ks.iter().map(|&k| b[k]).collect();
            b_dip(&sel, kmin, scale)
        });
        let v = if wet {
            iv.verdict_in(B_DIP, f64::INFINITY)
        } else {
            iv.verdict_in(f64::NEG_INFINITY, B_DIP)
        };
        if wet && v == Verdict::NotReproduced {
            notes.push(format!(
                "Γs = {gl}: a rise of {col} closer to φc than the φ spacing {} is not sampled",
                g3(grid_spacing(&gd.phi))
            ));
        }
        parts.push(v);
        meas.push(format!(
            "Γs = {gl}: {col}({}) = {}, min {} at φ = {}, {col}({}) = {}, dip {}",
            g3(gd.phi[ks[0]]),
            g3(bsel[0]),
            g3(bsel[kmin]),
            g3(gd.phi[ks[kmin]]),
            g3(gd.phi[ks[ks.len() - 1]]),
            g3(bsel[bsel.len() - 1]),
            g3(iv.point)
        ));
        unc.push(format!("Γs = {gl}: dip {}", iv.text()));
        para.push(format!(
            "At Γs = {gl}, {col} is {} at the first state above φc (φ = {}), {} at its minimum \
             (φ = {}) and {} at the top; the dip is {} of the median |{col}| (95 % interval {}), {} the \
             claimed {} {B_DIP}.",
            g3(bsel[0]),
            g3(gd.phi[ks[0]]),
            g3(bsel[kmin]),
            g3(gd.phi[ks[kmin]]),
            g3(bsel[bsel.len() - 1]),
            g3(iv.point),
            iv.text(),
            verdict_word(v),
            if wet { ">" } else { "<" }
        ));
    }
    cl.finish_parts(&meas, &unc, &notes, &parts, para, "No Γs")
}

/// Claim 6c's windows: the chord of `B` over the first `BRANCH_NEAR` above the onset, over
/// the next `BRANCH_NEXT − BRANCH_NEAR`, and over as much at the top of the branch.
pub const BRANCH_NEAR: f64 = 0.005;
pub const BRANCH_NEXT: f64 = 0.02;
/// Claim 6c's onset: the compression `phi` from which `P` stays above this share of `P` at
/// the top of the branch.
pub const BRANCH_P_FRAC: f64 = 1e-4;

/// Chord moduli of one compression branch (claim 6c).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BranchChords {
    /// The compression step (the median spacing of the branch).
    pub step: f64,
    /// The onset: the first compression `phi` from which `P > BRANCH_P_FRAC P(top)`.
    pub phi_on: f64,
    /// `phi (P(b) − P(a)) / (b − a)` with `phi` the middle of `[a, b]`, over
    /// `[phi_on, phi_on + BRANCH_NEAR]`,
    pub b_near: f64,
    /// over `[phi_on + BRANCH_NEAR, phi_on + BRANCH_NEXT]`,
    pub b_next: f64,
    /// and over the last `BRANCH_NEXT − BRANCH_NEAR` of the branch.
    pub b_top: f64,
}

/// [`BranchChords`] of a branch `(phi, P)` sorted by `phi` (SPEC §3.4: `B = phi dP/dphi`,
/// here as chords over windows of several compression steps), or why it has none.
pub fn branch_chords(rows: &[(f64, f64)]) -> Result<BranchChords, String> {
    if rows.len() < 3 {
        return Err(format!("{} compression step(s)", rows.len()));
    }
    let mut steps: Vec<f64> = rows.windows(2).map(|w| w[1].0 - w[0].0).collect();
    steps.sort_by(f64::total_cmp);
    let step = percentile(&steps, 0.5);
    if !(step > 0.0 && step <= 0.5 * BRANCH_NEAR + 1e-12) {
        return Err(format!(
            "the compression step {} is coarser than {} (half the first window)",
            g3(step),
            g3(0.5 * BRANCH_NEAR)
        ));
    }
    let (phi_top, p_top) = rows[rows.len() - 1];
    if p_top.is_nan() || p_top <= 0.0 {
        return Err(format!(
            "P ≤ 0 at the top of the branch (φ = {})",
            g3(phi_top)
        ));
    }
    let floor = BRANCH_P_FRAC * p_top;
    let k_on = rows
        .iter()
        .rposition(|r| r.1.is_nan() || r.1 <= floor)
        .map_or(0, |k| k + 1);
    let on = rows[k_on];
    let at = |phi: f64| -> Option<(f64, f64)> {
        let k = rows.partition_point(|r| r.0 < phi - 0.5 * step);
        rows.get(k)
            .copied()
            .filter(|r| (r.0 - phi).abs() <= 0.5 * step)
    };
    let chord = |a: (f64, f64), b: (f64, f64)| 0.5 * (a.0 + b.0) * (b.1 - a.1) / (b.0 - a.0);
    let width = BRANCH_NEXT - BRANCH_NEAR;
    let short = || {
        format!(
            "the branch ends at φ = {}, before φ_on + {} = {}",
            g3(phi_top),
            g3(BRANCH_NEXT + width),
            g3(on.0 + BRANCH_NEXT + width)
        )
    };
    let (Some(a), Some(b), Some(t0)) = (
        at(on.0 + BRANCH_NEAR),
        at(on.0 + BRANCH_NEXT),
        at(phi_top - width),
    ) else {
        return Err(short());
    };
    if t0.0 < b.0 - 0.5 * step {
        return Err(short());
    }
    Ok(BranchChords {
        step,
        phi_on: on.0,
        b_near: chord(on, a),
        b_next: chord(a, b),
        b_top: chord(t0, (phi_top, p_top)),
    })
}

/// Claim 6c (Sect. 3, Fig. 4): claim 6 on the compression branch at the compression's own
/// step (`units/<unit>/compression.csv`, `protocol.dphi` apart) instead of the measured
/// states, so that a rise of `B` closer to `phi_c` than the measured grid is seen. Per seed:
/// the onset of `P > 0` ([`branch_chords`]), which must lie within one measured step (plus
/// one compression step) of the seed's `phi_c` (else `P` is not positive where the packing
/// becomes rigid, and the onset is not `phi_c`); per `Gamma_s`, from the seed means of the
/// chords, rise = min(B_near, B_top) / B_next − 1: above [`B_DIP`] a `B` that falls from
/// `phi_c` and rises again to the top (the wet claim), below it a `B` that does not fall
/// (the dry claim; a `P` linear in `phi − phi_c` gives about 0).
pub fn claim_b_branch(c: &Ctx) -> Claim {
    let d = c.d;
    let cl = Claim::new(
        "6c",
        "Wet B(φ) is non-monotonic and rises sharply as φ → φc; dry B is not non-monotonic \
         (Sect. 3, Fig. 4; B = φ dP/dφ along the compression branch at its own step)",
        format!(
            "per seed, from units/*/compression.csv: the onset φ_on (P > {BRANCH_P_FRAC} P(top) \
             from there up), which must lie within one measured φ step (plus one compression \
             step) of the seed's φc; chords B_near over [φ_on, φ_on + {BRANCH_NEAR}], B_next \
             over [φ_on + {BRANCH_NEAR}, φ_on + {BRANCH_NEXT}], B_top over the last {} of the \
             branch; per Γs, from their seed means, rise = min(B_near, B_top) / B_next − 1; \
             wet (every Γs > 0): rise > {B_DIP}; dry: rise < {B_DIP} (95 % intervals)",
            g3(BRANCH_NEXT - BRANCH_NEAR)
        ),
        &["B_phi"],
    );
    let mut cl = cl;
    let gds = match dry_and_wet(d, &mut cl) {
        Ok(gds) => gds,
        Err(why) => return cl.unresolved(why),
    };
    if !d
        .gammas
        .iter()
        .any(|g| g.branch.iter().any(|b| b.is_some()))
    {
        return cl.unresolved("the run folder has no units/*/compression.csv");
    }
    let (mut parts, mut meas, mut unc, mut notes, mut para) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for gd in gds {
        let gl = gs_label(gd.gamma_s);
        let wet = gd.gamma_s > 0.0;
        let phi_c = gd.per_seed_phi_c(d.g_th);
        let mut chords = Vec::new();
        let mut bad = Vec::new();
        for (s, seed) in gd.seeds.iter().enumerate() {
            let got = (|| -> Result<BranchChords, String> {
                let rows = gd.branch[s].as_ref().ok_or("no compression.csv")?;
                let ch = branch_chords(rows)?;
                let pc = match phi_c[s] {
                    (Some(pc), true) => pc,
                    (Some(_), false) => return Err("φc not bracketed".into()),
                    (None, _) => return Err("no φc".into()),
                };
                let k = first_at_or_above(&gd.phi, pc).ok_or("no φc")?;
                let below = if k > 0 { pc - gd.phi[k - 1] } else { 0.0 };
                if (ch.phi_on - pc).abs() > below + ch.step + 1e-9 {
                    return Err(format!(
                        "the onset of P > 0 ({}) is not at φc ({})",
                        g3(ch.phi_on),
                        g3(pc)
                    ));
                }
                Ok(ch)
            })();
            match got {
                Ok(ch) => chords.push(Some(ch)),
                Err(why) => {
                    bad.push(format!("seed {seed}: {why}"));
                    chords.push(None);
                }
            }
        }
        if !bad.is_empty() {
            parts.push(Verdict::NotResolved);
            para.push(format!(
                "At Γs = {gl} the branch cannot test the claim ({}).",
                bad.join(", ")
            ));
            notes.push(format!("Γs = {gl}: {}", bad.join(", ")));
            continue;
        }
        let get = |f: fn(&BranchChords) -> f64| -> Vec<Option<f64>> {
            chords.iter().map(|ch| ch.as_ref().map(f)).collect()
        };
        let (near, next, top) = (get(|c| c.b_near), get(|c| c.b_next), get(|c| c.b_top));
        let means = |w: &[usize]| -> Option<(f64, f64, f64)> {
            Some((
                gd.mean_of_seeds(&near, w)?,
                gd.mean_of_seeds(&next, w)?,
                gd.mean_of_seeds(&top, w)?,
            ))
        };
        let rise = |w: &[usize]| -> Option<f64> {
            let (a, b, t) = means(w)?;
            (b > 0.0).then(|| a.min(t) / b - 1.0)
        };
        let iv = c.boot.interval(rise);
        let v = if wet {
            iv.verdict_in(B_DIP, f64::INFINITY)
        } else {
            iv.verdict_in(f64::NEG_INFINITY, B_DIP)
        };
        parts.push(v);
        let (a, b, t) = means(&c.point()).expect("every seed has chords");
        let ons: Vec<f64> = chords.iter().flatten().map(|c| c.phi_on).collect();
        let lo = ons.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = ons.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        meas.push(format!(
            "Γs = {gl}: φ_on {}–{}, B_near {}, B_next {}, B_top {}, rise {}",
            g3(lo),
            g3(hi),
            g3(a),
            g3(b),
            g3(t),
            g3(iv.point)
        ));
        unc.push(format!("Γs = {gl}: rise {}", iv.text()));
        para.push(format!(
            "At Γs = {gl}, P turns positive at φ_on = {}–{} (over the seeds); B is {} over the \
             first {BRANCH_NEAR} above it, {} over the next {} and {} at the top of the branch; \
             the rise min(B_near, B_top) / B_next − 1 is {} (95 % interval {}), {} the claimed \
             {} {B_DIP}.",
            g3(lo),
            g3(hi),
            g3(a),
            g3(b),
            g3(BRANCH_NEXT - BRANCH_NEAR),
            g3(t),
            g3(iv.point),
            iv.text(),
            verdict_word(v),
            if wet { ">" } else { "<" }
        ));
    }
    cl.finish_parts(&meas, &unc, &notes, &parts, para, "No Γs")
}

/// Claim 7 (Sect. 4.1, Fig. 5): `Z − Z_iso` has two inflections at about those of `G`.
pub fn claim_z_inflections(c: &Ctx) -> Claim {
    let d = c.d;
    let h = d.bandwidth;
    let cl = Claim::new(
        "7",
        "Z − Z_iso has two inflection points at about the φ of those of G, for Γs > 0 (Sect. 4.1, Fig. 5)",
        format!(
            "per Γs > 0: inflections of the seed-mean Z − 6 and of G (as claim 2) on the same \
             resample; both exactly 2 and each pair within h = {} (the fit's bandwidth); \
             reproduced: so in the full data and ≥ 97.5 % of resamples; not reproduced: Z − 6 \
             has 2 inflections in ≤ 2.5 % of resamples (and not in the full data), or both \
             have 2 in ≥ 97.5 % but they are close in ≤ 2.5 %",
            g3(h)
        ),
        &["Z_phi", "G_phi"],
    );
    let wet = d.wet();
    if wet.is_empty() {
        return cl.unresolved("the run has no Γs > 0");
    }
    let mut cl = cl;
    cl.few = few_seeds(&wet);
    let close = |g: &Vec<f64>, z: &Vec<f64>| {
        g.len() == 2 && z.len() == 2 && (g[0] - z[0]).abs() <= h && (g[1] - z[1]).abs() <= h
    };
    let (mut parts, mut meas, mut unc, mut notes, mut para) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for gd in wet {
        let gl = gs_label(gd.gamma_s);
        let (gset, zset) = &c.infl[c.index(gd)];
        meas.push(format!(
            "Γs = {gl}: Z − 6 {}; G {}",
            infl_text(zset),
            infl_text(gset)
        ));
        let (Ok(gp), Ok(zp)) = (&gset.point, &zset.point) else {
            parts.push(Verdict::NotResolved);
            notes.push(format!("Γs = {gl}: no inflection fit (see measured)"));
            continue;
        };
        let pair = |k: usize| -> Option<(&Vec<f64>, &Vec<f64>)> {
            Some((gset.samples[k].as_ref()?, zset.samples[k].as_ref()?))
        };
        let n = c.boot.samples.len();
        let sh_close = Share::new(
            Some(close(gp, zp)),
            &(0..n)
                .map(|k| pair(k).map(|(g, z)| close(g, z)))
                .collect::<Vec<_>>(),
        );
        let sh_z2 = Share::new(
            Some(zp.len() == 2),
            &zset
                .samples
                .iter()
                .map(|s| s.as_ref().map(|v| v.len() == 2))
                .collect::<Vec<_>>(),
        );
        let sh_both = Share::new(
            Some(zp.len() == 2 && gp.len() == 2),
            &(0..n)
                .map(|k| pair(k).map(|(g, z)| g.len() == 2 && z.len() == 2))
                .collect::<Vec<_>>(),
        );
        let mut v = if sh_close.verdict() == Verdict::Reproduced {
            Verdict::Reproduced
        } else if sh_z2.verdict() == Verdict::NotReproduced
            || (sh_both.verdict() == Verdict::Reproduced
                && sh_close.verdict() == Verdict::NotReproduced)
        {
            Verdict::NotReproduced
        } else {
            Verdict::NotResolved
        };
        if v == Verdict::NotReproduced && zp.len() < 2 {
            if let Some(why) = lower_reach(gd, c, zp) {
                v = Verdict::NotResolved;
                notes.push(format!("Γs = {gl}: {why}"));
            }
        }
        parts.push(v);
        unc.push(format!(
            "Γs = {gl}: both 2 and within h in {}; Z − 6 with 2 in {}",
            sh_close.text(),
            sh_z2.text()
        ));
        para.push(format!(
            "At Γs = {gl}, Z − Z_iso has {} inflection point(s) ({}) and G has {} ({}); {} of the \
             resamples have two of each within h = {} of one another, and {} have two for Z − Z_iso.",
            zp.len(),
            fmt_list(zp),
            gp.len(),
            fmt_list(gp),
            sh_close.text(),
            g3(h),
            sh_z2.text()
        ));
    }
    cl.finish_parts(&meas, &unc, &notes, &parts, para, "No Γs")
}
