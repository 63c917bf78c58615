//! A unit that fails is recorded and the others go on: a sweep whose wet unit is stopped by
//! the runtime guards (an overlap guard of 0.1 d, below the zero-force overlap
//! `delta_0 = 0.177 d` of `Gamma_s = 3e-2` that every bridged contact settles at, and far
//! above the dry overlaps at `phi <= 0.64`) still finishes its dry unit, and the tables mark
//! the failed one.

use std::path::PathBuf;

use wetjam::io::table::Table;
use wetjam::protocol::run::{run, RunOptions};
use wetjam::scene::Scene;

const SCENE: &str = r#"
name = "one-fails"
[system]
n = 48
seeds = [1]
[contact]
gamma_s = [0.0, 3e-2]
theta = 0.3490658503988659
v_b = 7.5e-11
[protocol]
phi_ini = 0.45
dphi = 0.02
t_th = 1e-6
t_check_every = 50
dt = [0.01, 0.002]
phi = [0.60, 0.64]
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
[guard]
max_overlap = 0.1
"#;

#[test]
fn a_failed_unit_is_marked_and_the_others_finish() {
    let out: PathBuf =
        std::env::temp_dir().join(format!("wetjam-test-{}-failures", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let scene = Scene::from_toml(SCENE, "failures").unwrap();
    let opts = RunOptions::quiet(&out);
    let err = run(&scene, &opts).unwrap_err().to_string();
    assert!(err.contains("1 of 2 units failed"), "{err}");
    assert!(err.contains("gs3e-2_seed1"), "{err}");

    let units = Table::read(&out.join("units.csv")).unwrap();
    let status: Vec<(String, String)> = units
        .rows
        .iter()
        .map(|r| (r[0].clone(), r[2].clone()))
        .collect();
    assert_eq!(status.len(), 2);
    assert_eq!(status[0].1, "done", "{status:?}");
    assert_eq!(status[1].1, "failed", "{status:?}");
    let reason = std::fs::read_to_string(out.join("units/gs3e-2_seed1/failed")).unwrap();
    assert!(reason.lines().count() >= 2, "{reason}");

    // the dry unit's rows are all there, the failed unit's none
    let summary = Table::read(&out.join("summary.csv")).unwrap();
    let g = summary.col("gamma_s").unwrap();
    assert_eq!(summary.rows.len(), 2);
    assert!(summary
        .rows
        .iter()
        .all(|r| r[g].parse::<f64>().unwrap() == 0.0));
    // the compression settings are recorded per row
    let tc = summary.col("t_check_every").unwrap();
    assert!(summary.rows.iter().all(|r| r[tc] == "50"));
    let phic = Table::read(&out.join("phi_c.csv")).unwrap();
    let st = phic.col("status").unwrap();
    assert!(phic.rows.iter().any(|r| r[st] == "failed"));

    // a resumed run skips the failed unit instead of repeating it, and says so again
    let mut again = opts.clone();
    again.resume = true;
    let err = run(&scene, &again).unwrap_err().to_string();
    assert!(err.contains("1 of 2 units failed"), "{err}");
    let _ = std::fs::remove_dir_all(&out);
}
