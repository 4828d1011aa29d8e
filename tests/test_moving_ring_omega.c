/* tests/test_moving_ring_omega.c — the rough-rail Doppler correction's ring
 * per Ω (issue 10, docs/MOVING.md "Session 10: a ring per Ω").
 *
 * 1. An exact identity of the lattice bookkeeping: on the 1 Hz grid at
 *    300 km/h the lattice is refined twice (r = 2, 30 units); an Ω given
 *    the sub-ring of step 2 sums the kept rows' even columns with weight 2,
 *    which are the points and weights of the unrefined 15-unit lattice
 *    (r = 1).  With the sub-ring on some Ω and the whole ring on the others
 *    (two alternating blocks), each Ω's correction must equal the uniform
 *    lattice it stands for, 15 or 30 units, to rounding: a check of which
 *    rows and columns are solved and of every term's weight, independent of
 *    the criterion.
 * 2. Convergence (the criterion, st_moving_rough_needs): the default solve
 *    (a ring per Ω) against a uniform ring of at least twice the rule's
 *    units (st_moving_solve_ring, ring_scale 2), force PSD of every wheel
 *    within 1 % at every row and 0.01 dB in every one-third octave, on
 *    (a) the reference plate track at 300 km/h, 560-900 Hz: short-ring Ω
 *    below about 690 Hz, the pinned-pinned region's whole ring above;
 *    (b) the damping mat (25 MPa/m) at 300 km/h, 20-400 Hz: the slab
 *    bounce's Ω (below about 217 Hz) on the whole ring, the rest short;
 *    (c) the reference at 100 km/h, 500-1000 Hz (a lattice of r = 6: the
 *    sub-ring reads rows between the kept Ω too).  Fewer harmonics than the
 *    default (4 or 6) keep it fast; the wheels are the reference train's 8
 *    (their 45 m spread sets the rings). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "moving_compare.h"
#include "slabtrack.h"
#include "st_test.h"
#include "../src/force/force_impl.h"

#define KAPPA 12.0

/* x0 of the case's wheels (as st_moving_solve places them); their count */
static size_t wheels(const st_case *c, double *x0)
{
    st_vehicle *veh;
    st_error e;
    if (st_vehicle_alloc(c, &veh, &e) != ST_OK)
        return 0;
    size_t nw = st_vehicle_n_wheels(veh);
    const double *s = st_vehicle_wheel_offsets(veh);
    for (size_t j = 0; j < nw && j < 64; j++)
        x0[j] = c->vehicle.wheel_x - s[j];
    st_vehicle_free(veh);
    return nw;
}

static void test_identity(void)
{
    st_case c;
    st_test_moving_case(&c, ST_BED_PLATE, 300.0, 400.0);
    st_track *t = st_test_track(&c);
    if (!t)
        return;
    enum { N = 2, NM = 4 * N + 1, NI = 360, BLOCK = 40 };
    double x0[2] = {3.115, 3.115 - 2.5}; /* one bogie */
    size_t n2 = 4, sz = (size_t)NI * NM * n2;
    double v = c.vehicle.speed, fL = v / st_case_period(&c), delta = fL / 15;
    int nxi = st_moving_n_xi_doppler(t, N);
    double *need = malloc(NI * sizeof *need);
    double complex *mix = calloc(sz, sizeof *mix);
    double complex *r30 = calloc(sz, sizeof *r30);
    double complex *r15 = calloc(sz, sizeof *r15);
    st_error e;
    int rc = need && mix && r30 && r15 ? ST_OK : ST_ENOMEM;
    /* alternate blocks of BLOCK Ω: 15 units (the sub-ring) and infinity */
    for (size_t k = 0; rc == ST_OK && k < NI; k++)
        need[k] = (k / BLOCK) % 2 ? INFINITY : 15.0;
    if (rc == ST_OK) /* ring_min 26: the lattice r = 2, 30 units */
        rc = st_doppler_correct_rings(t, v, x0, 2, N, nxi, delta, 0.5, NI,
                                      KAPPA, 1, 26, need, NULL, mix, &e);
    if (rc == ST_OK)
        rc = st_doppler_correct_band(t, v, x0, 2, N, nxi, delta, 0.5, NI,
                                     KAPPA, 1, 26, NULL, r30, &e);
    if (rc == ST_OK) /* ring_min 13: the unrefined lattice, 15 units */
        rc = st_doppler_correct_band(t, v, x0, 2, N, nxi, delta, 0.5, NI,
                                     KAPPA, 1, 13, NULL, r15, &e);
    st_test_true(rc == ST_OK, "plate track, 300 km/h, 1 Hz grid, 2 wheels, "
                 "N = 2: Doppler corrections: %s", rc == ST_OK ? "ok" : e.msg);
    double worst[2] = {0.0, 0.0}, diff[2] = {0.0, 0.0};
    for (size_t k = 0; rc == ST_OK && k < NI; k++) {
        int whole = (k / BLOCK) % 2;
        const double complex *ref = whole ? r30 : r15;
        double big = 0.0, d = 0.0;
        for (size_t z = k * NM * n2; z < (k + 1) * NM * n2; z++) {
            big = fmax(big, cabs(ref[z]));
            d = fmax(d, cabs(mix[z] - ref[z]));
        }
        worst[whole] = fmax(worst[whole], big > 0.0 ? d / big : INFINITY);
        /* how far the two uniform rings lie apart (the check's scale) */
        double dd = 0.0;
        for (size_t z = k * NM * n2; z < (k + 1) * NM * n2; z++)
            dd = fmax(dd, cabs(r30[z] - r15[z]));
        diff[whole] = fmax(diff[whole], big > 0.0 ? dd / big : 0.0);
    }
    st_test_le(worst[0], 1e-10, "Omega on the sub-ring of step 2 (blocks of "
               "%d of %d Omega, 0.5-353 Hz) vs the unrefined 15-unit lattice: "
               "max |dB| / max |B| per Omega (the 15 and 30-unit rings differ "
               "by %.1e there)", BLOCK, NI, diff[0]);
    st_test_le(worst[1], 1e-10, "Omega on the whole ring (the other blocks) "
               "vs the uniform 30-unit lattice: max |dB| / max |B| per Omega "
               "(the rings differ by %.1e there)", diff[1]);
    free(need), free(mix), free(r30), free(r15);
    st_track_free(t);
}

/* The Ω_k of the solve's lattice (fmax, df) whose own need (the criterion)
 * is at most `units`, among those within [lo, hi] Hz. */
static size_t short_ring_count(const st_track *t, const st_case *c,
                               double fmax, double df, int N, double units,
                               double lo, double hi, size_t *of)
{
    double x0[64];
    size_t nw = wheels(c, x0), n_short = 0;
    double fL = c->vehicle.speed / st_case_period(c);
    double msub = floor(fL / df + 0.5), delta = fL / msub;
    size_t nk = (size_t)floor(fmax / delta - 0.5) + 1;
    size_t ni = nk + (size_t)N * (size_t)msub;
    double *need = malloc(ni * sizeof *need);
    st_error e;
    *of = 0;
    if (nw && need &&
        st_moving_rough_needs(t, x0, nw, ni, delta, KAPPA, need, &e) == ST_OK)
        for (size_t k = 0; k < ni; k++) {
            double f = ((double)k + 0.5) * delta;
            if (f < lo || f > hi)
                continue;
            (*of)++;
            n_short += need[k] <= units;
        }
    free(need);
    return n_short;
}

static void check(const char *what, st_case *c, double fmin, double fmax,
                  int N, int band_lo, int band_hi, double lo_short,
                  double hi_short)
{
    st_track *t = st_test_track(c);
    if (!t)
        return;
    size_t of, ns = short_ring_count(t, c, fmax, 1.0, N, 15.0, lo_short,
                                     hi_short, &of);
    size_t of_all, ns_all = short_ring_count(t, c, fmax, 1.0, N, 15.0, 0.0,
                                             1e9, &of_all);
    st_test_true(ns > 0 && ns < of, "%s: the Omega of %g-%g Hz mix the rings "
                 "(%zu of %zu on the 15-unit sub-ring; %zu of %zu of the "
                 "lattice)", what, lo_short, hi_short, ns, of, ns_all, of_all);
    st_moving *m[2] = {NULL, NULL};
    st_error e;
    for (int r = 0; r < 2; r++) {
        st_moving_opts o;
        st_moving_opts_init(&o);
        o.harmonics = N;
        o.fmin = fmin;
        int rc = r == 0 ? st_moving_solve(t, &o, fmax, 1.0, &m[r], &e)
                        : st_moving_solve_ring(t, &o, fmax, 1.0, 2.0, &m[r],
                                               &e);
        if (rc != ST_OK) {
            st_test_true(0, "%s: %s", what, e.msg);
            st_moving_free(m[0]);
            st_track_free(t);
            return;
        }
    }
    double bdb, bat, rr, rat;
    st_test_moving_psd_worst(m[0], m[1], band_lo, band_hi, &bdb, &bat, &rr,
                             &rat);
    st_test_le(bdb, 0.01, "%s, 1 Hz grid, N = %d, 8 wheels: force PSD, a ring "
               "per Omega vs twice the rule's uniform ring, worst |dL| over "
               "the one-third octaves %g-%g Hz and the wheels, dB (at %g Hz)",
               what, N, st_third_octave_centre(band_lo),
               st_third_octave_centre(band_hi), bat);
    st_test_le(rr, 0.01, "... worst relative difference at a row between "
               "those bands' edges (at %g Hz)", rat);
    st_moving_free(m[0]);
    st_moving_free(m[1]);
    st_track_free(t);
}

int main(void)
{
    test_identity();
    st_case c;
    /* (a) 630 and 800 Hz bands (561-891 Hz): Ω of 500-1000 Hz */
    st_test_moving_case(&c, ST_BED_PLATE, 300.0, 900.0);
    check("(a) reference plate track, 300 km/h", &c, 560.0, 900.0, 4, -2, -1,
          500.0, 1000.0);
    /* (b) 25-316 Hz bands: the slab bounce's Ω and above */
    st_test_moving_case(&c, ST_BED_PLATE, 300.0, 400.0);
    c.isolating_layer.k = 25e6; /* the damping mat, cases/crts3_damping.ini */
    check("(b) damping mat (25 MPa/m), 300 km/h", &c, 20.0, 400.0, 6, -16, -5,
          20.0, 400.0);
    /* (c) 630 and 800 Hz bands at 100 km/h, the lattice to 1000 Hz (its
     * rule's ring then sees the pinned-pinned wave: 30 units, r = 6) */
    st_test_moving_case(&c, ST_BED_PLATE, 100.0, 1000.0);
    check("(c) reference plate track, 100 km/h", &c, 500.0, 1000.0, 4, -2, -1,
          500.0, 1000.0);
    return st_test_summary();
}
