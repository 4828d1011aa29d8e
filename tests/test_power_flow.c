/* tests/test_power_flow.c — the power flow of the periodic solution
 * (st_track_power):
 *  - energy balance input = rail + fastener + bed, the three computed
 *    separately (segment dissipation, pad dissipation, power into the bed),
 *    on the rigid, beam and plate beds, 5-2000 Hz; bed = 0 on a rigid base;
 *  - the power into the bed over all fasteners against the sum over the
 *    fasteners of the long finite model of the tests (31 units, Richardson
 *    16/32 elements per span), with the bed compliance summed here from the
 *    supported modes (MODEL.md §3);
 *  - refactoring guard (issue 10): st_track_power_flow, the fast path with
 *    its workspace, equals st_track_power_reference, the path before it,
 *    to 1e-12 of the input power in every part, 8 forces, rigid, beam and
 *    plate beds, with and without a baseplate mass; the workspace refuses
 *    more forces than it was sized for. */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lapacke.h>

#include "long_fe.h"
#include "slabtrack.h"
#include "st_impl.h"
#include "../src/power/power_impl.h"
#include "st_test.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static void test_balance(int model, double kg)
{
    static const char *name[] = {"rigid", "beam", "plate"};
    st_case c;
    st_case_reference(&c);
    c.slab.model = model;
    c.isolating_layer.k = kg;
    st_track *t;
    st_error e;
    if (st_track_alloc(&c, &t, &e)) {
        st_test_true(0, "track: %s", e.msg);
        return;
    }
    st_rec_ws *ws = st_rec_ws_alloc(t, 4);
    st_point p[3] = {{3.05, 0}, {0.615, 0}, {-14.385, 0}};
    double complex F[3] = {1.0, 0.7 * I - 0.2, 0.4};
    double worst = 0, bedmax = 0;
    for (double f = 5; f <= 2000; f *= 1.21) {
        st_power_parts pp;
        if (st_track_power(t, f, p, F, 3, 2.0, ws, &pp, &e)) {
            st_test_true(0, "%s power at %g Hz: %s", name[model], f, e.msg);
            break;
        }
        worst = fmax(worst, fabs(pp.input - pp.rail - pp.fastener - pp.bed) /
                                pp.input);
        bedmax = fmax(bedmax, fabs(pp.bed) / pp.input);
    }
    st_test_le(worst, 1e-9, "%s bed, k_g %.0f MPa/m: energy balance |input - "
               "(rail + fastener + bed)|/input, 3 wheels, 5-2000 Hz",
               name[model], kg / 1e6);
    if (model == ST_BED_RIGID)
        st_test_abs(bedmax, 0.0, 0.0, "rigid base: no power into the bed");
    st_rec_ws_free(ws);
    st_track_free(t);
}

/* Power into the bed of a long finite model: u_r at every fastener from
 * the model's receptances, f_p = (I/K_p + H)⁻¹ u_r, u_s = H f_p per unit. */
static int fe_bed_power(const st_case *c, const st_bed_modes *m, int n_el,
                        double f, double x_force, double *p_bed, double *p_in)
{
    int nu = 31, nf = c->slab.fasteners;
    double L = st_case_period(c);
    size_t nx = (size_t)(nu * nf) + 1;
    double *xs = malloc(nx * sizeof *xs);
    st_point *pr = malloc(nx * sizeof *pr);
    for (int u = 0; u < nu; u++)
        for (int j = 0; j < nf; j++) {
            xs[u * nf + j] = (u - nu / 2) * L + st_case_fastener_x(c, j);
            pr[u * nf + j] = (st_point){xs[u * nf + j], 0};
        }
    xs[nx - 1] = x_force;
    pr[nx - 1] = (st_point){x_force, 0};
    st_long_fe_opts o = st_long_fe_defaults();
    o.n_units = nu;
    o.n_el = n_el;
    o.rails = 1;
    st_long_fe *fe;
    st_error e;
    double complex *ur = malloc(nx * sizeof *ur);
    if (st_long_fe_alloc(c, m, &o, xs, nx, &fe, &e) ||
        st_long_fe_receptance(fe, f, ST_LOAD_SYMMETRIC, &pr[nx - 1], 1, pr, nx,
                              ur, &e)) {
        st_test_true(0, "long FE: %s", e.msg);
        return 1;
    }
    double om = 2 * M_PI * f;
    double complex kp = c->fastener.stiffness * (1 + I * c->fastener.loss_factor) +
                        I * om * c->fastener.damping;
    double complex H[81], M[81], fp[9];
    for (int p = 0; p < nf; p++)
        for (int q = 0; q < nf; q++) {
            double complex h = 0;
            for (size_t i = 0; i < m->n_modes; i++) {
                const double *ph = m->shape + i * m->n_nodes;
                double wi = sqrt(m->omega2[i]);
                h += ph[p] * (ph[q] + ph[nf + q]) /
                     (m->modal_mass[i] * (m->omega2[i] + I * m->eta_omega2[i] -
                                          om * om + 2 * I * m->zeta[i] * wi * om));
            }
            H[p + 9 * q] = h;
        }
    *p_bed = 0;
    for (int u = 0; u < nu; u++) {
        for (int p = 0; p < nf; p++) {
            for (int q = 0; q < nf; q++)
                M[p + nf * q] = H[p + 9 * q] + (p == q ? 1.0 / kp : 0.0);
            fp[p] = ur[u * nf + p];
        }
        lapack_int piv[9];
        LAPACKE_zgesv(LAPACK_COL_MAJOR, nf, 1, M, nf, piv, fp, nf);
        for (int p = 0; p < nf; p++) {
            double complex us = 0;
            for (int q = 0; q < nf; q++)
                us += H[p + 9 * q] * fp[q];
            *p_bed += 0.5 * creal(conj(fp[p]) * I * om * us);
        }
    }
    *p_in = 0.5 * creal(I * om * ur[nx - 1]);
    st_long_fe_free(fe);
    free(xs), free(pr), free(ur);
    return 0;
}

static void test_vs_long_fe(int model, double kg)
{
    static const char *name[] = {"rigid", "beam", "plate"};
    st_case c;
    st_case_reference(&c);
    c.slab.model = model;
    c.isolating_layer.k = kg;
    st_track *t;
    st_error e;
    if (st_track_alloc(&c, &t, &e)) {
        st_test_true(0, "track: %s", e.msg);
        return;
    }
    const st_bed_modes *m = st_track_bed(t);
    st_rec_ws *ws = st_rec_ws_alloc(t, 1);
    st_point p = {3.115, 0};
    double complex F = 1.0;
    double worst = 0, worst_in = 0;
    static const double fs[6] = {9.7, 31.0, 57.3, 148.0, 430.0, 1210.0};
    for (int k = 0; k < 6; k++) {
        st_power_parts pp;
        double b16, b32, i16, i32;
        st_track_power(t, fs[k], &p, &F, 1, 1e9, ws, &pp, &e);
        if (fe_bed_power(&c, m, 16, fs[k], 3.115, &b16, &i16) ||
            fe_bed_power(&c, m, 32, fs[k], 3.115, &b32, &i32))
            break;
        double bref = b32 + (b32 - b16) / 3, iref = i32 + (i32 - i16) / 3;
        worst = fmax(worst, fabs(pp.bed - bref) / fabs(bref));
        worst_in = fmax(worst_in, fabs(pp.input - iref) / fabs(iref));
    }
    st_test_le(worst, 0.01, "%s bed, k_g %.0f MPa/m: power into the bed over all "
               "fasteners, periodic vs sum over the 279 fasteners of the long "
               "finite model (Richardson 16/32), 6 frequencies: max rel err",
               name[model], kg / 1e6);
    st_test_le(worst_in, 0.01, "%s bed: input power periodic vs long finite "
               "model: max rel err", name[model]);
    st_rec_ws_free(ws);
    st_track_free(t);
}

static void test_guard(int model, double kg, double baseplate)
{
    static const char *name[] = {"rigid", "beam", "plate"};
    st_case c;
    st_case_reference(&c);
    c.slab.model = model;
    c.isolating_layer.k = kg;
    c.fastener.baseplate_mass = baseplate;
    if (baseplate > 0.0)
        c.fastener.lower_stiffness = 2.0 * c.fastener.stiffness;
    st_track *t;
    st_error e;
    if (st_track_alloc(&c, &t, &e)) {
        st_test_true(0, "track: %s", e.msg);
        return;
    }
    /* 8 forces: two in one cell, one on a fastener node, spread over cells */
    st_point p[8] = {{3.05, 0}, {0.615, 0}, {-14.385, 0}, {5.9, 0},
                     {20.2, 0}, {22.7, 0}, {-31.0, 0}, {47.3, 0}};
    double complex F[8];
    for (int j = 0; j < 8; j++)
        F[j] = cexp(I * 0.7 * j) * (1.0 + 0.1 * j);
    st_rec_ws *w_ref = st_rec_ws_alloc(t, 8), *w_new = st_rec_ws_alloc(t, 8);
    st_power_flow_ws *pw = st_power_flow_ws_alloc(t, 8, &e);
    double worst = 0, fw = 0;
    int nfreq = 0;
    for (double f = 5; f <= 2000 && pw; f *= 1.37) {
        st_power_parts a, b;
        if (st_track_power_reference(t, f, p, F, 8, 2.0, w_ref, &a, &e) ||
            st_track_power_flow(t, f, p, F, 8, 2.0, w_new, pw, &b, &e)) {
            st_test_true(0, "%s guard at %g Hz: %s", name[model], f, e.msg);
            break;
        }
        double pa[5] = {a.input, a.rail, a.fastener, a.bed, a.bed_near};
        double pb[5] = {b.input, b.rail, b.fastener, b.bed, b.bed_near};
        for (int q = 0; q < 5; q++) {
            double d = fabs(pa[q] - pb[q]) / fabs(a.input);
            if (d > worst)
                worst = d, fw = f;
        }
        nfreq++;
    }
    st_test_le(worst, 1e-12, "%s bed, k_g %.0f MPa/m, baseplate %g kg: "
               "refactoring guard, fast power flow vs the path before issue "
               "10, 8 forces, %d frequencies 5-2000 Hz: max |difference| / "
               "input over input, rail, fastener, bed, bed_near (at %.1f Hz)",
               name[model], kg / 1e6, baseplate, nfreq, fw);
    if (model == ST_BED_PLATE && baseplate == 0.0 && pw) {
        st_power_parts b;
        st_point p9[9];
        double complex F9[9];
        for (int j = 0; j < 9; j++)
            p9[j] = (st_point){0.3 + 1.1 * j, 0}, F9[j] = 1.0;
        st_rec_ws *w9 = st_rec_ws_alloc(t, 9);
        int rc = st_track_power_flow(t, 100.0, p9, F9, 9, 2.0, w9, pw, &b, &e);
        st_test_true(rc == ST_EINVAL && strstr(e.msg, "holds 1 to 8"),
                     "power workspace for 8 forces refuses 9: \"%s\"",
                     rc ? e.msg : "accepted");
        st_rec_ws_free(w9);
    }
    st_power_flow_ws_free(pw);
    st_rec_ws_free(w_ref);
    st_rec_ws_free(w_new);
    st_track_free(t);
}

int main(void)
{
    test_balance(ST_BED_RIGID, 900e6);
    test_balance(ST_BED_BEAM, 25e6);
    test_balance(ST_BED_PLATE, 900e6);
    test_balance(ST_BED_PLATE, 25e6);
    test_vs_long_fe(ST_BED_BEAM, 900e6);
    test_vs_long_fe(ST_BED_PLATE, 25e6);
    test_guard(ST_BED_RIGID, 900e6, 0.0);
    test_guard(ST_BED_BEAM, 25e6, 0.0);
    test_guard(ST_BED_PLATE, 900e6, 0.0);
    test_guard(ST_BED_PLATE, 25e6, 3.0);
    return st_test_summary();
}
