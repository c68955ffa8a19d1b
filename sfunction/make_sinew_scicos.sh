#!/usr/bin/env bash
# Builds the Xcos block's computational library for Scilab 6 (Debian: scilab-cli plus
# scilab-full-bin for the scicos libraries, scilab-include for the headers):
#   sfunction/make_sinew_scicos.sh LIBDIR [OUTDIR]
# LIBDIR holds libsinew.so; OUTDIR (default LIBDIR) gets libsinew_scicos.so with an rpath to
# LIBDIR. Load it in Scilab with link(OUTDIR + "/libsinew_scicos.so", ["sinew_scicos",
# "sinew_scicos_query", "sinew_scicos_initial_states"], "c"); sinew_block_link does that.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
libdir=$(cd "${1:?usage: make_sinew_scicos.sh LIBDIR [OUTDIR]}" && pwd)
outdir=${2:-$libdir}
mkdir -p "$outdir"
outdir=$(cd "$outdir" && pwd)
include=${SINEW_INCLUDE_DIR:-$here/../include}
scilab_include=${SCILAB_INCLUDE_DIR:-/usr/include/scilab}
[ -f "$scilab_include/scicos_block4.h" ] || { echo "make_sinew_scicos.sh: no scicos_block4.h in $scilab_include (apt-get install scilab-include)" >&2; exit 1; }
[ -e "$libdir/libsinew.so" ] || { echo "make_sinew_scicos.sh: no libsinew.so in $libdir" >&2; exit 1; }
# Coserror, get_scicos_time and sciprint come from Scilab's own libraries, already in the
# process when link() loads this one: leave them undefined here.
${CC:-gcc} -std=c99 -O2 -fPIC -shared -Wall -Wextra -Wpedantic \
  -I"$include" -I"$here" -I"$scilab_include" \
  "$here/sinew_scicos.c" \
  -L"$libdir" -lsinew -Wl,-rpath,"$libdir" -o "$outdir/libsinew_scicos.so"
echo "built $outdir/libsinew_scicos.so"
