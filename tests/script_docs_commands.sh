#!/usr/bin/env bash
# Every shell command in the fenced code blocks (```sh, ```bash, ```shell, ```console; in a
# console block the lines after "$ ") of README.md and docs/*.md runs as written and exits 0.
# Each block runs in a fresh temporary folder outside the source tree, its commands in order
# (a later command may use an earlier one's files). Paths the docs write relative to the
# source tree are mapped: build/ to the build folder, ../shared/reference/ to the collection,
# models/, scripts/, sfunction/, bench/, python/, tests/, hosts/, docs/ and include/ to the
# source folder (and the build folder is first on PATH). A failure names the file,
# line and command. Commands that cannot run inside a test are listed below with the reason
# (or a block is marked in the doc with an <!-- not-run: reason --> line before it); commands
# that name ../shared/reference are skipped (exit 77) when the collection is absent.
# Usage outside CTest: SINEW_SOURCE_DIR=. SINEW_BINARY_DIR=build tests/script_docs_commands.sh
# (SINEW_DOCS_DRY_RUN=1 lists what would run, running nothing; SINEW_DOCS_FILES="A.md B.md"
# reads those files instead, paths relative to the source folder).
set -uo pipefail
SINEW_SOURCE_DIR=$(cd "${SINEW_SOURCE_DIR:?}" && pwd)
SINEW_BINARY_DIR=$(cd "${SINEW_BINARY_DIR:?}" && pwd)
source "$SINEW_SOURCE_DIR/tests/test_support.sh"
# A documented command that ran the suite would run this script again: refuse to recurse.
if [ -n "${SINEW_DOCS_COMMANDS_RUNNING:-}" ]; then
  echo "FAILED: script_docs_commands started from a documented command"
  exit 1
fi
export SINEW_DOCS_COMMANDS_RUNNING=1

# Not run: a command matching one of these extended regular expressions (each followed by its
# reason). The suite itself and the set-up scripts must never run from here.
not_run=(
  '(^|[[:space:]/])(scripts/(run_[a-z]+|setup|build|fuzz|tsan)\.sh|\.ci/run)' 'installs packages (apt-get), builds and runs everything: minutes, and the test suite itself'
  '^cmake ' 'a build step: the test runs on the tree already built'
  '^sfunction/make_sinew_(mex|scicos)\.sh' 'writes into the build tree and needs Octave or Scilab; script_octave and script_scilab run it'
  '^bench/' 'tuning searches: minutes to hours, nothing asserted'
  '^build/bench/' 'a bench: minutes, nothing asserted'
  '(^|[[:space:]/])(ctest|apt-get|sudo|mpirun|matlab|octave|scilab)([[:space:]]|$)' 'needs a tool or privileges a test does not have'
)

reason_not_run() {
  local i
  for ((i = 0; i < ${#not_run[@]}; i += 2)); do
    if [[ "$1" =~ ${not_run[i]} ]]; then
      echo "${not_run[i + 1]}"
      return 0
    fi
  done
  return 1
}

# Prints "file line block marker command", separated by \037, for every command: continuation
# lines joined, console prompts stripped; block counts the code blocks of the file; marker is
# the reason of an <!-- not-run: ... --> line just before the block.
extract() {
  awk '
    FNR == 1 { inblock = 0; block = 0; pending = ""; marker = "" }
    !inblock && /<!-- *not-run/ {
      pending = $0; sub(/.*<!-- *not-run:? */, "", pending); sub(/ *-->.*/, "", pending)
      if (pending == "") pending = "marked not-run in the doc"
      next
    }
    /^[[:space:]]*```/ {
      if (!inblock) {
        lang = $0; sub(/^[[:space:]]*```/, "", lang); sub(/[[:space:]].*/, "", lang)
        inblock = 1; block++; shell = (lang ~ /^(sh|bash|shell|console)$/)
        console = (lang == "console"); marker = pending; pending = ""; cmd = ""
      } else {
        inblock = 0
      }
      next
    }
    !inblock { if ($0 !~ /^[[:space:]]*$/) pending = ""; next }
    !shell { next }
    {
      line = $0
      if (cmd == "") {
        if (console) { if (line !~ /^[[:space:]]*\$ /) next; sub(/^[[:space:]]*\$ /, "", line) }
        if (line ~ /^[[:space:]]*(#|$)/) next
        start = FNR
      }
      if (line ~ /\\$/) { sub(/\\$/, "", line); cmd = cmd line; next }
      cmd = cmd line
      sub(/^[[:space:]]+/, "", cmd)
      printf "%s\037%d\037%d\037%s\037%s\n", FILENAME, start, block, marker, cmd
      cmd = ""
    }
  ' "$@"
}

# The command with the source tree's relative paths made absolute.
mapped() {
  local src=$SINEW_SOURCE_DIR build=$SINEW_BINARY_DIR
  sed -E \
    -e "s#(^|[[:space:]=\"'(])\./(scripts|tests)/#\1$src/\2/#g" \
    -e "s#\\\$PWD/build/#$build/#g" \
    -e "s#(^|[[:space:]=\"'(])build/#\1$build/#g" \
    -e "s#(^|[[:space:]=\"'(])\.\./shared/reference/#\1$SINEW_REFERENCE_DIR/#g" \
    -e "s#(^|[[:space:]=\"'(])(models|scripts|sfunction|bench|python|tests|hosts|docs|include)/#\1$src/\2/#g" \
    <<<"$1"
}

cd "$SINEW_SOURCE_DIR"
read -r -a docs <<<"${SINEW_DOCS_FILES:-README.md $(echo docs/*.md)}"
ran=0 failed=0 not_ran=0 needs_reference=()
current_block="" dir=""
cleanup() { [ -n "$dir" ] && rm -rf "$dir"; }
trap cleanup EXIT
while IFS=$'\037' read -r file line block marker cmd; do
  where="$file:$line"
  if [ -n "$marker" ]; then
    echo "NOT RUN $where ($marker): $cmd"; not_ran=$((not_ran + 1)); continue
  fi
  if reason=$(reason_not_run "$cmd"); then
    echo "NOT RUN $where ($reason): $cmd"; not_ran=$((not_ran + 1)); continue
  fi
  if [[ "$cmd" == *shared/reference* ]] && ! have_reference .; then
    needs_reference+=("$where"); continue
  fi
  if [ "$file#$block" != "$current_block" ]; then
    cleanup
    dir=$(mktemp -d "${TMPDIR:-/tmp}/sinew_docs.XXXXXX")
    current_block="$file#$block"
  fi
  ran=$((ran + 1))
  echo "RUN $where: $cmd"
  [ -n "${SINEW_DOCS_DRY_RUN:-}" ] && continue
  rc=0
  (cd "$dir" && PATH="$SINEW_BINARY_DIR:$PATH" timeout 600 bash -c "$(mapped "$cmd")") \
    > "$dir/.output" 2>&1 < /dev/null || rc=$?
  if [ $rc -ne 0 ]; then
    echo "FAILED $where (exit $rc): $cmd"
    tail -n 15 "$dir/.output" | sed 's/^/    /'
    failed=$((failed + 1))
  fi
done < <(extract "${docs[@]}")

echo "docs commands: $ran run, $failed failed, $not_ran not run (listed above)"
[ $ran -gt 0 ] || { echo "FAILED: no command found in ${docs[*]}"; exit 1; }
[ $failed -eq 0 ] || exit 1
if [ ${#needs_reference[@]} -gt 0 ]; then
  echo "SKIPPED ${needs_reference[*]}: they need $(collection_description)"
  exit 77
fi
