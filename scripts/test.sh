#!/usr/bin/env bash
# The project's test command: setup (idempotent), format, lints, every Rust test, then the
# LAMMPS side's ctests, and the cross-validation against LAMMPS, freud and MDAnalysis.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cargo fmt --all -- --check
cargo clippy --all-targets --release -- -D warnings
cargo test --release
WETJAM_SKIP_SETUP=1 sh scripts/test-lammps.sh
sh scripts/validate.sh --ci
