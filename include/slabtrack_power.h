/* include/slabtrack_power.h — power flow into the track under the case's
 * roughness (docs/MODEL.md §7, docs/POWER.md): impact power P_t at every
 * wheel, track-bed vibration energy P_s over every fastener of the infinite
 * periodic track (or those near the wheels), the energy bookkeeping
 * P_t = P_rail + P_fastener + P_s, levels re 1e-12 W, transmission loss,
 * band totals, peaks, and the design-screening sweep.
 *
 * Conventions: those of slabtrack.h.  Every power is per rail side (both
 * rails are loaded alike, MODEL.md §6).  A "PSD" is one-sided in W/Hz: for
 * a roughness component of amplitude r the time-averaged power is P1 |r|²
 * with P1 the power per unit roughness amplitude (½ Re F* iω u for the
 * unit-roughness F, u); under random roughness |r|²/2 becomes S_r df, so
 * the power PSD is 2 P1 S_r (MODEL.md §7: |F|²/2 → S_F). */
#ifndef SLABTRACK_POWER_H
#define SLABTRACK_POWER_H

#include <stddef.h>

#include "slabtrack.h"

#include "slabtrack_begin.h"

#define ST_POWER_E0 1e-12 /* W, reference of the vibration levels E_VL */

/* ------------------------------------------------------- power spectra */

typedef struct {
    double near_dist; /* m: bed_near counts the fasteners within this
                       * distance of a wheel (≤ 0: none) */
    int n_threads;    /* OpenMP threads over the frequencies: 0 = the
                       * OpenMP default, 1 = serial (as inside a sweep) */
} st_power_opts;

/* Defaults: near_dist 0 (no bed_near; the CLI's --near default is one
 * slab period, from the case), n_threads 0. */
void st_power_opts_init(st_power_opts *o);

/* The stationary formulation's power spectra of a case: arrays of nf (or
 * nf × nw, row f: [i nw + j]) values.  Everything per rail side. */
typedef struct {
    size_t nf, nw;
    double *f;           /* Hz, copy of the grid */
    double *sr;          /* m²/Hz, temporal roughness PSD × contact filter */
    double complex *F;   /* N/m, contact force per unit roughness */
    double complex *u;   /* m/m, rail deflection at the contact, A_R F */
    double *pt_wheel;    /* W/Hz, P_t at wheel j: 2 S_r ½ Re F_j* iω u_j */
    double *pt;          /* W/Hz, P_t of all wheels: st_track_power input */
    double *rail;        /* W/Hz dissipated in the rail */
    double *fastener;    /* W/Hz dissipated in the pads */
    double *bed;         /* W/Hz = P_s, into bed + isolating layer, all */
    double *bed_near;    /* W/Hz, P_s within near_dist of the wheels */
    double *wheel_x;     /* m, nw wheel positions */
    double near_dist;    /* m, as used */
    double p0;           /* N, static wheel load */
    double balance;      /* max over f of |pt − rail − fastener − bed| / pt */
    double wheel_sum;    /* max over f of |Σ_j pt_wheel − pt| / pt */
} st_power_spectra;

/* Power spectra of track t (its case's vehicle, roughness rough and
 * contact filter) at the ascending frequencies f[0..nf-1] (Hz, > 0):
 * st_force_stationary then st_track_power at every frequency.  Results
 * do not depend on o->n_threads (each frequency is computed alone).
 * Errors: ST_EINVAL (nf = 0, f ≤ 0 or not ascending), ST_ENOMEM, those of
 * st_force_stationary / st_track_power (the lowest failing frequency). */
int st_power_spectra_compute(const st_track *t, const st_roughness *rough,
                             const double *f, size_t nf,
                             const st_power_opts *o, st_power_spectra **out,
                             st_error *err);
void st_power_spectra_free(st_power_spectra *s);

/* ---------------------------------------------------------- indicators */

/* E_VL = 10 lg(p / 1e-12 W); −INFINITY for p = 0 (rigid base). */
double st_power_level_db(double p_w);
/* E_TL = 10 lg(pt / ps); +INFINITY for ps = 0. */
double st_power_tl_db(double pt_w, double ps_w);

/* Band totals of the spectra over [lo, hi] Hz (st_band_integral of each
 * PSD: the trapezoidal rule, band totals add up to the whole-band total),
 * in W; pt_wheel has room for s->nw totals (may be NULL). */
typedef struct {
    double lo, hi;
    double pt, rail, fastener, bed, bed_near;
} st_power_band;

void st_power_band_total(const st_power_spectra *s, double lo, double hi,
                         st_power_band *b, double *pt_wheel);

/* RMS over [lo, hi] of the contact force of wheel j (N) and of the rail
 * velocity at its contact (m/s): the time signals whose product is P_t. */
double st_power_force_rms(const st_power_spectra *s, size_t j, double lo,
                          double hi);
double st_power_velocity_rms(const st_power_spectra *s, size_t j, double lo,
                             double hi);

/* Peak finder (docs/POWER.md): the indices of the local maxima of y[0..n-1]
 * (y > 0, compared in dB: 10 lg y) whose prominence is at least
 * prominence_db — the smaller of the two drops from the peak to the lowest
 * point between it and the nearest higher sample on either side (or the
 * end of the record).  A plateau counts once, at its first sample.  The
 * max_peaks most prominent ones (ties: lower index first) are written to
 * idx in ascending index order; returns how many. */
size_t st_power_peaks(const double *y, size_t n, double prominence_db,
                      size_t max_peaks, size_t *idx);

#define ST_POWER_PROMINENCE_DB 3.0 /* default peak prominence */

/* User bands "20-80,500-650,850-1100" (Hz, lo < hi, > 0): writes up to
 * max_bands pairs to band, *n their number.  ST_EINVAL with the faulty
 * item named in the message. */
int st_power_parse_bands(const char *spec, double (*band)[2], size_t max_bands,
                         size_t *n, st_error *err);

/* --------------------------------------- moving formulation, spectra */

typedef struct {
    int power;       /* 1: impact and track-bed power (needs
                      * solver.doppler = exact; skipped otherwise) */
    int parametric;  /* 1: the parametric excitation (harmonics > 0) */
    const st_roughness *rough; /* the case's roughness, or NULL: built */
    const st_bed_modes *bed;   /* supported track-bed modes to use, or NULL:
                                * built from the case */
    /* optional, NULL: none.  Called in the calling thread as each step
     * starts: step 1..n_steps and what it computes ("contact forces of the
     * moving train", ...), for a progress line (the library prints
     * nothing). */
    void (*progress)(int step, int n_steps, const char *what, void *ctx);
    void *progress_ctx;
} st_moving_spectra_opts;

/* Defaults: forces only (power 0, parametric 0: what o = NULL gives), the
 * case's roughness and bed built, no progress callback. */
void st_moving_spectra_opts_init(st_moving_spectra_opts *o);

/* One design under the moving formulation, per rail side.  Rows at the
 * moving grid's frequencies Ω_k ≥ f[0] (docs/MOVING.md). */
typedef struct {
    size_t nf, nw;
    double *f;           /* Hz, Ω_k */
    double *sr;          /* m²/Hz, roughness PSD at Ω_k (contact filter) */
    double complex *F;   /* nf × nw, force at Ω_k per unit roughness (N/m) */
    double *fpsd;        /* nf × nw, force PSD, every sideband (N²/Hz) */
    double *pt;          /* nf, impact power of the train (W/Hz) or NULL */
    double *pt_wheel;    /* nf × nw, per wheel (W/Hz) or NULL */
    double *bed;         /* nf, track-bed power of the train (W/Hz) or NULL */
    double *wheel_x;     /* nw wheel positions (m) */
    double p0;           /* N, static wheel load */
    double fL;           /* Hz, slab-passing frequency v / L_u */
    int harmonics;       /* N */
    double complex *par; /* (2N + 1) × nw parametric excitation or NULL */
    double *defl_psd;    /* nf × nw, rail deflection under each wheel,
                          * every sideband (m²/Hz; st_moving_deflection_psd) */
    int par_harmonics;   /* N of par: (2 par_harmonics + 1) × nw; it and
                          * harmonics differ when the case leaves them
                          * automatic (st_moving_choose) */
} st_moving_spectra;

/* The moving formulation of case c on the grid f[0..nf-1] (its first,
 * last and mean spacing give fmin, fmax, df of st_moving_solve), with the
 * N and κ_max of st_moving_choose(c, f[nf-1]) (the case's where it sets
 * them); the track is built for its track_fmax.  o may be NULL
 * (forces only).  Errors: those of the track, st_moving_solve,
 * st_moving_power_psd; ST_EINVAL if no Ω_k lies in the band. */
int st_moving_spectra_compute(const st_case *c, const double *f, size_t nf,
                              const st_moving_spectra_opts *o,
                              st_moving_spectra **out, st_error *err);
void st_moving_spectra_free(st_moving_spectra *s);

/* -------------------------------------------------------------- sweep */

#define ST_SWEEP_MAX_P2 8

/* One row of a sweep: the summary of one design (totals over the case's
 * whole frequency band, W, per rail side). */
typedef struct {
    double value;          /* the key's value, SI */
    double force_rms;      /* N, wheel 1 */
    double force_rms_max;  /* N, the largest over the wheels */
    double pt, bed, bed_near, rail, fastener; /* W */
    double tl_db;          /* 10 lg(pt / bed) */
    double peak_pt_hz, peak_bed_hz; /* highest peak of the PSD (NAN: none) */
    double fpeak_hz;       /* peak of |F/r| of wheel 1 in 20-200 Hz */
    double balance;        /* energy-balance error of this design */
    size_t n_p2;
    double p2_hz[ST_SWEEP_MAX_P2]; /* P2-family modes (coupling map) */
} st_sweep_row;

typedef struct {
    const char *key;          /* "section.key" */
    const double *values;     /* n_values values, SI */
    size_t n_values;
    double near_dist;         /* m, as st_power_opts */
    int n_threads;            /* OpenMP threads over the values, 0 default */
    int modes;                /* 1: P2 frequencies from st_cmap_solve */
    int log_spacing;          /* for the band edges of the coupling map */
    /* called after each value (from one thread at a time) */
    void (*progress)(size_t done, size_t total, void *ctx);
    void *ctx;
} st_sweep_opts;

/* Defaults: no key or values, near_dist 0 (the CLI's --near default is
 * one slab period), threads 0, modes 1 (P2 from the coupling map), linear
 * spacing, no progress callback. */
void st_sweep_opts_init(st_sweep_opts *o);

typedef struct {
    size_t n;
    st_sweep_row *row;
    int p2_from_modes;        /* 1: p2_hz from the coupling map; 0: fpeak */
    size_t n_bands;           /* key ranges to avoid (coupling map) */
    double (*band)[2];
    char note[1200];           /* why the coupling map was not used, or "" */
} st_sweep;

/* The summary row of one loaded case (as the sweep computes it: serial,
 * the case's own grid, P2 frequency from the |F/r| peak). */
int st_power_case_row(const st_case *c, double near_dist, st_sweep_row *row,
                      st_error *err);
/* The same with the supported track-bed modes given (NULL: built from the
 * case), as a sweep over the isolating layer passes them. */
int st_power_case_row_bed(const st_case *c, const st_bed_modes *bed,
                          double near_dist, st_sweep_row *row, st_error *err);

/* The sweep of the loaded case c over o->values: each value is c with the
 * numeric key o->key set and validated again (any numeric key; what
 * re-reading the file with one more override "key=value" gives, without
 * the file) and runs st_power_case_row; rows do not depend on
 * o->n_threads.  A sweep of
 * isolating_layer.k or .loss_factor on a plate or beam bed solves the
 * free–free track-bed modes once and re-supports them per value.  With o->modes
 * the P2 family comes from st_cmap_solve over the same values (if that
 * fails, e.g. isolating_layer.k on a rigid base, the fallback is the
 * |F/r| peak and the reason is in note).  Errors: ST_EINVAL (a key that
 * is not numeric, a value out of its range or failing the case's
 * validation: the first failing value). */
int st_power_sweep(const st_case *c, const st_sweep_opts *o, st_sweep **out,
                   st_error *err);
void st_sweep_free(st_sweep *s);

#include "slabtrack_end.h"

#endif /* SLABTRACK_POWER_H */
