#!/usr/bin/env bash
# One controls policy in `forward`: a .sto table drives the run as the same ControlSet .xml does;
# inputs without a control are 0 with one warning naming them (--strict: an error); excitations
# outside [0, 1] are clamped with one warning naming the inputs.
set -euo pipefail
out=$SINEW_BINARY_DIR/test_tmp/cli_controls
rm -rf "$out" && mkdir -p "$out"
model=$SINEW_SOURCE_DIR/models/arm26.osim
fail() { echo "FAILED: $*"; exit 1; }
run() { "$SINEW_BIN" forward --model "$model" --final-time 0.3 --results-dir "$out" --quiet "$@"; }

node() { echo "<ControlLinearNode><t>$1</t><value>$2</value></ControlLinearNode>"; }
control() {  # control NAME V0 V1 V2: nodes at t = 0, 0.1, 0.3
  echo "<ControlLinear name=\"$1\"><x_nodes>$(node 0 "$2")$(node 0.1 "$3")$(node 0.3 "$4")</x_nodes></ControlLinear>"
}
cat > "$out/two.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<OpenSimDocument Version="40000"><ControlSet name="two"><objects>
$(control BIClong.excitation 0.1 0.6 0.8)
$(control BRA.excitation 0.2 0.5 0.7)
</objects></ControlSet></OpenSimDocument>
XML
printf 'two\nversion=1\nnRows=3\nnColumns=3\ninDegrees=no\nendheader\ntime\tBIClong.excitation\t/forceset/BRA\n0\t0.1\t0.2\n0.1\t0.6\t0.5\n0.3\t0.8\t0.7\n' > "$out/two.sto"

run --controls "$out/two.xml" --name xml 2> "$out/xml_err.txt"
run --controls "$out/two.sto" --name sto 2> "$out/sto_err.txt"
"$SINEW_BIN" compare "$out/xml_states.sto" "$out/sto_states.sto" > "$out/compare.txt"
grep -q "rows compared" "$out/compare.txt" || fail "nothing compared"
# Same excitations at every t: the runs agree to 1e-9 in every column.
awk 'NR > 1 && $3 + 0 > 1e-9 { bad = 1; print "differs:", $0 } END { exit bad }' "$out/compare.txt" ||
  fail ".sto and .xml controls disagree"
# The elbow moved: the controls were applied.
awk -v FS='\t' 'f && NF > 2 { last = $3 } /^time/ { f = 1 } END { exit !(last > 0.05) }' \
  "$out/sto_states.sto" || fail "the .sto controls did not flex the elbow"

for err in "$out/xml_err.txt" "$out/sto_err.txt"; do
  [ "$(grep -c WARNING "$err")" -eq 1 ] || { cat "$err"; fail "expected one warning in $err"; }
  grep -q "no control for 4 input(s), held at 0: TRIlong, TRIlat, TRImed, BICshort" "$err" ||
    { cat "$err"; fail "the missing inputs are not named"; }
done
set +e
run --controls "$out/two.sto" --name strict --strict 2> "$out/strict_err.txt"; rc=$?
set -e
[ "$rc" -eq 1 ] || fail "--strict with missing controls: exit $rc, not 1"
grep -q "no control for 4 input(s).*(--strict)" "$out/strict_err.txt" || fail "--strict message"

# Excitations above 1 and below 0: clamped, one warning naming them.
printf 'hot\nversion=1\nnRows=2\nnColumns=7\ninDegrees=no\nendheader\ntime\tTRIlong\tTRIlat\tTRImed\tBIClong\tBICshort\tBRA\n0\t0.1\t0.1\t0.1\t1.5\t0.2\t-0.5\n1\t0.1\t0.1\t0.1\t1.5\t0.2\t-0.5\n' > "$out/hot.sto"
run --controls "$out/hot.sto" --name hot 2> "$out/hot_err.txt"
[ "$(grep -c WARNING "$out/hot_err.txt")" -eq 1 ] || { cat "$out/hot_err.txt"; fail "one clamp warning"; }
grep -q "excitations outside \[0, 1\] clamped for BIClong, BRA" "$out/hot_err.txt" ||
  { cat "$out/hot_err.txt"; fail "clamped inputs not named"; }
# A column naming no input is refused.
printf 'bad\nversion=1\nnRows=1\nnColumns=2\ninDegrees=no\nendheader\ntime\tDELT1\n0\t0.5\n' > "$out/bad.sto"
set +e; run --controls "$out/bad.sto" --name bad 2> "$out/bad_err.txt"; rc=$?; set -e
[ "$rc" -eq 1 ] && grep -q "control 'DELT1' names no actuator" "$out/bad_err.txt" || fail "unknown column"
echo "controls: .sto = .xml, missing and clamped inputs named once, --strict refuses"
