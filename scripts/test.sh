#!/usr/bin/env bash
# The project's test command: format, lints, then every Rust test.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo fmt --all -- --check
cargo clippy --all-targets --release -- -D warnings
cargo test --release
