#!/usr/bin/env bash
# The project's test command: setup (idempotent), format, lints, every Rust test, then the
# LAMMPS side's ctests, the cross-validation against LAMMPS, freud and MDAnalysis, and a
# smoke run of the paper reproduction.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cargo fmt --all -- --check
cargo clippy --all-targets --release -- -D warnings
cargo test --release
WETJAM_SKIP_SETUP=1 sh scripts/test-lammps.sh
sh scripts/validate.sh --ci --check-committed
# the reproduction pipeline end to end at N = 128 (2 Gamma_s, 2 seeds, 6 phi): every file and
# figure of the checked-in quick reproduction produced, the claims table complete
smoke=$(mktemp -d)
bash scripts/reproduce-paper.sh --smoke "$smoke" --jobs 2
validation/.venv/bin/python validation/check_paper_outputs.py "$smoke" validation/paper-quick
rm -rf "$smoke"
