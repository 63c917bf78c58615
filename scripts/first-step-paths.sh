#!/usr/bin/env bash
# The dry unit's first compression step of scenes/engine-demo.toml (0.59 -> 0.66, one FIRE
# minimisation over the dry phi_c) along the four paths the two engines offer from one
# random placement per seed: the overlap removal at phi_ini by wetjam or by LAMMPS, then
# the FIRE step by wetjam or by LAMMPS. Each path's P and Z at 0.66 per seed, then the mean
# and standard error per path (validation/engine-demo/NOTES.md, "the dry unit at N = 1e5").
#
#   scripts/first-step-paths.sh                       N = 1e4, seeds 1-4, into runs/first-step
#   scripts/first-step-paths.sh --seeds "5 6 7 8"     more seeds (added to the same table)
#   scripts/first-step-paths.sh --table               the table of what has run, only
# Options: --n N (default 10000), --out DIR (default runs/first-step). Paths (folders of DIR):
#   wetjam            prepared and compressed by wetjam      (wetjam run)
#   lammps            prepared and compressed by LAMMPS      (wetjam run --engine lammps)
#   wetjam-lammps     prepared by wetjam, compressed by LAMMPS (--engine lammps --prepare wetjam)
#   lammps-wetjam     prepared by LAMMPS, compressed by wetjam (the `lammps` path's exported
#                     prepared state, `wetjam import-lammps`, `wetjam compress`)
# One thread and one rank per run. Reduced units d = m = k_n = 1.
set -euo pipefail
cd "$(dirname "$0")/.."

n=10000
seeds="1 2 3 4"
out=runs/first-step
table_only=0
while [ $# -gt 0 ]; do
  case "$1" in
    --n) n="${2:?--n needs a number}"; shift ;;
    --seeds) seeds="${2:?--seeds needs a list}"; shift ;;
    --out) out="${2:?--out needs a folder}"; shift ;;
    --table) table_only=1 ;;
    -h|--help) sed -n '2,18p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "first-step-paths: unknown option $1 (see --help)" >&2; exit 64 ;;
  esac
  shift
done
case "$n" in *[!0-9]*|"") echo "first-step-paths: --n must be an integer, not '$n'" >&2; exit 64 ;; esac
for s in $seeds; do
  case "$s" in *[!0-9]*) echo "first-step-paths: a seed must be an integer, not '$s'" >&2; exit 64 ;; esac
done

if [ "$table_only" = 0 ]; then
  cargo build --release --quiet
  [ -x build/lammps/wetlmp ] || sh scripts/test-lammps.sh
  bin=target/release/wetjam
  list="[$(echo $seeds | tr ' ' ',')]"
  tag="n${n}_s$(echo $seeds | tr ' ' '-')"
  common=(scenes/engine-demo.toml --set "system.n=$n" --set "system.seeds=$list"
          --set 'contact.gamma_s=[0.0]' --set 'protocol.phi=[0.66]'
          --set observe.gr=false --set observe.voronoi=false --threads 1 --quiet)
  run() { # path folder, then the engine options
    local dir="$out/$1/$tag"; shift
    local resume=()
    [ -f "$dir/scene.toml" ] && resume=(--resume)
    echo "first-step-paths: $dir"
    "$bin" run "${common[@]}" "$@" --out "$dir" "${resume[@]}"
  }
  run wetjam
  run lammps --engine lammps --np 1
  run wetjam-lammps --engine lammps --np 1 --prepare wetjam
  for s in $seeds; do
    w="$out/lammps/$tag/units/gs0e0_seed$s/lammps/from_preparation"
    d="$out/lammps-wetjam/$tag/units/gs0e0_seed$s"
    [ -f "$d/compression.csv" ] && continue
    mkdir -p "$d"
    "$bin" import-lammps "$w/start.data" --bridges "$w/start.bridges" --out "$d/start.state" \
      --threads 1 > /dev/null
    "$bin" compress "$d/start.state" --steps 1 --dphi 0.07 --relaxation fire --fire-dt 0.02 \
      --out-prefix "$d/c" --threads 1 > "$d/rows.tmp"
    # as a run's branch table: phi P Z n_con bridges relaxation relax_steps
    awk -F, 'NR == 1 { print "phi,P,Z,n_con,bridges,relaxation,relax_steps"; next }
             { print $2 "," $3 "," $4 "," $5 "," $6 ",fire," $7 }' "$d/rows.tmp" \
      > "$d/compression.csv.tmp"
    mv "$d/compression.csv.tmp" "$d/compression.csv" && rm "$d/rows.tmp"
  done
fi

# the table: per path and seed, the branch row at 0.66 (the first step)
echo "path,n,seed,P,Z,iterations"
for p in wetjam lammps wetjam-lammps lammps-wetjam; do
  for f in "$out/$p"/n*/units/gs0e0_seed*/compression.csv; do
    [ -f "$f" ] || continue
    nn=$(echo "$f" | sed 's|.*/n\([0-9]*\)_s[^/]*/units/.*|\1|')
    s=$(echo "$f" | sed 's|.*gs0e0_seed\([0-9]*\)/compression.csv|\1|')
    awk -F, -v p="$p" -v nn="$nn" -v s="$s" \
      'NR > 1 && $1 + 0 > 0.659999 && $1 + 0 < 0.660001 { print p "," nn "," s "," $2 + 0 "," $3 + 0 "," $7; exit }' "$f"
  done
done | sort -t, -k1,1 -k2,2n -k3,3n | tee "$out/first-step.csv.tmp"
mv "$out/first-step.csv.tmp" "$out/first-step.csv"
echo
echo "path,n,seeds,P mean,P se,Z mean,Z se"
awk -F, '{ k = $1 "," $2; c[k]++; p[k] += $4; pp[k] += $4 * $4; z[k] += $5; zz[k] += $5 * $5 }
  END { for (k in c) { m = p[k] / c[k]; mz = z[k] / c[k]
          vp = c[k] > 1 ? (pp[k] - c[k] * m * m) / (c[k] - 1) : 0
          vz = c[k] > 1 ? (zz[k] - c[k] * mz * mz) / (c[k] - 1) : 0
          vp = vp < 0 ? 0 : vp; vz = vz < 0 ? 0 : vz
          printf "%s,%d,%.5g,%.2g,%.5g,%.2g\n", k, c[k], m, sqrt(vp / c[k]), mz, sqrt(vz / c[k]) } }' \
  "$out/first-step.csv" | sort
