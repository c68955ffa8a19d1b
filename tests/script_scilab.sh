#!/usr/bin/env bash
# The Scilab/Xcos host end to end: builds libsinew_scicos.so (sfunction/sinew_scicos.c, the
# scicos_block4 computational function over libsinew), then runs scilab-cli headless on
# scripts that build a diagram around the Sinew block (sfunction/sinew_block.sci) and simulate
# it with scicos_simulate(scs_m, "nw"):
#   - open-loop arm26, 1 s, static-optimisation controls, with Dormand-Prince 4(5) (explicit,
#     fixed step 2^-16 s) and with CVODE BDF Newton (rtol = atol = 1e-10); the joint angles at
#     the 129 samples (every 2^-7 s) must match `sinew forward --tolerance 1e-10` to
#     RMS < 1e-4 deg;
#   - a bad model path: the interface function and the simulation both report the C ABI's
#     message (the text `sinew info` prints after its prefix);
#   - the controls policy: a partial .sto control set with excitations outside [0, 1] runs
#     with one warning naming the missing input and one naming the clamped ones;
#     controls=strict refuses it.
# Scilab 6.1.1 can hang while exiting after simulations (a double free in its own shutdown):
# each run is under `timeout`, and a run that times out is accepted only when its result file
# ends with the "# complete" line its script writes last; the results are checked here.
# Needs scilab-cli and scilab-full-bin (Xcos' simulator libraries) and scilab-include; without
# them the test says so and exits 77, CTest's SKIPPED (set SINEW_REQUIRE_SCILAB=1 to fail
# instead). The controls come from tests/data/, which mirrors the reference collection's layout.
set -euo pipefail
skip() {
  echo "SKIPPED script_scilab: $*"
  if [ "${SINEW_REQUIRE_SCILAB:-0}" = 1 ]; then exit 1; fi
  exit 77
}
command -v scilab-cli > /dev/null || skip "scilab-cli not found (apt-get install scilab-cli scilab-full-bin)"
[ -f /usr/include/scilab/scicos_block4.h ] || skip "scicos_block4.h not found (apt-get install scilab-include)"
ls /usr/lib/scilab/libsciscicos.so* > /dev/null 2>&1 || skip "Xcos simulator library not found (apt-get install scilab-full-bin)"
if [ "${SINEW_SANITIZED:-0}" = 1 ]; then skip "not run with a sanitized libsinew (Scilab is uninstrumented)"; fi

tmp=$SINEW_BINARY_DIR/test_tmp/scilab
mkdir -p "$tmp"
rm -f "$tmp"/*.txt
"$SINEW_SOURCE_DIR/sfunction/make_sinew_scicos.sh" "$SINEW_BINARY_DIR" "$tmp"
SINEW_REFERENCE_DIR=$SINEW_SOURCE_DIR/tests/data
export SINEW_SOURCE_DIR SINEW_REFERENCE_DIR SINEW_SCICOS_DIR=$tmp
controls=$SINEW_REFERENCE_DIR/opensim-core/HEAD/Forward/arm26_StaticOptimization_controls.xml
"$SINEW_BIN" forward --model "$SINEW_SOURCE_DIR/models/arm26.osim" --controls "$controls" \
  --tolerance 1e-10 --results-dir "$tmp" --name forward --quiet --equilibrate off \
  --report-interval 0.0078125 --precision 14

# Runs a Scilab script under a time limit; accepts a hang at exit when $result is complete.
run_scilab() {
  local script=$1 result=$2 limit=$3 rc=0
  timeout -k 10 "$limit" scilab-cli -nb -f "$script" > "$result.log" 2>&1 || rc=$?
  cat "$result.log"
  if [ ! -f "$result" ] || [ "$(tail -n 1 "$result")" != "# complete" ]; then
    echo "FAIL: $script (exit $rc) wrote no complete $result"
    return 1
  fi
  if [ $rc -eq 124 ] || [ $rc -eq 137 ]; then
    echo "note: scilab-cli did not exit after writing $result (Scilab 6.1.1 exit hang); ended by timeout"
  elif [ $rc -ne 0 ]; then
    echo "FAIL: $script exited with $rc"
    return 1
  fi
}

failed=0
for run in "5 2^-16 1e-10 dopri5" "1 0 1e-10 cvode_bdf"; do
  set -- $run
  result=$tmp/arm26_$4.txt
  echo "== arm26 open loop, $4 (solver $1, step $2, tol $3)"
  if SINEW_SOLVER=$1 SINEW_STEP=$2 SINEW_TOL=$3 SINEW_RESULT=$result \
      run_scilab "$SINEW_SOURCE_DIR/tests/scilab/arm26_open_loop.sce" "$result" 600; then
    head -n 1 "$result"
    awk -v LIMIT_DEG=1e-4 -v MIN_ROWS=129 -f "$SINEW_SOURCE_DIR/tests/scilab/compare_joints.awk" \
      "$tmp/forward_states.sto" "$result" || { echo "FAIL: $4 does not match sinew forward"; failed=1; }
    # The run went somewhere: the elbow flexes by tens of degrees (> 40 deg at 1 s).
    awk '!/^#/ && NF >= 3 { t = $1; e = $3 } END { d = e * 45 / atan2(1, 1); printf "elbow at t = %g: %.4f deg\n", t, d; exit !(t > 0.999 && d > 40) }' "$result" \
      || { echo "FAIL: $4 did not reach 1 s with a flexed elbow"; failed=1; }
  else
    failed=1
  fi
done

echo "== bad model path"
missing=$tmp/no/such/model.osim
result=$tmp/bad_model.txt
if SINEW_MISSING=$missing SINEW_RESULT=$result \
    run_scilab "$SINEW_SOURCE_DIR/tests/scilab/bad_model.sce" "$result" 120; then
  cat "$result"
  cli=$("$SINEW_BIN" info "$missing" 2>&1 || true)
  abi=${cli#sinew info: }
  moved=$(sed -n 's/^moved: //p' "$result")
  grep -qF "configure: $abi" "$result" || { echo "FAIL: the interface function's message lacks '$abi'"; failed=1; }
  grep -qF "simulate: " "$result" && grep "^simulate: " "$result" | grep -qF "$moved: cannot open model file" \
    || { echo "FAIL: the simulation's message lacks the ABI's text for $moved"; failed=1; }
  case "$abi" in *"$missing"*) ;; *) echo "FAIL: the CLI message '$cli' names no path"; failed=1 ;; esac
else
  failed=1
fi
echo "== controls policy: a partial .sto set, excitations out of range, controls=strict"
partial=$tmp/partial_controls.sto
printf 'partial\nversion=1\nnRows=2\nnColumns=6\ninDegrees=no\nendheader\n' > "$partial"
printf 'time\tTRIlong\tTRIlat\tTRImed\tBIClong.excitation\tBICshort\n' >> "$partial"
printf '0\t-0.2\t0.1\t0.1\t1.5\t0.1\n1\t-0.2\t0.3\t0.3\t1.5\t0.3\n' >> "$partial"
result=$tmp/controls_policy.txt
if SINEW_CONTROLS=$partial SINEW_RESULT=$result \
    run_scilab "$SINEW_SOURCE_DIR/tests/scilab/controls_policy.sce" "$result" 120; then
  cat "$result"
  missing_warnings=$(grep -c "no control for input BRA; they get 0" "$result.log" || true)
  clamp_warnings=$(grep -c "clamped" "$result.log" || true)
  echo "warnings: $missing_warnings for the missing input, $clamp_warnings for clamping (expected 1 and 1)"
  [ "$missing_warnings" = 1 ] || { echo "FAIL: expected one warning naming BRA"; failed=1; }
  [ "$clamp_warnings" = 1 ] || { echo "FAIL: expected one clamp warning"; failed=1; }
  grep "clamped" "$result.log" | grep -qF ": TRIlong, BIClong (reported once)" \
    || { echo "FAIL: the clamp warning does not name TRIlong, BIClong"; failed=1; }
  grep -q "^lenient: ok$" "$result" || { echo "FAIL: the partial set did not run"; failed=1; }
  grep "^strict: " "$result" | grep -qF "no control for input BRA (options controls=strict)" \
    || { echo "FAIL: controls=strict did not refuse the partial set"; failed=1; }
else
  failed=1
fi

[ $failed -eq 0 ] && echo "PASS script_scilab"
exit $failed
