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
