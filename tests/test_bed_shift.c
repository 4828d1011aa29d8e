/* tests/test_bed_shift.c — track-bed modes with and without the wheel–rail
 * system (st_bed_shift_solve, `slabtrack modes --bed-shift`):
 *  - one unit under a rigid rail: the coupled frequencies and the MAC of
 *    each pair against an independent dense eigen solve of the unit with
 *    the fastener springs to ground, Λ + k_p Σ_p φ(p) φ(p)ᵀ (LAPACKE_dsyev
 *    here), the expected MAC of bed mode i being max_v v_i²/|v|²;
 *  - the limit of vanishing pads: shift → 0 and MAC → 1 with the whole
 *    wheel–rail system in the model. */
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "slabtrack.h"
#include "st_test.h"

#define F_BED 300.0

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static void rigid_rail(void)
{
    st_case c;
    st_case_reference(&c);
    c.slab.basis_order = 14;
    st_error e;
    st_bed_modes *b = NULL;
    if (st_bed_modes_for_case(&c, 1, &b, &e)) {
        st_test_true(0, "bed modes: %s", e.msg);
        return;
    }
    size_t n = b->n_modes, nn = b->n_nodes;
    double *A = calloc(n * n, sizeof *A), *w = malloc(n * sizeof *w);
    for (size_t i = 0; i < n; i++)
        for (size_t j = 0; j < n; j++) {
            double s = 0.0;
            for (size_t p = 0; p < nn; p++)
                s += b->shape[p + i * nn] * b->shape[p + j * nn];
            A[i + j * n] = c.fastener.stiffness * s + (i == j ? b->omega2[i] : 0);
        }
    int rc = LAPACKE_dsyev(LAPACK_COL_MAJOR, 'V', 'U', (lapack_int)n, A,
                           (lapack_int)n, w);
    st_cm_opts o;
    st_cm_opts_init(&o);
    o.n_units = 1;
    o.rail_clamped = 1;
    st_cmodel *cm = NULL;
    st_modes *s = NULL;
    st_bed_shift *sh = NULL;
    st_modes_opts mo;
    st_modes_opts_init(&mo);
    mo.f_max = 1.5 * F_BED;
    mo.damped = 0;
    if (!rc && (st_cmodel_alloc(&c, b, &o, &cm, &e) ||
                st_modes_solve(cm, &mo, &s, &e) ||
                st_bed_shift_solve(cm, s, F_BED, &sh, &e)))
        rc = 1;
    st_test_true(!rc && sh && sh->n >= 5, "rigid rail, one unit: %zu bed "
                 "modes up to %g Hz paired (%s)", sh ? sh->n : 0, F_BED,
                 rc ? e.msg : "ok");
    double df = 0.0, dm = 0.0;
    for (size_t k = 0; !rc && k < sh->n; k++) {
        size_t i = sh->bed_mode[k], best = 0;
        double bm = -1.0;
        for (size_t v = 0; v < n; v++) {
            double t = A[i + v * n] * A[i + v * n]; /* |v| = 1 */
            if (t > bm) {
                bm = t;
                best = v;
            }
        }
        double f = sqrt(w[best]) / (2 * M_PI);
        df = fmax(df, fabs(sh->f_coupled[k] - f) / f);
        dm = fmax(dm, fabs(sh->mac[k] - bm));
        st_test_note("%-14s layer %8.3f Hz, on its pads %8.3f Hz (%+.2f %%), "
                     "1 - MAC %.3g", b->label[i], sh->f_layer[k],
                     sh->f_coupled[k], 100 * (sh->f_coupled[k] / sh->f_layer[k] - 1),
                     1 - sh->mac[k]);
    }
    st_test_le(df, 1e-9, "rigid rail: coupled frequency vs the dense eigen "
               "solve of Λ + k_p ΣφφT (max rel. diff)");
    st_test_le(dm, 1e-9, "rigid rail: MAC vs max_v v_i² of that solve (max "
               "abs. diff)");
    st_bed_shift_free(sh);
    st_modes_free(s);
    st_cmodel_free(cm);
    st_bed_modes_free(b);
    free(A);
    free(w);
}

static void soft_pads(void)
{
    st_case c;
    st_case_reference(&c);
    c.slab.basis_order = 14;
    c.fastener.stiffness = 1.0; /* N/m: the rail hardly touches the bed */
    st_error e;
    st_bed_modes *b = NULL;
    st_cm_opts o;
    st_cm_opts_init(&o);
    o.n_units = 3;
    st_cmodel *cm = NULL;
    st_modes *s = NULL;
    st_bed_shift *sh = NULL;
    st_modes_opts mo;
    st_modes_opts_init(&mo);
    mo.f_max = 1.5 * F_BED;
    mo.damped = 0;
    int rc = st_bed_modes_for_case(&c, 1, &b, &e) ||
             st_cmodel_alloc(&c, b, &o, &cm, &e) ||
             st_modes_solve(cm, &mo, &s, &e) ||
             st_bed_shift_solve(cm, s, F_BED, &sh, &e);
    double df = 0.0, dm = 0.0;
    for (size_t k = 0; !rc && k < sh->n; k++) {
        df = fmax(df, fabs(sh->f_coupled[k] / sh->f_layer[k] - 1));
        dm = fmax(dm, 1 - sh->mac[k]);
    }
    st_test_true(!rc && sh->n >= 5, "pads of 1 N/m, wheel and rail in the "
                 "model: %zu bed modes", rc ? 0 : sh->n);
    st_test_le(df, 1e-6, "pads of 1 N/m: max |shift| (the layer alone)");
    st_test_le(dm, 1e-6, "pads of 1 N/m: max 1 - MAC");
    st_bed_shift_free(sh);
    st_modes_free(s);
    st_cmodel_free(cm);
    st_bed_modes_free(b);
}

int main(void)
{
    rigid_rail();
    soft_pads();
    return st_test_summary();
}
