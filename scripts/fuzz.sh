#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ in the `asan` preset's build (clang, ASan + UBSan,
# every target instrumented; build-asan/) and runs each for SECONDS (default 60), one process
# each and side by side, on a scratch corpus (build-fuzz/corpus/<target>/, kept between runs)
# merged with fuzz/corpus/<target>/.
#
#   scripts/fuzz.sh [SECONDS] [TARGET...]     targets: fuzz_scenario fuzz_result (default both)
#
# Exits non-zero when a target finds anything (crash, sanitizer report, leak, timeout, out of
# memory); the input is written to build-fuzz/findings/<target>/. Replay one with
#   build-asan/fuzz/<target> build-fuzz/findings/<target>/crash-…
# and add it as fuzz/corpus/<target>/regress-<what>.json so the test build replays it.
# FUZZ_MERGE=1 merges the inputs that add coverage into fuzz/corpus/ (this changes the repo).
# FUZZ_MAX_LEN overrides the longest input (default 8192 bytes, 16384 for fuzz_result).
# FUZZ_SEED fixes libFuzzer's random seed (default 0: a fresh one each run). scripts/test.sh
# fixes it, so the test command explores the same inputs on every machine and a finding there
# replays here; exploring further is a longer run with another seed.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=${1:-60}
if ! [[ $seconds =~ ^[0-9]+$ ]] || ((seconds < 1)); then
  echo "fuzz.sh: SECONDS must be a whole number of at least 1, got \"$seconds\"" >&2
  exit 2
fi
shift || true
targets=("$@")
if ((${#targets[@]} == 0)); then targets=(fuzz_scenario fuzz_result); fi
for target in "${targets[@]}"; do
  if [[ ! -f fuzz/$target.cpp ]]; then
    echo "fuzz.sh: no fuzz target \"$target\" (expected fuzz/$target.cpp)" >&2
    exit 2
  fi
done

if ! command -v clang++ >/dev/null 2>&1; then
  echo "fuzz.sh: clang++ not found; libFuzzer needs clang (Debian: clang, libclang-rt-14-dev)" >&2
  exit 2
fi
jobs=$(nproc 2>/dev/null || echo 2)
# The one sanitizer build (the `asan` preset: clang, ASan + UBSan and libFuzzer coverage on
# every target, assertions on so Eigen's bounds checks stay) serves the test suite and the
# fuzz targets alike; scripts/test.sh has built it by the time it calls this.
cmake --preset asan >/dev/null
cmake --build --preset asan -j"$jobs" --target "${targets[@]}"
bin=build-asan/fuzz
work=build-fuzz  # corpora, findings and logs, kept between runs
status=0
summary=()
run_target() {
  local target=$1
  local corpus=$work/corpus/$target findings=$work/findings/$target log=$work/$target.log
  mkdir -p "$corpus" "$findings"
  cp -n fuzz/corpus/"$target"/* "$corpus"/ 2>/dev/null || true
  local max_len=${FUZZ_MAX_LEN:-$([[ $target == fuzz_result ]] && echo 16384 || echo 8192)}
  local started rc=0
  started=$(date +%s)
  "$bin/$target" -seed="${FUZZ_SEED:-0}" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -max_len="$max_len" -dict=fuzz/funnelras.dict -print_final_stats=1 \
    -artifact_prefix="$findings"/ "$corpus" >"$log" 2>&1 || rc=$?
  echo "$rc $(($(date +%s) - started))" >"$log.status"
}
# One process per target, side by side (one core each).
pids=()
for target in "${targets[@]}"; do
  echo "fuzz.sh: $target for ${seconds} s (log: $work/$target.log)"
  run_target "$target" &
  pids+=($!)
done
wait "${pids[@]}"
for target in "${targets[@]}"; do
  corpus=$work/corpus/$target
  findings=$work/findings/$target
  log=$work/$target.log
  read -r rc wall <"$log.status"
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n1)
  rss=$(sed -n 's/^stat::peak_rss_mb: *//p' "$log" | tail -n1)
  line="$target: ${execs:-?} executions in ${wall} s, peak RSS ${rss:-?} MB, corpus $(ls "$corpus" | wc -l) inputs"
  if ((rc != 0)); then
    status=1
    line+=", FINDING (exit $rc; see $findings/)"
    tail -n 60 "$log" >&2
  elif [[ ${FUZZ_MERGE:-0} == 1 ]]; then
    max_len=${FUZZ_MAX_LEN:-$([[ $target == fuzz_result ]] && echo 16384 || echo 8192)}
    "$bin/$target" -merge=1 -max_len="$max_len" fuzz/corpus/"$target" "$corpus" >>"$log" 2>&1
  fi
  grep '^stat::' "$log" || true
  summary+=("$line")
done
printf '%s\n' "${summary[@]}"
exit "$status"
