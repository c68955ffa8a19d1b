#!/usr/bin/env bash
# Every command explains itself: `sinew help CMD`, `sinew CMD --help` and `-h` print its usage
# and exit 0; a usage error prints the usage to stderr and exits 2, with one prefix.
set -uo pipefail
out=$SINEW_BINARY_DIR/test_tmp/cli_help
rm -rf "$out" && mkdir -p "$out"
failed=0
fail() { echo "FAILED: $*"; failed=$((failed + 1)); }

for cmd in forward info compare analyze static-opt simulate demo export-fmu export-urdf; do
  for form in "help $cmd" "$cmd --help" "$cmd -h"; do
    # shellcheck disable=SC2086
    "$SINEW_BIN" $form > "$out/help.txt" 2> "$out/err.txt"
    rc=$?
    [ "$rc" -eq 0 ] || fail "sinew $form: exit $rc"
    grep -q "^usage: sinew $cmd" "$out/help.txt" || fail "sinew $form: no usage line"
    [ ! -s "$out/err.txt" ] || fail "sinew $form: wrote to stderr"
  done
done
"$SINEW_BIN" help > "$out/overview.txt" || fail "sinew help: non-zero exit"
for cmd in forward info compare analyze static-opt simulate demo export-fmu export-urdf; do
  grep -q "^  $cmd " "$out/overview.txt" || fail "sinew help does not list $cmd"
done
"$SINEW_BIN" --version | grep -Eq '^sinew [0-9]+\.[0-9]+' || fail "--version"

# Every option the forward tool reads is in its help, with its default where it has one.
"$SINEW_BIN" help forward > "$out/forward.txt"
for option in model controls states results-dir name initial-time final-time tolerance max-step \
  min-step max-steps integrator equilibrate precision report-interval load-options strict quiet; do
  grep -q -- "--$option" "$out/forward.txt" || fail "forward help lacks --$option"
done
grep -q -- "--tolerance TOL .*(default: 1e-5)" "$out/forward.txt" || fail "forward help: tolerance default"
"$SINEW_BIN" help analyze | grep -q -- "--activation A" || fail "analyze help lacks --activation"
"$SINEW_BIN" help export-urdf | grep -q -- "--sidecar" || fail "export-urdf help lacks --sidecar"

# A usage error: the message once with one prefix, then the usage, on stderr; exit 2.
"$SINEW_BIN" forward --quiet > "$out/stdout.txt" 2> "$out/err.txt"
rc=$?
[ "$rc" -eq 2 ] || fail "forward without a model: exit $rc, not 2"
head -1 "$out/err.txt" | grep -qx "sinew forward: no model (give a setup file or --model)" ||
  fail "forward without a model: first line '$(head -1 "$out/err.txt")'"
grep -q "^usage: sinew forward" "$out/err.txt" || fail "forward without a model: no usage"
[ ! -s "$out/stdout.txt" ] || fail "forward usage error wrote to stdout"
if grep -q "forward: forward:" "$out/err.txt"; then fail "doubled prefix"; fi
"$SINEW_BIN" > /dev/null 2> "$out/err.txt"; rc=$?
[ "$rc" -eq 2 ] && grep -q "^usage: sinew COMMAND" "$out/err.txt" || fail "bare sinew: exit $rc"
"$SINEW_BIN" help nonsense > /dev/null 2>&1; rc=$?
[ "$rc" -eq 2 ] || fail "sinew help nonsense: exit $rc, not 2"

[ "$failed" -eq 0 ] && echo "every command explains itself"
