#!/bin/sh
# wetjam — the Python environment of the validation harness (idempotent).
#   scripts/setup-python.sh            creates validation/.venv from validation/requirements.txt
#   PYTHON=/path/to/python3.11 scripts/setup-python.sh
# Installs python3 and python3-venv with apt when they are missing (needs root then).
# The venv is rebuilt only when requirements.txt changed since it was made.
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
VENV="$ROOT/validation/.venv"
REQ="$ROOT/validation/requirements.txt"

# Debian's interpreter is the default: it is the one apt can repair
PY=${PYTHON:-}
if [ -z "$PY" ]; then
  if [ -x /usr/bin/python3 ]; then PY=/usr/bin/python3; else PY=$(command -v python3 || true); fi
fi
if [ -z "$PY" ] || ! "$PY" -c 'import venv, ensurepip' 2>/dev/null; then
  if command -v apt-get >/dev/null 2>&1; then
    echo "setup-python: installing python3 python3-venv"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q
    apt-get install -y -q python3 python3-venv python3-pip
    PY=/usr/bin/python3
  else
    echo "setup-python: no python3 with venv and no apt-get" >&2
    exit 1
  fi
fi

stamp="$VENV/.requirements.sha256"
want=$(sha256sum "$REQ" | cut -d' ' -f1)
if [ -x "$VENV/bin/python" ] && [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ]; then
  echo "setup-python: ready ($VENV, up to date)"
  exit 0
fi
rm -rf "$VENV"
"$PY" -m venv "$VENV"
"$VENV/bin/python" -m pip install -q --only-binary=:all: -r "$REQ"
echo "$want" > "$stamp"
"$VENV/bin/python" - <<'EOF'
import freud, MDAnalysis, numpy, scipy, matplotlib, pytest, sys
print("setup-python: ready (Python %s, numpy %s, scipy %s, freud %s, MDAnalysis %s, matplotlib %s, pytest %s)"
      % (sys.version.split()[0], numpy.__version__, scipy.__version__, freud.__version__,
         MDAnalysis.__version__, matplotlib.__version__, pytest.__version__))
EOF
