#!/bin/sh
# tests/tsan/run.sh — ThreadSanitizer on the parallel paths (the moving
# formulation, the sweep, the coupling map), with LLVM's OpenMP runtime and
# its Archer tool, which tells TSan about OpenMP's synchronisation (without
# it every parallel region reports false races).  Called by `make
# test-tsan`; fails on any TSan report.
exe=build-tsan/slabtrack
archer=$(ls /usr/lib/llvm-*/lib/libarcher.so 2>/dev/null | tail -n 1)
if [ -z "$archer" ] || ! command -v clang >/dev/null 2>&1; then
    echo "test-tsan: SKIPPED: clang and libarcher (libomp-dev) not found (make deps)"
    exit 0
fi
export OMP_TOOL_LIBRARIES="$archer"
export TSAN_OPTIONS="ignore_noninstrumented_modules=1 halt_on_error=1 exitcode=66"
export OMP_NUM_THREADS=2
c=cases/crts3_geotextile.ini
d=$(mktemp -d)
status=0
run() {
    what=$1; shift
    s=$(date +%s)
    if "$exe" "$@" -o "$d/out.csv" > "$d/log" 2>&1; then
        echo "test-tsan: $what: no race ($(( $(date +%s) - s )) s)"
    else
        echo "test-tsan: $what: FAILED (exit $?)"; grep -m 20 'WARNING\|#[0-9]\|SUMMARY' "$d/log"
        status=1
    fi
}
run "force --formulation moving (fmax 60 Hz, 2 threads)" force $c \
    --formulation moving --set solver.fmax=60
run "sweep of isolating_layer.k (3 values, 2 threads)" sweep $c \
    --param isolating_layer.k --from 20MPa/m --to 900MPa/m --n 3 --log \
    --threads 2 --no-modes --set solver.fmax=60
run "coupling-map of isolating_layer.k (3 values, 2 threads)" coupling-map $c \
    --param isolating_layer.k --from 20MPa/m --to 900MPa/m --n 3 --log \
    --threads 2 --units 3
rm -rf "$d"
exit $status
