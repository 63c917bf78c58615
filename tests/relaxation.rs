//! The compression's relaxation choices (`protocol.relaxation`, `fire_below`, `fire_after`)
//! do what `compression.csv` says they did: FIRE below `fire_below` and damped MD above it;
//! with `fire_after`, a relaxation still above `t_th` after that many MD steps is finished
//! by FIRE; a relaxation may be chosen per `Gamma_s`, and the settings (with FIRE's base
//! step `fire_dt`) are recorded in `summary.csv`.

use wetjam::io::table::Table;
use wetjam::protocol::run::{run, RunOptions};
use wetjam::scene::Scene;

const SCENE: &str = r#"
name = "relaxation"
[system]
n = 48
seeds = [1]
[contact]
gamma_s = [0.0]
theta = 0.3490658503988659
v_b = 7.5e-11
[protocol]
phi_ini = 0.45
dphi = 0.02
t_th = 1e-7
t_check_every = 50
dt = 0.01
phi = [0.55, 0.65]
[shear]
g_method = "quasistatic"
gamma_0 = 1e-5
omega = 0.1
n_cyc = 1
[observe]
gr = false
voronoi = false
figures = false
configs = false
"#;

/// Run `SCENE` with `extra` overrides into a fresh temporary folder, returned.
fn run_in_temp(extra: &[&str], tag: &str) -> std::path::PathBuf {
    let out = std::env::temp_dir().join(format!("wetjam-test-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let set: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
    let scene = Scene::from_toml_with(SCENE, tag, &set).unwrap();
    run(&scene, &RunOptions::quiet(&out)).unwrap();
    out
}

fn branch(extra: &[&str], tag: &str) -> (Table, Table) {
    let out = run_in_temp(extra, tag);
    let b = Table::read(&out.join("units/gs0e0_seed1/compression.csv")).unwrap();
    let s = Table::read(&out.join("summary.csv")).unwrap();
    let _ = std::fs::remove_dir_all(&out);
    (b, s)
}

#[test]
fn fire_below_a_phi_and_md_above() {
    let (b, s) = branch(&["protocol.fire_below=0.55"], "fire-below");
    let (cp, cr) = (b.col("phi").unwrap(), b.col("relaxation").unwrap());
    let mut kinds = (0, 0);
    for r in &b.rows {
        let phi: f64 = r[cp].parse().unwrap();
        let want = if phi < 0.55 * (1.0 - 1e-9) {
            "fire"
        } else {
            "md"
        };
        assert_eq!(r[cr], want, "phi = {phi}");
        if want == "fire" {
            kinds.0 += 1
        } else {
            kinds.1 += 1
        }
    }
    assert!(kinds.0 >= 4 && kinds.1 >= 4, "{kinds:?}");
    let c = s.col("relaxation").unwrap();
    assert!(s.rows.iter().all(|r| r[c] == "md;fire<0.55"));
}

#[test]
fn fire_after_finishes_what_md_did_not() {
    // t_th far below what 100 damped steps reach: every relaxation ends with FIRE
    let (b, s) = branch(
        &["protocol.t_th=1e-30", "protocol.fire_after=100"],
        "fire-after",
    );
    let (cr, cs) = (b.col("relaxation").unwrap(), b.col("relax_steps").unwrap());
    assert!(!b.rows.is_empty());
    for r in &b.rows {
        assert_eq!(r[cr], "fire");
        assert!(r[cs].parse::<u64>().unwrap() >= 100, "{r:?}");
    }
    let c = s.col("relaxation").unwrap();
    assert!(s.rows.iter().all(|r| r[c] == "md;fire_after100"));
}

#[test]
fn relaxation_per_gamma_s_and_its_fire_step_are_recorded() {
    let out = run_in_temp(
        &[
            "contact.gamma_s=[0.0, 3e-3]",
            "protocol.relaxation=[\"md\", \"fire\"]",
            "protocol.fire_dt=0.05",
        ],
        "per-gs",
    );
    let mut units: Vec<_> = std::fs::read_dir(out.join("units"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    units.sort();
    assert_eq!(units.len(), 2, "{units:?}");
    for u in &units {
        let dry = u
            .file_name()
            .unwrap()
            .to_str()
            .unwrap()
            .starts_with("gs0e0");
        let b = Table::read(&u.join("compression.csv")).unwrap();
        let c = b.col("relaxation").unwrap();
        let want = if dry { "md" } else { "fire" };
        assert!(b.rows.len() >= 5, "{u:?}");
        assert!(b.rows.iter().all(|r| r[c] == want), "{u:?}");
    }
    let s = Table::read(&out.join("summary.csv")).unwrap();
    let (cg, cr) = (s.col("gamma_s").unwrap(), s.col("relaxation").unwrap());
    let mut seen = (0, 0);
    for r in &s.rows {
        if r[cg].parse::<f64>().unwrap() == 0.0 {
            assert_eq!(r[cr], "md");
            seen.0 += 1;
        } else {
            assert_eq!(r[cr], "fire;fire_dt0.05");
            seen.1 += 1;
        }
    }
    assert_eq!(seen, (2, 2));
    let _ = std::fs::remove_dir_all(&out);

    // a list of the wrong length names the key
    let bad = Scene::from_toml_with(
        SCENE,
        "bad",
        &["protocol.relaxation=[\"md\", \"fire\"]".into()],
    )
    .unwrap_err()
    .to_string();
    assert!(bad.contains("protocol.relaxation"), "{bad}");
    let bad = Scene::from_toml_with(SCENE, "bad", &["protocol.fire_dt=0.5".into()])
        .unwrap_err()
        .to_string();
    assert!(bad.contains("protocol.fire_dt"), "{bad}");
}
