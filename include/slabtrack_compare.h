/* include/slabtrack_compare.h — a fixed-point record (what an
 * accelerometer on the rail, the slab or the baseplate measures as the
 * train passes) beside the frequency-domain prediction at the same points
 * (src/compare/, docs/COMPARE.md).
 *
 * The record's Welch spectrum (st_welch_psd) and one-third-octave levels
 * (IEC 61260-1 bands, dB re 1e-6 m/s², ISO 1683) are set beside the PSD of
 * st_response_compute over the same passage window: a record that holds
 * the whole passage has, as its Welch estimate, the passage's energy
 * spectral density over the record's Welch length T_w = K h dt (K
 * segments of hop h: each sample is weighted by Σ_s w² = U/h on average,
 * the Hann window's overlap), so the prediction is E(f)/T_w. */
#ifndef SLABTRACK_COMPARE_H
#define SLABTRACK_COMPARE_H

#include "slabtrack.h"

#include "slabtrack_begin.h"

/* The record: n uniformly spaced samples of the vertical acceleration
 * (m/s²) at each of n_ch points. */
typedef struct {
    size_t n;
    double dt;                    /* s */
    size_t n_ch;
    const st_at *at;              /* n_ch points */
    const double *const *accel;   /* n_ch arrays of n samples */
} st_fp_record;

typedef struct {
    /* bands: from the one whose exact centre is nearest band_lo to the one
     * nearest band_hi.  A limit given (> 0) the record cannot carry is an
     * error; a limit left 0 is the default (20 Hz, 1000 Hz) narrowed to
     * what the record carries (st_fp_compare.narrowed says so). */
    double band_lo, band_hi;
    size_t seg;          /* Welch segment (samples, >= 8); 0: the power of
                          * two >= 0.8 s, halved while the record holds
                          * fewer than two segments */
    double window_s;     /* passage window of the prediction (s); 0: the
                          * record's Welch length T_w */
    double df;           /* prediction grid step (Hz); 0: the case's
                          * solver.df, or 1 Hz */
    int roughness_only;  /* as st_response_opts */
    /* optional: the steps done, for a progress line (the library prints
     * nothing; called in the calling thread) */
    void (*progress)(int step, int n_steps, const char *what, void *ctx);
    void *progress_ctx;
} st_fp_compare_opts;

/* Defaults: every limit 0 (the default bands 20-1000 Hz narrowed to the
 * record, the automatic segment, the record's Welch length as window, the
 * case's solver.df), with the parametric excitation, no progress. */
void st_fp_compare_opts_init(st_fp_compare_opts *o);

typedef struct {
    size_t n_ch;
    size_t seg, n_seg;   /* Welch segments: samples, count (hop seg/2) */
    double welch_s;      /* T_w = n_seg (seg/2) dt */
    double window_s;     /* the prediction's window */
    size_t nb;           /* Welch bins k/(seg dt), k = 0 .. seg/2 */
    double *f;
    double *rec_psd;     /* nb × n_ch, (m/s²)²/Hz, rec_psd[k n_ch + p] */
    double *pred_psd;    /* nb × n_ch, the prediction interpolated
                          * linearly (0 outside its grid) */
    size_t n_bands;
    int *band;           /* IEC 61260-1 index (st_third_octave_nominal) */
    double *rec_db, *pred_db, *diff_db; /* n_bands × n_ch, dB re 1e-6 m/s² */
    double *stat_db;     /* n_bands × n_ch: one standard deviation of the
                          * record's level, 10 lg(1 + 1/sqrt(B T_e)) (a
                          * Gaussian record; B the band width) */
    double *t_e;         /* n_ch: the record's effective duration (s),
                          * T_w (Σ_s E_s)²/(K Σ_s E_s²), E_s the
                          * Hann-weighted energy of segment s */
    int *pred_converged; /* n_bands: 0 if the band holds fewer than 5 bins
                          * of the prediction's grid (docs/RESPONSE.md) */
    int narrowed;        /* 1: a default band limit was narrowed */
    st_response *pred;   /* the prediction on its own grid */
} st_fp_compare;

/* The comparison (ST_EINVAL: a bad point, a channel not finite, a record
 * too short for the lowest band or sampled too slowly for the highest
 * (top edge above f_s/2.5), a band without energy; then the errors of
 * st_response_compute, ST_ENOMEM). */
int st_fp_compare_compute(const st_case *c, const st_fp_record *rec,
                          const st_fp_compare_opts *o, st_fp_compare **out,
                          st_error *err);
void st_fp_compare_free(st_fp_compare *r);

#include "slabtrack_end.h"

#endif /* SLABTRACK_COMPARE_H */
