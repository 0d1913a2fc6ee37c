#!/usr/bin/env bash
# Start-up cost of the command line: wall time and peak resident memory (max RSS) of
# `funnelras --help` and of `funnelras synthesize examples/paper-fig.json -o FILE`, medians of
# RUNS runs each (after one warm-up run, so the page cache is warm for both).
#
# usage: bench/cli_startup.sh [RUNS]        (default 10)
#   FUNNELRAS=path/to/funnelras   the binary (default: the newest build*/server/funnelras)
#
# Wall time is taken around the command itself (this shell's fork and exec, well under 1 ms);
# max RSS, in a second round, is /usr/bin/time's %M, or, without it, Python's getrusage of the
# child.
set -euo pipefail

runs="${1:-10}"
if ! [[ "$runs" =~ ^[0-9]+$ ]] || ((runs < 1)); then
  echo "usage: $0 [RUNS]" >&2
  exit 2
fi
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=bench/serve-lib.sh
source "$root/bench/serve-lib.sh"
bin="$(find_funnelras "$root")"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

# max_rss_kib CMD...: runs CMD (its output discarded) and prints its max RSS in KiB.
max_rss_kib() {
  if [[ -x /usr/bin/time ]]; then
    /usr/bin/time -f %M -o "$out/rss" "$@" > /dev/null 2>&1
    cat "$out/rss"
  else
    python3 -c 'import resource, subprocess, sys
subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)' "$@"
  fi
}

median() { sort -n | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

# measure NAME CMD...: prints NAME, the median wall time in ms and the median max RSS in MiB.
# The wall times are of the command alone (started straight from this shell, its output
# discarded), the RSS from a second round of runs under /usr/bin/time.
measure() {
  local name="$1"
  shift
  "$@" > /dev/null 2>&1  # warm-up
  local walls=() rsses=() start end
  for ((i = 0; i < runs; i++)); do
    start="$EPOCHREALTIME"
    "$@" > /dev/null 2>&1
    end="$EPOCHREALTIME"
    walls+=("$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.3f", (b - a) * 1000 }')")
  done
  for ((i = 0; i < runs; i++)); do rsses+=("$(max_rss_kib "$@")"); done
  local wall rss
  wall="$(printf '%s\n' "${walls[@]}" | median)"
  rss="$(printf '%s\n' "${rsses[@]}" | median)"
  printf '%-40s wall %8.1f ms   max RSS %6.1f MiB   (median of %d)\n' "$name" "$wall" \
    "$(awk -v k="$rss" 'BEGIN { print k / 1024 }')" "$runs"
}

echo "$bin"
measure "funnelras --help" "$bin" --help
measure "funnelras synthesize paper-fig -o FILE" \
  "$bin" synthesize "$root/examples/paper-fig.json" -o "$out/result.json"
