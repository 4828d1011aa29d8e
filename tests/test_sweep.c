/* tests/test_sweep.c — the screening sweep (st_power_sweep, src/power/
 * sweep.c; docs/POWER.md):
 *  - every row equals a single run at the same value: the case loaded with
 *    --set key=value (st_case_load), its spectra on 2 threads
 *    (st_power_spectra_compute) and the band totals, as `slabtrack power`
 *    does — for isolating_layer.k and for another key (fastener.stiffness);
 *  - a sweep on 1 thread equals one on 2 threads to the last digit;
 *  - with the coupling map: the P2 family is reported at every value and
 *    its lowest member rises with k_g; a rigid base swept in
 *    isolating_layer.k falls back to the |F/r| peak and says why;
 *  - a bad key is refused. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <omp.h>

#include <gsl/gsl_errno.h>

#include "slabtrack_power.h"
#include "st_test.h"

void openblas_set_num_threads(int num_threads);

static const char *const base_sets[] = {"slab.model=beam", "vehicle.n_cars=1",
                                        "solver.points=40", "solver.log=1",
                                        "solver.fmin=2", "solver.fmax=1500"};
#define N_BASE (sizeof base_sets / sizeof base_sets[0])
#define PATH "cases/crts3_cushion.ini"

static st_sweep *run(const char *key, const double *v, size_t n, int nt,
                     int modes, const char *const *sets, size_t n_sets)
{
    st_sweep_opts o = {0};
    o.key = key;
    o.values = v;
    o.n_values = n;
    o.near_dist = 5.67;
    o.n_threads = nt;
    o.modes = modes;
    st_sweep *s = NULL;
    st_error e;
    st_case c;
    if (st_case_load(PATH, sets, n_sets, &c, &e) != ST_OK) {
        st_test_true(0, "%s: %s", PATH, e.msg);
        return NULL;
    }
    if (st_power_sweep(&c, &o, &s, &e) != ST_OK) {
        st_test_true(0, "sweep %s: %s", key, e.msg);
        return NULL;
    }
    return s;
}

/* The single run of `slabtrack power --set key=value`. */
static void single(const char *key, double v, const st_sweep_row *row)
{
    const char *sets[N_BASE + 1];
    char kv[128];
    memcpy(sets, base_sets, sizeof base_sets);
    snprintf(kv, sizeof kv, "%s=%.17g", key, v);
    sets[N_BASE] = kv;
    st_case c;
    st_error e;
    st_track *t = NULL;
    st_roughness *r = NULL;
    st_power_spectra *s = NULL;
    double *f = NULL;
    size_t nf;
    st_power_opts o = {5.67, 2};
    if (st_case_load(PATH, sets, N_BASE + 1, &c, &e) ||
        st_case_freq_grid(&c, &f, &nf, &e) || st_track_alloc(&c, &t, &e) ||
        st_roughness_alloc(&c, &r, &e) ||
        st_power_spectra_compute(t, r, f, nf, &o, &s, &e)) {
        st_test_true(0, "single run %s: %s", kv, e.msg);
    } else {
        st_power_band b;
        st_power_band_total(s, f[0], f[nf - 1], &b, NULL);
        double rms = st_power_force_rms(s, 0, f[0], f[nf - 1]);
        int same = b.pt == row->pt && b.bed == row->bed &&
                   b.bed_near == row->bed_near && rms == row->force_rms &&
                   st_power_tl_db(b.pt, b.bed) == row->tl_db;
        st_test_true(same, "row %s: P_t %.9e / %.9e, P_s %.9e / %.9e, rms F "
                     "%.9e / %.9e W, N (sweep / single run, must be equal)",
                     kv, row->pt, b.pt, row->bed, b.bed, row->force_rms, rms);
    }
    st_power_spectra_free(s);
    st_roughness_free(r);
    st_track_free(t);
    free(f);
}

static int rows_equal(const st_sweep *a, const st_sweep *b)
{
    if (a->n != b->n)
        return 0;
    for (size_t i = 0; i < a->n; i++) {
        const st_sweep_row *p = &a->row[i], *q = &b->row[i];
        if (p->pt != q->pt || p->bed != q->bed || p->bed_near != q->bed_near ||
            p->rail != q->rail || p->fastener != q->fastener ||
            p->force_rms != q->force_rms || p->force_rms_max != q->force_rms_max ||
            p->tl_db != q->tl_db || p->balance != q->balance ||
            p->n_p2 != q->n_p2)
            return 0;
        for (size_t k = 0; k < p->n_p2; k++)
            if (p->p2_hz[k] != q->p2_hz[k])
                return 0;
    }
    return 1;
}

static void test_rows(void)
{
    double kg[3] = {25e6, 137.3e6, 900e6}, kp[2] = {22.385e6, 60e6};
    st_sweep *s = run("isolating_layer.k", kg, 3, 2, 0, base_sets, N_BASE);
    for (size_t i = 0; s && i < s->n; i++)
        single("isolating_layer.k", kg[i], &s->row[i]);
    st_sweep_free(s);
    s = run("fastener.stiffness", kp, 2, 2, 0, base_sets, N_BASE);
    for (size_t i = 0; s && i < s->n; i++)
        single("fastener.stiffness", kp[i], &s->row[i]);
    if (s)
        st_test_true(s->row[1].tl_db != s->row[0].tl_db,
                     "fastener.stiffness changes E_TL (%.3f -> %.3f dB)",
                     s->row[0].tl_db, s->row[1].tl_db);
    st_sweep_free(s);
}

static void test_threads(void)
{
    double kg[5] = {25e6, 60e6, 100e6, 300e6, 900e6};
    st_sweep *a = run("isolating_layer.k", kg, 5, 1, 1, base_sets, N_BASE);
    st_sweep *b = run("isolating_layer.k", kg, 5, 2, 1, base_sets, N_BASE);
    if (a && b) {
        st_test_true(rows_equal(a, b), "5-value sweep with the coupling map: "
                     "1 thread == 2 threads in every field of every row");
        st_test_true(a->p2_from_modes, "P2 family from the coupling map (%s)",
                     a->note[0] ? a->note : "no note");
        int all = 1, rising = 1;
        for (size_t i = 0; i < a->n; i++) {
            all &= a->row[i].n_p2 >= 1;
            if (i > 0 && a->row[i].n_p2 && a->row[i - 1].n_p2)
                rising &= a->row[i].p2_hz[0] > a->row[i - 1].p2_hz[0];
            st_test_note("k_g = %.4g Pa/m: %zu P2 modes, lowest %.2f Hz; |F/r| "
                         "peak %.2f Hz; E_TL %.3f dB; balance %.2e", a->row[i].value,
                         a->row[i].n_p2, a->row[i].n_p2 ? a->row[i].p2_hz[0] : NAN,
                         a->row[i].fpeak_hz, a->row[i].tl_db, a->row[i].balance);
        }
        st_test_true(all, "every value has a P2-family mode");
        st_test_true(rising, "the lowest P2-family mode rises with k_g");
        double worst = 0;
        for (size_t i = 0; i < a->n; i++)
            worst = fmax(worst, a->row[i].balance);
        st_test_le(worst, 1e-6, "sweep: energy balance over values and frequencies");
    }
    st_sweep_free(a);
    st_sweep_free(b);
}

static void test_fallback(void)
{
    const char *sets[N_BASE];
    memcpy(sets, base_sets, sizeof base_sets);
    sets[0] = "slab.model=rigid";
    double kg[2] = {25e6, 900e6};
    st_sweep *s = run("isolating_layer.k", kg, 2, 2, 1, sets, N_BASE);
    if (s) {
        st_test_true(!s->p2_from_modes && s->note[0] && s->row[0].n_p2 == 1 &&
                     s->row[0].p2_hz[0] == s->row[0].fpeak_hz,
                     "rigid base: P2 = |F/r| peak (%.2f Hz); note: %s",
                     s->row[0].fpeak_hz, s->note);
        st_test_true(s->row[0].bed == 0 && isinf(s->row[0].tl_db),
                     "rigid base: P_s = 0, E_TL = inf");
    }
    st_sweep_free(s);
    st_sweep_opts o = {0};
    o.key = "isolating_layer.kk";
    o.values = kg;
    o.n_values = 2;
    st_error e;
    st_sweep *bad = NULL;
    st_case c;
    int rc = st_case_load(PATH, base_sets, N_BASE, &c, &e);
    if (rc == ST_OK)
        rc = st_power_sweep(&c, &o, &bad, &e);
    st_test_true(rc != ST_OK && !bad, "unknown key refused: %s",
                 rc ? e.msg : "accepted");
}

int main(void)
{
    openblas_set_num_threads(1);
    gsl_set_error_handler_off();
    test_rows();
    test_threads();
    test_fallback();
    return st_test_summary();
}
