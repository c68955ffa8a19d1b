#!/usr/bin/env bash
# `sinew demo pole --seeds A-B`: the statistics it prints are those of its per-seed table (the
# median and 95th percentile recomputed here from NAME_seeds.sto, to the printed 4 decimals),
# each seed's row is the single run of that seed, the table has one row per seed, and bad
# ranges and values are usage errors (exit 2) naming the option. Also `sinew tune pole`'s
# options are checked, without running it (it takes minutes).
set -uo pipefail
out=$SINEW_BINARY_DIR/test_tmp/pole_seeds
rm -rf "$out" && mkdir -p "$out"
failed=0
fail() { echo "FAILED: $*"; failed=$((failed + 1)); }

"$SINEW_BIN" demo pole --seeds 51-54 --jobs 2 --no-plots --out "$out" --name s > "$out/seeds.txt" 2>&1 ||
  fail "--seeds 51-54: exit $? ($(cat "$out/seeds.txt"))"
cat "$out/seeds.txt"
table=$out/s_seeds.sto
[ -f "$table" ] || fail "no $table"
# The rows after endheader and the label line: seed, angle, hand, fell.
rows=$(awk 'f>1{print} /^endheader/{f=1} f==1&&!/^endheader/{f=2}' "$table")
[ "$(echo "$rows" | grep -c .)" -eq 4 ] || fail "expected 4 rows in $table, got: $rows"
angles=$(echo "$rows" | awk '{print $2}' | sort -g | awk '{a[NR]=$1} END {
  n=NR; m=(n%2) ? a[(n+1)/2] : (a[n/2]+a[n/2+1])/2;
  p=0.95*(n-1); lo=int(p); hi=(lo+1<n)?lo+1:lo; q=a[lo+1]+(p-lo)*(a[hi+1]-a[lo+1]);
  printf "median %.4f deg, 95th percentile %.4f deg", m, q}')
hand=$(echo "$rows" | awk '{if ($3>h) h=$3} END {printf "%.4f m", h}')
fell=$(echo "$rows" | awk '{f+=$4} END {printf "%d of %d", f, NR}')
echo "from the table: $angles; hand $hand; fell $fell"
case "$angles" in "median "[0-9]*) ;; *) fail "could not compute the table's statistics" ;; esac
grep -q "$angles" "$out/seeds.txt" || fail "printed statistics differ from the table's: $angles"
grep -q "largest hand excursion from start: $hand" "$out/seeds.txt" || fail "hand: $hand"
grep -q "fell (past 30 deg): $fell" "$out/seeds.txt" || fail "fell: $fell"

# Seed 53's row is the single run of seed 53 (the threads change nothing).
"$SINEW_BIN" demo pole --seed 53 --no-plots --out "$out/single" > "$out/single.txt" 2>&1 || fail "--seed 53"
single=$(sed -n 's/.*largest |pole angle from vertical|  *\([0-9.]*\) deg.*/\1/p' "$out/single.txt")
row=$(echo "$rows" | awk '$1==53{printf "%.4f", $2}')
[ -n "$single" ] && [ "$single" = "$row" ] || fail "seed 53: single run $single deg, table $row deg"

# The printed diagram runs again as it is, from another folder, after the demo has ended: the
# initial states it names are kept under --out.
"$SINEW_BIN" demo pole --seed 53 --print-diagram --out "$out/printed" > "$out/pole_diagram.txt" ||
  fail "--print-diagram"
(cd "$out/printed" && "$SINEW_BIN" simulate "$out/pole_diagram.txt" > "$out/printed_run.txt" 2>&1) ||
  fail "sinew simulate of the printed diagram: $(tail -2 "$out/printed_run.txt")"
grep -q "t = 0 .. 1 with ode45" "$out/printed_run.txt" || fail "the printed diagram did not run 1 s"

expect_usage() {
  local want=$1
  shift
  "$SINEW_BIN" "$@" > "$out/bad.txt" 2>&1
  local rc=$?
  [ "$rc" -eq 2 ] || fail "sinew $*: exit $rc, expected 2"
  grep -q -- "$want" "$out/bad.txt" || fail "sinew $*: no '$want' in: $(head -2 "$out/bad.txt")"
}
expect_usage "--seeds '9-3'" demo pole --seeds 9-3 --no-plots --out "$out"
expect_usage "--seeds 'a-b'" demo pole --seeds a-b --no-plots --out "$out"
expect_usage "--jobs" demo pole --seeds 1-2 --jobs 0 --out "$out"
expect_usage "--controller" demo pole --controller fuzzy --out "$out"
expect_usage "--lqr-gains: needs 17" demo pole --controller lqr --lqr-gains 1,2,3 --out "$out"
expect_usage "--gains: 'x'" demo pole --gains 1,2,3,4,5,6,7,x --out "$out"
expect_usage "overlap" tune pole --tuning-seeds 1-60 --validation-seeds 51-250
expect_usage "tune takes pid or lqr" tune pole --controller off
"$SINEW_BIN" tune pole --help | grep -q -- "--tuning-seeds" || fail "tune --help lacks --tuning-seeds"

[ "$failed" -eq 0 ] && echo "script_pole_seeds: all checks passed"
exit $((failed > 0))
