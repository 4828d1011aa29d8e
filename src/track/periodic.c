/* src/track/periodic.c — exact receptances of the infinite periodic
 * track (docs/NUMERICS.md).
 *
 * Per frequency and line model:
 *  1. the cell's dynamic stiffness is condensed on its two boundary nodes,
 *     [A B; Bᵀ C] (nd × nd blocks);
 *  2. cyclic reduction joins 1, 2, 4, … 2^k cells:
 *        S = C + A,  A ← A − B S⁻¹ Bᵀ,  C ← C − Bᵀ S⁻¹ B,  B ← −B S⁻¹ B;
 *     B decays like the slowest Bloch wave to the power 2^k, so A and C
 *     converge quadratically to the end stiffnesses of the semi-infinite
 *     chains to the right (Z_R) and to the left (Z_L).  Only condensations of
 *     damped dynamic stiffnesses appear: no transfer matrix, no growing
 *     exponentials;
 *  3. a loaded cell with Z_L and Z_R at its ends is solved for the force;
 *     boundary displacements then travel cell by cell with the decaying
 *     propagators P = −(C + Z_R)⁻¹ Bᵀ (rightwards) and Q = −(A + Z_L)⁻¹ B,
 *     and the response inside a far cell follows from its boundary values.
 * The rail needs some damping (η_r > 0) for the waves to decay. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cblas.h>
#include <lapacke.h>

#include "track_impl.h"

#define CR_TOL 1e-15     /* ‖B‖ ≤ CR_TOL (‖A‖ + ‖C‖) ends the reduction */
#define CR_MAX_STEPS 64  /* 2^64 cells: beyond it the waves do not decay */

static st_rec_ws *ws_alloc(const st_track *t, size_t max_points,
                           size_t n_anti)
{
    if (max_points < 1)
        return NULL;
    st_rec_ws *ws = calloc(1, sizeof *ws);
    if (!ws)
        return NULL;
    ws->max_points = max_points;
    ws->prep_f = -1.0;
    ws->nf = t->nf;
    size_t nn = t->n_base;
    size_t nd = 4, nk = 2 * (size_t)t->nf;
    ws->cap_dof = nn * nd;
    ws->n_base_seg = t->n_base - 1;
    ws->kseg = malloc(16 * ws->n_base_seg * sizeof *ws->kseg);
    ws->mat = malloc(ws->cap_dof * ws->cap_dof * sizeof *ws->mat);
    ws->rhs = malloc(ws->cap_dof * 2 * nd * sizeof *ws->rhs);
    ws->tmp = malloc(ws->cap_dof * 2 * nd * sizeof *ws->tmp);
    size_t small = (nk * nk > 64 ? nk * nk : 64);
    ws->sm1 = malloc(small * sizeof *ws->sm1);
    ws->sm2 = malloc(small * sizeof *ws->sm2);
    ws->sm3 = malloc(small * sizeof *ws->sm3);
    ws->ipiv = malloc((ws->cap_dof + nk) * sizeof *ws->ipiv);
    ws->node_s = malloc(nn * sizeof *ws->node_s);
    ws->node_f = malloc(nn * sizeof *ws->node_f);
    ws->pts = malloc(2 * max_points * sizeof *ws->pts);
    ws->geo_pt = malloc(2 * max_points * sizeof *ws->geo_pt);
    ws->geo_split = malloc(2 * max_points * sizeof *ws->geo_split);
    ws->geo_base_s = malloc(nn * sizeof *ws->geo_base_s);
    /* the loaded-cell solution of every force of the last evaluation, kept
     * for st_track_power at the same frequency and points */
    ws->u = malloc(ws->cap_dof * max_points * sizeof *ws->u);
    ws->last_pts = malloc(max_points * sizeof *ws->last_pts);
    ws->anti = malloc(n_anti * sizeof *ws->anti);
    ws->n_anti = n_anti;
    ws->cap_cache = 2 * max_points < 4096 ? 2 * max_points : 4096;
    ws->cache = malloc(ws->cap_cache * sizeof *ws->cache);
    ws->cache_key = malloc(2 * ws->cap_cache * sizeof *ws->cache_key);
    ws->cache_ord = malloc(ws->cap_cache * sizeof *ws->cache_ord);
    size_t nm = t->bed ? t->bed->n_modes : 0;
    ws->bedw = malloc((nk * (2 * nm + 2 * nk) + 1) * sizeof *ws->bedw);
    int ok = ws->kseg && ws->mat && ws->rhs && ws->tmp && ws->sm1 &&
             ws->sm2 && ws->sm3 && ws->ipiv && ws->node_s && ws->node_f &&
             ws->pts && ws->u && ws->anti && ws->cache && ws->last_pts &&
             ws->geo_pt && ws->geo_split && ws->geo_base_s &&
             ws->cache_key && ws->cache_ord &&
             ws->bedw;
    for (int l = 0; l < 2 && ok; l++) {
        line_state *ls = &ws->line[l];
        ls->kfs = malloc(nk * nk * sizeof *ls->kfs);
        size_t nt = t->n_base * nd;
        ok = ok && st_interior_alloc(&ls->in, (int)nt, (int)t->n_base) == ST_OK;
        ls->G = malloc(nt * nt * sizeof *ls->G);
        ok = ok && ls->G;
        ls->rb = malloc(2 * nd * nt * sizeof *ls->rb);
        ok = ok && ls->rb;
        ls->X = malloc(nt * 2 * nd * sizeof *ls->X);
        ok = ok && ls->X;
        double complex **blk[7] = {&ls->A, &ls->B, &ls->C, &ls->zl,
                                   &ls->zr, &ls->P, &ls->Q};
        for (int b = 0; b < 7; b++) {
            *blk[b] = malloc(nd * nd * sizeof **blk[b]);
            ok = ok && *blk[b];
        }
        ok = ok && ls->kfs;
    }
    if (!ok) {
        st_rec_ws_free(ws);
        return NULL;
    }
    return ws;
}

st_rec_ws *st_rec_ws_alloc(const st_track *t, size_t max_points)
{
    return ws_alloc(t, max_points, max_points * max_points);
}

st_rec_ws *st_rec_ws_alloc_groups(const st_track *t, size_t n, size_t n_groups)
{
    return ws_alloc(t, n * n_groups, n * n * n_groups);
}

void st_rec_ws_free(st_rec_ws *ws)
{
    if (!ws)
        return;
    for (int l = 0; l < 2; l++) {
        line_state *ls = &ws->line[l];
        free(ls->kfs);
        free(ls->A), free(ls->B), free(ls->C), free(ls->zl), free(ls->zr);
        free(ls->P), free(ls->Q), free(ls->G), free(ls->X);
        st_interior_free(&ls->in);
        free(ls->rb);
    }
    free(ws->kseg), free(ws->mat), free(ws->rhs), free(ws->tmp);
    free(ws->sm1), free(ws->sm2), free(ws->sm3), free(ws->ipiv);
    free(ws->node_s), free(ws->node_f), free(ws->pts), free(ws->u), free(ws->anti);
    free(ws->last_pts);
    free(ws->geo_pt), free(ws->geo_split), free(ws->geo_base_s);
    free(ws->cache), free(ws->cache_key), free(ws->cache_ord);
    free(ws->bedw);
    free(ws);
}

/* ---- small dense helpers (n ≤ 4: loops beat BLAS call overhead) ---- */

void st_small_mm(int n, int m, int k, const double complex *A,
                 const double complex *B, double complex *C)
{ /* C (n×m) = A (n×k) B (k×m) */
    for (int j = 0; j < m; j++)
        for (int i = 0; i < n; i++) {
            double complex s = 0.0;
            for (int q = 0; q < k; q++)
                s += A[i + q * n] * B[q + j * k];
            C[i + j * n] = s;
        }
}

static double nrm(int n, const double complex *A)
{
    double s = 0.0;
    for (int i = 0; i < n * n; i++)
        s = fmax(s, cabs(A[i]));
    return s;
}

static int solve(int n, int nrhs, double complex *M, double complex *X,
                 int *ipiv, st_error *err, const char *what, double omega)
{
    /* n = nd, the DOFs of a boundary (2 or 4): LAPACK's call overhead
     * would dominate such a solve (st_small_zsolve is its elimination) */
    lapack_int info = n <= ST_SMALL_SOLVE_MAX
                          ? st_small_zsolve(n, M, nrhs, X)
                          : LAPACKE_zgesv_work(LAPACK_COL_MAJOR, n, nrhs, M, n,
                                               ipiv, X, n);
    if (info != 0)
        ST_ERROR(err, ST_ESING, "%s singular at %.6g Hz", what,
                 omega / (2.0 * M_PI));
    return ST_OK;
}

/* Condense the cell matrix in ws->mat (nt DOFs; the boundaries are the first
 * and the last nd DOFs) on its boundaries: S (2nd × 2nd, ld 2nd) =
 * D_BB − D_BI D_II⁻¹ D_IB, with D_II factorised into ls->in (substructured,
 * cell_interior.c; densely when ws->dense_cell or when a block of the
 * substructure is singular).  Leaves X = D_II⁻¹ D_IB (ni × 2nd) in ws->rhs:
 * the interior displacements are −X times the boundary displacements.
 * Destroys ws->mat and ws->tmp. */
int st_cell_condense(const st_track *t, st_rec_ws *ws, line_state *ls,
                     double complex *S, double omega, st_error *err)
{
    int nd = ls->nd, nt = (int)t->n_base * nd;
    double complex *D = ws->mat, *X = ws->rhs, *Dbi = ws->tmp;
    int nb = 2 * nd, ni = nt - nb;
    if (!ws->dense_cell && st_interior_factor(&ls->in, t, ls->R, D, S) == ST_OK) {
        st_interior_x(&ls->in, (int)t->n_base, X);
        return ST_OK;
    }
    for (int a = 0; a < nb; a++) {
        int ra = a < nd ? a : nt - nb + a;
        for (int b = 0; b < nb; b++) {
            int cb = b < nd ? b : nt - nb + b;
            S[a + b * nb] = D[ra + cb * nt];
        }
        for (int i = 0; i < ni; i++) {
            Dbi[a + i * nb] = D[ra + (nd + i) * nt];
            X[i + a * ni] = D[(nd + i) + ra * nt];
        }
    }
    if (st_interior_dense(&ls->in, D, nt, nd) != ST_OK ||
        st_interior_solve(&ls->in, X, ni, nb) != ST_OK)
        ST_ERROR(err, ST_ESING, "cell interior singular at %.6g Hz",
                 omega / (2.0 * M_PI));
    for (int b = 0; b < nb; b++)
        for (int a = 0; a < nb; a++) {
            double complex v = 0.0;
            for (int i = 0; i < ni; i++)
                v += Dbi[a + i * nb] * X[i + b * ni];
            S[a + b * nb] -= v;
        }
    return ST_OK;
}

/* Build the base-cell segment stiffnesses, the fastener/bed stiffness, the
 * condensed cell and the semi-infinite chains for one line kind. */
int st_line_prepare(const st_track *t, double omega, line_kind kind,
                    st_rec_ws *ws, line_state *ls, st_error *err)
{
    int R = kind == LINE_FULL ? 2 : 1, nd = 2 * R;
    ls->R = R;
    ls->nd = nd;
    int rc = st_bed_rail_stiffness(t, omega, kind, ls->kfs, ws, err);
    if (rc != ST_OK)
        return rc;
    size_t nn = t->n_base;
    int nt = (int)(nn * (size_t)nd);
    double *s = ws->node_s;
    int *bid = ws->node_f;
    for (size_t i = 0; i < nn; i++) {
        s[i] = t->base_s[i];
        bid[i] = (int)i;
    }
    if ((rc = st_cell_assemble(t, omega, R, ls->kfs, s, bid, nn, ws->kseg,
                               ws->mat, err)) != ST_OK)
        return rc;
    double complex Sbb[64];
    int nb = 2 * nd;
    /* the interior's factors stay in ls->in: the loaded cell is solved
     * through them */
    if ((rc = st_cell_condense(t, ws, ls, Sbb, omega, err)) != ST_OK)
        return rc;
    ls->nt = nt;
    memcpy(ls->X, ws->rhs, (size_t)((nt - nb) * nb) * sizeof *ls->X);
    for (int j = 0; j < nd; j++)
        for (int i = 0; i < nd; i++) {
            ls->A[i + j * nd] = Sbb[i + j * nb];
            ls->B[i + j * nd] = Sbb[i + (nd + j) * nb];
            ls->C[i + j * nd] = Sbb[(nd + i) + (nd + j) * nb];
        }
    /* Cyclic reduction. */
    double complex A[16], B[16], C[16], M[16], Y[32], T1[16];
    memcpy(A, ls->A, sizeof(double complex) * (size_t)(nd * nd));
    memcpy(B, ls->B, sizeof(double complex) * (size_t)(nd * nd));
    memcpy(C, ls->C, sizeof(double complex) * (size_t)(nd * nd));
    int step = 0;
    for (;;) {
        if (nrm(nd, B) <= CR_TOL * (nrm(nd, A) + nrm(nd, C)))
            break;
        if (++step > CR_MAX_STEPS)
            ST_ERROR(err, ST_ENOCONV, "periodic track at %.6g Hz: waves do not "
                     "decay along the track (is the rail loss factor > 0?)",
                     omega / (2.0 * M_PI));
        for (int i = 0; i < nd * nd; i++)
            M[i] = C[i] + A[i];
        for (int j = 0; j < nd; j++)
            for (int i = 0; i < nd; i++) {
                Y[i + j * nd] = B[j + i * nd];           /* Bᵀ */
                Y[i + (nd + j) * nd] = B[i + j * nd];    /* B */
            }
        if ((rc = solve(nd, 2 * nd, M, Y, ws->ipiv, err, "cyclic reduction",
                        omega)) != ST_OK)
            return rc;
        /* Y = [S⁻¹Bᵀ, S⁻¹B] */
        double complex BT[16];
        for (int j = 0; j < nd; j++)
            for (int i = 0; i < nd; i++)
                BT[i + j * nd] = B[j + i * nd];
        st_small_mm(nd, nd, nd, B, Y, T1);
        for (int i = 0; i < nd * nd; i++)
            A[i] -= T1[i];
        st_small_mm(nd, nd, nd, BT, Y + nd * nd, T1);
        for (int i = 0; i < nd * nd; i++)
            C[i] -= T1[i];
        st_small_mm(nd, nd, nd, B, Y + nd * nd, T1);
        for (int i = 0; i < nd * nd; i++)
            B[i] = -T1[i];
    }
    memcpy(ls->zr, A, sizeof(double complex) * (size_t)(nd * nd));
    memcpy(ls->zl, C, sizeof(double complex) * (size_t)(nd * nd));
    /* Propagators P = −(C + Z_R)⁻¹ Bᵀ, Q = −(A + Z_L)⁻¹ B. */
    for (int i = 0; i < nd * nd; i++)
        M[i] = ls->C[i] + ls->zr[i];
    for (int j = 0; j < nd; j++)
        for (int i = 0; i < nd; i++)
            ls->P[i + j * nd] = -ls->B[j + i * nd];
    if ((rc = solve(nd, nd, M, ls->P, ws->ipiv, err, "propagator", omega)))
        return rc;
    for (int i = 0; i < nd * nd; i++) {
        M[i] = ls->A[i] + ls->zl[i];
        ls->Q[i] = -ls->B[i];
    }
    if ((rc = solve(nd, nd, M, ls->Q, ws->ipiv, err, "propagator", omega)))
        return rc;
    /* The loaded cell, the base cell closed by both semi-infinite chains,
     * is solved through its condensed boundary: S + blockdiag(Z_L, Z_R). */
    for (int j = 0; j < nb; j++)
        for (int i = 0; i < nb; i++)
            ls->sz[i + j * nb] = Sbb[i + j * nb];
    for (int j = 0; j < nd; j++)
        for (int i = 0; i < nd; i++) {
            ls->sz[i + j * nb] += ls->zl[i + j * nd];
            ls->sz[(nd + i) + (nd + j) * nb] += ls->zr[i + j * nd];
        }
    lapack_int info = LAPACKE_zgetrf_work(LAPACK_COL_MAJOR, nb, nb, ls->sz, nb,
                                          ls->pz);
    if (info != 0)
        ST_ERROR(err, ST_ESING, "loaded cell singular at %.6g Hz",
                 omega / (2.0 * M_PI));
    ls->have_G = 0; /* the inverse is formed only for many forces */
    return ST_OK;
}

/* Solve the loaded cell for nrhs load columns u (nt × nrhs, overwritten
 * by the displacements) through the condensed boundary:
 *   (S + Z) u_B = f_B − Xᵀ f_I,   u_I = D_II⁻¹ f_I − X u_B
 * (Xᵀ = D_BI D_II⁻¹ by symmetry).  D_II is the interior factorised by the
 * condensation: no second factorisation of the cell. */
static int loaded_solve(line_state *ls, double complex *u, int nrhs,
                        st_error *err)
{
    int nd = ls->nd, nb = 2 * nd, nt = ls->nt, ni = nt - nb;
    double complex *rb = ls->rb;
    for (int c = 0; c < nrhs; c++) {
        double complex *uc = u + (size_t)c * nt, *rc = rb + c * nb;
        for (int b = 0; b < nb; b++)
            rc[b] = b < nd ? uc[b] : uc[nt - nb + b];
        for (int i = 0; i < ni; i++) /* point loads: a few nonzeros */
            if (uc[nd + i] != 0.0)
                for (int b = 0; b < nb; b++)
                    rc[b] -= ls->X[i + b * ni] * uc[nd + i];
    }
    if (st_interior_solve(&ls->in, u + nd, nt, nrhs) != ST_OK ||
        LAPACKE_zgetrs_work(LAPACK_COL_MAJOR, 'N', nb, nrhs, ls->sz, nb,
                            ls->pz, rb, nb) != 0)
        ST_ERROR(err, ST_ESING, "loaded cell solve failed");
    /* u_I −= X u_B, every column at once */
    const double complex one = 1.0, mone = -1.0;
    cblas_zgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, ni, nrhs, nb,
                &mone, ls->X, ni, rb, nb, &one, u + nd, nt);
    for (int c = 0; c < nrhs; c++) {
        double complex *uc = u + (size_t)c * nt;
        const double complex *ub = rb + c * nb;
        for (int b = 0; b < nd; b++) {
            uc[b] = ub[b];
            uc[nt - nd + b] = ub[nd + b];
        }
    }
    return ST_OK;
}

/* The Green's matrix of the loaded cell (its inverse): with many forces a
 * point force (at most eight equivalent nodal loads) and a response (at
 * most four displacements) are a few dot products; with few forces one
 * solve each is cheaper (st_rec_solve_load). */
int st_rec_ensure_G(line_state *ls, st_error *err)
{
    if (ls->have_G)
        return ST_OK;
    int nt = ls->nt;
    memset(ls->G, 0, (size_t)nt * (size_t)nt * sizeof *ls->G);
    for (int i = 0; i < nt; i++)
        ls->G[i + (size_t)i * nt] = 1.0;
    int rc = loaded_solve(ls, ls->G, nt, err);
    if (rc != ST_OK)
        return rc;
    ls->have_G = 1;
    return ST_OK;
}

int st_rec_solve_loads(line_state *ls, sparse_load *L, size_t n,
                       double complex *buf, st_error *err)
{
    size_t nt = (size_t)ls->nt;
    memset(buf, 0, n * nt * sizeof *buf);
    for (size_t j = 0; j < n; j++)
        for (int k = 0; k < L[j].n; k++)
            buf[j * nt + (size_t)L[j].dof[k]] += L[j].c[k];
    for (size_t j = 0; j < n; j += nt) { /* ls->rb holds nt columns */
        size_t nc = n - j < nt ? n - j : nt;
        int rc = loaded_solve(ls, buf + j * nt, (int)nc, err);
        if (rc != ST_OK)
            return rc;
    }
    for (size_t j = 0; j < n; j++)
        L[j].u = buf + j * nt;
    return ST_OK;
}

int st_rec_solve_load(line_state *ls, sparse_load *L, double complex *buf,
                      st_error *err)
{
    return st_rec_solve_loads(ls, L, 1, buf, err);
}
