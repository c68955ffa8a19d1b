#!/usr/bin/env bash
# The Python host (python/sinew over libsinew.so) end to end, with the system interpreter:
# Debian's python3-numpy and python3-scipy install into /usr/bin/python3, and a python3 earlier
# on PATH (pyenv, a venv) may not see them. Without the reference collection the comparison
# with its static-optimisation controls is skipped, and a run that passed otherwise exits 77.
set -euo pipefail
# The test reads the controls from $SINEW_REFERENCE_DIR: tests/data/ mirrors the collection's layout.
export SINEW_REFERENCE_DIR=$SINEW_SOURCE_DIR/tests/data
. "$SINEW_SOURCE_DIR/tests/test_support.sh"
use_system_python_with_libsinew
cd "$SINEW_SOURCE_DIR/tests/python"
"$py" -m unittest -v test_python_host
controls=$SINEW_REFERENCE_DIR/opensim-core/HEAD/Forward/arm26_StaticOptimization_controls.xml
if [ ! -f "$controls" ]; then
  echo "SKIPPED in part: the comparison with the forward tool needs $controls"
  exit 77
fi
