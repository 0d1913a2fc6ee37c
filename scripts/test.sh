#!/usr/bin/env bash
# Every test: installs what is missing, then
#   1. the Release build of the programs, the benchmarks and the suites that run in Release
#      only (CMake target release_checks): the oracle over 1000 arenas (label `oracle`), the
#      exporter's loops over every example and 50 arenas (`heavy`), the browser tests
#      (`browser`) and the soak (`soak`);
#   2. the one sanitizer build (the `asan` preset: clang, AddressSanitizer +
#      UndefinedBehaviorSanitizer and libFuzzer coverage on every target; no browser tests or
#      benchmarks) and every other suite on it, any report fatal;
#   3. each libFuzzer target of that build for FUZZ_SECONDS (default 60), side by side, from
#      the checked-in corpus, with the seed FUZZ_SEED (default 1) so every machine explores the
#      same inputs.
# Both builds are unity builds (CMakeLists.txt: each target's files compiled in batches): the
# Release build of these targets took 372 s file by file and 121 s so.
# FUNNELRAS_TEST_STAGES picks stages (default "release asan fuzz").
set -euo pipefail
cd "$(dirname "$0")/.."
stages=${FUNNELRAS_TEST_STAGES:-release asan fuzz}
jobs=$(nproc 2>/dev/null || echo 2)
scripts/install-deps.sh
# Debian 12's Mesa starts both GL backends: a render test that skips for want of one fails here.
export FUNNELRAS_REQUIRE_GL=${FUNNELRAS_REQUIRE_GL:-1}

stage() { [[ " $stages " == *" $1 "* ]]; }

if stage release; then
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
  echo "test.sh: [release] build and test (at ${SECONDS} s)"
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DFUNNELRAS_BUILD_TESTS=ON -DFUNNELRAS_BUILD_BENCH=ON \
    -DCMAKE_UNITY_BUILD=ON
  cmake --build build -j"$jobs" --target release_checks
  ctest --test-dir build --output-on-failure -j"$jobs" -L '^(oracle|heavy|browser|soak)$'

fi

if stage asan; then
  echo "test.sh: [asan] build and test with AddressSanitizer + UndefinedBehaviorSanitizer (clang; at ${SECONDS} s)"
  cmake --preset asan -DCMAKE_UNITY_BUILD=ON
  cmake --build --preset asan -j"$jobs"
  # One slot more than cores: the hostile catalogue mostly waits out its clients' timeouts.
  ctest --preset asan -j"$((jobs + 1))"
fi

if stage fuzz; then
  echo "test.sh: [fuzz] every libFuzzer target for ${FUZZ_SECONDS:-60} s (at ${SECONDS} s)"
  FUZZ_SEED=${FUZZ_SEED:-1} scripts/fuzz.sh "${FUZZ_SECONDS:-60}"
fi
echo "test.sh: every stage passed ($stages) in ${SECONDS} s"
