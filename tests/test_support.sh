# Sourced by the script tests (tests/script_*.sh): where the reference collection is, and the
# skip that CTest reports as SKIPPED (exit 77, SKIP_RETURN_CODE in tests/CMakeLists.txt).
# $SINEW_REFERENCE_DIR, when set, overrides the build's default ($SINEW_REFERENCE_DEFAULT).
SINEW_REFERENCE_DIR=${SINEW_REFERENCE_DIR:-${SINEW_REFERENCE_DEFAULT:-$SINEW_SOURCE_DIR/../shared/reference}}
export SINEW_REFERENCE_DIR

# "the reference collection DIR (...)", saying whether the folder is there at all.
collection_description() {
  local note="set SINEW_REFERENCE_DIR"
  [ -d "$SINEW_REFERENCE_DIR" ] || note="absent; $note"
  echo "the reference collection $SINEW_REFERENCE_DIR ($note)"
}

# require_reference FILE...: exits 77 with one line naming the files missing from the collection.
require_reference() {
  local missing=() f
  for f in "$@"; do [ -e "$SINEW_REFERENCE_DIR/$f" ] || missing+=("$f"); done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "SKIPPED $(basename "$0" .sh): needs ${missing[*]} from $(collection_description)"
  exit 77
}

# have_reference FILE...: true when every file is in the collection; otherwise false, and the
# files are remembered for end_of_skips. For scripts whose other checks run without them.
SINEW_SKIPPED_REFERENCE=()
have_reference() {
  local f ok=0
  for f in "$@"; do
    [ -e "$SINEW_REFERENCE_DIR/$f" ] || { SINEW_SKIPPED_REFERENCE+=("$f"); ok=1; }
  done
  return $ok
}

# end_of_skips: exits 77 naming the files have_reference did not find, if any.
end_of_skips() {
  [ ${#SINEW_SKIPPED_REFERENCE[@]} -eq 0 ] && return 0
  echo "SKIPPED part of $(basename "$0" .sh): needs ${SINEW_SKIPPED_REFERENCE[*]} from" \
    "$(collection_description)"
  exit 77
}

# use_system_python_with_libsinew: sets py to the system interpreter, which has Debian's
# python3-numpy and python3-scipy (a python3 earlier on PATH, pyenv or a venv, may not), and
# points the python/sinew package at the build's libsinew.so (with the ASan runtime preloaded
# when the library is sanitized).
use_system_python_with_libsinew() {
  py=/usr/bin/python3
  "$py" -c 'import numpy, scipy' || { echo "need python3-numpy and python3-scipy for $py"; exit 1; }
  export SINEW_LIBRARY=$SINEW_BINARY_DIR/libsinew.so
  export SINEW_TEST_TMP=$SINEW_BINARY_DIR/test_tmp
  [ -f "$SINEW_LIBRARY" ] || { echo "missing $SINEW_LIBRARY"; exit 1; }
  if [ "${SINEW_SANITIZED:-0}" = 1 ]; then
    # An ASan-built library inside an uninstrumented interpreter needs the runtime preloaded.
    LD_PRELOAD=$(gcc -print-file-name=libasan.so)
    export LD_PRELOAD
    export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=0}
  fi
}
