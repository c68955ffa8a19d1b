#!/bin/sh
# The longest functions of the sources (lines, file(line), name), longest first; at least
# MIN lines (default 90). pmccabe does not parse `namespace a::b {` (design note 43), so each
# file is measured as a copy with that spelled `namespace a { namespace b {`.
# usage: scripts/function_lengths.sh [MIN]
set -eu
min=${1:-90}
cd "$(dirname "$0")/.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
git ls-files 'src/*' 'hosts/*' 'sfunction/*' 'bench/*' 'fuzz/*' | grep -E '\.(c|cpp)$' |
    while read -r f; do
        mkdir -p "$tmp/$(dirname "$f")"
        sed -E 's/^namespace ([A-Za-z_]+)::([A-Za-z_]+) \{/namespace \1 { namespace \2 {/;
                s/^\}  \/\/ namespace [A-Za-z_]+::[A-Za-z_]+$/}}/' "$f" >"$tmp/$f"
    done
(cd "$tmp" && find . -name '*.c' -o -name '*.cpp' |
    sed 's|^\./||' | sort | xargs pmccabe 2>/dev/null) | awk -v min="$min" '$5 >= min {print $5, $6, $7}' |
    sort -rn
