#!/usr/bin/env bash
# Every test: installs what is missing, builds with tests, runs the whole CTest suite.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
# The browser tests: Debian's chromium (never a downloaded browser) and the npm packages of
# web/ (three, uplot; playwright-core as a devDependency), from the lock file.
web_missing=()
command -v chromium >/dev/null 2>&1 || web_missing+=(chromium)
command -v npm >/dev/null 2>&1 || web_missing+=(npm)
if ((${#web_missing[@]} > 0)); then
  echo "test.sh: installing ${web_missing[*]}"
  sudo=""
  if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${web_missing[@]}"
fi
(cd web && npm ci --no-audit --no-fund)
scripts/build.sh -DFUNNELRAS_BUILD_TESTS=ON -DFUNNELRAS_BUILD_BENCH=ON
jobs=$(nproc 2>/dev/null || echo 2)
ctest --test-dir build --output-on-failure -j"$jobs"
