#!/usr/bin/env bash
# `sinew sweep` (docs/sweeps.md): 40 pole-demo runs (seeds) give the same table with 1 worker
# thread, 2 threads and `mpirun -np 3 --oversubscribe` (wall_time aside, the one column a clock
# makes); a killed MPI worker is reported and --resume completes the table to the serial one;
# a spec with an unknown parameter, a bad value or an unknown metric fails before any run,
# naming it; set= model parameters reach forward runs and the S-function of a diagram; rms:
# against a reference; the Python reader and plot.
set -euo pipefail
sinew=${SINEW_BIN:?}
dir=$SINEW_BINARY_DIR/test_tmp/script_sweep
rm -rf "$dir"
mkdir -p "$dir"
cd "$dir"
# The ranks killed below cannot remove their temporary files: keep them in this folder.
export TMPDIR=$dir
# Open MPI refuses root unless told; CI runs as root.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fail() { echo "FAIL: $*"; exit 1; }

cat > seeds.json <<'EOF'
{
  // 40 short pole-balance runs, one per push seed
  "kind": "pole",
  "fixed": {"duration": 0.1, "amplitude": 40},
  "vary": {"seed": {"range": [1, 40]}},
  "metrics": ["max_pole_angle", "max_hand_excursion", "final:r_elbow_flex", "evaluations",
              "wall_time"]
}
EOF
# The table without its wall_time column (the 7th).
without_clock() { cut -d, -f1-6,8- "$1"; }

"$sinew" sweep seeds.json --workers 1 --output one.csv --quiet
"$sinew" sweep seeds.json --workers 2 --output two.csv --quiet
[ "$(head -1 one.csv)" = "run,seed,max_pole_angle,max_hand_excursion,final:r_elbow_flex,evaluations,wall_time,status,message" ] ||
  fail "header: $(head -1 one.csv)"
[ "$(($(wc -l < one.csv) - 1))" -eq 40 ] || fail "one.csv has $(wc -l < one.csv) lines, not 41"
[ "$(cut -d, -f8 one.csv | grep -c '^ok$')" -eq 40 ] || fail "not every run is ok: $(cut -d, -f8 one.csv | sort | uniq -c)"
# Rows sorted by run, and the seeds matter: 40 different largest pole angles.
[ "$(tail -n +2 one.csv | cut -d, -f1 | tr '\n' ' ')" = "$(seq 0 39 | tr '\n' ' ')" ] || fail "rows not in run order"
[ "$(tail -n +2 one.csv | cut -d, -f3 | sort -u | wc -l)" -eq 40 ] || fail "the seeds gave equal pole angles"
cmp <(without_clock one.csv) <(without_clock two.csv) || fail "2 threads differ from 1"
echo "1 and 2 worker threads: identical tables (40 rows, 6 compared columns, bit for bit)"

mpi=0
if command -v mpirun > /dev/null && [ -x "$(dirname "$sinew")/sinew-sweep-mpi" ]; then
  mpi=1
  mpirun -np 3 --oversubscribe "$sinew" sweep seeds.json --output mpi.csv --quiet
  cmp <(without_clock one.csv) <(without_clock mpi.csv) || fail "mpirun -np 3 differs from 1 thread"
  echo "mpirun -np 3 --oversubscribe: identical to 1 thread"
fi

# ---- bad specs fail before any run, naming what is wrong ----
bad() {  # bad NAME EXPECTED_TEXT SPEC_JSON
  echo "$3" > "$1.json"
  local code=0
  "$sinew" sweep "$1.json" --output "$1.csv" 2> "$1.err" || code=$?
  [ "$code" -eq 1 ] || fail "$1: exit $code, not 1"
  grep -qF -- "$2" "$1.err" || fail "$1: the message lacks '$2': $(cat "$1.err")"
  [ ! -e "$1.csv" ] || fail "$1: a table was written, so runs were made"
  echo "$1: $(head -1 "$1.err")"
}
bad unknown_parameter "unknown parameter 'seeed'" \
  '{"kind": "pole", "vary": {"seeed": [1, 2]}, "metrics": ["max_pole_angle"]}'
bad bad_value "parameter 'duration' value '-0.5' is out of range" \
  '{"kind": "pole", "vary": {"duration": [0.1, -0.5]}, "metrics": ["max_pole_angle"]}'
bad bad_word "parameter 'solver' value 'ode99'" \
  '{"kind": "pole", "fixed": {"solver": "ode99"}, "metrics": ["max_pole_angle"]}'
bad unknown_metric "unknown metric 'max_pole_angel'" \
  '{"kind": "pole", "vary": {"seed": [1, 2]}, "metrics": ["max_pole_angel"]}'
bad unknown_column "no column 'r_elbow_flx'" \
  '{"kind": "pole", "vary": {"seed": [1, 2]}, "metrics": ["final:r_elbow_flx"]}'
bad unknown_model_parameter "no force, coordinate or body 'BIClonx'" \
  '{"kind": "pole", "vary": {"set:BIClonx.max_isometric_force": [500]}, "metrics": ["max_pole_angle"]}'
bad bad_model_value "max_isometric_force" \
  '{"kind": "pole", "vary": {"set:BIClong.max_isometric_force": [500, -1]}, "metrics": ["max_pole_angle"]}'

# ---- model parameters (set=) in forward runs: a stronger biceps flexes the elbow further ----
cat > forward.json <<EOF
{
  "kind": "forward",
  "model": "$SINEW_SOURCE_DIR/models/arm26.osim",
  "fixed": {"final_time": 0.1, "controls": "$SINEW_SOURCE_DIR/models/arm26_flexion_controls.xml"},
  "vary": {"set:BIClong.max_isometric_force": [400, 800]},
  "metrics": ["final:r_elbow_flex", "evaluations"]
}
EOF
"$sinew" sweep forward.json --quiet --sto-dir forward_runs
[ -f forward_runs/run_000001_states.sto ] || fail "no per-run .sto with --sto-dir"
awk -F, 'NR == 2 { weak = $3 } NR == 3 { strong = $3 }
  END { if (!(strong > weak)) { print "FAIL: elbow " weak " (400 N) vs " strong " (800 N)"; exit 1 }
        print "forward, set=BIClong.max_isometric_force 400 -> 800 N: elbow at 0.1 s " weak " -> " strong " rad" }' forward.csv

# rms: against a reference table: run 1's own states (8 decimals) give ~0 for run 1, more for run 0.
sed -e 's|"metrics": \[.*\]|"reference": "forward_runs/run_000001_states.sto", "metrics": ["rms:r_elbow_flex"]|' \
  forward.json > forward_rms.json
"$sinew" sweep forward_rms.json --quiet
awk -F, 'NR == 2 { other = $3 } NR == 3 { own = $3 }
  END { if (!(own < 1e-7 && other > 1e-3)) { print "FAIL: rms " other " and " own; exit 1 }
        print "rms:r_elbow_flex against run 1: " other " rad (run 0), " own " (run 1)" }' forward_rms.csv

# ---- a stub-host diagram with ${NAME} placeholders; set= through the S-function's model_options ----
cat > arm.txt <<EOF
name arm
time 0 0.1
solver ode45 reltol=\${reltol}
block controls controlset file=$SINEW_SOURCE_DIR/models/arm26_flexion_controls.xml for=arm
block arm sfunction model_file=$SINEW_SOURCE_DIR/models/arm26.osim model_options="set=BIClong.max_isometric_force=\${fmax}"
block states log
connect controls -> arm
connect arm -> states
EOF
echo '{"kind": "diagram", "diagram": "arm.txt", "fixed": {"reltol": 1e-4}, "vary": {"fmax": [400, 800]},
       "metrics": ["final:states.r_elbow_flex", "evaluations"]}' > diagram.json
"$sinew" sweep diagram.json --quiet
awk -F, 'NR == 2 { weak = $3 } NR == 3 { strong = $3 }
  END { if (!(strong > weak)) { print "FAIL: diagram elbow " weak " vs " strong; exit 1 }
        print "diagram, S-function model_options set=BIClong.max_isometric_force 400 -> 800 N: elbow " weak " -> " strong " rad" }' diagram.csv
bad diagram_unknown_parameter 'has no ${gain}' \
  '{"kind": "diagram", "diagram": "arm.txt", "fixed": {"reltol": 1e-4, "fmax": 500}, "vary": {"gain": [1]}, "metrics": ["evaluations"]}'

# ---- Python: the table as a structured array, and a PNG ----
if /usr/bin/python3 -c 'import numpy, matplotlib' 2> /dev/null; then
  PYTHONPATH=$SINEW_SOURCE_DIR/python /usr/bin/python3 - one.csv <<'EOF'
import sys
import numpy as np
import sinew
t = sinew.read_sweep(sys.argv[1])
assert len(t) == 40 and t["run"].dtype == np.int64, t.dtype
assert t["max_pole_angle"].dtype == np.float64 and np.all(t["max_pole_angle"] > 0)
assert list(t["seed"]) == list(range(1, 41)) and set(t["status"]) == {"ok"}
for png, against in (("angles.png", None), ("angle_vs_seed.png", "seed")):
    sinew.plot_sweep(t, "max_pole_angle", against=against, png=png)
    with open(png, "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n", png
print("python: read_sweep %d rows, largest pole angle %.3f deg; wrote 2 PNGs"
      % (len(t), t["max_pole_angle"].max()))
EOF
fi

# ---- a worker killed mid-sweep: reported, and --resume completes the table ----
if [ "$mpi" = 1 ]; then
  sed -e 's/"duration": 0.1/"duration": 0.4/' seeds.json > long.json
  "$sinew" sweep long.json --workers 2 --output long_serial.csv --quiet
  mpirun -np 3 --oversubscribe "$sinew" sweep long.json --output long.csv > mpi.out 2>&1 &
  launcher=$!
  # Rank 2 is a child of mpirun whose environment says so.
  victim=""
  for _ in $(seq 1 600); do
    rows=0
    [ -f long.csv ] && rows=$(($(wc -l < long.csv) - 1))
    if [ "$rows" -ge 3 ]; then
      for p in $(ps -o pid= --ppid "$launcher"); do
        grep -qxz 'OMPI_COMM_WORLD_RANK=2' "/proc/$p/environ" 2> /dev/null && victim=$p
      done
      [ -n "$victim" ] && break
    fi
    sleep 0.1
  done
  [ -n "$victim" ] || { kill "$launcher" 2> /dev/null || true; fail "no rank 2 found to kill"; }
  kill -9 "$victim"
  code=0
  wait "$launcher" || code=$?
  [ "$code" -ne 0 ] || fail "mpirun exited 0 after a worker was killed"
  # mpirun names the rank that died.
  grep -q "rank 2 .*signal 9" mpi.out || fail "mpirun did not report the killed rank: $(cat mpi.out)"
  kept=$(($(wc -l < long.csv) - 1))
  [ "$kept" -lt 40 ] || fail "the sweep finished before the kill ($kept rows)"
  echo "worker rank 2 (pid $victim) killed: mpirun exit $code, $kept of 40 rows kept"
  "$sinew" sweep long.json --output long.csv --resume --workers 2 --quiet
  cmp <(without_clock long_serial.csv) <(without_clock long.csv) || fail "--resume's table differs from a serial run's"
  echo "--resume made the missing $((40 - kept)) runs: the table equals the serial one"
fi
echo "sweep OK"
