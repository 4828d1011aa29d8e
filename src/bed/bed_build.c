/* src/bed/bed_build.c — the track-bed modes of a case, by model: solved
 * free–free once, then put on the isolating layer in their modal basis
 * (MODEL.md §3).  A file whose frequencies include the support is used as
 * it is.  Optional extra points ride at the end of the sampling grid
 * (bed_points.c). */
#include <math.h>
#include <string.h>

#include "bed_impl.h"

/* The support recomputes each peak over the whole grid: keep it over the
 * generator's own grid, so extra points do not change what a set reports. */
static void peaks_without_points(st_bed_modes *m, size_t n_pts)
{
    size_t g0 = m->n_grid - n_pts;
    if (!n_pts || !g0)
        return;
    for (size_t i = 0; i < m->n_modes; i++) {
        double p = 0.0;
        for (size_t k = 0; k < g0; k++)
            p = fmax(p, fabs(m->grid_shape[k + i * m->n_grid]));
        m->peak[i] = p;
    }
}

/* The modes with slab points xy and baseplate points bxy (foundation.c). */
static int build(const st_case *c, int supported, const double *xy,
                 size_t n_pts, const double *bxy, size_t n_bpts,
                 st_bed_modes **out, st_error *err)
{
    st_bed_modes *free_modes = NULL;
    int rc = ST_OK, included = 0;
    *out = NULL;
    for (size_t k = 0; k < n_pts; k++) {
        char why[256];
        if (st_bed_point_check(c, xy[2 * k], xy[2 * k + 1], why, sizeof why))
            ST_ERROR(err, ST_EINVAL, "point %zu: %s", k + 1, why);
    }
    for (size_t k = 0; k < n_bpts; k++) {
        char why[256];
        if (st_bed_baseplate_point_check(c, bxy[2 * k], bxy[2 * k + 1], why,
                                         sizeof why))
            ST_ERROR(err, ST_EINVAL, "baseplate point %zu: %s", k + 1, why);
    }
    if (c->foundation.stiffness > 0.0 && c->slab.model != ST_BED_RIGID)
        rc = st_bed_free_on_foundation(c, xy, n_pts, bxy, n_bpts, &free_modes,
                                       err);
    else
        switch (c->slab.model) {
    case ST_BED_RIGID:
        if (n_bpts)
            ST_ERROR(err, ST_EINVAL, "baseplate points: the slab model is "
                     "rigid");
        return ST_OK;
    case ST_BED_BEAM:
        rc = st_bed_beam_free_at(c, xy, n_pts, &free_modes, err);
        break;
    case ST_BED_PLATE:
        rc = st_bed_plate_free_modes_at(c, xy, n_pts, &free_modes, err);
        break;
    case ST_BED_FILE:
        rc = st_bed_file_read(c, &free_modes, &included, err);
        if (rc == ST_OK && n_pts)
            rc = st_bed_file_points(c, xy, n_pts, free_modes, err);
        break;
    default:
        ST_ERROR(err, ST_EINVAL, "slab model %d unknown", c->slab.model);
    }
    if (rc != ST_OK) {
        st_bed_modes_free(free_modes);
        return rc;
    }
    if (included || !supported) {
        if (included && !supported) {
            st_bed_modes_free(free_modes);
            ST_ERROR(err, ST_EINVAL, "%s: the modes file includes the "
                     "isolating layer: free-free modes are not available",
                     c->slab.modes_file);
        }
        *out = free_modes;
        return ST_OK;
    }
    st_section sec;
    if ((rc = st_section_eval(&c->slab, &sec, err)) == ST_OK)
        rc = st_bed_support(free_modes, c->isolating_layer.k,
                            c->isolating_layer.loss_factor, sec.mu,
                            c->slab.damping_ratio, out, err);
    /* a modes file gives each mode its own damping ratio: keep it (the
     * plain shift keeps the order of the modes) */
    if (rc == ST_OK && c->slab.model == ST_BED_FILE)
        memcpy((*out)->zeta, free_modes->zeta,
               free_modes->n_modes * sizeof *(*out)->zeta);
    if (rc == ST_OK)
        peaks_without_points(*out, n_pts);
    st_bed_modes_free(free_modes);
    return rc;
}

int st_bed_modes_at(const st_case *c, int supported, const double *xy,
                    size_t n_pts, st_bed_modes **out, st_error *err)
{
    return build(c, supported, xy, n_pts, NULL, 0, out, err);
}

int st_bed_modes_at_baseplate(const st_case *c, const double *xy,
                              size_t n_pts, const double *base_xy,
                              size_t n_base, st_bed_modes **out,
                              st_error *err)
{
    return build(c, 1, xy, n_pts, base_xy, n_base, out, err);
}

int st_bed_modes_for_case(const st_case *c, int supported, st_bed_modes **out,
                          st_error *err)
{
    return st_bed_modes_at(c, supported, NULL, 0, out, err);
}
