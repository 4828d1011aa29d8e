/* tests/test_modes_cache.c — the eigen solver's reduction kept across
 * re-bedded solves (st_cmodel_keep_reduction, st_eig_undamped_cached in
 * src/modes/eigen.c), on the reference case's finite model (CRTS-III,
 * plate bed re-supported at 25, 150 and 900 MPa/m, as a study thread does):
 *  - independent of the solver: every mode below 200 Hz of the cached path
 *    against LAPACK's dsygvd on the whole pencil (K, M) (no lumped tail,
 *    no cache, another algorithm: divide and conquer), the count and the
 *    frequencies; the backward error of every pair and the
 *    M-orthonormality of the vectors;
 *  - the guard: frequencies, energies, labels and shapes bit for bit those
 *    of a fresh model without the cache, the cache reused on every solve
 *    after the first;
 *  - a model whose leading block differs (another fastener stiffness) is
 *    not served from the cache: its result equals its own fresh solve. */
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cblas.h>

#include "modes_fixture.h"
#include "st_test.h"

#define F_MAX 200.0


/* The cached solver on cm's matrices against dsygvd on the whole pencil:
 * count, frequencies, residuals, M-orthonormality. */
static void check_independent(const st_cmodel *cm, st_eig_cache *cache,
                              double k)
{
    size_t n = cm->n, m = 0;
    double w2max = pow(2.0 * M_PI * F_MAX, 2);
    double *w2 = malloc(n * sizeof *w2), *X = malloc(n * n * sizeof *X);
    double *A = malloc(n * n * sizeof *A), *B = malloc(n * n * sizeof *B);
    double *ev = malloc(n * sizeof *ev), *T = malloc(n * n * sizeof *T);
    st_error e;
    if (!w2 || !X || !A || !B || !ev || !T ||
        st_eig_undamped_cached(n, cm->M, cm->K, w2max, cache, w2, X, &m,
                               &e) != ST_OK) {
        st_test_true(0, "cached solve at %g Pa/m", k);
        goto done;
    }
    memcpy(A, cm->K, n * n * sizeof *A);
    memcpy(B, cm->M, n * n * sizeof *B);
    if (LAPACKE_dsygvd(LAPACK_COL_MAJOR, 1, 'N', 'U', (lapack_int)n, A,
                       (lapack_int)n, B, (lapack_int)n, ev) != 0) {
        st_test_true(0, "dsygvd at %g Pa/m", k);
        goto done;
    }
    size_t m_ref = 0;
    while (m_ref < n && ev[m_ref] <= w2max)
        m_ref++;
    st_test_true(m == m_ref, "k = %g MPa/m: %zu modes below %g Hz, dsygvd "
                 "on the whole pencil %zu", k / 1e6, m, F_MAX, m_ref);
    double df = 0.0;
    for (size_t i = 0; i < m && i < m_ref; i++)
        df = fmax(df, fabs(sqrt(w2[i]) - sqrt(ev[i])) / sqrt(ev[i]));
    /* the pencil's eigenvalues span many decades (the bed modes kept to
     * the slab's f_max, the stiff contact spring): a low mode carries each
     * solver's rounding times that spread (this solver on OpenBLAS's
     * native and valgrind's kernels differs by 1.1e-10 at 25 Hz) */
    st_test_le(df, 1e-9, "k = %g MPa/m: frequencies vs dsygvd, largest "
               "relative difference", k / 1e6);
    /* residual K x − λ M x and XᵀMX − I */
    double *KX = A, *MX = B;
    int in = (int)n, im = (int)m;
    cblas_dsymm(CblasColMajor, CblasLeft, CblasUpper, in, im, 1.0, cm->K, in,
                X, in, 0.0, KX, in);
    cblas_dsymm(CblasColMajor, CblasLeft, CblasUpper, in, im, 1.0, cm->M, in,
                X, in, 0.0, MX, in);
    /* backward error of each pair: ‖K x − λ M x‖ / ((‖K‖ + λ ‖M‖) ‖x‖),
     * Frobenius norms; a backward-stable solver gives a small multiple of
     * the rounding unit, whatever the conditioning of the pencil */
    double nk = 0.0, nm = 0.0, res = 0.0;
    for (size_t i = 0; i < n * n; i++) {
        nk += cm->K[i] * cm->K[i];
        nm += cm->M[i] * cm->M[i];
    }
    nk = sqrt(nk), nm = sqrt(nm);
    for (size_t r = 0; r < m; r++) {
        double num = 0.0, xx = 0.0;
        for (size_t i = 0; i < n; i++) {
            double d = KX[i + r * n] - w2[r] * MX[i + r * n];
            num += d * d;
            xx += X[i + r * n] * X[i + r * n];
        }
        res = fmax(res, sqrt(num) / ((nk + w2[r] * nm) * sqrt(xx)));
    }
    st_test_le(res, 1e-14, "k = %g MPa/m: largest backward error |K x - "
               "lambda M x| / ((|K| + lambda |M|) |x|) of the %zu modes",
               k / 1e6, m);
    cblas_dgemm(CblasColMajor, CblasTrans, CblasNoTrans, im, im, in, 1.0, X,
                in, MX, in, 0.0, T, im);
    double orth = 0.0;
    for (size_t j = 0; j < m; j++)
        for (size_t i = 0; i < m; i++)
            orth = fmax(orth, fabs(T[i + j * m] - (i == j ? 1.0 : 0.0)));
    st_test_le(orth, 1e-13, "k = %g MPa/m: largest |X^T M X - I|", k / 1e6);
done:
    free(w2), free(X), free(A), free(B), free(ev), free(T);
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
    st_eig_cache *probe = st_eig_cache_alloc();
    size_t same = 0;
    for (size_t i = 0; i < nk; i++) {
        st_bed_modes *bed2 = NULL;
        st_cmodel *fresh = NULL;
        st_modes *a = NULL, *b = NULL;
        if (st_fx_layer(&c, free_set, ks[i], F_MAX, &co, st_cmodel_keep_reduction, &kept,
                        &kept_bed, &fresh, &bed2, &a, &b))
            break;
        same += st_fx_same_modes(a, b);
        st_test_note("k = %g MPa/m: %zu modes, %zu DOFs, cache reused %zu "
                     "times", ks[i] / 1e6, a->n_modes, a->n_dof,
                     st_eig_cache_hits(kept->eig));
        check_independent(kept, probe, ks[i]);
        st_modes_free(a);
        st_modes_free(b);
        st_cmodel_free(fresh);
        st_bed_modes_free(bed2);
    }
    st_test_true(same == nk, "re-bedded model with the kept reduction = a "
                 "fresh model without it, bit for bit (frequencies, energies, "
                 "labels, shapes), at %zu of %zu layers", same, nk);
    st_test_true(kept && st_eig_cache_hits(kept->eig) == nk - 1,
                 "the kept reduction served every solve after the first (%zu "
                 "of %zu)", kept ? st_eig_cache_hits(kept->eig) : 0, nk - 1);
    st_test_true(st_eig_cache_hits(probe) == nk - 1, "st_eig_undamped_cached "
                 "on the same matrices: reused %zu of %zu times",
                 st_eig_cache_hits(probe), nk - 1);

    /* another fastener: the leading block differs, the cache is refilled */
    if (kept) {
        st_case c2 = c;
        c2.fastener.stiffness *= 2.0;
        st_bed_modes *bed = NULL;
        st_cmodel *fresh = NULL;
        st_modes *a = NULL, *b = NULL;
        size_t hits = st_eig_cache_hits(kept->eig);
        if (!st_fx_bed_at(&c2, free_set, c2.isolating_layer.k, &bed) &&
            st_cmodel_set_bed(kept, &c2, kept_bed, &e) == ST_OK &&
            st_cmodel_alloc(&c2, bed, &co, &fresh, &e) == ST_OK &&
            !st_fx_solve(kept, F_MAX, &a) && !st_fx_solve(fresh, F_MAX, &b))
            st_test_true(st_fx_same_modes(a, b) &&
                             st_eig_cache_hits(kept->eig) == hits,
                         "fastener stiffness x2: not served from the cache "
                         "(hits %zu -> %zu), = its fresh solve bit for bit",
                         hits, st_eig_cache_hits(kept->eig));
        else
            st_test_true(0, "fastener stiffness x2: %s", e.msg);
        st_modes_free(a);
        st_modes_free(b);
        st_cmodel_free(fresh);
        st_bed_modes_free(bed);
    }
    st_eig_cache_free(probe);
    st_cmodel_free(kept);
    st_bed_modes_free(kept_bed);
    st_bed_modes_free(free_set);
    return st_test_summary();
}
