/* src/modes/lanczos.c — the undamped modes below a limit by shift-invert
 * block Lanczos, for a model re-bedded per design (docs/MODES.md,
 * "Solvers"; docs/STUDY.md, "Session 9").
 *
 * The pencil K x = λ M x is split as the model builds it: the leading
 * block c = [0, nc) (rail, baseplates, their springs; what a new isolating
 * layer leaves alone) and the diagonal-mass tail t = [nc, n) (the bed's
 * modal coordinates, the wheel).  The tail couples to c through a few rows
 * P of c only (the fastener and contact rows), K_ct = P E.  For a shift s,
 * A = K − s M and
 *
 *     A_cc fixed across designs, kept per thread: at the operator's
 *          shift σ its band Cholesky factor in a reverse Cuthill–McKee
 *          order (dpbtrf; half-bandwidth 3 for a rail: A_cc(σ) is
 *          positive definite below the rail-on-pad modes), else its
 *          dense inverse (dsytrf + dsytri); at ω²_max its LDLᵀ inertia;
 *     G = Pᵀ A_cc⁻¹ P  (np × np, kept),  Z = A_cc⁻¹ P  (nc × np, kept);
 *     S = A_tt − Eᵀ G E  (nt × nt, per design: dgemm + dsytrf).
 *
 * Solve A x = b:  y = A_cc⁻¹ b_c,  x_t = S⁻¹ (b_t − Eᵀ y_P),
 * x_c = y − Z E x_t.  Sylvester's law of inertia on the same blocks gives
 * the number of eigenvalues below ω²_max, ν(A_cc) + ν(S) at s = ω²_max
 * (ν: negative eigenvalues of the block-diagonal D of LDLᵀ), before the
 * iteration: the number of modes the Krylov space must hold.
 *
 * The iteration: a block of p vectors (p > the units' count: the identical
 * slab units give near-degenerate clusters of that size), the operator
 * (K − σM)⁻¹ M, self-adjoint in the M inner product, full
 * M-reorthogonalisation (classical Gram–Schmidt twice) and Cholesky-QR
 * twice for each new block, the projection T = Vᵀ M Op V; its eigenpairs
 * θ give λ = σ + 1/θ.  The start block is fixed (a deterministic sequence,
 * the same for every design: a design's numbers must not depend on which
 * designs a thread solved before).  Convergence: every wanted Ritz pair's
 * residual ‖R_{j+1} y_last‖ ≤ tol |θ|, and as many below ω²_max as the
 * inertia says.  Then Rayleigh–Ritz on (K, M) in the span of the wanted
 * Ritz vectors (dsygv of m × m) and the checks: the count, every
 * residual ‖Kx − λMx‖ / (λ‖Mx‖) and backward error
 * ‖Kx − λMx‖ / ((‖K‖_F + λ‖M‖_F) ‖x‖), and XᵀMX = I.  Any
 * failure (no convergence in the basis, a breakdown, a check) returns
 * "not verified" and the caller solves densely (st_eig_undamped_cached):
 * the result is never wrong, only slower. */
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cblas.h>

#include "modes_impl.h"

/* Products with a symmetric matrix from its upper triangle's nonzeros. */
typedef struct {
    size_t nnz, cap;
    size_t *i, *j;
    double *a;
} sym_sparse;

/* One shift s of the leading block: ν(A_cc), G = Pᵀ A_cc⁻¹ P and (at the
 * operator's shift) A_cc⁻¹ and Z = A_cc⁻¹ P. */
typedef struct {
    double s;
    size_t neg;
    double *G;    /* np × np */
    double *Ainv; /* nc × nc, upper, or NULL */
    double *Z;    /* nc × np, or NULL */
    double *AB;   /* the band Cholesky factor of A_cc in the order perm
                   * ((kd + 1) × nc, 'U'), or NULL: Ainv is used */
} shift_block;

struct st_lanczos {
    st_lanczos_opts o;
    size_t n, nc, np;
    size_t *perm, kd;   /* a band ordering of the leading block (RCM):
                         * position k holds DOF perm[k]; half-bandwidth */
    size_t *P;          /* the coupling rows, ascending */
    double *Mcc, *Kcc;  /* the blocks the kept parts were made from */
    shift_block op, top;
    sym_sparse Kc, Mc;  /* the nonzeros of K_cc and M_cc */
    st_lanczos_stats st;
};

void st_lanczos_opts_init(st_lanczos_opts *o)
{
    memset(o, 0, sizeof *o);
    o->block = 6;
    o->shift_ratio = ST_LANCZOS_SHIFT_RATIO;
    o->max_basis = 0;
    o->tol = ST_LANCZOS_TOL;
    o->check_backward = ST_LANCZOS_BACKWARD;
    o->check_relative = ST_LANCZOS_RELATIVE;
    o->check_orth = ST_LANCZOS_ORTH;
}

static void sparse_free(sym_sparse *s);

static void shift_clear(shift_block *b)
{
    free(b->G), free(b->Ainv), free(b->Z), free(b->AB);
    memset(b, 0, sizeof *b);
}

static void kept_clear(st_lanczos *L)
{
    free(L->P), free(L->Mcc), free(L->Kcc), free(L->perm);
    L->P = L->perm = NULL, L->Mcc = L->Kcc = NULL;
    L->kd = 0;
    shift_clear(&L->op);
    shift_clear(&L->top);
    sparse_free(&L->Kc), sparse_free(&L->Mc);
    L->n = L->nc = L->np = 0;
}

st_lanczos *st_lanczos_alloc(const st_lanczos_opts *o)
{
    st_lanczos *L = calloc(1, sizeof *L);
    if (!L)
        return NULL;
    if (o)
        L->o = *o;
    else
        st_lanczos_opts_init(&L->o);
    if (L->o.block < 1)
        L->o.block = 1;
    return L;
}

void st_lanczos_free(st_lanczos *L)
{
    if (!L)
        return;
    kept_clear(L);
    free(L);
}

const st_lanczos_stats *st_lanczos_get_stats(const st_lanczos *L)
{
    return &L->st;
}

/* ------------------------------------------------------------- helpers */

static void sparse_free(sym_sparse *s)
{
    free(s->i), free(s->j), free(s->a);
    memset(s, 0, sizeof *s);
}

/* The nonzeros of the upper triangle of columns [j0, j1) of A (ld ld)
 * appended to s.  1 on no memory. */
static int sparse_add(sym_sparse *s, const double *A, size_t ld, size_t j0,
                      size_t j1)
{
    size_t nnz = s->nnz;
    for (size_t j = j0; j < j1; j++)
        for (size_t i = 0; i <= j; i++)
            nnz += A[i + j * ld] != 0.0;
    if (nnz + 1 > s->cap) {
        size_t *ni = realloc(s->i, (nnz + 1) * sizeof *ni);
        if (ni)
            s->i = ni;
        size_t *nj = realloc(s->j, (nnz + 1) * sizeof *nj);
        if (nj)
            s->j = nj;
        double *na = realloc(s->a, (nnz + 1) * sizeof *na);
        if (na)
            s->a = na;
        if (!ni || !nj || !na)
            return 1;
        s->cap = nnz + 1;
    }
    for (size_t j = j0; j < j1; j++)
        for (size_t i = 0; i <= j; i++)
            if (A[i + j * ld] != 0.0) {
                s->i[s->nnz] = i, s->j[s->nnz] = j;
                s->a[s->nnz++] = A[i + j * ld];
            }
    return 0;
}

/* Y = A X for k columns (ld n each): the leading block's nonzeros c (kept
 * across designs) and the tail's t. */
static void sparse_times(const sym_sparse *c, const sym_sparse *t, size_t n,
                         size_t k, const double *X, double *Y)
{
    memset(Y, 0, n * k * sizeof *Y);
    for (const sym_sparse *s = c; s; s = s == c ? t : NULL)
        for (size_t e = 0; e < s->nnz; e++) {
            size_t i = s->i[e], j = s->j[e];
            double a = s->a[e];
            for (size_t r = 0; r < k; r++) {
                Y[i + r * n] += a * X[j + r * n];
                if (i != j)
                    Y[j + r * n] += a * X[i + r * n];
            }
        }
}

/* ‖A‖²_F of the symmetric matrix whose upper nonzeros s holds. */
static double sparse_norm2(const sym_sparse *s)
{
    double f = 0.0;
    for (size_t e = 0; e < s->nnz; e++)
        f += (s->i[e] == s->j[e] ? 1.0 : 2.0) * s->a[e] * s->a[e];
    return f;
}

/* Negative eigenvalues of the D of a Bunch–Kaufman LDLᵀ ('U', dsytrf) of
 * an n × n matrix; 1 in *zero for a zero pivot (singular: no count). */
static size_t ldl_negatives(size_t n, const double *F, const lapack_int *ipiv,
                            int *zero)
{
    size_t neg = 0;
    *zero = 0;
    for (size_t k = 0; k < n;) {
        if (ipiv[k] > 0) {
            double d = F[k + k * n];
            neg += d < 0.0;
            *zero |= d == 0.0;
            k++;
        } else { /* a 2 × 2 block at k, k + 1 */
            double a = F[k + k * n], b = F[k + (k + 1) * n];
            double c = F[(k + 1) + (k + 1) * n], det = a * c - b * b;
            if (det < 0.0)
                neg += 1;
            else if (det > 0.0)
                neg += a < 0.0 ? 2 : 0;
            else
                *zero = 1;
            k += 2;
        }
    }
    return neg;
}

/* The leading block's rows coupled to the tail: K[i, t] ≠ 0 (upper). */
static size_t coupling_rows(size_t n, size_t nc, const double *K, size_t *P)
{
    size_t np = 0;
    for (size_t i = 0; i < nc; i++) {
        size_t j = nc;
        while (j < n && K[i + j * n] == 0.0)
            j++;
        if (j < n)
            P[np++] = i;
    }
    return np;
}

/* Entry (i, j) of a symmetric matrix stored by its upper triangle. */
static double upper(const double *A, size_t ld, size_t i, size_t j)
{
    return i <= j ? A[i + j * ld] : A[j + i * ld];
}

/* A band ordering of the leading block (reverse Cuthill–McKee on the
 * pattern of K_cc and M_cc: the rail's nodes side by side, the
 * baseplates next to their node) into L->perm, its half-bandwidth in
 * L->kd.  1 on no memory. */
static int band_order(st_lanczos *L)
{
    size_t nc = L->nc, ne = 0;
    for (size_t j = 0; j < nc; j++)
        for (size_t i = 0; i < j; i++)
            ne += L->Kcc[i + j * nc] != 0.0 || L->Mcc[i + j * nc] != 0.0;
    size_t *start = calloc(nc + 1, sizeof *start);
    size_t *adj = malloc((2 * ne + 1) * sizeof *adj);
    size_t *fill = malloc((nc + 1) * sizeof *fill);
    size_t *inv = malloc((nc + 1) * sizeof *inv);
    L->perm = malloc((nc + 1) * sizeof *L->perm);
    int bad = !start || !adj || !fill || !inv || !L->perm;
    if (!bad) {
        for (size_t j = 0; j < nc; j++)
            for (size_t i = 0; i < j; i++)
                if (L->Kcc[i + j * nc] != 0.0 || L->Mcc[i + j * nc] != 0.0)
                    start[i + 1]++, start[j + 1]++;
        for (size_t i = 0; i < nc; i++)
            start[i + 1] += start[i];
        memcpy(fill, start, nc * sizeof *fill);
        for (size_t j = 0; j < nc; j++)
            for (size_t i = 0; i < j; i++)
                if (L->Kcc[i + j * nc] != 0.0 || L->Mcc[i + j * nc] != 0.0)
                    adj[fill[i]++] = j, adj[fill[j]++] = i;
        size_t *order = L->perm, head = 0, tail = 0;
        for (size_t i = 0; i < nc; i++)
            inv[i] = nc; /* not placed */
        while (tail < nc) {
            size_t root = nc; /* an unplaced DOF of least degree */
            for (size_t i = 0; i < nc; i++)
                if (inv[i] == nc && (root == nc || start[i + 1] - start[i] <
                                                       start[root + 1] - start[root]))
                    root = i;
            inv[root] = tail, order[tail++] = root;
            while (head < tail) {
                size_t v = order[head++], first = tail;
                for (size_t e = start[v]; e < start[v + 1]; e++)
                    if (inv[adj[e]] == nc)
                        inv[adj[e]] = tail, order[tail++] = adj[e];
                for (size_t a = first + 1; a < tail; a++) /* by degree */
                    for (size_t b = a; b > first; b--) {
                        size_t x = order[b - 1], y = order[b];
                        if (start[x + 1] - start[x] <= start[y + 1] - start[y])
                            break;
                        order[b - 1] = y, order[b] = x;
                    }
                for (size_t a = first; a < tail; a++)
                    inv[order[a]] = a;
            }
        }
        for (size_t a = 0; a < nc / 2; a++) { /* reversed */
            size_t x = order[a];
            order[a] = order[nc - 1 - a], order[nc - 1 - a] = x;
        }
        for (size_t a = 0; a < nc; a++)
            inv[order[a]] = a;
        L->kd = 0;
        for (size_t v = 0; v < nc; v++)
            for (size_t e = start[v]; e < start[v + 1]; e++) {
                size_t d = inv[v] > inv[adj[e]] ? inv[v] - inv[adj[e]]
                                                : inv[adj[e]] - inv[v];
                L->kd = d > L->kd ? d : L->kd;
            }
    }
    free(start), free(adj), free(fill), free(inv);
    return bad;
}

/* The band Cholesky factor of A_cc = K_cc − s M_cc in the band order
 * (dpbtrf), and Z = A_cc⁻¹ P, G = Pᵀ Z from it.  1 when A_cc is not
 * positive definite (the dense path is then used) or on no memory. */
static int band_make(const st_lanczos *L, double s, shift_block *b)
{
    size_t nc = L->nc, np = L->np, kd = L->kd, ld = kd + 1;
    double *AB = calloc(ld * nc + 1, sizeof *AB);
    double *Zp = calloc(nc * np + 1, sizeof *Zp);
    double *G = malloc((np * np + 1) * sizeof *G);
    double *Z = malloc((nc * np + 1) * sizeof *Z);
    int bad = !AB || !Zp || !G || !Z;
    for (size_t j = 0; !bad && j < nc; j++)
        for (size_t i = j > kd ? j - kd : 0; i <= j; i++) {
            size_t a = L->perm[i], c = L->perm[j];
            AB[(kd + i - j) + j * ld] = upper(L->Kcc, nc, a, c) -
                                        s * upper(L->Mcc, nc, a, c);
        }
    if (!bad)
        bad = LAPACKE_dpbtrf(LAPACK_COL_MAJOR, 'U', (lapack_int)nc,
                             (lapack_int)kd, AB, (lapack_int)ld) != 0;
    if (!bad) {
        size_t *inv = malloc((nc + 1) * sizeof *inv);
        if (!(bad = !inv)) {
            for (size_t k = 0; k < nc; k++)
                inv[L->perm[k]] = k;
            for (size_t a = 0; a < np; a++)
                Zp[inv[L->P[a]] + a * nc] = 1.0;
            bad = np > 0 &&
                  LAPACKE_dpbtrs(LAPACK_COL_MAJOR, 'U', (lapack_int)nc,
                                 (lapack_int)kd, (lapack_int)np, AB,
                                 (lapack_int)ld, Zp, (lapack_int)nc) != 0;
            for (size_t a = 0; !bad && a < np; a++)
                for (size_t k = 0; k < nc; k++)
                    Z[L->perm[k] + a * nc] = Zp[k + a * nc];
            for (size_t a = 0; !bad && a < np; a++)
                for (size_t c = 0; c < np; c++)
                    G[a + c * np] = 0.5 * (Z[L->P[a] + c * nc] +
                                           Z[L->P[c] + a * nc]);
            free(inv);
        }
    }
    free(Zp);
    if (bad) {
        free(AB), free(G), free(Z);
        return 1;
    }
    b->s = s, b->AB = AB, b->G = G, b->Z = Z;
    return 0;
}

/* The kept parts of one shift: A_cc = K_cc − s M_cc, LDLᵀ, ν, G (and with
 * want_inv A_cc⁻¹, Z).  1 on a singular block or no memory. */
static int shift_make(const st_lanczos *L, double s, int want_inv,
                      shift_block *b)
{
    size_t nc = L->nc, np = L->np;
    lapack_int lc = (lapack_int)nc;
    double *F = malloc((nc * nc + 1) * sizeof *F);
    lapack_int *ipiv = malloc((nc + 1) * sizeof *ipiv);
    double *Zs = malloc((nc * np + 1) * sizeof *Zs);
    b->G = malloc((np * np + 1) * sizeof *b->G);
    b->s = s;
    int bad = !F || !ipiv || !Zs || !b->G, zero = 0;
    if (!bad) {
        for (size_t i = 0; i < nc * nc; i++)
            F[i] = L->Kcc[i] - s * L->Mcc[i];
        bad = LAPACKE_dsytrf(LAPACK_COL_MAJOR, 'U', lc, F, lc, ipiv) != 0;
    }
    if (!bad) {
        b->neg = ldl_negatives(nc, F, ipiv, &zero);
        bad = zero;
    }
    if (!bad) {
        memset(Zs, 0, nc * np * sizeof *Zs);
        for (size_t a = 0; a < np; a++)
            Zs[L->P[a] + a * nc] = 1.0;
        bad = LAPACKE_dsytrs(LAPACK_COL_MAJOR, 'U', lc, (lapack_int)np, F, lc,
                             ipiv, Zs, lc) != 0;
    }
    if (!bad) {
        for (size_t a = 0; a < np; a++)
            for (size_t c = 0; c < np; c++)
                b->G[a + c * np] = 0.5 * (Zs[L->P[a] + c * nc] +
                                          Zs[L->P[c] + a * nc]);
    }
    if (!bad && want_inv) {
        bad = LAPACKE_dsytri(LAPACK_COL_MAJOR, 'U', lc, F, lc, ipiv) != 0;
        if (!bad) {
            b->Ainv = F, F = NULL;
            b->Z = Zs, Zs = NULL;
        }
    }
    free(F), free(ipiv), free(Zs);
    return bad;
}

static int block_equal(size_t n, size_t nc, const double *A, const double *B)
{
    for (size_t j = 0; j < nc; j++)
        if (memcmp(A + j * n, B + j * nc, nc * sizeof *A) != 0)
            return 0;
    return 1;
}

/* The kept parts for M, K and the two shifts: reused when the leading
 * blocks, the coupling rows and the shifts are those they were made from,
 * else made afresh.  1 when they cannot be made. */
static int kept_ready(st_lanczos *L, size_t n, size_t nc, const double *M,
                      const double *K, double sigma, double top)
{
    size_t *P = malloc((nc + 1) * sizeof *P);
    if (!P)
        return 1;
    size_t np = coupling_rows(n, nc, K, P);
    if (L->n == n && L->nc == nc && L->np == np && L->op.s == sigma &&
        L->top.s == top && memcmp(P, L->P, np * sizeof *P) == 0 &&
        block_equal(n, nc, M, L->Mcc) && block_equal(n, nc, K, L->Kcc)) {
        free(P);
        L->st.reused++;
        return 0;
    }
    kept_clear(L);
    L->P = P;
    L->Mcc = malloc((nc * nc + 1) * sizeof *L->Mcc);
    L->Kcc = malloc((nc * nc + 1) * sizeof *L->Kcc);
    if (!L->Mcc || !L->Kcc) {
        kept_clear(L);
        return 1;
    }
    for (size_t j = 0; j < nc; j++) {
        memcpy(L->Mcc + j * nc, M + j * n, nc * sizeof *M);
        memcpy(L->Kcc + j * nc, K + j * n, nc * sizeof *K);
    }
    L->n = n, L->nc = nc, L->np = np;
    if (band_order(L) || sparse_add(&L->Kc, L->Kcc, nc, 0, nc) ||
        sparse_add(&L->Mc, L->Mcc, nc, 0, nc)) {
        kept_clear(L);
        return 1;
    }
    /* the operator's shift by the band factor where A_cc(σ) is positive
     * definite and banded (σ below the rail-on-pad modes), else dense */
    int banded = 4 * L->kd < nc && band_make(L, sigma, &L->op) == 0;
    L->st.band = banded ? L->kd : 0;
    if ((!banded && shift_make(L, sigma, 1, &L->op)) ||
        shift_make(L, top, 0, &L->top)) {
        kept_clear(L);
        return 1;
    }
    return 0;
}

/* ----------------------------------------------- one design's operator */

typedef struct {
    size_t n, nc, nt, np, p;
    const size_t *P;
    const shift_block *sb;
    double *E;       /* np × nt: K[P, t] */
    double *S;       /* nt × nt: LDLᵀ of S at the operator's shift */
    lapack_int *ipiv;
    const size_t *perm; /* the band order, and its half-bandwidth */
    size_t kd;
    double *Y, *YB, *YP, *EX; /* scratch: nc × p (2), np × p (2) */
} op_ctx;

/* S = K_tt − s M_tt − Eᵀ G E into S (full), its LDLᵀ; *neg its ν. */
static int schur(const op_ctx *o, const double *M, const double *K,
                 const shift_block *b, double *S, lapack_int *ipiv,
                 size_t *neg)
{
    size_t n = o->n, nc = o->nc, nt = o->nt, np = o->np;
    double *GE = malloc((np * nt + 1) * sizeof *GE);
    if (!GE)
        return 1;
    for (size_t j = 0; j < nt; j++)
        for (size_t i = 0; i < nt; i++) {
            size_t a = nc + (i < j ? i : j), c = nc + (i < j ? j : i);
            S[i + j * nt] = K[a + c * n] - (i == j ? b->s * M[a + a * n] : 0.0);
        }
    if (np > 0) {
        cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, (int)np,
                    (int)nt, (int)np, 1.0, b->G, (int)np, o->E, (int)np, 0.0,
                    GE, (int)np);
        cblas_dgemm(CblasColMajor, CblasTrans, CblasNoTrans, (int)nt, (int)nt,
                    (int)np, -1.0, o->E, (int)np, GE, (int)np, 1.0, S,
                    (int)nt);
    }
    free(GE);
    int zero = 0;
    if (LAPACKE_dsytrf(LAPACK_COL_MAJOR, 'U', (lapack_int)nt, S,
                       (lapack_int)nt, ipiv) != 0)
        return 1;
    *neg = ldl_negatives(nt, S, ipiv, &zero);
    return zero;
}

/* W = (K − σM)⁻¹ B for p columns (ld n). */
static int op_solve(const op_ctx *o, const double *B, double *W)
{
    size_t n = o->n, nc = o->nc, nt = o->nt, np = o->np, p = o->p;
    int in = (int)n, ic = (int)nc;
    if (o->sb->AB) { /* y = A_cc⁻¹ b_c through the band order */
        for (size_t r = 0; r < p; r++)
            for (size_t k = 0; k < nc; k++)
                o->YB[k + r * nc] = B[o->perm[k] + r * n];
        if (LAPACKE_dpbtrs(LAPACK_COL_MAJOR, 'U', (lapack_int)nc,
                           (lapack_int)o->kd, (lapack_int)p, o->sb->AB,
                           (lapack_int)(o->kd + 1), o->YB,
                           (lapack_int)nc) != 0)
            return 1;
        for (size_t r = 0; r < p; r++)
            for (size_t k = 0; k < nc; k++)
                o->Y[o->perm[k] + r * nc] = o->YB[k + r * nc];
    } else {
        cblas_dsymm(CblasColMajor, CblasLeft, CblasUpper, ic, (int)p, 1.0,
                    o->sb->Ainv, ic, B, in, 0.0, o->Y, ic);
    }
    for (size_t r = 0; r < p; r++) {
        for (size_t a = 0; a < np; a++)
            o->YP[a + r * np] = o->Y[o->P[a] + r * nc];
        memcpy(W + nc + r * n, B + nc + r * n, nt * sizeof *W);
    }
    if (np > 0)
        cblas_dgemm(CblasColMajor, CblasTrans, CblasNoTrans, (int)nt, (int)p,
                    (int)np, -1.0, o->E, (int)np, o->YP, (int)np, 1.0, W + nc,
                    in);
    if (nt > 0 && LAPACKE_dsytrs(LAPACK_COL_MAJOR, 'U', (lapack_int)nt,
                                 (lapack_int)p, o->S, (lapack_int)nt, o->ipiv,
                                 W + nc, (lapack_int)n) != 0)
        return 1;
    if (np > 0) {
        cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, (int)np, (int)p,
                    (int)nt, 1.0, o->E, (int)np, W + nc, in, 0.0, o->EX,
                    (int)np);
        cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, ic, (int)p,
                    (int)np, -1.0, o->sb->Z, ic, o->EX, (int)np, 1.0, o->Y,
                    ic);
    }
    for (size_t r = 0; r < p; r++)
        memcpy(W + r * n, o->Y + r * nc, nc * sizeof *W);
    return 0;
}

/* ------------------------------------------------------- the iteration */

/* A fixed start block: the same numbers for every design and thread. */
static void start_block(size_t n, size_t p, double *V)
{
    unsigned long long x = 0x9E3779B97F4A7C15ull;
    for (size_t i = 0; i < n * p; i++) {
        x ^= x << 13, x ^= x >> 7, x ^= x << 17;
        V[i] = (double)(x >> 11) / 9007199254740992.0 - 0.5;
    }
}

/* W ← W R⁻¹, MW ← MW R⁻¹ with RᵀR = Wᵀ M W (p columns, ld n), twice; R
 * (p × p, the product of both factors) out.  1 on a rank-deficient block. */
static int chol_qr(size_t n, size_t p, double *W, double *MW, double *R)
{
    double G[ST_LANCZOS_MAX_BLOCK * ST_LANCZOS_MAX_BLOCK];
    double R1[ST_LANCZOS_MAX_BLOCK * ST_LANCZOS_MAX_BLOCK];
    int in = (int)n, ip = (int)p;
    for (int pass = 0; pass < 2; pass++) {
        cblas_dgemm(CblasColMajor, CblasTrans, CblasNoTrans, ip, ip, in, 1.0,
                    W, in, MW, in, 0.0, G, ip);
        if (LAPACKE_dpotrf(LAPACK_COL_MAJOR, 'U', ip, G, ip) != 0)
            return 1;
        for (size_t j = 0; j < p; j++)
            for (size_t i = j + 1; i < p; i++)
                G[i + j * p] = 0.0;
        cblas_dtrsm(CblasColMajor, CblasRight, CblasUpper, CblasNoTrans,
                    CblasNonUnit, in, ip, 1.0, G, ip, W, in);
        cblas_dtrsm(CblasColMajor, CblasRight, CblasUpper, CblasNoTrans,
                    CblasNonUnit, in, ip, 1.0, G, ip, MW, in);
        if (pass == 0) {
            memcpy(R1, G, p * p * sizeof *G);
        } else { /* R = G R1 */
            cblas_dtrmm(CblasColMajor, CblasLeft, CblasUpper, CblasNoTrans,
                        CblasNonUnit, ip, ip, 1.0, G, ip, R1, ip);
            memcpy(R, R1, p * p * sizeof *R);
        }
    }
    return 0;
}

/* The Ritz pairs of the k × k projection T (ld ldt): θ in th, vectors in
 * Yv (k × k), and the residual bound of each, ‖R y_last‖ into res. */
static int ritz(size_t k, size_t p, const double *T, size_t ldt,
                const double *R, double *th, double *Yv, double *res,
                double *work)
{
    for (size_t j = 0; j < k; j++)
        for (size_t i = 0; i <= j; i++)
            work[i + j * k] = 0.5 * (T[i + j * ldt] + T[j + i * ldt]);
    lapack_int nf = 0, *isuppz = malloc(2 * (k + 1) * sizeof *isuppz);
    if (!isuppz)
        return 1;
    lapack_int info = LAPACKE_dsyevr(LAPACK_COL_MAJOR, 'V', 'A', 'U',
                                     (lapack_int)k, work, (lapack_int)k, 0.0,
                                     0.0, 0, 0, 0.0, &nf, th, Yv,
                                     (lapack_int)k, isuppz);
    free(isuppz);
    if (info != 0 || (size_t)nf != k)
        return 1;
    for (size_t r = 0; r < k; r++) {
        double s2 = 0.0;
        for (size_t i = 0; i < p; i++) { /* R upper triangular */
            double acc = 0.0;
            for (size_t l = i; l < p; l++)
                acc += R[i + l * p] * Yv[(k - p + l) + r * k];
            s2 += acc * acc;
        }
        res[r] = sqrt(s2);
    }
    return 0;
}

/* The scratch of one solve. */
typedef struct {
    double *V, *MV, *T, *th, *Yv, *res, *work, *H;
    double *X0, *MX0, *KX0, *Ks, *Ms;
    double *S, *St;
    lapack_int *ipiv, *ipt;
    sym_sparse Mt, Kt; /* the nonzeros of M's and K's tail columns */
    const sym_sparse *Mc, *Kc; /* and of their leading blocks (kept) */
} scratch;

static void scratch_free(scratch *w, op_ctx *o)
{
    free(w->V), free(w->MV), free(w->T), free(w->th), free(w->Yv);
    free(w->res), free(w->work), free(w->H), free(w->X0), free(w->MX0);
    free(w->KX0), free(w->Ks), free(w->Ms), free(w->S), free(w->St);
    free(w->ipiv), free(w->ipt);
    sparse_free(&w->Mt), sparse_free(&w->Kt);
    free(o->E), free(o->Y), free(o->YB), free(o->YP), free(o->EX);
}

/* Whether Ritz value θ gives a wanted λ = σ + 1/θ in (0, top]. */
static int wanted(double th, double sigma, double top)
{
    if (th == 0.0)
        return 0;
    double lam = sigma + 1.0 / th;
    return lam > 0.0 && lam <= top;
}

/* Rayleigh–Ritz on (K, M) in the span X0 = V Y_sel (m columns), the
 * checks, and the result into w2, X.  1 when a check fails. */
static int refine(st_lanczos *L, size_t n, size_t k, size_t m, double top,
                  scratch *w, const size_t *sel, double *w2, double *X)
{
    int in = (int)n, ik = (int)k, im = (int)m;
    for (size_t r = 0; r < m; r++)
        memcpy(w->H + r * k, w->Yv + sel[r] * k, k * sizeof *w->H);
    cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, in, im, ik, 1.0,
                w->V, in, w->H, ik, 0.0, w->X0, in);
    cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, in, im, ik, 1.0,
                w->MV, in, w->H, ik, 0.0, w->MX0, in);
    sparse_times(w->Kc, &w->Kt, n, m, w->X0, w->KX0);
    cblas_dgemm(CblasColMajor, CblasTrans, CblasNoTrans, im, im, in, 1.0,
                w->X0, in, w->KX0, in, 0.0, w->Ks, im);
    cblas_dgemm(CblasColMajor, CblasTrans, CblasNoTrans, im, im, in, 1.0,
                w->X0, in, w->MX0, in, 0.0, w->Ms, im);
    double *lam = w->th; /* θ no longer needed */
    if (LAPACKE_dsygv(LAPACK_COL_MAJOR, 1, 'V', 'U', (lapack_int)m, w->Ks,
                      (lapack_int)m, w->Ms, (lapack_int)m, lam) != 0) {
        L->st.why = "the small Rayleigh-Ritz pencil (dsygv) failed";
        return 1;
    }
    double *KX = w->MV, *MX = w->V; /* the basis is no longer needed */
    cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, in, im, im, 1.0,
                w->X0, in, w->Ks, im, 0.0, X, in);
    cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, in, im, im, 1.0,
                w->KX0, in, w->Ks, im, 0.0, KX, in);
    cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, in, im, im, 1.0,
                w->MX0, in, w->Ks, im, 0.0, MX, in);
    double nk = 0.0, nm = 0.0;
    nk = sqrt(sparse_norm2(w->Kc) + sparse_norm2(&w->Kt));
    nm = sqrt(sparse_norm2(w->Mc) + sparse_norm2(&w->Mt));
    double back = 0.0, rel = 0.0, orth = 0.0;
    size_t below = 0;
    for (size_t r = 0; r < m; r++) {
        double rr = 0.0, xx = 0.0, mm = 0.0;
        for (size_t i = 0; i < n; i++) {
            double d = KX[i + r * n] - lam[r] * MX[i + r * n];
            rr += d * d;
            xx += X[i + r * n] * X[i + r * n];
            mm += MX[i + r * n] * MX[i + r * n];
        }
        back = fmax(back, sqrt(rr) / ((nk + fabs(lam[r]) * nm) * sqrt(xx)));
        rel = fmax(rel, sqrt(rr) / (fabs(lam[r]) * sqrt(mm)));
        below += lam[r] <= top;
    }
    cblas_dgemm(CblasColMajor, CblasTrans, CblasNoTrans, im, im, in, 1.0, X,
                in, MX, in, 0.0, w->Ms, im);
    for (size_t j = 0; j < m; j++)
        for (size_t i = 0; i < m; i++)
            orth = fmax(orth, fabs(w->Ms[i + j * m] - (i == j ? 1.0 : 0.0)));
    L->st.backward = back, L->st.relative = rel, L->st.orth = orth;
    if (below != m) {
        L->st.why = "a refined Ritz value left the range";
        return 1;
    }
    if (!(back <= L->o.check_backward) || !(rel <= L->o.check_relative)) {
        L->st.why = "a residual |K x - lambda M x| above its bound";
        return 1;
    }
    if (!(orth <= L->o.check_orth)) {
        L->st.why = "the vectors are not M-orthonormal";
        return 1;
    }
    memcpy(w2, lam, m * sizeof *w2);
    return 0;
}

/* The iteration on a ready operator: 1 when not converged or broken. */
static int iterate(st_lanczos *L, const op_ctx *o, size_t m_want, double top,
                   size_t kmax, scratch *w, size_t *sel, double *w2,
                   double *X)
{
    size_t n = o->n, p = o->p, ldt = kmax + p;
    double sigma = o->sb->s;
    int in = (int)n, ip = (int)p;
    double R[ST_LANCZOS_MAX_BLOCK * ST_LANCZOS_MAX_BLOCK];
    start_block(n, p, w->V);
    sparse_times(w->Mc, &w->Mt, n, p, w->V, w->MV);
    if (chol_qr(n, p, w->V, w->MV, R)) {
        L->st.why = "the start block is rank deficient";
        return 1;
    }
    /* the Ritz pairs are checked from a basis of 3.5 m on (converged at
     * about 4 m: docs/MODES.md), every second block */
    size_t first_check = 7 * m_want / 2 > p ? 7 * m_want / 2 : p, checks = 0;
    for (size_t j = 0; (j + 1) * p <= kmax; j++) {
        size_t k = (j + 1) * p;
        double *W = w->V + k * n, *MW = w->MV + k * n;
        if (op_solve(o, w->MV + j * p * n, W)) {
            L->st.why = "the operator's solve failed";
            return 1;
        }
        for (int pass = 0; pass < 2; pass++) {
            cblas_dgemm(CblasColMajor, CblasTrans, CblasNoTrans, (int)k, ip,
                        in, 1.0, w->MV, in, W, in, 0.0, w->H, (int)k);
            cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, in, ip,
                        (int)k, -1.0, w->V, in, w->H, (int)k, 1.0, W, in);
            for (size_t c = 0; c < p; c++)
                for (size_t i = 0; i < k; i++)
                    w->T[i + (j * p + c) * ldt] += w->H[i + c * k];
        }
        sparse_times(w->Mc, &w->Mt, n, p, W, MW);
        if (chol_qr(n, p, W, MW, R)) {
            L->st.why = "a Lanczos block broke down (rank deficient)";
            return 1;
        }
        for (size_t c = 0; c < p; c++)
            for (size_t i = 0; i < p; i++)
                w->T[(k + i) + (j * p + c) * ldt] = R[i + c * p];
        L->st.blocks = j + 1, L->st.basis = k;
        int last = (j + 2) * p > kmax;
        if (k < first_check || (!last && (checks++ % 2) != 0))
            continue;
        if (ritz(k, p, w->T, ldt, R, w->th, w->Yv, w->res, w->work)) {
            L->st.why = "the projection's eigen-solve failed";
            return 1;
        }
        size_t cand = 0, conv = 0;
        for (size_t r = 0; r < k; r++)
            if (wanted(w->th[r], sigma, top)) {
                conv += w->res[r] <= L->o.tol * fabs(w->th[r]);
                if (cand < m_want)
                    sel[cand] = r;
                cand++;
            }
        if (cand == m_want && conv == m_want)
            return refine(L, n, k, m_want, top, w, sel, w2, X);
    }
    L->st.why = "not converged within the basis";
    return 1;
}

int st_eig_lanczos(st_lanczos *L, size_t n, const double *M, const double *K,
                   double omega2_max, double *w2, double *X, size_t *m_out)
{
    *m_out = 0;
    L->st.solves++;
    L->st.why = NULL;
    L->st.blocks = L->st.basis = L->st.m_inertia = 0;
    size_t nc = st_eig_lumped_tail(n, M), nt = n - nc, p = L->o.block;
    double sigma = L->o.shift_ratio * omega2_max, top = omega2_max;
    scratch w = {0};
    op_ctx o = {0};
    size_t *sel = NULL;
    int bad = 1;
    if (nc == 0 || nt == 0 || p > ST_LANCZOS_MAX_BLOCK || 2 * p > n ||
        !(omega2_max > 0.0)) {
        L->st.why = "the model has no rail block and bed tail to split";
        goto done;
    }
    if (kept_ready(L, n, nc, M, K, sigma, top)) {
        L->st.why = "the rail block is singular at a shift (or no memory)";
        goto done;
    }
    size_t np = L->np;
    w.Mc = &L->Mc, w.Kc = &L->Kc;
    o = (op_ctx){.n = n, .nc = nc, .nt = nt, .np = np, .p = p, .P = L->P,
                 .sb = &L->op, .perm = L->perm, .kd = L->kd};
    o.E = malloc((np * nt + 1) * sizeof *o.E);
    o.Y = malloc((nc * p + 1) * sizeof *o.Y);
    o.YB = malloc((nc * p + 1) * sizeof *o.YB);
    o.YP = malloc((np * p + 1) * sizeof *o.YP);
    o.EX = malloc((np * p + 1) * sizeof *o.EX);
    w.S = malloc((nt * nt + 1) * sizeof *w.S);
    w.St = malloc((nt * nt + 1) * sizeof *w.St);
    w.ipiv = malloc((nt + 1) * sizeof *w.ipiv);
    w.ipt = malloc((nt + 1) * sizeof *w.ipt);
    if (!o.E || !o.Y || !o.YB || !o.YP || !o.EX || !w.S || !w.St || !w.ipiv || !w.ipt ||
        sparse_add(&w.Mt, M, n, nc, n) || sparse_add(&w.Kt, K, n, nc, n)) {
        L->st.why = "out of memory";
        goto done;
    }
    for (size_t j = 0; j < nt; j++)
        for (size_t a = 0; a < np; a++)
            o.E[a + j * np] = K[L->P[a] + (nc + j) * n];
    size_t neg_op = 0, neg_top = 0;
    if (schur(&o, M, K, &L->op, w.S, w.ipiv, &neg_op) ||
        schur(&o, M, K, &L->top, w.St, w.ipt, &neg_top)) {
        L->st.why = "a Schur complement is singular";
        goto done;
    }
    o.S = w.S, o.ipiv = w.ipiv;
    size_t m_want = L->top.neg + neg_top;
    L->st.m_inertia = m_want;
    if (m_want == 0) {
        bad = 0;
        goto done;
    }
    size_t kmax = L->o.max_basis ? L->o.max_basis
                                 : 4 * m_want + 6 * p;
    kmax = kmax / p * p;
    if (kmax + p > n)
        kmax = (n - p) / p * p;
    if (kmax < m_want || 4 * m_want > n) {
        L->st.why = kmax < m_want ? "the basis is smaller than the modes wanted"
                                  : "too many modes wanted for a Krylov basis";
        goto done;
    }
    size_t ldt = kmax + p;
    w.V = malloc(n * ldt * sizeof *w.V);
    w.MV = malloc(n * ldt * sizeof *w.MV);
    w.T = calloc(ldt * ldt, sizeof *w.T);
    w.th = malloc(ldt * sizeof *w.th);
    w.Yv = malloc(ldt * ldt * sizeof *w.Yv);
    w.res = malloc(ldt * sizeof *w.res);
    w.work = malloc(ldt * ldt * sizeof *w.work);
    w.H = malloc(ldt * (m_want > p ? m_want : p) * sizeof *w.H);
    w.X0 = malloc(n * m_want * sizeof *w.X0);
    w.MX0 = malloc(n * m_want * sizeof *w.MX0);
    w.KX0 = malloc(n * m_want * sizeof *w.KX0);
    w.Ks = malloc(m_want * m_want * sizeof *w.Ks);
    w.Ms = malloc(m_want * m_want * sizeof *w.Ms);
    sel = malloc(m_want * sizeof *sel);
    if (!w.V || !w.MV || !w.T || !w.th || !w.Yv || !w.res || !w.work ||
        !w.H || !w.X0 || !w.MX0 || !w.KX0 || !w.Ks || !w.Ms || !sel) {
        L->st.why = "out of memory";
        goto done;
    }
    bad = iterate(L, &o, m_want, top, kmax, &w, sel, w2, X);
    if (!bad)
        *m_out = m_want;
done:
    if (bad)
        L->st.fallbacks++;
    scratch_free(&w, &o);
    free(sel);
    return !bad;
}
