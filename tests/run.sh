#!/usr/bin/env bash
# The whole test suite on a fresh machine (Python 3.11 + root): installs the project with its test
# extras, the third-party MAVLink clients and Debian's Chromium, then runs pytest.
# Usage: bash tests/run.sh [pytest args...]
set -euo pipefail
cd "$(dirname "$0")/.."

PY=${PYTHON:-python3}
export PIP_DISABLE_PIP_VERSION_CHECK=1 PIP_ROOT_USER_ACTION=ignore

echo "== installing swarmgcs and test dependencies"
"$PY" -m pip install -q -e '.[test]'
# MAVProxy's full dependency set pulls ~1 GB of GUI libraries; the console needs only these.
"$PY" -m pip install -q --no-deps mavproxy
"$PY" -m pip install -q pyserial

if ! command -v chromium >/dev/null 2>&1; then
  echo "== installing Debian chromium (browser tests)"
  if [ "$(id -u)" = 0 ]; then SUDO=""; else SUDO="sudo"; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends chromium >/dev/null
fi

echo "== ruff"
"$PY" -m ruff check .

echo "== pytest"
exec "$PY" -m pytest "$@"
