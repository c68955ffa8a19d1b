#!/usr/bin/env bash
# The S-function's model option equilibrate=on starts the fibers at equilibrium, as
# `sinew forward --model` does by default: the first rows agree to the forward tool's written
# precision (1e-8; tolerance 2e-8), and differ from the model's default fiber lengths; a bad
# value is refused naming the option.
set -euo pipefail
work=$(mktemp -d "${TMPDIR:-/tmp}/sinew_sfun_equilibrate.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work"
fail() { echo "FAILED: $*"; exit 1; }
src=$SINEW_SOURCE_DIR
"$SINEW_BIN" simulate --preset arm26-open-loop --model-options equilibrate=on --tf 0.01 \
  --out on.sto > /dev/null
"$SINEW_BIN" simulate --preset arm26-open-loop --tf 0.01 --out off.sto > /dev/null
"$SINEW_BIN" forward --model "$src/models/arm26.osim" \
  --controls "$src/models/arm26_flexion_controls.xml" --final-time 0.01 --results-dir . \
  --name forward --quiet
first_row() { awk '/^endheader/ { getline; getline; print; exit }' "$1"; }
# largest |a_i - b_i| over the columns of two rows
largest_difference() {
  paste <(tr -s ' \t' '\n' <<<"$1" | sed '/^$/d') <(tr -s ' \t' '\n' <<<"$2" | sed '/^$/d') |
    awk '{ d = $1 - $2; if (d < 0) d = -d; if (d > m) m = d; n++ } END { printf "%.3g %d\n", m, n }'
}
read -r d_on n_on <<<"$(largest_difference "$(first_row on.sto)" "$(first_row forward_states.sto)")"
read -r d_off _ <<<"$(largest_difference "$(first_row off.sto)" "$(first_row forward_states.sto)")"
[ "$n_on" -eq 17 ] || fail "compared $n_on columns, expected 17"
awk -v d="$d_on" 'BEGIN { exit !(d <= 2e-8) }' || fail "equilibrate=on start differs by $d_on"
awk -v d="$d_off" 'BEGIN { exit !(d > 1e-3) }' || fail "the default start should differ (by $d_off)"
if "$SINEW_BIN" simulate --preset arm26-open-loop --model-options equilibrate=banana --tf 0.01 \
  --out bad.sto > bad.log 2>&1; then
  fail "equilibrate=banana was accepted"
fi
grep -q "equilibrate= takes on or off" bad.log || fail "message: $(cat bad.log)"
echo "script_sfun_equilibrate: OK (start within $d_on of forward's over $n_on columns; default start $d_off away)"
