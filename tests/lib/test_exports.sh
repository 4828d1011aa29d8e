#!/bin/sh
# tests/lib/test_exports.sh BUILD — the shared library exports exactly the
# functions its public headers declare: every st_* name declared with a
# prototype in include/*.h is a defined dynamic symbol of
# libslabtrack.so, and no exported st_* symbol is missing from the
# headers (an internal leaking out).  Both failures happened: the study
# and calibration headers once lacked slabtrack_begin.h, so their
# functions were hidden by -fvisibility=hidden.
build=${1:-build}
top=$(cd "$(dirname "$0")/../.." && pwd)
. "$top/tests/lib/check.sh"
cd "$top" || exit 1
so="$build/libslabtrack.so"
tmp=$(mktemp -d /tmp/slabtrack-exports-XXXXXX)
trap 'rm -rf "$tmp"' EXIT
# declared: an identifier st_... followed by "(" in a header, outside
# comments and not a typedef'd function type
for h in include/slabtrack*.h; do
    sed -e 's://.*$::' "$h" | awk '
        { line = $0
          while (line != "") {
            if (inc) { p = index(line, "*/"); if (!p) { line = ""; break }
                       line = substr(line, p + 2); inc = 0; continue }
            p = index(line, "/*")
            if (!p) { out = out line; line = ""; break }
            out = out substr(line, 1, p - 1); line = substr(line, p + 2); inc = 1
          }
          print out; out = "" }'
done | grep -v 'typedef' | grep -oE '\bst_[a-z0-9_]+ *\(' | tr -d ' (' |
    sort -u > "$tmp/declared"
nm -D --defined-only "$so" | awk '$2 == "T" {print $3}' | grep '^st_' |
    sort -u > "$tmp/exported"
missing=$(comm -23 "$tmp/declared" "$tmp/exported")
extra=$(comm -13 "$tmp/declared" "$tmp/exported")
[ -n "$missing" ] && echo "declared in include/ but not exported:" $missing
[ -n "$extra" ] && echo "exported but not declared in include/:" $extra
check "every function of include/*.h is exported by $so ($(wc -l < "$tmp/declared") declared, $(echo "$missing" | grep -c .) missing)" \
    test -z "$missing"
check "no st_* symbol is exported that include/*.h does not declare ($(wc -l < "$tmp/exported") exported, $(echo "$extra" | grep -c .) extra)" \
    test -z "$extra"
summary
