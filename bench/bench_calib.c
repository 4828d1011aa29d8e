/* bench/bench_calib.c — timing of one calibration (issue 12).
 *
 * The reference case (st_case_reference: plate bed, basis_order 24,
 * f_max 2500 Hz, 900 MPa/m), seven sensors, 20 "measured" modes made by
 * the model itself with slab.slab_youngs_modulus −10 % and
 * isolating_layer.k −30 %; calibrate both keys from the case values.  One
 * core; best of 2.  Target <= 5 s.  Also prints the model evaluations and
 * how many were free–free solves (the others re-supported the cached
 * free–free basis: only the layer had changed), and checks the recovery
 * (model-made data: to 1e-6). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "slabtrack.h"
#include "slabtrack_calib.h"

#define N_MEAS 20

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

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

int main(void)
{
    static const char sens[] = "name,x_m,y_m\nA1,0.30,0.90\nA2,1.40,-0.90\n"
                               "A3,2.80,0.00\nA4,2.80,1.10\nA5,4.20,-1.10\n"
                               "A6,5.30,0.90\nA7,5.30,-0.90\n";
    st_case c, t;
    st_error e;
    st_case_reference(&c);
    t = c;
    t.slab.slab.youngs_modulus *= 0.9;
    t.isolating_layer.k *= 0.7;
    st_sensors *s = NULL;
    st_bed_modes *b = NULL;
    if (st_sensors_parse(sens, strlen(sens), "sensors", &s, &e))
        return fail("sensors", &e);
    if (st_bed_modes_at(&t, 1, s->xy, s->n, &b, &e))
        return fail("measured modes", &e);
    char *text = malloc(65536);
    int n = snprintf(text, 65536, "freq_hz");
    for (size_t k = 0; k < s->n; k++)
        n += snprintf(text + n, 65536 - (size_t)n, ",%s", s->name[k]);
    for (size_t i = 0; i < N_MEAS; i++) {
        n += snprintf(text + n, 65536 - (size_t)n, "\n%.17g",
                      sqrt(b->omega2[i]) / (2 * M_PI));
        const double *w = b->grid_shape + i * b->n_grid + b->n_grid - s->n;
        for (size_t k = 0; k < s->n; k++)
            n += snprintf(text + n, 65536 - (size_t)n, ",%.17g", w[k]);
    }
    st_measured *m = NULL;
    if (st_measured_parse(text, (size_t)n, "modes", s, &m, &e))
        return fail("modes", &e);
    free(text);
    st_bed_modes_free(b);
    st_calib_key keys[2];
    if (st_calib_key_parse("slab.slab_youngs_modulus", &c, &keys[0], &e) ||
        st_calib_key_parse("isolating_layer.k", &c, &keys[1], &e))
        return fail("keys", &e);
    st_calib_opts o;
    st_calib_opts_init(&o);
    double best = INFINITY;
    st_calib_result *r = NULL;
    for (int rep = 0; rep < 2; rep++) {
        st_calib_result_free(r);
        r = NULL;
        double t0 = now();
        if (st_calibrate(&c, s, m, keys, 2, &o, &r, &e))
            return fail("calibrate", &e);
        best = fmin(best, now() - t0);
    }
    double eE = r->value[0] / t.slab.slab.youngs_modulus - 1;
    double ek = r->value[1] / t.isolating_layer.k - 1;
    printf("calibrate, plate p = %d, %d measured modes, 2 keys: %.2f s "
           "(target <= 5 s); %d iterations, %d model evaluations, %d "
           "free-free solves (the rest re-supported); recovered E %+.1e, "
           "k %+.1e (relative)\n",
           c.slab.basis_order, N_MEAS, best, r->iterations, r->evaluations,
           r->full_solves, eE, ek);
    int bad = !(fabs(eE) < 1e-6 && fabs(ek) < 1e-6);
    if (!(best <= 5.0))
        printf("bench_calib: above the 5 s target (a loaded machine?)\n");
    if (bad)
        printf("bench_calib: FAILED (recovery)\n");
    st_calib_result_free(r);
    st_measured_free(m);
    st_sensors_free(s);
    return bad;
}
