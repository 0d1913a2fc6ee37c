#!/usr/bin/env bash
# Load test of `funnelras serve`: POST /api/v1/synthesize of examples/paper-fig.json with 1 and
# then 8 concurrent connections (wrk, --latency), reporting requests/s, p50, p99, non-2xx
# answers and the server's resident memory (VmRSS) before and after each run.
#
# usage: bench/load.sh [DURATION_SECONDS]        (default 30 s per run)
#   FUNNELRAS=path/to/funnelras   the binary (default: the newest build/*/server/funnelras)
#   SERVER_FLAGS="--threads 4"    extra flags for funnelras serve
#
# Loopback only: the script starts its own server on 127.0.0.1 on a free port and stops it
# at the end; every run is bounded by its duration (plus a hard timeout).
set -euo pipefail

duration="${1:-30}"
if ! [[ "$duration" =~ ^[0-9]+$ ]] || ((duration < 1)); then
  echo "usage: $0 [DURATION_SECONDS]" >&2
  exit 2
fi
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
scenario="$root/examples/paper-fig.json"

# shellcheck source=bench/serve-lib.sh
source "$root/bench/serve-lib.sh"
bin="$(find_funnelras "$root")"

if ! command -v wrk > /dev/null; then
  echo "wrk is missing; installing Debian's package" >&2
  if [[ "$(id -u)" == 0 ]]; then
    apt-get install -y wrk > /dev/null || { apt-get update > /dev/null && apt-get install -y wrk > /dev/null; }
  else
    sudo apt-get install -y wrk > /dev/null
  fi
fi

make_scratch

# wrk sends the scenario as the body of every request.
cat > "$tmp/post.lua" << EOF
wrk.method = "POST"
wrk.headers["Content-Type"] = "application/json"
local file = assert(io.open("$scenario", "rb"))
wrk.body = file:read("*a")
file:close()
EOF

start_server "$bin" "$tmp/server.log"
url="http://127.0.0.1:$port/api/v1/synthesize"

status="$(curl -sS -o "$tmp/first.json" -w '%{http_code}' -H 'Content-Type: application/json' \
  --data-binary "@$scenario" "$url")"
if [[ "$status" != 200 ]]; then
  echo "a single request got HTTP $status, not 200:" >&2
  cat "$tmp/first.json" >&2
  exit 1
fi

rss_kib() { awk '/^VmRSS:/ { print $2 }' "/proc/$server_pid/status"; }

# Latency percentiles from wrk --latency, in ms whatever unit wrk printed.
percentile() {
  awk -v p="$1%" '
    $1 == p {
      v = $2; unit = v; sub(/[0-9.]+/, "", unit); sub(/[a-z]+$/, "", v)
      if (unit == "us") v /= 1000; else if (unit == "s") v *= 1000; else if (unit == "m") v *= 60000
      printf "%.1f", v
    }' "$2"
}

echo "funnelras load test: POST /api/v1/synthesize (paper-fig), ${duration} s per run"
echo "server: $bin serve --port $port ${SERVER_FLAGS:-} (pid $server_pid)"
echo "command: wrk -t T -c C -d ${duration}s --timeout 10s --latency -s post.lua $url"
printf '%-11s %10s %9s %9s %8s %8s %12s %12s\n' connections requests/s p50_ms p99_ms non2xx errors \
  rss_before rss_after
for connections in 1 8; do
  threads=$((connections < 2 ? connections : 2))
  before="$(rss_kib)"
  timeout $((duration + 30)) wrk -t "$threads" -c "$connections" -d "${duration}s" --timeout 10s \
    --latency -s "$tmp/post.lua" "$url" > "$tmp/wrk-$connections.txt"
  after="$(rss_kib)"
  out="$tmp/wrk-$connections.txt"
  rps="$(awk '/^Requests\/sec:/ { print $2 }' "$out")"
  non2xx="$(awk '/Non-2xx or 3xx responses:/ { print $NF }' "$out")"
  errors="$(awk '/Socket errors:/ { gsub(",", ""); print $4 + $6 + $8 + $10 }' "$out")"
  printf '%-11s %10s %9s %9s %8s %8s %9s KiB %8s KiB\n' "$connections" "$rps" \
    "$(percentile 50 "$out")" "$(percentile 99 "$out")" "${non2xx:-0}" "${errors:-0}" \
    "$before" "$after"
done
echo
echo "raw wrk output:"
cat "$tmp"/wrk-*.txt
