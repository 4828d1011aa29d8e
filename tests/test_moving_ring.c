/* tests/test_moving_ring.c — the rough-rail Doppler lattice's ring against
 * the wheel separations (issue 10, docs/MOVING.md "The ring against the
 * wheel separations"): on the damping mat (isolating layer 25 MPa/m, the
 * slab bounce's slow wave, 1.085 dB/m at 33 Hz) the default ring (the
 * decay rule: 21 units; since session 10 a ring per Ω, st_moving_solve,
 * the slab bounce's Ω on the whole ring) against at least twice its units
 * for every Ω (the lattice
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

#include "moving_compare.h"
#include "slabtrack.h"
#include "st_test.h"
#include "../src/force/force_impl.h"

#define FMAX 200.0

static void check(const st_track *t, double df, const char *grid)
{
    st_moving *m[2] = {NULL, NULL};
    static const double scale[2] = {1.0, 2.0};
    st_error e;
    for (int r = 0; r < 2; r++) {
        st_moving_opts o;
        st_moving_opts_init(&o);
        o.harmonics = 10;
        /* the default (a ring per Ω, session 10) against the rule's ring
         * doubled for every Ω */
        int rc = r == 0 ? st_moving_solve(t, &o, FMAX, df, &m[r], &e)
                        : st_moving_solve_ring(t, &o, FMAX, df, scale[r],
                                               &m[r], &e);
        if (rc != ST_OK) {
            st_test_true(0, "damping mat, %s, ring x%g: %s", grid, scale[r],
                         e.msg);
            st_moving_free(m[0]);
            return;
        }
    }
    double bdb, bat, rr, rat;
    /* the one-third octaves 20 .. 200 Hz, the rows between their edges */
    st_test_moving_psd_worst(m[0], m[1], -17, -7, &bdb, &bat, &rr, &rat);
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
