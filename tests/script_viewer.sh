#!/usr/bin/env bash
# `sinew view` in a real browser: the arm26 flexion viewer opened from file:// by headless
# Chromium at two times (?t=), screenshots checked by tests/viewer_check.py against Sinew's own
# kinematics (the C ABI's marker output) and the states file's activations; then --frames.
# Skipped (77) without Chromium or Debian's libjs-three.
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
PYTHONPATH=$src/python /usr/bin/python3 "$src/tests/viewer_check.py" "$tmp" \
  "$src/models/arm26.osim" 0.1 0.5

# --frames: PNGs of the asked size at 10 frames per second over 0.1 s (t = 0, 0.1), and an MP4
# when ffmpeg is installed.
"$SINEW_BIN" forward --model "$src/models/arm26.osim" --final-time 0.1 --report-interval 0.05 \
  --results-dir "$tmp" --name short --quiet
"$SINEW_BIN" view "$tmp/short_states.sto" --model "$src/models/arm26.osim" -o "$tmp/short.html" \
  --three "$three" --frames "$tmp/frames" --fps 10 --width 320 --height 240
/usr/bin/python3 - "$tmp/frames" <<'PY'
import os, struct, sys
d = sys.argv[1]
pngs = sorted(f for f in os.listdir(d) if f.endswith(".png"))
assert pngs == ["frame_00000.png", "frame_00001.png"], pngs
for f in pngs:
    head = open(os.path.join(d, f), "rb").read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n" and struct.unpack(">II", head[16:24]) == (320, 240), f
print("frames:", pngs)
PY
if command -v ffmpeg >/dev/null; then
  [ -s "$tmp/frames/view.mp4" ] || { echo "FAIL: no view.mp4 although ffmpeg is installed"; exit 1; }
fi
echo "script_viewer: all checks passed"
