#!/usr/bin/env bash
# Builds sinew_mex for GNU Octave with mkoctfile --mex (Debian: packages octave, octave-dev).
#   sfunction/make_sinew_mex.sh LIBDIR [OUTDIR]
# LIBDIR holds libsinew.so (a build directory, or an installed lib folder); the MEX file
# sinew_mex.mex goes to OUTDIR (default LIBDIR) with an rpath to LIBDIR. For MATLAB use
# sfunction/make_sinew_mex.m instead.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
libdir=$(cd "${1:?usage: make_sinew_mex.sh LIBDIR [OUTDIR]}" && pwd)
outdir=${2:-$libdir}
mkdir -p "$outdir"
outdir=$(cd "$outdir" && pwd)
include=${SINEW_INCLUDE_DIR:-$here/../include}
command -v mkoctfile > /dev/null || { echo "make_sinew_mex.sh: mkoctfile not found (apt-get install octave-dev)" >&2; exit 1; }
[ -e "$libdir/libsinew.so" ] || { echo "make_sinew_mex.sh: no libsinew.so in $libdir" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
export CFLAGS="-std=c99 -O2 -Wall -Wextra -Wpedantic -fPIC"
# Octave opens MEX files with RTLD_GLOBAL, so the libraries this one pulls in join the process's
# global symbol scope. Debian's libSimTKmath (under libsinew) exports an old SUNDIALS copy
# (N_V*, dense and band routines); were it first, Octave's ode15s, loaded later, would bind
# to those and fail ("Unable to create dense linear solver"). Linking SUNDIALS 6's
# nvecserial first (and keeping it with --no-as-needed) puts the right copies ahead.
sundials=()
if [ -e "$(gcc -print-file-name=libsundials_nvecserial.so)" ]; then
  sundials=(-Wl,--no-as-needed -lsundials_nvecserial -Wl,--as-needed)
fi
mkoctfile --mex -I"$include" -I"$here" "$here/sinew_mex.c" \
  "${sundials[@]}" -L"$libdir" -lsinew -Wl,-rpath,"$libdir" -o "$outdir/sinew_mex.mex"
echo "built $outdir/sinew_mex.mex"
