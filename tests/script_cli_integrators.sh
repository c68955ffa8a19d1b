#!/usr/bin/env bash
# Every `forward --integrator` honours the controls: arm26 with the bundled flexion controls at
# tolerance 1e-8, each integrator against rk-merson. Coordinates within 0.01 deg RMS, and the
# elbow must flex (so zero controls cannot pass).
set -euo pipefail
out=$SINEW_BINARY_DIR/test_tmp/cli_integrators
rm -rf "$out" && mkdir -p "$out"
models=$SINEW_SOURCE_DIR/models
fail() { echo "FAILED: $*"; exit 1; }
tolerance_rad=$(awk 'BEGIN { printf "%.12g", 0.01 * 3.14159265358979 / 180 }')

for integrator in rk-merson rk-feldberg rk3 cvode-bdf cvode-adams simbody-rk-merson; do
  "$SINEW_BIN" forward --model "$models/arm26.osim" --controls "$models/arm26_flexion_controls.xml" \
    --integrator "$integrator" --tolerance 1e-8 --results-dir "$out" --name "$integrator" --quiet
  [ -s "$out/${integrator}_states.sto" ] || fail "$integrator wrote no states"
done

# The elbow (column 3) ends flexed by more than 45 deg.
awk -v FS='\t' 'f && NF > 2 { last = $3 } /^time/ { f = 1 } END { exit !(last > 0.785) }' \
  "$out/rk-merson_states.sto" || fail "rk-merson: the elbow did not flex (controls ignored?)"

for integrator in rk-feldberg rk3 cvode-bdf cvode-adams simbody-rk-merson; do
  "$SINEW_BIN" compare "$out/rk-merson_states.sto" "$out/${integrator}_states.sto" > "$out/$integrator.txt"
  grep -q "rows compared" "$out/$integrator.txt" || fail "$integrator: nothing compared"
  for coordinate in r_shoulder_elev r_elbow_flex; do
    rms=$(awk -v c="$coordinate" '$1 == c { print $3 }' "$out/$integrator.txt")
    [ -n "$rms" ] || fail "$integrator: $coordinate not compared"
    echo "$integrator $coordinate rms $rms rad (tolerance $tolerance_rad rad = 0.01 deg)"
    awk -v r="$rms" -v t="$tolerance_rad" 'BEGIN { exit !(r < t) }' ||
      fail "$integrator: $coordinate rms $rms rad above 0.01 deg"
  done
done
echo "6 integrators agree"

# --max-steps bounds the whole run of the pipeline's integrators, every step or at report times:
# exit 1 with the step-limit failure and a .partial.sto, as rk-merson.
for integrator in rk-merson cvode-bdf cvode-adams; do
  for interval in 0 0.01; do
    name="limit_${integrator}_$interval"
    if "$SINEW_BIN" forward --model "$models/arm26.osim" --controls "$models/arm26_flexion_controls.xml" \
      --integrator "$integrator" --report-interval "$interval" --max-steps 5 --results-dir "$out" \
      --name "$name" --quiet 2> "$out/$name.err"; then
      fail "$integrator (interval $interval) ran past --max-steps 5 with exit 0"
    fi
    grep -q "reached maximum_number_of_integrator_steps (5)" "$out/$name.err" ||
      fail "$integrator (interval $interval): no step-limit failure: $(cat "$out/$name.err")"
    [ -s "$out/${name}_states.partial.sto" ] || fail "$integrator (interval $interval): no .partial.sto"
  done
done
echo "rk-merson, cvode-bdf and cvode-adams stop at --max-steps"
