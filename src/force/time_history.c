/* src/force/time_history.c — time histories consistent with the
 * spectra, for cross-checking time-domain codes.
 *
 * The roughness is a sum of cosines at the bins f_k = k/T of the record,
 *     r(t) = Σ_k a_k cos(2π f_k t + φ_k),   a_k = sqrt(2 S_r(f_k) / T),
 * with independent phases φ_k uniform on [0, 2π) from GSL's mt19937 seeded
 * by the user (so a seed reproduces a record exactly), and each force is
 * the same sum through its transfer function H_j(f_k) = F_j / r.  Both are
 * evaluated at once by one inverse real FFT (FFTW c2r) per signal.  By
 * construction the record's mean square equals Σ_k a_k²/2 = Σ S Δf, the
 * PSD sampled at the bins (Parseval, exact for the record); the record is
 * periodic in T. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <complex.h>
#include <fftw3.h>
#include <gsl/gsl_rng.h>

#include "st_impl.h"
#include "gsl_scope.h"

int st_time_history(double T, size_t k0, size_t nk, const double *sr,
                    const double complex *H, size_t nw, unsigned long seed,
                    size_t nt, double *r, double *F, st_error *err)
{
    if (!(T > 0.0) || nt < 2 * (k0 + nk) + 2 || nk == 0)
        ST_ERROR(err, ST_EINVAL, "time history: %zu samples cannot carry "
                 "bins up to %zu (need >= %zu)", nt, k0 + nk,
                 2 * (k0 + nk) + 2);
    size_t nc = nt / 2 + 1;
    double *phi = malloc(nk * sizeof *phi);
    fftw_complex *X = fftw_malloc(nc * sizeof *X);
    double *out = fftw_malloc(nt * sizeof *out);
    gsl_rng *rng = st_gsl_rng_alloc(gsl_rng_mt19937);
    fftw_plan p = NULL;
    if (phi && X && out && rng) {
#pragma omp critical(st_fftw_planner)
        p = fftw_plan_dft_c2r_1d((int)nt, X, out, FFTW_ESTIMATE);
    }
    if (!p) {
        free(phi), fftw_free(X), fftw_free(out);
        gsl_rng_free(rng);
        ST_ERROR(err, ST_ENOMEM, "time history: out of memory");
    }
    gsl_rng_set(rng, seed);
    for (size_t k = 0; k < nk; k++)
        phi[k] = 2.0 * M_PI * gsl_rng_uniform(rng);
    /* c2r computes out[n] = Σ_k X_k e^{2πikn/N} over the full Hermitian
     * spectrum, i.e. X_0 + 2 Re Σ_{k>0} X_k e^{...}: X_k = c_k/2. */
    for (size_t s = 0; s <= nw; s++) {
        memset(X, 0, nc * sizeof *X);
        for (size_t k = 0; k < nk; k++) {
            double a = sqrt(2.0 * sr[k] / T);
            double complex c = a * cexp(I * phi[k]);
            if (s > 0)
                c *= H[k * nw + (s - 1)];
            X[k0 + k] = 0.5 * c;
        }
        fftw_execute(p);
        double *dst = s == 0 ? r : F + (s - 1) * nt;
        memcpy(dst, out, nt * sizeof *dst);
    }
#pragma omp critical(st_fftw_planner)
    fftw_destroy_plan(p);
    free(phi), fftw_free(X), fftw_free(out);
    gsl_rng_free(rng);
    return ST_OK;
}
