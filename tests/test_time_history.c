/* tests/test_time_history.c — synthesised time histories against their
 * spectra: exact Parseval over the record, the RMS against the integral of
 * the PSD on the output grid, the roughness PSD re-estimated by Welch, and
 * reproducibility from the seed. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "slabtrack.h"
#include "st_test.h"

int main(void)
{
    st_case c;
    st_case_reference(&c);
    c.slab.model = ST_BED_RIGID;
    c.vehicle.model = ST_VEHICLE_WHEEL;
    st_error e;
    st_track *t;
    st_roughness *rough;
    if (st_track_alloc(&c, &t, &e) || st_roughness_alloc(&c, &rough, &e)) {
        st_test_true(0, "set-up: %s", e.msg);
        return st_test_summary();
    }
    st_force_ws *ws = st_force_ws_alloc(t, &e);
    double T = 8.0, v = c.vehicle.speed;
    size_t k0 = 8, k1 = 1000 * 8, nk = k1 - k0 + 1, nt = 32768; /* 1-1000 Hz */
    double *sr = malloc(nk * sizeof *sr), *r = malloc(nt * sizeof *r);
    double *F = malloc(nt * sizeof *F), *r2 = malloc(nt * sizeof *r2);
    double *F2 = malloc(nt * sizeof *F2);
    double complex *H = malloc(nk * sizeof *H);
    double ms_r = 0, ms_f = 0;
    for (size_t k = 0; k < nk; k++) {
        double f = (double)(k0 + k) / T;
        sr[k] = st_roughness_psd_f(rough, f, v);
        st_force_stationary(t, ws, f, &H[k], NULL, &e);
        ms_r += sr[k] / T;
        ms_f += sr[k] * creal(H[k] * conj(H[k])) / T;
    }
    st_time_history(T, k0, nk, sr, H, 1, 12345, nt, r, F, &e);
    double tr = 0, tf = 0;
    for (size_t n = 0; n < nt; n++) {
        tr += r[n] * r[n] / nt;
        tf += F[n] * F[n] / nt;
    }
    st_test_rel(tr, ms_r, 1e-9, "roughness record: mean square vs sum of "
                "S_r(f_k)/T over the bins (exact Parseval, m^2)");
    st_test_rel(tf, ms_f, 1e-9, "force record: mean square vs sum of "
                "|F/r|^2 S_r(f_k)/T (exact Parseval, N^2)");
    /* RMS against the integral of the force PSD on a 1 Hz grid, as the
     * force command reports it. */
    size_t ng = 1000;
    double *fg = malloc(ng * sizeof *fg), *sg = malloc(ng * sizeof *sg);
    for (size_t i = 0; i < ng; i++) {
        double complex Fi;
        fg[i] = 1.0 + (double)i;
        st_force_stationary(t, ws, fg[i], &Fi, NULL, &e);
        sg[i] = creal(Fi * conj(Fi)) * st_roughness_psd_f(rough, fg[i], v);
    }
    double ms_grid = st_band_integral(fg, sg, ng, 1.0, 1000.0);
    st_test_rel(sqrt(tf), sqrt(ms_grid), 0.01, "force RMS of the record vs "
                "sqrt of the PSD integral on the 1 Hz grid (N)");
    /* Welch re-estimate of the roughness PSD in one-third octaves. */
    size_t seg = 4096, nout;
    double dt = T / nt, *psd = malloc((seg / 2 + 1) * sizeof *psd);
    st_welch_psd(r, nt, dt, seg, psd, &nout, &e);
    double df = 1.0 / (seg * dt), worst = 0;
    double *fw = malloc(nout * sizeof *fw);
    for (size_t i = 0; i < nout; i++)
        fw[i] = (double)i * df;
    for (int k = -16; k <= -1; k++) { /* 25 Hz .. 800 Hz */
        double lo, hi;
        st_third_octave_edges(k, &lo, &hi);
        double est = st_band_integral(fw, psd, nout, lo, hi), ref = 0;
        for (size_t q = 0; q < nk; q++) {
            double f = (double)(k0 + q) / T;
            if (f >= lo && f < hi)
                ref += sr[q] / T;
        }
        worst = fmax(worst, fabs(10 * log10(est / ref)));
    }
    st_test_le(worst, 1.0, "roughness record: Welch PSD (Hann, 4096 points, "
               "14 segments) in the one-third octaves 31.5-794 Hz vs the "
               "spectrum: worst band difference (dB; 1 dB covers the "
               "estimator's scatter)");
    st_time_history(T, k0, nk, sr, H, 1, 12345, nt, r2, F2, &e);
    st_test_true(memcmp(r, r2, nt * sizeof *r) == 0 &&
                     memcmp(F, F2, nt * sizeof *F) == 0,
                 "the same seed gives the same record, bit for bit");
    st_time_history(T, k0, nk, sr, H, 1, 54321, nt, r2, F2, &e);
    st_test_true(memcmp(r, r2, nt * sizeof *r) != 0,
                 "another seed gives another record");
    free(sr), free(r), free(F), free(r2), free(F2), free(H), free(fg), free(sg);
    free(psd), free(fw);
    st_force_ws_free(ws);
    st_roughness_free(rough);
    st_track_free(t);
    return st_test_summary();
}
