#!/bin/sh
# Put the LAMMPS headers that liblammps-dev lacks (fmt/*, neigh_request.h, ...) into DEST,
# taken from Debian's source package of the installed LAMMPS version. Uses a private apt
# configuration (own sources list, lists and cache folders under DEST/.apt), so the
# machine's apt setup is left as it is. Idempotent: does nothing when DEST is complete.
#
#   fetch-lammps-headers.sh DEST
set -eu
DEST=${1:?usage: fetch-lammps-headers.sh DEST}
mkdir -p "$DEST"
DEST=$(cd "$DEST" && pwd)
# headers needed by the installed ones (utils.h -> fmt, neighbor users -> neigh_request.h),
# and atom_vec.h (fix wet/shear re-reads the box rate into the atom style)
WANTED="neigh_request.h atom_vec.h fmt/core.h fmt/format.h fmt/format-inl.h fmt/ostream.h fmt/printf.h \
fmt/chrono.h fmt/color.h fmt/compile.h fmt/locale.h fmt/os.h fmt/ranges.h"

complete=1
for h in $WANTED; do [ -f "$DEST/$h" ] || complete=0; done
if [ "$complete" = 1 ]; then exit 0; fi

VERSION=$(dpkg-query -W -f='${source:Version}' liblammps-dev 2>/dev/null || true)
[ -n "$VERSION" ] || { echo "fetch-lammps-headers: liblammps-dev is not installed" >&2; exit 1; }
SUITE=$(. /etc/os-release && echo "${VERSION_CODENAME:-bookworm}")
# the mirror the machine already uses for its main suite, else Debian's own
machine_mirror() {
  if [ -f /etc/apt/sources.list.d/debian.sources ]; then
    awk -v suite="$SUITE" '
      /^URIs:/ { uri = $2 }
      /^Suites:/ { for (i = 2; i <= NF; i++) if ($i == suite) found = uri }
      /^$/ { if (found != "") { print found; exit } }
      END { if (found != "") print found }' /etc/apt/sources.list.d/debian.sources | head -n 1
  elif [ -f /etc/apt/sources.list ]; then
    awk -v suite="$SUITE" '$1 == "deb" && $3 == suite { print $2; exit }' /etc/apt/sources.list
  fi
}
MIRROR=${WETJAM_DEBIAN_MIRROR:-$(machine_mirror)}
MIRROR=${MIRROR:-http://deb.debian.org/debian}

APT="$DEST/.apt"
mkdir -p "$APT/lists/partial" "$APT/cache/archives/partial" "$APT/src" "$APT/sources.list.d"
echo "deb-src [signed-by=/usr/share/keyrings/debian-archive-keyring.gpg] $MIRROR $SUITE main" \
  > "$APT/sources.list"
set -- -o Dir::Etc::SourceList="$APT/sources.list" -o Dir::Etc::SourceParts="$APT/sources.list.d" \
  -o Dir::State::Lists="$APT/lists" -o Dir::Cache="$APT/cache" -o APT::Sandbox::User=root
apt-get "$@" -q update >/dev/null
( cd "$APT/src" && apt-get "$@" -q source --download-only "lammps=$VERSION" >/dev/null )

TARBALL=$(ls "$APT"/src/lammps_*.orig.tar.* | head -n 1)
TOP=$(tar -tf "$TARBALL" | head -n 1 | cut -d/ -f1)
MEMBERS=""
for h in $WANTED; do MEMBERS="$MEMBERS $TOP/src/$h"; done
mkdir -p "$DEST/extract"
# shellcheck disable=SC2086
tar -xf "$TARBALL" -C "$DEST/extract" $MEMBERS "$TOP/src/fmt/LICENSE"
mkdir -p "$DEST/fmt"
for h in $WANTED; do cp "$DEST/extract/$TOP/src/$h" "$DEST/$h"; done
cp "$DEST/extract/$TOP/src/fmt/LICENSE" "$DEST/fmt/LICENSE"
rm -rf "$DEST/extract" "$APT"
# the folder is a build product: keep it out of git
echo '*' > "$DEST/.gitignore"
echo "fetch-lammps-headers: headers of LAMMPS $VERSION in $DEST"
