#!/usr/bin/env bash
# The Python package as a user installs it: `pip install ./python` offline into a virtual
# environment (--system-site-packages, for Debian's numpy and SciPy); every ```python block of
# docs/python.md and README.md run with that environment's interpreter in a scratch folder
# holding the checkout's models/; the example script; and the package `cmake --install` puts in
# a scratch prefix, which must load the copy of libsinew beside it.
set -euo pipefail
py=/usr/bin/python3
"$py" -c 'import numpy, scipy' || { echo "need python3-numpy and python3-scipy for $py"; exit 1; }
"$py" -m pip --version > /dev/null || { echo "need python3-pip for $py"; exit 1; }
"$py" -c 'import ensurepip, setuptools, wheel' ||
  { echo "need python3-venv, python3-setuptools and python3-wheel for $py"; exit 1; }
if [ "${SINEW_SANITIZED:-0}" = 1 ]; then
  # As script_octave and script_scilab: the packaging is the same in every build; script_python
  # runs the package over the sanitized library.
  echo "SKIP script_python_docs: not run with a sanitized libsinew"
  exit 0
fi
library=$SINEW_BINARY_DIR/libsinew.so
[ -f "$library" ] || { echo "missing $library"; exit 1; }
work=$SINEW_BINARY_DIR/test_tmp/python_docs
rm -rf "$work" && mkdir -p "$work/run"

# pip builds in the folder it is given: a copy, so the checkout stays clean.
cp -r "$SINEW_SOURCE_DIR/python" "$work/src"
"$py" -m venv --system-site-packages "$work/venv"
"$work/venv/bin/python" -m pip install --quiet --no-index --no-build-isolation "$work/src"
venv_py=$work/venv/bin/python
where=$(cd "$work/run" && SINEW_LIBRARY=$library "$venv_py" -c 'import sinew; print(sinew.__file__)')
[[ "$where" == "$work/venv/"* ]] || { echo "sinew imported from $where, not the venv"; exit 1; }
echo "pip-installed package: $where"

ln -s "$SINEW_SOURCE_DIR/models" "$work/run/models"
(cd "$work/run" && SINEW_LIBRARY=$library "$venv_py" "$SINEW_SOURCE_DIR/tests/python/run_doc_blocks.py" \
  "$SINEW_SOURCE_DIR/docs/python.md" "$SINEW_SOURCE_DIR/README.md")
(cd "$work/run" && SINEW_LIBRARY=$library "$venv_py" "$SINEW_SOURCE_DIR/python/examples/arm26_solve_ivp.py" \
  > example.txt) || { echo "python/examples/arm26_solve_ivp.py failed"; exit 1; }
tail -1 "$work/run/example.txt"

# cmake --install: the package and the library beside it, found without SINEW_LIBRARY.
cmake --install "$SINEW_BINARY_DIR" --prefix "$work/prefix" > /dev/null
pydir=$(sed -n 's/^SINEW_PYTHON_INSTALL_DIR:[A-Z]*=//p' "$SINEW_BINARY_DIR/CMakeCache.txt")
loaded=$(cd "$work/run" && env -u SINEW_LIBRARY PYTHONPATH="$work/prefix/$pydir" "$py" -c \
  'import sinew; assert sinew.__version__ == sinew.version(); print(sinew.library_path())')
echo "installed package loads $loaded"
[ "$loaded" = "$work/prefix/$pydir/sinew/libsinew.so" ] || { echo "expected the library beside the package"; exit 1; }
echo "PASS script_python_docs"
