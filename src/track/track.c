/* src/track/track.c — the periodic track of a case: geometry of the
 * unit cell, the supported track-bed modes (solved once), and whether the
 * bed is mirror-symmetric about the track centre line so that symmetric and
 * antisymmetric loading decouple (two one-rail problems instead of one
 * two-rail problem, 8× cheaper factorisations). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "track_impl.h"

/* Highest frequency the cell layout is designed for: segments are kept
 * short enough for this (st_rail_max_segment). */
static double design_fmax(const st_case *c)
{
    return fmax(c->solver.fmax, 2500.0);
}

/* Every mode symmetric or antisymmetric across the track? */
static int is_mirror(const st_bed_modes *m)
{
    for (size_t i = 0; m && i < m->n_modes; i++)
        if (st_bed_mode_parity(m, i) == 0)
            return 0;
    return 1;
}

static int build_cell(st_track *t, st_error *err)
{
    const st_case *c = &t->c;
    int nf = t->nf;
    size_t cap = 1;
    double *pos = malloc((size_t)(nf + 1) * sizeof *pos);
    if (!pos)
        ST_ERROR(err, ST_ENOMEM, "track: out of memory");
    for (int j = 0; j < nf; j++)
        pos[j] = st_case_fastener_x(c, j) - t->x0;
    pos[nf] = t->period;
    int *nsub = malloc((size_t)nf * sizeof *nsub);
    if (!nsub) {
        free(pos);
        ST_ERROR(err, ST_ENOMEM, "track: out of memory");
    }
    for (int j = 0; j < nf; j++) {
        double span = pos[j + 1] - pos[j];
        nsub[j] = (int)ceil(span / t->seg_max - 1e-9);
        if (nsub[j] < 1)
            nsub[j] = 1;
        cap += (size_t)nsub[j];
    }
    t->n_base = cap;
    t->base_s = malloc(cap * sizeof *t->base_s);
    t->base_fastener = malloc(cap * sizeof *t->base_fastener);
    if (!t->base_s || !t->base_fastener) {
        free(pos);
        free(nsub);
        ST_ERROR(err, ST_ENOMEM, "track: out of memory");
    }
    size_t k = 0;
    for (int j = 0; j < nf; j++)
        for (int q = 0; q < nsub[j]; q++) {
            t->base_s[k] = pos[j] + (pos[j + 1] - pos[j]) * q / nsub[j];
            t->base_fastener[k++] = q == 0 ? j : -1;
        }
    t->base_s[k] = t->period;
    t->base_fastener[k] = -1; /* fastener 0 of the next unit: next cell's */
    free(pos);
    free(nsub);
    return ST_OK;
}

/* The bed's shapes folded for the symmetric and antisymmetric lines of a
 * mirror track, once: the compliance per frequency is then one product
 * (bed_stiffness.c). */
static int fold_bed(st_track *t, st_error *err)
{
    const st_bed_modes *m = t->bed;
    if (!m || !t->mirror)
        return ST_OK;
    size_t nf = (size_t)t->nf, nm = m->n_modes;
    for (int k = 0; k < 2; k++) {
        double sg = k ? -1.0 : 1.0, *F = malloc((nf * nm + 1) * sizeof *F);
        if (!F)
            ST_ERROR(err, ST_ENOMEM, "track: out of memory");
        t->bed_fold[k] = F;
        for (size_t i = 0; i < nm; i++)
            for (size_t q = 0; q < nf; q++)
                F[q + i * nf] = m->shape[i * m->n_nodes + q] +
                                sg * m->shape[i * m->n_nodes + nf + q];
    }
    return ST_OK;
}

static int track_alloc(const st_case *c, const st_bed_modes *bed, int given,
                       st_track **out, st_error *err)
{
    *out = NULL;
    int rc = st_case_validate(c, err);
    if (rc != ST_OK)
        return rc;
    st_track *t = calloc(1, sizeof *t);
    if (!t)
        ST_ERROR(err, ST_ENOMEM, "track: out of memory");
    t->c = *c;
    t->nf = c->slab.fasteners;
    t->period = st_case_period(c);
    t->x0 = st_case_fastener_x(c, 0);
    t->seg_max = st_rail_max_segment(&c->rail, design_fmax(c));
    if ((rc = build_cell(t, err)) != ST_OK) {
        st_track_free(t);
        return rc;
    }
    if (given) {
        t->bed = st_bed_modes_copy(bed);
        if (bed && !t->bed) {
            st_track_free(t);
            ST_ERROR(err, ST_ENOMEM, "track: out of memory");
        }
    } else if ((rc = st_bed_modes_for_case(c, 1, &t->bed, err)) != ST_OK) {
        st_track_free(t);
        return rc;
    }
    if (t->bed && t->bed->n_nodes != (size_t)(2 * t->nf)) {
        size_t nodes = t->bed->n_nodes;
        st_track_free(t);
        ST_ERROR(err, ST_EINVAL, "track: bed modes have %zu nodes, the case "
                 "has %d fastener pairs", nodes, c->slab.fasteners);
    }
    t->mirror = is_mirror(t->bed);
    if ((rc = fold_bed(t, err)) != ST_OK) {
        st_track_free(t);
        return rc;
    }
    *out = t;
    return ST_OK;
}

int st_track_alloc(const st_case *c, st_track **out, st_error *err)
{
    return track_alloc(c, NULL, 0, out, err);
}

int st_track_alloc_with_bed(const st_case *c, const st_bed_modes *bed,
                            st_track **out, st_error *err)
{
    if (c->slab.model == ST_BED_RIGID && bed)
        ST_ERROR(err, ST_EINVAL, "track: a rigid base takes no bed modes");
    if (c->slab.model != ST_BED_RIGID && !bed)
        ST_ERROR(err, ST_EINVAL, "track: slab model needs bed modes");
    return track_alloc(c, bed, 1, out, err);
}

void st_track_free(st_track *t)
{
    if (!t)
        return;
    st_bed_modes_free(t->bed);
    free(t->bed_fold[0]), free(t->bed_fold[1]);
    free(t->base_s);
    free(t->base_fastener);
    free(t);
}

const st_bed_modes *st_track_bed(const st_track *t)
{
    return t->bed;
}

const st_case *st_track_case(const st_track *t)
{
    return &t->c;
}

size_t st_track_n_segments(const st_track *t)
{
    return t->n_base - 1;
}
