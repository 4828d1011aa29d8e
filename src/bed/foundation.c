/* src/bed/foundation.c — the baseplate on its foundation, under the
 * isolating layer (docs/TRACK_BED.md "The baseplate on its foundation").
 *
 * Without a [foundation] the baseplate is the rigid ground (MODEL.md §3).
 * With one it is a body of its own: its free–free modes ψ_j from the same
 * model as the slab (plate or beam; or only its rigid-body modes), carried
 * by k_f (1 + iη_f) per area over its whole plan A_b and carrying the
 * layer, which acts on the relative displacement w_slab − w_base over the
 * slab's plan A_s.  Here the baseplate's modes are solved and the coupling
 * integrals of header bed_impl.h are formed by Gauss quadrature over A_s
 * (exact for the plate's polynomial shapes; converged to rounding for the
 * beam's); st_bed_support then solves the coupled modal problem. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_integration.h>

#include "bed_impl.h"

#define BEAM_PANELS 32     /* beam: Gauss panels along the slab ... */
#define BEAM_PANEL_POINTS 16 /* ... of this many points each */

void st_bed_base_free(st_bed_base *b)
{
    if (!b)
        return;
    free(b->omega2);
    free(b->csb);
    free(b->cbb);
    free(b->cf);
    free(b->label);
    free(b->grid_xy);
    free(b->grid_shape);
    free(b);
}

static void *dup(const void *p, size_t bytes)
{
    void *q = malloc(bytes ? bytes : 1);
    if (q && bytes)
        memcpy(q, p, bytes);
    return q;
}

st_bed_base *st_bed_base_copy(const st_bed_base *b)
{
    if (!b)
        return NULL;
    st_bed_base *c = calloc(1, sizeof *c);
    if (!c)
        return NULL;
    *c = *b;
    size_t nb = b->nb;
    c->omega2 = dup(b->omega2, nb * sizeof *b->omega2);
    c->csb = dup(b->csb, b->ns * nb * sizeof *b->csb);
    c->cbb = dup(b->cbb, nb * nb * sizeof *b->cbb);
    c->cf = dup(b->cf, nb * nb * sizeof *b->cf);
    c->label = dup(b->label, nb * sizeof *b->label);
    c->grid_xy = dup(b->grid_xy, 2 * b->n_grid * sizeof *b->grid_xy);
    c->grid_shape = dup(b->grid_shape, b->n_grid * nb * sizeof *b->grid_shape);
    if (!c->omega2 || !c->csb || !c->cbb || !c->cf || !c->label ||
        !c->grid_xy || !c->grid_shape) {
        st_bed_base_free(c);
        return NULL;
    }
    return c;
}

void st_bed_baseplate_case(const st_case *c, st_case *b)
{
    *b = *c;
    st_layer half = c->slab.baseplate;
    half.height *= 0.5;
    b->slab.slab = half;
    b->slab.filling = half;
    b->foundation.stiffness = 0.0;
}

/* Gauss points and weights over the slab's plan A_s. */
static int layer_quadrature(const st_case *c, double **xy, double **wt,
                            size_t *n, st_error *err)
{
    double L = c->slab.length, W = c->slab.slab.width;
    int plate = c->slab.model == ST_BED_PLATE;
    /* plate: w of slab and baseplate are of degree p in x and y, their
     * product 2p, exact with p + 1 points */
    size_t nx = plate ? (size_t)c->slab.basis_order + 1
                      : BEAM_PANELS * BEAM_PANEL_POINTS;
    size_t ny = plate ? nx : 1, npan = plate ? 1 : BEAM_PANELS;
    size_t per = nx / npan;
    *n = nx * ny;
    *xy = malloc(2 * *n * sizeof **xy);
    *wt = malloc(*n * sizeof **wt);
    gsl_integration_glfixed_table *t = gsl_integration_glfixed_table_alloc(per);
    gsl_integration_glfixed_table *ty =
        plate ? gsl_integration_glfixed_table_alloc(ny) : NULL;
    if (!*xy || !*wt || !t || (plate && !ty)) {
        gsl_integration_glfixed_table_free(t);
        if (ty)
            gsl_integration_glfixed_table_free(ty);
        ST_ERROR(err, ST_ENOMEM, "foundation: out of memory (quadrature)");
    }
    for (size_t iy = 0; iy < ny; iy++) {
        double y = 0.0, wy = W;
        if (plate)
            gsl_integration_glfixed_point(-0.5 * W, 0.5 * W, iy, &y, &wy, ty);
        for (size_t ix = 0; ix < nx; ix++) {
            size_t pan = ix / per;
            double a = L * (double)pan / (double)npan, x, wx;
            gsl_integration_glfixed_point(a, a + L / (double)npan, ix % per,
                                          &x, &wx, t);
            size_t k = ix + iy * nx;
            (*xy)[2 * k] = x;
            (*xy)[2 * k + 1] = y;
            (*wt)[k] = wx * wy;
        }
    }
    gsl_integration_glfixed_table_free(t);
    if (ty)
        gsl_integration_glfixed_table_free(ty);
    return ST_OK;
}

/* The free–free set of case c with the points xy (n_pts, kept on its grid)
 * and the quadrature points q (nq, taken off the grid into *qs, nq × modes,
 * scaled to unit modal mass). */
static int free_with_quadrature(const st_case *c, const double *xy,
                                size_t n_pts, const double *q, size_t nq,
                                st_bed_modes **out, double **qs, st_error *err)
{
    *out = NULL;
    *qs = NULL;
    size_t np = n_pts + nq;
    double *pts = malloc(2 * np * sizeof *pts);
    if (!pts)
        ST_ERROR(err, ST_ENOMEM, "foundation: out of memory (points)");
    if (n_pts)
        memcpy(pts, xy, 2 * n_pts * sizeof *pts);
    memcpy(pts + 2 * n_pts, q, 2 * nq * sizeof *pts);
    st_bed_modes *m = NULL;
    int rc = c->slab.model == ST_BED_PLATE
                 ? st_bed_plate_free_modes_at(c, pts, np, &m, err)
                 : st_bed_beam_free_at(c, pts, np, &m, err);
    free(pts);
    if (rc)
        return rc;
    size_t nm = m->n_modes, ng = m->n_grid, g1 = ng - nq;
    *qs = malloc(nq * (nm ? nm : 1) * sizeof **qs);
    if (!*qs) {
        st_bed_modes_free(m);
        ST_ERROR(err, ST_ENOMEM, "foundation: out of memory (points)");
    }
    for (size_t i = 0; i < nm; i++) {
        double sc = 1.0 / sqrt(m->modal_mass[i]);
        for (size_t k = 0; k < nq; k++)
            (*qs)[k + i * nq] = sc * m->grid_shape[g1 + k + i * ng];
    }
    /* drop the quadrature rows: grid_shape becomes g1 × nm in place */
    for (size_t i = 0; i < nm; i++)
        memmove(m->grid_shape + i * g1, m->grid_shape + i * ng,
                g1 * sizeof *m->grid_shape);
    m->n_grid = g1;
    *out = m;
    return ST_OK;
}

/* Keep only the rigid-body modes (bounce, pitch, roll) of a free set and
 * their columns of the quadrature values qs (nq rows). */
static int keep_rigid(st_bed_modes *m, double *qs, size_t nq, st_error *err)
{
    size_t kept = 0, ng = m->n_grid, nn = m->n_nodes, n0 = m->n_modes;
    size_t *idx = malloc((n0 ? n0 : 1) * sizeof *idx);
    double *mw = malloc((n0 ? n0 * n0 : 1) * sizeof *mw);
    if (!idx || !mw) {
        free(idx);
        free(mw);
        ST_ERROR(err, ST_ENOMEM, "foundation: out of memory (rigid baseplate)");
    }
    for (size_t i = 0; i < n0; i++)
        if (!strcmp(m->label[i], "bounce") || !strcmp(m->label[i], "pitch") ||
            !strcmp(m->label[i], "roll"))
            idx[kept++] = i;
    for (size_t a = 0; a < kept; a++)
        for (size_t b = 0; b < kept; b++)
            mw[a + b * kept] = m->mw[idx[a] + idx[b] * n0];
    for (size_t a = 0; a < kept; a++) {
        size_t i = idx[a];
        m->omega2[a] = 0.0; /* rigid: exactly */
        m->modal_mass[a] = m->modal_mass[i];
        memcpy(m->label[a], m->label[i], sizeof m->label[a]);
        memmove(m->shape + a * nn, m->shape + i * nn, nn * sizeof *m->shape);
        memmove(m->grid_shape + a * ng, m->grid_shape + i * ng,
                ng * sizeof *m->grid_shape);
        memmove(qs + a * nq, qs + i * nq, nq * sizeof *qs);
    }
    memcpy(m->mw, mw, kept * kept * sizeof *mw);
    m->n_modes = kept;
    free(mw);
    free(idx);
    return ST_OK;
}

/* out (na × nb) = Aᵀ diag(w) B for A (nq × na), B (nq × nb). */
static void weighted_gram(const double *A, size_t na, const double *B,
                          size_t nb, const double *w, size_t nq, double *out)
{
    for (size_t j = 0; j < nb; j++)
        for (size_t i = 0; i < na; i++) {
            double s = 0.0;
            for (size_t k = 0; k < nq; k++)
                s += A[k + i * nq] * w[k] * B[k + j * nq];
            out[i + j * na] = s;
        }
}

/* The baseplate of c, with its coupling to the slab set's quadrature
 * values qs (nq × ns). */
static int make_base(const st_case *c, const double *bxy, size_t n_bpts,
                     const double *q, const double *wt, size_t nq,
                     const double *qs, size_t ns, st_bed_base **out,
                     st_error *err)
{
    st_case cb;
    st_bed_baseplate_case(c, &cb);
    st_bed_modes *b = NULL;
    double *bq = NULL;
    int rc = free_with_quadrature(&cb, bxy, n_bpts, q, nq, &b, &bq, err);
    if (rc)
        return rc;
    if (c->foundation.baseplate == ST_BASEPLATE_RIGID)
        rc = keep_rigid(b, bq, nq, err);
    st_section sec;
    if (!rc)
        rc = st_section_eval(&cb.slab, &sec, err);
    size_t nb = b->n_modes;
    st_bed_base *base = calloc(1, sizeof *base);
    if (!rc && base) {
        base->k_f = c->foundation.stiffness;
        base->eta_f = c->foundation.loss_factor;
        base->ns = ns;
        base->nb = nb;
        base->omega2 = malloc((nb ? nb : 1) * sizeof *base->omega2);
        base->csb = malloc((ns && nb ? ns * nb : 1) * sizeof *base->csb);
        base->cbb = malloc((nb ? nb * nb : 1) * sizeof *base->cbb);
        base->cf = malloc((nb ? nb * nb : 1) * sizeof *base->cf);
        base->label = malloc((nb ? nb : 1) * sizeof *base->label);
    }
    if (!rc && (!base || !base->omega2 || !base->csb || !base->cbb ||
                !base->cf || !base->label))
        rc = ST_ERROR_SET(err, ST_ENOMEM, "foundation: out of memory "
                          "(%zu baseplate modes)", nb);
    if (!rc) {
        memcpy(base->omega2, b->omega2, nb * sizeof *b->omega2);
        memcpy(base->label, b->label, nb * sizeof *b->label);
        weighted_gram(qs, ns, bq, nb, wt, nq, base->csb);
        weighted_gram(bq, nb, bq, nb, wt, nq, base->cbb);
        for (size_t j = 0; j < nb; j++)
            for (size_t i = 0; i < nb; i++)
                base->cf[i + j * nb] =
                    b->mw[i + j * nb] /
                    (sec.mu * sqrt(b->modal_mass[i] * b->modal_mass[j]));
        /* the baseplate grid, scaled to unit modal mass, moves over */
        for (size_t i = 0; i < nb; i++) {
            double sc = 1.0 / sqrt(b->modal_mass[i]);
            for (size_t k = 0; k < b->n_grid; k++)
                b->grid_shape[k + i * b->n_grid] *= sc;
        }
        base->n_grid = b->n_grid;
        base->grid_xy = b->grid_xy;
        base->grid_shape = b->grid_shape;
        b->grid_xy = NULL;
        b->grid_shape = NULL;
        b->n_grid = 0;
        *out = base;
        base = NULL;
    }
    st_bed_base_free(base);
    st_bed_modes_free(b);
    free(bq);
    return rc;
}

int st_bed_free_on_foundation(const st_case *c, const double *xy,
                              size_t n_pts, const double *bxy, size_t n_bpts,
                              st_bed_modes **out, st_error *err)
{
    *out = NULL;
    if (c->slab.model != ST_BED_PLATE && c->slab.model != ST_BED_BEAM)
        ST_ERROR(err, ST_EINVAL, "foundation: needs slab.model = plate or "
                 "beam");
    double *q = NULL, *wt = NULL, *qs = NULL;
    size_t nq = 0;
    st_bed_modes *m = NULL;
    int rc = layer_quadrature(c, &q, &wt, &nq, err);
    if (!rc)
        rc = free_with_quadrature(c, xy, n_pts, q, nq, &m, &qs, err);
    if (!rc)
        rc = make_base(c, bxy, n_bpts, q, wt, nq, qs, m->n_modes, &m->base,
                       err);
    free(q);
    free(wt);
    free(qs);
    if (rc)
        st_bed_modes_free(m);
    else
        *out = m;
    return rc;
}

int st_bed_baseplate_point_check(const st_case *c, double x, double y,
                                 char *why, size_t n)
{
    double L = c->slab.length, W = c->slab.baseplate.width;
    if (!(c->foundation.stiffness > 0.0)) {
        snprintf(why, n, "the case has no [foundation]: the baseplate is the "
                 "rigid ground and does not move");
        return ST_EINVAL;
    }
    if (!isfinite(x) || !isfinite(y)) {
        snprintf(why, n, "position (%g, %g) m is not finite", x, y);
        return ST_EINVAL;
    }
    const double tol = 1e-9;
    if (x < -tol || x > L + tol ||
        (c->slab.model == ST_BED_PLATE && fabs(y) > 0.5 * W + tol)) {
        snprintf(why, n, "(%g, %g) m is outside the baseplate x = 0..%g m, "
                 "|y| <= %g m", x, y, L, 0.5 * W);
        return ST_EINVAL;
    }
    return ST_OK;
}
