#!/usr/bin/env bash
# Lint the dashboard's ES modules (web/) and their in-browser unit tests (tests/browser/js/)
# with ESLint at the version pinned by tools/js/package-lock.json. `npm ci` installs exactly
# the lock into tools/js/node_modules (git-ignored), taking downloads from npm's own cache when
# it has them. Without Node.js, Debian's nodejs and npm are installed first (root or sudo).
#   bash tests/lint_js.sh
set -euo pipefail
cd "$(dirname "$0")/.."

if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  echo "== installing Debian nodejs npm (JS lint)"
  if [ "$(id -u)" = 0 ]; then SUDO=""; else SUDO="sudo"; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends nodejs npm >/dev/null
fi

echo "== eslint (node $(node --version), tools/js/package-lock.json)"
(cd tools/js && npm ci --prefer-offline --no-audit --no-fund --loglevel=error)
tools/js/node_modules/.bin/eslint -c tools/js/eslint.config.js --max-warnings 0 web tests/browser/js
echo "   eslint: no problems"
