/* tests/test_moving_band.c — regression guard of the band-limited moving
 * formulation (issue 10, st_moving_opts.fmin): only the Ω_k whose
 * sidebands reach the band, their receptance harmonics and the κ lattice
 * rows and columns those use are computed.  Against the full solve from
 * 0 Hz (fmin = 0, the path before) on the rigid, beam and plate beds at
 * 300 km/h (50–56 Hz at 0.5 Hz: the thinned lattice, sk = 2) and 100 km/h
 * (50–51.5 Hz at 1 Hz: the refined lattice, r = 3), the force PSD of
 * every wheel within 0.01 dB at every frequency of the band (stricter
 * than the one-third octaves: no one-third octave fits in a band narrower
 * than f_L, and a wider band leaves nothing out); with the bed power
 * (opts.power) on the beam and plate beds at 100 km/h, 150–160 Hz, the
 * impact power of the train and the track-bed power too; and 20–25 Hz at
 * 0.25 Hz on the plate at 300 km/h (sk = 4).  Each case also checks that
 * the band left something out (else it guards nothing).  A guard only:
 * the independent checks of the formulation (the smeared track's closed
 * form, the time domain) are in test_moving.c and test_timedomain.c. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "slabtrack.h"
#include "moving_compare.h"
#include "st_test.h"

typedef struct {
    double *force, *impact, *bed; /* nk × nw, nk × nw, nk */
} spectra;

static int spectra_of(const st_track *t, const st_moving *m, int power,
                      spectra *s, st_error *e)
{
    size_t nk = st_moving_n_freq(m), nw = st_moving_n_wheels(m);
    double *sr = malloc(nk * sizeof *sr);
    s->force = malloc(nk * nw * sizeof *s->force);
    s->impact = power ? malloc(nk * nw * sizeof *s->impact) : NULL;
    s->bed = power ? malloc(nk * sizeof *s->bed) : NULL;
    for (size_t k = 0; k < nk; k++)
        sr[k] = 1e-12 / (1.0 + st_moving_freq(m, k)); /* any smooth PSD */
    st_moving_psd(m, sr, s->force);
    int rc = power ? st_moving_power_psd(t, m, sr, 0.0, s->bed, s->impact, e)
                   : ST_OK;
    free(sr);
    return rc;
}

static void spectra_free(spectra *s)
{
    free(s->force), free(s->impact), free(s->bed);
}

/* The largest |10 lg(a/b)| over the rows k ≥ k0 (of nc columns each,
 * or their sums when sum), *at the frequency of the worst row. */
static double worst_db(const double *a, const double *b, size_t k0, size_t nk,
                       size_t nc, int sum, const double *f, double *at)
{
    double w = 0.0;
    for (size_t k = k0; k < nk; k++)
        for (size_t c = 0; c < (sum ? 1 : nc); c++) {
            double sa = 0.0, sb = 0.0;
            for (size_t z = sum ? 0 : c; z < (sum ? nc : c + 1); z++)
                sa += a[k * nc + z], sb += b[k * nc + z];
            double d = fabs(10.0 * log10(sa / sb));
            if (!(d <= w))
                w = d, *at = f[k];
        }
    return w;
}

/* The band-limited solve against the full one on [fmin, ftop] at df: the
 * force PSD of every wheel, and with power the impact power of the train
 * and the track-bed power, at every frequency of the band. */
static void guard(st_bed_model bed, const char *name, double kmh, double fmin,
                  double ftop, double df, int power)
{
    st_case c;
    st_test_moving_case(&c, bed, kmh, ftop);
    st_track *t;
    st_error e;
    if (st_track_alloc(&c, &t, &e) != ST_OK) {
        st_test_true(0, "%s track: %s", name, e.msg);
        return;
    }
    st_moving *m[2] = {NULL, NULL};
    spectra s[2] = {{0}, {0}};
    int ok = 1;
    for (int b = 0; ok && b < 2; b++) {
        st_moving_opts o = {.harmonics = 10, .fmin = b ? fmin : 0.0,
                            .power = power};
        ok = st_moving_solve(t, &o, ftop, df, &m[b], &e) == ST_OK &&
             spectra_of(t, m[b], power, &s[b], &e) == ST_OK;
        if (!ok)
            st_test_true(0, "%s, %g km/h, %s solve: %s", name, kmh,
                         b ? "band-limited" : "full", e.msg);
    }
    size_t nk = ok ? st_moving_n_freq(m[0]) : 0;
    size_t nw = ok ? st_moving_n_wheels(m[0]) : 0, left_out = 0, k0 = 0;
    double *f = malloc((nk + 1) * sizeof *f);
    for (size_t k = 0; k < nk; k++) {
        f[k] = st_moving_freq(m[0], k);
        int zero = 1;
        for (size_t j = 0; j < nw; j++)
            zero &= st_moving_force(m[1], k, 0, j) == 0.0;
        left_out += (size_t)zero;
        if (f[k] < fmin)
            k0 = k + 1;
    }
    if (ok) {
        double af = 0.0, ai = 0.0, ab = 0.0;
        st_test_true(left_out > 0, "%s bed, %g km/h, %g-%g Hz at %g Hz%s: "
                     "the band-limited solve left out %zu of %zu Omega_k",
                     name, kmh, fmin, ftop, df, power ? ", with power" : "",
                     left_out, nk);
        double wf = worst_db(s[1].force, s[0].force, k0, nk, nw, 0, f, &af);
        st_test_le(wf, 0.01, "%s bed, %g km/h, %g-%g Hz at %g Hz, 8 wheels: "
                   "force PSD, band-limited vs full solve, worst |dL| over "
                   "the %zu frequencies of the band and the wheels, dB (at "
                   "%.4g Hz)", name, kmh, fmin, ftop, df, nk - k0, af);
        if (power) {
            double wi = worst_db(s[1].impact, s[0].impact, k0, nk, nw, 1, f,
                                 &ai);
            st_test_le(wi, 0.01, "%s bed, %g km/h: impact power of the "
                       "train, band-limited vs full, worst |dL| over the "
                       "band, dB (at %.4g Hz)", name, kmh, ai);
        }
        if (power && bed != ST_BED_RIGID) {
            double wb = worst_db(s[1].bed, s[0].bed, k0, nk, 1, 1, f, &ab);
            st_test_le(wb, 0.01, "%s bed, %g km/h: track-bed power, "
                       "band-limited vs full, worst |dL| over the band, dB "
                       "(at %.4g Hz)", name, kmh, ab);
        }
    }
    free(f);
    for (int b = 0; b < 2; b++) {
        spectra_free(&s[b]);
        st_moving_free(m[b]);
    }
    st_track_free(t);
}

int main(void)
{
    static const st_bed_model beds[3] = {ST_BED_RIGID, ST_BED_BEAM,
                                         ST_BED_PLATE};
    static const char *names[3] = {"rigid", "beam", "plate"};
    for (int b = 0; b < 3; b++) {
        /* narrower than f_L = 14.7 Hz: the thinned lattice (sk = 2) */
        guard(beds[b], names[b], 300.0, 50.0, 56.0, 0.5, 0);
        /* f_L = 4.9 Hz on a 1 Hz grid: the refined lattice (r = 3) */
        guard(beds[b], names[b], 100.0, 50.0, 51.5, 1.0, 0);
    }
    /* with the bed power: Omega_k within N f_L + v kappa_max / 2 pi
     * (102 Hz) of the band */
    guard(ST_BED_BEAM, "beam", 100.0, 150.0, 160.0, 1.0, 1);
    guard(ST_BED_PLATE, "plate", 100.0, 150.0, 160.0, 1.0, 1);
    /* a fine grid (the thinned lattice, sk = 4) */
    guard(ST_BED_PLATE, "plate", 300.0, 20.0, 25.0, 0.25, 0);
    return st_test_summary();
}
