#!/usr/bin/env bash
# `sinew view` in a real browser: the arm26 flexion viewer opened from file:// by headless
# Chromium at two times (?t=), screenshots checked by tests/viewer_check.py against Sinew's own
# kinematics (the C ABI's marker output) and the states file's activations. Skipped (77)
# without Chromium or Debian's libjs-three.
set -euo pipefail
chromium=${SINEW_CHROMIUM:-$(command -v chromium || command -v chromium-browser || true)}
three=${SINEW_THREE_JS:-/usr/share/javascript/three/three.min.js}
[ -n "$chromium" ] || { echo "SKIP: needs chromium (apt-get install chromium)"; exit 77; }
[ -f "$three" ] || { echo "SKIP: needs three.js (apt-get install libjs-three)"; exit 77; }
tmp=$SINEW_BINARY_DIR/test_tmp/viewer
rm -rf "$tmp" && mkdir -p "$tmp"
src=$SINEW_SOURCE_DIR
"$SINEW_BIN" forward --model "$src/models/arm26.osim" \
  --controls "$src/models/arm26_flexion_controls.xml" --equilibrate on --final-time 0.6 \
  --report-interval 0.02 --results-dir "$tmp" --name flexion --quiet
"$SINEW_BIN" view "$tmp/flexion_states.sto" --model "$src/models/arm26.osim" \
  -o "$tmp/view.html" --three "$three"
for t in 0.1 0.5; do
  # One browser run: the screenshot, and the DOM (the page's #status) after the script ran.
  timeout 300 "$chromium" --headless --disable-gpu --no-sandbox --hide-scrollbars \
    --enable-unsafe-swiftshader --enable-logging=stderr --v=0 --window-size=800,600 \
    --user-data-dir="$tmp/profile" --screenshot="$tmp/t$t.png" --dump-dom \
    "file://$tmp/view.html?t=$t&marker=r_radius_styloid" >"$tmp/t$t.dom" 2>"$tmp/t$t.log"
done
export SINEW_LIBRARY=$SINEW_BINARY_DIR/libsinew.so
PYTHONPATH=$src/python exec /usr/bin/python3 "$src/tests/viewer_check.py" "$tmp" \
  "$src/models/arm26.osim" 0.1 0.5
