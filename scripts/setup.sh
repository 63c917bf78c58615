#!/usr/bin/env bash
# Install what the project needs on a fresh Debian machine (as root); idempotent.
#   Rust toolchain components (rustfmt, clippy), a TTF font for the figures' text,
#   Debian's LAMMPS with its build tools and headers (scripts/setup-lammps.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
rustup component add rustfmt clippy >/dev/null 2>&1 || true
missing=""
for p in fonts-dejavu-core; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  # shellcheck disable=SC2086
  apt-get install -y -q $missing
fi
sh scripts/setup-lammps.sh
