/* src/modes/eigen.c — the eigen solvers of the coupled-mode
 * analysis.
 *
 * Undamped: K x = ω² M x by Cholesky M = UᵀU (dpotrf), reduction to the
 * standard form U⁻ᵀ K U⁻¹ (dsygst; only on the leading block when the
 * trailing DOFs have a diagonal mass, as the bed's modal coordinates and
 * the wheel do: there U is block diagonal and the rest is a triangular
 * solve and a scaling), the MRRR solver for the eigenvalues in
 * [−ω²_max, ω²_max] (dsyevr: only the part of the spectrum wanted, robust
 * on the near-degenerate clusters of identical slab units) and back
 * substitution x = U⁻¹ z (dtrtrs).  The vectors are M-orthonormal.
 *
 * Damped: in the basis of the m undamped modes (y = modal coordinates,
 * mass matrix I) the equations ÿ + C̃ ẏ + Λ y = 0 become the first-order
 * system ż = A z, z = (y, ẏ), A = [0 I; −Λ −C̃], a standard real
 * eigenproblem (dgeev; equivalent to dggev on [C M; M 0] and [K 0; 0 −M]
 * because the modal mass is the identity, and half the cost).  The
 * hysteretic stiffness Kh (rail, pads, track bed) enters as the equivalent
 * viscous damping at the coupled modes' own frequencies, C̃_h,ij =
 * (XᵀKhX)_ij / √(ω_i ω_j): exact on the diagonal at ω = ω_i, symmetric,
 * and time-domain-consistent (a complex stiffness would give no conjugate
 * root pairs).  With every mode kept the damped solution is exact; with a
 * truncated basis the coupling through the damping to modes above the cut
 * is neglected (docs/MODES.md). */
#include <complex.h>
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cblas.h>

#include "modes_impl.h"

/* DOFs [*nc, n) whose mass rows are diagonal only (the bed's modal
 * coordinates and the wheel: the model puts them last); M_ii > 0 there. */
size_t st_eig_lumped_tail(size_t n, const double *M)
{
    size_t nc = n;
    while (nc > 0) {
        size_t i = nc - 1;
        if (!(M[i + i * n] > 0.0))
            break;
        size_t j = 0;
        while (j < n && (j == i || M[i + j * n] == 0.0))
            j++;
        if (j < n)
            break;
        nc--;
    }
    return nc;
}

/* The reduced leading block of one solve kept for the next (a study
 * thread's model, re-bedded per design): the leading block [0, nc) holds
 * the rail, baseplates and their springs, which a new isolating layer
 * does not change, so its Cholesky factor U_c and U_c⁻ᵀ K_cc U_c⁻¹ are
 * those of the design before.  Known by the blocks themselves: used only
 * when M_cc and K_cc equal, bit for bit, the ones they were made from. */
struct st_eig_cache {
    size_t n, nc;
    double *Mcc, *Kcc; /* nc × nc (ld nc): the blocks of the entries */
    double *Uc, *Acc;  /* nc × nc: chol(M_cc), U_c⁻ᵀ K_cc U_c⁻¹ (upper) */
    size_t hits;
};

st_eig_cache *st_eig_cache_alloc(void)
{
    return calloc(1, sizeof(st_eig_cache));
}

static void cache_clear(st_eig_cache *c)
{
    free(c->Mcc), free(c->Kcc), free(c->Uc), free(c->Acc);
    c->Mcc = c->Kcc = c->Uc = c->Acc = NULL;
    c->n = c->nc = 0;
}

void st_eig_cache_free(st_eig_cache *c)
{
    if (!c)
        return;
    cache_clear(c);
    free(c);
}

size_t st_eig_cache_hits(const st_eig_cache *c)
{
    return c ? c->hits : 0;
}

/* Whether the leading nc × nc blocks of A (ld n) and B (ld nc) are equal. */
static int block_equal(size_t n, size_t nc, const double *A, const double *B)
{
    for (size_t j = 0; j < nc; j++)
        if (memcmp(A + j * n, B + j * nc, nc * sizeof *A) != 0)
            return 0;
    return 1;
}

static void block_copy(size_t nc, const double *src, size_t lds, double *dst,
                       size_t ldd)
{
    for (size_t j = 0; j < nc; j++)
        memcpy(dst + j * ldd, src + j * lds, nc * sizeof *dst);
}

/* Keeps U's and A's leading blocks (made from M and K) in c; a cache that
 * cannot be allocated is left empty (the next solve computes afresh). */
static void cache_store(st_eig_cache *c, size_t n, size_t nc, const double *M,
                        const double *K, const double *U, const double *A)
{
    cache_clear(c);
    size_t bytes = (nc ? nc * nc : 1) * sizeof(double);
    c->Mcc = malloc(bytes), c->Kcc = malloc(bytes);
    c->Uc = malloc(bytes), c->Acc = malloc(bytes);
    if (!c->Mcc || !c->Kcc || !c->Uc || !c->Acc) {
        cache_clear(c);
        return;
    }
    block_copy(nc, M, n, c->Mcc, nc);
    block_copy(nc, K, n, c->Kcc, nc);
    block_copy(nc, U, n, c->Uc, nc);
    block_copy(nc, A, n, c->Acc, nc);
    c->n = n;
    c->nc = nc;
}

/* A = U⁻ᵀ K U⁻¹ (upper triangle) for M = UᵀU, U = diag(U_c, D^{1/2}):
 * the Cholesky factor of a mass whose tail [nc, n) is diagonal is block
 * diagonal, so the reduction is dsygst on the leading block, a triangular
 * solve for the coupling block and a scaling of the tail — the transform
 * of the full dpotrf + dsygst at a fraction of the cost.  With a cache
 * whose blocks are M's and K's, U_c and the leading block are its own. */
static int reduce(size_t n, size_t nc, const double *M, const double *K,
                  double *U, double *A, double *dl, st_eig_cache *cache,
                  st_error *err)
{
    lapack_int ln = (lapack_int)n, lc = (lapack_int)nc, info;
    size_t nl = n - nc;
    for (size_t i = nc; i < n; i++)
        dl[i - nc] = 1.0 / sqrt(M[i + i * n]);
    if (nc > 0) {
        if (cache && cache->n == n && cache->nc == nc &&
            block_equal(n, nc, M, cache->Mcc) &&
            block_equal(n, nc, K, cache->Kcc)) {
            block_copy(nc, cache->Uc, nc, U, n);
            block_copy(nc, cache->Acc, nc, A, n);
            cache->hits++;
        } else {
            block_copy(nc, M, n, U, n);
            if ((info = LAPACKE_dpotrf(LAPACK_COL_MAJOR, 'U', lc, U, ln)) != 0)
                ST_ERROR(err, ST_ESING, "modes: mass matrix not positive "
                         "definite (dpotrf info %d)", (int)info);
            if ((info = LAPACKE_dsygst(LAPACK_COL_MAJOR, 1, 'U', lc, A, ln, U,
                                       ln)))
                ST_ERROR(err, ST_ESING, "modes: dsygst info %d", (int)info);
            if (cache)
                cache_store(cache, n, nc, M, K, U, A);
        }
        if (nl > 0)
            cblas_dtrsm(CblasColMajor, CblasLeft, CblasUpper, CblasTrans,
                        CblasNonUnit, (int)nc, (int)nl, 1.0, U, (int)n,
                        A + nc * n, (int)n);
    }
    for (size_t j = nc; j < n; j++) {
        for (size_t i = 0; i < nc; i++)
            A[i + j * n] *= dl[j - nc];
        for (size_t i = nc; i <= j; i++)
            A[i + j * n] *= dl[i - nc] * dl[j - nc];
    }
    return ST_OK;
}

int st_eig_undamped(size_t n, const double *M, const double *K,
                    double omega2_max, double *w2, double *X, size_t *m_out,
                    st_error *err)
{
    return st_eig_undamped_cached(n, M, K, omega2_max, NULL, w2, X, m_out,
                                  err);
}

int st_eig_undamped_cached(size_t n, const double *M, const double *K,
                           double omega2_max, st_eig_cache *cache, double *w2,
                           double *X, size_t *m_out, st_error *err)
{
    *m_out = 0;
    lapack_int ln = (lapack_int)n, info, nf = 0;
    size_t nc = st_eig_lumped_tail(n, M);
    double *U = malloc(n * n * sizeof *U), *A = malloc(n * n * sizeof *A);
    double *dl = malloc((n - nc + 1) * sizeof *dl);
    lapack_int *isuppz = malloc(2 * (n ? n : 1) * sizeof *isuppz);
    int rc = ST_OK;
    if (!U || !A || !dl || !isuppz) {
        rc = ST_ERROR_SET(err, ST_ENOMEM, "modes: out of memory (%zu DOFs)", n);
        goto done;
    }
    memcpy(A, K, n * n * sizeof *A);
    if ((rc = reduce(n, nc, M, K, U, A, dl, cache, err)))
        goto done;
    info = LAPACKE_dsyevr(LAPACK_COL_MAJOR, X ? 'V' : 'N', 'V', 'U', ln, A,
                          ln, -omega2_max, omega2_max, 0, 0, 0.0, &nf, w2, X,
                          ln, isuppz);
    if (info != 0) {
        rc = ST_ERROR_SET(err, ST_ESING, "modes: dsyevr info %d", (int)info);
        goto done;
    }
    if (X && nf > 0 && nc > 0 &&
        (info = LAPACKE_dtrtrs(LAPACK_COL_MAJOR, 'U', 'N', 'N', (lapack_int)nc,
                               nf, U, ln, X, ln)) != 0) {
        rc = ST_ERROR_SET(err, ST_ESING, "modes: dtrtrs info %d", (int)info);
        goto done;
    }
    for (size_t r = 0; X && r < (size_t)nf; r++)
        for (size_t i = nc; i < n; i++)
            X[i + r * n] *= dl[i - nc];
    *m_out = (size_t)nf;
done:
    free(U);
    free(A);
    free(dl);
    free(isuppz);
    return rc;
}

/* C̃ = Xᵀ C X + (Xᵀ Kh X) / √(ω_i ω_j) into Ct (m × m). */
static int modal_damping(size_t n, size_t m, const double *X, const double *w2,
                         const double *C, const double *Kh, double *Ct,
                         st_error *err)
{
    double *T = malloc(n * m * sizeof *T), *H = malloc(m * m * sizeof *H);
    if (!T || !H) {
        free(T);
        free(H);
        ST_ERROR(err, ST_ENOMEM, "modes: out of memory (damping)");
    }
    int in = (int)n, im = (int)m;
    memset(Ct, 0, m * m * sizeof *Ct);
    memset(H, 0, m * m * sizeof *H);
    if (C) {
        cblas_dsymm(CblasColMajor, CblasLeft, CblasUpper, in, im, 1.0, C, in,
                    X, in, 0.0, T, in);
        cblas_dgemm(CblasColMajor, CblasTrans, CblasNoTrans, im, im, in, 1.0,
                    X, in, T, in, 0.0, Ct, im);
    }
    if (Kh) {
        cblas_dsymm(CblasColMajor, CblasLeft, CblasUpper, in, im, 1.0, Kh, in,
                    X, in, 0.0, T, in);
        cblas_dgemm(CblasColMajor, CblasTrans, CblasNoTrans, im, im, in, 1.0,
                    X, in, T, in, 0.0, H, im);
    }
    for (size_t j = 0; j < m; j++)
        for (size_t i = 0; i < m; i++) {
            double wij = sqrt(sqrt(fmax(w2[i], 0.0) * fmax(w2[j], 0.0)));
            if (wij > 0.0)
                Ct[i + j * m] += H[i + j * m] / wij;
        }
    free(T);
    free(H);
    return ST_OK;
}

typedef struct {
    double complex lam;
    size_t col; /* column of the real part in VR */
} root;

static int cmp_root(const void *a, const void *b)
{
    double x = cabs(((const root *)a)->lam), y = cabs(((const root *)b)->lam);
    return (x > y) - (x < y);
}

int st_eig_damped(size_t n, size_t m, const double *X, const double *w2,
                  const double *C, const double *Kh, double complex *lambda,
                  double complex *Y, size_t *n_out, size_t *n_real,
                  st_error *err)
{
    *n_out = *n_real = 0;
    if (m == 0)
        return ST_OK;
    size_t s = 2 * m;
    double *A = calloc(s * s, sizeof *A), *Ct = malloc(m * m * sizeof *Ct);
    double *wr = malloc(s * sizeof *wr), *wi = malloc(s * sizeof *wi);
    double *VR = malloc(s * s * sizeof *VR);
    root *rt = malloc(m * sizeof *rt);
    int rc = ST_OK;
    if (!A || !Ct || !wr || !wi || !VR || !rt) {
        rc = ST_ERROR_SET(err, ST_ENOMEM, "modes: out of memory (%zu modes)", m);
        goto done;
    }
    if ((rc = modal_damping(n, m, X, w2, C, Kh, Ct, err)))
        goto done;
    for (size_t i = 0; i < m; i++) {
        A[i + (m + i) * s] = 1.0;
        A[(m + i) + i * s] = -w2[i];
        for (size_t j = 0; j < m; j++)
            A[(m + i) + (m + j) * s] = -Ct[i + j * m];
    }
    lapack_int info = LAPACKE_dgeev(LAPACK_COL_MAJOR, 'N', 'V', (lapack_int)s,
                                    A, (lapack_int)s, wr, wi, NULL, 1, VR,
                                    (lapack_int)s);
    if (info != 0) {
        rc = ST_ERROR_SET(err, ST_ENOCONV, "modes: dgeev info %d", (int)info);
        goto done;
    }
    size_t k = 0;
    for (size_t j = 0; j < s; j++) {
        if (wi[j] > 0.0 && k < m)
            rt[k++] = (root){wr[j] + I * wi[j], j};
        else if (wi[j] == 0.0)
            (*n_real)++;
    }
    qsort(rt, k, sizeof *rt, cmp_root);
    for (size_t r = 0; r < k; r++) {
        lambda[r] = rt[r].lam;
        const double *re = VR + rt[r].col * s, *im = re + s;
        for (size_t i = 0; i < m; i++)
            Y[i + r * m] = re[i] + I * im[i];
    }
    *n_out = k;
done:
    free(A);
    free(Ct);
    free(wr);
    free(wi);
    free(VR);
    free(rt);
    return rc;
}
