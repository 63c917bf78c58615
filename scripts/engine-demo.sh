#!/usr/bin/env bash
# The LAMMPS engine at scale: scenes/engine-demo.toml (N = 1e5, Gamma_s = 0 and 3e-3,
# phi = 0.66, 0.68, 0.70) on LAMMPS over MPI, and the same scene on the Rust engine at
# N = 1e4 over several seeds for the sample-to-sample spread; then validation/engine_demo.py
# writes validation/engine-demo/ (README.md, comparison.csv).
#
#   scripts/engine-demo.sh                     the two runs, then the report
#   scripts/engine-demo.sh --same-n            also the Rust engine at N = 1e5 (from the same
#                                              prepared states as the LAMMPS run: its overlap
#                                              removal then stays in wetjam, --prepare wetjam;
#                                              without --same-n it runs on LAMMPS)
#   scripts/engine-demo.sh --lammps-shard 2/2  the LAMMPS run of one unit only (2/2: the wet
#                                              one; 1/2: the dry one); the report covers
#                                              what has run
# Options: --np K (LAMMPS ranks, default 2), --out DIR (the run folders; default
# runs/engine-demo), --seeds LIST (seeds at N = 1e4, default [1,...,8]), --report DIR,
# --n N (the scene's N instead of 1e5, the spread at N / 10: e.g. --n 2000 for a trial).
# Every run is resumable: invoked again, each continues where it stopped. Wall time and
# peak memory of each run are recorded by GNU time (/usr/bin/time -v, where installed) in
# DIR/<run>.time.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)

np=2
n=""
out=runs/engine-demo
seeds="[1,2,3,4,5,6,7,8]"
shard=""
same_n=0
report=validation/engine-demo
while [ $# -gt 0 ]; do
  case "$1" in
    --np) np="${2:?--np needs a number}"; shift ;;
    --out) out="${2:?--out needs a folder}"; shift ;;
    --seeds) seeds="${2:?--seeds needs a list}"; shift ;;
    --lammps-shard) shard="${2:?--lammps-shard needs I/K}"; shift ;;
    --report) report="${2:?--report needs a folder}"; shift ;;
    --same-n) same_n=1 ;;
    --n) n="${2:?--n needs a number}"; shift ;;
    -h|--help) sed -n '2,20p' "$0" | grep '^#'; exit 0 ;;
    *) echo "engine-demo: unknown option $1 (see --help)" >&2; exit 64 ;;
  esac
  shift
done

cargo build --release --quiet
[ -x build/lammps/wetlmp ] || sh scripts/test-lammps.sh
mkdir -p "$out"
bin="$out/wetjam"
cp target/release/wetjam "$bin.tmp" && mv "$bin.tmp" "$bin"
scene=scenes/engine-demo.toml
if [ -n "$n" ]; then
  case "$n" in *[!0-9]*|[0-9]|[0-9][0-9]) echo "engine-demo: --n must be an integer >= 100, not '$n'" >&2; exit 64 ;; esac
  "$bin" scene "$scene" --set "system.n=$n" > "$out/scene.toml"
  scene="$out/scene.toml"
fi
n_spread=$(( ${n:-100000} / 10 ))
timed() { # name, then the command
  local name=$1; shift
  local resume=()
  [ -f "$out/$name/scene.toml" ] && resume=(--resume)
  echo "engine-demo: $name: $* ${resume[*]}"
  local timer=()  # GNU time, where installed, records the wall time and peak memory
  [ -x /usr/bin/time ] && timer=(/usr/bin/time -v -o "$out/$name.time")
  "${timer[@]}" "$@" "${resume[@]}" --out "$out/$name" --quiet || {
    echo "engine-demo: $name stopped (status $?); see $out/$name/units.csv" >&2; }
}

prepare=lammps
[ "$same_n" = 1 ] && prepare=wetjam
timed lammps "$bin" run "$scene" --engine lammps --np "$np" --prepare "$prepare" ${shard:+--shard "$shard"}
lammps_run="$out/lammps"
if [ -n "$shard" ]; then
  # a shard writes no tables, and its folder cannot be merged while the other shard's unit
  # is missing: join the finished units in a view of the scene with their Gamma_s only
  done_gs=$(for d in "$out"/lammps/units/*/done; do
              [ -f "$d" ] && basename "$(dirname "$d")" | sed 's/^gs\(.*\)_seed.*/\1/'
            done | sort -u | paste -sd, -)
  if [ -n "$done_gs" ]; then
    lammps_run="$out/lammps-finished"
    mkdir -p "$lammps_run"
    "$bin" scene "$out/lammps/scene.toml" --set "contact.gamma_s=[$done_gs]" \
      > "$lammps_run/scene.toml.tmp"
    mv "$lammps_run/scene.toml.tmp" "$lammps_run/scene.toml"
    for d in units states gr voronoi; do
      [ -e "$out/lammps/$d" ] && ln -sfn "../lammps/$d" "$lammps_run/$d"
    done
    "$bin" merge "$lammps_run" --quiet
  else
    echo "engine-demo: no LAMMPS unit finished yet; the report covers the spread only" >&2
  fi
fi
timed spread "$bin" run "$scene" --set "system.n=$n_spread" --set "system.seeds=$seeds"
rust=()
if [ "$same_n" = 1 ]; then
  timed rust "$bin" run "$scene"
  rust=(--rust "$out/rust")
fi

py=python3
[ -x validation/.venv/bin/python ] && py=validation/.venv/bin/python
"$py" validation/engine_demo.py --lammps "$lammps_run" "${rust[@]}" \
  --spread "$out/spread" --time-dir "$out" --out "$report"
