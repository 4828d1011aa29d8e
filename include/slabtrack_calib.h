/* include/slabtrack_calib.h — calibration of the track bed from measured
 * modes (model updating, docs/CALIBRATION.md).
 *
 * Measured data: the sensors (name, x, y on the slab surface) and the
 * measured modes (frequency and real shape at the sensors).  The readers
 * take the text of a file and its name (for "file:line: what is wrong"
 * messages), never a path to open: the caller reads the file.  The
 * calibration pairs measured and model modes by MAC at the sensors and
 * fits chosen numeric case keys by a trust-region least-squares fit of
 * the relative frequency errors (GSL gsl_multifit_nlinear) in the
 * logarithms of the keys, re-pairing as the model moves. */
#ifndef SLABTRACK_CALIB_H
#define SLABTRACK_CALIB_H

#include <stddef.h>

#include "slabtrack.h"

#include "slabtrack_begin.h"

#define ST_CALIB_MAC_MIN 0.8  /* default pairing threshold */
#define ST_CALIB_TIE_MAC 0.02 /* MACs this close: the nearer frequency wins */
#define ST_CALIB_MIN_HZ 0.01  /* model modes below this (rigid, free-free)
                               * are not paired */
#define ST_CALIB_CORR_LIMIT 0.99 /* |correlation| flagged as not separately
                                  * identifiable */
#define ST_CALIB_COND_LIMIT 1e3  /* condition number flagged */

/* ------------------------------------------------------- measured data */

typedef struct {
    size_t n;
    char (*name)[64];
    double *xy;     /* 2 n: x (m from the slab start), y (m, left rail +g/2) */
    int *line;      /* line of each sensor in its file */
    char path[512]; /* the file name given to the reader */
} st_sensors;

/* sensors.csv: '#' comments and blank lines ignored, a header
 * "name,x_m,y_m", one sensor a row; names unique, of letters, digits and
 * _ . - only.  ST_EPARSE / ST_EINVAL with "path:line: ...". */
int st_sensors_parse(const char *text, size_t len, const char *path,
                     st_sensors **out, st_error *err);
/* Every sensor on the part of the unit where the case's track-bed model
 * knows the shapes (st_bed_point_check): "path:line: sensor S: ...". */
int st_sensors_check(const st_sensors *s, const st_case *c, st_error *err);
void st_sensors_free(st_sensors *s);

typedef struct {
    size_t n_modes, n_sensors;
    double *freq_hz;  /* > 0 */
    double *shape;    /* n_sensors × n_modes, sensors in st_sensors order */
    double *zeta;     /* damping ratio, NAN where not given */
    double *weight;   /* > 0, 1 where not given */
    int *line;        /* line of each mode */
    int last_line;    /* last line of the file (for set-wide errors) */
    char path[512];
} st_measured;

/* modes.csv: a header naming freq_hz, every sensor of s once (any order),
 * optionally damping_ratio and weight (the columns mode, modal_mass_kg,
 * label, eta_layer that `slab-modes --at` writes are ignored), then one
 * mode a row.  Unknown sensor, NaN, a zero shape, f <= 0 ... give
 * "path:line: ...". */
int st_measured_parse(const char *text, size_t len, const char *path,
                      const st_sensors *s, st_measured **out, st_error *err);
void st_measured_free(st_measured *m);

/* ------------------------------------------------------------ pairing */

/* Greedy pairing of n_meas measured with n_model model modes from their
 * MAC matrix (MAC = (aᵀb)²/((aᵀa)(bᵀb)) of the shapes at the sensors) mac[j + i n_meas] (measured j, model i): repeatedly, among the
 * free pairs with MAC >= mac_min, those within ST_CALIB_TIE_MAC of the best
 * MAC compete and the one with the smallest relative frequency difference
 * wins; each mode is used once.  active (NULL: all) restricts the measured
 * modes considered.  pair[j] = model index or −1. */
void st_calib_pair(const double *mac, const double *f_meas,
                   const int *active, size_t n_meas, const double *f_model,
                   size_t n_model, double mac_min, int *pair);

/* -------------------------------------------------------- calibration */

typedef struct {
    char key[96];   /* "section.key", a numeric key of docs/CASE_FILES.md */
    double lo, hi;  /* bounds, SI, 0 < lo < start < hi */
} st_calib_key;

/* Parse "section.key[:LO:HI]" (LO, HI with the key's unit suffixes) for
 * case c; without bounds [start/10, 10 start].  ST_EINVAL / ST_EPARSE with
 * the reason in err (the caller adds the option). */
int st_calib_key_parse(const char *spec, const st_case *c, st_calib_key *k,
                       st_error *err);

typedef struct {
    double mac_min;    /* pairing threshold (ST_CALIB_MAC_MIN) */
    double mac_weight; /* weight of the (1 − MAC) residuals; 0: frequencies */
    int free_free;     /* 1: the measured unit was free–free (no layer) */
    int max_iter;      /* trust-region iterations per pairing pass */
    int max_passes;    /* re-pairing passes */
    /* optional, NULL: none.  Called in the calling thread after each model
     * evaluation with the evaluations so far, at_most: a bound of the
     * fit's total (the optimiser's budget: max_passes passes of at most
     * max_iter trust-region iterations, each at most 16 trial steps and a
     * Jacobian of n_keys evaluations, src/calib/calibrate.c), tightened
     * as iterations and passes end (never rising; at the last evaluation
     * equal to it), and the pairing pass (1-based).  For a progress line:
     * the library prints nothing. */
    void (*progress)(int evaluations, int at_most, int pass, void *ctx);
    void *progress_ctx;
} st_calib_opts;

/* Defaults: mac_min ST_CALIB_MAC_MIN, mac_weight 0 (frequencies only),
 * a supported unit (free_free 0), 100 iterations per pass, 5 passes, no
 * progress callback. */
void st_calib_opts_init(st_calib_opts *o);

/* The measured modes against the model at one set of key values. */
typedef struct {
    size_t n_model;
    double *f_model;         /* n_model, Hz */
    char (*label)[32];       /* n_model */
    double *mac;             /* n_meas × n_model, MAC matrix */
    int *pair;               /* n_meas: model mode or −1 */
    double *err;             /* n_meas: (f_model − f_meas)/f_meas, NAN unpaired */
    size_t n_paired;
    double max_abs_err;      /* over the paired modes */
} st_calib_state;

typedef struct {
    size_t n_keys, n_meas;
    double *start, *value;   /* SI */
    double *std_err;         /* SI (linearised); NAN: no residual degree of
                              * freedom; INFINITY: not identifiable */
    double *corr;            /* n_keys × n_keys; NAN where undefined */
    int *at_bound;           /* −1 lower, +1 upper, 0 inside */
    double cond;             /* condition number of the Jacobian of the
                              * weighted residuals in ln(key) */
    double sv_min, sv_max;   /* its smallest and largest singular values */
    double rms;              /* rms weighted residual at the fit */
    int identifiable;        /* 0: see warning */
    char warning[1024];      /* plain text, empty when identifiable */
    int iterations, evaluations, full_solves, passes, converged;
    st_calib_state before, after;
} st_calib_result;

/* Fit the keys to the measured modes, starting from case c.  Errors:
 * those of the model (a value the case refuses ends the step, not the
 * fit), ST_EINVAL when fewer measured modes pair than keys are fitted. */
int st_calibrate(const st_case *c, const st_sensors *s, const st_measured *m,
                 const st_calib_key *keys, size_t n_keys,
                 const st_calib_opts *o, st_calib_result **out,
                 st_error *err);
void st_calib_result_free(st_calib_result *r);

/* The text of an INI case file with the keys' values replaced (a number in
 * SI with its unit, comments and layout kept; a key the file does not have
 * is added to its section, a missing section appended).  *out is malloc'd,
 * NUL-terminated. */
int st_case_text_update(const char *text, size_t len,
                        const st_calib_key *keys, const double *values,
                        size_t n, char **out, st_error *err);

#include "slabtrack_end.h"

#endif /* SLABTRACK_CALIB_H */
