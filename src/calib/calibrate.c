/* src/calib/calibrate.c — model updating of the track bed from measured
 * modes (docs/CALIBRATION.md).
 *
 * Unknowns: θ_k = ln p_k of the fitted keys, kept inside their bounds
 * [a_k, b_k] (in ln) by the logistic map θ = a + (b − a)/(1 + e^{−u});
 * GSL's trust region (gsl_multifit_nlinear, Levenberg–Marquardt) works on
 * u.  Residuals, over the measured modes of the current pairing:
 *     r_j = √w_j (f_model − f_meas)/f_meas      [+ √(μ w_j) (1 − MAC_j)]
 * Jacobian by forward differences in u (step H_FIT), the keys of the
 * isolating layer first: they do not change the free–free basis, which is
 * then re-supported (st_bed_support) instead of solved again.
 *
 * Pairing: a pass pairs with the threshold (opts.mac_min) and fits over
 * the paired measured modes; inside the pass every evaluation re-pairs
 * those modes without threshold (so the residual vector keeps its size and
 * follows the modes as they move, swap order or change shape).  After a
 * pass the pairing with threshold is redone; if it differs, another pass.
 *
 * Statistics at the fit: the Jacobian J in θ by central differences (step
 * H_STAT), singular values (condition number), covariance
 * s² (JᵀJ)⁻¹ with s² = |r|²/(m − n), standard errors p σ_θ, correlations. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_multifit_nlinear.h>

#include "calib_impl.h"
#include "gsl_scope.h"
#include "../modes/modes_impl.h"

#define H_FIT 1e-6   /* forward-difference step in u */
#define H_STAT 1e-4  /* central-difference step in θ = ln p */
#define XTOL 1e-8
#define GTOL 1e-12
#define FTOL 1e-14
#define BOUND_TOL 1e-3 /* at a bound: within this share of ln(hi/lo) */
#define RANK_TOL 1e-10 /* singular values below this × the largest are 0 */

typedef struct {
    const st_case *base;
    const st_sensors *s;
    const st_measured *m;
    const st_calib_opts *o;
    size_t nk;
    const st_case_key **key;
    double *a, *b;        /* ln bounds */
    int *order;           /* key indices, layer keys first */
    /* free–free basis of the last non-layer key values */
    st_bed_modes *free_modes;
    st_case free_case;
    st_bed_modes *sup;    /* the last supported set */
    const st_bed_modes *cur; /* modes of the last evaluation */
    double *theta;        /* scratch nk */
    int *active;          /* measured modes of the pass */
    size_t n_active, n_res;
    int *pair;            /* scratch n_meas */
    double *mac;          /* scratch n_meas × max model modes */
    size_t mac_cap;
    double *f_model;      /* scratch, max model modes */
    /* the last residual evaluation, to reuse in the Jacobian */
    double *last_u, *last_r;
    int have_last;
    int evaluations, full_solves;
    int pass;                  /* the pairing pass, 0-based */
    /* the evaluation budget (progress): where the fit is, for the bound
     * of the evaluations still to come (evals_left) */
    int phase;            /* PHASE_* */
    int block_start;      /* evaluations when the current block began */
    int block_allow;      /* its most evaluations: the trust region's init
                           * 1 + nk, an iteration TRUST_TRIALS + nk */
    int iters_begun;      /* trust-region iterations of the pass begun */
    int hard;             /* a failure that must end the fit */
    st_error *err;
} calib_ctx;

/* The evaluation budget.  GSL's trust region (multifit_nlinear/trust.c)
 * evaluates f once at init and the Jacobian (nk evaluations here, fit_df
 * re-using the last f) at init and after each accepted step; an iteration
 * tries at most TRUST_TRIALS steps (it stops with GSL_ENOPROG after more
 * than 15 rejected ones).  So a pass takes at most 1 + nk + max_iter
 * (TRUST_TRIALS + nk) evaluations and its state 1 more; the fit 1 before
 * the passes and 1 + 2 nk after them (jacobian_theta). */
#define TRUST_TRIALS 16
enum { PHASE_BEFORE, PHASE_FIT, PHASE_STATE, PHASE_FINAL };

static int pass_allow(const calib_ctx *x)
{
    int nk = (int)x->nk;
    return 1 + nk + x->o->max_iter * (TRUST_TRIALS + nk) + 1;
}

/* The most evaluations still to come after the current one. */
static int evals_left(const calib_ctx *x)
{
    int nk = (int)x->nk, final = 1 + 2 * nk;
    int later = (x->o->max_passes - x->pass - 1) * pass_allow(x) + final;
    int used = x->evaluations - x->block_start;
    switch (x->phase) {
    case PHASE_BEFORE:
        return x->o->max_passes * pass_allow(x) + final;
    case PHASE_FIT: {
        int left = x->block_allow - used;
        int iters = x->o->max_iter - x->iters_begun;
        return (left > 0 ? left : 0) + (iters > 0 ? iters : 0) *
                                           (TRUST_TRIALS + nk) + 1 + later;
    }
    case PHASE_STATE:
        return later;
    default:
        return used < final ? final - used : 0;
    }
}

/* Enter a block of the budget (phase, its most evaluations). */
static void budget_block(calib_ctx *x, int phase, int allow)
{
    x->phase = phase;
    x->block_start = x->evaluations;
    x->block_allow = allow;
}

/* gsl_multifit_nlinear_driver's callback, after each iteration: the next
 * one begins. */
static void iteration_done(const size_t iter, void *params,
                           const gsl_multifit_nlinear_workspace *w)
{
    (void)iter, (void)w;
    calib_ctx *x = params;
    x->iters_begun++;
    budget_block(x, PHASE_FIT, x->iters_begun > x->o->max_iter
                                   ? 0 : TRUST_TRIALS + (int)x->nk);
}

void st_calib_opts_init(st_calib_opts *o)
{
    memset(o, 0, sizeof *o);
    o->mac_min = ST_CALIB_MAC_MIN;
    o->mac_weight = 0.0;
    o->free_free = 0;
    o->max_iter = 100;
    o->max_passes = 5;
    o->progress = NULL;
    o->progress_ctx = NULL;
}

static int is_layer_key(const st_calib_key *k)
{
    return strncmp(k->key, "isolating_layer.", 16) == 0;
}

static double *key_slot(st_case *c, const st_case_key *key)
{
    return (double *)((char *)c + key->offset);
}

static const double *sensor_shape(const st_bed_modes *b, size_t n_s, size_t i)
{
    return b->grid_shape + i * b->n_grid + (b->n_grid - n_s);
}

/* The free–free basis of w, solved again only if a key outside the
 * isolating layer differs from the cached one. */
static int free_basis(calib_ctx *x, const st_case *w)
{
    if (x->free_modes) {
        st_case t = *w;
        t.isolating_layer = x->free_case.isolating_layer;
        if (memcmp(&t, &x->free_case, sizeof t) == 0)
            return ST_OK;
    }
    st_bed_modes_free(x->free_modes);
    x->free_modes = NULL;
    x->full_solves++;
    int rc = st_bed_modes_at(w, 0, x->s->xy, x->s->n, &x->free_modes, x->err);
    if (!rc)
        x->free_case = *w;
    return rc;
}

/* The model's modes at key values theta (ln p).  ST_EINVAL: the case
 * refuses the values (soft); other codes are hard failures. */
static int model_at(calib_ctx *x, const double *theta)
{
    st_case w = *x->base;
    for (size_t k = 0; k < x->nk; k++)
        *key_slot(&w, x->key[k]) = exp(theta[k]);
    x->evaluations++;
    if (x->o->progress)
        x->o->progress(x->evaluations, x->evaluations + evals_left(x),
                       x->pass + 1, x->o->progress_ctx);
    int rc = st_case_validate(&w, x->err);
    if (rc)
        return ST_EINVAL;
    st_bed_modes_free(x->sup);
    x->sup = NULL;
    x->cur = NULL;
    if (w.slab.model == ST_BED_FILE) { /* cheap, and maybe 'included' */
        x->full_solves++;
        rc = st_bed_modes_at(&w, !x->o->free_free, x->s->xy, x->s->n, &x->sup,
                             x->err);
        x->cur = x->sup;
    } else if ((rc = free_basis(x, &w)) == ST_OK) {
        if (x->o->free_free) {
            x->cur = x->free_modes;
        } else {
            st_section sec;
            rc = st_section_eval(&w.slab, &sec, x->err);
            if (!rc)
                rc = st_bed_support(x->free_modes, w.isolating_layer.k,
                                    w.isolating_layer.loss_factor, sec.mu,
                                    w.slab.damping_ratio, &x->sup, x->err);
            x->cur = x->sup;
        }
    }
    if (!rc && (!x->cur || !x->cur->n_modes))
        rc = ST_ERROR_SET(x->err, ST_EINVAL, "the track bed has no modes "
                          "(slab.model = rigid?)");
    if (rc)
        x->hard = 1;
    return rc;
}

/* MAC matrix and frequencies of the current model; modes below
 * ST_CALIB_MIN_HZ get MAC 0 (never paired). */
static int model_mac(calib_ctx *x)
{
    const st_bed_modes *b = x->cur;
    size_t nm = b->n_modes, nj = x->m->n_modes, ns = x->s->n;
    if (nm > x->mac_cap) {
        double *p = realloc(x->mac, nj * nm * sizeof *p);
        double *q = p ? realloc(x->f_model, nm * sizeof *q) : NULL;
        if (p)
            x->mac = p;
        if (!p || !q) {
            x->hard = 1;
            ST_ERROR(x->err, ST_ENOMEM, "calibrate: out of memory");
        }
        x->f_model = q;
        x->mac_cap = nm;
    }
    for (size_t i = 0; i < nm; i++) {
        double w2 = b->omega2[i];
        x->f_model[i] = sqrt(w2 > 0.0 ? w2 : 0.0) / (2.0 * M_PI);
        const double *phi = sensor_shape(b, ns, i);
        for (size_t j = 0; j < nj; j++)
            x->mac[j + i * nj] = x->f_model[i] < ST_CALIB_MIN_HZ
                                     ? 0.0
                                     : st_mac(ns, NULL, x->m->shape + j * ns, phi);
    }
    return ST_OK;
}

static void u_to_theta(const calib_ctx *x, const double *u, double *theta)
{
    for (size_t k = 0; k < x->nk; k++)
        theta[k] = x->a[k] + (x->b[k] - x->a[k]) / (1.0 + exp(-u[k]));
}

static double theta_to_u(const calib_ctx *x, size_t k, double theta)
{
    return log((theta - x->a[k]) / (x->b[k] - theta));
}

/* Residuals of the active modes at theta, re-paired without threshold. */
static int residuals(calib_ctx *x, const double *theta, double *r)
{
    int rc = model_at(x, theta);
    if (!rc)
        rc = model_mac(x);
    if (rc)
        return rc;
    const st_measured *m = x->m;
    size_t nj = m->n_modes, q = 0;
    st_calib_pair(x->mac, m->freq_hz, x->active, nj, x->f_model,
                  x->cur->n_modes, 1e-9, x->pair);
    for (size_t j = 0; j < nj; j++) {
        if (!x->active[j])
            continue;
        int i = x->pair[j];
        double sw = sqrt(m->weight[j]);
        /* no partner at all (more measured than model modes): 100 % */
        double e = i >= 0 ? (x->f_model[i] - m->freq_hz[j]) / m->freq_hz[j]
                          : 1.0;
        r[q] = sw * e;
        if (x->o->mac_weight > 0.0)
            r[x->n_active + q] = sqrt(x->o->mac_weight) * sw *
                                 (i >= 0 ? 1.0 - x->mac[j + (size_t)i * nj]
                                         : 1.0);
        q++;
    }
    return ST_OK;
}

static int gsl_status(calib_ctx *x, int rc)
{
    (void)x;
    return rc == ST_OK ? GSL_SUCCESS : rc == ST_EINVAL && !x->hard
                                           ? GSL_EDOM
                                           : GSL_EFAILED;
}

static int fit_f(const gsl_vector *u, void *params, gsl_vector *f)
{
    calib_ctx *x = params;
    double *uu = x->last_u;
    for (size_t k = 0; k < x->nk; k++)
        uu[k] = gsl_vector_get(u, k);
    u_to_theta(x, uu, x->theta);
    int rc = residuals(x, x->theta, x->last_r);
    x->have_last = rc == ST_OK;
    if (rc)
        return gsl_status(x, rc);
    for (size_t q = 0; q < x->n_res; q++)
        gsl_vector_set(f, q, x->last_r[q]);
    return GSL_SUCCESS;
}

static int fit_df(const gsl_vector *u, void *params, gsl_matrix *J)
{
    calib_ctx *x = params;
    size_t nk = x->nk, n = x->n_res;
    double *u0 = malloc(2 * nk * sizeof *u0), *r0 = malloc(2 * n * sizeof *r0);
    if (!u0 || !r0) {
        free(u0);
        free(r0);
        x->hard = 1;
        ST_ERROR_SET(x->err, ST_ENOMEM, "calibrate: out of memory");
        return GSL_ENOMEM;
    }
    double *uh = u0 + nk, *rh = r0 + n;
    int same = x->have_last;
    for (size_t k = 0; k < nk; k++) {
        u0[k] = gsl_vector_get(u, k);
        same = same && u0[k] == x->last_u[k];
    }
    int rc = ST_OK;
    if (same) {
        memcpy(r0, x->last_r, n * sizeof *r0);
    } else {
        u_to_theta(x, u0, x->theta);
        rc = residuals(x, x->theta, r0);
    }
    for (size_t o = 0; o < nk && !rc; o++) {
        size_t k = (size_t)x->order[o];
        memcpy(uh, u0, nk * sizeof *uh);
        uh[k] += H_FIT;
        u_to_theta(x, uh, x->theta);
        rc = residuals(x, x->theta, rh);
        for (size_t q = 0; q < n && !rc; q++)
            gsl_matrix_set(J, q, k, (rh[q] - r0[q]) / H_FIT);
    }
    x->have_last = 0;
    free(u0);
    free(r0);
    return gsl_status(x, rc);
}

/* --------------------------------------------------------------- states */

static void state_free(st_calib_state *s)
{
    free(s->f_model);
    free(s->label);
    free(s->mac);
    free(s->pair);
    free(s->err);
    memset(s, 0, sizeof *s);
}

/* The measured modes against the model at theta, paired with threshold. */
static int take_state(calib_ctx *x, const double *theta, st_calib_state *s)
{
    int rc = model_at(x, theta);
    if (!rc)
        rc = model_mac(x);
    if (rc)
        return rc; /* a refused case keeps st_case_validate's message */
    size_t nm = x->cur->n_modes, nj = x->m->n_modes;
    state_free(s);
    s->n_model = nm;
    s->f_model = malloc(nm * sizeof *s->f_model);
    s->label = malloc(nm * sizeof *s->label);
    s->mac = malloc(nj * nm * sizeof *s->mac);
    s->pair = malloc(nj * sizeof *s->pair);
    s->err = malloc(nj * sizeof *s->err);
    if (!s->f_model || !s->label || !s->mac || !s->pair || !s->err)
        ST_ERROR(x->err, ST_ENOMEM, "calibrate: out of memory");
    memcpy(s->f_model, x->f_model, nm * sizeof *s->f_model);
    memcpy(s->label, x->cur->label, nm * sizeof *s->label);
    memcpy(s->mac, x->mac, nj * nm * sizeof *s->mac);
    st_calib_pair(s->mac, x->m->freq_hz, NULL, nj, s->f_model, nm,
                  x->o->mac_min, s->pair);
    s->n_paired = 0;
    s->max_abs_err = 0.0;
    for (size_t j = 0; j < nj; j++) {
        int i = s->pair[j];
        s->err[j] = NAN;
        if (i < 0)
            continue;
        s->err[j] = (s->f_model[i] - x->m->freq_hz[j]) / x->m->freq_hz[j];
        s->max_abs_err = fmax(s->max_abs_err, fabs(s->err[j]));
        s->n_paired++;
    }
    return ST_OK;
}

/* ----------------------------------------------------------- statistics */

static void key_name_list(const calib_ctx *x, const st_calib_key *keys,
                          const gsl_vector *v, char *buf, size_t n)
{
    size_t len = strlen(buf);
    for (size_t k = 0; k < x->nk && len < n; k++) {
        double c = gsl_vector_get(v, k);
        if (fabs(c) < 0.1)
            continue;
        len += (size_t)snprintf(buf + len, n - len, "%s %s (%+.2f)",
                                len && buf[len - 1] != ' ' ? "," : "",
                                keys[k].key, c);
    }
}

/* Condition, covariance, correlations and the identifiability verdict
 * from the Jacobian J (n × nk) in θ and the residuals r at the fit. */
static int statistics(calib_ctx *x, const st_calib_key *keys, gsl_matrix *J,
                      const double *r, st_calib_result *res)
{
    size_t n = J->size1, nk = x->nk;
    double ssr = 0.0;
    for (size_t q = 0; q < n; q++)
        ssr += r[q] * r[q];
    res->rms = sqrt(ssr / (double)n);
    double colmax = 0.0, *coln = malloc(nk * sizeof *coln);
    gsl_matrix *V = gsl_matrix_alloc(nk, nk);
    gsl_vector *S = gsl_vector_alloc(nk), *work = gsl_vector_alloc(nk);
    gsl_matrix *A = gsl_matrix_alloc(n, nk);
    if (!coln || !V || !S || !work || !A) {
        free(coln);
        gsl_matrix_free(V);
        gsl_vector_free(S);
        gsl_vector_free(work);
        gsl_matrix_free(A);
        ST_ERROR(x->err, ST_ENOMEM, "calibrate: out of memory");
    }
    for (size_t k = 0; k < nk; k++) {
        gsl_vector_view c = gsl_matrix_column(J, k);
        coln[k] = gsl_blas_dnrm2(&c.vector);
        colmax = fmax(colmax, coln[k]);
    }
    gsl_matrix_memcpy(A, J);
    int st = gsl_linalg_SV_decomp(A, V, S, work);
    double s0 = gsl_vector_get(S, 0), smin = gsl_vector_get(S, nk - 1);
    res->cond = st ? NAN : smin > 0.0 ? s0 / smin : INFINITY;
    res->sv_min = smin;
    res->sv_max = s0;
    int rank_def = st || !(smin > RANK_TOL * s0);
    double s2 = n > nk ? ssr / (double)(n - nk) : NAN;
    /* (JᵀJ)⁺ = V Σ⁻² Vᵀ over the singular values that are not zero; a key
     * with a share of the null directions is not identifiable (INFINITY),
     * the others keep their errors */
    double *null_share = calloc(nk, sizeof *null_share);
    if (!null_share)
        st = GSL_ENOMEM;
    for (size_t i = 0; i < nk && !st; i++) {
        double si = gsl_vector_get(S, i);
        for (size_t k = 0; k < nk; k++) {
            double vk = gsl_matrix_get(V, k, i);
            if (!(si > RANK_TOL * s0))
                null_share[k] += vk * vk;
            for (size_t l = 0; l < nk && si > RANK_TOL * s0; l++)
                res->corr[k + l * nk] += vk * gsl_matrix_get(V, l, i) / (si * si);
        }
    }
    for (size_t k = 0; k < nk; k++) {
        int lost = st || null_share[k] > 1e-2;
        double ckk = res->corr[k + k * nk];
        res->std_err[k] = lost ? INFINITY : isnan(s2) ? NAN
                                          : res->value[k] * sqrt(s2 * ckk);
    }
    for (size_t k = 0; k < nk; k++)
        for (size_t l = 0; l < nk; l++)
            if (l != k)
                res->corr[k + l * nk] =
                    isinf(res->std_err[k]) || isinf(res->std_err[l])
                        ? NAN
                        : res->corr[k + l * nk] /
                              sqrt(res->corr[k + k * nk] * res->corr[l + l * nk]);
    for (size_t k = 0; k < nk; k++)
        res->corr[k + k * nk] = isinf(res->std_err[k]) ? NAN : 1.0;
    free(null_share);
    /* the verdict, in plain words */
    char *w = res->warning;
    size_t wn = sizeof res->warning, len = 0;
    w[0] = '\0';
    for (size_t k = 0; k < nk; k++)
        if (!(coln[k] > 1e-8 * colmax) && len < wn)
            len += (size_t)snprintf(w + len, wn - len, "%s%s does not change "
                                    "any paired frequency: it cannot be "
                                    "identified from these data", len ? "; " : "",
                                    keys[k].key);
    double cmax = 0.0; /* the most correlated pair */
    size_t ck = 0, cl = 0;
    for (size_t k = 0; k < nk && !rank_def; k++)
        for (size_t l = k + 1; l < nk; l++)
            if (fabs(res->corr[k + l * nk]) > fabs(cmax)) {
                cmax = res->corr[k + l * nk];
                ck = k;
                cl = l;
            }
    int flagged = rank_def || fabs(cmax) >= ST_CALIB_CORR_LIMIT ||
                  !(res->cond < ST_CALIB_COND_LIMIT);
    if (flagged && len == 0) { /* a key without effect explains it */
        if (nk == 2 && !rank_def && fabs(cmax) >= ST_CALIB_CORR_LIMIT) {
            len += (size_t)snprintf(
                w + len, wn - len,
                "%s%s and %s are not separately identifiable from these data "
                "(correlation %+.4f, condition number %.3g): the data fix "
                "only a combination of them; fix one of them or add data "
                "that tells them apart", len ? "; " : "", keys[0].key,
                keys[1].key, cmax, res->cond);
        } else {
            char comb[512] = "", pair[256] = "";
            if (!st) {
                gsl_vector_view v = gsl_matrix_column(V, nk - 1);
                key_name_list(x, keys, &v.vector, comb, sizeof comb);
            }
            if (!rank_def)
                snprintf(pair, sizeof pair, "largest correlation %+.4f, "
                         "between %s and %s; ", cmax, keys[ck].key,
                         keys[cl].key);
            len += (size_t)snprintf(
                w + len, wn - len,
                "%sthe keys are not separately identifiable from these data "
                "(%scondition number %.3g): the data hardly constrain the "
                "direction%s in ln(key); fix a key of that direction or add "
                "data that moves it", len ? "; " : "", pair, res->cond, comb);
        }
    }
    res->identifiable = len == 0;
    free(coln);
    gsl_matrix_free(V);
    gsl_vector_free(S);
    gsl_vector_free(work);
    gsl_matrix_free(A);
    return ST_OK;
}

/* The Jacobian in θ by central differences (layer keys first, each side
 * re-using the basis of the fit point where it can). */
static int jacobian_theta(calib_ctx *x, const double *theta, gsl_matrix *J,
                          double *r0)
{
    size_t nk = x->nk, n = x->n_res;
    double *t = malloc(nk * sizeof *t), *rp = malloc(2 * n * sizeof *rp);
    int rc = !t || !rp ? ST_ERROR_SET(x->err, ST_ENOMEM, "out of memory")
                       : residuals(x, theta, r0);
    double *rm = rp + n;
    for (size_t o = 0; o < nk && !rc; o++) {
        size_t k = (size_t)x->order[o];
        memcpy(t, theta, nk * sizeof *t);
        t[k] = theta[k] + H_STAT;
        rc = residuals(x, t, rp);
        t[k] = theta[k] - H_STAT;
        if (!rc)
            rc = residuals(x, t, rm);
        for (size_t q = 0; q < n && !rc; q++)
            gsl_matrix_set(J, q, k, (rp[q] - rm[q]) / (2.0 * H_STAT));
    }
    free(t);
    free(rp);
    return rc;
}

/* ------------------------------------------------------------- the fit */

/* One pass: the trust region from u over the active modes. */
static int fit_pass(calib_ctx *x, gsl_vector *u, st_calib_result *res)
{
    size_t n = x->n_res, p = x->nk;
    gsl_multifit_nlinear_parameters fp =
        gsl_multifit_nlinear_default_parameters();
    fp.scale = gsl_multifit_nlinear_scale_more;
    gsl_multifit_nlinear_workspace *w =
        gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &fp, n, p);
    if (!w)
        ST_ERROR(x->err, ST_ENOMEM, "calibrate: out of memory (GSL)");
    gsl_multifit_nlinear_fdf fdf;
    memset(&fdf, 0, sizeof fdf);
    fdf.f = fit_f;
    fdf.df = fit_df;
    fdf.n = n;
    fdf.p = p;
    fdf.params = x;
    x->have_last = 0;
    int info = 0, rc = ST_OK;
    x->iters_begun = 0;
    budget_block(x, PHASE_FIT, 1 + (int)p);
    int st = gsl_multifit_nlinear_init(u, &fdf, w);
    if (st == GSL_SUCCESS) {
        x->iters_begun = 1;
        budget_block(x, PHASE_FIT, TRUST_TRIALS + (int)p);
        st = gsl_multifit_nlinear_driver((size_t)x->o->max_iter, XTOL, GTOL,
                                         FTOL, iteration_done, x, &info, w);
    }
    res->iterations += (int)gsl_multifit_nlinear_niter(w);
    if (x->hard)
        rc = x->err->code ? x->err->code : ST_EINVAL;
    else if (st == GSL_SUCCESS || st == GSL_ENOPROG)
        res->converged = 1; /* ENOPROG: no step reduces |r| (at the optimum
                             * to the noise of the finite differences) */
    else if (st == GSL_EMAXITER)
        res->converged = 0;
    else {
        char why[sizeof x->err->msg]; /* the refused case's own message */
        snprintf(why, sizeof why, "%s", st == GSL_EDOM ? x->err->msg : "");
        rc = ST_ERROR_SET(x->err, ST_ENOCONV, "calibrate: the trust region "
                          "stopped: %s%s%s%s", gsl_strerror(st),
                          *why ? " (" : "", why, *why ? ")" : "");
    }
    if (!rc)
        gsl_vector_memcpy(u, gsl_multifit_nlinear_position(w));
    gsl_multifit_nlinear_free(w);
    return rc;
}

/* Active set = the modes paired with threshold in s; 1 if it changed. */
static int set_active(calib_ctx *x, const st_calib_state *s)
{
    int changed = 0;
    x->n_active = 0;
    for (size_t j = 0; j < x->m->n_modes; j++) {
        int a = s->pair[j] >= 0;
        changed |= a != x->active[j];
        x->active[j] = a;
        x->n_active += (size_t)a;
    }
    x->n_res = x->n_active * (x->o->mac_weight > 0.0 ? 2 : 1);
    return changed;
}

static int result_alloc(st_calib_result *r, size_t nk)
{
    r->start = calloc(nk, sizeof *r->start);
    r->value = calloc(nk, sizeof *r->value);
    r->std_err = calloc(nk, sizeof *r->std_err);
    r->corr = calloc(nk * nk, sizeof *r->corr);
    r->at_bound = calloc(nk, sizeof *r->at_bound);
    return r->start && r->value && r->std_err && r->corr && r->at_bound;
}

void st_calib_result_free(st_calib_result *r)
{
    if (!r)
        return;
    free(r->start);
    free(r->value);
    free(r->std_err);
    free(r->corr);
    free(r->at_bound);
    state_free(&r->before);
    state_free(&r->after);
    free(r);
}

static void ctx_free(calib_ctx *x)
{
    free(x->key);
    free(x->a);
    free(x->order);
    free(x->theta);
    free(x->active);
    free(x->pair);
    free(x->mac);
    free(x->f_model);
    free(x->last_u);
    free(x->last_r);
    st_bed_modes_free(x->free_modes);
    st_bed_modes_free(x->sup);
}

static int ctx_init(calib_ctx *x, const st_case *c, const st_sensors *s,
                    const st_measured *m, const st_calib_key *keys,
                    size_t nk, const st_calib_opts *o, st_error *err)
{
    memset(x, 0, sizeof *x);
    x->base = c;
    x->s = s;
    x->m = m;
    x->o = o;
    x->nk = nk;
    x->err = err;
    size_t nj = m->n_modes;
    x->key = malloc(nk * sizeof *x->key);
    x->a = malloc(2 * nk * sizeof *x->a);
    x->order = malloc(nk * sizeof *x->order);
    x->theta = malloc(nk * sizeof *x->theta);
    x->active = calloc(nj, sizeof *x->active);
    x->pair = malloc(nj * sizeof *x->pair);
    x->last_u = malloc(nk * sizeof *x->last_u);
    x->last_r = malloc(2 * nj * sizeof *x->last_r);
    if (!x->key || !x->a || !x->order || !x->theta || !x->active ||
        !x->pair || !x->last_u || !x->last_r)
        ST_ERROR(err, ST_ENOMEM, "calibrate: out of memory");
    x->b = x->a + nk;
    size_t no = 0;
    for (int layer = 1; layer >= 0; layer--)
        for (size_t k = 0; k < nk; k++)
            if (is_layer_key(&keys[k]) == layer)
                x->order[no++] = (int)k;
    for (size_t k = 0; k < nk; k++) {
        char why[256];
        x->key[k] = st_calib_key_lookup(keys[k].key, why, sizeof why);
        if (!x->key[k])
            ST_ERROR(err, ST_EINVAL, "--fit %s: %s", keys[k].key, why);
        for (size_t l = 0; l < k; l++)
            if (x->key[l] == x->key[k])
                ST_ERROR(err, ST_EINVAL, "--fit %s: the key is given twice",
                         keys[k].key);
        double v = *(const double *)((const char *)c + x->key[k]->offset);
        if (!(keys[k].lo > 0.0 && keys[k].lo < v && v < keys[k].hi))
            ST_ERROR(err, ST_EINVAL, "--fit %s: start %g outside the bounds "
                     "(%g, %g)", keys[k].key, v, keys[k].lo, keys[k].hi);
        x->a[k] = log(keys[k].lo);
        x->b[k] = log(keys[k].hi);
    }
    return ST_OK;
}

static int calibrate(calib_ctx *x, const st_calib_key *keys,
                     st_calib_result *res)
{
    size_t nk = x->nk, nj = x->m->n_modes;
    gsl_vector *u = gsl_vector_alloc(nk);
    gsl_matrix *J = NULL;
    double *r = NULL;
    if (!u)
        ST_ERROR(x->err, ST_ENOMEM, "calibrate: out of memory");
    for (size_t k = 0; k < nk; k++) {
        res->start[k] = *(const double *)((const char *)x->base +
                                          x->key[k]->offset);
        x->theta[k] = log(res->start[k]);
        gsl_vector_set(u, k, theta_to_u(x, k, x->theta[k]));
    }
    int rc = take_state(x, x->theta, &res->before);
    if (!rc)
        set_active(x, &res->before);
    for (int pass = 0; !rc && pass < x->o->max_passes; pass++) {
        x->pass = pass;
        if (x->n_active < nk) {
            rc = ST_ERROR_SET(x->err, ST_EINVAL, "%s:%d: only %zu of the %zu "
                              "measured modes pair with a model mode (MAC >= "
                              "%g): %zu fitted keys need at least as many",
                              x->m->path, x->m->last_line, x->n_active, nj,
                              x->o->mac_min, nk);
            break;
        }
        res->passes = pass + 1;
        if ((rc = fit_pass(x, u, res)))
            break;
        double *uu = x->last_u;
        for (size_t k = 0; k < nk; k++)
            uu[k] = gsl_vector_get(u, k);
        u_to_theta(x, uu, x->theta);
        budget_block(x, PHASE_STATE, 1);
        if ((rc = take_state(x, x->theta, &res->after)))
            break;
        if (!set_active(x, &res->after))
            break;
    }
    if (!rc) {
        J = gsl_matrix_alloc(x->n_res, nk);
        r = malloc(x->n_res * sizeof *r);
        if (!J || !r)
            rc = ST_ERROR_SET(x->err, ST_ENOMEM, "calibrate: out of memory");
    }
    budget_block(x, PHASE_FINAL, 1 + 2 * (int)nk);
    if (!rc)
        rc = jacobian_theta(x, x->theta, J, r);
    if (!rc) {
        for (size_t k = 0; k < nk; k++) {
            res->value[k] = exp(x->theta[k]);
            double span = x->b[k] - x->a[k];
            res->at_bound[k] = x->theta[k] - x->a[k] < BOUND_TOL * span   ? -1
                               : x->b[k] - x->theta[k] < BOUND_TOL * span ? 1
                                                                          : 0;
        }
        rc = statistics(x, keys, J, r, res);
    }
    res->evaluations = x->evaluations;
    res->full_solves = x->full_solves;
    gsl_vector_free(u);
    gsl_matrix_free(J);
    free(r);
    return rc;
}

int st_calibrate(const st_case *c, const st_sensors *s, const st_measured *m,
                 const st_calib_key *keys, size_t n_keys,
                 const st_calib_opts *o, st_calib_result **out, st_error *err)
{
    *out = NULL;
    if (!n_keys)
        ST_ERROR(err, ST_EINVAL, "calibrate: no keys to fit");
    if (m->n_sensors != s->n)
        ST_ERROR(err, ST_EINVAL, "calibrate: %s has %zu sensors, %s %zu",
                 m->path, m->n_sensors, s->path, s->n);
    if (m->n_modes < n_keys)
        ST_ERROR(err, ST_EINVAL, "%s:%d: %zu measured mode(s) for %zu fitted "
                 "keys: need at least as many modes as keys", m->path,
                 m->last_line, m->n_modes, n_keys);
    if (!(o->mac_min > 0.0 && o->mac_min <= 1.0) || !(o->mac_weight >= 0.0) ||
        o->max_iter < 1 || o->max_passes < 1)
        ST_ERROR(err, ST_EINVAL, "calibrate: options out of range (MAC "
                 "threshold %g in (0, 1], MAC weight %g >= 0)", o->mac_min,
                 o->mac_weight);
    int rc = st_sensors_check(s, c, err);
    if (rc)
        return rc;
    calib_ctx x;
    st_calib_result *res = calloc(1, sizeof *res);
    rc = ctx_init(&x, c, s, m, keys, n_keys, o, err);
    if (!rc && (!res || !result_alloc(res, n_keys)))
        rc = ST_ERROR_SET(err, ST_ENOMEM, "calibrate: out of memory");
    if (!rc) {
        res->n_keys = n_keys;
        res->n_meas = m->n_modes;
        st_gsl_scope_enter(); /* GSL's vectors, trust region and SVD */
        rc = calibrate(&x, keys, res);
        st_gsl_scope_leave();
    }
    ctx_free(&x);
    if (rc)
        st_calib_result_free(res);
    else
        *out = res;
    return rc;
}
