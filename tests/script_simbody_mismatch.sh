#!/usr/bin/env bash
# The start-up check against a Simbody of the other kind: src/plant/simbody_build.cpp compiled
# here as if the configure step had chosen the opposite of what it chose, run against the
# Simbody of this build, must refuse with a message naming both kinds and the library; compiled
# with the configure step's choice, it must pass.
set -euo pipefail
work=$SINEW_BINARY_DIR/test_tmp/simbody_mismatch
rm -rf "$work" && mkdir -p "$work"
fail() { echo "FAILED: $*"; exit 1; }
mapfile -t compile < "$SINEW_BINARY_DIR/sinew_fmu_syntax_flags.txt"
[ "${#compile[@]}" -ge 3 ] || fail "no compile flags in $SINEW_BINARY_DIR/sinew_fmu_syntax_flags.txt"
cat > "$work/main.cpp" <<'CPP'
#include <cstdio>
#include <exception>
#include "plant/simbody_build.h"
int main() {
    try {
        sinew::require_matching_simbody();
        std::puts("accepted");
        return 0;
    } catch (const std::exception &e) {
        std::printf("refused: %s\n", e.what());
        return 3;
    }
}
CPP
chosen=$(cat "$SINEW_BINARY_DIR/sinew_simbody_ndebug.txt")  # written by the configure step
[[ "$chosen" == [01] ]] || fail "the configure step's choice is '$chosen', not 0 or 1"
for choice in "$chosen" $((1 - chosen)); do
  "${compile[@]}" -Wno-deprecated-declarations -DSINEW_SIMBODY_NDEBUG="$choice" \
    "$SINEW_SOURCE_DIR/src/plant/simbody_build.cpp" "$work/main.cpp" -o "$work/check_$choice" \
    -lSimTKcommon -ldl
  set +e
  out=$("$work/check_$choice")
  rc=$?
  set -e
  echo "compiled for NDEBUG=$choice: $out"
  if [ "$choice" = "$chosen" ]; then
    [ $rc = 0 ] && [ "$out" = accepted ] || fail "the configure step's own choice was refused"
  else
    [ $rc = 3 ] || fail "a Simbody of the other kind was accepted"
    [[ "$out" == *"SimTKcommon"* && "$out" == *"Rebuild Sinew"* ]] || fail "unclear message: $out"
  fi
done
