#!/usr/bin/env bash
# FMI 2.0 Model Exchange end to end: export arm26 as an FMU, check the archive, unpack and run
# it with the project's importer (sinew-fmi-run, its own Dormand-Prince 5(4) at 1e-10) from a
# folder outside the build tree, and compare with `sinew forward` at 1e-10 at the same 101
# report times: RMS < 1e-4 deg on both joints. Then the failures: a bad resource location, a
# missing model file (the loader's own message, as the C ABI reports it), a changed model (GUID).
set -euo pipefail
source "$(dirname "$0")/test_support.sh"
work=$SINEW_BINARY_DIR/test_tmp/fmu
rm -rf "$work" && mkdir -p "$work/elsewhere"
model=$SINEW_SOURCE_DIR/models/arm26.osim
controls=$SINEW_SOURCE_DIR/tests/data/opensim-core/HEAD/Forward/arm26_StaticOptimization_controls.xml
run=$SINEW_BINARY_DIR/sinew-fmi-run
fail() { echo "FAILED: $*"; exit 1; }

# Export twice: the same bytes (the FMU depends on the model, the options and the version only).
"$SINEW_BIN" export-fmu "$model" --output "$work/arm26_again.fmu" || fail "sinew export-fmu failed"
"$SINEW_BIN" export-fmu "$model" -o "$work/arm26.fmu" || fail "sinew export-fmu -o failed"
cmp "$work/arm26.fmu" "$work/arm26_again.fmu" || fail "two exports of one model differ"
/usr/bin/python3 -m zipfile -t "$work/arm26.fmu" >/dev/null || fail "the FMU is not a valid zip"
listing=$(/usr/bin/python3 -m zipfile -l "$work/arm26.fmu")
for entry in modelDescription.xml binaries/linux64/arm26.so resources/arm26.osim resources/sinew_fmu.cfg; do
  [[ "$listing" == *"$entry"* ]] || fail "FMU lacks $entry"
done

# Unpack and run from a copy outside the build tree.
cp "$work/arm26.fmu" "$work/elsewhere/"
info=$("$run" "$work/elsewhere/arm26.fmu" --workdir "$work/unpacked" --info)
echo "$info"
[[ "$info" == *"16 states, 6 inputs, 16 outputs"* ]] || fail "unexpected description: $info"
so=$work/unpacked/binaries/linux64/arm26.so
deps=$(ldd "$so")
if grep -q "not found" <<<"$deps"; then fail "unresolved libraries: $deps"; fi
if grep -qF "$SINEW_BINARY_DIR" <<<"$deps" || grep -q "libsinew" <<<"$deps"; then
  fail "the FMU binary depends on the build tree: $deps"
fi
exported=$(nm -D --defined-only "$so" | awk '$2 == "T" {print $3}')
[ "$(grep -c '^fmi2' <<<"$exported")" -ge 30 ] || fail "fmi2 functions missing: $exported"
if grep -qv '^fmi2' <<<"$exported"; then fail "the FMU binary exports more than fmi2*"; fi

"$run" "$work/unpacked" --controls "$controls" --tolerance 1e-10 --report-interval 0.01 \
  --out "$work/fmu_states.sto"
"$SINEW_BIN" forward --model "$model" --controls "$controls" --tolerance 1e-10 --quiet \
  --results-dir "$work" --name forward --equilibrate off --report-interval 0.01 --precision 14
cmp_out=$("$SINEW_BIN" compare "$work/fmu_states.sto" "$work/forward_states.sto")
echo "$cmp_out"
rows=$(awk 'NR == 1 {print $1}' <<<"$cmp_out")
[ "$rows" = 101 ] || fail "compared $rows rows, expected 101"
for joint in r_shoulder_elev r_elbow_flex; do
  rms=$(awk -v j="$joint" '$1 == j && $2 == "rms" {print $3}' <<<"$cmp_out")
  [ -n "$rms" ] || fail "$joint not compared"
  awk -v r="$rms" -v j="$joint" 'BEGIN { d = r * 180 / 3.141592653589793;
    printf "%s: RMS %.3g deg (limit 1e-4)\n", j, d; exit !(d < 1e-4) }' || fail "$joint RMS too large"
done

# A resource location without the FMU's files: fmi2Instantiate fails, the logger says why.
if err=$("$run" "$work/unpacked" --resources "file://$work/no/such/resources" --out "$work/x.sto" 2>&1); then
  fail "a bad resource location was accepted"
fi
echo "$err"
[[ "$err" == *"$work/no/such/resources/sinew_fmu.cfg"* ]] || fail "message does not name the file: $err"

# A missing model file: the logger gets the loader's message, the very text of the C ABI.
cp -r "$work/unpacked" "$work/badmodel"
sed -i 's/^model=.*/model=missing.osim/' "$work/badmodel/resources/sinew_fmu.cfg"
if err=$("$run" "$work/badmodel" --out "$work/x.sto" 2>&1); then fail "a missing model was accepted"; fi
echo "$err"
abi=$("$SINEW_BIN" info "$work/badmodel/resources/missing.osim" 2>&1 || true)
abi=${abi#sinew info: }
[ -n "$abi" ] && [[ "$err" == *"[Error] logStatusError: $abi"* ]] || fail "expected the loader's message '$abi'"

# A changed model no longer matches the description's GUID.
cp -r "$work/unpacked" "$work/tampered"
echo "<!-- changed -->" >> "$work/tampered/resources/arm26.osim"
if err=$("$run" "$work/tampered" --out "$work/x.sto" 2>&1); then fail "a changed model was accepted"; fi
echo "$err"
[[ "$err" == *"GUID mismatch"* ]] || fail "no GUID mismatch reported"
echo "FMU tests passed"
