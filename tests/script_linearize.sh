#!/usr/bin/env bash
# Linearisation from Python and `sinew linearize` (tests/python/test_linearize.py), with the
# system interpreter (Debian's python3-numpy and python3-scipy); then Octave's own `load` of
# the text format when Octave is installed (tests/script_octave.sh needs it anyway).
set -euo pipefail
py=/usr/bin/python3
"$py" -c 'import numpy, scipy' || { echo "need python3-numpy and python3-scipy for $py"; exit 1; }
export SINEW_LIBRARY=$SINEW_BINARY_DIR/libsinew.so
export SINEW_TEST_TMP=$SINEW_BINARY_DIR/test_tmp
[ -f "$SINEW_LIBRARY" ] || { echo "missing $SINEW_LIBRARY"; exit 1; }
if [ "${SINEW_SANITIZED:-0}" = 1 ]; then
  # An ASan-built library inside an uninstrumented interpreter needs the runtime preloaded.
  export LD_PRELOAD=$(gcc -print-file-name=libasan.so)
  export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=0}
fi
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
