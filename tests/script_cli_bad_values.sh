#!/usr/bin/env bash
# Bad command-line and setup-file values are refused before any Simbody call, with the option's
# name and its allowed range; none aborts (exit 1 or 2, never a signal).
set -uo pipefail
out=$SINEW_BINARY_DIR/test_tmp/cli_bad_values
rm -rf "$out" && mkdir -p "$out"
model=$SINEW_SOURCE_DIR/models/arm26.osim
controls=$SINEW_SOURCE_DIR/models/arm26_flexion_controls.xml
failed=0 passed=0

# expect CODE "TEXT" ARGS...: runs sinew ARGS, wants exit CODE and TEXT (fixed string) in stderr.
expect() {
  local code=$1 text=$2; shift 2
  "$SINEW_BIN" "$@" > "$out/stdout.txt" 2> "$out/stderr.txt"
  local rc=$?
  if [ "$rc" -ne "$code" ] || { [ -n "$text" ] && ! grep -qF -- "$text" "$out/stderr.txt"; }; then
    echo "FAILED: sinew $* -> exit $rc (want $code), stderr:"; sed 's/^/    /' "$out/stderr.txt"
    echo "    (wanted: $text)"; failed=$((failed + 1))
  else
    passed=$((passed + 1))
  fi
}
fwd=(forward --model "$model" --results-dir "$out" --quiet)

# Command-line values (usage errors: exit 2 with the usage).
expect 2 "--equilibrate banana: must be one of on, off" "${fwd[@]}" --equilibrate banana
expect 2 "--report-interval -1: out of range (allowed: a number >= 0)" "${fwd[@]}" --report-interval -1
expect 2 "--max-steps 0: out of range (allowed: a whole number from 1 to" "${fwd[@]}" --max-steps 0
expect 2 "--max-steps 2.5: must be a whole number" "${fwd[@]}" --max-steps 2.5
expect 2 "--precision 0: out of range (allowed: a whole number from 1 to 20)" "${fwd[@]}" --precision 0
expect 2 "--max-step 0: out of range (allowed: a number > 0)" "${fwd[@]}" --max-step 0
expect 2 "--min-step 0: out of range (allowed: a number > 0)" "${fwd[@]}" --min-step 0
expect 2 "--tolerance -1e-5: out of range (allowed: a number > 0 and <= 1)" "${fwd[@]}" --tolerance -1e-5
expect 2 "--tolerance nan: must be a finite number" "${fwd[@]}" --tolerance nan
expect 2 "--tolerance inf: must be a finite number" "${fwd[@]}" --tolerance inf
expect 2 "--final-time soon: not a number" "${fwd[@]}" --final-time soon
expect 2 "--integrator euler: must be one of rk-merson, rk-feldberg, rk3, cvode-bdf, cvode-adams, simbody-rk-merson" \
  "${fwd[@]}" --integrator euler
expect 2 "unknown option --max-stp (did you mean --max-step?)" "${fwd[@]}" --max-stp 3
expect 2 "unknown option --tolerence (did you mean --tolerance?)" "${fwd[@]}" --tolerence 1e-6
expect 2 "--tolerance needs a value" "${fwd[@]}" --tolerance
expect 2 "--quiet takes no value" "${fwd[@]}" --quiet=yes
expect 2 "no model (give a setup file or --model)" forward --quiet
expect 2 "usage: sinew forward" forward --quiet
expect 2 "analyze: --activation 1.5: out of range (allowed: a number from 0 to 1)" \
  analyze "$model" x.sto --activation 1.5
expect 2 "expected MODEL MOTION.sto, got 1 argument(s)" analyze "$model"
expect 2 "unknown option -x (options start with --)" info -x
expect 2 "unknown command 'forwrd' (did you mean forward?)" forwrd
expect 2 "--tf soon: must be a finite number" simulate --preset arm26-open-loop --tf soon
expect 2 "sinew simulate: unknown option --bogus" simulate --bogus x
expect 2 "sinew export-fmu: unknown option --bogus" export-fmu "$model" --bogus
expect 2 "sinew demo: unknown option --bogus" demo pole --bogus
# Values that pass each flag's own range but not together: exit 1, named.
expect 1 "final_time (--final-time) = 0.5: must be after initial_time (1" \
  "${fwd[@]}" --initial-time 1 --final-time 0.5
expect 1 "minimum_integrator_step_size (--min-step) = 0.5 is above maximum_integrator_step_size (--max-step) = 0.1" \
  "${fwd[@]}" --max-step 0.1 --min-step 0.5
expect 1 "report interval (--report-interval) = 1e-09: must be 0 (every step) or at least 1e-06 (at most 1e+06 rows)" \
  "${fwd[@]}" --report-interval 1e-9
expect 2 "--fixed-step: only with --solver ode4" demo pole --fixed-step 0.002 --no-plots --out "$out"
# A model that fails to load is reported at once, whatever the controls path is (here a pipe
# nobody writes to: it is not read beside the model, as a regular file is).
mkfifo "$out/pipe.xml"
printf '<bad' > "$out/bad.osim"
if timeout 30 "$SINEW_BIN" forward --model "$out/bad.osim" --controls "$out/pipe.xml" --quiet \
    > /dev/null 2> "$out/stderr.txt" || [ $? -ne 124 ]; then
  if grep -qF "bad.osim:1: not a readable XML document" "$out/stderr.txt"; then
    passed=$((passed + 1))
  else
    echo "FAILED: a bad model with a pipe for controls:"; sed 's/^/    /' "$out/stderr.txt"
    failed=$((failed + 1))
  fi
else
  echo "FAILED: a bad model with a pipe for controls waited for the pipe"; failed=$((failed + 1))
fi
expect 2 "--pose needs 2 values (coordinates in model order), got 3" static-opt "$model" --pose 1,2,3
expect 2 "--pose: 'x' is not a finite number" static-opt "$model" --pose 1,x
# A misspelled column in an initial states file: one warning naming it, the run goes on.
printf 'init\nversion=1\nnRows=1\nnColumns=3\ninDegrees=no\nendheader\ntime\tr_shoulder_elev\tr_elbow_flx\n0\t0.1\t0.5\n' > "$out/init.sto"
expect 0 "init.sto: column 'r_elbow_flx' names no state of the model (closest: r_elbow_flex" \
  "${fwd[@]}" --final-time 0.01 --states "$out/init.sto"
# Values from a setup file: the setup reader refuses some with file:line; the rest are checked
# after merging the setup with the flags.
setup() {  # setup NAME PROPERTY VALUE: a ForwardTool setup with one property set
  cat > "$out/$1.xml" <<XML
<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <ForwardTool name="$1">
    <model_file>$model</model_file>
    <results_directory>$out</results_directory>
    <final_time>0.01</final_time>
    <$2>$3</$2>
  </ForwardTool>
</OpenSimDocument>
XML
  echo "$out/$1.xml"
}
expect 1 "maxstep.xml:7: <maximum_integrator_step_size> of ForwardTool 'maxstep' must be > 0, got 0" \
  forward "$(setup maxstep maximum_integrator_step_size 0)" --quiet
expect 1 "minimum_integrator_step_size (--min-step) = 0: must be > 0" \
  forward "$(setup minstep minimum_integrator_step_size 0)" --quiet
expect 1 "maxsteps.xml:7: <maximum_number_of_integrator_steps> of ForwardTool 'maxsteps' must be >= 1" \
  forward "$(setup maxsteps maximum_number_of_integrator_steps 0)" --quiet
expect 1 "output_precision (--precision) = 0: must be from 1 to 20" \
  forward "$(setup precision output_precision 0)" --quiet
expect 1 "minabovemax.xml:7: <minimum_integrator_step_size> of ForwardTool 'minabovemax' must be in" \
  forward "$(setup minabovemax minimum_integrator_step_size 2)" --quiet
# A flag mends the setup's bad value: the merged options are what is checked.
expect 0 "" forward "$(setup mended minimum_integrator_step_size 0)" --min-step 1e-6 --quiet

# A results folder that cannot be made, a solver setting refused before any file is opened,
# an input named in the wrong case.
touch "$out/afile"
expect 1 "results folder (--results-dir, <results_directory>) '$out/afile': cannot create the folder" \
  forward --model "$model" --results-dir "$out/afile" --quiet
expect 1 "solver: reltol must be > 0, got 0" simulate --preset arm26-open-loop --reltol 0 \
  --out "$out/reltol0.sto"
if [ -e "$out/reltol0.partial.sto" ]; then
  echo "FAILED: a refused solver setting left $out/reltol0.partial.sto"; failed=$((failed + 1))
fi
expect 0 "" forward --model "$model" --final-time 0.01 --results-dir "$out" --name point --quiet
expect 2 "--inputs: the model has no input 'BICLONG' (did you mean BIClong?)" \
  linearize "$model" --states "$out/point_states.sto" --inputs BICLONG=0.2 -o "$out/lin.txt"

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ] && [ "$passed" -ge 15 ]
