//! The paper's figures from a run's tables (one PNG + SVG per figure in `figures/`):
//!
//! | file | paper | content |
//! | --- | --- | --- |
//! | `force_curve` | Fig. 1 | static force along approach and separation |
//! | `G_phi`, `P_phi`, `B_phi`, `Z_phi` | Figs. 2–5 | against `phi` per `Gamma_s`, seed mean ± s.e.; inflection points open |
//! | `psi_phi` | Fig. 7 | `Psi_+` and `Psi_-` |
//! | `gr_panels` | Fig. 6 | `g(r)` per `Gamma_s`, lines at `r = d` and `r = d - delta_0` |
//! | `voronoi_pdf` | Fig. 8 | `p(V*)` per `Gamma_s` |
//! | `voronoi_var` | Fig. 9 | `Var(V*)` |
//! | `phi_c` | Fig. A1 | `phi_c` against `Gamma_s` |
//! | `G_P`, `G_Z` | Fig. B1 | `G` against `P` (with `P^(1/2)`) and against `Z - Z_iso` |

use std::collections::BTreeMap;
use std::error::Error;
use std::path::Path;

use crate::figures::{
    force_curve_plot, write_panels, write_plot, Plot, PowerLaw, Series, SeriesStyle,
};
use crate::io::table::Table;
use crate::law::Law;
use crate::observe::curves::mean_stderr;
use crate::protocol::run::{phi_tag, units, Unit};
use crate::scene::Scene;

type Res<T> = Result<T, Box<dyn Error>>;

/// Seed means per `Gamma_s`: `phi -> (mean, stderr)` of one column.
fn by_gamma(summary: &Table, col: &str) -> BTreeMap<String, Vec<(f64, f64, f64)>> {
    let (cg, cp, cc) = (
        summary.col("gamma_s").expect("gamma_s"),
        summary.col("phi").expect("phi"),
        summary.col(col).expect("known column"),
    );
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

fn label(gs: &str) -> String {
    format!(
        "Γs = {}",
        gs.parse::<f64>().map_or(gs.to_string(), |g| format!("{g}"))
    )
}

/// One curve per `Gamma_s` of a summary column against `phi`, with `transform` applied.
fn against_phi(summary: &Table, col: &str, transform: impl Fn(f64) -> f64) -> Vec<Series> {
    by_gamma(summary, col)
        .into_iter()
        .map(|(gs, pts)| {
            Series::line(
                label(&gs),
                pts.iter().map(|p| p.0).collect(),
                pts.iter().map(|p| transform(p.1)).collect(),
            )
            .with_style(SeriesStyle::LineMarkers)
            .with_yerr(pts.iter().map(|p| p.2).collect())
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
    let curves = by_gamma(summary, col);
    let (cg, cq, cp) = (
        infl.col("gamma_s").expect("gamma_s"),
        infl.col("quantity").expect("quantity"),
        infl.col("phi_inflection").expect("phi_inflection"),
    );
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
            out.push(Series::markers(format!("{} inflection", label(gs)), x, y).open());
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
    let dir = out.join("figures");
    let mut written = Vec::new();

    // Fig. 1: the law of the largest Gamma_s of the sweep
    let gs_max = scene.contact.gamma_s.iter().copied().fold(0.0, f64::max);
    let gs_curve = if gs_max > 0.0 { gs_max } else { 3e-3 };
    let p = scene.contact_params(gs_curve)?;
    let law = Law::new(&p, &[1.0])?;
    let (dc, d0) = (p.rupture_distance(), p.delta_0(1.0, 1.0));
    let (approach, separation) = crate::law::hysteresis_loop(&law, 4000);
    written.extend(write_plot(
        &force_curve_plot(&approach, &separation, d0, dc),
        &dir.join("force_curve"),
    )?);

    // Figs. 2-5, 7, 9
    let mut g = plot("Shear modulus", "φ", "G", against_phi(summary, "G", |x| x));
    g.series
        .extend(inflection_series(summary, infl, "G", "G", 0.0));
    written.extend(write_plot(&g, &dir.join("G_phi"))?);
    let mut pp = plot("Pressure", "φ", "P", against_phi(summary, "P", |x| x));
    pp.hlines.push((0.0, "P = 0".into()));
    written.extend(write_plot(&pp, &dir.join("P_phi"))?);
    written.extend(write_plot(
        &plot(
            "Bulk modulus",
            "φ",
            "B = φ dP/dφ",
            against_phi(summary, "B", |x| x),
        ),
        &dir.join("B_phi"),
    )?);
    let mut z = plot(
        "Excess coordination number",
        "φ",
        "Z − Z_iso",
        against_phi(summary, "Z", |x| x - 6.0),
    );
    z.series
        .extend(inflection_series(summary, infl, "Z_minus_Z_iso", "Z", -6.0));
    z.hlines.push((0.0, "Z = Z_iso".into()));
    written.extend(write_plot(&z, &dir.join("Z_phi"))?);
    let mut psi = against_phi(summary, "psi_plus", |x| x);
    for s in &mut psi {
        s.label = format!("Ψ+ {}", s.label);
    }
    let mut minus = against_phi(summary, "psi_minus", |x| x);
    for s in &mut minus {
        s.label = format!("Ψ− {}", s.label);
        s.open = true;
    }
    psi.extend(minus);
    let mut psip = plot(
        "Fractions of repulsive and attractive contacts",
        "φ",
        "Ψ±",
        psi,
    );
    psip.hlines.push((0.5, "1/2".into()));
    written.extend(write_plot(&psip, &dir.join("psi_phi"))?);
    if scene.observe.voronoi {
        written.extend(write_plot(
            &plot(
                "Variance of the Voronoi volume",
                "φ",
                "Var(V*)",
                against_phi(summary, "voronoi_var", |x| x),
            ),
            &dir.join("voronoi_var"),
        )?);
    }

    // Fig. A1: phi_c against Gamma_s (seed mean rows)
    let (cg, cs, cp) = (
        phic.col("gamma_s").expect("gamma_s"),
        phic.col("seed").expect("seed"),
        phic.col("phi_c_stable").expect("phi_c_stable"),
    );
    let pts: Vec<(f64, f64)> = phic
        .rows
        .iter()
        .filter(|r| r[cs] == "mean")
        .filter_map(|r| Some((r[cg].parse().ok()?, r[cp].parse().ok()?)))
        .collect();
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
    let gs = by_gamma(summary, "G");
    let ps = by_gamma(summary, "P");
    let zs = by_gamma(summary, "Z");
    let mut gp = Vec::new();
    let mut gz = Vec::new();
    for (k, g) in &gs {
        let xy = |other: &Vec<(f64, f64, f64)>, shift: f64| -> (Vec<f64>, Vec<f64>) {
            g.iter()
                .zip(other)
                .map(|(a, b)| (b.1 + shift, a.1))
                .filter(|(x, y)| *x > 0.0 && *y > 0.0)
                .unzip()
        };
        let (x, y) = xy(&ps[k], 0.0);
        gp.push(Series::markers(label(k), x, y));
        let (x, y) = xy(&zs[k], -6.0);
        gz.push(Series::markers(label(k), x, y));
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

    // Figs. 6 and 8: per-state tables of the first seed, one panel per Gamma_s
    let first_seed = scene.system.seeds[0];
    let phis = scene.protocol.phi.values();
    let every = (phis.len() / 5).max(1);
    let mut gr_panels = Vec::new();
    let mut pdf_panels = Vec::new();
    for u in units(scene).into_iter().filter(|u| u.seed == first_seed) {
        let p = scene.contact_params(u.gamma_s)?;
        let d0 = p.delta_0(1.0, 1.0);
        let mut gr = plot(
            &format!("g(r), {}", label(&format!("{:e}", u.gamma_s))),
            "r",
            "g(r)",
            Vec::new(),
        );
        gr.vlines.push((1.0, "r = d".into()));
        if d0 > 0.0 {
            gr.vlines.push((1.0 - d0, "r = d − δ0".into()));
        }
        gr.x_range = Some((0.9, 1.3));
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
    Ok(())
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
