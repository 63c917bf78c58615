//! `run --resume` continues an interrupted run bit-identically. A kill during a compression
//! leaves the states saved so far and nothing of the unit's measurements; such a folder is
//! made from a finished run by deleting what the kill would not have written yet, and the
//! resumed run must reproduce the finished one: every state file byte for byte, every
//! compression branch and the whole summary (all but their timing columns).

use std::path::{Path, PathBuf};

use wetjam::io::table::Table;
use wetjam::protocol::run::{run, RunOptions};
use wetjam::scene::Scene;
use wetjam::scene::{phi_tag, units, Unit};

/// Dry and wet units compressed in steps of `dphi = 0.01` between targets `0.02` apart: an
/// affine step uses up a small part of the neighbour list's skin, so the list of the state
/// saved at a target is still in use after the next step, in memory and after a reload alike.
const SCENE: &str = r#"
name = "resume"
[system]
n = 64
seeds = [1]
[contact]
gamma_s = [0.0, 3e-3]
theta = 0.3490658503988659
v_b = 7.5e-11
[protocol]
phi_ini = 0.52
dphi = 0.01
t_th = 1e-6
dt = 0.01
phi = [0.60, 0.62, 0.64, 0.66]
[shear]
g_method = "oscillatory"
gamma_0 = 1e-3
omega = 0.2
n_cyc = 1
[observe]
gr = false
voronoi = false
configs = false
figures = false
"#;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("wetjam-resume-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn opts(out: &Path, resume: bool) -> RunOptions {
    RunOptions {
        resume,
        ..RunOptions::quiet(out)
    }
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let dest = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &dest);
        } else {
            std::fs::copy(e.path(), dest).unwrap();
        }
    }
}

/// The folder a kill during unit `k_unit`'s compression leaves, after its first `saved`
/// states were written: the earlier units finished, the later ones not started, the joined
/// tables not written.
fn interrupted(whole: &Path, scene: &Scene, k_unit: usize, saved: usize, name: &str) -> PathBuf {
    let dir = tmp(name);
    copy_dir(whole, &dir);
    for f in [
        "summary.csv",
        "summary_mean.csv",
        "phi_c.csv",
        "inflections.csv",
    ] {
        std::fs::remove_file(dir.join(f)).unwrap();
    }
    let targets = scene.protocol.phi.values();
    for (k, u) in units(scene).iter().enumerate() {
        let (unit, states) = (
            dir.join("units").join(u.tag()),
            dir.join("states").join(u.tag()),
        );
        if k == k_unit {
            std::fs::remove_dir_all(unit.join("rows")).unwrap();
            std::fs::remove_file(unit.join("done")).unwrap();
            for &phi in &targets[saved..] {
                std::fs::remove_file(states.join(format!("{}.state", phi_tag(phi)))).unwrap();
            }
        } else if k > k_unit {
            std::fs::remove_dir_all(unit).unwrap();
            std::fs::remove_dir_all(states).unwrap();
        }
    }
    dir
}

/// A table without its timing columns.
fn without_timing(path: &Path) -> Table {
    let mut t = Table::read(path).unwrap();
    for name in ["run_seconds", "seconds"] {
        if let Some(c) = t.col(name) {
            t.header.remove(c);
            for r in &mut t.rows {
                r.remove(c);
            }
        }
    }
    t
}

fn assert_same_run(whole: &Path, resumed: &Path, scene: &Scene, what: &str) {
    for u in units(scene) {
        let unit = |d: &Path| d.join("units").join(u.tag()).join("compression.csv");
        assert_eq!(
            without_timing(&unit(resumed)),
            without_timing(&unit(whole)),
            "{what}: compression branch of {}",
            u.tag()
        );
        for &phi in &scene.protocol.phi.values() {
            let state = |d: &Path| state_path(d, &u, phi);
            assert!(
                std::fs::read(state(resumed)).unwrap() == std::fs::read(state(whole)).unwrap(),
                "{what}: state {} of {} differs",
                phi_tag(phi),
                u.tag()
            );
        }
    }
    assert_eq!(
        without_timing(&resumed.join("summary.csv")),
        without_timing(&whole.join("summary.csv")),
        "{what}: summary.csv"
    );
}

fn state_path(dir: &Path, u: &Unit, phi: f64) -> PathBuf {
    dir.join("states")
        .join(u.tag())
        .join(format!("{}.state", phi_tag(phi)))
}

#[test]
fn resume_after_an_interrupted_compression_is_bit_identical() {
    let scene = Scene::from_toml(SCENE, "resume.toml").unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        let whole = tmp("whole");
        run(&scene, &opts(&whole, false)).unwrap();
        // (unit, states saved): the dry unit and the wet one, from the first target on
        // and midway
        for (k_unit, saved) in [(0, 1), (0, 3), (1, 1), (1, 2)] {
            let what = format!("unit {k_unit} interrupted after {saved} states");
            let dir = interrupted(&whole, &scene, k_unit, saved, &format!("{k_unit}-{saved}"));
            run(&scene, &opts(&dir, true)).unwrap();
            assert_same_run(&whole, &dir, &scene, &what);
            std::fs::remove_dir_all(&dir).unwrap();
        }
        std::fs::remove_dir_all(&whole).unwrap();
    });
}

/// A row without its timing column.
fn row_without_timing(dir: &Path, u: &Unit, phi: f64) -> Table {
    let path = dir
        .join("units")
        .join(u.tag())
        .join("rows")
        .join(format!("{}.csv", phi_tag(phi)));
    without_timing(&path)
}

/// A finished run continued with `--resume` on a grid that adds a point between two saved
/// states: the added state is the one an uninterrupted run on the refined grid saves, byte
/// for byte; the earlier states, rows and branch are untouched; the joined tables hold every
/// point. A scene that drops a point or changes anything else is refused.
#[test]
fn resume_on_a_refined_grid_adds_the_points_an_uninterrupted_run_saves() {
    let fine = Scene::from_toml(SCENE, "resume.toml").unwrap();
    let coarse_text = SCENE.replace("phi = [0.60, 0.62, 0.64, 0.66]", "phi = [0.60, 0.64, 0.66]");
    let coarse = Scene::from_toml(&coarse_text, "resume.toml").unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        let whole = tmp("refine-whole");
        run(&fine, &opts(&whole, false)).unwrap();
        let dir = tmp("refine");
        run(&coarse, &opts(&dir, false)).unwrap();
        let before = tmp("refine-before");
        copy_dir(&dir, &before);

        // not without --resume, nor a scene that drops a point or changes a parameter
        let err = run(&fine, &opts(&dir, false)).unwrap_err().to_string();
        assert!(err.contains("--resume"), "{err}");
        let dropped = Scene::from_toml(
            &SCENE.replace("phi = [0.60, 0.62, 0.64, 0.66]", "phi = [0.60, 0.62, 0.66]"),
            "resume.toml",
        )
        .unwrap();
        let err = run(&dropped, &opts(&dir, true)).unwrap_err().to_string();
        assert!(err.contains("different scene"), "{err}");
        let other = Scene::from_toml(&SCENE.replace("dphi = 0.01", "dphi = 0.005"), "x").unwrap();
        let err = run(&other, &opts(&dir, true)).unwrap_err().to_string();
        assert!(err.contains("different scene"), "{err}");

        run(&fine, &opts(&dir, true)).unwrap();
        assert_eq!(Scene::from_file(&dir.join("scene.toml")).unwrap(), fine);
        for u in units(&fine) {
            let state = |d: &Path, phi| std::fs::read(state_path(d, &u, phi)).unwrap();
            assert!(
                state(&dir, 0.62) == state(&whole, 0.62),
                "added state 0.62 of {} differs from the uninterrupted run's",
                u.tag()
            );
            assert_eq!(
                row_without_timing(&dir, &u, 0.62),
                row_without_timing(&whole, &u, 0.62),
                "row 0.62 of {}",
                u.tag()
            );
            for phi in [0.60, 0.64, 0.66] {
                assert!(
                    state(&dir, phi) == state(&before, phi),
                    "state {phi} rewritten"
                );
                let row = |d: &Path| {
                    let p = d.join("units").join(u.tag()).join("rows");
                    std::fs::read(p.join(format!("{}.csv", phi_tag(phi)))).unwrap()
                };
                assert!(
                    row(&dir) == row(&before),
                    "row {phi} of {} rewritten",
                    u.tag()
                );
            }
            let branch = |d: &Path| {
                std::fs::read(d.join("units").join(u.tag()).join("compression.csv")).unwrap()
            };
            assert!(
                branch(&dir) == branch(&before),
                "branch of {} rewritten",
                u.tag()
            );
        }
        let summary = Table::read(&dir.join("summary.csv")).unwrap();
        let c = summary.col("phi").unwrap();
        let at_062 = summary
            .rows
            .iter()
            .filter(|r| (r[c].parse::<f64>().unwrap() - 0.62).abs() < 1e-12)
            .count();
        assert_eq!(summary.rows.len(), 4 * units(&fine).len());
        assert_eq!(at_062, units(&fine).len());
        // the coarser scene continues the refined run only as a shard (the joined tables
        // are the run's scene's), and leaves its scene as it is
        let err = run(&coarse, &opts(&dir, true)).unwrap_err().to_string();
        assert!(err.contains("--shard"), "{err}");
        let shard = RunOptions {
            shard: Some((1, 1)),
            ..opts(&dir, true)
        };
        run(&coarse, &shard).unwrap();
        assert_eq!(Scene::from_file(&dir.join("scene.toml")).unwrap(), fine);
        // a second resume has nothing left to do
        let summary_bytes = std::fs::read(dir.join("summary.csv")).unwrap();
        run(&fine, &opts(&dir, true)).unwrap();
        assert!(std::fs::read(dir.join("summary.csv")).unwrap() == summary_bytes);
        for d in [whole, dir, before] {
            std::fs::remove_dir_all(d).unwrap();
        }
    });
}
