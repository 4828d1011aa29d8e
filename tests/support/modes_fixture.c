/* tests/support/modes_fixture.c — see modes_fixture.h. */
#include <string.h>

#include "modes_fixture.h"
#include "st_test.h"

int st_fx_bed_at(const st_case *c, const st_bed_modes *free_set, double k,
                 st_bed_modes **bed)
{
    st_section sec;
    st_error e;
    if (st_section_eval(&c->slab, &sec, &e) != ST_OK ||
        st_bed_support(free_set, k, c->isolating_layer.loss_factor, sec.mu,
                       c->slab.damping_ratio, bed, &e) != ST_OK) {
        st_test_true(0, "bed at %g Pa/m: %s", k, e.msg);
        return 1;
    }
    return 0;
}

int st_fx_solve(const st_cmodel *cm, double f_max, st_modes **s)
{
    st_modes_opts mo;
    st_modes_opts_init(&mo);
    mo.f_max = f_max;
    mo.damped = 0;
    st_error e;
    if (st_modes_solve(cm, &mo, s, &e) != ST_OK) {
        st_test_true(0, "st_modes_solve: %s", e.msg);
        return 1;
    }
    return 0;
}

int st_fx_layer(st_case *c, const st_bed_modes *free_set, double k,
                double f_max, const st_cm_opts *co,
                int (*prepare)(st_cmodel *, st_error *), st_cmodel **kept,
                st_bed_modes **kept_bed, st_cmodel **fresh,
                st_bed_modes **fresh_bed, st_modes **a, st_modes **b)
{
    st_bed_modes *bed = NULL;
    st_error e;
    c->isolating_layer.k = k;
    if (st_fx_bed_at(c, free_set, k, &bed) ||
        st_fx_bed_at(c, free_set, k, fresh_bed))
        return 1;
    int rc = *kept ? st_cmodel_set_bed(*kept, c, bed, &e)
                   : st_cmodel_alloc(c, bed, co, kept, &e);
    if (rc == ST_OK)
        rc = prepare(*kept, &e);
    if (rc == ST_OK)
        rc = st_cmodel_alloc(c, *fresh_bed, co, fresh, &e);
    st_bed_modes_free(*kept_bed);
    *kept_bed = bed;
    if (rc != ST_OK || st_fx_solve(*kept, f_max, a) ||
        st_fx_solve(*fresh, f_max, b)) {
        st_test_true(0, "model at %g Pa/m: %s", k,
                     rc != ST_OK ? e.msg : "solve failed");
        st_cmodel_free(*fresh);
        st_bed_modes_free(*fresh_bed);
        *fresh = NULL, *fresh_bed = NULL;
        return 1;
    }
    return 0;
}

int st_fx_same_modes(const st_modes *a, const st_modes *b)
{
    if (a->n_modes != b->n_modes || a->n_dof != b->n_dof)
        return 0;
    size_t k = a->n_modes, n = a->n_dof;
    int same = memcmp(a->freq_hz, b->freq_hz, k * sizeof *a->freq_hz) == 0 &&
               memcmp(a->e_wheel, b->e_wheel, k * sizeof *a->e_wheel) == 0 &&
               memcmp(a->e_rail, b->e_rail, k * sizeof *a->e_rail) == 0 &&
               memcmp(a->e_bed, b->e_bed, k * sizeof *a->e_bed) == 0 &&
               memcmp(a->shape, b->shape, n * k * sizeof *a->shape) == 0;
    for (size_t r = 0; same && r < k; r++)
        same = strcmp(a->label[r], b->label[r]) == 0;
    return same;
}
