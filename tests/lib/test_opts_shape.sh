#!/bin/sh
# tests/lib/test_opts_shape.sh BUILD — one options shape (issue 14): every
# public options struct st_X_opts of include/*.h has its
# `void st_X_opts_init(st_X_opts *o)` (its values are checked against the
# documented defaults in tests/test_opts_init.c), the shapes it replaced
# are gone, and the CLI starts every options struct it fills from its
# _init (no `st_X_opts o = {...}` there: a default written in the CLI
# would be a second copy of the library's).
top=$(cd "$(dirname "$0")/../.." && pwd)
. "$top/tests/lib/check.sh"
cd "$top" || exit 1
structs=$(grep -ohE '^\} st_[a-z0-9_]*_opts;' include/*.h | sed 's/^} //; s/;$//' | sort -u)
n=$(echo "$structs" | grep -c .)
missing=""
for s in $structs; do
    grep -qE "^void ${s}_init\(${s} \*o\);" include/*.h || missing="$missing $s"
done
[ -n "$missing" ] && echo "no _init declared for:$missing"
check "every one of the $n st_*_opts structs of include/*.h declares its st_X_opts_init" \
    test -z "$missing"
old=$(grep -rnE 'st_[a-z_]*_opts_default|st_td_defaults' include src tests/*.c \
      bench examples python --include='*.[ch]' --include='*.py' | head -5)
[ -n "$old" ] && echo "$old"
check "none of the replaced shapes (st_*_opts_default, st_td_defaults) is left" \
    test -z "$old"
brace=$(grep -nE '\bst_[a-z0-9_]*_opts [a-z_][a-z0-9_]* *= *\{' src/cli/*.c)
[ -n "$brace" ] && echo "$brace"
check "the CLI initialises no st_*_opts with braces" test -z "$brace"
# every plain declaration in the CLI is followed by its _init
uninit=$(awk '
    FNR == 1 { pend = "" }
    match($0, /^ *st_[a-z0-9_]*_opts [a-z_][a-z0-9_]*;/) {
        split($1, t, " "); type = $1; var = $2; sub(/;.*/, "", var)
        pend = FILENAME ":" FNR ": " type " " var; want = type "_init(&" var ")"
        next }
    pend != "" { if (index($0, want)) pend = ""; else if ($0 ~ /^}/) { print pend; pend = "" } }
' src/cli/*.c)
[ -n "$uninit" ] && echo "declared without its _init: $uninit"
ndecl=$(grep -chE '^ *st_[a-z0-9_]*_opts [a-z_][a-z0-9_]*;' src/cli/*.c | awk '{s += $1} END {print s}')
check "each of the CLI's $ndecl st_*_opts declarations is followed by its _init" \
    test -z "$uninit"
summary
