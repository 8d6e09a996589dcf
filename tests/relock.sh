#!/usr/bin/env bash
# Refreshes requirements/lock.txt to the newest releases that satisfy pyproject.toml's bounds,
# then runs the whole suite on the new lock. Commit the lock only if the suite passes.
#   bash tests/relock.sh [uv pip compile args...]   e.g. --upgrade-package fastapi
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
TOOLS=$(mktemp -d "${TMPDIR:-/tmp}/swarmgcs-relock.XXXXXX")
trap 'rm -rf "$TOOLS"' EXIT
"$PY" -m venv "$TOOLS/venv"
"$TOOLS/venv/bin/python" -m pip install -q -r requirements/uv.txt
ARGS=("$@")
[ ${#ARGS[@]} -eq 0 ] && ARGS=(--upgrade)
"$TOOLS/venv/bin/uv" pip compile pyproject.toml --extra test --universal --python-version 3.11 \
  --no-emit-package setuptools --custom-compile-command "bash tests/relock.sh" \
  "${ARGS[@]}" -o requirements/lock.txt
git --no-pager diff --stat -- requirements/lock.txt || true
bash tests/run.sh
