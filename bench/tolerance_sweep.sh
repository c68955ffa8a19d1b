#!/bin/bash
# Open-loop arm26 at tolerances around the paper's 1e-3: RMS (deg, shoulder / elbow) from a
# 1e-10 truth for the stub host's variable-step solvers and the forward tool, at each
# tolerance. Shows how much a single tolerance's outcome is a draw (docs/open_loop.md).
# usage: bench/tolerance_sweep.sh [BUILD_DIR] [2x|3x|both]     (default: build both)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$here/build}" && pwd)
forms=${2:-both}
ref=$here/../shared/reference
sinew=$build/sinew
controls=$ref/opensim-core/HEAD/Forward/arm26_StaticOptimization_controls.xml
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

joint_rms() {  # truth file, run file: "shoulder/elbow" RMS in deg
    "$sinew" compare "$1" "$2" | awk '
        $1 ~ /^(r_shoulder_elev|\/jointset\/r_shoulder\/r_shoulder_elev\/value)$/ { s = $3 }
        $1 ~ /^(r_elbow_flex|\/jointset\/r_elbow\/r_elbow_flex\/value)$/ { e = $3 }
        END { printf "%.3f / %.3f", s * 180 / 3.141592653589793, e * 180 / 3.141592653589793 }'
}

sweep() {
    local form=$1 setup model options start
    if [ "$form" = 2x ]; then
        setup=$ref/opensim-core/HEAD/Forward/arm26_Setup_Forward.xml
        model=$ref/opensim-core/HEAD/Forward/arm26.osim
        options=thelen=deprecated
    else
        setup=$ref/opensim41/arm26_SO_tol1e-8.xml
        model=$ref/arm26.osim
        options=
    fi
    "$sinew" forward "$setup" --tolerance 1e-10 ${options:+--load-options "$options"} \
        --results-dir "$work/truth_$form" --precision 17 --quiet
    local truth
    truth=$(ls "$work/truth_$form"/*_states.sto)
    start=$truth  # its first row: the forward tool's start state (equilibrium for 3.x)
    echo "== $form form: RMS from the 1e-10 truth, shoulder / elbow (deg) =="
    printf '%-8s %-16s %-16s %-16s %-16s\n' reltol ode45 ode15s ode113 "forward tool"
    for scale in 0.95 0.97 0.99 1.00 1.01 1.03 1.05; do
        local tol line
        tol=$(awk -v s="$scale" 'BEGIN { printf "%.6g", s * 1e-3 }')
        line=$(printf '%-8s' "$tol")
        for solver in ode45 ode15s ode113; do
            "$sinew" simulate --preset arm26-open-loop --model "$model" --controls "$controls" \
                --initial-states "$start" ${options:+--model-options "$options"} \
                --out "$work/host.sto" --reltol "$tol" --solver "$solver" >/dev/null
            line="$line $(printf '%-16s' "$(joint_rms "$truth" "$work/host.sto")")"
        done
        rm -rf "$work/fwd"
        "$sinew" forward "$setup" --tolerance "$tol" ${options:+--load-options "$options"} \
            --results-dir "$work/fwd" --quiet
        echo "$line $(joint_rms "$truth" "$(ls "$work/fwd"/*_states.sto)")"
    done
}

case $forms in
    2x | 3x) sweep "$forms" ;;
    both) sweep 2x && sweep 3x ;;
    *) echo "usage: $0 [BUILD_DIR] [2x|3x|both]" >&2 && exit 2 ;;
esac
