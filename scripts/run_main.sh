#!/usr/bin/env bash
# Sets up, builds and runs Sinew's main job on the bundled arm26 model: 1 s of elbow flexion
# under bundled excitations (Forward tool, muscle equilibrium at t = 0), then a plot of the
# joint angles. Results go to results/ (or $SINEW_RESULTS).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${SINEW_RESULTS:-$root/results}
"$root/scripts/setup.sh"
SINEW_BUILD_DIR=$root/build "$root/scripts/build.sh"
sinew=$root/build/sinew
mkdir -p "$out"

echo "== arm26 open loop: 1 s elbow flexion (Forward tool, RK-Merson, tolerance 1e-5)"
"$sinew" forward --model "$root/models/arm26.osim" \
  --controls "$root/models/arm26_flexion_controls.xml" --equilibrate on \
  --final-time 1 --tolerance 1e-5 --results-dir "$out" --name arm26_flexion --mot
/usr/bin/python3 "$root/scripts/plot_states.py" "$out/arm26_flexion_joint_angles.png" \
  "$out/arm26_flexion_states.sto" --columns r_shoulder_elev,r_elbow_flex --degrees \
  --title "arm26: 1 s elbow flexion (Sinew forward)"
/usr/bin/python3 "$root/scripts/plot_states.py" "$out/arm26_flexion_activations.png" \
  "$out/arm26_flexion_states.sto" \
  --columns BIClong.activation,BRA.activation,TRIlong.activation --title "arm26 activations"
# The browser viewer (docs/viewing.md), with OpenSim's arm26 bone meshes when the reference
# data is beside the project (same bodies and coordinates as models/arm26.osim).
ref=${SINEW_REFERENCE_DIR:-$root/../shared/reference}
viewer_model=$root/models/arm26.osim
if [ -f "$ref/arm26.osim" ] && [ -d "$ref/Geometry" ]; then viewer_model=$ref/arm26.osim; fi
"$sinew" view "$out/arm26_flexion_states.sto" --model "$viewer_model" \
  -o "$out/arm26_flexion_view.html" || echo "no viewer (see the message above)"
if [ -x "$root/scripts/run_demos.sh" ]; then "$root/scripts/run_demos.sh" "$out"; fi
echo "results in $out"
