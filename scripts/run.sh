#!/usr/bin/env bash
# The main job: installs what is missing, builds, synthesizes the paper's arena once on the
# command line, then serves the tool on http://127.0.0.1:${PORT:-8080} with the examples loaded.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
# The page's libraries (three, uplot) from web/package-lock.json, when not installed yet.
if [[ ! -d web/node_modules ]]; then
  if ! command -v npm >/dev/null 2>&1; then
    sudo=""
    if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
    $sudo apt-get update -qq && $sudo apt-get install -y -qq --no-install-recommends npm
  fi
  (cd web && npm ci --omit=dev --no-audit --no-fund)
fi
scripts/build.sh -DFUNNELRAS_BUILD_TESTS=OFF -DFUNNELRAS_BUILD_BENCH=OFF
build/server/funnelras synthesize examples/paper-fig.json -o build/paper-fig.result.json
echo "result written to build/paper-fig.result.json"
exec build/server/funnelras serve --host 127.0.0.1 --port "${PORT:-8080}" \
  --examples examples --web web "$@"
