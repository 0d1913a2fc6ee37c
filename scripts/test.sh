#!/usr/bin/env bash
# Every test: installs what is missing, builds with tests, runs the whole CTest suite.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh -DFUNNELRAS_BUILD_TESTS=ON -DFUNNELRAS_BUILD_BENCH=ON
jobs=$(nproc 2>/dev/null || echo 2)
ctest --test-dir build --output-on-failure -j"$jobs"
