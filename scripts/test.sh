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
# the LAMMPS engine's demonstration end to end at N = 2000 on 2 ranks (both engines, the
# spread at N / 10, the report); at this N its verdicts are not the point (status 1 when a
# row differs), the report and every row of its table are
demo=$(mktemp -d)
bash scripts/engine-demo.sh --n 2000 --np 2 --same-n --out "$demo" --report "$demo/report" || [ $? = 1 ]
validation/.venv/bin/python - "$demo/report" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1] + "/comparison.csv")))
assert "## Observables" in open(sys.argv[1] + "/README.md").read()
# 2 Gamma_s x 3 phi x 8 observables, each compared (both units ran, so B_branch too; the
# scene's b_method is "linear", so B by linear response too)
assert len(rows) == 48 and all(r["verdict"] in ("agree", "differ") for r in rows), rows
print(f"engine-demo smoke: {len(rows)} rows, {sum(r['verdict'] == 'agree' for r in rows)} agree")
PY
# one LAMMPS shard only (the dry unit): its report covers that unit against the spread
bash scripts/engine-demo.sh --n 2000 --np 2 --lammps-shard 1/2 --out "$demo/shard" \
  --report "$demo/shard/report" || [ $? = 1 ]
validation/.venv/bin/python - "$demo/shard/report" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1] + "/comparison.csv")))
# the dry unit's 3 phi x 8 observables; B_branch is compared too (its unit ran)
assert len(rows) == 24 and {r["gamma_s"] for r in rows} == {"0.0"}, rows
assert "Not run on the LAMMPS engine at this N: Γs = 0.003" in open(sys.argv[1] + "/README.md").read()
print(f"engine-demo shard smoke: {len(rows)} rows of the dry unit")
PY
rm -rf "$demo"
