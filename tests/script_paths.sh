#!/usr/bin/env bash
# Bundled files are found from the program, not the working directory: the preset and the pole
# demo run from a folder outside the source tree, with the build tree's sinew and with an
# installed one (whose defaults must come from <prefix>/share/sinew, its S-function module
# from <prefix>/lib/sinew).
set -euo pipefail
work=$SINEW_BINARY_DIR/test_tmp/paths
rm -rf "$work" && mkdir -p "$work"
elsewhere=$(mktemp -d)
trap 'rm -rf "$elsewhere"' EXIT
fail() { echo "FAILED: $*"; exit 1; }

cd "$elsewhere"
"$SINEW_BIN" simulate --preset arm26-open-loop --tf 0.2 || fail "the preset outside the source tree"
[ -s arm26_open_loop_states.sto ] || fail "the preset wrote no states in the working folder"
"$SINEW_BIN" demo pole --duration 0.1 --no-plots || fail "the pole demo outside the source tree"
[ -s results/pole_states.sto ] || fail "the demo wrote no states in the working folder"

cmake --install "$SINEW_BINARY_DIR" --prefix "$work/prefix" > /dev/null
installed=$work/prefix/bin/sinew
[ -f "$work/prefix/share/sinew/models/arm26.osim" ] || fail "models/ not installed to share/sinew"
preset=$("$installed" simulate --print-preset arm26-open-loop)
[[ "$preset" == *"model_file=\"$work/prefix/share/sinew/models/arm26.osim\""* ]] ||
  fail "the installed sinew does not take its model from share/sinew: $preset"
rm -f arm26_open_loop_states.sto
# The installed S-function module, not the build tree's (the dynamic loader names what it opens).
LD_DEBUG=files "$installed" simulate --preset arm26-open-loop --tf 0.2 2> "$work/loader.txt" ||
  { tail -n 5 "$work/loader.txt"; fail "the installed preset"; }
[ -s arm26_open_loop_states.sto ] || fail "the installed preset wrote no states"
grep -q "file=$work/prefix/lib[^ ]*/sinew/sinew_sfun.so" "$work/loader.txt" ||
  fail "the installed sinew did not load the installed sinew_sfun.so"
"$installed" demo pole --duration 0.05 --out installed_demo || fail "the installed pole demo"
[ -s installed_demo/pole_pole_angle.png ] || fail "the installed demo drew no plot (share/sinew/scripts)"
echo "paths: preset and demo ran from $elsewhere; installed defaults from share/sinew"
