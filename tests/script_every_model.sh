#!/usr/bin/env bash
# Every model of the reference collection ($SINEW_REFERENCE_DIR/models/*.osim, arm26.osim) and
# of models/: each in its own child process, `sinew forward` with zero excitations, muscles
# equilibrated, over 0.5 s. Fails on any signal (a Simbody assertion aborts), on a timeout, on a
# non-finite state or a run that stops short of 0.5 s. Models refused for an element type that
# is not supported yet are listed below with the message they must give; one that starts to run
# fails the test until it is taken off the list. wrist.osim (massless bodies, a kinematics
# model): its skeleton is refused by forward with the massless bodies named, and `analyze`
# works on it once it loads. Exit 77 (skipped) without the reference folder.
set -u
source "$(dirname "$0")/test_support.sh"
bin=${SINEW_BIN:?}
src=${SINEW_SOURCE_DIR:?}
ref=${SINEW_REFERENCE_DIR:-$src/../shared/reference}
if [ ! -d "$ref/models" ]; then
  echo "script_every_model: needs the reference models in $ref/models (SINEW_REFERENCE_DIR)"
  exit 77
fi
work=$(mktemp -d "${TMPDIR:-/tmp}/sinew_every_model.XXXXXX")
trap 'rm -rf "$work"' EXIT

# model file name -> the refusal it gives, and the load options that run it anyway ("" when
# nothing can: wrist's bodies are massless, a model for kinematics).
declare -A refused=(
  [ToyLandingModel.osim]="ToyReflexController 'Reflexes': this controller type is not supported (PrescribedController is); load with controllers=off"
  [wrist.osim]="the mass matrix is singular: no mass resists coordinate(s) elbow_flexion"
)
declare -A runs_with=(
  [ToyLandingModel.osim]="controllers=off"
  [wrist.osim]=""
)

failures=0
fail() {
  echo "FAIL $*"
  failures=$((failures + 1))
}

# run NAME ARGS...: the command in a child process; sets rc and out.
run() {
  local name=$1
  shift
  timeout 300 "$@" >"$work/$name.log" 2>&1
  rc=$?
  out=$(cat "$work/$name.log")
}

# signalled NAME: true (and a failure recorded) when the child died of a signal or timed out.
signalled() {
  if [ "$rc" -eq 124 ]; then
    fail "$1: timed out"
    return 0
  fi
  if [ "$rc" -ge 128 ]; then
    fail "$1: killed by signal $((rc - 128)): $(tail -2 "$work/$1.log")"
    return 0
  fi
  return 1
}

# The states file ends at 0.5 s and every value is finite.
check_states() {
  local name=$1 file=$2
  awk -v name="$name" '
    /^endheader/ { body = 1; next }
    body && NR > 0 && $1 != "time" {
      rows++; last = $1
      for (i = 1; i <= NF; i++) if ($i !~ /^-?[0-9.]+([eE][-+]?[0-9]+)?$/) bad = bad " " $i
    }
    END {
      if (rows < 2) { print name ": only " rows " rows"; exit 1 }
      if (last + 0 < 0.5 - 1e-9) { print name ": stopped at t = " last; exit 1 }
      if (bad != "") { print name ": non-finite values:" substr(bad, 1, 200); exit 1 }
      print name ": " rows " rows to t = " last ", all finite"
    }' "$file"
}

# A motion file that holds every coordinate of MODEL at its default value for 0.1 s.
default_motion() {
  local model=$1 file=$2
  "$bin" info "$model" | awk '
    /^states/ { on = 1; next }
    on && /^  / && $1 !~ /_u$/ && $1 !~ /\./ { names[++n] = $1; values[n] = $2 }
    on && !/^  / { on = 0 }
    END {
      printf "motion\nversion=1\nnRows=2\nnColumns=%d\ninDegrees=no\nendheader\ntime", n + 1
      for (i = 1; i <= n; i++) printf "\t%s", names[i]
      for (t = 0; t <= 1; t++) {
        printf "\n%g", t * 0.1
        for (i = 1; i <= n; i++) printf "\t%s", values[i]
      }
      printf "\n"
    }' >"$file"
}

models=("$ref"/models/*.osim "$ref/arm26.osim" "$src"/models/*.osim)
ran=0 refusals=0
for model in "${models[@]}"; do
  base=$(basename "$model")
  case $model in "$ref"/*) name=reference_${base%.osim} ;; *) name=own_${base%.osim} ;; esac
  run "$name" "$bin" forward --model "$model" --final-time 0.5 --equilibrate on \
    --results-dir "$work" --name "$name" --quiet
  signalled "$name" && continue
  if [ -n "${refused[$base]:-}" ]; then
    if [ "$rc" -eq 0 ]; then
      fail "$name: runs now; take it off the expected-refused list in $0"
    elif [[ "$out" != *"${refused[$base]}"* ]]; then
      fail "$name: expected the refusal '${refused[$base]}', got: $out"
    else
      echo "$name: refused as expected (${refused[$base]})"
      refusals=$((refusals + 1))
    fi
    [ -n "${runs_with[$base]}" ] || continue
    run "$name" "$bin" forward --model "$model" --final-time 0.5 --equilibrate on \
      --load-options "${runs_with[$base]}" --results-dir "$work" --name "$name" --quiet
    signalled "$name" && continue
    if [ "$rc" -ne 0 ]; then
      fail "$name (${runs_with[$base]}): forward failed: $out"
      continue
    fi
    echo -n "(${runs_with[$base]}) "
    check_states "$name" "$work/${name}_states.sto" || failures=$((failures + 1))
    ran=$((ran + 1))
    continue
  fi
  if [ "$rc" -ne 0 ]; then
    fail "$name: forward failed: $out"
    continue
  fi
  check_states "$name" "$work/${name}_states.sto" || failures=$((failures + 1))
  ran=$((ran + 1))
done

# wrist.osim: its skeleton (muscles=off) is refused at once, naming the massless bodies.
wrist=$ref/models/wrist.osim
if [ -f "$wrist" ]; then
  run wrist_skeleton "$bin" forward --model "$wrist" --load-options muscles=off \
    --final-time 0.5 --results-dir "$work" --name wrist_skeleton --quiet
  if ! signalled wrist_skeleton; then
    if [ "$rc" -eq 0 ] || [[ "$out" != *"massless bodies 'ulna', 'radius'"* ]]; then
      fail "wrist (muscles=off): forward should refuse naming the massless bodies, got rc $rc: $out"
    else
      echo "wrist (muscles=off): forward refused: ${out:0:160}..."
    fi
  fi
  # It loads (its muscles: Schutte1993Muscle_Deprecated), and analyze works on it.
  run wrist_info "$bin" info "$wrist"
  if ! signalled wrist_info; then
    if [ "$rc" -ne 0 ]; then
      fail "wrist: info failed: $out"
    else
      default_motion "$wrist" "$work/wrist_motion.sto"
      run wrist_analyze "$bin" analyze "$wrist" "$work/wrist_motion.sto" --results-dir "$work" \
        --name wrist
      if ! signalled wrist_analyze; then
        if [ "$rc" -ne 0 ] || [ ! -s "$work/wrist_MuscleAnalysis_Length.sto" ]; then
          fail "wrist: analyze failed or wrote no lengths: $out"
        else
          echo "wrist: analyze wrote $(ls "$work"/wrist_MuscleAnalysis_*.sto | wc -l) files"
        fi
      fi
    fi
  fi
fi

echo "every model: ${#models[@]} files, $ran ran 0.5 s with finite states, $refusals refused as listed, $failures failure(s)"
[ "$ran" -gt 0 ] || fail "no model ran"
[ "$failures" -eq 0 ]
