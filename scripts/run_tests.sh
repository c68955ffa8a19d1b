#!/usr/bin/env bash
# Sets up, builds and runs every test: the Release build, then (unless SINEW_SKIP_SANITIZERS=1)
# the same suite under AddressSanitizer and UndefinedBehaviorSanitizer, then the reader fuzzers
# (scripts/fuzz.sh; SINEW_SKIP_FUZZ=1 skips) and the threads test under ThreadSanitizer
# (scripts/tsan.sh; SINEW_SKIP_TSAN=1 skips). Each stage echoes its duration. Tests that need
# what is absent (the reference collection ../shared/reference or $SINEW_REFERENCE_DIR, Octave,
# Scilab) are skipped and counted; with CI=true any skip fails the run.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/setup.sh"
start=$(date +%s)
SINEW_BUILD_DIR=$root/build "$root/scripts/build.sh"
# In CI the hosts are installed by setup.sh, so their tests must run, not skip.
if [ "${CI:-}" = true ]; then export SINEW_REQUIRE_OCTAVE=1 SINEW_REQUIRE_SCILAB=1; fi
# Runs ctest in build folder $1 with the remaining arguments; prints how many tests were skipped
# and, in CI (where the reference collection and every host are installed), fails on any skip.
run_ctest() {
  local dir=$1 log
  shift
  log=$(mktemp)
  (cd "$dir" && ctest --output-on-failure "$@") | tee "$log"
  local skipped
  skipped=$(sed -n '/^The following tests did not run:/,/^[^[:space:]]/p' "$log" | grep -E '^\s+[0-9]+ - ' || true)
  rm -f "$log"
  [ -z "$skipped" ] && return 0
  echo "$(wc -l <<<"$skipped") tests skipped in $dir (each says what it needs):"
  echo "$skipped"
  if [ "${CI:-}" = true ]; then
    echo "CI must run every test: the skipped tests above failed the run"
    return 1
  fi
}
run_ctest "$root/build" -j"$(nproc)" --timeout 900
echo "release suite: $(( $(date +%s) - start )) s"
if [ "${SINEW_SKIP_SANITIZERS:-0}" != 1 ]; then
  start=$(date +%s)
  SINEW_BUILD_DIR=$root/build-asan "$root/scripts/build.sh" -DSINEW_SANITIZE=ON
  # Octave, Scilab, Python (the viewer's checker and script_linearize too), the find_package
  # consumer and the FMI call test's C program load the instrumented libsinew into
  # uninstrumented programs (ASan must come first in a process); their glue is covered by the
  # Release run, the library itself by every other test here.
  ASAN_OPTIONS=detect_leaks=0 SINEW_SANITIZED=1 run_ctest "$root/build-asan" -j"$(nproc)" \
    --timeout 1800 -E 'script_(octave|scilab|python|find_package|fmu_calls|viewer|linearize)'
  echo "sanitizer suite: $(( $(date +%s) - start )) s"
fi
# Fuzzing (unless SINEW_SKIP_FUZZ=1): the four reader fuzzers, SINEW_FUZZ_SECONDS each (30).
if [ "${SINEW_SKIP_FUZZ:-0}" != 1 ]; then
  start=$(date +%s)
  SINEW_FUZZ_SECONDS=${SINEW_FUZZ_SECONDS:-30} "$root/scripts/fuzz.sh"
  echo "fuzz stage: $(( $(date +%s) - start )) s"
fi
# ThreadSanitizer (unless SINEW_SKIP_TSAN=1): N instances of one model in N threads.
if [ "${SINEW_SKIP_TSAN:-0}" != 1 ]; then
  start=$(date +%s)
  "$root/scripts/tsan.sh"
  echo "tsan stage: $(( $(date +%s) - start )) s"
fi
