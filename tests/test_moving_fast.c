/* tests/test_moving_fast.c — regression guard of the moving formulation's
 * fast path (issue 10): the receptance harmonics from one force per
 * position and the wheels' separations, the κ lattice thinned to its
 * ring, against the path before (square groups of every wheel pair, the
 * full lattice; st_moving_opts.reference), on the rigid, beam and plate
 * beds at 300 and 100 km/h: the force PSD of every wheel within 0.01 dB in
 * every one-third octave 20–200 Hz; and on a grid of 0.5 Hz (20–50 Hz),
 * where the fast path thins the κ lattice; and on a cell without mirror
 * symmetry (the fasteners off the slab's centre); and the moving bed and
 * impact power (the bed power's lattice on κ ≥ 0) on the beam and plate
 * beds, within 0.01 dB in the same bands.  A guard only: the independent checks
 * of the formulation (the smeared track's closed form, the time domain)
 * are in test_moving.c and test_timedomain.c. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "moving_compare.h"
#include "slabtrack.h"
#include "st_test.h"

#define FMAX 250.0
#define DF 2.0

/* The largest |ΔL| (dB) over the one-third octaves 20 Hz .. band_hi of
 * the PSDs a and b (nk rows at f, column j of nc). */
static double worst_band_db(const double *f, const double *a, const double *b,
                            size_t nk, size_t nc, size_t j, int band_hi,
                            double *at)
{
    return st_test_worst_band_db(f, a, b, nk, nc, j, -17, band_hi, at);
}

/* The moving bed power and the impact power of wheel 1, fast path (the
 * bed power's lattice on κ ≥ 0 of a mirror-symmetric cell) against the
 * reference (both signs of κ, the grid from x = 0). */
static void guard_power(const st_track *t, st_moving *const m[2],
                        const char *name, double kmh, int band_hi)
{
    size_t nk = st_moving_n_freq(m[0]), nw = st_moving_n_wheels(m[0]);
    double *sr = malloc(nk * sizeof *sr), *f = malloc(nk * sizeof *f);
    double *bed[2], *imp[2];
    st_error e;
    int ok = 1;
    for (size_t k = 0; k < nk; k++) {
        f[k] = st_moving_freq(m[0], k);
        sr[k] = 1e-12;
    }
    for (int r = 0; r < 2; r++) {
        bed[r] = malloc(nk * sizeof *bed[r]);
        imp[r] = malloc(nk * nw * sizeof *imp[r]);
        if (ok && st_moving_power_psd(t, m[r], sr, 0.0, bed[r], imp[r], &e) !=
                      ST_OK) {
            st_test_true(0, "%s, %g km/h, moving power: %s", name, kmh, e.msg);
            ok = 0;
        }
    }
    if (ok) {
        double at = 0.0, w = worst_band_db(f, bed[0], bed[1], nk, 1, 0,
                                            band_hi, &at);
        st_test_le(w, 0.01, "%s bed, %g km/h: moving track-bed power, fast "
                   "path vs the path before, worst |dL| over the one-third "
                   "octaves 20-%.0f Hz, dB (at %g Hz)", name, kmh,
                   st_third_octave_centre(band_hi), at);
        w = worst_band_db(f, imp[0], imp[1], nk, nw, 0, band_hi, &at);
        st_test_le(w, 0.01, "%s bed, %g km/h: impact power of wheel 1, fast "
                   "path vs the path before, worst |dL| over the same bands, "
                   "dB (at %g Hz)", name, kmh, at);
    }
    for (int r = 0; r < 2; r++)
        free(bed[r]), free(imp[r]);
    free(sr), free(f);
}

/* The largest |ΔL| (dB) over bands and wheels, fast against reference. */
static double worst_db(const st_moving *a, const st_moving *b, int band_hi,
                       double *at)
{
    double worst;
    st_test_moving_psd_worst(a, b, -17, band_hi, &worst, at, NULL, NULL);
    return worst;
}

static void guard_shift(st_bed_model bed, const char *name, double kmh,
                        double fmax_out, double df, int band_hi, double shift)
{
    st_case c;
    st_test_moving_case(&c, bed, kmh, fmax_out);
    c.slab.first_fastener += shift;
    st_track *t;
    st_error e;
    if (st_track_alloc(&c, &t, &e) != ST_OK) {
        st_test_true(0, "%s track: %s", name, e.msg);
        return;
    }
    st_moving *m[2] = {NULL, NULL};
    for (int r = 0; r < 2; r++) {
        st_moving_opts o = {.harmonics = 10, .reference = r};
        if (st_moving_solve(t, &o, fmax_out, df, &m[r], &e) != ST_OK) {
            st_test_true(0, "%s, %g km/h, %s path: %s", name, kmh,
                         r ? "reference" : "fast", e.msg);
            st_moving_free(m[0]);
            st_track_free(t);
            return;
        }
    }
    double at = 0.0, w = worst_db(m[0], m[1], band_hi, &at);
    st_test_le(w, 0.01, "%s bed, %g km/h, 8 wheels, df %g Hz: moving force "
               "PSD, fast path vs the path before issue 10, worst |dL| over "
               "the one-third octaves 20-%.0f Hz and the wheels, dB (at %g "
               "Hz)", name, kmh, df, st_third_octave_centre(band_hi), at);
    if (bed != ST_BED_RIGID && df >= 1.0)
        guard_power(t, m, name, kmh, band_hi);
    st_moving_free(m[0]);
    st_moving_free(m[1]);
    st_track_free(t);
}

static void guard(st_bed_model bed, const char *name, double kmh,
                  double fmax_out, double df, int band_hi)
{
    guard_shift(bed, name, kmh, fmax_out, df, band_hi, 0.0);
}

int main(void)
{
    static const double speeds[2] = {300.0, 100.0};
    for (int s = 0; s < 2; s++) { /* bands to 200 Hz */
        guard(ST_BED_RIGID, "rigid", speeds[s], FMAX, DF, -7);
        guard(ST_BED_BEAM, "beam", speeds[s], FMAX, DF, -7);
        guard(ST_BED_PLATE, "plate", speeds[s], FMAX, DF, -7);
    }
    /* a fine grid: the lattice's ring (about 27 units) thinned to 13 */
    guard(ST_BED_PLATE, "plate", 300.0, 60.0, 0.5, -13);
    /* the fasteners 0.05 m off the slab's centre: no mirror symmetry, the
     * fast lattice solves both signs of kappa */
    guard_shift(ST_BED_PLATE, "plate (fasteners off-centre)", 300.0, FMAX, DF,
                -7, 0.05);
    return st_test_summary();
}
