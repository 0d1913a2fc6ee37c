#!/bin/sh
# The exported controller's figures (README.md, "Exporting a controller"): the header's size
# and the time per call of control(), funnel(), funnel_violated() and step(), in double and in
# float, for each example's first run (gcc -O2).
#   bench/export_bench.sh [BUILD_DIR]
set -eu
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$here/../build}
work=$build/bench/export
mkdir -p "$work"
echo "machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores; $(gcc --version | head -n 1)"
for example in paper-fig task1 task2 task3; do
  "$build/server/funnelras" export "$here/../examples/$example.json" --lang c \
      -o "$work/controller.h" -q
  echo "== $example: controller.h $(wc -c < "$work/controller.h") bytes"
  for variant in double float; do
    flags=""
    [ "$variant" = float ] && flags="-DFUNNELRAS_FLOAT32"
    # shellcheck disable=SC2086
    gcc -std=c99 -O2 -Wall -Wextra -Werror -pedantic $flags -I"$work" \
        "$here/export_timing.c" -o "$work/timing-$variant" -lm
    "$work/timing-$variant"
  done
done
