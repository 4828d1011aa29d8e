/* include/slabtrack_modal.h — the public API of the coupled-mode eigen
 * analysis of slabtrack (docs/MODEL.md §8, docs/MODES.md): a finite
 * wheel–rail–track-bed model, its undamped and damped modes with their
 * kinetic-energy fractions and labels, and the coupling map (the modes
 * tracked over a sweep of one case key, the intermodulation index and the
 * band of the key to avoid).
 *
 * Conventions: those of slabtrack.h (status returns and st_error, SI units,
 * column-major matrices, X_alloc/X_free pairs with X_free(NULL) a no-op).
 * A model, a mode table and a map are not modified by the functions that
 * read them (const), so they may be read by several threads at once. */
#ifndef SLABTRACK_MODAL_H
#define SLABTRACK_MODAL_H

#include <stddef.h>

#include "slabtrack.h"

#include "slabtrack_begin.h"

/* ------------------------------------------------------ the finite model */

/* Options of the finite model. */
typedef struct {
    int n_units;        /* slab units (>= 1); 0: the case's solver.n_units
                         * (5 if that is 0), resolved by st_cmodel_alloc */
    int elems_per_span; /* rail element length <= d / elems_per_span (>= 1) */
    int rail_clamped;   /* 1: rail held fixed (w = ψ = 0), no wheel: the
                         * track bed on its fasteners alone (a test limit) */
    int no_wheel;       /* 1: leave the wheel out */
    int free_ends;      /* 1: free rail ends; 0 (default): sliding ends,
                         * ψ = 0 (docs/MODES.md) */
} st_cm_opts;

/* Defaults: n_units 0 (the case's solver.n_units, 5 if 0), 6 elements
 * per fastener spacing, sliding rail ends, one wheel. */
void st_cm_opts_init(st_cm_opts *o);

/* The finite coupled model: mass, stiffness, viscous and hysteretic
 * damping matrices and its DOF map (opaque). */
typedef struct st_cmodel st_cmodel;

/* Assemble the finite model of case c on the supported track-bed modes
 * bed (st_bed_modes_for_case(c, 1, ...), or st_bed_support of the case's
 * free–free modes; NULL for slab.model = rigid).  The model keeps a
 * pointer to bed: the caller keeps bed alive while the model is used and
 * frees both.  Errors: ST_EINVAL (options, wheel outside the model, bed
 * nodes not those of the case), ST_ENOMEM. */
int st_cmodel_alloc(const st_case *c, const st_bed_modes *bed,
                    const st_cm_opts *o, st_cmodel **out, st_error *err);

/* Put the model m of case c on another supported set bed of the same
 * track bed (the same free–free modes re-supported, e.g. on another
 * isolating-layer stiffness: the same mode count and symmetry classes) and
 * re-assemble its matrices in place: layout, DOF map and storage are
 * reused, and the result is the one st_cmodel_alloc(c, bed, ...) gives.
 * c must be the case m was built from, up to [isolating_layer].  m then
 * points at bed.  Errors: ST_EINVAL (a set of another size or symmetry:
 * m is left unchanged), ST_ENOMEM. */
int st_cmodel_set_bed(st_cmodel *m, const st_case *c, const st_bed_modes *bed,
                      st_error *err);

void st_cmodel_free(st_cmodel *m);

/* Degrees of freedom of the model. */
size_t st_cmodel_n_dof(const st_cmodel *m);

/* ------------------------------------------------------------- the modes */

typedef struct {
    double f_max;      /* Hz, modes reported up to this (|λ|/2π) */
    double cut_factor; /* damped basis: undamped modes up to cut_factor f_max */
    int damped;        /* 0: undamped modes only (damping_ratio = 0) */
    /* optional, NULL: none.  Called in the calling thread as each step of
     * the solve starts: step 1..n_steps and what it computes ("undamped
     * modes of 1234 DOF", ...), for a progress line (the library prints
     * nothing). */
    void (*progress)(int step, int n_steps, const char *what, void *ctx);
    void *progress_ctx;
} st_modes_opts;

#define ST_MODES_CUT_FACTOR 1.5 /* default basis of the damped solve */

/* Defaults: f_max 200 Hz (`slabtrack modes` uses the case's solver.fmax),
 * cut_factor ST_MODES_CUT_FACTOR, damped 1, no progress callback. */
void st_modes_opts_init(st_modes_opts *o);

/* A mode table, ascending in frequency. */
typedef struct {
    size_t n_modes, n_dof;
    double *freq_hz;       /* |λ|/2π (undamped: ω/2π) */
    double *damping_ratio; /* −Re λ / |λ| */
    double *e_wheel, *e_rail, *e_bed; /* kinetic-energy fractions, sum 1 */
    double complex *shape; /* n_dof × n_modes, largest entry real positive */
    char (*label)[40];     /* P2, P2-inphase, bed-bounce, ... (MODES.md) */
    size_t n_basis;        /* undamped modes in the damped basis */
    size_t n_overdamped;   /* real roots not reported */
} st_modes;

/* Modes of model m up to o->f_max with energies and labels.  Free with
 * st_modes_free.  Errors: ST_EINVAL (f_max <= 0, cut factor < 1),
 * ST_ESING (mass not positive definite, no convergence), ST_ENOCONV,
 * ST_ENOMEM. */
int st_modes_solve(const st_cmodel *m, const st_modes_opts *o,
                   st_modes **out, st_error *err);
void st_modes_free(st_modes *s);

/* --------------------------- track-bed modes in the coupled system */

/* Each supported bed mode (one unit on its layer alone) up to f_max with
 * the coupled mode whose track-bed motion in the wheel's unit (unit
 * n_units/2) is most like it: mass-weighted MAC in that unit's modal
 * coordinates (docs/MODES.md).  Only the bed modes in the model (with the
 * symmetric folding: the symmetric ones). */
typedef struct {
    size_t n;            /* bed modes reported */
    size_t *bed_mode;    /* index in the model's supported set */
    double *f_layer;     /* Hz, on the layer alone */
    double *f_coupled;   /* Hz, its coupled mode (NAN if the table is empty) */
    size_t *coupled;     /* index of that mode in the table */
    double *mac;         /* MAC of the pair, in [0, 1] */
} st_bed_shift;

/* s: the modes of m (undamped for real shapes; damped works, |q|²).  The
 * table should reach above f_max (a shifted mode is found only if it is
 * in it).  Errors: ST_EINVAL (no bed, f_max <= 0), ST_ENOMEM. */
int st_bed_shift_solve(const st_cmodel *m, const st_modes *s, double f_max,
                       st_bed_shift **out, st_error *err);
void st_bed_shift_free(st_bed_shift *b);

/* ------------------------------------------------------- the coupling map */

/* A sweep of one case key.  For isolating_layer.k the free–free track-bed
 * modes are solved once and re-supported per value (st_bed_support) and
 * the model is re-assembled in place (st_cmodel_set_bed); any other
 * numeric key is set on a copy of the caller's case, which is validated
 * again (as re-reading the file with one more override would), and the
 * model rebuilt.  No file is read. */
typedef struct {
    const char *key;           /* "section.key" */
    const double *values;      /* n_values values, SI, in sweep order */
    size_t n_values;
    double f_max;              /* Hz, undamped modes tracked up to this */
    double mac_min;            /* a branch continues only with MAC >= this */
    double threshold;          /* band to avoid: index > threshold */
    int log_spacing;           /* 1: band edges interpolated in log(value) */
    int n_units;               /* > 0: overrides solver.n_units */
    int elems_per_span;        /* > 0: overrides the default 6 */
    int n_threads;             /* OpenMP threads over the values, 0 = default */
    int full_rebuild;          /* 1: the re-read path for every key, also
                                * isolating_layer.k (a check of the fast one) */
    /* optional, NULL: none.  Called in the calling thread as values are
     * solved (by the OpenMP team's thread 0, and after each block of
     * ST_CMAP_CHUNK values): values done so far, ascending, of n_values,
     * and what is computed, for a progress line (the library prints
     * nothing). */
    void (*progress)(int done, int n_values, const char *what, void *ctx);
    void *progress_ctx;
} st_cmap_opts;

/* Defaults: no key or values, f_max 200 Hz, mac_min 0.3, threshold 0.5,
 * linear spacing, the default model (n_units, elems_per_span 0), threads
 * 0 (the OpenMP default), the fast path, no progress callback. */
void st_cmap_opts_init(st_cmap_opts *o);

/* One mode at one value: a point of a branch. */
typedef struct {
    size_t value;      /* index into values */
    size_t branch;     /* 0-based branch, numbered in order of appearance */
    double freq_hz;    /* undamped natural frequency */
    double e_wheel, e_rail, e_bed; /* kinetic-energy fractions */
    double mac;        /* MAC with the branch's point at the previous value
                        * (NAN where the branch starts) */
    char label[40];
} st_cmap_point;

typedef struct {
    size_t n_values;
    double *values;        /* copy of the swept values */
    double *index;         /* intermodulation index per value, in [0, 1] */
    size_t *n_modes;       /* modes per value */
    size_t n_points;
    st_cmap_point *pt;     /* by value, then ascending frequency */
    size_t n_branches;
    size_t n_bands;
    double (*band)[2];     /* key ranges [lo, hi] where index > threshold */
    int (*band_open)[2];   /* 1 where a band edge is a sweep end */
    int resupported;       /* 1: isolating_layer.k path (bed re-supported) */
    size_t n_dof;          /* model size at the first value */
} st_cmap;

/* The coupling map of case c over o->values (docs/MODES.md).  Results do
 * not depend on o->n_threads (each value is solved on its own; the
 * tracking is sequential) when BLAS runs on one thread, which is the
 * caller's setting (the library never changes it; the CLI, the tests and
 * the Python package call openblas_set_num_threads(1), or set
 * OPENBLAS_NUM_THREADS=1).  Errors: ST_EINVAL
 * (unknown key, value out of range, a key that changes the model layout,
 * a rigid bed swept in isolating_layer.k, no case path to re-read), those
 * of st_case_load, st_bed_support, st_cmodel_alloc and st_modes_solve; the
 * error reported is that of the first failing value. */
int st_cmap_solve(const st_case *c, const st_cmap_opts *o, st_cmap **out,
                  st_error *err);
void st_cmap_free(st_cmap *m);

/* The intermodulation index of a mode table (docs/MODES.md):
 *     I = max over the P2-family modes (label "P2…") of 4 (e_wheel + e_rail) e_bed,
 * 0 without such a mode; *arg = the mode that gives it (n_modes if none;
 * arg may be NULL). */
double st_intermod_index(const st_modes *s, size_t *arg);

#include "slabtrack_end.h"

#endif /* SLABTRACK_MODAL_H */
