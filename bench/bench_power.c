/* bench/bench_power.c — timings of the power flow (issue 5).
 *
 * Prints:
 *  - `slabtrack power` for the reference case (cases/crts3_geotextile.ini,
 *    1-2000 Hz every 1 Hz, 8 wheels) through the library on one core: case,
 *    track set-up, spectra (force + power) and band totals (target < 1.5 s);
 *    then the same frequencies again, the stationary force and the power
 *    flow (st_track_power_flow, target <= 60 us/frequency, issue 10) timed
 *    apart;
 *  - a sweep of 100 isolating_layer.k values, 25-900 MPa/m log-spaced,
 *    stationary, force + power + coupling-map modes, on 2 threads
 *    (omp_set_num_threads(2): run_bench.sh sets OMP_NUM_THREADS=1 for the
 *    others), on the case's own 1 Hz grid (target < 30 s), and on a
 *    screening grid of 400 log-spaced frequencies (totals within 0.3 % of
 *    the 1 Hz grid, docs/POWER.md).
 * The time per design is printed for each.  `bench_power power` runs the
 * first item only. */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <omp.h>

#include "slabtrack_power.h"

void openblas_set_num_threads(int num_threads);

#define PATH "cases/crts3_geotextile.ini"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int fail(const char *what, const st_error *e)
{
    fprintf(stderr, "bench: %s: %s\n", what, e->msg);
    return 1;
}

static int bench_power(void)
{
    double t0 = now();
    st_case c;
    st_error e;
    st_track *t = NULL;
    st_roughness *r = NULL;
    st_power_spectra *s = NULL;
    double *f = NULL;
    size_t nf;
    if (st_case_load(PATH, NULL, 0, &c, &e) || st_case_freq_grid(&c, &f, &nf, &e) ||
        st_roughness_alloc(&c, &r, &e) || st_track_alloc(&c, &t, &e))
        return fail("reference case", &e);
    double t1 = now();
    st_power_opts o = {st_case_period(&c), 1};
    if (st_power_spectra_compute(t, r, f, nf, &o, &s, &e))
        return fail("power spectra", &e);
    st_power_band b;
    st_power_band_total(s, f[0], f[nf - 1], &b, NULL);
    for (int k = -30; k <= 10; k++) {
        st_power_band tb;
        double lo, hi;
        st_third_octave_edges(k, &lo, &hi);
        st_power_band_total(s, lo, hi, &tb, NULL);
    }
    double t2 = now();
    printf("power, reference case (%zu frequencies, %zu wheels), 1 core: "
           "%7.3f s  (target < 1.5 s): set-up %.3f s, spectra + bands %.3f s "
           "(%.0f us/frequency)\n", nf, s->nw, t2 - t0, t1 - t0, t2 - t1,
           1e6 * (t2 - t1) / (double)nf);
    printf("  P_t = %.6g W, P_s = %.6g W, E_TL = %.3f dB; energy balance max "
           "rel. error %.2e\n", b.pt, b.bed, st_power_tl_db(b.pt, b.bed),
           s->balance);
    /* the two parts of a frequency apart: force, then power flow */
    st_force_ws *fw = st_force_ws_alloc(t, &e);
    st_power_flow_ws *pw = fw ? st_power_flow_ws_alloc(t, s->nw, &e) : NULL;
    double complex *F = malloc(s->nw * sizeof *F);
    st_point *p = malloc(s->nw * sizeof *p);
    double t_force = 0.0, t_power = 0.0;
    int rc = !fw || !pw || !F || !p;
    for (size_t j = 0; !rc && j < s->nw; j++)
        p[j] = (st_point){s->wheel_x[j], ST_RAIL_LEFT};
    for (size_t i = 0; !rc && i < nf; i++) {
        st_power_parts pp;
        double ta = now();
        rc = st_force_stationary(t, fw, f[i], F, NULL, &e);
        double tb = now();
        if (!rc)
            rc = st_track_power_flow(t, f[i], p, F, s->nw, s->near_dist,
                                     st_force_rec_ws(fw), pw, &pp, &e);
        t_force += tb - ta;
        t_power += now() - tb;
    }
    if (!rc)
        printf("  the same frequencies again: stationary force %.0f us/frequency, "
               "power flow (st_track_power_flow) %.0f us/frequency  (target <= "
               "60 us)\n", 1e6 * t_force / (double)nf, 1e6 * t_power / (double)nf);
    free(F), free(p);
    st_power_flow_ws_free(pw);
    st_force_ws_free(fw);
    st_power_spectra_free(s);
    st_track_free(t);
    st_roughness_free(r);
    free(f);
    return rc ? fail("force and power apart", &e) : 0;
}

static int bench_sweep(size_t n, const char *const *sets, size_t n_sets,
                       const char *what, const char *target)
{
    double *v = malloc(n * sizeof *v);
    for (size_t i = 0; i < n; i++)
        v[i] = 25e6 * pow(900.0 / 25.0, n > 1 ? (double)i / (double)(n - 1) : 0);
    st_sweep_opts o = {0};
    o.key = "isolating_layer.k";
    o.values = v;
    o.n_values = n;
    o.near_dist = 5.67;
    o.n_threads = 2;
    o.modes = 1;
    o.log_spacing = 1;
    st_sweep *s = NULL;
    st_error e;
    st_case c;
    double t0 = now();
    if (st_case_load(PATH, sets, n_sets, &c, &e) != ST_OK ||
        st_power_sweep(&c, &o, &s, &e) != ST_OK) {
        free(v);
        return fail("sweep", &e);
    }
    double dt = now() - t0, worst = 0;
    for (size_t i = 0; i < n; i++)
        worst = fmax(worst, s->row[i].balance);
    printf("sweep, %zu isolating_layer.k values, %s, force + power + modes "
           "(%s), 2 threads: %7.3f s%s, %.3f s per design; energy balance max "
           "%.2e\n", n, what, s->p2_from_modes ? "coupling map" : s->note, dt,
           target, dt / (double)n, worst);
    st_sweep_free(s);
    free(v);
    return 0;
}

int main(int argc, char **argv)
{
    openblas_set_num_threads(1);
    omp_set_num_threads(1);
    if (bench_power())
        return 1;
    if (argc > 1 && !strcmp(argv[1], "power"))
        return 0; /* `bench_power power`: the power run alone */
    omp_set_num_threads(2);
    if (bench_sweep(100, NULL, 0, "the case's 1 Hz grid (2000 frequencies)",
                    "  (target < 30 s)"))
        return 1;
    static const char *const screen[] = {"solver.points=400", "solver.log=1"};
    return bench_sweep(100, screen, 2, "a screening grid of 400 log-spaced "
                       "frequencies", "");
}
