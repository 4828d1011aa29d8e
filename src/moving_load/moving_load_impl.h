/* src/moving_load/moving_load_impl.h — internals of the moving-load module:
 * the moving-load Green's function (doppler.c) as moving.c uses it. */
#ifndef MOVING_LOAD_IMPL_H
#define MOVING_LOAD_IMPL_H

#include "st_impl.h"

/* doppler.c: add to the quasi-stationary receptance harmonics coef
 * (ni × (4N+1) × nw², as moving.c keeps them, at (i + phi)δ, phi = ½ or 0)
 * the Doppler correction of the moving-load Green's function, wavenumbers
 * |κ| ≤ kappa_max (rad/m), positions x0 of the wheels at t = 0; thin: a
 * lattice ring longer than twice the minimum is thinned to it (0: the
 * full lattice of before issue 10, the regression guard's reference). */
int st_doppler_correct(const st_track *t, double speed, const double *x0,
                       size_t nw, int N, int n_xi, double delta, double phi,
                       size_t ni, double kappa_max, int thin,
                       double complex *coef, st_error *err);

/* doppler.c: the one-sided PSDs (W/Hz, one rail side) at the moving
 * formulation's frequencies (k + ½)δ, k < nk_out, of the track-bed power
 * (psd) and of the power each wheel puts into the track (in_psd, nk_out ×
 * nw, may be NULL), from its Hill forces F (nk_out × (2N+1) × nw, per unit
 * roughness) and the roughness PSD sr (m²/Hz at the same frequencies);
 * n_xi positions per period for the Fourier coefficients (≥ 4N + 1). */
int st_doppler_bed_power(const st_track *t, double speed, const double *x0,
                         size_t nw, int N, int n_xi, double delta,
                         size_t nk_out, const double complex *F,
                         const double *sr, double kappa_max, double *psd,
                         double *in_psd, st_error *err);

/* A static receptance is taken at this fraction of the grid step. */
#define ST_FREQ_STATIC_REL 1e-6

#endif /* MOVING_LOAD_IMPL_H */
