#!/usr/bin/env bash
# Soak test of `funnelras serve`: starts a server on a free loopback port, runs bench/soak
# (CLIENTS threads for SECONDS, good requests with checked answers mixed with bad ones), and
# then stops the server with SIGTERM. Fails on a wrong answer, a transport error, a server
# that died, RSS growth of 10 % or more after the warm-up, or a server that does not stop
# cleanly.
#
# usage: bench/soak.sh [SECONDS] [CLIENTS]        (default 300 s, 8 clients)
#   FUNNELRAS=path/to/funnelras   the server (default: the newest build*/server/funnelras)
#   SOAK=path/to/soak             the client (default: bench/soak of the same build)
#   SERVER_FLAGS="--threads 4"    extra flags for funnelras serve
#   SOAK_FLAGS="--max-requests N" extra flags for soak (--warmup, --max-rss-growth)
set -euo pipefail

seconds="${1:-300}"
clients="${2:-8}"
if ! [[ "$seconds" =~ ^[0-9]+$ && "$clients" =~ ^[0-9]+$ ]] || ((seconds < 1 || clients < 1)); then
  echo "usage: $0 [SECONDS] [CLIENTS]" >&2
  exit 2
fi
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

# shellcheck source=bench/serve-lib.sh
source "$root/bench/serve-lib.sh"
bin="$(find_funnelras "$root")"
soak="${SOAK:-$(dirname "$bin")/../bench/soak}"
if [[ ! -x "$soak" ]]; then
  echo "no soak binary at $soak: build it (cmake --build build --target soak) or set SOAK" >&2
  exit 1
fi

tmp="$(mktemp -d)"
server_pid=""
cleanup() {
  if [[ -n "$server_pid" ]] && kill -0 "$server_pid" 2> /dev/null; then
    kill -KILL "$server_pid" 2> /dev/null || true
    wait "$server_pid" 2> /dev/null || true
  fi
  rm -rf "$tmp"
}
trap cleanup EXIT

start_server "$bin" "$tmp/server.log" --examples "$root/examples"

echo "server: $bin serve --port $port ${SERVER_FLAGS:-} (pid $server_pid)"
echo "client: $soak --port $port --pid $server_pid --seconds $seconds --clients $clients ${SOAK_FLAGS:-}"
status=0
# shellcheck disable=SC2086  # SOAK_FLAGS is a list of flags
timeout $((seconds + 120)) "$soak" --port "$port" --pid "$server_pid" --seconds "$seconds" \
  --clients "$clients" --examples "$root/examples" ${SOAK_FLAGS:-} || status=$?

# The server must still stop cleanly.
if kill -0 "$server_pid" 2> /dev/null; then
  kill -TERM "$server_pid"
  server_status=0
  timeout 30 tail --pid="$server_pid" -f /dev/null || true
  wait "$server_pid" || server_status=$?
  server_pid=""
  if ((server_status != 0)); then
    echo "FAIL: the server exited with status $server_status after SIGTERM:" >&2
    tail -n 20 "$tmp/server.log" >&2
    status=1
  else
    echo "server stopped cleanly on SIGTERM"
  fi
else
  echo "FAIL: the server is gone:" >&2
  tail -n 20 "$tmp/server.log" >&2
  status=1
fi
exit "$status"
