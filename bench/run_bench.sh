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
# against 1 rank x 1 thread (target speed-up >= 1.8).  A run has a fixed
# cost: mpirun and MPI_Init, the case, the study's set-up (rank 0 checks
# the plate basis while rank 1 solves the free-free plate modes and sends
# them, docs/STUDY.md); it is timed
# with one design and printed, and the designs are enough (256 on the
# screening grid of 400 log-spaced frequencies, about 10 times the fixed
# cost on one rank; 64 were 2-3 times it, which capped the speed-up near
# 1.5 even for a perfect dealing) for the dealt work to dominate it.  Each figure is the best of two runs.
if [ -x "$build/slabtrack-mpi" ] && command -v mpirun >/dev/null 2>&1; then
    echo "=== study across MPI ranks"
    d=$(mktemp -d)
    best() { # best wall time (s) of two runs: NP N_DESIGNS OUT
        b=
        for rep in 1 2; do
            t0=$(date +%s.%N)
            mpirun --allow-run-as-root --oversubscribe -np "$1" \
                "$build/slabtrack-mpi" study cases/crts3_geotextile.ini \
                --threads 1 --no-modes --points 400 --log \
                --grid "isolating_layer.k=25MPa/m:900MPa/m:$2:log" \
                -o "$3" 2>/dev/null || return 1
            t=$(echo "$(date +%s.%N) - $t0" | bc)
            [ -z "$b" ] || [ "$(echo "$t < $b" | bc)" = 1 ] && b=$t
        done
        printf '%.2f\n' "$b"
    }
    for np in 1 2; do
        f=$(best $np 1 "$d/one$np.csv") || exit 1
        t=$(best $np 256 "$d/np$np.csv") || exit 1
        eval "f$np=$f t$np=$t"
        echo "study, 256 designs, $np rank(s) x 1 thread: $t s (fixed cost" \
             "of a run, timed with 1 design: $f s)"
    done
    echo "study across MPI ranks: speed-up $(echo "scale=2; $t1 / $t2" | bc)" \
         "(target >= 1.8); of the designs alone, fixed cost taken off:" \
         "$(echo "scale=2; ($t1 - $f1) / ($t2 - $f2)" | bc)"
    cmp -s "$d/np1.csv" "$d/np2.csv" && echo "study: 1 and 2 ranks byte-identical" || exit 1
    rm -rf "$d"
fi
