#!/bin/sh
# The examples/deploy program against a controller exported now from examples/paper-fig.json
# (double and float), and against the header committed beside it: configure, build with
# -Werror, run; the program's exit status says whether the robot stayed in its funnel and
# ended in the target.
#   tests/deploy_example.sh FUNNELRAS_BINARY SOURCE_DIR WORK_DIR
set -eu
funnelras=$1
source=$2
work=$3
rm -rf "$work"
mkdir -p "$work"
"$funnelras" export "$source/examples/paper-fig.json" --lang c -o "$work/controller.h" -q
for variant in double float32 committed; do
  case $variant in
    double) flags="-DFUNNELRAS_CONTROLLER_DIR=$work" ;;
    float32) flags="-DFUNNELRAS_CONTROLLER_DIR=$work -DFUNNELRAS_FLOAT32=ON" ;;
    committed) flags="" ;;
  esac
  # shellcheck disable=SC2086
  cmake -S "$source/examples/deploy" -B "$work/$variant" $flags > "$work/$variant.log"
  cmake --build "$work/$variant" >> "$work/$variant.log"
  "$work/$variant/deploy" > "$work/$variant.txt"
  echo "$variant: $(tail -n 1 "$work/$variant.txt")"
done
