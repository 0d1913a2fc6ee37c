#!/usr/bin/env bash
# REST scripting with curl alone: health, the model catalogue, then the paper's figure
# scenario through POST /api/v1/synthesize, and one bad request to show the error shape.
#
# usage: examples/rest/synthesize.sh [SERVER_URL]     (default http://127.0.0.1:8080)
# Start a server first: funnelras serve (or: funnelras serve --port 0, and pass its URL).
set -euo pipefail

url="${1:-http://127.0.0.1:8080}"
url="${url%/}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
scenario="$here/../paper-fig.json"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

# Prints the status line of a request and leaves its body in $tmp/body.json.
request() {
  local label="$1"
  shift
  local status
  status="$(curl -sS -o "$tmp/body.json" -w '%{http_code}' "$@")"
  echo "== $label -> HTTP $status"
  [[ "$status" == 2* ]]
}

request "GET /api/v1/health" "$url/api/v1/health"
python3 -m json.tool "$tmp/body.json"

request "GET /api/v1/models" "$url/api/v1/models"
python3 -m json.tool "$tmp/body.json" | grep -E '^ *"kind"' || true

if ! request "POST /api/v1/synthesize (paper-fig)" \
    -H 'Content-Type: application/json' --data-binary "@$scenario" "$url/api/v1/synthesize"; then
  python3 -m json.tool "$tmp/body.json" || cat "$tmp/body.json"
  exit 1
fi
# One key per line after json.tool: each run's outcome, then whether the budget cut it short.
python3 -m json.tool "$tmp/body.json" > "$tmp/result.json"
grep -E '^ *"(status|iterations|reach_time|max_abs_input)"' "$tmp/result.json"
grep -E '^ {4}"(stopped|total_ms)"' "$tmp/result.json"

# A bad request: 422 with application/problem+json, each error naming its JSON pointer.
request "POST /api/v1/synthesize (unknown model kind, expect 422)" \
    -H 'Content-Type: application/json' \
    --data '{"model": {"kind": "unicycle"}, "state_space": {"lower": [0, 0], "upper": [5, 5]}}' \
    "$url/api/v1/synthesize" || true
python3 -m json.tool "$tmp/body.json"
