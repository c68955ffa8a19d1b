#!/usr/bin/env bash
# Linearisation from Python and `sinew linearize` (tests/python/test_linearize.py), with the
# system interpreter (Debian's python3-numpy and python3-scipy); then Octave's own `load` of
# the text format when Octave is installed (tests/script_octave.sh needs it anyway).
set -euo pipefail
. "$SINEW_SOURCE_DIR/tests/test_support.sh"
use_system_python_with_libsinew
cd "$SINEW_SOURCE_DIR/tests/python"
"$py" -m unittest -v test_linearize
if command -v octave > /dev/null; then
  unset LD_PRELOAD
  dir=$SINEW_TEST_TMP/linearize
  octave --no-gui --norc --quiet --eval "
    load('$dir/lin.txt');
    assert(size(A), [2 2]); assert(size(B), [2 6]); assert(A(1, :), [0 1]);
    names = cellstr(state_names); assert(names{2}, 'theta_u');
    disp('octave: load lin.txt gives A, B, C, D and the names')"
fi
