#!/usr/bin/env bash
# The Octave host end to end: builds sinew_mex (sfunction/sinew_mex.c) with mkoctfile --mex
# against libsinew, writes the references with the sinew command, then runs octave-cli on
# tests/octave/: test_errors.m (bad path, free twice, stale handles, wrong sizes),
# test_arm26_open_loop.m (ode45 and ode15s at 1e-10 against `sinew forward --tolerance 1e-10`,
# RMS < 1e-4 deg on both joints) and test_pole_closed_loop.m (arm26 balancing a pole under a
# PID with random disturbances and projection; the pole stays within 10 deg of vertical).
# Needs octave and octave-dev (mkoctfile); without them the test says so and exits 77, CTest's
# SKIPPED (set SINEW_REQUIRE_OCTAVE=1 to fail instead). The controls come from tests/data/,
# which mirrors the reference collection's layout.
set -euo pipefail
skip() {
  echo "SKIPPED script_octave: $*"
  if [ "${SINEW_REQUIRE_OCTAVE:-0}" = 1 ]; then exit 1; fi
  exit 77
}
command -v octave-cli > /dev/null || skip "octave-cli not found (apt-get install octave octave-dev)"
command -v mkoctfile > /dev/null || skip "mkoctfile not found (apt-get install octave-dev)"
if [ "${SINEW_SANITIZED:-0}" = 1 ]; then skip "not run with a sanitized libsinew (Octave is uninstrumented)"; fi

tmp=$SINEW_BINARY_DIR/test_tmp/octave
mkdir -p "$tmp"
"$SINEW_SOURCE_DIR/sfunction/make_sinew_mex.sh" "$SINEW_BINARY_DIR" "$tmp"
SINEW_REFERENCE_DIR=$SINEW_SOURCE_DIR/tests/data
controls=$SINEW_REFERENCE_DIR/opensim-core/HEAD/Forward/arm26_StaticOptimization_controls.xml
"$SINEW_BIN" forward --model "$SINEW_SOURCE_DIR/models/arm26.osim" --controls "$controls" \
  --tolerance 1e-10 --results-dir "$tmp" --name forward --quiet --equilibrate off \
  --report-interval 0.01 --precision 14
"$SINEW_BIN" static-opt "$SINEW_SOURCE_DIR/models/arm26_pole.osim" \
  --controls-out "$tmp/pole_so.xml" --states-out "$tmp/pole_so.sto" > /dev/null

export SINEW_TEST_TMP=$tmp SINEW_BIN SINEW_SOURCE_DIR SINEW_REFERENCE_DIR
failed=0
for test in test_errors test_controls_policy test_arm26_open_loop test_pole_closed_loop; do
  echo "== $test"
  # Octave 7.3 prints "ignoring const execution_exception& while preparing to exit" after any
  # caught error; it is noise (the exit status stays right), so it is filtered out.
  rc=0
  octave-cli --no-gui --no-window-system --norc -q \
    --path "$tmp" --path "$SINEW_SOURCE_DIR/sfunction" --path "$SINEW_SOURCE_DIR/tests/octave" \
    --eval "$test" > "$tmp/$test.log" 2>&1 || rc=$?
  grep -v "ignoring const execution_exception" "$tmp/$test.log" || true
  if [ $rc -ne 0 ] || ! grep -q "^PASS $test" "$tmp/$test.log"; then
    echo "FAIL: $test (exit $rc)"
    failed=1
  fi
done
[ $failed -eq 0 ] && echo "PASS script_octave"
exit $failed
