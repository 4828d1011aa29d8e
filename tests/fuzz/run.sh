#!/bin/sh
# tests/fuzz/run.sh SECONDS — build the libFuzzer harnesses (clang) and
# run each reader for SECONDS on a copy of its seed corpus
# (tests/fuzz/corpus/<reader>/); prints the executions of each and fails
# on the first crash, leak or sanitizer report (the reproducer is kept in
# build-fuzz/crash-<reader>-*).  `make fuzz` runs 60 s each, `make test` 3 s.
secs=${1:-60}
if ! command -v clang >/dev/null 2>&1 ||
   ! echo 'int LLVMFuzzerTestOneInput(const char *d, long n) { return 0; }' |
     clang -fsanitize=fuzzer -x c - -o /tmp/slabtrack-fuzz-probe.$$ 2>/dev/null; then
    echo "fuzz: SKIPPED: clang with libFuzzer not found (make deps installs clang)"
    exit 0
fi
rm -f /tmp/slabtrack-fuzz-probe.$$
make -s fuzz-build >/dev/null || { echo "fuzz: build failed"; exit 1; }
status=0
for r in case roughness modes compare measured table; do
    work=$(mktemp -d)
    cp tests/fuzz/corpus/$r/* "$work/"
    log=build-fuzz/fuzz_$r.log
    ASAN_OPTIONS=detect_leaks=1 ./build-fuzz/fuzz_$r -max_total_time="$secs" \
        -timeout=10 -rss_limit_mb=1024 -max_len=4096 -close_fd_mask=2 \
        -artifact_prefix=build-fuzz/crash-$r- "$work" > "$log" 2>&1
    rc=$?
    execs=$(sed -n 's/^Done \([0-9]*\) runs.*/\1/p' "$log" | tail -n 1)
    if [ $rc -eq 0 ]; then
        echo "fuzz: $r: ${execs:-?} executions in $secs s, no crash"
    else
        echo "fuzz: $r: FAILED after ${execs:-?} executions (exit $rc):"
        grep -m 5 'ERROR\|SUMMARY\|Test unit written' "$log"
        status=1
    fi
    rm -rf "$work"
done
exit $status
