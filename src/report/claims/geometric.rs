//! The geometrical statements (Sect. 4.2–4.3, Figs. 6–9): claims 8–11 (`g(r)`, `Psi_±`,
//! `p(V*)`, `Var(V*)`).

use super::claim::*;
use super::data::*;
use super::stats::*;

/// The wet `Gamma_s` of the paper's panels (Figs. 6, 8).
pub const PANEL_GAMMA_S: f64 = 3e-3;

/// Claim 8 (Sect. 4.2, Fig. 6): the first peak of `g(r)` near `phi_c` is at `r = d` dry and
/// at `r = d − delta_0` wet (`Gamma_s = 3e-3`).
pub fn claim_gr_peak(c: &Ctx) -> Claim {
    let d = c.d;
    let cl = Claim::new(
        "8",
        "The first peak of g(r) is at r = d (dry) and moves to r = d − δ0 (wet, Γs = 3e-3) as φ → φc (Sect. 4.2, Fig. 6)",
        "at the first state at or above φc: the bin centre of the largest seed-mean g(r) in \
         [d − δ0 − 0.1, d + 0.1]; dry: within [d − w, d + w] (w the bin width); wet: within \
         [d − δ0 − w, d − δ0/2] (nearer d − δ0 than d), which needs δ0 ≥ w; 95 % intervals; \
         δ0 = f0 / k_n of the run's convention",
        &["gr_panels"],
    );
    let Some(dry) = d.dry() else {
        return cl.unresolved("the run has no Γs = 0");
    };
    let Some(wet) = d.gamma(PANEL_GAMMA_S) else {
        return cl.unresolved("the run has no Γs = 3e-3 (the paper's panel)");
    };
    let mut cl = cl;
    cl.few = few_seeds(&[dry, wet]);
    let (mut parts, mut meas, mut unc, mut notes, mut para) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for gd in [dry, wet] {
        let gl = gs_label(gd.gamma_s);
        let d0 = d.delta_0(gd.gamma_s);
        let Some((_, kc)) = gd.phi_c_index(&c.point(), d.g_th) else {
            parts.push(Verdict::NotResolved);
            notes.push(format!("Γs = {gl}: no φc"));
            continue;
        };
        if kc == 0 {
            parts.push(Verdict::NotResolved);
            notes.push(format!(
                "Γs = {gl}: φc not bracketed (the lowest φ is rigid)"
            ));
            continue;
        }
        let have = gd.seeds_with(FileKind::Gr, kc);
        if have < gd.seeds.len() || have < 2 {
            parts.push(Verdict::NotResolved);
            notes.push(format!(
                "Γs = {gl}: g(r) files of {have} of {} seeds at φ = {} (observe.gr off?)",
                gd.seeds.len(),
                g3(gd.phi[kc])
            ));
            continue;
        }
        let range = (1.0 - d0 - 0.1, 1.1);
        let peak = |w: &[usize], k: usize| {
            gd.mean_file_profile(FileKind::Gr, k, w)
                .and_then(|p| peak_position(&p, range.0, range.1))
        };
        let bin = gd
            .mean_file_profile(FileKind::Gr, kc, &c.point())
            .map(|p| p.spacing())
            .unwrap_or(f64::NAN);
        let iv = c.boot.interval(|w| peak(w, kc));
        let top = gd.phi.len() - 1;
        let top_peak = peak(&c.point(), top);
        let (a, b) = if gd.gamma_s > 0.0 {
            (1.0 - d0 - bin, 1.0 - 0.5 * d0)
        } else {
            (1.0 - bin, 1.0 + bin)
        };
        let v = if gd.gamma_s > 0.0 && d0 < bin {
            notes.push(format!(
                "Γs = {gl}: δ0 = {} is smaller than the bin width {}: d and d − δ0 are not told apart",
                g3(d0),
                g3(bin)
            ));
            Verdict::NotResolved
        } else {
            iv.verdict_in(a, b)
        };
        parts.push(v);
        meas.push(format!(
            "Γs = {gl}: peak at r = {} (φ = {}; r = {} at φ = {}), δ0 = {}, bin {}",
            g3(iv.point),
            g3(gd.phi[kc]),
            top_peak.map_or("-".into(), g3),
            g3(gd.phi[top]),
            g3(d0),
            g3(bin)
        ));
        unc.push(format!("Γs = {gl}: peak {}", iv.text()));
        para.push(format!(
            "At Γs = {gl} (δ0 = {}), the first peak of the seed-mean g(r) at φ = {} is at r = {} \
             (95 % interval {}), {} the claimed window [{}, {}] around r = {}; at the top φ = {} \
             it is at r = {}.",
            g3(d0),
            g3(gd.phi[kc]),
            g3(iv.point),
            iv.text(),
            verdict_word(v),
            g3(a),
            g3(b),
            g3(1.0 - d0),
            g3(gd.phi[top]),
            top_peak.map_or("-".into(), g3)
        ));
    }
    cl.finish_parts(&meas, &unc, &notes, &parts, para, "No Γs")
}

/// Tolerances of claim 9.
pub const PSI_HIGH: f64 = 0.9;
pub const PSI_HALF: (f64, f64) = (0.4, 0.6);
/// The lowest top `phi` that counts as "high `phi`" in claim 9.
pub const HIGH_PHI: f64 = 0.68;

/// Claim 9 (Sect. 4.2, Fig. 7): `Psi_+ → 1` at high `phi`; `Psi_±` → 0.5 as `phi → phi_c`.
pub fn claim_psi(c: &Ctx) -> Claim {
    let d = c.d;
    let cl = Claim::new(
        "9",
        "Ψ+ → 1 at high φ; Ψ+ and Ψ− → 0.5 as φ → φc, for Γs > 0 (Sect. 4.2, Fig. 7)",
        format!(
            "per Γs > 0, seed means: Ψ+ at the top φ (≥ {HIGH_PHI}) ≥ {PSI_HIGH}; Ψ+ and Ψ− at the \
             first state at or above φc in [{}, {}]; 95 % intervals",
            PSI_HALF.0, PSI_HALF.1
        ),
        &["psi_phi"],
    );
    let wet = d.wet();
    if wet.is_empty() {
        return cl.unresolved("the run has no Γs > 0");
    }
    let mut cl = cl;
    cl.few = few_seeds(&wet);
    if !wet.iter().all(|g| g.has("psi_plus") && g.has("psi_minus")) {
        return cl.unresolved("summary.csv lacks psi_plus or psi_minus values");
    }
    let (mut parts, mut meas, mut unc, mut notes, mut para) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for gd in wet {
        let gl = gs_label(gd.gamma_s);
        let top = gd.phi.len() - 1;
        let at =
            |col: &'static str, k: usize| c.boot.interval(move |w| gd.mean(col, w).map(|v| v[k]));
        let hi = at("psi_plus", top);
        let v_hi = if gd.phi[top] < HIGH_PHI {
            notes.push(format!(
                "Γs = {gl}: the top φ = {} is below {HIGH_PHI}",
                g3(gd.phi[top])
            ));
            Verdict::NotResolved
        } else {
            hi.verdict_in(PSI_HIGH, f64::INFINITY)
        };
        let kc = match gd.phi_c_index(&c.point(), d.g_th) {
            Some((_, k)) if k > 0 => Some(k),
            Some(_) => {
                notes.push(format!(
                    "Γs = {gl}: φc not bracketed (the lowest φ is rigid)"
                ));
                None
            }
            None => {
                notes.push(format!("Γs = {gl}: no φc"));
                None
            }
        };
        let (v_lo, lo_text) = match kc {
            Some(k) => {
                let pp = at("psi_plus", k);
                let pm = at("psi_minus", k);
                let v = combine(&[
                    pp.verdict_in(PSI_HALF.0, PSI_HALF.1),
                    pm.verdict_in(PSI_HALF.0, PSI_HALF.1),
                ]);
                meas.push(format!(
                    "Γs = {gl}: Ψ+({}) = {}; Ψ+({}) = {}, Ψ−({}) = {}",
                    g3(gd.phi[top]),
                    g3(hi.point),
                    g3(gd.phi[k]),
                    g3(pp.point),
                    g3(gd.phi[k]),
                    g3(pm.point)
                ));
                unc.push(format!(
                    "Γs = {gl}: Ψ+(top) {}, Ψ+(φc) {}, Ψ−(φc) {}",
                    hi.text(),
                    pp.text(),
                    pm.text()
                ));
                (
                    v,
                    format!(
                        "at φ = {} (first state at or above φc) Ψ+ = {} (interval {}) and Ψ− = {} \
                         (interval {}), {} the claimed [{}, {}]",
                        g3(gd.phi[k]),
                        g3(pp.point),
                        pp.text(),
                        g3(pm.point),
                        pm.text(),
                        verdict_word(v),
                        PSI_HALF.0,
                        PSI_HALF.1
                    ),
                )
            }
            None => {
                meas.push(format!(
                    "Γs = {gl}: Ψ+({}) = {}",
                    g3(gd.phi[top]),
                    g3(hi.point)
                ));
                unc.push(format!("Γs = {gl}: Ψ+(top) {}", hi.text()));
                (Verdict::NotResolved, "near φc it cannot be tested".into())
            }
        };
        parts.push(combine(&[v_hi, v_lo]));
        para.push(format!(
            "At Γs = {gl}, Ψ+ at the top φ = {} is {} (95 % interval {}, {} the claimed ≥ \
             {PSI_HIGH}); {lo_text}.",
            g3(gd.phi[top]),
            g3(hi.point),
            hi.text(),
            verdict_word(v_hi)
        ));
    }
    cl.measured = meas.join("; ");
    cl.uncertainty = unc.join("; ");
    cl.note = notes.join("; ");
    cl.finish(combine(&parts), para.join(" "))
}

/// Tolerance of claim 10: the ratio of the widths of `p(V*)` near `phi_c` and at the top.
pub const WIDTH_RATIO: f64 = 0.10;

/// Claim 10 (Sect. 4.3, Fig. 8): dry `p(V*)` nearly independent of `phi`; wet broadens and
/// its peak moves to lower `V*` as `phi → phi_c`.
pub fn claim_voronoi_pdf(c: &Ctx) -> Claim {
    let d = c.d;
    let cl = Claim::new(
        "10",
        "Dry p(V*) is nearly independent of φ; wet p(V*) (Γs = 3e-3) broadens and its peak moves to lower V* as φ → φc (Sect. 4.3, Fig. 8)",
        format!(
            "between the first state at or above φc and the top φ: width ratio √(Var(V*)_φc / \
             Var(V*)_top) from voronoi_var, and the shift of the peak (bin centre of the \
             largest seed-mean p(V*)) with tolerance one bin (the larger of the two); dry: \
             ratio in [{}, {}] and |shift| ≤ one bin; wet: ratio > {} and shift < −one bin; \
             95 % intervals",
            1.0 - WIDTH_RATIO,
            1.0 + WIDTH_RATIO,
            1.0 + WIDTH_RATIO
        ),
        &["voronoi_pdf", "voronoi_var"],
    );
    let Some(dry) = d.dry() else {
        return cl.unresolved("the run has no Γs = 0");
    };
    let Some(wet) = d.gamma(PANEL_GAMMA_S) else {
        return cl.unresolved("the run has no Γs = 3e-3 (the paper's panel)");
    };
    let mut cl = cl;
    cl.few = few_seeds(&[dry, wet]);
    if !(dry.has("voronoi_var") && wet.has("voronoi_var")) {
        return cl.unresolved("summary.csv has no voronoi_var values (observe.voronoi off?)");
    }
    let (mut parts, mut meas, mut unc, mut notes, mut para) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for gd in [dry, wet] {
        let gl = gs_label(gd.gamma_s);
        let is_wet = gd.gamma_s > 0.0;
        let top = gd.phi.len() - 1;
        let kc = match gd.phi_c_index(&c.point(), d.g_th) {
            Some((_, k)) if k > 0 && k < top => k,
            Some((_, k)) => {
                parts.push(Verdict::NotResolved);
                notes.push(format!(
                    "Γs = {gl}: {}",
                    if k == 0 {
                        "φc not bracketed (the lowest φ is rigid)"
                    } else {
                        "φc at the top φ"
                    }
                ));
                continue;
            }
            None => {
                parts.push(Verdict::NotResolved);
                notes.push(format!("Γs = {gl}: no φc"));
                continue;
            }
        };
        let width = c.boot.interval(|w| {
            let v = gd.mean("voronoi_var", w)?;
            (v[top] > 0.0 && v[kc] >= 0.0).then(|| (v[kc] / v[top]).sqrt())
        });
        let vw = if is_wet {
            width.verdict_in(1.0 + WIDTH_RATIO, f64::INFINITY)
        } else {
            width.verdict_in(1.0 - WIDTH_RATIO, 1.0 + WIDTH_RATIO)
        };
        let files = gd
            .seeds_with(FileKind::Pdf, kc)
            .min(gd.seeds_with(FileKind::Pdf, top));
        let (vs, shift_text) = if files < gd.seeds.len() {
            notes.push(format!(
                "Γs = {gl}: p(V*) files of {files} of {} seeds",
                gd.seeds.len()
            ));
            (
                Verdict::NotResolved,
                "the p(V*) files are missing".to_string(),
            )
        } else {
            let prof = |w: &[usize], k: usize| gd.mean_file_profile(FileKind::Pdf, k, w);
            let bin = [kc, top]
                .iter()
                .filter_map(|&k| prof(&c.point(), k).map(|p| p.spacing()))
                .fold(0.0f64, f64::max);
            let shift = c.boot.interval(|w| {
                let lo = peak_position(&prof(w, kc)?, f64::NEG_INFINITY, f64::INFINITY)?;
                let hi = peak_position(&prof(w, top)?, f64::NEG_INFINITY, f64::INFINITY)?;
                Some(lo - hi)
            });
            let v = if is_wet {
                shift.verdict_in(f64::NEG_INFINITY, -bin)
            } else {
                shift.verdict_in(-bin, bin)
            };
            unc.push(format!(
                "Γs = {gl}: width ratio {}, peak shift {}",
                width.text(),
                shift.text()
            ));
            meas.push(format!(
                "Γs = {gl}: width ratio {} and peak shift {} (bin {}) between φ = {} and {}",
                g3(width.point),
                g3(shift.point),
                g3(bin),
                g3(gd.phi[kc]),
                g3(gd.phi[top])
            ));
            (
                v,
                format!(
                    "the peak of p(V*) moves by {} (95 % interval {}, one bin = {}), {} the \
                     claimed {}",
                    g3(shift.point),
                    shift.text(),
                    g3(bin),
                    verdict_word(v),
                    if is_wet {
                        "shift below −one bin"
                    } else {
                        "|shift| ≤ one bin"
                    }
                ),
            )
        };
        if vs == Verdict::NotResolved && files < gd.seeds.len() {
            meas.push(format!(
                "Γs = {gl}: width ratio {} between φ = {} and {}",
                g3(width.point),
                g3(gd.phi[kc]),
                g3(gd.phi[top])
            ));
            unc.push(format!("Γs = {gl}: width ratio {}", width.text()));
        }
        parts.push(combine(&[vw, vs]));
        para.push(format!(
            "At Γs = {gl}, from φ = {} down to φ = {} the width of p(V*) changes by a factor {} \
             (95 % interval {}, {} the claimed {}), and {shift_text}.",
            g3(gd.phi[top]),
            g3(gd.phi[kc]),
            g3(width.point),
            width.text(),
            verdict_word(vw),
            if is_wet {
                format!("> {}", 1.0 + WIDTH_RATIO)
            } else {
                format!("[{}, {}]", 1.0 - WIDTH_RATIO, 1.0 + WIDTH_RATIO)
            }
        ));
    }
    cl.finish_parts(&meas, &unc, &notes, &parts, para, "No Γs")
}

/// Tolerances of claim 11: relative spread across `Gamma_s`, and the rise below 0.63.
pub const VAR_COLLAPSE: f64 = 0.20;
pub const VAR_RISE: f64 = 0.20;
/// Where the variance starts to rise (paper Sect. 4.3: near the upper inflection of `G`).
pub const VAR_KNEE: f64 = 0.63;

/// Claim 11 (Sect. 4.3, Fig. 9): `Var(V*)` of all `Gamma_s` on one curve, rising below
/// `phi ≈ 0.63`.
pub fn claim_voronoi_var(c: &Ctx) -> Claim {
    let d = c.d;
    let cl = Claim::new(
        "11",
        "Var(V*) of all Γs collapses on one curve, which rises as φ decreases below about 0.63 (Sect. 4.3, Fig. 9)",
        format!(
            "seed-mean Var(V*) at states at or above each Γs's φc; (a) at every φ shared by ≥ 2 \
             Γs: (max − min)/mean < {VAR_COLLAPSE}, largest over φ; (b) every Γs with φc at least \
             one grid step below the state φ63 nearest {VAR_KNEE}: Var(φc)/Var(φ63) > {} ; (c) \
             every Γs: Var(max(φc, φ63))/Var(top) in [{}, {}]; 95 % intervals",
            1.0 + VAR_RISE,
            g3(1.0 / (1.0 + VAR_RISE)),
            1.0 + VAR_RISE
        ),
        &["voronoi_var"],
    );
    let gds: Vec<&GammaData> = d.gammas.iter().filter(|g| g.has("voronoi_var")).collect();
    if gds.is_empty() {
        return cl.unresolved("summary.csv has no voronoi_var values (observe.voronoi off?)");
    }
    if gds.len() < 2 {
        return cl.unresolved("fewer than 2 Γs with voronoi_var");
    }
    let mut cl = cl;
    cl.few = few_seeds(&gds);
    let mut kcs = Vec::new();
    for gd in &gds {
        match gd.phi_c_index(&c.point(), d.g_th) {
            Some((_, k)) if k > 0 => kcs.push(k),
            _ => {
                return cl.unresolved(format!(
                    "φc of Γs = {} not bracketed or absent",
                    gs_label(gd.gamma_s)
                ))
            }
        }
    }
    let (mut parts, mut meas, mut unc, mut notes, mut para) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    // (a) collapse
    let mut phis: Vec<f64> = Vec::new();
    for (gd, &kc) in gds.iter().zip(&kcs) {
        for &p in &gd.phi[kc..] {
            if !phis.iter().any(|q| (q - p).abs() < 1e-9) {
                phis.push(p);
            }
        }
    }
    phis.sort_by(f64::total_cmp);
    let members = |p: f64| -> Vec<(usize, usize)> {
        gds.iter()
            .zip(&kcs)
            .enumerate()
            .filter_map(|(i, (gd, &kc))| {
                let k = gd.phi.iter().position(|q| (q - p).abs() < 1e-9)?;
                (k >= kc).then_some((i, k))
            })
            .collect()
    };
    let shared: Vec<f64> = phis
        .iter()
        .copied()
        .filter(|&p| members(p).len() >= 2)
        .collect();
    if shared.is_empty() {
        parts.push(Verdict::NotResolved);
        notes.push("no φ above φc of 2 or more Γs".into());
    } else {
        let iv = c.boot.interval(|w| {
            let curves: Vec<Vec<f64>> = gds
                .iter()
                .map(|g| g.mean("voronoi_var", w))
                .collect::<Option<_>>()?;
            let mut worst = f64::NEG_INFINITY;
            for &p in &shared {
                let v: Vec<f64> = members(p).iter().map(|&(i, k)| curves[i][k]).collect();
                worst = worst.max(relative_spread(&v)?);
            }
            Some(worst)
        });
        let v = iv.verdict_in(f64::NEG_INFINITY, VAR_COLLAPSE);
        parts.push(v);
        meas.push(format!(
            "collapse: largest spread {} over {} φ",
            g3(iv.point),
            shared.len()
        ));
        unc.push(format!("spread {}", iv.text()));
        para.push(format!(
            "Over the {} φ shared by at least two Γs above their φc, the largest relative spread \
             of Var(V*) is {} (95 % interval {}), {} the claimed < {VAR_COLLAPSE}.",
            shared.len(),
            g3(iv.point),
            iv.text(),
            verdict_word(v)
        ));
    }
    // (b) rise below 0.63 and (c) flat above
    let mut rise_tested = false;
    for (gd, &kc) in gds.iter().zip(&kcs) {
        let gl = gs_label(gd.gamma_s);
        let top = gd.phi.len() - 1;
        let half = 0.5 * gd.phi.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max) + 1e-9;
        let k63 = (0..gd.phi.len())
            .filter(|&k| (gd.phi[k] - VAR_KNEE).abs() <= half)
            .min_by(|&a, &b| {
                (gd.phi[a] - VAR_KNEE)
                    .abs()
                    .total_cmp(&(gd.phi[b] - VAR_KNEE).abs())
                    .then(b.cmp(&a))
            });
        let Some(k63) = k63 else {
            notes.push(format!("Γs = {gl}: no state near φ = {VAR_KNEE}"));
            parts.push(Verdict::NotResolved);
            continue;
        };
        let ratio = |a: usize, b: usize| {
            c.boot.interval(move |w| {
                let v = gd.mean("voronoi_var", w)?;
                (v[b] > 0.0).then(|| v[a] / v[b])
            })
        };
        if k63 > 0 && kc < k63 && gd.phi[kc] <= gd.phi[k63] - (gd.phi[k63] - gd.phi[k63 - 1]) + 1e-9
        {
            rise_tested = true;
            let iv = ratio(kc, k63);
            let v = iv.verdict_in(1.0 + VAR_RISE, f64::INFINITY);
            parts.push(v);
            meas.push(format!(
                "Γs = {gl}: Var({})/Var({}) = {}",
                g3(gd.phi[kc]),
                g3(gd.phi[k63]),
                g3(iv.point)
            ));
            unc.push(format!("Γs = {gl} rise {}", iv.text()));
            para.push(format!(
                "At Γs = {gl}, Var(V*) at φ = {} is {} times that at φ = {} (95 % interval {}), \
                 {} the claimed > {}.",
                g3(gd.phi[kc]),
                g3(iv.point),
                g3(gd.phi[k63]),
                iv.text(),
                verdict_word(v),
                1.0 + VAR_RISE
            ));
        }
        let kf = kc.max(k63);
        if kf < top {
            let iv = ratio(kf, top);
            let v = iv.verdict_in(1.0 / (1.0 + VAR_RISE), 1.0 + VAR_RISE);
            parts.push(v);
            meas.push(format!(
                "Γs = {gl}: Var({})/Var({}) = {}",
                g3(gd.phi[kf]),
                g3(gd.phi[top]),
                g3(iv.point)
            ));
            unc.push(format!("Γs = {gl} above {}", iv.text()));
            para.push(format!(
                "At Γs = {gl}, Var(V*) at φ = {} is {} times that at the top φ = {} (95 % \
                 interval {}), {} the claimed [{}, {}].",
                g3(gd.phi[kf]),
                g3(iv.point),
                g3(gd.phi[top]),
                iv.text(),
                verdict_word(v),
                g3(1.0 / (1.0 + VAR_RISE)),
                1.0 + VAR_RISE
            ));
        }
    }
    if !rise_tested {
        parts.push(Verdict::NotResolved);
        notes.push(format!(
            "no Γs has φc at least one grid step below {VAR_KNEE}: the rise cannot be seen"
        ));
    }
    cl.finish_parts(&meas, &unc, &notes, &parts, para, "Nothing")
}
