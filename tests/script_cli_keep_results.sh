#!/usr/bin/env bash
# Nothing is lost: a run that fails leaves the earlier good result byte-identical and keeps its
# own rows in a .partial.sto it names (forward, and the stub host's logger in simulate).
set -euo pipefail
out=$SINEW_BINARY_DIR/test_tmp/cli_keep_results
rm -rf "$out" && mkdir -p "$out"
models=$SINEW_SOURCE_DIR/models
fail() { echo "FAILED: $*"; exit 1; }
# Runs a command that must fail with exit 1 (not a signal); stderr to $out/err.txt.
must_fail() {
  set +e; "$@" 2> "$out/err.txt"; local rc=$?; set -e
  [ "$rc" -eq 1 ] || { cat "$out/err.txt"; fail "expected exit 1, got $rc: $*"; }
}

# forward: a good run, then the same name with a step limit it cannot meet.
"$SINEW_BIN" forward --model "$models/arm26.osim" --controls "$models/arm26_flexion_controls.xml" \
  --final-time 0.2 --results-dir "$out" --name arm --quiet
cp "$out/arm_states.sto" "$out/good.sto"
must_fail "$SINEW_BIN" forward --model "$models/arm26.osim" --final-time 0.2 --max-steps 5 \
  --results-dir "$out" --name arm --quiet
cmp "$out/arm_states.sto" "$out/good.sto" || fail "forward: a failed run replaced the good result"
[ -s "$out/arm_states.partial.sto" ] || fail "forward: no partial file"
grep -q "kept 6 rows in $out/arm_states.partial.sto" "$out/err.txt" || fail "forward: partial not named"
grep -q "maximum_number_of_integrator_steps (5)" "$out/err.txt" || fail "forward: no step-limit reason"
grep -q "larger --max-steps" "$out/err.txt" || fail "forward: no suggestion"
[ "$(wc -c < "$out/err.txt")" -lt 1000 ] || fail "forward: failure message longer than 1000 bytes"
rows=$(awk '/^time/ { f = 1; next } f' "$out/arm_states.partial.sto" | wc -l)
[ "$rows" -eq 6 ] || fail "forward: the partial file has $rows rows, not 6"
# A good run afterwards takes the name again and leaves no partial file behind.
"$SINEW_BIN" forward --model "$models/arm26.osim" --final-time 0.05 --results-dir "$out" --name arm --quiet
[ ! -e "$out/arm_states.partial.sto" ] || fail "forward: a good run left the partial file"
# The same with --mot: the failed run's motion is its own partial file.
"$SINEW_BIN" forward --model "$models/arm26.osim" --final-time 0.2 --results-dir "$out" --name arm --mot --quiet
cp "$out/arm_coordinates.mot" "$out/good.mot"
must_fail "$SINEW_BIN" forward --model "$models/arm26.osim" --final-time 0.2 --max-steps 5 \
  --results-dir "$out" --name arm --mot --quiet
cmp "$out/arm_coordinates.mot" "$out/good.mot" || fail "forward: a failed run replaced the good .mot"
[ -s "$out/arm_coordinates.partial.mot" ] || fail "forward: no partial .mot"
grep -q "arm_coordinates.partial.mot" "$out/err.txt" || fail "forward: the message names no partial .mot"
"$SINEW_BIN" forward --model "$models/arm26.osim" --final-time 0.05 --results-dir "$out" --name arm --mot --quiet
[ ! -e "$out/arm_coordinates.partial.mot" ] || fail "forward: a good run left the partial .mot"

# simulate: a good run, then one whose minimum step the model cannot meet.
preset=(--preset arm26-open-loop --model "$models/arm26.osim" --controls "$models/arm26_flexion_controls.xml" --tf 0.2)
"$SINEW_BIN" simulate "${preset[@]}" --out "$out/sim.sto" > /dev/null
cp "$out/sim.sto" "$out/sim_good.sto"
must_fail "$SINEW_BIN" simulate "${preset[@]}" --out "$out/sim.sto" --min-step 0.2 --reltol 1e-9
cmp "$out/sim.sto" "$out/sim_good.sto" || fail "simulate: a failed run replaced the good result"
grep -q "kept 1 rows in $out/sim.partial.sto" "$out/err.txt" || fail "simulate: partial not named"
[ -s "$out/sim.partial.sto" ] || fail "simulate: no partial file"
echo "earlier results kept, partial files written and named"
