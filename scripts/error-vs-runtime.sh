#!/bin/sh
# wetjam — error against run time of the shear-modulus methods and of the state preparation.
#   scripts/error-vs-runtime.sh            regenerates validation/error-vs-runtime/ (the
#                                          checked-in tables and plots; ~16 min on the shared 2 cores)
#   scripts/error-vs-runtime.sh --quick    a small version into target/error-vs-runtime-quick
#                                          (~2-3 min), for trying
# Extra arguments go to the study (examples/error_vs_runtime.rs): --out DIR, --replot (redraw
# the plots from the tables in DIR without simulating).
# validation/error-vs-runtime/README.md states the findings; update it after a full run.
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"
cargo build --release --quiet --example error_vs_runtime
exec target/release/examples/error_vs_runtime "$@"
