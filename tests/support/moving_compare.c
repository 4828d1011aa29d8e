/* tests/support/moving_compare.c — see moving_compare.h. */
#include <math.h>
#include <stdlib.h>

#include "moving_compare.h"
#include "st_test.h"

double st_test_worst_band_db(const double *f, const double *a, const double *b,
                             size_t nk, size_t nc, size_t j, int band_lo,
                             int band_hi, double *at)
{
    double *ca = malloc(nk * sizeof *ca), *cb = malloc(nk * sizeof *cb);
    double worst = 0.0;
    for (size_t k = 0; k < nk; k++) {
        ca[k] = a[k * nc + j];
        cb[k] = b[k * nc + j];
    }
    for (int band = band_lo; band <= band_hi; band++) {
        double fc = st_third_octave_centre(band);
        double lo = fc * pow(2.0, -1.0 / 6.0), hi = fc * pow(2.0, 1.0 / 6.0);
        double d = fabs(10.0 * log10(st_band_integral(f, ca, nk, lo, hi) /
                                     st_band_integral(f, cb, nk, lo, hi)));
        if (!(d <= worst)) {
            worst = d;
            *at = fc;
        }
    }
    free(ca), free(cb);
    return worst;
}

void st_test_moving_psd_worst(const st_moving *a, const st_moving *b,
                              int band_lo, int band_hi, double *band_db,
                              double *band_at, double *row_rel,
                              double *row_at)
{
    size_t nk = st_moving_n_freq(a), nw = st_moving_n_wheels(a);
    double *f = malloc(nk * sizeof *f), *sr = malloc(nk * sizeof *sr);
    double *pa = malloc(nk * nw * sizeof *pa), *pb = malloc(nk * nw * sizeof *pb);
    double lo_edge = st_third_octave_centre(band_lo) * pow(2.0, -1.0 / 6.0);
    double hi_edge = st_third_octave_centre(band_hi) * pow(2.0, 1.0 / 6.0);
    for (size_t k = 0; k < nk; k++) {
        f[k] = st_moving_freq(a, k);
        sr[k] = 1.0;
    }
    st_moving_psd(a, sr, pa);
    st_moving_psd(b, sr, pb);
    *band_db = 0.0, *band_at = 0.0;
    if (row_rel)
        *row_rel = 0.0, *row_at = 0.0;
    for (size_t j = 0; j < nw; j++) {
        for (size_t k = 0; row_rel && k < nk; k++) {
            double d = fabs(pa[k * nw + j] / pb[k * nw + j] - 1.0);
            if (f[k] >= lo_edge && f[k] <= hi_edge && !(d <= *row_rel))
                *row_rel = d, *row_at = f[k];
        }
        double at = 0.0;
        double d = st_test_worst_band_db(f, pa, pb, nk, nw, j, band_lo,
                                         band_hi, &at);
        if (!(d <= *band_db))
            *band_db = d, *band_at = at;
    }
    free(f), free(sr), free(pa), free(pb);
}

st_track *st_test_track(const st_case *c)
{
    st_track *t;
    st_error e;
    if (st_track_alloc(c, &t, &e) != ST_OK) {
        st_test_true(0, "track: %s", e.msg);
        return NULL;
    }
    return t;
}

void st_test_moving_case(st_case *c, st_bed_model bed, double kmh,
                         double f_out)
{
    st_case_reference(c);
    c->slab.model = bed;
    c->vehicle.speed = kmh / 3.6;
    c->solver.fmax = f_out + 11.0 * c->vehicle.speed / st_case_period(c);
}
