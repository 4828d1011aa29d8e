/* tests/test_bed_power_mirror.c — the identity the moving bed power uses
 * on a mirror-symmetric cell (src/force/doppler.c, st_doppler_bed_power):
 * the travelling-wave field p(x; κ) of the periodic track has Fourier
 * coefficients over the period with
 *     p_m(−κ) = e^{−i4πmc/L} p_{−m}(κ),
 * c the middle of the unit's fasteners, when the cell is symmetric about
 * c (p(x; −κ) = p(2c − x; κ)), and the coefficients come from samples on
 * a grid symmetric about c.  Checked here from the track solver alone
 * (st_wave_load_periodic at ±κ, the coefficients by a direct sum, not the
 * bed power's code): to 1e-10 of the largest coefficient on the beam bed
 * at 31.7 and 613 Hz (the frequencies of the cell's symmetry test,
 * cell_symmetric), |κ| ≤ 6 rad/m, |m| ≤ 20, and
 * failed by far more with the fasteners 0.05 m off the slab's centre (so
 * the check can tell; the bed power keeps both signs of κ there). */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "../src/track/track_impl.h"
#include "shifted_track.h"
#include "slabtrack.h"
#include "st_test.h"

#define N_XI 81 /* the reference track's positions a period */
#define M_MAX 20 /* |m| <= 2N, N = 10 */
#define N_KAPPA 4

/* max over m, κ of |p_m(−κ) − e^{−i4πmc/L} p_{−m}(κ)| relative to the
 * largest |p_m|, at frequency f; ST_OK or the solver's error. */
static int identity_error(const st_track *t, double f, double *rel,
                          st_error *e)
{
    const st_case *c = st_track_case(t);
    double L = st_case_period(c);
    double cc = 0.5 * (st_case_fastener_x(c, 0) +
                       st_case_fastener_x(c, c->slab.fasteners - 1));
    double xs = cc - 0.5 * L * (N_XI - 1) / N_XI; /* symmetric about cc */
    st_point pts[N_XI];
    for (int z = 0; z < N_XI; z++)
        pts[z] = (st_point){xs + L * z / N_XI, ST_RAIL_LEFT};
    /* κ = q dk, q = −N_KAPPA .. N_KAPPA */
    size_t nk = 2 * N_KAPPA + 1;
    double dk = 1.5; /* rad/m: up to 6 rad/m */
    st_rec_ws *ws = st_rec_ws_alloc(t, N_XI);
    double complex *u = malloc(nk * N_XI * sizeof *u);
    double complex *sc = malloc(st_wave_load_scratch(t, N_XI, nk) * sizeof *sc);
    double complex *pm = malloc(nk * (2 * M_MAX + 1) * sizeof *pm);
    int rc = ws && u && sc && pm ? ST_OK : ST_ENOMEM;
    if (rc == ST_OK)
        rc = st_wave_load_periodic(t, f, -N_KAPPA * dk, dk, nk, pts, N_XI, ws,
                                   u, sc, e);
    double big = 0.0, diff = 0.0;
    for (size_t q = 0; rc == ST_OK && q < nk; q++)
        for (int m = -M_MAX; m <= M_MAX; m++) {
            double complex s = 0.0;
            for (int z = 0; z < N_XI; z++)
                s += u[q * N_XI + (size_t)z] *
                     cexp(-I * 2.0 * M_PI * m * pts[z].x / L);
            pm[q * (2 * M_MAX + 1) + (size_t)(m + M_MAX)] = s / N_XI;
            big = fmax(big, cabs(s / N_XI));
        }
    for (size_t q = 0; rc == ST_OK && q < nk; q++) /* column q is κ, nk−1−q −κ */
        for (int m = -M_MAX; m <= M_MAX; m++) {
            double complex neg = pm[(nk - 1 - q) * (2 * M_MAX + 1) +
                                   (size_t)(m + M_MAX)];
            double complex pos = pm[q * (2 * M_MAX + 1) + (size_t)(-m + M_MAX)];
            diff = fmax(diff, cabs(neg - cexp(-I * 4.0 * M_PI * m * cc / L) *
                                             pos));
        }
    *rel = big > 0.0 ? diff / big : INFINITY;
    st_rec_ws_free(ws);
    free(u), free(sc), free(pm);
    return rc;
}

static void check(double shift, const char *name)
{
    st_case c;
    st_track *t;
    if (st_shifted_track(shift, name, &c, &t))
        return;
    st_error e;
    static const double f_try[2] = {31.7, 613.0};
    for (int a = 0; a < 2; a++) {
        double rel = 0.0;
        int rc = identity_error(t, f_try[a], &rel, &e);
        if (rc != ST_OK) {
            st_test_true(0, "%s, %g Hz: %s", name, f_try[a],
                         rc == ST_ENOMEM ? "out of memory" : e.msg);
            continue;
        }
        if (shift == 0.0)
            st_test_le(rel, 1e-10, "%s, %g Hz, |kappa| <= 6 rad/m, |m| <= "
                       "%d: p_m(-kappa) = e^{-i4 pi m c/L} p_{-m}(kappa) on "
                       "the grid symmetric about c, worst error relative to "
                       "the largest p_m", name, f_try[a], M_MAX);
        else
            st_test_true(rel > 1e-6, "%s, %g Hz: the identity fails off the "
                         "mirror symmetry, worst relative error %.3g (> 1e-6)",
                         name, f_try[a], rel);
    }
    st_track_free(t);
}

int main(void)
{
    check(0.0, "beam bed, symmetric cell");
    check(0.05, "beam bed, fasteners 0.05 m off the slab's centre");
    return st_test_summary();
}
