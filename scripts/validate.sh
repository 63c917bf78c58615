#!/bin/sh
# wetjam — cross-validation of the Rust code against LAMMPS, freud, MDAnalysis and scipy.
#   scripts/validate.sh [--ci] [--check-committed]
#   scripts/validate.sh --full
# Builds what is missing (the Rust release binary, build/lammps/wetlmp), makes the Python
# environment (scripts/setup-python.sh), runs the harness in validation/ (pytest) and
# regenerates validation/REPORT.md and validation/plots/*.png. Exits non-zero when any
# comparison misses its tolerance.
#   WETJAM=path/to/wetjam   use this binary (default target/release/wetjam, built if missing)
#   WETLMP=path/to/wetlmp   use this LAMMPS driver (default build/lammps/wetlmp)
# --ci is the CI size (about 4-5 minutes on 2 cores once built).
# --full: instead, the compression protocol in both codes over 8 seeds at N = 1000, relaxed
# by the paper's damped MD and by the reproduction scene's FIRE (the distributions of phi_c,
# P, Z and G, two-sample tests; validation/full_compression.py) into
# validation/REPORT-full.md; about 75 minutes on 2 cores.
# --check-committed: fail also when validation/REPORT.md as it was before the run (in a
# clean clone, the committed one) disagrees with the regenerated one in a verdict, a count
# or the code it was generated from (validation/check_report.py). scripts/test.sh passes it.
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"
MODE=ci
CHECK=0
for a in "$@"; do
  case "$a" in
    --ci) MODE=ci ;;
    --full) MODE=full ;;
    --check-committed) CHECK=1 ;;
    *) echo "usage: scripts/validate.sh [--ci] [--check-committed] | --full" >&2; exit 2 ;;
  esac
done
start=$(date +%s)
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

if [ -z "${WETJAM:-}" ]; then
  WETJAM="$ROOT/target/release/wetjam"
  [ -x "$WETJAM" ] || cargo build --release --quiet
fi
export WETJAM
WETLMP=${WETLMP:-"$ROOT/build/lammps/wetlmp"}
if [ ! -x "$WETLMP" ]; then
  sh scripts/setup-lammps.sh
  cmake -S lammps -B build/lammps -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build build/lammps -j "$(nproc 2>/dev/null || echo 2)" >/dev/null
fi
export WETLMP
sh scripts/setup-python.sh

PY="$ROOT/validation/.venv/bin/python"
if [ "$MODE" = full ]; then
  exec "$PY" validation/full_compression.py --jobs "$(nproc 2>/dev/null || echo 2)" \
    --out validation/work-full
fi
rm -rf validation/work
mkdir -p validation/work
if [ -f validation/REPORT.md ]; then cp validation/REPORT.md validation/work/REPORT.before.md; fi
set +e
(cd validation && "$PY" -m pytest -q -p no:cacheprovider)
status=$?
set -e
end=$(date +%s)
"$PY" validation/report.py --seconds "$((end - start))" --pytest-exit "$status" --mode "$MODE"
if [ "$CHECK" = 1 ]; then
  "$PY" validation/check_report.py validation/work/REPORT.before.md validation/REPORT.md
fi
