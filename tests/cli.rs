//! The CLI a user sees: `wetjam bench --help` lists what a user times with, not the tuning
//! and diagnostic flags (documented in validation/PERFORMANCE.md, "Expert flags"), which
//! still work; and what `wetjam run` refuses about its engine.

use std::process::Command;

fn wetjam(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_wetjam"))
        .args(args)
        .output()
        .expect("run wetjam");
    let text =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    (out.status.success(), text)
}

const EXPERT: &[&str] = &[
    "--kernel",
    "--handoff",
    "--workers",
    "--halo",
    "--ceiling",
    "--round-trip",
    "--interleave",
    "--reference-state",
    "--copies",
];

#[test]
fn bench_help_hides_the_expert_flags_and_points_to_them() {
    let (ok, help) = wetjam(&["bench", "--help"]);
    assert!(ok, "{help}");
    for flag in EXPERT {
        assert!(!help.contains(flag), "{flag} shown in:\n{help}");
    }
    for flag in ["--n", "--thread-counts", "--state", "--repeats"] {
        assert!(help.contains(flag), "{flag} missing from:\n{help}");
    }
    assert!(help.contains("validation/PERFORMANCE.md"), "{help}");
}

#[test]
fn hidden_flags_still_parse_and_run() {
    let (ok, out) = wetjam(&["bench", "--round-trip", "--repeats", "1"]);
    assert!(ok, "{out}");
    assert!(out.contains("round_trip_ns"), "{out}");
    let (ok, out) = wetjam(&["bench", "--halo", "sideways", "--n", "64", "--repeats", "1"]);
    assert!(!ok, "a bad value of a hidden flag must be refused:\n{out}");
    assert!(out.contains("halo"), "{out}");
}

/// A jammed dry state of 128 particles at phi = 0.66 saved in `dir` (by `wetjam bench`).
fn jammed_state_file(dir: &std::path::Path) -> std::path::PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let stem = dir.join("jammed");
    let (ok, out) = wetjam(&[
        "bench",
        "--n",
        "128",
        "--phi",
        "0.66",
        "--save-state",
        stem.to_str().unwrap(),
    ]);
    assert!(ok, "{out}");
    dir.join("jammed.state")
}

#[test]
fn compress_steps_a_saved_state_and_saves_each_relaxed_state() {
    let dir = std::env::temp_dir().join(format!("wetjam-cli-compress-{}", std::process::id()));
    let state = jammed_state_file(&dir);
    let prefix = dir.join("c");
    let (ok, out) = wetjam(&[
        "compress",
        state.to_str().unwrap(),
        "--steps",
        "2",
        "--dphi",
        "1e-3",
        "--t-check-every",
        "50",
        "--out-prefix",
        prefix.to_str().unwrap(),
    ]);
    assert!(ok, "{out}");
    let rows: Vec<Vec<f64>> = out
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 2, "{out}");
    // phi up by dphi per step; each relaxation ended at a test of T (a multiple of the
    // test interval) with T < t_th
    assert!(
        (rows[0][1] - 0.661).abs() < 1e-9 && (rows[1][1] - 0.662).abs() < 1e-9,
        "{out}"
    );
    for r in &rows {
        assert_eq!(r[6] as u64 % 50, 0, "{out}");
        assert!(r[7] < 1e-8, "{out}");
    }
    assert!(dir.join("c_1.state").exists() && dir.join("c_2.state").exists());
    let (ok, out) = wetjam(&[
        "compress",
        state.to_str().unwrap(),
        "--steps",
        "1",
        "--dphi",
        "0.5",
        "--out-prefix",
        prefix.to_str().unwrap(),
    ]);
    assert!(
        !ok && out.contains("`--dphi`") && out.contains("0 < dphi < 0.1"),
        "{out}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn compress_with_fire_relaxation_ends_each_step_at_force_balance() {
    let dir = std::env::temp_dir().join(format!("wetjam-cli-compress-fire-{}", std::process::id()));
    let state = jammed_state_file(&dir);
    let prefix = dir.join("f");
    let (ok, out) = wetjam(&[
        "compress",
        state.to_str().unwrap(),
        "--steps",
        "1",
        "--dphi",
        "1e-3",
        "--relaxation",
        "fire",
        "--f-tol",
        "1e-10",
        "--fire-dt",
        "0.02",
        "--out-prefix",
        prefix.to_str().unwrap(),
    ]);
    assert!(ok, "{out}");
    let row: Vec<f64> = out
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    assert!((row[1] - 0.661).abs() < 1e-9, "{out}");
    assert!(
        row[6] > 0.0 && row[7] == 0.0,
        "FIRE iterations counted, no kinetic energy: {out}"
    );
    // the saved state is a minimum: every static force below f_tol
    let forces = dir.join("f.csv");
    let (ok, ev) = wetjam(&[
        "evaluate",
        dir.join("f_1.state").to_str().unwrap(),
        "--static",
        "--forces",
        forces.to_str().unwrap(),
    ]);
    assert!(ok, "{ev}");
    let fmax = std::fs::read_to_string(&forces)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<f64> = l.split(',').skip(1).map(|x| x.parse().unwrap()).collect();
            (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt()
        })
        .fold(0.0, f64::max);
    assert!(fmax < 1e-10, "max |F| = {fmax:e}");
    for (flag, value, says) in [
        (
            "--relaxation",
            "sd",
            "allowed values are \"md\" and \"fire\"",
        ),
        ("--f-tol", "0", "f_tol > 0"),
        ("--fire-dt", "0", "fire_dt > 0"),
    ] {
        let mut args = vec!["compress", state.to_str().unwrap(), "--steps", "1"];
        if flag != "--relaxation" {
            args.extend(["--relaxation", "fire"]);
        }
        args.extend([flag, value, "--out-prefix", prefix.to_str().unwrap()]);
        let (ok, out) = wetjam(&args);
        assert!(
            !ok && out.contains(&format!("`{flag}`")) && out.contains(says),
            "{out}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn md_under_steady_shear_advances_the_strain_and_saves_every_k_steps() {
    let dir = std::env::temp_dir().join(format!("wetjam-cli-md-{}", std::process::id()));
    let state = jammed_state_file(&dir);
    let end = dir.join("sheared.state");
    let (ok, out) = wetjam(&[
        "md",
        state.to_str().unwrap(),
        "--steps",
        "300",
        "--dt",
        "0.005",
        "--gammadot",
        "1e-2",
        "--save-every",
        "100",
        "--out",
        end.to_str().unwrap(),
    ]);
    assert!(ok, "{out}");
    let strain = |p: &std::path::Path| -> (f64, f64) {
        let text = std::fs::read_to_string(p).unwrap();
        let get = |k: &str| -> f64 {
            text.lines()
                .find_map(|l| l.strip_prefix(&format!("{k} ")))
                .unwrap()
                .trim()
                .parse()
                .unwrap()
        };
        (get("gamma"), get("gammadot"))
    };
    for k in [100, 200, 300] {
        let (g, gd) = strain(&dir.join(format!("sheared_{k}.state")));
        assert!(
            (g - 1e-2 * 0.005 * k as f64).abs() < 1e-12,
            "step {k}: gamma {g}"
        );
        assert_eq!(gd, 1e-2);
    }
    assert_eq!(
        std::fs::read(&end).unwrap(),
        std::fs::read(dir.join("sheared_300.state")).unwrap()
    );
    let (ok, out) = wetjam(&[
        "md",
        state.to_str().unwrap(),
        "--steps",
        "10",
        "--save-every",
        "0",
        "--out",
        end.to_str().unwrap(),
    ]);
    assert!(!ok && out.contains("`--save-every`"), "{out}");
    std::fs::remove_dir_all(&dir).ok();
}

/// `--prepare` names where the LAMMPS engine prepares: refused by name with the Rust engine,
/// and for a value it does not know, before anything runs.
#[test]
fn prepare_is_refused_without_the_lammps_engine_and_for_unknown_values() {
    let (ok, out) = wetjam(&["run", "--prepare", "wetjam", "--out", "/nonexistent/x"]);
    assert!(
        !ok && out.contains("`--prepare`") && out.contains("--engine lammps"),
        "{out}"
    );
    let (ok, out) = wetjam(&[
        "run",
        "--engine",
        "lammps",
        "--prepare",
        "lmp",
        "--out",
        "/nonexistent/x",
    ]);
    assert!(!ok && out.contains("`--prepare` = \"lmp\""), "{out}");
}
