#!/usr/bin/env bash
# The Python host (python/sinew over libsinew.so) end to end, with the system interpreter:
# Debian's python3-numpy and python3-scipy install into /usr/bin/python3, and a python3 earlier
# on PATH (pyenv, a venv) may not see them. Without the reference collection the comparison
# with its static-optimisation controls is skipped, and a run that passed otherwise exits 77.
set -euo pipefail
# The test reads the controls from $SINEW_REFERENCE_DIR: tests/data/ mirrors the collection's layout.
export SINEW_REFERENCE_DIR=$SINEW_SOURCE_DIR/tests/data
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
"$py" -m unittest -v test_python_host
controls=$SINEW_REFERENCE_DIR/opensim-core/HEAD/Forward/arm26_StaticOptimization_controls.xml
if [ ! -f "$controls" ]; then
  echo "SKIPPED in part: the comparison with the forward tool needs $controls"
  exit 77
fi
