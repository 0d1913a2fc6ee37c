#!/usr/bin/env bash
# How far past its wall-clock budget `funnelras serve` answers, and how large the answer is:
# POST /api/v1/synthesize of the costliest requests the default limits let through (16 starts,
# 256 obstacles, 200 iterations, 50 restarts, a 120 s horizon: "grid", a staggered grid of
# boxes, paper strategy; "random", seeded random discs, search strategy, clearance 0.05),
# REPEAT times at each budget, curl's time_total (the whole exchange: parse, synthesis,
# encoding, transfer) against the budget; the same for POST /api/v1/snapshot of the grid at
# 1024 × 768 (a PNG, or a 503 when the picture cannot fit the budget); then the size of the
# answer to a dimension-64 scenario of 16 starts. A figure, not a test: the machine's load
# moves it.
#
# usage: bench/budget.sh [BUDGET_MS ...]        (default 1000 10000)
#   FUNNELRAS=path/to/funnelras   the binary (default: the newest build*/server/funnelras)
#   REPEAT=3                      requests per budget (the median and the worst are printed)
#   SERVER_FLAGS="--threads 4"    extra flags for funnelras serve
#
# Loopback only: a server of its own on a free port per budget, stopped at the end.
set -euo pipefail

budgets=("$@")
((${#budgets[@]})) || budgets=(1000 10000)
for b in "${budgets[@]}"; do
  if ! [[ "$b" =~ ^[0-9]+$ ]] || ((b < 1)); then
    echo "usage: $0 [BUDGET_MS ...]" >&2
    exit 2
  fi
done
repeat="${REPEAT:-3}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

# shellcheck source=bench/serve-lib.sh
source "$root/bench/serve-lib.sh"
bin="$(find_funnelras "$root")"

make_scratch

python3 - "$tmp" << 'EOF'
import json, os, random, sys
out = sys.argv[1]
costliest = {"max_iterations": 200, "restarts": 50, "horizon": 120}
# A 16 × 16 grid of small boxes, staggered, between 16 starts on the left and the target in the
# far corner: every run weaves through the grid until the budget stops it.
boxes = []
for i in range(16):
    for j in range(16):
        x, y = 1.0 + i * 0.9 + (0.2 if j % 2 else 0.0), 0.5 + j * 0.9
        boxes.append({"id": f"b{i}-{j}", "shape": "box", "lower": [x, y], "upper": [x + 0.3, y + 0.3]})
grid = {"format": "funnel-ras/1", "name": "budget-grid", "model": {"kind": "omnidirectional"},
        "state_space": {"lower": [0, 0], "upper": [16, 16]},
        "target": {"lower": [15.3, 15.3], "upper": [15.8, 15.8]},
        "obstacles": boxes, "starts": [[0.4, 0.95 + k * 0.9, 0.0] for k in range(16)],
        "params": {"funnel": {"rho_inf": 0.01}, "algorithm": costliest}}
# 256 discs at seeded random places: the search strategy keeps many candidates, and a
# clearance of 0.05 sends many would-be successes through the verifier.
rng = random.Random(9)
discs = []
for _ in range(256):
    x, y, w = rng.uniform(1.0, 8.5), rng.uniform(0.5, 8.5), rng.uniform(0.05, 0.3)
    discs.append({"shape": "ball", "center": [x, y], "radius": w / 2})
scattered = {"format": "funnel-ras/1", "name": "budget-random", "model": {"kind": "omnidirectional"},
             "state_space": {"lower": [0, 0], "upper": [10, 10]},
             "target": {"lower": [9.1, 9.1], "upper": [9.7, 9.7]},
             "obstacles": discs, "starts": [[0.4, 0.5 + k * 0.55, 0.0] for k in range(16)],
             "params": {"funnel": {"rho_inf": 0.02}, "verify": {"clearance": 0.05},
                        "algorithm": dict(costliest, strategy="search")}}
n = 64
wide = {"format": "funnel-ras/1", "name": "budget-dim64",
        "model": {"kind": "single_integrator", "dimension": n},
        "state_space": {"lower": [0] * n, "upper": [4] * n},
        "target": {"lower": [3] * n, "upper": [3.6] * n},
        "obstacles": [{"shape": "ball", "center": [2] * n, "radius": 0.4}],
        "starts": [[0.5 + 0.01 * k] * n for k in range(16)],
        "params": {"algorithm": {"horizon": 120}}}
for name, doc in (("grid", grid), ("random", scattered), ("dim64", wide)):
    with open(os.path.join(out, name + ".json"), "w") as f:
        json.dump(doc, f)
EOF

post() {  # post SCENARIO [ROUTE]: prints "time_total http_code size_download"
  curl -sS -o "$tmp/answer.json" -w '%{time_total} %{http_code} %{size_download}\n' \
    -H 'Content-Type: application/json' --data-binary "@$1" \
    "http://127.0.0.1:$port/api/v1/${2:-synthesize}"
}

echo "funnelras budget: POST /api/v1/synthesize (and /api/v1/snapshot of grid, 1024 × 768), $repeat requests per budget and scenario"
echo "server: $bin serve --port 0 --budget-ms B ${SERVER_FLAGS:-}"
echo "client: curl -w '%{time_total}' --data-binary @SCENARIO.json (16 starts × 256 obstacles × 200 iterations × 50 restarts, horizon 120 s)"
for budget in "${budgets[@]}"; do
  start_server "$bin" "$tmp/server.log" --budget-ms "$budget"
  for scenario in grid random grid:snapshot; do
    route=synthesize
    [[ "$scenario" == *:snapshot ]] && route=snapshot
    times=()
    for _ in $(seq "$repeat"); do
      read -r seconds code bytes < <(post "$tmp/${scenario%:snapshot}.json" "$route")
      if [[ "$route" == synthesize ]]; then
        [[ "$code" == 200 ]] || { echo "HTTP $code:" >&2; head -c 2000 "$tmp/answer.json" >&2; exit 1; }
        outcome="stopped=$(jq -r .stopped "$tmp/answer.json")"
      else  # a PNG, or a problem (503: the picture does not fit the budget)
        outcome="HTTP $code"
        [[ "$code" == 200 ]] || outcome+=" $(jq -r .type "$tmp/answer.json" 2> /dev/null || true)"
      fi
      times+=("$seconds")
      printf '  %-13s --budget-ms %-6s %6.3f s  %8d bytes  %s\n' "$scenario" "$budget" \
        "$seconds" "$bytes" "$outcome"
    done
    printf '%s\n' "${times[@]}" | sort -g | awk -v b="$budget" -v s="$scenario" '
      { t[NR] = $1 }
      END {
        median = t[int((NR + 1) / 2)]; worst = t[NR]
        printf "%s --budget-ms %s: median %.3f s (%+.1f %%), worst %.3f s (%+.1f %%)\n",
               s, b, median, 100 * (median * 1000 / b - 1), worst, 100 * (worst * 1000 / b - 1)
      }'
  done
  stop_server
done

start_server "$bin" "$tmp/server.log"
read -r seconds code bytes < <(post "$tmp/dim64.json")
[[ "$code" == 200 ]] || { echo "HTTP $code:" >&2; head -c 2000 "$tmp/answer.json" >&2; exit 1; }
printf 'dimension 64, 16 starts (%d-byte scenario): %d bytes in %.3f s; thinned: %s\n' \
  "$(wc -c < "$tmp/dim64.json")" "$bytes" "$seconds" "$(jq -c '.thinned // "no"' "$tmp/answer.json")"
stop_server
