#!/bin/bash
# `sinew sweep` on this machine: RUNS pole-demo runs (seeds 1..RUNS, DURATION s each) with 1
# and with 2 worker threads: runs per second, the speed-up, the peak memory of each process, and
# whether the two tables agree (wall_time aside), and the CPU the process got (on a machine
# busy with other jobs 2 threads may get no more than 1: the speed-up then measures the load).
# docs/sweeps.md quotes its figures.
# usage: bench/bench_sweep.sh [BUILD_DIR] [RUNS] [DURATION]     (default: build 200 0.5)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$here/build}" && pwd)
runs=${2:-200}
duration=${3:-0.5}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat > "$work/seeds.json" <<JSON
{"kind": "pole", "fixed": {"duration": $duration}, "vary": {"seed": {"range": [1, $runs]}},
 "metrics": ["max_pole_angle", "max_hand_excursion", "evaluations", "wall_time"]}
JSON
rate() {  # workers -> "runs/s peak_MiB cpu%"
    local start end cpu
    start=$(date +%s.%N)
    # bash's time: %P is the CPU time over the wall time, in percent (200: two cores busy).
    cpu=$( { TIMEFORMAT=%P; time "$build/sinew" sweep "$work/seeds.json" --workers "$1" \
             --output "$work/w$1.csv" 2> "$work/w$1.err"; } 2>&1)
    end=$(date +%s.%N)
    awk -v n="$runs" -v s="$start" -v e="$end" -v c="$cpu" '/peak memory/ { m = $(NF - 1) }
        END { printf "%.3f %s %s\n", n / (e - s), m, c }' "$work/w$1.err"
}
read -r one mem1 cpu1 < <(rate 1)
read -r two mem2 cpu2 < <(rate 2)
same=yes
cmp -s <(cut -d, -f1-5,7- "$work/w1.csv") <(cut -d, -f1-5,7- "$work/w2.csv") || same=NO
echo "pole-demo sweep: $runs runs of $duration s, $(nproc) cores, load average $(cut -d' ' -f1 /proc/loadavg)"
printf "  1 worker : %7.2f runs/s, peak memory %s MiB, CPU %s %%\n" "$one" "$mem1" "$cpu1"
printf "  2 workers: %7.2f runs/s, peak memory %s MiB, CPU %s %%\n" "$two" "$mem2" "$cpu2"
awk -v a="$one" -v b="$two" 'BEGIN { printf "  speed-up %.2fx (target >= 1.8x on an idle 2-core machine)\n", b / a }'
echo "  tables identical (wall_time aside): $same"
