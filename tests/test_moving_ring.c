/* tests/test_moving_ring.c — the rough-rail Doppler lattice's ring against
 * the wheel separations (issue 10, docs/MOVING.md "The ring against the
 * wheel separations"): on the damping mat (isolating layer 25 MPa/m, the
 * slab bounce's slow wave, 1.085 dB/m at 33 Hz) the default ring (the
 * decay rule: 21 units) against at least twice its units (the lattice
 * refined, and thinned, to 42 or more), reference train at 300 km/h,
 * 8 wheels, to 200 Hz: the force PSD of every wheel within 0.01 dB in every one-third octave 20–200 Hz
 * and within 1 % at every row of the same range; on the 0.5 Hz grid (v/δ
 * 29 units, no longer thinned to 14.5) and on the grid f_L/21, whose v/δ
 * ring is the rule's 21 units exactly (no slack).  A convergence check:
 * the ring's images are an error the longer ring removes, so the two agree
 * only if the default ring is converged (the 15-unit ring of the 1 Hz grid
 * was 9 % off at single rows).  And on grids whose v/δ ring is refined
 * (doppler.c lattice_thin): the 1 Hz grid (15 units, r = 2: 30; it was
 * refined to 45) and f_L/9 (9 units, r = 5 and thinned by sk = 2: 22.5,
 * the rows between the kept Ω on the residue q sk ≡ i − off mod r). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "slabtrack.h"
#include "st_test.h"
#include "../src/force/force_impl.h"

#define FMAX 200.0

/* Worst one-third octave |ΔL| (dB) over 20–200 Hz and worst row |Δ|/ref
 * over the same range, every wheel, of the force PSDs of a and b. */
static void compare(const st_moving *a, const st_moving *b, double *band_db,
                    double *band_at, double *row_rel, double *row_at)
{
    size_t nk = st_moving_n_freq(a), nw = st_moving_n_wheels(a);
    double *f = malloc(nk * sizeof *f), *sr = malloc(nk * sizeof *sr);
    double *pa = malloc(nk * nw * sizeof *pa), *pb = malloc(nk * nw * sizeof *pb);
    double *ca = malloc(nk * sizeof *ca), *cb = malloc(nk * sizeof *cb);
    double lo_edge = st_third_octave_centre(-17) * pow(2.0, -1.0 / 6.0);
    double hi_edge = st_third_octave_centre(-7) * pow(2.0, 1.0 / 6.0);
    for (size_t k = 0; k < nk; k++) {
        f[k] = st_moving_freq(a, k);
        sr[k] = 1.0;
    }
    st_moving_psd(a, sr, pa);
    st_moving_psd(b, sr, pb);
    *band_db = 0.0, *row_rel = 0.0, *band_at = 0.0, *row_at = 0.0;
    for (size_t j = 0; j < nw; j++) {
        for (size_t k = 0; k < nk; k++) {
            ca[k] = pa[k * nw + j];
            cb[k] = pb[k * nw + j];
            double d = fabs(ca[k] / cb[k] - 1.0);
            if (f[k] >= lo_edge && f[k] <= hi_edge && !(d <= *row_rel))
                *row_rel = d, *row_at = f[k];
        }
        for (int band = -17; band <= -7; band++) { /* 20 .. 200 Hz */
            double fc = st_third_octave_centre(band);
            double lo = fc * pow(2.0, -1.0 / 6.0), hi = fc * pow(2.0, 1.0 / 6.0);
            double d = fabs(10.0 * log10(st_band_integral(f, ca, nk, lo, hi) /
                                         st_band_integral(f, cb, nk, lo, hi)));
            if (!(d <= *band_db))
                *band_db = d, *band_at = fc;
        }
    }
    free(f), free(sr), free(pa), free(pb), free(ca), free(cb);
}

static void check(const st_track *t, double df, const char *grid)
{
    st_moving *m[2] = {NULL, NULL};
    static const double scale[2] = {1.0, 2.0};
    st_error e;
    for (int r = 0; r < 2; r++) {
        st_moving_opts o;
        st_moving_opts_init(&o);
        o.harmonics = 10;
        if (st_moving_solve_ring(t, &o, FMAX, df, scale[r], &m[r], &e) !=
            ST_OK) {
            st_test_true(0, "damping mat, %s, ring x%g: %s", grid, scale[r],
                         e.msg);
            st_moving_free(m[0]);
            return;
        }
    }
    double bdb, bat, rr, rat;
    compare(m[0], m[1], &bdb, &bat, &rr, &rat);
    st_test_le(bdb, 0.01, "damping mat, 300 km/h, 8 wheels, %s: force PSD, "
               "default ring vs twice its units, worst |dL| over the "
               "one-third octaves 20-200 Hz and the wheels, dB (at %g Hz)",
               grid, bat);
    st_test_le(rr, 0.01, "... worst relative difference at a row 18-224 Hz "
               "(at %g Hz)", rat);
    st_moving_free(m[0]);
    st_moving_free(m[1]);
}

int main(void)
{
    st_case c;
    st_case_reference(&c);
    c.isolating_layer.k = 25e6; /* the damping mat of cases/crts3_damping.ini */
    c.solver.fmax = FMAX + 11.0 * c.vehicle.speed / st_case_period(&c);
    st_track *t;
    st_error e;
    if (st_track_alloc(&c, &t, &e) != ST_OK) {
        st_test_true(0, "damping-mat track: %s", e.msg);
        return st_test_summary();
    }
    double fL = c.vehicle.speed / st_case_period(&c);
    check(t, 0.5, "0.5 Hz grid");
    check(t, fL / 21.0, "grid f_L/21 (v/delta ring = the rule's 21 units)");
    check(t, 1.0, "1 Hz grid (v/delta ring 15 units, refined 2x: 30)");
    check(t, fL / 9.0, "grid f_L/9 (v/delta ring 9 units, refined 5x and "
          "thinned 2x: 22.5)");
    st_track_free(t);
    return st_test_summary();
}
