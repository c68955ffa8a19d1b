#!/usr/bin/env bash
# The sinew command end to end: forward on OpenSim's own setup (read-only folder, results
# redirected), compare against the standard, info, analyze, and error reporting.
set -euo pipefail
source "$(dirname "$0")/test_support.sh"
out=$SINEW_BINARY_DIR/test_tmp/cli
rm -rf "$out" && mkdir -p "$out"
fwd=$SINEW_REFERENCE_DIR/opensim-core/HEAD/Forward
fail() { echo "FAILED: $*"; exit 1; }

if have_reference opensim-core/HEAD/Forward/arm26_Setup_Forward.xml; then
  "$SINEW_BIN" forward "$fwd/arm26_Setup_Forward.xml" --load-options thelen=deprecated \
    --results-dir "$out" --quiet
  [ -s "$out/arm26_states.sto" ] || fail "no states file"
  head -1 "$out/arm26_states.sto" | grep -qx arm26 || fail "storage name line"
  sed -n 2p "$out/arm26_states.sto" | grep -qx "version=1" || fail "version line"
  "$SINEW_BIN" compare "$out/arm26_states.sto" "$fwd/std_arm26_states.sto" > "$out/compare.txt"
  cat "$out/compare.txt"
  grep -q "16 columns" "$out/compare.txt" || fail "compare did not compare 16 columns"
  # Elbow RMS in radians must be below 0.005 deg.
  awk '$1=="r_elbow_flex" {exit !($3 < 0.005*3.14159265/180)}' "$out/compare.txt" || fail "elbow rms"
fi

"$SINEW_BIN" info "$SINEW_SOURCE_DIR/models/arm26.osim" > "$out/info.txt"
grep -q "BIClong.fiber_length" "$out/info.txt" || fail "info lists no muscle state"
grep -q "inputs (6)" "$out/info.txt" || fail "info inputs"

"$SINEW_BIN" analyze "$SINEW_SOURCE_DIR/models/arm26.osim" \
  "$SINEW_SOURCE_DIR/tests/data/opensim-core/HEAD/CMC/arm26_InverseKinematics.mot" --results-dir "$out" >/dev/null
[ -s "$out/arm26_InverseKinematics_MuscleAnalysis_MomentArm_r_elbow_flex.sto" ] || fail "analyze wrote no moment arms"

# Errors: a missing model, an unknown option, a bad setup value: non-zero exit, a message.
if "$SINEW_BIN" forward --model "$out/missing.osim" --quiet 2> "$out/err.txt"; then fail "missing model accepted"; fi
grep -q "missing.osim" "$out/err.txt" || fail "message does not name the file"
if "$SINEW_BIN" forward --model x.osim --bogus 1 2> "$out/err.txt"; then fail "unknown option accepted"; fi
grep -q "bogus" "$out/err.txt" || fail "unknown option not named"
end_of_skips
echo "1 passed, 0 failed"
