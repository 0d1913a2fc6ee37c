# Shared by bench/load.sh and bench/soak.sh (sourced, not run): finding the funnelras binary
# and starting `funnelras serve` on a free loopback port.

# Prints the funnelras binary: $FUNNELRAS, or the newest build*/server/funnelras under ROOT.
# Exits the script when there is none.
find_funnelras() {
  local root="$1" bin="${FUNNELRAS:-}"
  if [[ -z "$bin" ]]; then
    bin="$(ls -t "$root"/build*/server/funnelras 2> /dev/null | head -n 1 || true)"
  fi
  if [[ -z "$bin" || ! -x "$bin" ]]; then
    echo "no funnelras binary: build it (cmake --build build --target funnelras) or set FUNNELRAS" >&2
    exit 1
  fi
  echo "$bin"
}

# start_server BIN LOG [FLAGS...]: starts BIN serve on 127.0.0.1 with an ephemeral port and
# the extra FLAGS (plus $SERVER_FLAGS), its log in LOG; sets server_pid and port, or exits the
# script with the log when the server does not come up within 10 s.
start_server() {
  local bin="$1" log="$2"
  shift 2
  # shellcheck disable=SC2086  # SERVER_FLAGS is a list of flags
  "$bin" serve --host 127.0.0.1 --port 0 --quiet "$@" ${SERVER_FLAGS:-} 2> "$log" &
  server_pid=$!
  port=""
  for _ in $(seq 100); do
    port="$(sed -n 's|^listening on http://127\.0\.0\.1:\([0-9]*\)$|\1|p' "$log")"
    [[ -n "$port" ]] && break
    kill -0 "$server_pid" 2> /dev/null || break
    sleep 0.1
  done
  if [[ -z "$port" ]]; then
    echo "the server did not start:" >&2
    cat "$log" >&2
    exit 1
  fi
}

# stop_server: stops the server start_server started (SIGTERM, then waits for it), if it runs.
stop_server() {
  if [[ -n "${server_pid:-}" ]] && kill -0 "$server_pid" 2> /dev/null; then
    kill -TERM "$server_pid"
    wait "$server_pid" || true
  fi
  server_pid=""
}

# make_scratch: a temporary directory in $tmp; on exit the server is stopped and it is removed.
make_scratch() {
  tmp="$(mktemp -d)"
  server_pid=""
  trap 'stop_server; rm -rf "$tmp"' EXIT
}
