#!/bin/sh
# bench/run_bench.sh BUILD — run every benchmark on one core (OpenMP off).
build=${1:-build}
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1
for b in "$build"/bench/bench_*; do
    case "$b" in *.o|*.d) continue ;; esac
    echo "=== $(basename "$b")"
    "$b" || exit 1
done
# Design study across MPI ranks (docs/STUDY.md): 2 ranks x 1 thread
# against 1 rank x 1 thread, 16 stationary designs (target speed-up >= 1.8).
if [ -x "$build/slabtrack-mpi" ] && command -v mpirun >/dev/null 2>&1; then
    echo "=== study across MPI ranks"
    d=$(mktemp -d)
    for np in 1 2; do
        t0=$(date +%s.%N)
        mpirun --allow-run-as-root --oversubscribe -np $np "$build/slabtrack-mpi" \
            study cases/crts3_geotextile.ini --threads 1 --no-modes \
            --grid isolating_layer.k=25MPa/m:900MPa/m:16:log --points 400 --log \
            -o "$d/np$np.csv" 2>/dev/null || exit 1
        t1=$(date +%s.%N)
        echo "study, 16 designs, $np rank(s) x 1 thread: $(echo "$t1 - $t0" | bc) s"
    done
    cmp -s "$d/np1.csv" "$d/np2.csv" && echo "study: 1 and 2 ranks byte-identical" || exit 1
    rm -rf "$d"
fi
