#!/bin/sh
# tests/lib/test_layering.sh BUILD — the module graph of the library's
# objects against docs/LAYERING.txt (scripts/check-layering.sh), and the
# check itself: it must fail on a deliberately added back-edge (a temporary
# object in rail that calls power), on a use of a module the table does not
# know from one it knows, on a table with a cycle, and on the tree's known
# cycle coming back (roughness using the track).
build=${1:-build}
top=$(cd "$(dirname "$0")/../.." && pwd)
. "$top/tests/lib/check.sh"
cd "$top" || exit 1
chk=scripts/check-layering.sh
table=docs/LAYERING.txt
tmp=$(mktemp -d /tmp/slabtrack-layer-test-XXXXXX)
trap 'rm -rf "$tmp"' EXIT

sh $chk "$build/src" $table > "$tmp/tree.log" 2>&1; rc=$?
grep -E 'known cycle|layering:|FAIL|not in the table' "$tmp/tree.log"
check "the tree's objects follow $table ($(grep -c '^edge' "$tmp/tree.log") module edges)" test $rc = 0

# A copy of the objects with one extra object (the copy keeps build/ clean).
with_object() { # with_object MODULE SOURCE-TEXT
    rm -rf "$tmp/src" && cp -r "$build/src" "$tmp/src"
    mkdir -p "$tmp/src/$1"
    printf '%s\n' "$2" > "$tmp/extra.c"
    cc -c -Iinclude "$tmp/extra.c" -o "$tmp/src/$1/zz_extra.o"
}
expect_fail() { # expect_fail WHAT PATTERN TABLE
    sh $chk "$tmp/src" "$3" > "$tmp/log" 2>&1; rc=$?
    grep -E "$2" "$tmp/log" | head -n 3 | sed 's/^/  expected: /'
    check "$1: the check fails and names it" \
        sh -c "test $rc != 0 && grep -qE '$2' '$tmp/log'"
}

with_object rail '#include "slabtrack_power.h"
double zz_back(double p);
double zz_back(double p) { return st_power_level_db(p); }'
expect_fail "a back-edge rail -> power (rail calls st_power_level_db)" \
    'edge rail power .*NOT ALLOWED' $table

with_object newmod '#include "slabtrack.h"
void zz_new(const st_case *c);
void zz_new(const st_case *c) { st_case_reference((st_case *)c); }'
sh $chk "$tmp/src" $table > "$tmp/log" 2>&1; rc=$?
grep 'newmod' "$tmp/log" | sed 's/^/  /'
check "a module new to the table (newmod -> case) is a top layer: allowed, reported" \
    sh -c "test $rc = 0 && grep -q 'module newmod is not in the table' '$tmp/log'"
printf '%s\n' 'void zz_new(const void *c);
void zz_use(void);
void zz_use(void) { zz_new(0); }' > "$tmp/use.c"
cc -c "$tmp/use.c" -o "$tmp/src/bed/zz_use.o"
expect_fail "a known module using the new one (bed -> newmod)" \
    'edge bed newmod .*NOT ALLOWED' $table

rm -rf "$tmp/src" && cp -r "$build/src" "$tmp/src"
{ cat $table; echo "case bed"; } > "$tmp/cyclic.txt"
expect_fail "a table with a cycle (case bed added)" 'cycle through' "$tmp/cyclic.txt"
check "the table records no known cycle (the receptance <-> moving_load one went with the roughness module)" \
    sh -c "! grep -q '^[^#]*known-cycle' $table"
with_object roughness '#include "slabtrack.h"
void zz_up(void);
void zz_up(void) { st_track_free(0); }'
expect_fail "a back-edge roughness -> track (the old cycle coming back)" \
    'edge roughness track .*NOT ALLOWED' $table
# Per-object rules of the Makefile (e.g. the lattice's -fcx-limited-range)
# must name objects that exist: after the session-5 folder move they named
# the old paths, the flag silently stopped applying and the moving results
# changed in the 10th digit.
missing=""
for o in $(sed -n 's/^\(\$(BUILD)\/src\/[^:]*\):.*CFLAGS.*/\1/p' Makefile); do
    for f in $o; do
        src=$(echo "$f" | sed 's|^\$(BUILD)/||; s|\.o$|.c|')
        test -f "$src" || missing="$missing $src"
    done
done
echo "  per-object CFLAGS rules: $(sed -n 's/^\(\$(BUILD)\/src\/[^:]*\):.*CFLAGS.*/\1/p' Makefile | tr '\n' ' ')"
check "every per-object CFLAGS rule of the Makefile names an existing source (missing:${missing:- none})" \
    test -z "$missing"
summary
