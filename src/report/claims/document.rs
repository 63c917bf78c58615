//! `paper_report`: reads the run folder, tests every claim, writes `claims.csv`, the
//! bootstrap tables, the figures and the README (keeping its hand-written investigation).

use std::collections::BTreeSet;
use std::error::Error;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::claim::*;
use super::data::*;
use super::geometric::*;
use super::mechanical::*;
use super::scaling::*;
use super::stats::*;
use super::tables::*;
use crate::engine::params::{ContactParams, Convention};
use crate::io::atomic_write;
use crate::io::table::Table;

type Res<T> = Result<T, Box<dyn Error>>;

/// Every claim, in order.
pub fn all_claims(c: &Ctx) -> Vec<Claim> {
    let mut v = vec![
        claim_phi_c(c),
        claim_dry_g_no_inflection(c),
        claim_wet_g_two_inflections(c),
        claim_p_near_phi_c(c),
        claim_p_high_phi(c),
        claim_b(c, "B", "6"),
        claim_b(c, "B_linear", "6b"),
        claim_b_branch(c),
        claim_z_inflections(c),
        claim_gr_peak(c),
        claim_psi(c),
        claim_voronoi_pdf(c),
        claim_voronoi_var(c),
        claim_dry_g_scaling(c, false),
        claim_dry_g_scaling(c, true),
        claim_wet_scaling_broken(c),
    ];
    v.extend(claims_ohern(c));
    v
}

/// How to run the report.
#[derive(Debug, Clone)]
pub struct ReportOptions {
    pub run_dir: PathBuf,
    pub out: PathBuf,
    /// Bootstrap resamples.
    pub bootstrap: usize,
    /// Seed of the resampling.
    pub seed: u64,
}

/// What the report wrote.
#[derive(Debug, Clone)]
pub struct ReportSummary {
    pub claims: Vec<Claim>,
    pub files: Vec<PathBuf>,
}

const INVESTIGATION_OPEN: &str = "<!-- investigation -->";
const INVESTIGATION_CLOSE: &str = "<!-- /investigation -->";

/// The investigation section of an existing README (markers included), if any.
pub fn investigation_section(readme: &str) -> Option<String> {
    let a = readme.find(INVESTIGATION_OPEN)?;
    let b = readme[a..].find(INVESTIGATION_CLOSE)? + a + INVESTIGATION_CLOSE.len();
    Some(readme[a..b].to_string())
}

fn toml_get<'a>(v: &'a toml::Value, path: &[&str]) -> Option<&'a toml::Value> {
    path.iter().try_fold(v, |v, k| v.get(k))
}

fn toml_f64(v: &toml::Value, path: &[&str]) -> Option<f64> {
    toml_get(v, path).and_then(|x| x.as_float().or_else(|| x.as_integer().map(|i| i as f64)))
}

fn toml_text(v: &toml::Value, path: &[&str]) -> String {
    match toml_get(v, path) {
        None => "-".into(),
        Some(toml::Value::String(s)) => s.clone(),
        Some(toml::Value::Float(x)) => format!("{x}"),
        Some(other) => other.to_string(),
    }
}

fn phi_grid_text(scene: &toml::Value) -> String {
    match toml_get(scene, &["protocol", "phi"]) {
        Some(toml::Value::Array(a)) => {
            let v: Vec<String> = a
                .iter()
                .filter_map(|x| x.as_float().or_else(|| x.as_integer().map(|i| i as f64)))
                .map(g3)
                .collect();
            format!("{} ({} states)", v.join(", "), v.len())
        }
        Some(t @ toml::Value::Table(_)) => format!(
            "{} to {} step {}",
            toml_text(t, &["from"]),
            toml_text(t, &["to"]),
            toml_text(t, &["step"])
        ),
        _ => "-".into(),
    }
}

fn md_escape(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

fn distinct(summary: &Table, col: &str) -> String {
    let Some(k) = summary.col(col) else {
        return "(no column)".into();
    };
    let v: BTreeSet<&str> = summary.rows.iter().map(|r| r[k].as_str()).collect();
    v.into_iter().collect::<Vec<_>>().join(", ")
}

/// Parse `summary.csv` into rows; `gamma_s`, `phi`, `seed`, `G`, `P` are required.
pub fn summary_rows(summary: &Table, path: &Path) -> Res<Vec<Row>> {
    let need = |c: &str| -> Res<usize> {
        summary
            .col(c)
            .ok_or_else(|| format!("{}: no column `{c}`", path.display()).into())
    };
    let (cg, cp, cs) = (need("gamma_s")?, need("phi")?, need("seed")?);
    need("G")?;
    need("P")?;
    let numeric: Vec<(usize, &String)> = summary
        .header
        .iter()
        .enumerate()
        .filter(|(k, h)| {
            ![cg, cp, cs].contains(k)
                && summary
                    .rows
                    .iter()
                    .any(|r| r[*k].trim().parse::<f64>().is_ok())
                && !matches!(
                    h.as_str(),
                    "g_method" | "b_method" | "convention" | "integrator" | "relaxation"
                )
        })
        .collect();
    let mut rows = Vec::new();
    for (line, r) in summary.rows.iter().enumerate() {
        let num = |k: usize, what: &str| -> Res<f64> {
            r[k].trim().parse::<f64>().map_err(|_| {
                format!(
                    "{}, row {}: `{what}` = `{}` is not a number",
                    path.display(),
                    line + 2,
                    r[k]
                )
                .into()
            })
        };
        let seed = r[cs].trim().parse::<u64>().map_err(|_| {
            format!(
                "{}, row {}: seed `{}` is not an integer",
                path.display(),
                line + 2,
                r[cs]
            )
        })?;
        let vals = numeric
            .iter()
            .map(|(k, h)| {
                (
                    (*h).clone(),
                    r[*k].trim().parse::<f64>().unwrap_or(f64::NAN),
                )
            })
            .collect();
        rows.push((num(cg, "gamma_s")?, seed, num(cp, "phi")?, vals));
    }
    if rows.is_empty() {
        return Err(format!("{}: no rows", path.display()).into());
    }
    Ok(rows)
}

/// Figures and the paper's figure each reproduces.
const FIGURES: &[(&str, &str)] = &[
    (
        "force_curve",
        "Fig. 1: static force along approach and separation",
    ),
    ("G_phi", "Fig. 2: G against φ, inflection points open"),
    ("P_phi", "Fig. 3: P against φ, inset near φc"),
    (
        "B_phi",
        "Fig. 4: B against φ, inset along the compression branch near φc",
    ),
    (
        "Z_phi",
        "Fig. 5: Z − Z_iso against φ, inflection points open",
    ),
    ("gr_panels", "Fig. 6: g(r), Γs = 0 and 3e-3"),
    ("psi_phi", "Fig. 7: Ψ+ (open) and Ψ− (filled)"),
    ("voronoi_pdf", "Fig. 8: p(V*), Γs = 0 and 3e-3"),
    ("voronoi_var", "Fig. 9: Var(V*)"),
    ("phi_c", "Fig. A1: φc against Γs"),
    ("G_P", "Fig. B1: G against P with P^(1/2)"),
    ("G_Z", "Fig. B2: G against Z − Z_iso with slope 1"),
];

/// Write the report of `opts.run_dir` into `opts.out` (see the module documentation).
pub fn paper_report(opts: &ReportOptions) -> Res<ReportSummary> {
    if opts.bootstrap < 20 {
        return Err(format!(
            "--bootstrap {}: at least 20 resamples are needed for 95 % intervals",
            opts.bootstrap
        )
        .into());
    }
    let run = &opts.run_dir;
    let scene_path = run.join("scene.toml");
    let scene_text = std::fs::read_to_string(&scene_path).map_err(|e| {
        format!(
            "{}: {e} (RUN_DIR must be a folder written by `wetjam run`)",
            scene_path.display()
        )
    })?;
    let scene: toml::Value = toml::from_str(&scene_text)
        .map_err(|e| format!("{}: not a TOML scene: {e}", scene_path.display()))?;
    let summary_path = run.join("summary.csv");
    if !summary_path.exists() {
        return Err(format!(
            "{}: not found (the run is unfinished or sharded: `wetjam merge {}` writes it)",
            summary_path.display(),
            run.display()
        )
        .into());
    }
    let summary = Table::read(&summary_path)?;
    let rows = summary_rows(&summary, &summary_path)?;

    let g_th = toml_f64(&scene, &["observe", "g_th"]).unwrap_or(1e-4);
    let bandwidth = toml_f64(&scene, &["observe", "inflection_bandwidth"]).unwrap_or(0.01);
    let conv_name = summary
        .col("convention")
        .and_then(|k| summary.rows.first().map(|r| r[k].clone()))
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| toml_text(&scene, &["contact", "convention"]));
    let convention: Convention = conv_name.parse().unwrap_or_default();
    let contact = ContactParams {
        k_n: toml_f64(&scene, &["contact", "k_n"]).unwrap_or(1.0),
        theta: toml_f64(&scene, &["contact", "theta"]).unwrap_or(std::f64::consts::PI / 9.0),
        v_b: toml_f64(&scene, &["contact", "v_b"]).unwrap_or(7.5e-11),
        convention,
        ..ContactParams::default()
    };
    let mut data = RunData::from_rows(&rows, g_th, bandwidth, contact);
    let n_files = data.load_profiles(run);
    let n_branches = data.load_branches(run);
    let boot = Boot::new(data.seeds.len(), opts.bootstrap, opts.seed);
    let ctx = Ctx::new(&data, &boot);
    let claims = all_claims(&ctx);

    let out = &opts.out;
    let mut files = Vec::new();
    // claims.csv
    let mut t = Table::new(&[
        "id",
        "statement",
        "test",
        "measured",
        "uncertainty",
        "verdict",
        "note",
    ]);
    for c in &claims {
        t.push(vec![
            c.id.clone(),
            c.statement.clone(),
            c.test.clone(),
            c.measured.clone(),
            c.uncertainty.clone(),
            c.verdict.as_str().into(),
            c.note.clone(),
        ]);
    }
    t.write(&out.join("claims.csv"))?;
    files.push(out.join("claims.csv"));
    // tables
    let tables = out.join("tables");
    for name in [
        "summary.csv",
        "summary_mean.csv",
        "phi_c.csv",
        "inflections.csv",
        "units.csv",
    ] {
        let src = run.join(name);
        if let Ok(bytes) = std::fs::read(&src) {
            atomic_write(&tables.join(name), &bytes)?;
            files.push(tables.join(name));
        }
    }
    inflections_table(&ctx).write(&tables.join("inflections_bootstrap.csv"))?;
    phi_c_table(&ctx).write(&tables.join("phi_c_bootstrap.csv"))?;
    files.push(tables.join("inflections_bootstrap.csv"));
    files.push(tables.join("phi_c_bootstrap.csv"));
    // figures
    let (figs, fig_note) = copy_or_draw_figures(run, &out.join("figures"))?;
    files.extend(figs.iter().cloned());

    let readme_path = out.join("README.md");
    let investigation = std::fs::read_to_string(&readme_path)
        .ok()
        .and_then(|s| investigation_section(&s));
    let readme = readme_text(&ReadmeInput {
        opts,
        scene: &scene,
        summary: &summary,
        data: &data,
        claims: &claims,
        n_files,
        n_branches,
        figures: &figs,
        fig_note: &fig_note,
        investigation: investigation.as_deref(),
    });
    atomic_write(&readme_path, readme.as_bytes())?;
    files.push(readme_path);
    Ok(ReportSummary { claims, files })
}

/// Copy `run/figures/*.png|svg` into `dir`; when the run has none, draw them from its
/// tables with [`crate::report::figures::figures_into`] (needs a scene this version reads).
fn copy_or_draw_figures(run: &Path, dir: &Path) -> Res<(Vec<PathBuf>, String)> {
    let src = run.join("figures");
    let mut out = Vec::new();
    if let Ok(rd) = std::fs::read_dir(&src) {
        let mut names: Vec<PathBuf> = rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| matches!(p.extension().and_then(|e| e.to_str()), Some("png" | "svg")))
            .collect();
        names.sort();
        for p in names {
            let name = p.file_name().expect("a file").to_owned();
            let bytes = std::fs::read(&p).map_err(|e| format!("{}: {e}", p.display()))?;
            atomic_write(&dir.join(&name), &bytes)?;
            out.push(dir.join(name));
        }
    }
    if !out.is_empty() {
        return Ok((out, format!("copied from {}", src.display())));
    }
    let drawn = (|| -> Res<Vec<PathBuf>> {
        let scene = crate::scene::Scene::from_file(&run.join("scene.toml"))?;
        let summary = Table::read(&run.join("summary.csv"))?;
        let phic = Table::read(&run.join("phi_c.csv"))?;
        let infl = Table::read(&run.join("inflections.csv"))?;
        crate::report::figures::figures_into(run, dir, &scene, &summary, &phic, &infl, true)
    })();
    Ok(match drawn {
        Ok(v) => (
            v,
            format!(
                "drawn by paper-report from the run's tables ({} has no figures: observe.figures = false)",
                src.display()
            ),
        ),
        Err(e) => (Vec::new(), format!("none: {} has no figures and drawing them failed: {e}", src.display())),
    })
}

struct ReadmeInput<'a> {
    opts: &'a ReportOptions,
    scene: &'a toml::Value,
    summary: &'a Table,
    data: &'a RunData,
    claims: &'a [Claim],
    n_files: usize,
    n_branches: usize,
    figures: &'a [PathBuf],
    fig_note: &'a str,
    investigation: Option<&'a str>,
}

fn readme_text(r: &ReadmeInput) -> String {
    let mut s = String::new();
    let sc = r.scene;
    let d = r.data;
    let _ = writeln!(
        s,
        "# Paper report: {} ({})\n",
        toml_text(sc, &["name"]),
        r.opts.run_dir.display()
    );
    let _ = writeln!(
        s,
        "The statements of Yoshii & Otsuki, \"Mechanical and geometrical properties of jammed wet \
         granular materials\" (Sect. 3, 4, App. A, B; SPEC §5), tested against the run folder \
         `{}` by `wetjam paper-report`. Reduced units: d = m = k_n = 1.\n",
        r.opts.run_dir.display()
    );
    let _ = writeln!(s, "## Run\n");
    let seeds_scene = toml_text(sc, &["system", "seeds"]);
    let _ = writeln!(s, "- N = {}", toml_text(sc, &["system", "n"]));
    let _ = writeln!(
        s,
        "- seeds: scene {seeds_scene}; in summary.csv {} ({})",
        d.seeds
            .iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join(", "),
        d.seeds.len()
    );
    let _ = writeln!(
        s,
        "- Γs: scene {}; in summary.csv {}",
        toml_text(sc, &["contact", "gamma_s"]),
        d.gammas
            .iter()
            .map(|g| format!(
                "{} ({} seeds, {} φ)",
                gs_label(g.gamma_s),
                g.seeds.len(),
                g.phi.len()
            ))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let _ = writeln!(s, "- φ grid: {}", phi_grid_text(sc));
    let _ = writeln!(
        s,
        "\n| setting | scene.toml | summary.csv |\n| --- | --- | --- |"
    );
    for (key, path) in [
        ("phi_ini", &["protocol", "phi_ini"][..]),
        ("relaxation", &["protocol", "relaxation"]),
        ("dphi", &["protocol", "dphi"]),
        ("t_th", &["protocol", "t_th"]),
        ("t_check_every", &["protocol", "t_check_every"]),
        ("g_method", &["shear", "g_method"]),
        ("qs_events", &["shear", "qs_events"]),
        ("b_method", &["shear", "b_method"]),
        ("convention", &["contact", "convention"]),
        ("integrator", &["protocol", "integrator"]),
        ("dt", &["protocol", "dt"]),
        ("omega", &["shear", "omega"]),
        ("gamma_0", &["shear", "gamma_0"]),
        ("n_cyc", &["shear", "n_cyc"]),
    ] {
        let _ = writeln!(
            s,
            "| {key} | {} | {} |",
            md_escape(&toml_text(sc, path)),
            md_escape(&distinct(r.summary, key))
        );
    }
    let _ = writeln!(
        s,
        "\nAnalysis: G_th = {}, inflection bandwidth h = {}, δ0(3e-3) = {} ({} convention), {} \
         bootstrap resamples of the seeds (seed {}), 95 % intervals; {} per-state g(r) / p(V*) \
         files and {} compression branches read.",
        g3(d.g_th),
        g3(d.bandwidth),
        g3(d.delta_0(PANEL_GAMMA_S)),
        d.contact.convention.name(),
        r.opts.bootstrap,
        r.opts.seed,
        r.n_files,
        r.n_branches
    );
    match Table::read(&r.opts.run_dir.join("units.csv")) {
        Ok(u) => {
            let (cs, cg, cseed, cm) = (
                u.col("status"),
                u.col("gamma_s"),
                u.col("seed"),
                u.col("message"),
            );
            if let (Some(cs), Some(cg), Some(cseed)) = (cs, cg, cseed) {
                let bad: Vec<String> = u
                    .rows
                    .iter()
                    .filter(|row| row[cs] != "done")
                    .map(|row| {
                        format!(
                            "Γs = {} seed {} {}{}",
                            row[cg],
                            row[cseed],
                            row[cs],
                            cm.map_or(String::new(), |m| if row[m].is_empty() {
                                String::new()
                            } else {
                                format!(" ({})", row[m])
                            })
                        )
                    })
                    .collect();
                let _ = writeln!(
                    s,
                    "\nUnits (units.csv): {} done of {}{}",
                    u.rows.len() - bad.len(),
                    u.rows.len(),
                    if bad.is_empty() {
                        ".".to_string()
                    } else {
                        format!("; not done: {}.", md_escape(&bad.join("; ")))
                    }
                );
            }
        }
        Err(_) => {
            let _ = writeln!(s, "\nUnits: the run has no units.csv.");
        }
    }
    for n in &d.notes {
        let _ = writeln!(s, "\nNote: {n}.");
    }

    let count = |v: Verdict| r.claims.iter().filter(|c| c.verdict == v).count();
    let _ = writeln!(
        s,
        "\n## Claims\n\n{} reproduced, {} not reproduced, {} not resolved at this N (of {}).\n",
        count(Verdict::Reproduced),
        count(Verdict::NotReproduced),
        count(Verdict::NotResolved),
        r.claims.len()
    );
    let _ = writeln!(
        s,
        "| id | statement | test | measured | uncertainty | verdict | note |\n| --- | --- | --- | --- | --- | --- | --- |"
    );
    for c in r.claims {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | **{}** | {} |",
            c.id,
            md_escape(&c.statement),
            md_escape(&c.test),
            md_escape(&c.measured),
            md_escape(&c.uncertainty),
            c.verdict.as_str(),
            md_escape(&c.note)
        );
    }
    let _ = writeln!(s, "\n## The claims one by one\n");
    let have = |stem: &str| {
        r.figures.iter().find(|p| {
            p.file_name()
                .is_some_and(|n| n.to_string_lossy() == format!("{stem}.png"))
        })
    };
    for c in r.claims {
        let _ = writeln!(s, "### {}. {}\n\n{}", c.id, c.statement, c.paragraph);
        let links: Vec<String> = c
            .figures
            .iter()
            .filter(|f| have(f).is_some())
            .map(|f| format!("[{f}](figures/{f}.png)"))
            .collect();
        if !links.is_empty() {
            let _ = writeln!(s, "\nFigures: {}.", links.join(", "));
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(s, "## Figures\n\nFigures: {}.\n", r.fig_note);
    for (stem, what) in FIGURES {
        if have(stem).is_some() {
            let _ = writeln!(
                s,
                "- [{stem}](figures/{stem}.png) ([svg](figures/{stem}.svg)): {what}"
            );
        }
    }
    let _ = writeln!(
        s,
        "\n## Tables\n\n- `tables/`: the run's summary.csv, summary_mean.csv, phi_c.csv, \
         inflections.csv, units.csv (those present)\n- `tables/inflections_bootstrap.csv`: each \
         inflection of the seed-mean G and Z − Z_iso with its bootstrap mean and 16/84 % \
         percentiles, and the shares of resamples with 0, 1, 2, ≥ 3 inflections\n- \
         `tables/phi_c_bootstrap.csv`: seed-mean φc (phi_c_stable per seed) with its bootstrap \
         percentiles\n- `claims.csv`: the table above\n"
    );
    match r.investigation {
        Some(inv) => {
            let _ = writeln!(s, "{inv}");
        }
        None => {
            let _ = writeln!(
                s,
                "{INVESTIGATION_OPEN}\n## Investigation\n\n(Hand-written notes; `wetjam \
                 paper-report` keeps this section as it is.)\n{INVESTIGATION_CLOSE}"
            );
        }
    }
    s
}
