/* tests/test_modes_lanczos.c — the undamped modes by shift-invert block
 * Lanczos (src/modes/lanczos.c, st_cmodel_use_lanczos), on the reference
 * case's finite model re-bedded at 25, 150 and 900 MPa/m as a study
 * thread does, against LAPACK's dsygvd on the whole pencil (K, M): another
 * algorithm (dense divide and conquer, no structure, no shift):
 *  - the count below f_max: the Lanczos solver's Sylvester inertia and its
 *    modes against dsygvd's eigenvalues, also at other limits;
 *  - frequencies within 1e-9 relative, mode shapes by the M-weighted MAC
 *    > 0.999999, the labels of st_modes_solve the same as the dense
 *    solver's;
 *  - the fallback: a basis too small to converge is reported as not
 *    verified, and st_modes_solve then gives the dense result bit for bit;
 *  - a fixed start: a solve after other designs equals a first solve bit
 *    for bit (a design's result does not depend on a thread's history). */
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cblas.h>

#include "modes_fixture.h"
#include "st_test.h"

#define F_MAX 200.0


/* (xᵀ M y)² / ((xᵀ M x)(yᵀ M y)) */
static double mac_m(size_t n, const double *M, const double *x,
                    const double *y, double *t)
{
    cblas_dsymv(CblasColMajor, CblasUpper, (int)n, 1.0, M, (int)n, y, 1, 0.0,
                t, 1);
    double xy = cblas_ddot((int)n, x, 1, t, 1), yy = cblas_ddot((int)n, y, 1,
                                                                 t, 1);
    cblas_dsymv(CblasColMajor, CblasUpper, (int)n, 1.0, M, (int)n, x, 1, 0.0,
                t, 1);
    double xx = cblas_ddot((int)n, x, 1, t, 1);
    return xy * xy / (xx * yy);
}

/* The Lanczos solver on cm's matrices against dsygvd of the whole pencil. */
static void check_pencil(const st_cmodel *cm, double k)
{
    size_t n = cm->n, m = 0;
    double w2max = pow(2.0 * M_PI * F_MAX, 2);
    double *w2 = malloc(n * sizeof *w2), *X = malloc(n * n * sizeof *X);
    double *A = malloc(n * n * sizeof *A), *B = malloc(n * n * sizeof *B);
    double *ev = malloc(n * sizeof *ev), *t = malloc(n * sizeof *t);
    if (!w2 || !X || !A || !B || !ev || !t) {
        st_test_true(0, "out of memory");
        goto done;
    }
    int ok = st_eig_lanczos(cm->lz, n, cm->M, cm->K, w2max, w2, X, &m);
    const st_lanczos_stats *st = st_lanczos_get_stats(cm->lz);
    st_test_true(ok, "k = %g MPa/m: Lanczos verified (%s): %zu blocks, basis "
                 "%zu, backward error %.2e, relative residual %.2e, "
                 "|X^T M X - I| %.2e", k / 1e6, st->why ? st->why : "yes",
                 st->blocks, st->basis, st->backward, st->relative, st->orth);
    st_test_true(st->band > 0 && st->band < 16, "k = %g MPa/m: the rail "
                 "block's operator by its band Cholesky factor, half-bandwidth "
                 "%zu of %zu DOFs", k / 1e6, st->band,
                 st_eig_lumped_tail(n, cm->M));
    memcpy(A, cm->K, n * n * sizeof *A);
    memcpy(B, cm->M, n * n * sizeof *B);
    if (LAPACKE_dsygvd(LAPACK_COL_MAJOR, 1, 'V', 'U', (lapack_int)n, A,
                       (lapack_int)n, B, (lapack_int)n, ev) != 0) {
        st_test_true(0, "dsygvd at %g Pa/m", k);
        goto done;
    }
    size_t m_ref = 0;
    while (m_ref < n && ev[m_ref] <= w2max)
        m_ref++;
    st_test_true(st->m_inertia == m_ref && m == m_ref, "k = %g MPa/m: %zu "
                 "modes below %g Hz by the inertia of K - w^2 M, %zu found, "
                 "dsygvd on the whole pencil %zu", k / 1e6, st->m_inertia,
                 F_MAX, m, m_ref);
    double df = 0.0, mac = 1.0;
    for (size_t i = 0; i < m && i < m_ref; i++) {
        df = fmax(df, fabs(sqrt(w2[i]) - sqrt(ev[i])) / sqrt(ev[i]));
        mac = fmin(mac, mac_m(n, cm->M, X + i * n, A + i * n, t));
    }
    st_test_le(df, 1e-9, "k = %g MPa/m: frequencies vs dsygvd, largest "
               "relative difference", k / 1e6);
    st_test_true(mac > 0.999999, "k = %g MPa/m: smallest M-weighted MAC of a "
                 "mode with dsygvd's, 1 - MAC = %.2e (> 0.999999)", k / 1e6,
                 1.0 - mac);
    /* the inertia at other limits: the count of dsygvd's eigenvalues */
    const double fl[] = {30.0, 100.0, 150.0};
    int counts = 1;
    for (size_t l = 0; l < 3; l++) {
        double w = pow(2.0 * M_PI * fl[l], 2);
        size_t c = 0;
        while (c < n && ev[c] <= w)
            c++;
        st_eig_lanczos(cm->lz, n, cm->M, cm->K, w, w2, X, &m);
        st_test_note("k = %g MPa/m, %g Hz: inertia %zu, dsygvd %zu, found %zu",
                     k / 1e6, fl[l], st->m_inertia, c, m);
        counts &= st->m_inertia == c;
    }
    st_test_true(counts, "k = %g MPa/m: the inertia count = dsygvd's below "
                 "30, 100 and 150 Hz", k / 1e6);
done:
    free(w2), free(X), free(A), free(B), free(ev), free(t);
}

int main(void)
{
    st_case c;
    st_case_reference(&c);
    st_error e;
    st_bed_modes *free_set = NULL;
    if (st_bed_modes_for_case(&c, 0, &free_set, &e) != ST_OK) {
        st_test_true(0, "free-free bed: %s", e.msg);
        return st_test_summary();
    }
    const double ks[] = {25e6, 150e6, 900e6};
    const size_t nk = sizeof ks / sizeof ks[0];
    st_cm_opts co;
    st_cm_opts_init(&co);
    st_cmodel *kept = NULL;
    st_bed_modes *kept_bed = NULL;
    st_modes *first = NULL;
    size_t labels = 0;
    double dfmax = 0.0;
    for (size_t i = 0; i < nk; i++) {
        st_bed_modes *bed2 = NULL;
        st_cmodel *fresh = NULL;
        st_modes *a = NULL, *b = NULL;
        if (st_fx_layer(&c, free_set, ks[i], F_MAX, &co, st_cmodel_use_lanczos, &kept,
                        &kept_bed, &fresh, &bed2, &a, &b))
            break;
        int same = a->n_modes == b->n_modes;
        for (size_t r = 0; same && r < a->n_modes; r++) {
            same = strcmp(a->label[r], b->label[r]) == 0;
            dfmax = fmax(dfmax, fabs(a->freq_hz[r] - b->freq_hz[r]) /
                                    b->freq_hz[r]);
        }
        labels += same;
        st_test_note("k = %g MPa/m: %zu modes, %zu DOFs, Lanczos fallbacks "
                     "%zu of %zu", ks[i] / 1e6, a->n_modes, a->n_dof,
                     st_lanczos_get_stats(kept->lz)->fallbacks,
                     st_lanczos_get_stats(kept->lz)->solves);
        check_pencil(kept, ks[i]);
        if (i == 0)
            first = a, a = NULL;
        st_modes_free(a);
        st_modes_free(b);
        st_cmodel_free(fresh);
        st_bed_modes_free(bed2);
    }
    st_test_true(labels == nk, "st_modes_solve by Lanczos: the labels and "
                 "count of the dense solver at %zu of %zu layers", labels, nk);
    st_test_le(dfmax, 1e-9, "st_modes_solve by Lanczos against the dense "
               "solver: largest relative frequency difference");

    /* history: the first layer again on the kept model, bit for bit */
    if (kept && first) {
        st_bed_modes *bed = NULL;
        st_modes *a = NULL;
        c.isolating_layer.k = ks[0];
        if (!st_fx_bed_at(&c, free_set, ks[0], &bed) &&
            st_cmodel_set_bed(kept, &c, bed, &e) == ST_OK &&
            !st_fx_solve(kept, F_MAX, &a))
            st_test_true(st_fx_same_modes(a, first),
                         "25 MPa/m after 150 and 900 "
                         "MPa/m = its first solve, bit for bit (a fixed start "
                         "block; the rail factors reused %zu times)",
                         st_lanczos_get_stats(kept->lz)->reused);
        st_bed_modes_free(kept_bed);
        kept_bed = bed;
        st_modes_free(a);
    }

    /* the fallback: a basis of one block cannot hold the modes */
    if (kept) {
        st_lanczos_opts lo;
        st_lanczos_opts_init(&lo);
        lo.block = 6;
        lo.max_basis = 48;
        st_lanczos *tiny = st_lanczos_alloc(&lo);
        st_lanczos *keep = kept->lz;
        kept->lz = tiny;
        st_cmodel *fresh = NULL;
        st_modes *a = NULL, *b = NULL;
        if (tiny && st_cmodel_alloc(&c, kept_bed, &co, &fresh, &e) == ST_OK &&
            !st_fx_solve(kept, F_MAX, &a) && !st_fx_solve(fresh, F_MAX, &b)) {
            const st_lanczos_stats *st = st_lanczos_get_stats(tiny);
            st_test_true(st->fallbacks == 1 && st->why, "a basis of 48 "
                         "vectors for %zu modes: not verified (%s)",
                         st->m_inertia, st->why ? st->why : "verified");
            st_test_true(st_fx_same_modes(a, b), "the fallback = the dense solver, "
                         "bit for bit (%zu modes)", a->n_modes);
        } else {
            st_test_true(0, "fallback model: %s", e.msg);
        }
        kept->lz = keep;
        st_lanczos_free(tiny);
        st_modes_free(a);
        st_modes_free(b);
        st_cmodel_free(fresh);
    }
    st_modes_free(first);
    st_cmodel_free(kept);
    st_bed_modes_free(kept_bed);
    st_bed_modes_free(free_set);
    return st_test_summary();
}
