/* src/bed/bed_modes.c — allocation of track-bed mode sets.  The sampling
 * grid (grid_xy, grid_shape) is allocated by the generator that fills it
 * (malloc) and freed here. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bed_impl.h"

st_bed_modes *st_bed_modes_alloc(size_t n_modes, size_t n_nodes, int with_mw)
{
    st_bed_modes *m = calloc(1, sizeof *m);
    if (!m)
        return NULL;
    m->n_modes = n_modes;
    m->n_nodes = n_nodes;
    size_t nm = n_modes ? n_modes : 1;
    m->omega2 = calloc(nm, sizeof *m->omega2);
    m->eta_omega2 = calloc(nm, sizeof *m->eta_omega2);
    m->modal_mass = calloc(nm, sizeof *m->modal_mass);
    m->zeta = calloc(nm, sizeof *m->zeta);
    m->peak = calloc(nm, sizeof *m->peak);
    m->shape = calloc(nm * (n_nodes ? n_nodes : 1), sizeof *m->shape);
    m->label = calloc(nm, sizeof *m->label);
    if (with_mw)
        m->mw = calloc(nm * nm, sizeof *m->mw);
    if (!m->omega2 || !m->eta_omega2 || !m->modal_mass || !m->zeta ||
        !m->peak || !m->shape || !m->label || (with_mw && !m->mw)) {
        st_bed_modes_free(m);
        return NULL;
    }
    return m;
}

void st_bed_modes_free(st_bed_modes *m)
{
    if (!m)
        return;
    free(m->omega2);
    free(m->eta_omega2);
    free(m->modal_mass);
    free(m->zeta);
    free(m->peak);
    free(m->shape);
    free(m->label);
    free(m->mw);
    free(m->grid_xy);
    free(m->grid_shape);
    st_bed_base_free(m->base);
    free(m->base_xy);
    free(m->base_shape);
    free(m);
}

/* A copy of n sampling points (xy, 2 × n) and their shapes (n × nm);
 * nothing if there are none.  -1 when out of memory. */
static int copy_points(const double *xy, const double *shape, size_t n,
                       size_t nm, double **cxy, double **cshape, size_t *cn)
{
    if (!n || !xy || !shape)
        return 0;
    *cxy = malloc(2 * n * sizeof **cxy);
    *cshape = malloc(n * (nm ? nm : 1) * sizeof **cshape);
    if (!*cxy || !*cshape)
        return -1;
    *cn = n;
    memcpy(*cxy, xy, 2 * n * sizeof **cxy);
    memcpy(*cshape, shape, n * nm * sizeof **cshape);
    return 0;
}

st_bed_modes *st_bed_modes_copy(const st_bed_modes *m)
{
    if (!m)
        return NULL;
    st_bed_modes *c = st_bed_modes_alloc(m->n_modes, m->n_nodes, m->mw != NULL);
    if (!c)
        return NULL;
    size_t nm = m->n_modes;
    memcpy(c->omega2, m->omega2, nm * sizeof *c->omega2);
    memcpy(c->eta_omega2, m->eta_omega2, nm * sizeof *c->eta_omega2);
    memcpy(c->modal_mass, m->modal_mass, nm * sizeof *c->modal_mass);
    memcpy(c->zeta, m->zeta, nm * sizeof *c->zeta);
    memcpy(c->peak, m->peak, nm * sizeof *c->peak);
    memcpy(c->shape, m->shape, nm * m->n_nodes * sizeof *c->shape);
    memcpy(c->label, m->label, nm * sizeof *c->label);
    if (m->mw)
        memcpy(c->mw, m->mw, nm * nm * sizeof *c->mw);
    c->supported = m->supported;
    if (copy_points(m->grid_xy, m->grid_shape, m->n_grid, nm, &c->grid_xy,
                    &c->grid_shape, &c->n_grid) ||
        copy_points(m->base_xy, m->base_shape, m->n_base, nm, &c->base_xy,
                    &c->base_shape, &c->n_base) ||
        (m->base && !(c->base = st_bed_base_copy(m->base)))) {
        st_bed_modes_free(c);
        return NULL;
    }
    return c;
}

#define PARITY_TOL 1e-8 /* |φ_L ∓ φ_R| / max |φ| */

int st_bed_mode_parity(const st_bed_modes *m, size_t i)
{
    size_t nf = m->n_nodes / 2;
    const double *p = m->shape + i * m->n_nodes;
    double big = 0.0, ds = 0.0, da = 0.0;
    for (size_t j = 0; j < 2 * nf; j++)
        big = fmax(big, fabs(p[j]));
    for (size_t j = 0; j < nf; j++) {
        ds = fmax(ds, fabs(p[j] - p[nf + j]));
        da = fmax(da, fabs(p[j] + p[nf + j]));
    }
    if (ds <= PARITY_TOL * big)
        return 1;
    if (da <= PARITY_TOL * big)
        return -1;
    return 0;
}
