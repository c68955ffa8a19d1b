#!/usr/bin/env bash
# The FMU binary against the FMI standard's own headers ($SINEW_REFERENCE_DIR/fmi2/headers):
# src/fmu/fmu2.cpp compiles (syntax only) with the standard's fmi2Functions.h in place of
# Sinew's fmi2_api.h, so every exported definition must match the standard's declaration (a
# wrong one is shown to fail); and the binary's dynamic symbols are exactly the standard's
# common and Model Exchange functions (no Co-Simulation, nothing else).
set -euo pipefail
source "$(dirname "$0")/test_support.sh"
headers=$SINEW_REFERENCE_DIR/fmi2/headers
if [ ! -f "$headers/fmi2Functions.h" ]; then
  echo "needs the FMI 2.0 headers in $headers (the reference collection); skipped"
  exit 77
fi
work=$SINEW_BINARY_DIR/test_tmp/fmu_headers
rm -rf "$work" && mkdir -p "$work"
fail() { echo "FAILED: $*"; exit 1; }
mapfile -t compile < "$SINEW_BINARY_DIR/sinew_fmu_syntax_flags.txt"
[ "${#compile[@]}" -ge 3 ] || fail "no compile flags in $SINEW_BINARY_DIR/sinew_fmu_syntax_flags.txt"
standard=(-DSINEW_FMI2_STANDARD_HEADERS -I "$headers" -Wno-deprecated-declarations)

"${compile[@]}" "${standard[@]}" -fsyntax-only "$SINEW_SOURCE_DIR/src/fmu/fmu2.cpp" ||
  fail "fmu2.cpp does not compile against the standard's headers"
echo "fmu2.cpp compiles against the standard's fmi2Functions.h"
# The check bites: a definition whose signature differs from the standard's declaration.
cat > "$work/wrong_signature.cpp" <<'CPP'
#include "fmi2Functions.h"
extern "C" fmi2Status fmi2SetTime(fmi2Component, float) { return fmi2OK; }
CPP
if "${compile[@]}" "${standard[@]}" -fsyntax-only "$work/wrong_signature.cpp" 2>/dev/null; then
  fail "a wrong fmi2SetTime signature compiled against the standard's headers"
fi

# The exported names: the standard's common and Model Exchange sections of fmi2Functions.h.
expected=$(awk '/^Functions for FMI2 for Co-Simulation/ {exit}
                $1 == "#define" && $3 ~ /^fmi2FullName\(/ {print $2}' "$headers/fmi2Functions.h" | sort)
[ "$(wc -l <<<"$expected")" -ge 30 ] || fail "could not read the standard's function list"
exported=$(nm -D --defined-only "$SINEW_BINARY_DIR/sinew_fmu.so" | awk '$2 == "T" {print $3}' | sort)
if [ "$expected" != "$exported" ]; then
  diff <(echo "$expected") <(echo "$exported") || true
  fail "the exported symbols (right) differ from the standard's list (left)"
fi
echo "sinew_fmu.so exports exactly the standard's $(wc -l <<<"$expected") common and Model Exchange functions"
