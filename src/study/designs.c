/* src/study/designs.c — design sets for a study (include/slabtrack_study.h):
 * the full-factorial grid, a Sobol sample (GSL's gsl_qrng, digitally
 * shifted) and a Latin hypercube (GSL's mt19937 and gsl_ran_shuffle). */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#include <gsl/gsl_qrng.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "slabtrack_study.h"
#include "st_impl.h"
#include "gsl_scope.h"

#define MAX_DESIGNS 10000000.0

static int check_axes(const st_design_axis *a, size_t n_keys, int grid,
                      st_error *err)
{
    if (n_keys == 0 || n_keys > ST_STUDY_MAX_KEYS)
        ST_ERROR(err, ST_EINVAL, "designs: %zu keys (1 to %d)", n_keys,
                 ST_STUDY_MAX_KEYS);
    for (size_t k = 0; k < n_keys; k++) {
        if (!isfinite(a[k].lo) || !isfinite(a[k].hi))
            ST_ERROR(err, ST_EINVAL, "designs: key %zu: range not finite",
                     k + 1);
        if (a[k].log_spacing && !(a[k].lo > 0.0 && a[k].hi > 0.0))
            ST_ERROR(err, ST_EINVAL, "designs: key %zu: log spacing needs "
                     "both ends > 0 (%g, %g)", k + 1, a[k].lo, a[k].hi);
        if (grid && a[k].n == 0)
            ST_ERROR(err, ST_EINVAL, "designs: key %zu: no value (N = 0)",
                     k + 1);
        if (!grid && !(a[k].hi > a[k].lo))
            ST_ERROR(err, ST_EINVAL, "designs: key %zu: empty range [%g, %g] "
                     "(need FROM < TO)", k + 1, a[k].lo, a[k].hi);
    }
    return ST_OK;
}

/* The value at fraction u in [0, 1] of axis a. */
static double at(const st_design_axis *a, double u)
{
    if (a->log_spacing)
        return a->lo * pow(a->hi / a->lo, u);
    return a->lo + (a->hi - a->lo) * u;
}

int st_design_grid(const st_design_axis *axes, size_t n_keys, double **values,
                   size_t *n_designs, st_error *err)
{
    *values = NULL;
    *n_designs = 0;
    int rc = check_axes(axes, n_keys, 1, err);
    if (rc != ST_OK)
        return rc;
    double total = 1.0;
    for (size_t k = 0; k < n_keys; k++)
        total *= (double)axes[k].n;
    if (total > MAX_DESIGNS)
        ST_ERROR(err, ST_EINVAL, "designs: the grid has %.4g designs (at "
                 "most %.0f)", total, MAX_DESIGNS);
    size_t n = (size_t)total;
    double *v = malloc(n * n_keys * sizeof *v);
    if (!v)
        ST_ERROR(err, ST_ENOMEM, "designs: out of memory (%zu designs)", n);
    for (size_t i = 0; i < n; i++) {
        size_t r = i;
        for (size_t k = n_keys; k-- > 0;) {
            size_t m = axes[k].n, j = r % m;
            r /= m;
            double x = m > 1 ? at(&axes[k], (double)j / (double)(m - 1))
                             : axes[k].lo;
            if (m > 1 && j == m - 1)
                x = axes[k].hi; /* exactly the end given */
            v[i * n_keys + k] = x;
        }
    }
    *values = v;
    *n_designs = n;
    return ST_OK;
}

/* Sobol points with a digital shift: the 32-bit fixed-point form of each
 * coordinate XOR a random mask (an XOR keeps every dyadic bin's count).
 * Point 0 is the origin (GSL leaves it out). */
static int sobol(const st_design_axis *axes, size_t n_keys, size_t n,
                 unsigned long seed, double *v, st_error *err)
{
    if (n_keys > 40)
        ST_ERROR(err, ST_EINVAL, "designs: Sobol sample of %zu keys (GSL "
                 "gives at most 40)", n_keys);
    gsl_qrng *q = st_gsl_qrng_alloc(gsl_qrng_sobol, (unsigned)n_keys);
    gsl_rng *r = st_gsl_rng_alloc(gsl_rng_mt19937);
    if (!q || !r) {
        gsl_qrng_free(q);
        gsl_rng_free(r);
        ST_ERROR(err, ST_ENOMEM, "designs: out of memory");
    }
    gsl_rng_set(r, seed);
    uint32_t mask[40] = {0};
    for (size_t k = 0; seed && k < n_keys; k++)
        mask[k] = (uint32_t)gsl_rng_get(r); /* mt19937: 32 random bits */
    double x[40] = {0};
    for (size_t i = 0; i < n; i++) {
        /* GSL starts at the sequence's second point: the first is 0, and
         * only with it do the first 2^m points form the net */
        if (i > 0)
            gsl_qrng_get(q, x);
        for (size_t k = 0; k < n_keys; k++) {
            uint32_t b = (uint32_t)ldexp(x[k], 32) ^ mask[k];
            /* centre of the 2^-32 cell: never exactly 0 or 1 */
            double u = ldexp((double)b + 0.5, -32);
            v[i * n_keys + k] = at(&axes[k], u);
        }
    }
    gsl_qrng_free(q);
    gsl_rng_free(r);
    return ST_OK;
}

static int lhs(const st_design_axis *axes, size_t n_keys, size_t n,
               unsigned long seed, double *v, st_error *err)
{
    gsl_rng *r = st_gsl_rng_alloc(gsl_rng_mt19937);
    size_t *perm = malloc(n * sizeof *perm);
    if (!r || !perm) {
        gsl_rng_free(r);
        free(perm);
        ST_ERROR(err, ST_ENOMEM, "designs: out of memory");
    }
    gsl_rng_set(r, seed);
    for (size_t k = 0; k < n_keys; k++) {
        for (size_t i = 0; i < n; i++)
            perm[i] = i;
        gsl_ran_shuffle(r, perm, n, sizeof *perm);
        for (size_t i = 0; i < n; i++) {
            double u = ((double)perm[i] + gsl_rng_uniform_pos(r)) / (double)n;
            v[i * n_keys + k] = at(&axes[k], u);
        }
    }
    gsl_rng_free(r);
    free(perm);
    return ST_OK;
}

int st_design_sample(int method, const st_design_axis *axes, size_t n_keys,
                     size_t n, unsigned long seed, double **values,
                     st_error *err)
{
    *values = NULL;
    int rc = check_axes(axes, n_keys, 0, err);
    if (rc != ST_OK)
        return rc;
    if (n == 0 || (double)n > MAX_DESIGNS)
        ST_ERROR(err, ST_EINVAL, "designs: sample of %zu designs (1 to %.0f)",
                 n, MAX_DESIGNS);
    if (method != ST_SAMPLE_SOBOL && method != ST_SAMPLE_LHS)
        ST_ERROR(err, ST_EINVAL, "designs: sampling method %d unknown",
                 method);
    double *v = malloc(n * n_keys * sizeof *v);
    if (!v)
        ST_ERROR(err, ST_ENOMEM, "designs: out of memory (%zu designs)", n);
    rc = method == ST_SAMPLE_SOBOL ? sobol(axes, n_keys, n, seed, v, err)
                                   : lhs(axes, n_keys, n, seed, v, err);
    if (rc != ST_OK) {
        free(v);
        return rc;
    }
    *values = v;
    return ST_OK;
}
