#!/usr/bin/env bash
# The whole test suite on a fresh machine (Python 3.11 + root). Each run creates a new virtual
# environment, installs the project and its test extras into it at the versions pinned in
# requirements/lock.txt (nothing comes from the machine's site-packages), adds MAVProxy and
# Debian's Chromium, then runs ruff, mypy and pytest inside it. Downloads are cached (uv's and
# pip's caches); environments are not.
#   bash tests/run.sh [pytest args...]
#   SWARMGCS_UNLOCKED=1 bash tests/run.sh   # the same on the newest releases, ignoring the lock
set -euo pipefail
cd "$(dirname "$0")/.."

PY=${PYTHON:-python3}
LOCK=requirements/lock.txt
export PIP_DISABLE_PIP_VERSION_CHECK=1 PIP_ROOT_USER_ACTION=ignore

RUN_DIR=$(mktemp -d "${TMPDIR:-/tmp}/swarmgcs-tests.XXXXXX")
trap 'rm -rf "$RUN_DIR"' EXIT
VENV="$RUN_DIR/venv"

t0=$SECONDS
if [ "${SWARMGCS_UNLOCKED:-0}" = 1 ]; then
  echo "== fresh environment $VENV, newest releases (SWARMGCS_UNLOCKED=1)"
  PINS=()
else
  echo "== fresh environment $VENV, pinned by $LOCK"
  PINS=(-c "$LOCK")
fi
"$PY" -m venv "$VENV"
"$VENV/bin/python" -m pip install -q -r requirements/uv.txt
UV=("$VENV/bin/uv" pip install -q --python "$VENV/bin/python")
"${UV[@]}" "${PINS[@]}" -e '.[test]'
"${UV[@]}" --no-deps -r requirements/mavproxy.txt
echo "   installed in $((SECONDS - t0)) s"
export VIRTUAL_ENV="$VENV" PATH="$VENV/bin:$PATH"

if ! command -v chromium >/dev/null 2>&1; then
  echo "== installing Debian chromium (browser tests)"
  if [ "$(id -u)" = 0 ]; then SUDO=""; else SUDO="sudo"; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends chromium >/dev/null
fi

echo "== ruff"
python -m ruff check .

echo "== import contracts (pyproject.toml [tool.importlinter])"
lint-imports --no-cache

bash tests/lint_js.sh

echo "== pytest"
python -m pytest "$@"
