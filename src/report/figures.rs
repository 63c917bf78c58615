//! The paper's figures from a run's tables (one PNG + SVG per figure in `figures/`):
//!
//! | file | paper | content |
//! | --- | --- | --- |
//! | `force_curve` | Fig. 1 | static force along approach and separation |
//! | `G_phi`, `P_phi`, `B_phi`, `Z_phi` | Figs. 2–5 | against `phi` per `Gamma_s`, seed mean ± s.e.; inflection points open; `G`, `P` on a log axis, `P` with an inset near `phi_c` (linear, dashed `P = 0`), `B` with an inset of `B` along the compression branch at its own step near `phi_c` (log) |
//! | `psi_phi` | Fig. 7 | `Psi_+` (open) and `Psi_-` (filled), `Gamma_s > 0` |
//! | `gr_panels` | Fig. 6 | `g(r)` for `Gamma_s = 0` and `3e-3` (all `Gamma_s` if neither), lines at `r = d` and `r = d - delta_0`, shaded `r < d - delta_0` (blue) and `d - delta_0 <= r <= d + d_c` (red) |
//! | `voronoi_pdf` | Fig. 8 | `p(V*)` for `Gamma_s = 0` and `3e-3` (as `gr_panels`) |
//! | `voronoi_var` | Fig. 9 | `Var(V*)` |
//! | `phi_c` | Fig. A1 | `phi_c` against `Gamma_s` |
//! | `G_P`, `G_Z` | Figs. B1, B2 | `G` against `P` (dashed `P^(1/2)`) and against `Z - Z_iso` (dashed slope 1), log–log |
//!
//! As in the paper's captions, every curve against `phi` (and the states of Figs. 6, 8, B1,
//! B2) keeps the states at or above `phi_c` of its `Gamma_s` (`phi_c.csv`, seed-mean row);
//! a `Gamma_s` without `phi_c` is drawn whole.

use std::collections::BTreeMap;
use std::error::Error;
use std::path::{Path, PathBuf};

use crate::engine::law::Law;
use crate::io::table::Table;
use crate::measure::observe::curves::mean_stderr;
use crate::report::plot::{
    force_curve_plot, write_panels, write_plot, Band, Corner, Inset, Marker, Plot, PowerLaw, Rgb,
    Series, SeriesStyle, PALETTE,
};
use crate::scene::{phi_tag, units, Scene, Unit};

type Res<T> = Result<T, Box<dyn Error>>;

/// Seed means per `Gamma_s`: `phi -> (mean, stderr)` of one column (none when the summary
/// lacks it, e.g. an older run's).
fn by_gamma(summary: &Table, col: &str) -> BTreeMap<String, Vec<(f64, f64, f64)>> {
    let (Some(cg), Some(cp), Some(cc)) =
        (summary.col("gamma_s"), summary.col("phi"), summary.col(col))
    else {
        return BTreeMap::new();
    };
    let mut acc: BTreeMap<String, BTreeMap<String, Vec<f64>>> = BTreeMap::new();
    for r in &summary.rows {
        if let Ok(v) = r[cc].parse::<f64>() {
            acc.entry(r[cg].clone())
                .or_default()
                .entry(r[cp].clone())
                .or_default()
                .push(v);
        }
    }
    acc.into_iter()
        .map(|(g, m)| {
            let mut pts: Vec<(f64, f64, f64)> = m
                .into_iter()
                .map(|(p, v)| {
                    let (mean, se) = mean_stderr(&v);
                    (
                        p.parse().unwrap_or(f64::NAN),
                        mean,
                        if se.is_finite() { se } else { 0.0 },
                    )
                })
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            (g, pts)
        })
        .collect()
}

/// The curves of [`by_gamma`] in increasing `Gamma_s` (its keys are the summary's text, whose
/// order puts "3e-4" after "3e-3"), so that legends and colours follow the surface tension.
fn in_gamma_order<T>(curves: BTreeMap<String, T>) -> Vec<(String, T)> {
    let mut v: Vec<(String, T)> = curves.into_iter().collect();
    v.sort_by(|a, b| {
        let num = |k: &str| k.parse::<f64>().unwrap_or(f64::INFINITY);
        num(&a.0).total_cmp(&num(&b.0)).then_with(|| a.0.cmp(&b.0))
    });
    v
}

/// The colour of `Gamma_s` `gs` (a key of [`by_gamma`]): its rank among all the `Gamma_s` of
/// the summary in increasing order, so that a curve, its inflection markers and its `Psi_±`
/// share it in every figure, whichever `Gamma_s` a column lacks.
fn gamma_colour(summary: &Table, gs: &str) -> Rgb {
    let keys: BTreeMap<String, ()> = summary
        .col("gamma_s")
        .map(|cg| summary.rows.iter().map(|r| (r[cg].clone(), ())).collect())
        .unwrap_or_default();
    let k = in_gamma_order(keys)
        .iter()
        .position(|(g, _)| g == gs)
        .unwrap_or(0);
    PALETTE[k % PALETTE.len()]
}

fn label(gs: &str) -> String {
    format!(
        "Γs = {}",
        gs.parse::<f64>().map_or(gs.to_string(), |g| format!("{g}"))
    )
}

/// `phi_c` per `Gamma_s` (the key of [`by_gamma`]) from the seed-mean rows of `phi_c.csv`:
/// `phi_c_stable`, else `phi_c`.
fn phi_c_by_gamma(phic: &Table) -> BTreeMap<String, f64> {
    let (Some(cg), Some(cs)) = (phic.col("gamma_s"), phic.col("seed")) else {
        return BTreeMap::new();
    };
    let cols: Vec<usize> = ["phi_c_stable", "phi_c"]
        .iter()
        .filter_map(|c| phic.col(c))
        .collect();
    phic.rows
        .iter()
        .filter(|r| r[cs] == "mean")
        .filter_map(|r| {
            let pc = cols.iter().find_map(|&k| r[k].parse::<f64>().ok())?;
            Some((r[cg].clone(), pc))
        })
        .collect()
}

/// The points at or above `phi_c` (all of them when it is unknown).
fn above(pts: &[(f64, f64, f64)], pc: Option<f64>) -> Vec<(f64, f64, f64)> {
    pts.iter()
        .copied()
        .filter(|p| pc.is_none_or(|c| p.0 >= c - 1e-12))
        .collect()
}

/// One curve per `Gamma_s` of a summary column against `phi`, with `transform` applied,
/// from `phi_c` of each `Gamma_s` up.
fn against_phi(
    summary: &Table,
    col: &str,
    pcs: &BTreeMap<String, f64>,
    transform: impl Fn(f64) -> f64,
) -> Vec<Series> {
    in_gamma_order(by_gamma(summary, col))
        .into_iter()
        .map(|(gs, pts)| (gs.clone(), above(&pts, pcs.get(&gs).copied())))
        .map(|(gs, pts)| {
            Series::line(
                label(&gs),
                pts.iter().map(|p| p.0).collect(),
                pts.iter().map(|p| transform(p.1)).collect(),
            )
            .with_style(SeriesStyle::LineMarkers)
            .with_color(gamma_colour(summary, &gs))
            .with_yerr(pts.iter().map(|p| p.2).collect())
        })
        .collect()
}

/// How far below and above `phi_c` Fig. 4's inset draws the branch `B`.
const BRANCH_BELOW: f64 = 0.005;
const BRANCH_ABOVE: f64 = 0.03;
/// The lower end of the inset's log axis.
const BRANCH_B_FLOOR: f64 = 1e-4;

/// The branch `B` of one `Gamma_s`: compression `phi` (in units of 1e-7) -> `(phi, the
/// seeds' B)`.
type BranchB = BTreeMap<i64, (f64, Vec<f64>)>;

/// Fig. 4's inset: `B = phi dP/dphi` (SPEC §3.4) along the compression branch at the
/// compression's own step (`units/<unit>/compression.csv`), per `Gamma_s` the seed mean of
/// each seed's centred differences (at the compression `phi` every seed of the `Gamma_s`
/// reached) in a running mean over 3 steps, from `BRANCH_BELOW` under to `BRANCH_ABOVE` over
/// its `phi_c`. Claim 6c of `paper-report` reads the same branches. Empty when the run folder
/// has no branches or the summary no `phi_c`.
fn branch_b_series(
    out: &Path,
    scene: &Scene,
    summary: &Table,
    pcs: &BTreeMap<String, f64>,
) -> Vec<Series> {
    // phi -> per-seed B, keyed by phi in units of 1e-7 (the compression steps of a Gamma_s
    // are phi_ini + k dphi for every seed)
    let mut acc: BTreeMap<String, (usize, BranchB)> = BTreeMap::new();
    for u in units(scene) {
        let key = crate::io::table::f(u.gamma_s);
        let path = out.join("units").join(u.tag()).join("compression.csv");
        let Ok(t) = Table::read(&path) else {
            continue;
        };
        let (Some(cp), Some(cq)) = (t.col("phi"), t.col("P")) else {
            continue;
        };
        let rows: Vec<(f64, f64)> = t
            .rows
            .iter()
            .filter_map(|r| Some((r[cp].parse().ok()?, r[cq].parse().ok()?)))
            .collect();
        let e = acc.entry(key).or_default();
        e.0 += 1;
        for w in rows.windows(3) {
            let b = w[1].0 * (w[2].1 - w[0].1) / (w[2].0 - w[0].0);
            let k = (w[1].0 * 1e7).round() as i64;
            e.1.entry(k).or_insert((w[1].0, Vec::new())).1.push(b);
        }
    }
    in_gamma_order(acc)
        .into_iter()
        .filter_map(|(gs, (n_seeds, by_phi))| {
            let pc = *pcs.get(&gs)?;
            let mean: Vec<(f64, f64)> = by_phi
                .into_values()
                .filter(|(_, v)| v.len() == n_seeds)
                .map(|(p, v)| (p, v.iter().sum::<f64>() / v.len() as f64))
                .collect();
            let (x, y): (Vec<f64>, Vec<f64>) = mean
                .windows(3)
                .map(|w| (w[1].0, (w[0].1 + w[1].1 + w[2].1) / 3.0))
                .filter(|(p, _)| *p >= pc - BRANCH_BELOW && *p <= pc + BRANCH_ABOVE)
                .unzip();
            (!x.is_empty())
                .then(|| Series::line(label(&gs), x, y).with_color(gamma_colour(summary, &gs)))
        })
        .collect()
}

/// Open markers at the inflection points of `quantity`, on the curve of its column.
fn inflection_series(
    summary: &Table,
    infl: &Table,
    quantity: &str,
    col: &str,
    shift: f64,
) -> Vec<Series> {
    let curves = in_gamma_order(by_gamma(summary, col));
    let (Some(cg), Some(cq), Some(cp)) = (
        infl.col("gamma_s"),
        infl.col("quantity"),
        infl.col("phi_inflection"),
    ) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for (gs, pts) in &curves {
        let (mut x, mut y) = (Vec::new(), Vec::new());
        for r in infl
            .rows
            .iter()
            .filter(|r| &r[cg] == gs && r[cq] == quantity)
        {
            let Ok(p) = r[cp].parse::<f64>() else {
                continue;
            };
            // the curve's value at the inflection by linear interpolation
            if let Some(w) = pts.windows(2).find(|w| w[0].0 <= p && p <= w[1].0) {
                let t = (p - w[0].0) / (w[1].0 - w[0].0);
                x.push(p);
                y.push(w[0].1 + t * (w[1].1 - w[0].1) + shift);
            }
        }
        if !x.is_empty() {
            out.push(
                Series::markers(format!("{} inflection", label(gs)), x, y)
                    .with_color(gamma_colour(summary, gs))
                    .open(),
            );
        }
    }
    out
}

fn plot(title: &str, x: &str, y: &str, series: Vec<Series>) -> Plot {
    let mut p = Plot::new(title, x, y);
    p.series = series;
    p
}

/// Write every figure of the module table into `out/figures`.
pub fn figures(
    out: &Path,
    scene: &Scene,
    summary: &Table,
    phic: &Table,
    infl: &Table,
    quiet: bool,
) -> Res<()> {
    figures_into(out, &out.join("figures"), scene, summary, phic, infl, quiet)?;
    Ok(())
}

/// Write every figure of the module table into `dir`, reading the per-state tables of the
/// run folder `out`; returns the files written.
pub fn figures_into(
    out: &Path,
    dir: &Path,
    scene: &Scene,
    summary: &Table,
    phic: &Table,
    infl: &Table,
    quiet: bool,
) -> Res<Vec<PathBuf>> {
    let mut written = Vec::new();
    let pcs = phi_c_by_gamma(phic);

    // Fig. 1: the law of the largest Gamma_s of the sweep
    let gs_max = scene.contact.gamma_s.iter().copied().fold(0.0, f64::max);
    let gs_curve = if gs_max > 0.0 { gs_max } else { 3e-3 };
    let p = scene.contact_params(gs_curve)?;
    let law = Law::new(&p, &[1.0])?;
    let (dc, d0) = (p.rupture_distance(), p.delta_0(1.0, 1.0));
    let (approach, separation) = crate::engine::law::hysteresis_loop(&law, 4000);
    written.extend(write_plot(
        &force_curve_plot(&approach, &separation, d0, dc),
        &dir.join("force_curve"),
    )?);

    // Figs. 2-5, 7, 9
    let mut g = plot(
        "Shear modulus",
        "φ",
        "G",
        against_phi(summary, "G", &pcs, |x| x),
    );
    g.series
        .extend(inflection_series(summary, infl, "G", "G", 0.0));
    g.log_y = true;
    g.legend = Some(Corner::LowerRight);
    written.extend(write_plot(&g, &dir.join("G_phi"))?);
    let mut pp = plot("Pressure", "φ", "P", against_phi(summary, "P", &pcs, |x| x));
    pp.log_y = true;
    pp.legend = Some(Corner::LowerRight);
    // inset: P near phi_c on linear axes, with the dashed P = 0 line
    if let (Some(lo), Some(hi)) = (
        pcs.values().copied().reduce(f64::min),
        pcs.values().copied().reduce(f64::max),
    ) {
        let phis = scene.protocol.phi.values();
        let step = phis.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
        let mut inset = plot("near φc", "φ", "P", against_phi(summary, "P", &pcs, |x| x));
        for s in &mut inset.series {
            s.label.clear();
        }
        inset.legend = None;
        inset.x_range = Some((lo - 0.5 * step, hi + 2.5 * step));
        inset.hlines.push((0.0, "P = 0".into()));
        pp.inset = Some(Box::new(Inset {
            plot: inset,
            corner: Corner::UpperLeft,
            size: (0.45, 0.45),
        }));
    }
    written.extend(write_plot(&pp, &dir.join("P_phi"))?);
    let mut bp = plot(
        "Bulk modulus",
        "φ",
        "B = φ dP/dφ",
        against_phi(summary, "B", &pcs, |x| x),
    );
    // inset: B along the compression branch at its own step near phi_c (claim 6c), log y
    let branch = branch_b_series(out, scene, summary, &pcs);
    if !branch.is_empty() {
        let (lo, hi) = branch
            .iter()
            .flat_map(|s| s.x.iter().copied())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x), b.max(x))
            });
        let mut inset = plot("along the compression", "φ", "B", branch);
        inset.log_y = true;
        inset.legend = None;
        inset.x_range = Some((lo, hi));
        // below the onset of P the seed means are round-off (down to 1e-11)
        inset.y_range = Some((BRANCH_B_FLOOR, 1.0));
        bp.inset = Some(Box::new(Inset {
            plot: inset,
            corner: Corner::UpperLeft,
            size: (0.45, 0.45),
        }));
    }
    written.extend(write_plot(&bp, &dir.join("B_phi"))?);
    let mut z = plot(
        "Excess coordination number",
        "φ",
        "Z − Z_iso",
        against_phi(summary, "Z", &pcs, |x| x - 6.0),
    );
    z.series
        .extend(inflection_series(summary, infl, "Z_minus_Z_iso", "Z", -6.0));
    z.hlines.push((0.0, "Z = Z_iso".into()));
    written.extend(write_plot(&z, &dir.join("Z_phi"))?);
    // Fig. 7: Gamma_s > 0 only; one marker shape per Gamma_s and its colour of the other
    // figures, Psi+ open, Psi- filled
    let wet = |s: &Series| !s.label.ends_with("= 0");
    let shapes = [Marker::Circle, Marker::Square, Marker::Triangle];
    let plus: Vec<Series> = against_phi(summary, "psi_plus", &pcs, |x| x)
        .into_iter()
        .filter(wet)
        .collect();
    let minus: Vec<Series> = against_phi(summary, "psi_minus", &pcs, |x| x)
        .into_iter()
        .filter(wet)
        .collect();
    let mut psi = Vec::new();
    for (k, (p, m)) in plus.into_iter().zip(minus).enumerate() {
        let shape = shapes[k % shapes.len()];
        let mut p = p.with_marker(shape).open();
        p.label = format!("Ψ+ {}", p.label);
        let mut m = m.with_marker(shape);
        m.label = format!("Ψ− {}", m.label);
        psi.push(p);
        psi.push(m);
    }
    let mut psip = plot(
        "Fractions of repulsive and attractive contacts",
        "φ",
        "Ψ±",
        psi,
    );
    psip.legend = Some(Corner::LowerLeft);
    psip.hlines.push((0.5, "1/2".into()));
    written.extend(write_plot(&psip, &dir.join("psi_phi"))?);
    if scene.observe.voronoi {
        written.extend(write_plot(
            &plot(
                "Variance of the Voronoi volume",
                "φ",
                "Var(V*)",
                against_phi(summary, "voronoi_var", &pcs, |x| x),
            ),
            &dir.join("voronoi_var"),
        )?);
    }

    // Fig. A1: phi_c against Gamma_s (seed mean rows)
    let mut pts: Vec<(f64, f64)> = pcs
        .iter()
        .filter_map(|(g, pc)| Some((g.parse().ok()?, *pc)))
        .collect();
    // the keys sort as text ("3e-2" < "3e-3"): the line goes in Gamma_s order
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    written.extend(write_plot(
        &plot(
            "Critical packing fraction",
            "Γs",
            "φc",
            vec![Series::from_pairs(
                "φc (G > G_th)",
                &pts,
                SeriesStyle::LineMarkers,
            )],
        ),
        &dir.join("phi_c"),
    )?);

    // Fig. B1: G against P and against Z - Z_iso (log-log), positive values only
    let gs = in_gamma_order(by_gamma(summary, "G"));
    let ps = by_gamma(summary, "P");
    let zs = by_gamma(summary, "Z");
    let mut gp = Vec::new();
    let mut gz = Vec::new();
    for (k, g) in &gs {
        let pc = pcs.get(k).copied();
        let xy = |other: &Vec<(f64, f64, f64)>, shift: f64| -> (Vec<f64>, Vec<f64>) {
            g.iter()
                .zip(other)
                .filter(|(a, _)| pc.is_none_or(|c| a.0 >= c - 1e-12))
                .map(|(a, b)| (b.1 + shift, a.1))
                .filter(|(x, y)| *x > 0.0 && *y > 0.0)
                .unzip()
        };
        let (x, y) = ps.get(k).map(|o| xy(o, 0.0)).unwrap_or_default();
        gp.push(Series::markers(label(k), x, y).with_color(gamma_colour(summary, k)));
        let (x, y) = zs.get(k).map(|o| xy(o, -6.0)).unwrap_or_default();
        gz.push(Series::markers(label(k), x, y).with_color(gamma_colour(summary, k)));
    }
    let mut gpp = plot("G against P", "P", "G", gp);
    gpp.log_x = true;
    gpp.log_y = true;
    if let Some((x0, y0)) = first_point(&gpp) {
        gpp.guides.push(PowerLaw {
            label: "∝ P^1/2".into(),
            exponent: 0.5,
            anchor: (x0, y0),
            x_span: (x0, x0 * 1e2),
        });
    }
    written.extend(write_plot(&gpp, &dir.join("G_P"))?);
    let mut gzp = plot("G against Z − Z_iso", "Z − Z_iso", "G", gz);
    gzp.log_x = true;
    gzp.log_y = true;
    if let Some((x0, y0)) = first_point(&gzp) {
        gzp.guides.push(PowerLaw {
            label: "∝ (Z − Z_iso)".into(),
            exponent: 1.0,
            anchor: (x0, y0),
            x_span: (x0, x0 * 10.0),
        });
    }
    written.extend(write_plot(&gzp, &dir.join("G_Z"))?);

    // Figs. 6 and 8: per-state tables of the first seed, panels for Gamma_s = 0 and 3e-3
    // (the paper's), or every Gamma_s when the sweep has neither
    let first_seed = scene.system.seeds[0];
    let mut gr_panels = Vec::new();
    let mut pdf_panels = Vec::new();
    let mine: Vec<Unit> = units(scene)
        .into_iter()
        .filter(|u| u.seed == first_seed)
        .collect();
    let paper: Vec<Unit> = mine
        .iter()
        .copied()
        .filter(|u| u.gamma_s == 0.0 || (u.gamma_s - 3e-3).abs() < 1e-12)
        .collect();
    for u in if paper.is_empty() { mine } else { paper } {
        let p = scene.contact_params(u.gamma_s)?;
        let (d0, dc) = (p.delta_0(1.0, 1.0), p.rupture_distance());
        let pc = pcs.get(&f_key(summary, u.gamma_s)).copied();
        let phis: Vec<f64> = scene
            .phi_targets(u.gamma_s)
            .into_iter()
            .filter(|&x| pc.is_none_or(|c| x >= c - 1e-12))
            .collect();
        let every = (phis.len() / 5).max(1);
        let mut gr = plot(
            &format!("g(r), {}", label(&format!("{:e}", u.gamma_s))),
            "r",
            "g(r)",
            Vec::new(),
        );
        gr.vlines.push((1.0, "r = d".into()));
        if d0 > 0.0 {
            gr.vlines.push((1.0 - d0, "r = d − δ0".into()));
            // the caption's regions: static force > 0 (blue) and < 0 (red)
            gr.bands.push(Band {
                from: 0.0,
                to: 1.0 - d0,
                color: Rgb::BLUE,
                label: "r < d − δ0".into(),
            });
            gr.bands.push(Band {
                from: 1.0 - d0,
                to: 1.0 + dc,
                color: Rgb::RED,
                label: "d − δ0 ≤ r ≤ d + dc".into(),
            });
        }
        gr.x_range = Some(((1.0 - d0 - 0.1).min(0.9), 1.3));
        gr.log_y = true;
        let mut pdf = plot(
            &format!("p(V*), {}", label(&format!("{:e}", u.gamma_s))),
            "V*",
            "p(V*)",
            Vec::new(),
        );
        for &phi in phis.iter().step_by(every) {
            if scene.observe.gr {
                if let Some(s) = read_curve(&gr_path(out, &u, phi), "r", "g") {
                    gr.series.push(Series::from_pairs(
                        format!("φ = {phi:.3}"),
                        &s,
                        SeriesStyle::Line,
                    ));
                }
            }
            if scene.observe.voronoi {
                if let Some(s) = read_curve(&pdf_path(out, &u, phi), "v_star", "pdf") {
                    pdf.series.push(Series::from_pairs(
                        format!("φ = {phi:.3}"),
                        &s,
                        SeriesStyle::LineMarkers,
                    ));
                }
            }
        }
        gr_panels.push(gr);
        pdf_panels.push(pdf);
    }
    let cols = gr_panels.len().clamp(1, 2);
    if scene.observe.gr && !gr_panels.is_empty() {
        written.extend(write_panels(
            &gr_panels,
            cols,
            &dir.join("gr_panels"),
            "Pair correlation after the last cycle",
        )?);
    }
    if scene.observe.voronoi && !pdf_panels.is_empty() {
        written.extend(write_panels(
            &pdf_panels,
            cols,
            &dir.join("voronoi_pdf"),
            "Voronoi volume distributions",
        )?);
    }
    if !quiet {
        eprintln!("figures: {} files in {}", written.len(), dir.display());
    }
    Ok(written)
}

/// The `gamma_s` key of [`by_gamma`] (the summary's own spelling) of a value.
fn f_key(summary: &Table, gamma_s: f64) -> String {
    let Some(cg) = summary.col("gamma_s") else {
        return format!("{gamma_s:e}");
    };
    summary
        .rows
        .iter()
        .map(|r| &r[cg])
        .find(|v| v.parse::<f64>().is_ok_and(|x| x == gamma_s))
        .cloned()
        .unwrap_or_else(|| format!("{gamma_s:e}"))
}

fn first_point(p: &Plot) -> Option<(f64, f64)> {
    p.series
        .iter()
        .flat_map(|s| s.x.iter().copied().zip(s.y.iter().copied()))
        .filter(|(x, y)| *x > 0.0 && *y > 0.0)
        .min_by(|a, b| a.0.total_cmp(&b.0))
}

fn gr_path(out: &Path, u: &Unit, phi: f64) -> std::path::PathBuf {
    out.join("gr")
        .join(format!("gr_{}_{}.csv", u.tag(), phi_tag(phi)))
}

fn pdf_path(out: &Path, u: &Unit, phi: f64) -> std::path::PathBuf {
    out.join("voronoi")
        .join(format!("pdf_{}_{}.csv", u.tag(), phi_tag(phi)))
}

fn read_curve(path: &Path, x: &str, y: &str) -> Option<Vec<(f64, f64)>> {
    let t = Table::read(path).ok()?;
    let (cx, cy) = (t.col(x)?, t.col(y)?);
    Some(
        t.rows
            .iter()
            .filter_map(|r| Some((r[cx].parse().ok()?, r[cy].parse().ok()?)))
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reproduction's six surface tensions, as `summary.csv` writes them, come out in
    /// increasing `Gamma_s` (their text order is 0, 1.5e-2, 1.5e-3, 3e-2, 3e-3, 3e-4).
    #[test]
    fn curves_follow_the_surface_tension() {
        let keys = ["0e0", "1.5e-2", "1.5e-3", "3e-2", "3e-3", "3e-4"];
        let curves: BTreeMap<String, ()> = keys.iter().map(|k| (k.to_string(), ())).collect();
        let order: Vec<String> = in_gamma_order(curves).into_iter().map(|c| c.0).collect();
        assert_eq!(order, ["0e0", "3e-4", "1.5e-3", "3e-3", "1.5e-2", "3e-2"]);
    }

    /// A `Gamma_s` has one colour in every figure: its curve of `G`, its inflection markers
    /// and its `Psi_±`, whichever `Gamma_s` the figure leaves out (Fig. 7 has no dry curve).
    #[test]
    fn each_surface_tension_keeps_its_colour() {
        let mut summary = Table::new(&["gamma_s", "phi", "G", "psi_plus"]);
        for gs in ["0e0", "3e-3", "3e-4"] {
            // the dry rows have no Psi_+: the wet curves of that column must keep their colour
            let psi = if gs == "0e0" { "" } else { "0.6" };
            for (phi, g) in [("0.60", "0.01"), ("0.62", "0.02"), ("0.64", "0.04")] {
                summary.push(vec![gs.into(), phi.into(), g.into(), psi.into()]);
            }
        }
        let mut infl = Table::new(&["gamma_s", "quantity", "phi_inflection"]);
        infl.push(vec!["3e-3".into(), "G".into(), "0.61".into()]);
        let pcs = BTreeMap::new();
        let curves = against_phi(&summary, "G", &pcs, |x| x);
        let colour = |label: &str| {
            curves
                .iter()
                .find(|s| s.label == label)
                .and_then(|s| s.color)
                .unwrap()
        };
        assert_eq!(colour("Γs = 0"), PALETTE[0]);
        assert_eq!(colour("Γs = 0.0003"), PALETTE[1]);
        assert_eq!(colour("Γs = 0.003"), PALETTE[2]);
        let marks = inflection_series(&summary, &infl, "G", "G", 0.0);
        assert_eq!(marks.len(), 1);
        assert_eq!(marks[0].color, Some(colour("Γs = 0.003")));
        // the inflection sits on its curve, by linear interpolation
        assert!((marks[0].y[0] - 0.015).abs() < 1e-12, "{:?}", marks[0].y);
        let psi = against_phi(&summary, "psi_plus", &pcs, |x| x);
        assert_eq!(psi.len(), 2);
        assert_eq!(psi[1].label, "Γs = 0.003");
        assert_eq!(psi[1].color, Some(colour("Γs = 0.003")));
    }

    /// Fig. 4's inset: the seed mean of the centred differences `phi dP/dphi` along each
    /// unit's `compression.csv`, smoothed over 3 steps, within the window around `phi_c`.
    #[test]
    fn the_branch_inset_is_the_seed_mean_of_phi_dp_dphi() {
        let mut scene = Scene::default_scene();
        scene.system.seeds = vec![1, 2];
        let dir = tempfile::tempdir().unwrap();
        // P = a (phi - 0.55)^2 with a = 1 (seed 1) and 3 (seed 2): the centred difference of
        // a quadratic is exact, B = 2 a phi (phi - 0.55), and the seed mean has a = 2
        let step = 0.001;
        for u in units(&scene) {
            let a = if u.seed == 1 { 1.0 } else { 3.0 };
            let mut t = Table::new(&["phi", "P"]);
            for k in 0..=200 {
                let phi = 0.45 + k as f64 * step;
                t.push(vec![
                    format!("{phi:e}"),
                    format!("{:e}", a * (phi - 0.55f64).powi(2)),
                ]);
            }
            t.write(
                &dir.path()
                    .join("units")
                    .join(u.tag())
                    .join("compression.csv"),
            )
            .unwrap();
        }
        let summary = Table::new(&["gamma_s", "phi", "G"]);
        let pcs: BTreeMap<String, f64> = [("3e-3".to_string(), 0.56)].into_iter().collect();
        let s = branch_b_series(dir.path(), &scene, &summary, &pcs);
        // only the Gamma_s with a phi_c is drawn, from phi_c - 0.005 to phi_c + 0.03
        assert_eq!(s.len(), 1, "{s:?}");
        assert_eq!(s[0].label, "Γs = 0.003");
        let (x0, x1) = (s[0].x[0], *s[0].x.last().unwrap());
        assert!(
            (x0 - 0.555).abs() < 1e-9 && (x1 - 0.59).abs() < 1e-9,
            "{x0} {x1}"
        );
        let b = |phi: f64| 2.0 * 2.0 * phi * (phi - 0.55); // the mean a = 2
        for (x, y) in s[0].x.iter().zip(&s[0].y) {
            let want = (b(x - step) + b(*x) + b(x + step)) / 3.0;
            assert!((y - want).abs() < 1e-9, "{y} against {want} at {x}");
        }
    }
}
