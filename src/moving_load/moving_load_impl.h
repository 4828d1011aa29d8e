/* src/moving_load/moving_load_impl.h — internals of the moving-load module.
 *
 * Roughness (roughness.c, roughness_file.c, welch.c): a st_roughness is a
 * sum of sources, each a one-sided spatial PSD S_n(n) in m²/(1/m) that is
 * zero outside its defined range [n_lo, n_hi] (docs/ROUGHNESS_MODELS.md). */
#ifndef MOVING_LOAD_IMPL_H
#define MOVING_LOAD_IMPL_H

#include <stdint.h>

#include <gsl/gsl_integration.h>

#include "st_impl.h"

typedef enum {
    ST_RS_SATO,     /* a = Sato's A, S_Ω = A/Ω³ */
    ST_RS_CHINA_HSR, /* TB/T 3352-2014, four power-law segments */
    ST_RS_GERMAN,   /* a = A_v */
    ST_RS_BANDS,    /* one-third-octave levels, mean square spread in n */
    ST_RS_PROFILE   /* Welch PSD of a measured profile, log-log between bins */
} st_rough_kind;

typedef struct {
    int kind;          /* st_rough_kind */
    double a;          /* sato: A, m²(rad/m)²; german: A_v, m²(rad/m) */
    double n_lo, n_hi; /* defined range of n (1/m): the source is 0 outside */
    size_t m;          /* bands: number of bands; profile: number of bins */
    double *n;         /* bands: m+1 ascending edges; profile: m bins */
    double *s;         /* bands: S_n of each band; profile: S_n at the bins */
} st_rough_source;

#define ST_ROUGH_MAX_SOURCES 16

struct st_roughness {
    size_t n_src;
    st_rough_source src[ST_ROUGH_MAX_SOURCES];
    gsl_integration_glfixed_table *gl; /* read-only once built */
};

/* Standard one-third-octave wavelength bands (base two; the frequency
 * bands of st_third_octave_centre are base ten): centre λ_k = 2^{k/3} m, edges λ_k·2^{±1/6}, so
 * adjacent bands tile exactly.  The nominal centres (0.1, 0.08, 0.063 m …)
 * are within 2 % of λ_k over the bands in use. */
double st_rough_band_centre(int k);
/* The band index k of a centre wavelength: 1 if lambda_c lies within 1/12
 * octave of λ_k (so nominal values name their band), else 0. */
int st_rough_band_index(double lambda_c, int *k);
/* Edges in n (1/m) of the band of lambda_c: the standard band when
 * st_rough_band_index finds one, else lambda_c·2^{±1/6} as given. */
void st_rough_band_edges(double lambda_c, double *n_lo, double *n_hi);

/* A BANDS source from m contiguous band indices k[] (strictly monotone,
 * either direction) and levels L[] (dB re 1 µm): S_n = 10^{L/10}·r0²/Δn_band
 * over each band.  ST_ENOMEM, or ST_EINVAL if k is not contiguous. */
int st_rough_bands_source(const int *k, const double *level_db, size_t m,
                          st_rough_source *s, st_error *err);
void st_rough_source_clear(st_rough_source *s);

double st_rough_source_psd(const st_rough_source *s, double n);
/* ∫_a^b S_n dn of one source (a < b, n in 1/m); gl is used by the
 * closed-form spectra (Gauss–Legendre in ln n between breakpoints). */
double st_rough_source_integral(const st_rough_source *s, double a, double b,
                                const gsl_integration_glfixed_table *gl);

/* Usable band of a measured profile of step dx with Welch segments of seg
 * points: n from 2/(seg dx) (bins 0 and 1 carry the detrend and the
 * leakage of longer wavelengths) to 1/(4 dx) (four samples a wavelength). */
#define ST_PROFILE_MIN_BIN 2
#define ST_PROFILE_SAMPLES_PER_WAVE 4
/* Welch segments: the largest power of two <= n/4 (at least 7 segments),
 * and at least this many points. */
#define ST_PROFILE_MIN_SEG 64

/* Read roughness.file into s (roughness_file.c).  alone: the file is the
 * case's only source, so its usable band must cover the case's band. */
int st_rough_file_load(const st_case *c, int alone, st_rough_source *s,
                       st_error *err);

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

/* moving.c: the ring (in units) of the parametric excitation's Doppler
 * lattice for wheels at x0[0..nw-1] and lattice rows up to f_top (Hz):
 * the slowest wave of the track below f_top (decay_db_m, dB/m, at
 * decay_hz) decays by 80 dB over the ring beyond the largest wheel
 * separation sep_m.  ST_EINVAL if that needs more than 240 units. */
typedef struct {
    int units;
    double decay_db_m, decay_hz, sep_m;
} st_moving_ring;
int st_moving_parametric_ring(const st_track *t, const double *x0, size_t nw,
                              double f_top, st_moving_ring *ring,
                              st_error *err);

/* A static receptance (the ω = 0 row of a grid of step δ) is taken at
 * st_freq_static(δ) = min(ST_FREQ_STATIC_HZ, ST_FREQ_STATIC_REL δ): just
 * above 0 (hysteretic damping takes the sign of ω), far below the grid's
 * next row, and not so low that the rail segments' exact stiffness loses
 * its accuracy: their wave basis degenerates as ω → 0 (src/rail/
 * timoshenko.c), the relative error of a 0.3 m segment's stiffness grows
 * like 1/ω² (5.6e-8 at 1e-3 Hz, 4.1e-5 at 1.5e-5 Hz, 4.6e-3 at 3e-7 Hz),
 * and at 1e-6 δ it made the parametric lines depend on the ring (docs/
 * MOVING.md, "Convergence of the parametric lines"). */
#define ST_FREQ_STATIC_HZ 1e-3
#define ST_FREQ_STATIC_REL 1e-2

static inline double st_freq_static(double delta)
{
    double f = ST_FREQ_STATIC_REL * delta;
    return f < ST_FREQ_STATIC_HZ ? f : ST_FREQ_STATIC_HZ;
}

#endif /* MOVING_LOAD_IMPL_H */
