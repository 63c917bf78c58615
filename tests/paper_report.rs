//! `wetjam paper-report` on a small synthetic run folder: every claim gets a row with a valid
//! verdict in claims.csv and a section in README.md, the tables and figures are there, and a
//! hand-written investigation section survives a second report.

use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;

use wetjam::io::table::Table;

const BIN: &str = env!("CARGO_BIN_EXE_wetjam");

const IDS: [&str; 20] = [
    "1", "2", "3", "4", "5", "6", "6b", "6c", "7", "8", "9", "10", "11", "12a", "12b", "12c",
    "13a", "13b", "13c", "13d",
];
const VERDICTS: [&str; 3] = ["reproduced", "not reproduced", "not resolved at this N"];

fn wetjam(args: &[&str]) -> std::process::Output {
    Command::new(BIN)
        .arg("--threads")
        .arg("1")
        .args(args)
        .output()
        .expect("the wetjam binary runs")
}

/// A tiny run folder: scene.toml from `wetjam scene` (2 seeds; the default scene's
/// Gamma_s = 0, 3e-3 and phi = 0.50..0.70 step 0.01), and synthetic tables and per-state
/// files for 2 Gamma_s x 2 seeds x 21 phi.
fn fake_run(dir: &Path, with_figures: bool) {
    std::fs::create_dir_all(dir.join("gr")).unwrap();
    std::fs::create_dir_all(dir.join("voronoi")).unwrap();
    let scene = wetjam(&["scene", "--set", "system.seeds=[1, 2]"]);
    assert!(
        scene.status.success(),
        "{}",
        String::from_utf8_lossy(&scene.stderr)
    );
    std::fs::write(dir.join("scene.toml"), &scene.stdout).unwrap();

    let header = "gamma_s,phi,seed,G,G_loss,P,B,B_branch,B_linear,Z,Z_no_rattlers,psi_plus,\
                  psi_minus,voronoi_var,bridges,g_method,b_method,convention,relaxation,dphi,\
                  t_th,t_check_every";
    let mut summary = format!("{header}\n");
    let mut phic = String::from("gamma_s,seed,phi_c,phi_c_stable,phi_c_bracketed,g_th,status\n");
    for (gs, gs_txt, pc) in [(0.0, "0e0", 0.64), (3e-3, "3e-3", 0.58)] {
        for seed in [1u64, 2] {
            for k in 0..=20 {
                let phi = ((0.50 + 0.01 * k as f64) * 1e9).round() / 1e9;
                let jitter = 1.0 + 0.002 * if seed == 1 { 1.0 } else { -1.0 };
                let dp = (phi - pc + 0.01f64).max(0.0);
                let g = 0.3 * dp.sqrt() * jitter;
                let p = 0.3 * dp * jitter;
                let z = 6.0 + if g > 0.0 { 5.0 * g } else { -1.0 };
                let psi = if gs > 0.0 {
                    (0.5 + 0.5 * (phi - pc) / (0.70 - pc)).clamp(0.5, 1.0)
                } else {
                    1.0
                };
                let var = 0.002 * (1.0 + 3.0 * (0.63f64 - phi).max(0.0) / 0.03);
                writeln!(
                    summary,
                    "{gs_txt},{phi:e},{seed},{g:e},NaN,{p:e},{:e},{:e},,{z:e},{z:e},{psi:e},{:e},\
                     {var:e},0,quasistatic,branch,paper,fire,1e-3,1e-8,100",
                    0.3 * phi,
                    0.3 * phi,
                    1.0 - psi
                )
                .unwrap();
                // g(r): one peak at d (dry) or d - delta_0 (wet); p(V*): a Gaussian
                let peak = if gs > 0.0 { 0.985 } else { 0.995 };
                let mut gr = String::from("r_lo,r_hi,r,count,g\n");
                for b in 0..150 {
                    let (lo, hi) = (0.01 * b as f64, 0.01 * (b + 1) as f64);
                    let r = 0.5 * (lo + hi);
                    let v = if r < 0.9 {
                        0.0
                    } else {
                        1.0 + 40.0 * (-((r - peak) / 0.004f64).powi(2)).exp()
                    };
                    writeln!(gr, "{lo:e},{hi:e},{r:e},0,{v:e}").unwrap();
                }
                let tag = format!("gs{gs:e}_seed{seed}_phi{phi:.5}");
                std::fs::write(dir.join("gr").join(format!("gr_{tag}.csv")), gr).unwrap();
                let mut pdf = String::from("v_star,pdf\n");
                for b in 0..40 {
                    let v = 0.8 + 0.01 * (b as f64 + 0.5);
                    writeln!(pdf, "{v:e},{:e}", (-((v - 1.0) / 0.05f64).powi(2)).exp()).unwrap();
                }
                std::fs::write(dir.join("voronoi").join(format!("pdf_{tag}.csv")), pdf).unwrap();
            }
            writeln!(phic, "{gs_txt},{seed},{pc:e},{pc:e},true,1e-4,done").unwrap();
            // the compression branch at its own step: P linear above phi_c (dry), a B that
            // diverges at phi_c (wet: P ~ sqrt(phi - phi_c) there)
            let unit = dir.join("units").join(format!("gs{gs:e}_seed{seed}"));
            std::fs::create_dir_all(&unit).unwrap();
            let mut branch = String::from("phi,P\n");
            for k in 1..=250 {
                let phi = 0.45 + 0.001 * k as f64;
                let x = (phi - pc + 0.004f64).max(0.0);
                let p = if gs > 0.0 {
                    2e-3 * x.sqrt() + 0.3 * x * x
                } else {
                    0.25 * x
                };
                writeln!(branch, "{phi:e},{p:e}").unwrap();
            }
            std::fs::write(unit.join("compression.csv"), branch).unwrap();
        }
        writeln!(phic, "{gs_txt},mean,{pc:e},{pc:e},true,1e-4,mean of 2").unwrap();
    }
    std::fs::write(dir.join("summary.csv"), summary).unwrap();
    std::fs::write(dir.join("phi_c.csv"), phic).unwrap();
    std::fs::write(
        dir.join("inflections.csv"),
        "gamma_s,quantity,phi_inflection,bandwidth\n",
    )
    .unwrap();
    std::fs::write(dir.join("summary_mean.csv"), "gamma_s,phi,n_seeds\n").unwrap();
    std::fs::write(
        dir.join("units.csv"),
        "gamma_s,seed,status,seconds,message\n0e0,1,done,1.0,\n0e0,2,done,1.0,\n\
         3e-3,1,done,1.0,\n3e-3,2,done,1.0,\n3e-3,3,failed,2.0,relaxation did not converge\n",
    )
    .unwrap();
    if with_figures {
        std::fs::create_dir_all(dir.join("figures")).unwrap();
        std::fs::write(dir.join("figures/G_phi.png"), b"not really a png").unwrap();
        std::fs::write(dir.join("figures/G_phi.svg"), b"<svg/>").unwrap();
    }
}

fn check_report(out: &Path) {
    let claims = Table::read(&out.join("claims.csv")).unwrap();
    assert_eq!(
        claims.header,
        [
            "id",
            "statement",
            "test",
            "measured",
            "uncertainty",
            "verdict",
            "note"
        ]
    );
    let (ci, cv) = (claims.col("id").unwrap(), claims.col("verdict").unwrap());
    let ids: Vec<&str> = claims.rows.iter().map(|r| r[ci].as_str()).collect();
    assert_eq!(ids, IDS);
    for r in &claims.rows {
        assert!(VERDICTS.contains(&r[cv].as_str()), "{r:?}");
        assert!(!r[claims.col("test").unwrap()].is_empty(), "{r:?}");
    }
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    for id in IDS {
        assert!(
            readme.contains(&format!("\n### {id}. ")),
            "no section for claim {id}"
        );
        assert!(
            readme.contains(&format!("\n| {id} | ")),
            "no table row for claim {id}"
        );
    }
    assert!(readme.contains("- N = 256"), "{readme}");
    assert!(readme.contains("| relaxation | md | fire |"), "{readme}");
    assert!(readme.contains("| t_check_every | 100 | 100 |"), "{readme}");
    assert!(
        readme.contains("failed (relaxation did not converge)"),
        "{readme}"
    );
    assert!(
        readme.contains("<!-- investigation -->") && readme.contains("<!-- /investigation -->")
    );
    for t in [
        "summary.csv",
        "summary_mean.csv",
        "phi_c.csv",
        "inflections.csv",
        "units.csv",
        "inflections_bootstrap.csv",
        "phi_c_bootstrap.csv",
    ] {
        assert!(out.join("tables").join(t).exists(), "tables/{t}");
    }
    let pb = Table::read(&out.join("tables/phi_c_bootstrap.csv")).unwrap();
    assert_eq!(pb.rows.len(), 2);
    let ib = Table::read(&out.join("tables/inflections_bootstrap.csv")).unwrap();
    for c in [
        "share_0",
        "share_1",
        "share_2",
        "share_3plus",
        "boot_p16",
        "boot_p84",
    ] {
        assert!(ib.col(c).is_some(), "{c}");
    }
}

#[test]
fn paper_report_writes_every_claim_and_keeps_the_investigation() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    let out = tmp.path().join("report");
    fake_run(&run, true);
    let args = [
        "paper-report",
        run.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--bootstrap",
        "100",
    ];
    let o = wetjam(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    check_report(&out);
    // the run's figures are copied
    assert_eq!(
        std::fs::read(out.join("figures/G_phi.png")).unwrap(),
        b"not really a png"
    );
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    assert!(readme.contains("[G_phi](figures/G_phi.png)"));
    // the synthetic data are built to agree with claim 1 (phi_c 0.64 dry, 0.58 wet, both
    // bracketed) and claim 8 (g(r) peaks at 0.995 and 0.985 = d - delta_0 within a bin)
    let claims = Table::read(&out.join("claims.csv")).unwrap();
    let verdict = |id: &str| {
        claims
            .rows
            .iter()
            .find(|r| r[0] == id)
            .map(|r| r[claims.col("verdict").unwrap()].clone())
            .unwrap()
    };
    assert_eq!(verdict("1"), "reproduced");
    assert_eq!(verdict("8"), "reproduced");
    // and claim 6c, read from units/*/compression.csv
    assert_eq!(verdict("6c"), "reproduced");

    // hand-written notes in the investigation section survive, the rest is regenerated
    let notes = "<!-- investigation -->\n## Investigation\n\nHand-written: checked by eye.\n<!-- /investigation -->";
    let edited = readme.replace(
        &readme[readme.find("<!-- investigation -->").unwrap()
            ..readme.find("<!-- /investigation -->").unwrap() + "<!-- /investigation -->".len()],
        notes,
    );
    std::fs::write(out.join("README.md"), edited).unwrap();
    let first = std::fs::read(out.join("claims.csv")).unwrap();
    let o = wetjam(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let again = std::fs::read_to_string(out.join("README.md")).unwrap();
    assert!(again.contains(notes), "{again}");
    assert_eq!(again.matches("<!-- investigation -->").count(), 1);
    // the same seed gives the same report
    assert_eq!(std::fs::read(out.join("claims.csv")).unwrap(), first);
}

#[test]
fn paper_report_draws_figures_when_the_run_has_none() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    let out = tmp.path().join("report");
    fake_run(&run, false);
    let o = wetjam(&[
        "paper-report",
        run.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--bootstrap",
        "50",
        "--seed",
        "3",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    check_report(&out);
    for fig in [
        "G_phi",
        "P_phi",
        "psi_phi",
        "gr_panels",
        "voronoi_pdf",
        "phi_c",
        "G_P",
    ] {
        let p = out.join(format!("figures/{fig}.png"));
        assert!(
            std::fs::metadata(&p)
                .map(|m| m.len() > 1000)
                .unwrap_or(false),
            "{}",
            p.display()
        );
    }
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    assert!(readme.contains("drawn by paper-report"), "{readme}");
}

#[test]
fn paper_report_names_the_missing_file() {
    let tmp = tempfile::tempdir().unwrap();
    let o = wetjam(&[
        "paper-report",
        tmp.path().to_str().unwrap(),
        "--out",
        tmp.path().join("r").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("scene.toml"), "{e}");
    std::fs::write(tmp.path().join("scene.toml"), "name = \"x\"\n").unwrap();
    let o = wetjam(&[
        "paper-report",
        tmp.path().to_str().unwrap(),
        "--out",
        tmp.path().join("r").to_str().unwrap(),
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("summary.csv"), "{e}");
}
