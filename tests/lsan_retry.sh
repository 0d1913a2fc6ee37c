#!/usr/bin/env bash
# Runs a test of the sanitizer build, and runs it once more when LeakSanitizer's own tracer
# crashed at exit ("Tracer caught signal 11 … LeakSanitizer has encountered a fatal error", an
# intermittent fault of the sanitizer under threads, google/sanitizers#1353; CI saw it once,
# after a render test had passed). A leak report, or any other failure, is final; the retry
# is announced. CTest runs every suite of the asan preset through it (tests/CMakeLists.txt).
set -uo pipefail
log=$(mktemp)
trap 'rm -f "$log"' EXIT
"$@" 2>&1 | tee "$log"
status=${PIPESTATUS[0]}
if ((status != 0)) && grep -q "LeakSanitizer has encountered a fatal error" "$log" &&
   ! grep -q "LeakSanitizer: detected memory leaks" "$log"; then
  echo "lsan_retry.sh: LeakSanitizer's tracer crashed (no leak was reported); running once more" >&2
  "$@"
  exit $?
fi
exit "$status"
