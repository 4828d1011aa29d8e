#!/bin/sh
# Run every test program of a build folder, two at a time, print their
# outputs and end with the total "N passed, N failed".  A program that
# crashes or prints no summary counts as one failure.
build=${1:-build}
logs="$build/tests/logs"
mkdir -p "$logs"
rm -f "$logs"/*.log
ls "$build"/tests/test_* 2>/dev/null | grep -v '\.[od]$' > "$logs/list"
export ST_TEST_BUILD="$build"
xargs -P 2 -I{} sh -c 'b={}; n=$(basename $b); ./$b > '"$logs"'/$n.log 2>&1; echo "exit $?" >> '"$logs"'/$n.log' < "$logs/list"
pass=0; fail=0
for b in $(cat "$logs/list"); do
    n=$(basename "$b"); f="$logs/$n.log"
    echo "=== $n"
    cat "$f"
    line=$(grep -E '^[0-9]+ passed, [0-9]+ failed$' "$f" | tail -n 1)
    code=$(tail -n 1 "$f" | sed 's/exit //')
    if [ -z "$line" ]; then
        fail=$((fail + 1)); echo "FAIL: $n ended without a summary (exit $code)"
    else
        p=${line%% passed*}; q=${line#*, }; q=${q%% failed*}
        pass=$((pass + p)); fail=$((fail + q))
        if [ "$code" != 0 ] && [ "$q" = 0 ]; then
            fail=$((fail + 1)); echo "FAIL: $n exited with $code"
        fi
    fi
done
echo "programs: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
