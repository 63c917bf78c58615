#!/bin/sh
# wetjam — install what the LAMMPS side needs on a Debian machine (run as root).
# Idempotent: packages already present are left alone, the headers are fetched once.
#   scripts/setup-lammps.sh
# Installs Debian's LAMMPS (lammps, liblammps-dev, python3-lammps), the build tools
# (cmake, g++), OpenMPI (mpirun, mpicxx) and puts the LAMMPS headers missing from
# liblammps-dev into build/lammps-headers (from Debian's source package, private apt
# configuration; the machine's apt setup is not changed).
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
PACKAGES="lammps liblammps-dev python3-lammps cmake g++ make openmpi-bin libopenmpi-dev \
python3 dpkg-dev xz-utils ca-certificates"

missing=""
for p in $PACKAGES; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
  echo "setup-lammps: installing$missing"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  # shellcheck disable=SC2086
  apt-get install -y -q $missing
fi

sh "$ROOT/lammps/cmake/fetch-lammps-headers.sh" "$ROOT/build/lammps-headers"
# build/ is a build product: keep it out of git
[ -f "$ROOT/build/.gitignore" ] || echo '*' > "$ROOT/build/.gitignore"
echo "setup-lammps: ready (LAMMPS $(dpkg-query -W -f='${Version}' liblammps-dev))"
