/* src/response/response_history.c — a synthesised passage at fixed points:
 * from its Fourier transform on the lattice rows to sampled displacement,
 * velocity and acceleration records, their running RMS and peaks
 * (docs/RESPONSE.md "Time history").
 *
 * The rows f_i = (i + ½) Δ are the odd bins of a grid of Δ/2, so one
 * inverse real FFT (FFTW c2r) of length 8·rows over 2/Δ gives
 *     u(t_n) = 2 Re Σ_i X(f_i) Δ e^{2πi f_i t_n},  t_n = n dt,
 * (Parseval: ∫ u² dt over 1/Δ = 2 Σ_i |X_i|² Δ, the record's energy); the
 * record is anti-periodic in 1/Δ (u(t + 1/Δ) = −u(t)) and the first half
 * period is kept: four samples per period of the top row. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <complex.h>
#include <fftw3.h>

#include "response_history.h"

#define OVERSAMPLE 4 /* samples per period of the highest row */

/* max |x| and the running RMS maximum of x[n stride], n < nt. */
static void record_stats(const double *x, size_t nt, size_t stride, double dt,
                         double *peak, double *rms_max)
{
    size_t w = (size_t)floor(ST_RESPONSE_RMS_WINDOW / dt + 0.5);
    if (w < 1)
        w = 1;
    double s = 0.0, best = 0.0, pk = 0.0;
    for (size_t n = 0; n < nt; n++) {
        double v = x[n * stride];
        pk = fmax(pk, fabs(v));
        s += v * v;
        if (n >= w) {
            double o = x[(n - w) * stride];
            s -= o * o;
        }
        best = fmax(best, s);
    }
    *peak = pk;
    *rms_max = sqrt(fmax(best, 0.0) * dt / ST_RESPONSE_RMS_WINDOW);
}

int st_response_records(const double complex *spec, size_t rows, size_t n_at,
                        double drow, const double *shift_s, st_response *r,
                        st_error *err)
{
    size_t Mt = (size_t)OVERSAMPLE * 2 * rows, nt = Mt / 2, nc = Mt / 2 + 1;
    double dt = 1.0 / (drow * (double)Mt) * 2.0;
    r->nt = nt;
    r->dt = dt;
    r->rms_window_s = ST_RESPONSE_RMS_WINDOW;
    size_t n = nt * n_at;
    r->th_disp = malloc(n * sizeof *r->th_disp);
    r->th_vel = malloc(n * sizeof *r->th_vel);
    r->th_accel = malloc(n * sizeof *r->th_accel);
    r->rms_accel_max = malloc(n_at * sizeof *r->rms_accel_max);
    r->rms_vel_max = malloc(n_at * sizeof *r->rms_vel_max);
    r->peak_disp = malloc(n_at * sizeof *r->peak_disp);
    r->peak_vel = malloc(n_at * sizeof *r->peak_vel);
    r->peak_accel = malloc(n_at * sizeof *r->peak_accel);
    fftw_complex *X = fftw_malloc(nc * sizeof *X);
    double *out = fftw_malloc(Mt * sizeof *out);
    fftw_plan p = NULL;
    if (X && out) {
#pragma omp critical(st_fftw_planner)
        p = fftw_plan_dft_c2r_1d((int)Mt, X, out, FFTW_ESTIMATE);
    }
    int ok = p && r->th_disp && r->th_vel && r->th_accel && r->rms_accel_max &&
             r->rms_vel_max && r->peak_disp && r->peak_vel && r->peak_accel;
    for (size_t k = 0; ok && k < n_at; k++)
        for (int d = 0; d < 3; d++) {
            memset(X, 0, nc * sizeof *X);
            for (size_t i = 0; i < rows; i++) {
                double w = 2.0 * M_PI * ((double)i + 0.5) * drow;
                double complex y = spec[i * n_at + k] * drow * cexp(I * w * shift_s[k]);
                /* c2r: out[n] = Σ over the Hermitian spectrum, i.e.
                 * 2 Re Σ_{j>0} X_j e^{2πijn/Mt} here */
                X[2 * i + 1] = d == 0 ? y : d == 1 ? I * w * y : -w * w * y;
            }
            fftw_execute(p);
            double *dst = d == 0 ? r->th_disp : d == 1 ? r->th_vel : r->th_accel;
            for (size_t m = 0; m < nt; m++)
                dst[m * n_at + k] = out[m];
        }
    if (p) {
#pragma omp critical(st_fftw_planner)
        fftw_destroy_plan(p);
    }
    fftw_free(X), fftw_free(out);
    if (!ok)
        ST_ERROR(err, ST_ENOMEM, "time history: out of memory for %zu samples",
                 nt);
    for (size_t z = 0; z < n; z++)
        if (!isfinite(r->th_disp[z]) || !isfinite(r->th_vel[z]) ||
            !isfinite(r->th_accel[z]))
            ST_ERROR(err, ST_ENAN, "time history: point %zu at t = %g s is "
                     "not finite", z % n_at + 1, (double)(z / n_at) * dt);
    for (size_t k = 0; k < n_at; k++) {
        double dummy;
        record_stats(r->th_disp + k, nt, n_at, dt, &r->peak_disp[k], &dummy);
        record_stats(r->th_vel + k, nt, n_at, dt, &r->peak_vel[k], &r->rms_vel_max[k]);
        record_stats(r->th_accel + k, nt, n_at, dt, &r->peak_accel[k],
                     &r->rms_accel_max[k]);
    }
    return ST_OK;
}
