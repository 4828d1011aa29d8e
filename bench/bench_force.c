/* bench/bench_force.c — the wheel–rail force spectrum of the reference
 * case (8 wheels, plate track bed) on one core (issue 3): the stationary
 * formulation at 2000 frequencies and the moving formulation with ±10
 * slab-passing harmonics, with the stationary single-frequency cost as the
 * baseline measured in the same run. */
#include <math.h>
#include <stdio.h>

#include <omp.h>
#include <time.h>

#include "slabtrack.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(void)
{
    st_case c;
    st_case_reference(&c);
    c.solver.fmax = 2000.0 + 11 * c.vehicle.speed / st_case_period(&c);
    st_error e;
    st_track *t;
    double t0 = now();
    if (st_track_alloc(&c, &t, &e) != ST_OK) {
        fprintf(stderr, "bench: %s\n", e.msg);
        return 1;
    }
    double t_setup = now() - t0;
    st_force_ws *ws = st_force_ws_alloc(t, &e);
    size_t nw = st_force_n_wheels(ws);
    double complex F[64];
    double best = INFINITY;
    for (int rep = 0; rep < 3; rep++) {
        t0 = now();
        for (int i = 0; i < 2000; i++)
            if (st_force_stationary(t, ws, 1.0 + i, F, NULL, &e) != ST_OK) {
                fprintf(stderr, "bench: %s\n", e.msg);
                return 1;
            }
        best = fmin(best, now() - t0);
    }
    printf("reference case, %zu wheels, plate track bed (set-up %.3f s)\n", nw,
           t_setup);
    printf("  stationary force spectrum, 2000 frequencies, 1 core: %8.3f s  "
           "(target < 1 s)  %.1f us/frequency\n", best, 1e6 * best / 2000);
    static const char *what[2] = {"quasi-stationary receptance",
                                  "moving-load Green's function"};
    double tq = 0.0;
    for (int exact = 0; exact < 2; exact++) {
        st_moving_opts o = {.harmonics = 10, .quasi_static = !exact};
        st_moving *m;
        t0 = now();
        if (st_moving_solve(t, &o, 2000.0, 1.0, &m, &e) != ST_OK) {
            fprintf(stderr, "bench: %s\n", e.msg);
            return 1;
        }
        double tm = now() - t0;
        if (!exact)
            tq = tm;
        printf("  moving formulation, %s, +-10 harmonics, %zu frequencies to "
               "2000 Hz, 1 core: %8.3f s  (target < 10 s)  ratio to "
               "stationary %.1f x%s\n", what[exact], st_moving_n_freq(m), tm,
               tm / best, exact ? "" : "");
        if (exact)
            printf("    the Doppler correction costs %.1f x the quasi-stationary "
                   "form (kappa_max %.0f rad/m)\n", tm / tq,
                   ST_DOPPLER_KAPPA_MAX);
        st_moving_free(m);
    }
    /* the same on both cores (the run's OMP_NUM_THREADS=1 is overridden) */
    omp_set_num_threads(2);
    {
        st_moving_opts o = {.harmonics = 10};
        st_moving *m;
        t0 = now();
        if (st_moving_solve(t, &o, 2000.0, 1.0, &m, &e) != ST_OK) {
            fprintf(stderr, "bench: %s\n", e.msg);
            return 1;
        }
        printf("  moving formulation, moving-load Green's function, 2 cores: "
               "%8.3f s\n", now() - t0);
        st_moving_free(m);
    }
    st_force_ws_free(ws);
    st_track_free(t);
    return 0;
}
