#!/usr/bin/env bash
# The exported modelDescription.xml against the FMI 2.0 standard: the standard's XML schema
# (xmllint, from $SINEW_REFERENCE_DIR/fmi2/schema) and the rules it cannot express
# (tests/fmu/check_model_description.py), for several models and output selections. A copy with
# an empty <SourceFiles/> must fail the schema, so the check is known to bite.
set -euo pipefail
source "$(dirname "$0")/test_support.sh"
schema=$SINEW_REFERENCE_DIR/fmi2/schema/fmi2ModelDescription.xsd
if [ ! -f "$schema" ]; then
  echo "needs the FMI 2.0 schema $schema (the reference collection); skipped"
  exit 77
fi
command -v xmllint >/dev/null || { echo "FAILED: xmllint not found (Debian libxml2-utils)"; exit 1; }
work=$SINEW_BINARY_DIR/test_tmp/fmu_schema
rm -rf "$work" && mkdir -p "$work"
fail() { echo "FAILED: $*"; exit 1; }
models=$SINEW_SOURCE_DIR/models

check_export() {  # name model [load options]
  local name=$1 model=$2 options=${3:-}
  "$SINEW_BIN" export-fmu "$model" -o "$work/$name.fmu" --load-options "$options" \
    --model-identifier "$name"
  mkdir -p "$work/$name"
  /usr/bin/python3 -c 'import sys, zipfile; zipfile.ZipFile(sys.argv[1]).extract("modelDescription.xml", sys.argv[2])' \
    "$work/$name.fmu" "$work/$name"
  xmllint --noout --schema "$schema" "$work/$name/modelDescription.xml" || fail "$name: schema"
  /usr/bin/python3 "$SINEW_SOURCE_DIR/tests/fmu/check_model_description.py" \
    "$work/$name/modelDescription.xml" || fail "$name: FMI rules"
}

check_export arm26 "$models/arm26.osim"
check_export arm26_forces "$models/arm26.osim" "outputs=states,muscle_forces,activations"
check_export arm26_no_state_outputs "$models/arm26.osim" "outputs=muscle_forces"
check_export pendulum "$models/pendulum.osim"
check_export double_pendulum "$models/double_pendulum.osim" "outputs=coordinates,speeds"
check_export arm26_pole "$models/arm26_pole.osim"
grep -q 'completedIntegratorStepNotNeeded="false"' "$work/arm26_pole/modelDescription.xml" ||
  fail "arm26_pole has constraints: completedIntegratorStep is needed"

# The check bites: the empty SourceFiles element the standard forbids.
sed 's|completedIntegratorStepNotNeeded="true"/>|completedIntegratorStepNotNeeded="true"><SourceFiles/></ModelExchange>|' \
  "$work/arm26/modelDescription.xml" > "$work/bad_source_files.xml"
grep -q "<SourceFiles/>" "$work/bad_source_files.xml" || fail "could not build the bad copy"
if xmllint --noout --schema "$schema" "$work/bad_source_files.xml" 2>/dev/null; then
  fail "an empty <SourceFiles/> passed the schema"
fi
# ... and the FMI rules bite too: a derivative pointing at an input (index 33 is BIClong).
/usr/bin/python3 - "$work/arm26/modelDescription.xml" "$work/bad_derivative.xml" <<'PY'
import sys
text = open(sys.argv[1]).read()
open(sys.argv[2], "w").write(text.replace('derivative="1"', 'derivative="33"', 1))
PY
if /usr/bin/python3 "$SINEW_SOURCE_DIR/tests/fmu/check_model_description.py" "$work/bad_derivative.xml"; then
  fail "a derivative of an input passed the FMI rules"
fi
echo "FMU description tests passed"
