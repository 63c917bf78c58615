//! The protocol end to end: scene parsing, a tiny run, bit-identical save/reload,
//! resume after a kill, and shards + merge equal to one whole run.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use wetjam::io::state_file;
use wetjam::io::table::Table;
use wetjam::protocol::run::{run, RunOptions};
use wetjam::scene::Scene;
use wetjam::{Drive, Integrator};

/// A scene small enough for a test. Its states are relaxed only to `T < 1e-7` and sheared
/// for one cycle, so `G` is the fit of a stress signal `G gamma_0` against that of the
/// residual motion: at `gamma_0 = 1e-5` the signal is lost in it, at `1e-3` it is not (this
/// scene with `seeds = [1, 2, 3, 4, 5, 6, 7, 8]`, by `wetjam run`: at phi = 0.70, `G` from
/// -1.3 to 1.1 for the 16 runs at `1e-5`, from 0.058 to 0.19 at `1e-3`).
const TINY: &str = r#"
name = "tiny"
[system]
n = 40
seeds = [1, 2]
[contact]
gamma_s = [0.0, 3e-3]
theta = 0.3490658503988659
v_b = 7.5e-11
[protocol]
phi_ini = 0.45
dphi = 0.01
t_th = 1e-7
dt = 0.01
phi = [0.60, 0.62, 0.64, 0.66, 0.68, 0.70]
[shear]
gamma_0 = 1e-3
omega = 0.2
n_cyc = 1
[observe]
gr_bins = 50
voronoi_bins = 10
"#;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("wetjam-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn opts(out: &Path) -> RunOptions {
    RunOptions::quiet(out)
}

/// A table without its timing column, for exact comparison.
fn without_timing(path: &Path) -> Table {
    let mut t = Table::read(path).unwrap();
    if let Some(c) = t.col("run_seconds") {
        t.header.remove(c);
        for r in &mut t.rows {
            r.remove(c);
        }
    }
    t
}

fn tiny() -> Scene {
    Scene::from_toml(TINY, "tiny.toml").unwrap()
}

#[test]
fn scene_errors_name_the_key() {
    // the scene's error for TINY with one text replaced
    let error_of = |from: &str, to: &str| {
        assert!(TINY.contains(from), "{from:?} in the tiny scene");
        Scene::from_toml(&TINY.replace(from, to), "s.toml")
            .unwrap_err()
            .to_string()
    };
    let e = error_of("n_cyc = 1", "n_cyc = 1\nncyc = 2");
    assert!(e.starts_with("scene s.toml: unknown field `ncyc`"), "{e}");
    for (from, to, expected) in [
        (
            "omega = 0.2",
            "omega = -0.2",
            "`shear.omega` = -0.2: allowed range is omega > 0",
        ),
        (
            "gamma_s = [0.0, 3e-3]",
            "gamma_s = [0.0, -1e-3]",
            "`gamma_s` = -0.001: allowed range is gamma_s >= 0",
        ),
        (
            "0.70]",
            "1.2]",
            "`protocol.phi` = 1.2: allowed range is phi_ini < phi < 1",
        ),
        (
            "t_th = 1e-7",
            "t_th = 1e-7\nrelaxation = \"slow\"",
            "`protocol.relaxation` = slow: allowed range is one of \"md\", \"fire\"",
        ),
    ] {
        assert_eq!(
            error_of(from, to),
            format!("scene s.toml: invalid parameter {expected}")
        );
    }
    let e = Scene::from_toml("[system]\nn = 3", "s.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing field"), "{e}");
}

#[test]
fn save_and_reload_continue_bit_identically() {
    let scene = tiny();
    let u = wetjam::scene::Unit {
        gamma_s: 3e-3,
        seed: 5,
    };
    let mut sys = wetjam::protocol::run::prepare(&scene, &u).unwrap();
    sys.rescale(0.8); // phi 0.45 -> 0.88: overlaps, bridges, dynamics
    sys.run(Integrator::Adams, 0.01, &Drive::Fixed, 200)
        .unwrap();
    let dir = tmp("reload");
    let path = dir.join("s.state");
    state_file::save(&mut sys, 5, &path).unwrap();
    let drive = Drive::Oscillatory {
        gamma_0: 1e-3,
        omega: 0.1,
        t0: 0.0,
    };
    sys.run(Integrator::Adams, 0.01, &drive, 300).unwrap();
    let mut back = state_file::load(&path, scene.system.skin).unwrap();
    assert_eq!(back.seed, 5);
    let b = &mut back.system;
    b.run(Integrator::Adams, 0.01, &drive, 300).unwrap();
    assert!(b.bridges().len() > 10);
    assert_eq!(b.state.id, sys.state.id);
    assert!(
        b.state.pos == sys.state.pos,
        "positions differ after reload"
    );
    assert!(
        b.state.vel == sys.state.vel,
        "velocities differ after reload"
    );
    assert_eq!(b.bridges(), sys.bridges());
    assert_eq!(b.state.bx, sys.state.bx);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn tiny_run_writes_every_table_and_resume_and_shards_agree() {
    let scene = tiny();
    let whole = tmp("whole");
    run(&scene, &opts(&whole)).unwrap();

    // summary: one row per (gamma_s, phi, seed), with the documented columns
    let s = Table::read(&whole.join("summary.csv")).unwrap();
    assert_eq!(s.rows.len(), 2 * 2 * 6);
    for c in [
        "gamma_s",
        "phi",
        "seed",
        "G",
        "G_loss",
        "P",
        "B",
        "Z",
        "Z_no_rattlers",
        "n_con",
        "n_plus",
        "n_minus",
        "psi_plus",
        "psi_minus",
        "voronoi_var",
        "bridges",
        "g_method",
        "run_seconds",
    ] {
        assert!(s.col(c).is_some(), "summary lacks {c}");
    }
    let get = |r: &Vec<String>, c: &str| -> f64 { r[s.col(c).unwrap()].parse().unwrap() };
    for r in &s.rows {
        for c in ["G", "P", "Z", "voronoi_var", "psi_plus"] {
            assert!(get(r, c).is_finite(), "{c} not finite in {r:?}");
        }
        // dry contacts are all repulsive
        if get(r, "gamma_s") == 0.0 {
            assert_eq!(get(r, "n_minus"), 0.0);
        }
    }
    // at phi = 0.70 every run is jammed and rigid
    for r in s
        .rows
        .iter()
        .filter(|r| (get(r, "phi") - 0.70).abs() < 1e-9)
    {
        assert!(
            get(r, "G") > 1e-3 && get(r, "P") > 0.0 && get(r, "Z") > 6.0,
            "{r:?}"
        );
    }
    for f in ["phi_c.csv", "inflections.csv"] {
        assert!(whole.join(f).exists(), "{f}");
    }
    // phi_c.csv says whether the sweep brackets phi_c: "true" exactly when a lower scanned
    // phi exists below phi_c_stable
    let pc = Table::read(&whole.join("phi_c.csv")).unwrap();
    let lowest = s
        .rows
        .iter()
        .map(|r| get(r, "phi"))
        .fold(f64::INFINITY, f64::min);
    assert!(!pc.rows.is_empty());
    for r in &pc.rows {
        let stable = &r[pc.col("phi_c_stable").unwrap()];
        let expect = match stable.parse::<f64>() {
            Ok(v) if v > lowest + 1e-12 => "true",
            Ok(_) => "false",
            Err(_) => "",
        };
        assert_eq!(r[pc.col("phi_c_bracketed").unwrap()], expect, "{r:?}");
    }
    // seed means: two seeds per (gamma_s, phi), mean of G equals the average of the rows
    let m = Table::read(&whole.join("summary_mean.csv")).unwrap();
    assert_eq!(m.rows.len(), 2 * 6);
    let r0 = &m.rows[0];
    assert_eq!(r0[m.col("n_seeds").unwrap()], "2");
    let g_rows: Vec<f64> = s
        .rows
        .iter()
        .filter(|r| r[s.col("gamma_s").unwrap()] == r0[0] && r[s.col("phi").unwrap()] == r0[1])
        .map(|r| get(r, "G"))
        .collect();
    let g_mean: f64 = r0[m.col("G").unwrap()].parse().unwrap();
    assert!((g_mean - 0.5 * (g_rows[0] + g_rows[1])).abs() <= 1e-15 * g_mean.abs());
    assert!(!r0[m.col("G_stderr").unwrap()].is_empty());
    for fig in [
        "force_curve",
        "G_phi",
        "P_phi",
        "B_phi",
        "Z_phi",
        "psi_phi",
        "gr_panels",
        "voronoi_pdf",
        "voronoi_var",
        "phi_c",
        "G_P",
        "G_Z",
    ] {
        for ext in ["png", "svg"] {
            let p = whole.join(format!("figures/{fig}.{ext}"));
            assert!(
                std::fs::metadata(&p)
                    .map(|m| m.len() > 1000)
                    .unwrap_or(false),
                "{}",
                p.display()
            );
        }
    }
    let tag = "gs3e-3_seed1_phi0.64000";
    let gr = Table::read(&whole.join("gr").join(format!("gr_{tag}.csv"))).unwrap();
    assert_eq!(gr.rows.len(), 50);
    let vor = Table::read(&whole.join("voronoi").join(format!("voronoi_{tag}.csv"))).unwrap();
    assert_eq!(vor.rows.len(), 40);
    for ext in ["state", "data", "dump", "bridges"] {
        let p = whole.join(format!("states/gs3e-3_seed1/phi0.64000.{ext}"));
        assert!(p.exists(), "{}", p.display());
    }
    // a second run into the same folder is refused, earlier output untouched
    let before = std::fs::read(whole.join("summary.csv")).unwrap();
    let e = run(&scene, &opts(&whole)).unwrap_err().to_string();
    assert!(e.contains("already holds a run"), "{e}");
    assert_eq!(std::fs::read(whole.join("summary.csv")).unwrap(), before);

    // shards, then merge
    let sharded = tmp("sharded");
    for i in 1..=3 {
        let mut o = opts(&sharded);
        o.shard = Some((i, 3));
        run(&scene, &o).unwrap();
    }
    wetjam::protocol::run::finalize(&sharded, &scene, true).unwrap();
    assert_eq!(
        without_timing(&sharded.join("summary.csv")),
        without_timing(&whole.join("summary.csv"))
    );

    // a killed run, resumed, gives the same tables
    let killed = tmp("killed");
    let scene_file = killed.with_extension("toml");
    std::fs::write(&scene_file, TINY).unwrap();
    let exe = env!("CARGO_BIN_EXE_wetjam");
    let mut child = Command::new(exe)
        .args([
            "run",
            scene_file.to_str().unwrap(),
            "--out",
            killed.to_str().unwrap(),
            "--quiet",
        ])
        .spawn()
        .unwrap();
    let mark = killed.join("states/gs0e0_seed2/phi0.64000.state");
    let t = Instant::now();
    while !mark.exists() && t.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        mark.exists(),
        "the run did not get far enough to be killed midway"
    );
    assert!(
        !killed.join("summary.csv").exists(),
        "killed before the end"
    );
    let status = Command::new(exe)
        .args([
            "run",
            scene_file.to_str().unwrap(),
            "--out",
            killed.to_str().unwrap(),
            "--quiet",
            "--resume",
        ])
        .status()
        .unwrap();
    assert!(status.success());
    assert_eq!(
        without_timing(&killed.join("summary.csv")),
        without_timing(&whole.join("summary.csv"))
    );
    for d in [whole, sharded, killed] {
        std::fs::remove_dir_all(&d).unwrap();
    }
    std::fs::remove_file(&scene_file).unwrap();
}

/// `protocol.phi_ini` per `gamma_s`: each unit starts from its own placement and measures
/// the grid's points above it only, exactly as a scene of its surface tension alone would.
#[test]
fn phi_ini_per_gamma_s_starts_each_unit_at_its_own() {
    let with = |from: &str, to: &str, text: &str| {
        assert!(text.contains(from), "{from:?}");
        text.replace(from, to)
    };
    // the grid with a point below the wet unit's start
    let grid = with("phi = [0.60", "phi = [0.56, 0.60", TINY);
    let both = with("phi_ini = 0.45", "phi_ini = [0.45, 0.59]", &grid);
    let both = Scene::from_toml(&both, "both.toml").unwrap();
    assert_eq!(both.phi_targets(0.0).len(), 7);
    assert_eq!(
        both.phi_targets(3e-3),
        vec![0.60, 0.62, 0.64, 0.66, 0.68, 0.70]
    );
    let wet_alone = with("gamma_s = [0.0, 3e-3]", "gamma_s = [3e-3]", TINY);
    let wet_alone = with("phi_ini = 0.45", "phi_ini = 0.59", &wet_alone);
    let wet_alone = Scene::from_toml(&wet_alone, "wet.toml").unwrap();
    let dry_alone = with("gamma_s = [0.0, 3e-3]", "gamma_s = [0.0]", &grid);
    let dry_alone = Scene::from_toml(&dry_alone, "dry.toml").unwrap();

    let (d_both, d_wet, d_dry) = (tmp("ini-both"), tmp("ini-wet"), tmp("ini-dry"));
    run(&both, &opts(&d_both)).unwrap();
    run(&wet_alone, &opts(&d_wet)).unwrap();
    run(&dry_alone, &opts(&d_dry)).unwrap();
    let s = without_timing(&d_both.join("summary.csv"));
    assert_eq!(s.rows.len(), 2 * 7 + 2 * 6);
    let gc = s.col("gamma_s").unwrap();
    let rows_of =
        |g: &str| -> Vec<Vec<String>> { s.rows.iter().filter(|r| r[gc] == g).cloned().collect() };
    assert_eq!(
        rows_of("3e-3"),
        without_timing(&d_wet.join("summary.csv")).rows
    );
    assert_eq!(
        rows_of("0e0"),
        without_timing(&d_dry.join("summary.csv")).rows
    );
    assert!(!d_both.join("states/gs3e-3_seed1/phi0.56000.state").exists());
    for d in [d_both, d_wet, d_dry] {
        std::fs::remove_dir_all(&d).unwrap();
    }

    // a list of the wrong length, and a start with no grid point above it, are refused
    for (from, to, expected) in [
        (
            "phi_ini = 0.45",
            "phi_ini = [0.45]",
            "`protocol.phi_ini` = [0.45]: allowed range is one number, or one per contact.gamma_s",
        ),
        (
            "phi_ini = 0.45",
            "phi_ini = [0.45, 0.59]\nfire_below = 0.4",
            "`protocol.fire_below` = 0.4: allowed range is phi_ini < fire_below < 1",
        ),
    ] {
        let e = Scene::from_toml(&TINY.replace(from, to), "s.toml")
            .unwrap_err()
            .to_string();
        assert_eq!(e, format!("scene s.toml: invalid parameter {expected}"));
    }
    let high = with("phi_ini = 0.45", "phi_ini = [0.45, 0.59]", TINY);
    let high = with(
        "[0.60, 0.62, 0.64, 0.66, 0.68, 0.70]",
        "[0.55, 0.58]",
        &high,
    );
    let e = Scene::from_toml(&high, "s.toml").unwrap_err().to_string();
    assert!(
        e.contains("at least one phi above every unit's phi_ini"),
        "{e}"
    );
}

#[test]
fn linear_response_method_fills_the_same_tables_without_time_stepping() {
    // "linear" relaxes each saved state with FIRE (qs_f_tol), then solves the frequency
    // domain response: no MD step, FIRE iterations only
    let text = TINY
        .replace("seeds = [1, 2]", "seeds = [1]")
        .replace(
            "n_cyc = 1",
            "n_cyc = 1\ng_method = \"linear\"\nb_method = \"linear\"",
        )
        .replace(
            "[observe]",
            "[observe]\ngr = false\nvoronoi = false\nfigures = false\nconfigs = false",
        );
    let scene = Scene::from_toml(&text, "linear.toml").unwrap();
    let out = tmp("linear");
    run(&scene, &opts(&out)).unwrap();
    let s = Table::read(&out.join("summary.csv")).unwrap();
    assert_eq!(s.rows.len(), 2 * 6);
    let col = |c: &str| s.col(c).unwrap();
    for r in &s.rows {
        assert_eq!(r[col("g_method")], "linear");
        let steps: u64 = r[col("shear_steps")].parse().unwrap();
        assert!(
            steps <= 2_000_000,
            "FIRE iterations of the relaxation: {steps}"
        );
        assert_eq!(
            r[col("B")],
            r[col("B_linear")],
            "b_method = linear reports the linear B"
        );
        assert!(
            r[col("voronoi_var")].is_empty(),
            "Voronoi not asked, not computed"
        );
    }
    assert!(!out.join("gr").exists() && !out.join("figures").exists());
    // the value in the table is the linear response, at the scene's omega, of the saved state
    // relaxed to force balance
    let r = s
        .rows
        .iter()
        .find(|r| r[col("gamma_s")] == "3e-3" && r[col("phi")] == "7e-1")
        .unwrap();
    let mut saved =
        state_file::load(&out.join("states/gs3e-3_seed1/phi0.70000.state"), 0.15).unwrap();
    let steps: u64 = r[col("shear_steps")].parse().unwrap();
    assert!(steps > 0, "a saved MD state is not in force balance");
    let mut fp =
        wetjam::engine::fire::FireParams::new(scene.qs_fire_dt(3e-3), scene.protocol.f_tol);
    fp.max_iter = scene.protocol.max_relax_steps;
    let rep = wetjam::engine::fire::minimize(&mut saved.system, &fp).unwrap();
    assert!(rep.converged);
    assert_eq!(rep.iterations, steps);
    let g = wetjam::measure::linear::shear_response(&mut saved.system, &[0.2], &Default::default())
        .unwrap();
    let g_table: f64 = r[col("G")].parse().unwrap();
    assert_eq!(g_table, g[0].storage);
    assert!(
        g_table > 1e-3,
        "a jammed state at phi = 0.70 is rigid: G = {g_table}"
    );
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn quasistatic_method_fills_the_summary() {
    let text = TINY
        .replace("seeds = [1, 2]", "seeds = [1]")
        .replace(
            "phi = [0.60, 0.62, 0.64, 0.66, 0.68, 0.70]",
            "phi = [0.62, 0.70]",
        )
        .replace(
            "n_cyc = 1",
            "n_cyc = 1\ng_method = \"quasistatic\"\nqs_strain = 2e-6\nqs_f_tol = 1e-12",
        )
        .replace(
            "[observe]",
            "[observe]\ngr = false\nvoronoi = false\nfigures = false\nconfigs = false",
        );
    let scene = Scene::from_toml(&text, "qs.toml").unwrap();
    let out = tmp("quasistatic");
    run(&scene, &opts(&out)).unwrap();
    let s = Table::read(&out.join("summary.csv")).unwrap();
    assert_eq!(s.rows.len(), 2 * 2);
    let col = |c: &str| s.col(c).unwrap();
    for r in &s.rows {
        assert_eq!(r[col("g_method")], "quasistatic");
        assert_eq!(r[col("G_loss")], "NaN", "no loss modulus at zero frequency");
        let steps: u64 = r[col("shear_steps")].parse().unwrap();
        assert!(steps > 0, "FIRE iterations are counted");
    }
    // at phi = 0.70 the state is jammed: G is the central difference of the relaxed stress
    // of the saved state, recomputed here
    for gs in ["0e0", "3e-3"] {
        let r = s
            .rows
            .iter()
            .find(|r| r[col("gamma_s")] == gs && r[col("phi")] == "7e-1")
            .unwrap();
        let path = format!("states/gs{gs}_seed1/phi0.70000.state");
        let mut saved = state_file::load(&out.join(path), 0.15).unwrap();
        let spec = wetjam::protocol::quasistatic::QuasiStaticSpec {
            strain: 2e-6,
            f_tol: 1e-12,
            fire_dt: 0.05,
            max_iter: 2_000_000,
        };
        let q = wetjam::protocol::quasistatic::quasistatic(&mut saved.system, &spec).unwrap();
        let g_table: f64 = r[col("G")].parse().unwrap();
        assert_eq!(g_table, q.g);
        assert!(g_table > 1e-3, "phi = 0.70 is rigid: G = {g_table}");
    }
    let bad = text.replace("qs_strain = 2e-6", "qs_strain = 0.5");
    let e = Scene::from_toml(&bad, "s.toml").unwrap_err().to_string();
    assert_eq!(
        e,
        "scene s.toml: invalid parameter `shear.qs_strain` = 0.5: allowed range is 0 < qs_strain <= 1e-2 (a small strain step)"
    );
    std::fs::remove_dir_all(&out).unwrap();
}

/// `--engine lammps` refuses, before any unit starts and naming the scene key, what
/// `lammps/inputs/compress.lmp` cannot do as the Rust compression does.
#[test]
fn the_lammps_engine_refuses_what_compress_lmp_cannot_do() {
    use wetjam::protocol::lammps_engine::LammpsEngine;
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let eng = LammpsEngine {
        ranks: 2,
        // any executable file: the scene is refused before LAMMPS would run
        wetlmp: PathBuf::from(env!("CARGO_BIN_EXE_wetjam")),
        mpirun: PathBuf::from("mpirun"),
        inputs: root.join("lammps/inputs"),
        prepare: true,
        checkpoint_every: None,
    };
    let scene = |from: &str, to: &str| Scene::from_toml(&TINY.replace(from, to), "s.toml").unwrap();
    // TINY: Adams (the default integrator) with the MD relaxation
    let e = eng.check(&scene("", "")).unwrap_err().to_string();
    assert!(
        e.contains("protocol.integrator") && e.contains("verlet"),
        "{e}"
    );
    let fire = |s: &str| s.replace("dt = 0.01\n", "dt = 0.01\nrelaxation = \"fire\"\n");
    assert!(eng
        .check(&Scene::from_toml(&fire(TINY), "s.toml").unwrap())
        .is_ok());
    let bi = fire(TINY).replace(
        "n = 40\n",
        "n = 40\ndiameters = [1.0, 1.4]\nfractions = [0.5, 0.5]\n",
    );
    let e = eng
        .check(&Scene::from_toml(&bi, "s.toml").unwrap())
        .unwrap_err()
        .to_string();
    assert!(e.contains("system.diameters"), "{e}");
    let below = TINY.replace("dt = 0.01\n", "dt = 0.01\nfire_below = 0.55\n");
    let e = eng
        .check(&Scene::from_toml(&below, "s.toml").unwrap())
        .unwrap_err()
        .to_string();
    assert!(e.contains("fire_below"), "{e}");
    // checkpointed chunks are FIRE's: an MD relaxation is refused by name
    let chunked = LammpsEngine {
        checkpoint_every: Some(1000),
        ..eng.clone()
    };
    let md_verlet = TINY.replace("dt = 0.01\n", "dt = 0.01\nintegrator = \"verlet\"\n");
    assert!(eng
        .check(&Scene::from_toml(&md_verlet, "s.toml").unwrap())
        .is_ok());
    let e = chunked
        .check(&Scene::from_toml(&md_verlet, "s.toml").unwrap())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("--checkpoint-every") && e.contains("protocol.relaxation"),
        "{e}"
    );
    assert!(chunked
        .check(&Scene::from_toml(&fire(TINY), "s.toml").unwrap())
        .is_ok());
    let none = LammpsEngine {
        wetlmp: root.join("no-such-wetlmp"),
        ..eng.clone()
    };
    let e = none.check(&scene("", "")).unwrap_err().to_string();
    assert!(
        e.contains("no LAMMPS executable") && e.contains("WETLMP"),
        "{e}"
    );
    let zero = LammpsEngine { ranks: 0, ..eng };
    let e = zero.check(&scene("", "")).unwrap_err().to_string();
    assert!(e.contains("`--np`"), "{e}");
}
