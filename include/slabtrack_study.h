/* include/slabtrack_study.h — design studies (docs/STUDY.md): one loaded
 * case and many designs, each a set of numeric case keys given other
 * values, solved under the stationary or the moving formulation, with the
 * summary metrics of force, power and modes per design.
 *
 * A study is set up once over a case in memory (st_study_alloc: the
 * frequency grid, the roughness and, when no [slab] key is varied, the
 * free–free track-bed modes, which are re-supported per design); a design
 * is a copy of the case with its keys set (no file is read) and validated
 * as the case reader validates.  st_study_run spreads the designs over
 * OpenMP threads; each design is computed serially on one thread, so a
 * design's numbers do not depend on the thread count, on the other
 * designs or on the order they are computed in (MPI ranks, resumed runs).
 *
 * Conventions: those of slabtrack.h; powers per rail side (MODEL.md §6). */
#ifndef SLABTRACK_STUDY_H
#define SLABTRACK_STUDY_H

#include <stddef.h>

#include "slabtrack_power.h"

#include "slabtrack_begin.h"

enum { ST_STUDY_STATIONARY = 0, ST_STUDY_MOVING = 1 };

#define ST_STUDY_MAX_KEYS 16
#define ST_STUDY_MAX_BANDS 32  /* user bands */
#define ST_STUDY_MAX_THIRDS 48 /* one-third octaves inside the grid */

typedef struct {
    int formulation;    /* ST_STUDY_STATIONARY or ST_STUDY_MOVING (the
                         * moving-load Green's function: solver.doppler
                         * must be exact) */
    double near_dist;   /* stationary: P_s within this distance of a wheel
                         * (m; <= 0: none) */
    int modes;          /* 1: P2 family and intermodulation index from the
                         * undamped coupled modes of each design */
    double modes_fmax;  /* Hz, top of those modes (0: 200 Hz) */
    const double (*bands)[2]; /* user bands [lo, hi] Hz */
    size_t n_bands;
    int n_threads;      /* st_study_run: designs in parallel, 0 = default */
} st_study_opts;

/* Defaults: stationary, near_dist 0 (no P_s near the wheels; the CLI's
 * --near default is one slab period, from the case), modes 1 (P2 family
 * from the coupled modes), modes_fmax 200 Hz, no user bands, n_threads 0
 * (the OpenMP default). */
void st_study_opts_init(st_study_opts *o);

/* The metrics of one design: totals over the grid's band (W, N, m), band
 * totals, modes.  NAN where the formulation does not give a value. */
typedef struct {
    double force_rms, force_rms_max;     /* N: wheel 1, the largest wheel */
    double pt, bed, bed_near, rail, fastener; /* W (moving: pt, bed only) */
    double tl_db;                        /* 10 lg(pt / bed) */
    double peak_pt_hz, peak_bed_hz;      /* highest prominent PSD peak */
    double fpeak_hz;                     /* |F/r| peak, wheel 1, 20-200 Hz */
    double balance;                      /* energy-balance error (stat.) */
    double defl_rms_max;                 /* m, largest RMS rail deflection
                                          * at a contact (stationary) */
    size_t n_p2;
    double p2_hz[ST_SWEEP_MAX_P2];       /* P2-family modes (Hz) */
    double p2_index;                     /* intermodulation index [0, 1] */
    double third_force[ST_STUDY_MAX_THIRDS]; /* N², wheel 1, per band */
    double third_pt[ST_STUDY_MAX_THIRDS];    /* W */
    double third_bed[ST_STUDY_MAX_THIRDS];   /* W */
    double user_pt[ST_STUDY_MAX_BANDS], user_bed[ST_STUDY_MAX_BANDS]; /* W */
} st_design_metrics;

typedef struct st_study st_study;

/* Set a study up over case c (copied) and the keys keys[0..n_keys-1]
 * ("section.key", numeric; not the [solver] grid keys fmin, fmax, df,
 * points, log: the grid is the study's).  Errors: ST_EINVAL (unknown or
 * non-numeric key, repeated key, a grid key, moving without
 * solver.doppler = exact, bad bands), those of the grid, roughness and
 * track-bed modes. */
int st_study_alloc(const st_case *c, const char *const *keys, size_t n_keys,
                   const st_study_opts *o, st_study **out, st_error *err);
void st_study_free(st_study *s);
/* st_study_alloc with the free–free track-bed modes given: free_modes
 * must be st_bed_modes_for_case(c, 0) of this case (computed elsewhere,
 * e.g. by another MPI rank, and sent); it is copied when the study uses a
 * free–free set (a plate or beam bed, no [slab] or [foundation] key
 * varied) and ignored otherwise.  NULL: st_study_alloc.  ST_EINVAL for a
 * supported set or one of another track (its node count). */
int st_study_alloc_with_bed(const st_case *c, const char *const *keys,
                            size_t n_keys, const st_study_opts *o,
                            const st_bed_modes *free_modes, st_study **out,
                            st_error *err);
/* The study's free–free track-bed modes (NULL when it builds the bed per
 * design or the bed is rigid): what st_study_alloc_with_bed takes. */
const st_bed_modes *st_study_free_modes(const st_study *s);

/* The case of design values[0..n_keys-1] (SI): a copy of the study's case
 * with its keys set, range- and cross-checked.  Errors: ST_EINVAL with the
 * key and the reason. */
int st_study_design_case(const st_study *s, const double *values,
                         st_case *out, st_error *err);

/* Metrics of one design (serial; several threads may call it at once).
 * OpenBLAS should run on one thread meanwhile (st_study_run sets it). */
int st_study_design(const st_study *s, const double *values,
                    st_design_metrics *m, st_error *err);

/* Called as each design finishes, from one thread at a time, in any order
 * (design index i); a non-zero return stops the study (ST_EINVAL). */
typedef int (*st_study_cb)(size_t i, const st_design_metrics *m, void *ctx);

/* Designs values[i n_keys ..] for i < n_designs whose skip[i] is 0 (skip
 * may be NULL): every design is checked first (nothing is computed if one
 * is bad: ST_EINVAL naming design i), then computed on o->n_threads
 * threads, cb called for each.  The error returned is that of the lowest
 * failing design. */
int st_study_run(const st_study *s, const double *values, size_t n_designs,
                 const unsigned char *skip, st_study_cb cb, void *ctx,
                 st_error *err);

/* A study's per-thread caches (each thread's coupled model, re-bedded from
 * design to design, and the rail's shape functions by frequency), kept
 * across calls: a caller that runs one study in pieces, as an MPI rank
 * dealt a few designs at a time, keeps them warm instead of rebuilding
 * them per piece (st_study_run builds and frees them per call).  One
 * workspace belongs to one study and serves one call at a time; it holds
 * o->n_threads (0: the OpenMP default) threads' caches.  The results do
 * not depend on it.  Errors: ST_ENOMEM. */
typedef struct st_study_ws st_study_ws;
int st_study_ws_alloc(const st_study *s, st_study_ws **out, st_error *err);
void st_study_ws_free(st_study_ws *w);
/* st_study_run with the caches of w (NULL: as st_study_run). */
int st_study_run_ws(const st_study *s, st_study_ws *w, const double *values,
                    size_t n_designs, const unsigned char *skip,
                    st_study_cb cb, void *ctx, st_error *err);

/* The one-third-octave bands of the metrics: every IEC 61260-1 band k
 * (st_third_octave_edges) whose edges lie inside the study's grid. */
size_t st_study_n_thirds(const st_study *s);
/* Exact centre of band b (Hz) and its index k (st_third_octave_nominal(k)
 * is its label). */
double st_study_third_centre(const st_study *s, size_t b, int *k);
/* The study's frequency grid (the case's [solver] grid). */
const double *st_study_freqs(const st_study *s, size_t *nf);
const st_case *st_study_case(const st_study *s);

/* ------------------------------------------------------------ designs */

/* One varied key of a generated design set: values from lo to hi (SI),
 * log-spaced (lo, hi > 0) or not; n values for a grid. */
typedef struct {
    double lo, hi;
    int log_spacing;
    size_t n;         /* grid only */
} st_design_axis;

/* The full-factorial grid over axes[0..n_keys-1]: every combination, the
 * first key varying slowest (nested loops in the given order); the ends
 * are exactly lo and hi.  *values is malloc'ed, n_designs × n_keys.
 * Errors: ST_EINVAL (n = 0, log spacing with lo or hi <= 0, more than
 * 10^7 designs), ST_ENOMEM. */
int st_design_grid(const st_design_axis *axes, size_t n_keys, double **values,
                   size_t *n_designs, st_error *err);

enum { ST_SAMPLE_SOBOL = 0, ST_SAMPLE_LHS = 1 };

/* n designs filling the box of axes[0..n_keys-1] (their n is ignored):
 * ST_SAMPLE_SOBOL, GSL's Sobol sequence (gsl_qrng_sobol, at most 40 keys)
 * with a random digital shift from seed (seed 0: none), so that the first
 * 2^m points fall one in each 1/2^m-bin of every key; ST_SAMPLE_LHS, a
 * Latin hypercube: each of the n equal bins of every key holds exactly one
 * design, uniform inside it, the bins paired by random permutations.
 * Random numbers: GSL mt19937 seeded with seed — the same seed, the same
 * designs.  Log axes are filled in log(value).  *values is malloc'ed. */
int st_design_sample(int method, const st_design_axis *axes, size_t n_keys,
                     size_t n, unsigned long seed, double **values,
                     st_error *err);

#include "slabtrack_end.h"

#endif /* SLABTRACK_STUDY_H */
