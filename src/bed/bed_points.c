/* src/bed/bed_points.c — track-bed mode shapes at arbitrary points of the
 * slab surface (docs/TRACK_BED.md "Shapes at any point").
 *
 * Each model evaluates its own shapes: the plate its Ritz series, the beam
 * its analytic w(x) (y is ignored: the beam has no torsion), a modes file
 * only knows the fastener nodes, so its shapes are interpolated bilinearly
 * in the node lattice (x_j, ±g/2) and points outside that lattice are
 * refused.  The points are appended to the set's sampling grid, which
 * st_bed_support carries over exactly (a supported shape is Φ Q there as
 * at the nodes). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bed_impl.h"

#define EDGE_TOL 1e-9 /* m: a point this far outside an edge is on it */

int st_bed_point_check(const st_case *c, double x, double y, char *why,
                       size_t n)
{
    double L = c->slab.length, W = c->slab.slab.width;
    if (!isfinite(x) || !isfinite(y)) {
        snprintf(why, n, "position (%g, %g) m is not finite", x, y);
        return ST_EINVAL;
    }
    if (c->slab.model == ST_BED_FILE) {
        int nf = c->slab.fasteners;
        double x0 = st_case_fastener_x(c, 0), x1 = st_case_fastener_x(c, nf - 1);
        double g2 = 0.5 * c->rail.centre_distance;
        if (x < x0 - EDGE_TOL || x > x1 + EDGE_TOL || fabs(y) > g2 + EDGE_TOL) {
            snprintf(why, n, "(%g, %g) m is outside the fastener lattice "
                     "x = %g..%g m, |y| <= %g m, where a modes file knows the "
                     "shapes", x, y, x0, x1, g2);
            return ST_EINVAL;
        }
        return ST_OK;
    }
    if (x < -EDGE_TOL || x > L + EDGE_TOL || fabs(y) > 0.5 * W + EDGE_TOL) {
        snprintf(why, n, "(%g, %g) m is outside the slab x = 0..%g m, "
                 "|y| <= %g m", x, y, L, 0.5 * W);
        return ST_EINVAL;
    }
    return ST_OK;
}

int st_bed_grid_extend(st_bed_modes *m, const double *xy, size_t n_pts,
                       st_error *err)
{
    size_t g0 = m->grid_xy && m->grid_shape ? m->n_grid : 0;
    size_t ng = g0 + n_pts, nm = m->n_modes;
    double *gxy = malloc(2 * (ng ? ng : 1) * sizeof *gxy);
    double *gs = calloc((ng ? ng : 1) * (nm ? nm : 1), sizeof *gs);
    if (!gxy || !gs) {
        free(gxy);
        free(gs);
        ST_ERROR(err, ST_ENOMEM, "bed: out of memory (%zu points)", n_pts);
    }
    if (g0)
        memcpy(gxy, m->grid_xy, 2 * g0 * sizeof *gxy);
    memcpy(gxy + 2 * g0, xy, 2 * n_pts * sizeof *gxy);
    for (size_t i = 0; i < nm && g0; i++)
        memcpy(gs + i * ng, m->grid_shape + i * g0, g0 * sizeof *gs);
    free(m->grid_xy);
    free(m->grid_shape);
    m->grid_xy = gxy;
    m->grid_shape = gs;
    m->n_grid = ng;
    return ST_OK;
}

int st_bed_file_points(const st_case *c, const double *xy, size_t n_pts,
                       st_bed_modes *m, st_error *err)
{
    int nf = c->slab.fasteners;
    double g = c->rail.centre_distance;
    int rc = st_bed_grid_extend(m, xy, n_pts, err);
    if (rc)
        return rc;
    size_t g0 = m->n_grid - n_pts;
    for (size_t k = 0; k < n_pts; k++) {
        double x = xy[2 * k], y = xy[2 * k + 1];
        int j = 0;
        while (j < nf - 2 && x > st_case_fastener_x(c, j + 1))
            j++;
        double xa = st_case_fastener_x(c, j);
        double t = nf > 1 ? (x - xa) / (st_case_fastener_x(c, j + 1) - xa) : 0.0;
        t = fmin(fmax(t, 0.0), 1.0);
        double s = g > 0.0 ? fmin(fmax((y + 0.5 * g) / g, 0.0), 1.0) : 0.5;
        int j1 = nf > 1 ? j + 1 : j;
        for (size_t i = 0; i < m->n_modes; i++) {
            const double *L = m->shape + i * m->n_nodes, *R = L + nf;
            double wl = (1.0 - t) * L[j] + t * L[j1];
            double wr = (1.0 - t) * R[j] + t * R[j1];
            m->grid_shape[g0 + k + i * m->n_grid] = s * wl + (1.0 - s) * wr;
        }
    }
    return ST_OK;
}
