/* tests/test_doppler_mirror.c — the identity the Doppler correction's
 * quasi-stationary product uses on a mirror-symmetric cell
 * (src/force/doppler.c, mirrored_product): the κ sum of a wheel
 * separation Δ,
 *     S(Δ, m) = Σ_{|q| ≤ Q} e^{−iκ_q Δ} p_m(κ_q, ω),  κ_q = q dk,
 * obeys S(−Δ, −m) = e^{i4πmc/L} S(Δ, m) when p_m(−κ) = e^{−i4πmc/L}
 * p_{−m}(κ) (the cell symmetric about c, the middle of its fasteners;
 * tests/test_bed_power_mirror.c) and the κ range is symmetric.  Checked
 * from the track solver alone (st_wave_load_periodic at every κ of
 * −Q..Q, no mirrored column, the coefficients by a direct sum, not the
 * correction's code): the reference train's separations (0, ±2.5, ±17.5,
 * ±20 m), the 1 Hz grid's κ step (2π·0.5 Hz / v, |κ| ≤ 12 rad/m,
 * Q = 318), |m| ≤ 20, beam bed at 31.7 and 613 Hz, to 1e-10 of the
 * largest |S|; and it fails by far more on a κ range one step off
 * symmetric (the correction takes the full product there: the rows at the
 * top of its lattice) and with the fasteners 0.05 m off the slab's centre
 * (an asymmetric cell: the product in full), so the check can tell. */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "../src/track/track_impl.h"
#include "shifted_track.h"
#include "slabtrack.h"
#include "st_test.h"

#define N_XI 81  /* the reference track's positions a period */
#define M_MAX 20 /* |m| <= 2N, N = 10 */
#define N_SEP 7
#define NM (2 * M_MAX + 1)

static const double sep[N_SEP] = {0.0, 2.5, -2.5, 17.5, -17.5, 20.0, -20.0};

/* p_m(κ_q) for q = q0 .. q0 + nk − 1 at frequency f into pm (nk × NM),
 * on the grid symmetric about cc. */
static int coefficients(const st_track *t, double f, double dk, long q0,
                        size_t nk, double cc, double complex *pm,
                        st_error *e)
{
    double L = st_case_period(st_track_case(t));
    double xs = cc - 0.5 * L * (N_XI - 1) / N_XI;
    st_point pts[N_XI];
    for (int z = 0; z < N_XI; z++)
        pts[z] = (st_point){xs + L * z / N_XI, ST_RAIL_LEFT};
    st_rec_ws *ws = st_rec_ws_alloc(t, N_XI);
    double complex *u = malloc(nk * N_XI * sizeof *u);
    double complex *sc = malloc(st_wave_load_scratch(t, N_XI, nk) * sizeof *sc);
    double complex ex[NM][N_XI];
    int rc = ws && u && sc ? ST_OK : ST_ENOMEM;
    if (rc == ST_OK)
        rc = st_wave_load_periodic(t, f, (double)q0 * dk, dk, nk, pts, N_XI,
                                   ws, u, sc, e);
    for (int m = -M_MAX; m <= M_MAX; m++)
        for (int z = 0; z < N_XI; z++)
            ex[m + M_MAX][z] = cexp(-I * 2.0 * M_PI * m * pts[z].x / L) / N_XI;
    for (size_t q = 0; rc == ST_OK && q < nk; q++)
        for (int m = 0; m < NM; m++) {
            double complex s = 0.0;
            for (int z = 0; z < N_XI; z++)
                s += u[q * N_XI + (size_t)z] * ex[m][z];
            pm[q * NM + (size_t)m] = s;
        }
    st_rec_ws_free(ws);
    free(u), free(sc);
    return rc;
}

/* max over Δ, m of |S(−Δ, −m) − e^{i4πmc/L} S(Δ, m)| relative to the
 * largest |S|, the κ sum over q = q0 .. q0 + nk − 1. */
static double identity_error(const double complex *pm, double dk, long q0,
                             size_t nk, double cc, double L)
{
    double complex S[N_SEP][NM];
    double big = 0.0, diff = 0.0;
    for (int u = 0; u < N_SEP; u++)
        for (int m = 0; m < NM; m++) {
            double complex s = 0.0;
            for (size_t q = 0; q < nk; q++)
                s += cexp(-I * (double)(q0 + (long)q) * dk * sep[u]) *
                     pm[q * NM + (size_t)m];
            S[u][m] = s;
            big = fmax(big, cabs(s));
        }
    for (int u = 0; u < N_SEP; u++) {
        int v = u == 0 ? 0 : u % 2 ? u + 1 : u - 1; /* −Δ_u */
        for (int m = -M_MAX; m <= M_MAX; m++)
            diff = fmax(diff, cabs(S[v][-m + M_MAX] -
                                   cexp(I * 4.0 * M_PI * m * cc / L) *
                                       S[u][m + M_MAX]));
    }
    return big > 0.0 ? diff / big : INFINITY;
}

static void check(double shift, const char *name)
{
    st_case c;
    st_track *t;
    if (st_shifted_track(shift, name, &c, &t))
        return;
    st_error e;
    double L = st_case_period(&c);
    double cc = 0.5 * (st_case_fastener_x(&c, 0) +
                       st_case_fastener_x(&c, c.slab.fasteners - 1));
    double dk = 2.0 * M_PI * 0.5 / c.vehicle.speed;
    long Q = (long)floor(12.0 / dk);
    size_t nk = (size_t)(2 * Q + 2); /* −Q .. Q + 1 */
    double complex *pm = malloc(nk * NM * sizeof *pm);
    static const double f_try[2] = {31.7, 613.0};
    for (int a = 0; pm && a < 2; a++) {
        int rc = coefficients(t, f_try[a], dk, -Q, nk, cc, pm, &e);
        if (rc != ST_OK) {
            st_test_true(0, "%s, %g Hz: %s", name, f_try[a],
                         rc == ST_ENOMEM ? "out of memory" : e.msg);
            continue;
        }
        double sym = identity_error(pm, dk, -Q, nk - 1, cc, L);
        double off = identity_error(pm + NM, dk, -Q + 1, nk - 1, cc, L);
        if (shift == 0.0) {
            st_test_le(sym, 1e-10, "%s, %g Hz, Q = %ld, dk = %.4g rad/m, "
                       "|m| <= %d, separations 0, +-2.5, +-17.5, +-20 m: "
                       "S(-D, -m) = e^{i4 pi m c/L} S(D, m), worst error "
                       "relative to the largest |S|", name, f_try[a], Q, dk,
                       M_MAX);
            st_test_true(off > 1e-6, "%s, %g Hz: the same on the kappa range "
                         "-Q+1..Q+1 (not symmetric) fails, worst relative "
                         "error %.3g (> 1e-6)", name, f_try[a], off);
        } else
            st_test_true(sym > 1e-6, "%s, %g Hz: the identity fails off the "
                         "mirror symmetry, worst relative error %.3g (> 1e-6)",
                         name, f_try[a], sym);
    }
    if (!pm)
        st_test_true(0, "%s: out of memory", name);
    free(pm);
    st_track_free(t);
}

int main(void)
{
    check(0.0, "beam bed, symmetric cell");
    check(0.05, "beam bed, fasteners 0.05 m off the slab's centre");
    return st_test_summary();
}
