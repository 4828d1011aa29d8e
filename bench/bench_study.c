/* bench/bench_study.c — timings of design studies (issue 11, docs/STUDY.md).
 *
 * Prints, for the reference case (cases/crts3_geotextile.ini, 8 wheels):
 *  - 100 designs, isolating_layer.k 25-900 MPa/m log-spaced, stationary,
 *    the case's 1 Hz grid (1-2000 Hz), force + power + coupled modes, on 2
 *    threads (omp_set_num_threads(2): run_bench.sh sets OMP_NUM_THREADS=1
 *    for the others): time, designs per second (target <= 10 s, aim 5 s);
 *  - 4 designs under the moving formulation (the case's grid, the
 *    moving-load Green's function), 2 threads: time per design and the
 *    figure for 100 designs it implies (target <= 120 s), and the CPU
 *    time of the process over the run (user + system, both threads: on
 *    the shared machine the wall time moves with the others' load, the
 *    CPU time far less);
 *  - the peak resident memory of the process (getrusage).
 * The MPI speed-up (2 ranks x 1 thread against 1 x 1) is timed by
 * run_bench.sh with build/slabtrack-mpi when it is built.
 * `bench_study moving` runs the moving row only, `bench_study stationary`
 * the stationary one (its CPU time too: on the shared machine a
 * comparison of two builds under load reads that rather than the wall
 * time). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

#include <omp.h>

#include "slabtrack_study.h"

void openblas_set_num_threads(int num_threads);

#define PATH "cases/crts3_geotextile.ini"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int count(size_t i, const st_design_metrics *m, void *ctx)
{
    (void)i, (void)m;
    ++*(size_t *)ctx;
    return 0;
}

/* User + system CPU time of the process so far (s). */
static double cpu_s(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return (double)(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
           1e-6 * (double)(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

static int run(const st_case *c, int formulation, size_t n, double *secs,
               double *cpu)
{
    const char *keys[1] = {"isolating_layer.k"};
    st_design_axis ax = {25e6, 900e6, 1, n};
    st_study_opts o = {0};
    o.formulation = formulation;
    o.near_dist = st_case_period(c);
    o.modes = 1;
    o.n_threads = 2;
    double *v = NULL;
    size_t nd = 0, done = 0;
    st_study *s = NULL;
    st_error e;
    double t0 = now(), c0 = cpu_s();
    if (st_design_grid(&ax, 1, &v, &nd, &e) ||
        st_study_alloc(c, keys, 1, &o, &s, &e) ||
        st_study_run(s, v, nd, NULL, count, &done, &e)) {
        fprintf(stderr, "bench: study: %s\n", e.msg);
        free(v);
        st_study_free(s);
        return 1;
    }
    *secs = now() - t0;
    *cpu = cpu_s() - c0;
    free(v);
    st_study_free(s);
    return done == nd ? 0 : 1;
}

/* bench_study [moving|stationary]: every row, or only one of them. */
int main(int argc, char **argv)
{
    int only_moving = argc > 1 && strcmp(argv[1], "moving") == 0;
    int only_stationary = argc > 1 && strcmp(argv[1], "stationary") == 0;
    openblas_set_num_threads(1);
    st_case c;
    st_error e;
    if (st_case_load(PATH, NULL, 0, &c, &e) != ST_OK) {
        fprintf(stderr, "bench: %s\n", e.msg);
        return 1;
    }
    double ts, tm, cs, cm;
    if (!only_moving && run(&c, ST_STUDY_STATIONARY, 100, &ts, &cs))
        return 1;
    if (!only_moving)
        printf("study, 100 designs, stationary, 1-2000 Hz every 1 Hz, force "
               "+ power + modes, 2 threads: %.2f s (%.1f designs/s; target <= "
               "10 s)\n", ts, 100.0 / ts);
    if (only_stationary)
        printf("study, stationary: CPU %.2f s (both threads)\n", cs);
    if (!only_stationary && run(&c, ST_STUDY_MOVING, 4, &tm, &cm))
        return 1;
    if (!only_stationary)
        printf("study, 4 designs, moving formulation (moving-load Green's "
               "function), 2 threads: %.2f s, %.2f s per design: %.0f s for "
               "100 (target <= 120 s); CPU %.2f s, %.2f s per design\n", tm,
               tm / 4.0, 25.0 * tm, cm, cm / 4.0);
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    printf("study: peak resident memory %.1f MB\n", ru.ru_maxrss / 1024.0);
    return 0;
}
