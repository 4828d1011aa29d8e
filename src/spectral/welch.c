/* src/spectral/welch.c — Welch estimate of a one-sided PSD with FFTW.
 *
 * The record is cut into segments of seg points overlapping by half
 * (hop seg/2; a tail shorter than a hop is left out).  Each segment has its
 * least-squares straight line removed, is multiplied by the periodic Hann
 * window w_j = (1 − cos(2πj/seg))/2 and transformed (FFTW r2c).  With
 * U = Σ w_j², K segments and X_k the transform of segment s,
 *
 *     psd[k] = c_k dx / (U K) Σ_s |X_k|²,   c_k = 1 at k = 0 and seg/2, else 2.
 *
 * Normalisation (Parseval): Σ_k psd[k] Δf with Δf = 1/(seg dx) equals the
 * average over the segments of Σ_j w_j² d_j² / U, d the detrended segment:
 * the Hann-weighted variance of the record, which for a stationary record
 * is an unbiased estimate of its variance.  A white record of variance σ²
 * gives psd = σ²/(f_s/2) = 2σ² dx.
 *
 * Why a linear detrend rather than only the mean: roughness and track
 * profiles are red (S_n ∝ n^-3 and steeper), so the wavelengths longer than
 * a segment appear in it as an offset and a slope whose window leakage would
 * swamp the lowest bins.  Removing the line leaves their curvature, whose
 * leakage falls off fast enough above bin 2 (docs/ROUGHNESS_MODELS.md gives
 * the usable band).
 *
 * FFTW's planner is not thread-safe: planning is done inside the named
 * OpenMP critical section "st_fftw_planner"; execution is thread-safe. */
#include <complex.h>
#include <math.h>
#include <string.h>

#include <fftw3.h> /* after <complex.h>: fftw_complex is double complex */

#include "st_impl.h"

/* Least-squares line through (j, y_j), j = 0..m-1, subtracted into d. */
static void detrend(const double *y, size_t m, double *d)
{
    double jm = 0.5 * (double)(m - 1), ym = 0.0, sxy = 0.0, sxx = 0.0;
    for (size_t j = 0; j < m; j++)
        ym += y[j];
    ym /= (double)m;
    for (size_t j = 0; j < m; j++) {
        double t = (double)j - jm;
        sxy += t * (y[j] - ym);
        sxx += t * t;
    }
    double slope = sxx > 0.0 ? sxy / sxx : 0.0;
    for (size_t j = 0; j < m; j++)
        d[j] = y[j] - ym - slope * ((double)j - jm);
}

int st_welch_psd(const double *x, size_t n, double dx, size_t seg,
                 double *psd, size_t *n_out, st_error *err)
{
    if (!x || !psd || !n_out)
        ST_ERROR(err, ST_EINVAL, "st_welch_psd: NULL argument");
    if (seg < 8 || n < seg)
        ST_ERROR(err, ST_EINVAL,
                 "st_welch_psd: %zu samples with segments of %zu: need "
                 "seg >= 8 and at least seg samples",
                 n, seg);
    if (!(dx > 0.0) || !isfinite(dx))
        ST_ERROR(err, ST_EINVAL, "st_welch_psd: step dx = %g is not > 0", dx);

    size_t nk = seg / 2 + 1, hop = seg / 2;
    size_t nseg = (n - seg) / hop + 1;
    double *w = fftw_malloc(sizeof(double) * seg);
    double *in = fftw_malloc(sizeof(double) * seg);
    fftw_complex *out = fftw_malloc(sizeof(fftw_complex) * nk);
    fftw_plan plan = NULL;
    if (w && in && out) {
#pragma omp critical(st_fftw_planner)
        plan = fftw_plan_dft_r2c_1d((int)seg, in, out, FFTW_ESTIMATE);
    }
    if (!plan) {
        fftw_free(w);
        fftw_free(in);
        fftw_free(out);
        ST_ERROR(err, ST_ENOMEM, "st_welch_psd: FFTW plan of %zu points",
                 seg);
    }

    double U = 0.0;
    for (size_t j = 0; j < seg; j++) {
        w[j] = 0.5 * (1.0 - cos(2.0 * M_PI * (double)j / (double)seg));
        U += w[j] * w[j];
    }
    memset(psd, 0, sizeof(double) * nk);
    for (size_t s = 0; s < nseg; s++) {
        detrend(x + s * hop, seg, in);
        for (size_t j = 0; j < seg; j++)
            in[j] *= w[j];
        fftw_execute(plan);
        for (size_t k = 0; k < nk; k++) {
            double re = creal(out[k]), im = cimag(out[k]);
            psd[k] += re * re + im * im;
        }
    }
    for (size_t k = 0; k < nk; k++) {
        double c = (k == 0 || 2 * k == seg) ? 1.0 : 2.0;
        psd[k] *= c * dx / (U * (double)nseg);
    }
    *n_out = nk;

#pragma omp critical(st_fftw_planner)
    fftw_destroy_plan(plan);
    fftw_free(w);
    fftw_free(in);
    fftw_free(out);
    return ST_OK;
}
