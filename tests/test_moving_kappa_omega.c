/* tests/test_moving_kappa_omega.c — the rough-rail Doppler correction's
 * κ range per Ω (issue 10, docs/MOVING.md "Session 10: a κ range per Ω").
 *
 * 1. An exact identity of the lattice bookkeeping: Ω given their own κ
 *    range (st_doppler_correct_ranges; alternating blocks of 6 and
 *    16 rad/m, on the per-Ω sub-rings too) must each equal the uniform
 *    lattice of their range (st_doppler_correct_band with κ_max 6 or 16)
 *    to rounding: a check of which columns every row solves (the hull of
 *    what the Ω it serves use) and of every term's range, independent of
 *    the rule.
 * 2. Convergence of the rule (st_moving_kappa_need): the automatic range
 *    per Ω (st_moving_opts.kappa_auto) against a uniform κ_max = 40 rad/m
 *    (itself within 0.08 % per row of 60, docs/MOVING.md), force PSD of
 *    every wheel within 1 % at every row and 0.01 dB in every one-third
 *    octave, on (a) the reference plate track at 300 km/h, 355-1122 Hz,
 *    where the pinned-pinned zone's rows need 14-20 rad/m (the shipped
 *    uniform 12 left rows 3.9 % off there), and (b) the damping mat
 *    (25 MPa/m) at 300 km/h, 22-224 Hz (its slab bounce).  The default N
 *    (L_u/d + 1 = 10), one car (4 wheels) to keep it fast: the κ a row
 *    needs is the track's, the wheels' phases e^{−iκΔ} do not widen it.
 *    The columns solved are counted: a range given to every Ω equal to a
 *    uniform κ_max solves the same columns, bit for bit.
 * 3. A user's solver.kappa_max is used for every Ω as it is
 *    (st_moving_choose: range = that value), the automatic one spans the
 *    rule's range. */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "moving_compare.h"
#include "slabtrack.h"
#include "st_test.h"
#include "../src/force/force_impl.h"

static void test_identity(void)
{
    st_case c;
    st_test_moving_case(&c, ST_BED_PLATE, 300.0, 400.0);
    c.solver.fmax += 100.0; /* the lattice rows of 16 rad/m */
    st_track *t = st_test_track(&c);
    if (!t)
        return;
    enum { N = 2, NM = 4 * N + 1, NI = 360, BLOCK = 40 };
    double x0[2] = {3.115, 3.115 - 2.5}; /* one bogie */
    size_t n2 = 4, sz = (size_t)NI * NM * n2;
    double v = c.vehicle.speed, fL = v / st_case_period(&c), delta = fL / 15;
    int nxi = st_moving_n_xi_doppler(t, N);
    const double k_lo = 6.0, k_hi = 16.0;
    double *kap = malloc(NI * sizeof *kap), *need = malloc(NI * sizeof *need);
    double complex *mix = calloc(sz, sizeof *mix);
    double complex *mixr = calloc(sz, sizeof *mixr);
    double complex *u_lo = calloc(sz, sizeof *u_lo);
    double complex *u_hi = calloc(sz, sizeof *u_hi);
    double complex *r_lo = calloc(sz, sizeof *r_lo);
    double complex *r_hi = calloc(sz, sizeof *r_hi);
    st_error e;
    int rc = kap && need && mix && mixr && u_lo && u_hi && r_lo && r_hi
                 ? ST_OK : ST_ENOMEM;
    /* alternate blocks of BLOCK Ω: κ 6 and 16 rad/m; the sub-ring of
     * step 2 (15 units) on every other Ω of each block */
    for (size_t k = 0; rc == ST_OK && k < NI; k++) {
        kap[k] = (k / BLOCK) % 2 ? k_hi : k_lo;
        need[k] = k % 2 ? INFINITY : 15.0;
    }
    if (rc == ST_OK) /* ring_min 26: the lattice r = 2, 30 units */
        rc = st_doppler_correct_ranges(t, v, x0, 2, N, nxi, delta, 0.5, NI,
                                       k_hi, 1, 26, NULL, kap, NULL, mix, &e);
    if (rc == ST_OK)
        rc = st_doppler_correct_band(t, v, x0, 2, N, nxi, delta, 0.5, NI,
                                     k_lo, 1, 26, NULL, u_lo, &e);
    if (rc == ST_OK)
        rc = st_doppler_correct_band(t, v, x0, 2, N, nxi, delta, 0.5, NI,
                                     k_hi, 1, 26, NULL, u_hi, &e);
    if (rc == ST_OK) /* with sub-rings: against the uniform ranges' */
        rc = st_doppler_correct_ranges(t, v, x0, 2, N, nxi, delta, 0.5, NI,
                                       k_hi, 1, 26, need, kap, NULL, mixr, &e);
    if (rc == ST_OK)
        rc = st_doppler_correct_rings(t, v, x0, 2, N, nxi, delta, 0.5, NI,
                                      k_lo, 1, 26, need, NULL, r_lo, &e);
    if (rc == ST_OK)
        rc = st_doppler_correct_rings(t, v, x0, 2, N, nxi, delta, 0.5, NI,
                                      k_hi, 1, 26, need, NULL, r_hi, &e);
    st_test_true(rc == ST_OK, "plate track, 300 km/h, 1 Hz grid, 2 wheels, "
                 "N = 2: Doppler corrections: %s", rc == ST_OK ? "ok" : e.msg);
    double worst[2][2] = {{0, 0}, {0, 0}}, diff = 0.0;
    for (size_t k = 0; rc == ST_OK && k < NI; k++) {
        int hi = (k / BLOCK) % 2;
        for (int ring = 0; ring < 2; ring++) {
            const double complex *ref = ring ? (hi ? r_hi : r_lo)
                                             : (hi ? u_hi : u_lo);
            const double complex *got = ring ? mixr : mix;
            double big = 0.0, d = 0.0, dd = 0.0;
            for (size_t z = k * NM * n2; z < (k + 1) * NM * n2; z++) {
                big = fmax(big, cabs(ref[z]));
                d = fmax(d, cabs(got[z] - ref[z]));
                dd = fmax(dd, cabs(u_hi[z] - u_lo[z]));
            }
            worst[ring][hi] = fmax(worst[ring][hi],
                                   big > 0.0 ? d / big : INFINITY);
            if (!ring)
                diff = fmax(diff, big > 0.0 ? dd / big : 0.0);
        }
    }
    for (int ring = 0; ring < 2; ring++)
        for (int hi = 0; hi < 2; hi++)
            st_test_le(worst[ring][hi], 1e-10, "Omega with kappa range %g "
                       "of mixed 6 / 16 rad/m (blocks of %d of %d Omega, "
                       "0.5-353 Hz%s) vs the uniform lattice of %g rad/m: "
                       "max |dB| / max |B| per Omega (the two ranges differ "
                       "by %.1e)", hi ? k_hi : k_lo, BLOCK, NI,
                       ring ? ", every other Omega on the sub-ring of step 2"
                            : "", hi ? k_hi : k_lo, diff);
    /* the columns solved (st_doppler_correct_columns): a uniform range
     * given per Ω (every kap = 16) is the uniform lattice, column for
     * column and bit for bit; the mixed ranges solve fewer than the
     * uniform 16 rad/m and more than 6 (a row solves the hull of what the
     * Ω it serves use) */
    size_t n_mix = 0, n_lo = 0, n_hi = 0, n_given = 0;
    for (size_t k = 0; k < NI; k++)
        kap[k] = k_hi;
    memset(r_lo, 0, sz * sizeof *r_lo); /* the correction adds into coef */
    memset(r_hi, 0, sz * sizeof *r_hi);
    if (rc == ST_OK)
        rc = st_doppler_correct_columns(t, v, x0, 2, N, nxi, delta, 0.5, NI,
                                        k_hi, 26, NULL, kap, r_lo, &n_given,
                                        &e);
    if (rc == ST_OK)
        rc = st_doppler_correct_columns(t, v, x0, 2, N, nxi, delta, 0.5, NI,
                                        k_hi, 26, NULL, NULL, r_hi, &n_hi, &e);
    for (size_t k = 0; k < NI; k++)
        kap[k] = (k / BLOCK) % 2 ? k_hi : k_lo;
    memset(mix, 0, sz * sizeof *mix);
    memset(u_lo, 0, sz * sizeof *u_lo);
    if (rc == ST_OK)
        rc = st_doppler_correct_columns(t, v, x0, 2, N, nxi, delta, 0.5, NI,
                                        k_hi, 26, NULL, kap, mix, &n_mix, &e);
    if (rc == ST_OK)
        rc = st_doppler_correct_columns(t, v, x0, 2, N, nxi, delta, 0.5, NI,
                                        k_lo, 26, NULL, NULL, u_lo, &n_lo, &e);
    int same = rc == ST_OK && memcmp(r_lo, r_hi, sz * sizeof *r_lo) == 0;
    st_test_true(rc == ST_OK && n_given == n_hi && same, "16 rad/m given to "
                 "every Omega = the uniform kappa_max 16: %zu and %zu columns "
                 "solved, coefficients %s", n_given, n_hi,
                 same ? "bit for bit" : "DIFFERENT");
    st_test_true(rc == ST_OK && n_lo < n_mix && n_mix < n_hi, "mixed 6 / 16 "
                 "rad/m: %zu columns solved, between the uniform 6 (%zu) and "
                 "16 rad/m (%zu)", n_mix, n_lo, n_hi);
    free(kap), free(need), free(mix), free(mixr);
    free(u_lo), free(u_hi), free(r_lo), free(r_hi);
    st_track_free(t);
}

static void check(const char *what, st_case *c, double fmin, double fmax,
                  int band_lo, int band_hi)
{
    int N = (int)lround(st_case_period(c) / c->fastener.spacing) + 1;
    double fL = c->vehicle.speed / st_case_period(c);
    c->solver.fmax = fmax + (N + 1) * fL + c->vehicle.speed * 40.0 / (2 * M_PI);
    c->vehicle.n_cars = 1;
    st_track *t = st_test_track(c);
    if (!t)
        return;
    st_moving *m[2] = {NULL, NULL};
    st_error e;
    for (int r = 0; r < 2; r++) {
        st_moving_opts o;
        st_moving_opts_init(&o);
        o.harmonics = N;
        o.fmin = fmin;
        o.kappa_auto = r == 0;
        o.kappa_max = r == 0 ? 0.0 : 40.0;
        if (st_moving_solve(t, &o, fmax, 1.0, &m[r], &e) != ST_OK) {
            st_test_true(0, "%s: %s", what, e.msg);
            st_moving_free(m[0]);
            st_track_free(t);
            return;
        }
    }
    double lo, hi;
    st_moving_kappa_span(c, N, fmax + N * fL, &lo, &hi);
    double bdb, bat, rr, rat;
    st_test_moving_psd_worst(m[0], m[1], band_lo, band_hi, &bdb, &bat, &rr,
                             &rat);
    st_test_le(bdb, 0.01, "%s, 1 Hz grid, N = %d, %zu wheels: force PSD, the "
               "kappa range per Omega (%.3g-%.3g rad/m) vs kappa_max = 40, "
               "worst |dL| over the one-third octaves %g-%g Hz and the "
               "wheels, dB (at %g Hz)", what, N, st_moving_n_wheels(m[0]),
               lo, hi, st_third_octave_centre(band_lo),
               st_third_octave_centre(band_hi), bat);
    st_test_le(rr, 0.01, "... worst relative difference at a row between "
               "those bands' edges (at %g Hz)", rat);
    st_moving_free(m[0]);
    st_moving_free(m[1]);
    st_track_free(t);
}

static void test_choice(void)
{
    st_case c;
    st_case_reference(&c);
    st_moving_choice ch;
    c.solver.kappa_max_auto = 0, c.solver.kappa_max = 9.5;
    st_moving_choose(&c, 2000.0, &ch);
    st_test_true(ch.kappa_lo == 9.5 && ch.kappa_hi == 9.5 &&
                 ch.kappa_max == 9.5, "solver.kappa_max = 9.5 set: the "
                 "rough-rail range is %g-%g rad/m for every Omega (%g)",
                 ch.kappa_lo, ch.kappa_hi, ch.kappa_max);
    c.solver.kappa_max_auto = 1, c.solver.kappa_max = ST_DOPPLER_KAPPA_MAX;
    st_moving_choose(&c, 2000.0, &ch);
    double lo, hi;
    int N = ch.harmonics;
    st_moving_kappa_span(&c, N, 2000.0 + N * c.vehicle.speed /
                                             st_case_period(&c), &lo, &hi);
    /* the rule's extremes: at Ω = 0 the row at the window's top N f_L,
     * k_free + π/d (the free rail's wave, st_rail_wavenumbers); the
     * pinned-pinned zone's top k_free + 3π/d at k_free = 1.2 π/d (the
     * rail's damping moves k_free by ~1e-5 of it) */
    double pd = M_PI / c.fastener.spacing, fw = N * c.vehicle.speed /
                                                 st_case_period(&c);
    double complex s[2];
    st_rail_wavenumbers(&c.rail, 2.0 * M_PI * fw, s);
    double k0 = fmax(6.0, fmax(fabs(cimag(s[0])), fabs(cimag(s[1]))) + pd);
    st_test_true(ch.kappa_lo == lo && ch.kappa_hi == hi &&
                 fabs(lo - k0) < 1e-9 * k0 &&
                 fabs(hi - 4.2 * pd) < 1e-4 * pd,
                 "automatic: the range per Omega spans %g-%g rad/m "
                 "(max(6, k_free(N f_L = %.4g Hz) + pi/d) = %g and "
                 "4.2 pi/d = %g)", ch.kappa_lo, ch.kappa_hi, fw, k0,
                 4.2 * pd);
}

int main(void)
{
    test_identity();
    test_choice();
    st_case c;
    st_test_moving_case(&c, ST_BED_PLATE, 300.0, 1130.0);
    /* the 398-1000 Hz bands: rows 355-1122 Hz */
    check("(a) reference plate track, 300 km/h", &c, 350.0, 1130.0, -4, 0);
    st_test_moving_case(&c, ST_BED_PLATE, 300.0, 250.0);
    c.isolating_layer.k = 25e6; /* the damping mat, cases/crts3_damping.ini */
    check("(b) damping mat (25 MPa/m), 300 km/h", &c, 20.0, 250.0, -16, -6);
    return st_test_summary();
}
