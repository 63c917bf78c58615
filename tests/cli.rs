//! The CLI a user sees: `wetjam bench --help` lists what a user times with, not the tuning
//! and diagnostic flags (documented in validation/PERFORMANCE.md, "Expert flags"), which
//! still work.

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
