#!/usr/bin/env bash
# The first five models of ../shared/reference/models/ through `sinew info` (states with their default
# values, inputs) and `sinew analyze` (muscle lengths and moment arms at the default pose).
set -euo pipefail
source "$(dirname "$0")/test_support.sh"
require_reference models
out=$SINEW_BINARY_DIR/test_tmp/shared_models_cli
rm -rf "$out" && mkdir -p "$out"
fail() { echo "FAILED: $*"; exit 1; }
n=0
# The five models it was written for; the rest of the collection: script_every_model.sh.
for name in leg6dof9musc gait10dof18musc gait2392_millard2012muscle Tug_of_War_Millard \
  double_pendulum; do
  model=$SINEW_REFERENCE_DIR/models/$name.osim
  name=$(basename "$model" .osim)
  "$SINEW_BIN" info "$model" > "$out/$name.info" || fail "$name: info"
  grep -q "^states (" "$out/$name.info" || fail "$name: info lists no states"
  # A motion at the default pose: the coordinates and their default values from info.
  awk -v name="$name" '
    /^states \(/ { on = 1; next }
    on && !/^  / { on = 0 }
    on && $1 !~ /_u$/ && $1 !~ /\./ { label = label "\t" $1; value = value "\t" $2; n++ }
    END {
      printf "%s_default\nversion=1\nnRows=2\nnColumns=%d\ninDegrees=no\nendheader\n", name, n + 1
      printf "time%s\n0%s\n0.1%s\n", label, value, value
    }' "$out/$name.info" > "$out/$name.sto"
  "$SINEW_BIN" analyze "$model" "$out/$name.sto" --results-dir "$out/$name" > "$out/$name.analyze" \
    || fail "$name: analyze"
  ls "$out/$name" | grep -q "MuscleAnalysis_Length.sto" || fail "$name: no Length file"
  ls "$out/$name" | grep -q "MomentArm_" || fail "$name: no moment arm files"
  echo "$name: $(sed -n 2p "$out/$name.info"); $(cat "$out/$name.analyze")"
  n=$((n + 1))
done
[ "$n" -eq 5 ] || fail "expected 5 shared models, ran $n"
# A known figure: leg6dof9musc lists knee_angle_r with its default value.
grep -Eq "^  knee_angle_r +-?[0-9]" "$out/leg6dof9musc.info" || fail "leg6dof9musc default pose"
grep -q "Torq1 .*control" "$out/double_pendulum.info" || fail "double_pendulum actuator input"
echo "script_shared_models: OK ($n models)"
