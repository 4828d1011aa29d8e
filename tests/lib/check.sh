# tests/lib/check.sh — sourced by the shell tests of tests/lib: one line per
# check ("ok: what" / "FAIL: what"), the summary "N passed, N failed" that
# tests/run_tests.sh and `make test` read.
pass=0
fail=0
check() { # check "what was compared" command...
    what=$1
    shift
    if "$@"; then
        pass=$((pass + 1)); echo "ok: $what"
    else
        fail=$((fail + 1)); echo "FAIL: $what"
    fi
}
summary() {
    echo "$pass passed, $fail failed"
    [ "$fail" -eq 0 ]
}
