#!/bin/sh
# wetjam — build the LAMMPS side and run its tests; exits non-zero on any failure.
#   scripts/test-lammps.sh            (runs scripts/setup-lammps.sh first)
#   WETJAM_SKIP_SETUP=1 scripts/test-lammps.sh
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"
if [ "${WETJAM_SKIP_SETUP:-0}" != 1 ]; then
  sh scripts/setup-lammps.sh
fi
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
JOBS=$(nproc 2>/dev/null || echo 2)
cmake -S lammps -B build/lammps -DCMAKE_BUILD_TYPE=Release
cmake --build build/lammps -j "$JOBS"
ctest --test-dir build/lammps --output-on-failure
