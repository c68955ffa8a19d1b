#!/usr/bin/env bash
# The FMU's state machine: tests/fmu/fmi2_call_order.c, compiled here against the FMI standard's
# own fmi2FunctionTypes.h ($SINEW_REFERENCE_DIR/fmi2/headers) or, without the reference
# collection, against Sinew's src/fmu/fmi2_api.h, drives an exported arm26 FMU through calls out
# of order, null pointers and wrong sizes (each fmi2Error, logged) and a normal sequence.
set -euo pipefail
source "$(dirname "$0")/test_support.sh"
work=$SINEW_BINARY_DIR/test_tmp/fmu_calls
rm -rf "$work" && mkdir -p "$work/unpacked"
fail() { echo "FAILED: $*"; exit 1; }
headers=$SINEW_REFERENCE_DIR/fmi2/headers
if [ -f "$headers/fmi2FunctionTypes.h" ]; then
  include=(-I "$headers")
  echo "compiling against the standard's headers in $headers"
else
  include=(-I "$SINEW_SOURCE_DIR/src/fmu" -DSINEW_OWN_FMI2_HEADER)
  echo "no standard headers in $headers: compiling against Sinew's fmi2_api.h"
fi
cc -std=c99 -Wall -Wextra -Wpedantic -Werror "${include[@]}" \
  "$SINEW_SOURCE_DIR/tests/fmu/fmi2_call_order.c" -o "$work/fmi2_call_order" -ldl -lm

"$SINEW_BIN" export-fmu "$SINEW_SOURCE_DIR/models/arm26.osim" -o "$work/arm26.fmu"
(cd "$work/unpacked" && /usr/bin/python3 -m zipfile -e ../arm26.fmu .)
read -r guid states < <(/usr/bin/python3 - "$work/unpacked/modelDescription.xml" <<'PY'
import sys, xml.etree.ElementTree as ET
root = ET.parse(sys.argv[1]).getroot()
print(root.get("guid"), len(root.find("ModelStructure/Derivatives")))
PY
)
[ "$states" = 16 ] || fail "arm26 has 16 states, the description $states"
"$work/fmi2_call_order" "$work/unpacked" arm26 "$guid" "$states"
