/* tests/test_cell_interior.c — the substructured factorisation of the cell
 * interior (src/track/cell_interior.c, issue 11):
 *  - exact identity: for the assembled cell matrix of the symmetric,
 *    antisymmetric and full (two-rail) lines, D_II x = b is solved to a
 *    residual ‖D_II x − b‖ / (‖D_II‖ ‖x‖) ≤ 1e-13, and the condensed
 *    boundary stiffness S and the interior operator X satisfy their
 *    definitions (D_II X = D_IB, S = D_BB − D_BI X), on the rigid, beam and
 *    plate beds and the double-block case (10 fasteners, uneven spans),
 *    3.7-2500 Hz and around the clamped-clamped resonance of a span
 *    (1405 Hz), where the span blocks are nearest to singular;
 *  - a rail of little damping near the span's resonance goes to the dense
 *    LU (the span block's rcond) and gives its receptances;
 *  - refactoring guard: receptances between 8 points (4 cells, both rails,
 *    symmetric and single loading, mirror and full lines) equal those of
 *    the dense LU of D_II (the path before it, ws->dense_cell) to 1e-11 of
 *    the largest. */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "slabtrack.h"
#include "st_test.h"
#include "../src/track/track_impl.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static const char *const bed_name[] = {"rigid", "beam", "plate"};

/* Around the first clamped–clamped resonance of the reference rail's
 * 0.63 m span (a pole of its exact stiffness, 1405 Hz; the next, 2805 Hz,
 * lies above the track's band), where the span blocks K_s of the
 * substructure are nearest to singular. */
static const double spot_hz[] = {1400.0, 1402.5, 1405.0, 1407.5};
#define N_SPOT (sizeof spot_hz / sizeof spot_hz[0])

static int load(const char *path, int model, st_case *c, st_track **t)
{
    st_error e;
    if (path) {
        if (st_case_load(path, NULL, 0, c, &e) != ST_OK) {
            st_test_true(0, "%s: %s", path, e.msg);
            return 0;
        }
    } else {
        st_case_reference(c);
        c->slab.model = model;
    }
    if (st_track_alloc(c, t, &e) != ST_OK) {
        st_test_true(0, "track: %s", e.msg);
        return 0;
    }
    return 1;
}

static double max_abs(const double complex *a, size_t n)
{
    double m = 0.0;
    for (size_t i = 0; i < n; i++)
        m = fmax(m, cabs(a[i]));
    return m;
}

/* The identities of the factors of one line kind at f. */
static void identities_at(st_track *t, st_rec_ws *ws, line_kind kind,
                          double f, double *res, double *xres, double *sres)
{
    int R = kind == LINE_FULL ? 2 : 1, nd = 2 * R, nb = 2 * nd;
    int nn = (int)t->n_base, nt = nn * nd, ni = nt - nb;
    double omega = 2.0 * M_PI * f;
    line_state *ls = &ws->line[0];
    st_error e;
    double complex *D = malloc((size_t)nt * nt * sizeof *D);
    double complex *b = malloc((size_t)ni * 3 * sizeof *b);
    double complex *x = malloc((size_t)ni * 3 * sizeof *x);
    double complex *X = malloc((size_t)ni * nb * sizeof *X), S[64];
    int rc = st_rec_begin(t, f, 1, 1, ws, &e);
    rc = rc || st_bed_rail_stiffness(t, omega, kind, ls->kfs, ws, &e);
    for (int i = 0; i < nn; i++) {
        ws->node_s[i] = t->base_s[i];
        ws->node_f[i] = i;
    }
    rc = rc || st_cell_assemble(t, omega, R, ls->kfs, ws->node_s, ws->node_f,
                                (size_t)nn, ws->kseg, D, &e);
    rc = rc || st_interior_factor(&ls->in, t, R, D, S);
    if (rc) {
        st_test_true(0, "interior factors at %g Hz", f);
        free(D), free(b), free(x), free(X);
        return;
    }
    st_interior_x(&ls->in, nn, X);
    /* three right-hand sides: a point load, a spread one, a whole column */
    for (int k = 0; k < 3 * ni; k++)
        b[k] = 0.0;
    b[7] = 1.0;
    for (int i = 0; i < ni; i++)
        b[ni + i] = cexp(I * 0.37 * i) / (1.0 + i);
    for (int i = 0; i < ni; i++)
        b[2 * ni + i] = D[(nd + i) + (size_t)(nd + 3) * nt];
    memcpy(x, b, (size_t)ni * 3 * sizeof *x);
    st_interior_solve(&ls->in, x, ni, 3);
    double dn = 0.0;
    for (int j = 0; j < ni; j++)
        for (int i = 0; i < ni; i++)
            dn = fmax(dn, cabs(D[(nd + i) + (size_t)(nd + j) * nt]));
    for (int c = 0; c < 3; c++) {
        double r = 0.0, xn = max_abs(x + c * ni, (size_t)ni);
        for (int i = 0; i < ni; i++) {
            double complex v = -b[c * ni + i];
            for (int j = 0; j < ni; j++)
                v += D[(nd + i) + (size_t)(nd + j) * nt] * x[c * ni + j];
            r = fmax(r, cabs(v));
        }
        *res = fmax(*res, r / (dn * xn));
    }
    /* D_II X = D_IB and S = D_BB − D_BI X */
    double xn = max_abs(X, (size_t)ni * nb), sn = max_abs(S, (size_t)(nb * nb));
    for (int c = 0; c < nb; c++) {
        int cb = c < nd ? c : nt - nb + c;
        for (int i = 0; i < ni; i++) {
            double complex v = -D[(nd + i) + (size_t)cb * nt];
            for (int j = 0; j < ni; j++)
                v += D[(nd + i) + (size_t)(nd + j) * nt] * X[j + c * ni];
            *xres = fmax(*xres, cabs(v) / (dn * xn));
        }
        for (int a = 0; a < nb; a++) {
            int ra = a < nd ? a : nt - nb + a;
            double complex v = D[ra + (size_t)cb * nt] - S[a + c * nb];
            for (int j = 0; j < ni; j++)
                v -= D[ra + (size_t)(nd + j) * nt] * X[j + c * ni];
            *sres = fmax(*sres, cabs(v) / fmax(sn, dn * xn));
        }
    }
    free(D), free(b), free(x), free(X);
}

static void test_identities(const char *path, int model)
{
    st_case c;
    st_track *t;
    if (!load(path, model, &c, &t))
        return;
    const char *name = path ? path : bed_name[model];
    st_rec_ws *ws = st_rec_ws_alloc(t, 1);
    static const line_kind kinds[3] = {LINE_SYM, LINE_ANTI, LINE_FULL};
    static const char *const kname[3] = {"symmetric", "antisymmetric", "full"};
    for (int k = 0; k < 3; k++) {
        if (!t->bed && k == 1)
            continue;
        double res = 0.0, xres = 0.0, sres = 0.0;
        for (double f = 3.7; f <= 2500.0; f *= 1.19)
            identities_at(t, ws, kinds[k], f, &res, &xres, &sres);
        for (size_t q = 0; q < N_SPOT; q++)
            identities_at(t, ws, kinds[k], spot_hz[q], &res, &xres, &sres);
        st_test_le(res, 1e-13, "%s, %s line: |D_II x - b|/(|D_II||x|), 3 "
                   "right-hand sides, 3.7-2500 Hz and at the spans' "
                   "clamped-clamped resonances", name, kname[k]);
        st_test_le(xres, 1e-13, "%s, %s line: |D_II X - D_IB|/(|D_II||X|)",
                   name, kname[k]);
        st_test_le(sres, 1e-13, "%s, %s line: |D_BB - D_BI X - S|/|S|", name,
                   kname[k]);
    }
    st_rec_ws_free(ws);
    st_track_free(t);
}

/* Receptances substructured against the dense LU of D_II. */
static void test_guard(const char *path, int model, int full)
{
    st_case c;
    st_track *t;
    if (!load(path, model, &c, &t))
        return;
    if (full)
        t->mirror = 0; /* the two-rail line, valid for every bed */
    const char *name = path ? path : bed_name[model];
    st_point p[8];
    for (int k = 0; k < 8; k++)
        p[k] = (st_point){-3.9 + 2.385 * k, k % 2 ? ST_RAIL_RIGHT : ST_RAIL_LEFT};
    st_rec_ws *w[2] = {st_rec_ws_alloc(t, 8), st_rec_ws_alloc(t, 8)};
    w[1]->dense_cell = 1;
    double worst = 0.0;
    for (size_t q = 0; q < 28 + N_SPOT; q++)
        for (int ld = 0; ld < 2; ld++) {
            double f = q < 28 ? 2.3 * pow(1.23, (double)q) : spot_hz[q - 28];
            st_loading lo = ld ? ST_LOAD_SINGLE : ST_LOAD_SYMMETRIC;
            double complex a[2][64];
            st_error e;
            for (int k = 0; k < 2; k++)
                if (st_receptance_eval(t, f, lo, p, 8, p, 8, w[k], a[k], &e)) {
                    st_test_true(0, "%s: receptance at %g Hz: %s", name, f,
                                 e.msg);
                    goto done;
                }
            double m = max_abs(a[1], 64);
            for (int k = 0; k < 64; k++)
                worst = fmax(worst, cabs(a[0][k] - a[1][k]) / m);
        }
    st_test_le(worst, 1e-11, "%s bed%s: receptances between 8 points, "
               "symmetric + single loading, 2.3-2500 Hz and the spans' "
               "resonances: substructured vs dense LU of the cell interior, max|diff|/max|a|", name,
               full ? ", full two-rail line" : "");
done:
    st_rec_ws_free(w[0]);
    st_rec_ws_free(w[1]);
    st_track_free(t);
}

/* A rail of little damping (η_r = 1e-4): near the span's resonance the
 * span block's condition sends the frequency to the dense LU; elsewhere
 * the substructure holds; the receptances equal the dense path's. */
static void test_low_damping(void)
{
    st_case c;
    st_case_reference(&c);
    c.slab.model = ST_BED_RIGID;
    c.rail.loss_factor = 1e-4;
    st_track *t;
    st_error e;
    if (st_track_alloc(&c, &t, &e) != ST_OK) {
        st_test_true(0, "track: %s", e.msg);
        return;
    }
    st_point p[3] = {{1.2385, 0}, {3.0, 0}, {7.7, 0}};
    st_rec_ws *w[2] = {st_rec_ws_alloc(t, 3), st_rec_ws_alloc(t, 3)};
    w[1]->dense_cell = 1;
    double worst = 0.0;
    int dense = 0, n = 0;
    for (double f = 1395.0; f <= 1415.0; f += 0.25, n++) {
        double complex a[2][9];
        for (int k = 0; k < 2; k++)
            if (st_receptance_eval(t, f, ST_LOAD_SYMMETRIC, p, 3, p, 3, w[k],
                                   a[k], &e) != ST_OK) {
                st_test_true(0, "receptance at %g Hz: %s", f, e.msg);
                goto done;
            }
        dense += w[0]->line[0].in.dense;
        double m = max_abs(a[1], 9);
        for (int k = 0; k < 9; k++)
            worst = fmax(worst, cabs(a[0][k] - a[1][k]) / m);
    }
    st_test_true(dense > 0 && dense < n, "rail loss factor 1e-4, 1395-1415 Hz "
                 "every 0.25 Hz: the span block's rcond < %g sends %d of %d "
                 "frequencies to the dense LU", ST_INTERIOR_RCOND_MIN, dense, n);
    st_test_le(worst, 1e-11, "rail loss factor 1e-4 around the span's "
               "resonance: receptances = dense LU path, max|diff|/max|a|");
done:
    st_rec_ws_free(w[0]);
    st_rec_ws_free(w[1]);
    st_track_free(t);
}

int main(void)
{
    for (int m = 0; m < 3; m++)
        test_identities(NULL, m);
    test_identities("cases/double_block.ini", 0);
    for (int m = 0; m < 3; m++)
        test_guard(NULL, m, 0);
    test_guard(NULL, ST_BED_PLATE, 1);
    test_guard("cases/double_block.ini", 0, 0);
    test_low_damping();
    return st_test_summary();
}
