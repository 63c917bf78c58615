#!/usr/bin/env bash
# The paper's study, end to end: every (Gamma_s, seed) unit of scenes/paper-reproduction.toml
# spread over the cores (one single-threaded wetjam process per unit, as many at once as
# --jobs), progress with an ETA, then the joined tables and figures (`wetjam merge`) and the
# claim-by-claim report (`wetjam paper-report`).
#
#   scripts/reproduce-paper.sh                 N = 3000, 6 Gamma_s x 5 seeds -> validation/paper/
#   scripts/reproduce-paper.sh --quick         N = 1000, 3 seeds (~10 min)   -> validation/paper-quick/
#   scripts/reproduce-paper.sh --smoke DIR     N = 128, 2 Gamma_s, 2 seeds, 6 phi -> DIR (for CI)
#   scripts/reproduce-paper.sh --resume        continue an interrupted run (finished states are kept,
#                                              an interrupted compression continues from its last state;
#                                              phi points added to the scene are computed from the
#                                              saved state below each)
# Options: --jobs K (default: the number of cores), --out RUN_DIR (the simulation folder;
# default runs/<mode>), --report DIR, --set KEY=VALUE (scene overrides, repeatable).
# A unit that fails (a relaxation that does not converge, a guard) is reported, marked in
# units.csv and phi_c.csv, and the others go on; the script then exits with status 2.
# The units of one invocation all run one copy of the binary, RUN_DIR.wetjam (a rebuild of
# target/release meanwhile does not reach them); its version and commit are printed.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)

mode=full
resume=0
jobs=$(nproc 2>/dev/null || echo 2)
out=""
report=""
sets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) mode=quick ;;
    --smoke) mode=smoke; report="${2:?--smoke needs a folder}"; shift ;;
    --resume) resume=1 ;;
    --jobs) jobs="${2:?--jobs needs a number}"; shift ;;
    --out) out="${2:?--out needs a folder}"; shift ;;
    --report) report="${2:?--report needs a folder}"; shift ;;
    --set) sets+=(--set "${2:?--set needs KEY=VALUE}"); shift ;;
    -h|--help) sed -n '2,19p' "$0"; exit 0 ;;
    *) echo "reproduce-paper: unknown option $1 (see --help)" >&2; exit 64 ;;
  esac
  shift
done
case "$jobs" in ''|*[!0-9]*|0) echo "reproduce-paper: --jobs must be a positive integer, not '$jobs'" >&2; exit 64 ;; esac

case "$mode" in
  full)  over=() ; : "${report:=validation/paper}" ;;
  quick) over=(--set system.n=1000 --set 'system.seeds=[1, 2, 3]') ; : "${report:=validation/paper-quick}" ;;
  smoke) over=(--set system.n=128 --set 'system.seeds=[1, 2]' --set 'contact.gamma_s=[0.0, 3e-3]'
               --set 'protocol.dt=0.005' --set 'shear.qs_fire_dt=0.05'
               --set 'protocol.phi=[0.50, 0.56, 0.60, 0.64, 0.67, 0.70]'
               --set protocol.dphi=5e-3 --set observe.gr_bins=250) ;;
esac
: "${out:=runs/paper-$mode}"
if [ "$mode" = smoke ]; then out="$report/run"; fi

echo "reproduce-paper: building wetjam (release)"
cargo build --release --quiet
mkdir -p "$(dirname "$out")"
# every unit this invocation starts runs this copy of the binary, so that rebuilding
# target/release meanwhile (for other work in the same checkout) cannot mix two codes
case "$out" in /*) W="$out.wetjam" ;; *) W="$ROOT/$out.wetjam" ;; esac
cp "$ROOT/target/release/wetjam" "$W.tmp" && mv "$W.tmp" "$W"
echo "reproduce-paper: binary $("$W" --version) from commit $(git rev-parse --short HEAD 2>/dev/null || echo '?'), copied to $W"

if [ -e "$out/scene.toml" ] && [ "$resume" = 0 ]; then
  echo "reproduce-paper: $out holds a run; pass --resume to continue it, or remove it" >&2
  exit 1
fi
scene="$out.scene.toml"
"$W" scene scenes/paper-reproduction.toml ${over[@]+"${over[@]}"} ${sets[@]+"${sets[@]}"} > "$scene.tmp"
mv "$scene.tmp" "$scene"
n_units=$("$W" scene "$scene" --set output.dir=x | awk -F'[][]' '
  /^seeds = /{ns=split($2,a,",")} /^gamma_s = /{ng=split($2,b,",")} END{print ns*ng}')
echo "reproduce-paper: $mode: $n_units units on $jobs cores into $out (scene $scene)"

start=$(date +%s)
finished() {
  echo $(( $(find "$out/units" -maxdepth 2 \( -name done -o -name failed \) 2>/dev/null | wc -l) ))
}
fin0=$(finished)   # units an earlier run finished (--resume): the ETA counts this run's only
progress() {
  while sleep 30; do
    done_n=$(find "$out/units" -maxdepth 2 -name done 2>/dev/null | wc -l)
    fail_n=$(find "$out/units" -maxdepth 2 -name failed 2>/dev/null | wc -l)
    el=$(( $(date +%s) - start ))
    fin=$((done_n + fail_n))
    if [ "$fin" -gt "$fin0" ] && [ "$fin" -lt "$n_units" ]; then
      eta="$(( el * (n_units - fin) / (fin - fin0) / 60 )) min"
    else
      eta="-"
    fi
    echo "reproduce-paper: $done_n done, $fail_n failed of $n_units units; $((el / 60)) min elapsed; eta $eta"
  done
}
progress &
prog=$!
trap 'kill $prog 2>/dev/null || true' EXIT

# one process per unit (shard k of n_units is unit k), at most $jobs at once; each resumes
# whatever an earlier run of it left
status=0
# seed by seed (every Gamma_s of the first seed, then of the next): an interrupted run has
# all Gamma_s with its first seeds. Unit k of the scene is (Gamma_s k / n_seeds, seed k % n_seeds).
n_seeds=$("$W" scene "$scene" --set output.dir=x | awk -F'[][]' '/^seeds = /{print split($2,a,",")}')
awk -v n="$n_units" -v s="$n_seeds" 'BEGIN { for (j = 0; j < s; j++) for (g = 0; g < n / s; g++) print g * s + j + 1 }' |
  xargs -P "$jobs" -I{} sh -c '
  "$1" --threads 1 run "$2" --out "$3" --shard {}/"$4" --resume --quiet 2>>"$3.log" ||
    echo "reproduce-paper: unit {} of $4 did not finish (see $3.log)" >&2' _ "$W" "$scene" "$out" "$n_units" || status=$?
kill $prog 2>/dev/null || true
el=$(( $(date +%s) - start ))
echo "reproduce-paper: units finished in $((el / 60)) min $((el % 60)) s"

"$W" merge "$out" --quiet
"$W" paper-report "$out" --out "$report"
failed=$(awk -F, 'NR > 1 && $3 == "failed"' "$out/units.csv" | wc -l)
cpu=$(awk -F, 'NR > 1 && $4 != "" {s += $4} END {printf "%.0f", s}' "$out/units.csv")
{
  echo "mode,n_units,jobs,wall_seconds,unit_seconds_sum,failed_units,host_cores"
  echo "$mode,$n_units,$jobs,$el,$cpu,$failed,$(nproc 2>/dev/null || echo '')"
} > "$report/wall_time.csv.tmp" && mv "$report/wall_time.csv.tmp" "$report/wall_time.csv"
echo "reproduce-paper: report in $report/README.md (wall time $((el / 60)) min $((el % 60)) s, $failed failed units)"
if [ "$failed" -gt 0 ] || [ "$status" -ne 0 ]; then
  exit 2
fi
