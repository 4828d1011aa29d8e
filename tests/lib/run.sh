#!/bin/sh
# tests/lib/run.sh BUILD — the library-as-product tests (`make test` runs
# them after tests/run_tests.sh): the installed C example, the layering
# check and the Python package.  Each prints its checks and a summary line;
# this prints the total "N passed, N failed" and fails if any failed.
build=${1:-build}
dir=$(dirname "$0")
pass=0; fail=0
for t in "$dir"/test_*.sh; do
    n=$(basename "$t" .sh)
    echo "=== $n"
    log=$(sh "$t" "$build" 2>&1); code=$?
    echo "$log"
    line=$(echo "$log" | grep -E '^[0-9]+ passed, [0-9]+ failed$' | tail -n 1)
    if [ -z "$line" ]; then
        fail=$((fail + 1)); echo "FAIL: $n ended without a summary (exit $code)"
    else
        p=${line%% passed*}; q=${line#*, }; q=${q%% failed*}
        pass=$((pass + p)); fail=$((fail + q))
        [ "$code" != 0 ] && [ "$q" = 0 ] && { fail=$((fail + 1)); echo "FAIL: $n exited with $code"; }
    fi
done
echo "library tests: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
