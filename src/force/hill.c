/* src/force/hill.c — the Hill systems' linear solve (docs/MOVING.md,
 * "Session 9: the Hill systems by GMRES").
 *
 * A Hill system (moving.c) couples the nh harmonics of nw wheels: its
 * diagonal blocks a_0(Ω_n) + A_W(Ω_n) + 1/k_c dominate, the off-diagonal
 * ones a_{n−n'} are the fastener and slab modulation.  With one right-hand
 * side a Krylov solve preconditioned by the diagonal blocks needs a few
 * matrix-vector products where the LU needs (8/3) S³ flops.  GMRES is
 * restarted from the true residual (computed in double, so each cycle is
 * a step of iterative refinement) until the backward-error test of
 * LAPACK's zcgesv holds; a system it cannot settle within the cap goes to
 * the single-precision LU refined in double of before, then to zgesv, so
 * every answer passes the same test (or is zgesv's).  Each system is
 * solved alone, in a fixed order of operations: the result does not
 * depend on the threads. */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cblas.h>

#include "hill.h"
#include "st_impl.h"

void st_hill_ws_free(st_hill_ws *h)
{
    free(h->H), free(h->rhs), free(h->r), free(h->dlu), free(h->V);
    free(h->R), free(h->g), free(h->sn), free(h->w), free(h->w2), free(h->hc);
    free(h->cs), free(h->dpiv), free(h->Hs), free(h->rs), free(h->piv);
    memset(h, 0, sizeof *h);
}

/* Harmonics in class r of period p: r, r + p, … below nh. */
static size_t class_size(size_t nh, size_t p, size_t r)
{
    return r < nh ? (nh - 1 - r) / p + 1 : 0;
}

int st_hill_ws_alloc(st_hill_ws *h, size_t nw, size_t nh, size_t period,
                     st_error *err)
{
    memset(h, 0, sizeof *h);
    size_t S = nw * nh, k = ST_HILL_ITER_MAX;
    size_t p = period >= 1 && period < nh ? period : nh, nf = 0;
    for (size_t r = 0; r < p; r++)
        nf += class_size(nh, p, r) * nw * class_size(nh, p, r) * nw;
    h->nw = nw, h->nh = nh, h->S = S, h->p = p, h->kmax = (int)k;
    h->H = malloc(S * S * sizeof *h->H);
    h->rhs = malloc(S * sizeof *h->rhs);
    h->r = malloc(S * sizeof *h->r);
    h->dlu = malloc(nf * sizeof *h->dlu);
    h->V = malloc(S * (k + 1) * sizeof *h->V);
    h->R = malloc((k + 1) * k * sizeof *h->R);
    h->g = malloc((k + 1) * sizeof *h->g);
    h->sn = malloc(k * sizeof *h->sn);
    h->w = malloc(S * sizeof *h->w);
    h->w2 = malloc(S * sizeof *h->w2);
    h->hc = malloc(2 * (k + 1) * sizeof *h->hc);
    h->cs = malloc(k * sizeof *h->cs);
    h->dpiv = malloc(S * sizeof *h->dpiv);
    h->Hs = malloc(S * S * sizeof *h->Hs);
    h->rs = malloc(S * sizeof *h->rs);
    h->piv = malloc(S * sizeof *h->piv);
    if (!h->H || !h->rhs || !h->r || !h->dlu || !h->V || !h->R || !h->g ||
        !h->sn || !h->w || !h->w2 || !h->hc || !h->cs || !h->dpiv || !h->Hs ||
        !h->rs || !h->piv) {
        st_hill_ws_free(h);
        ST_ERROR(err, ST_ENOMEM, "moving formulation: out of memory");
    }
    return ST_OK;
}

static double norm1_max(const double complex *v, size_t n)
{
    double s = 0.0;
    for (size_t i = 0; i < n; i++)
        s = fmax(s, fabs(creal(v[i])) + fabs(cimag(v[i])));
    return s;
}

/* Refinement steps of the single-precision solve before it gives up and
 * factorises in double. */
#define HILL_REFINE_MAX 6

lapack_int st_hill_mixed(st_hill_ws *h, double anrm, double complex *x,
                         int *used_zgesv)
{
    size_t S = h->S;
    lapack_int n = (lapack_int)S;
    *used_zgesv = 0;
    for (size_t q = 0; q < S * S; q++)
        h->Hs[q] = (float complex)h->H[q];
    int ok = LAPACKE_cgetrf_work(LAPACK_COL_MAJOR, n, n, h->Hs, n, h->piv) == 0;
    memset(x, 0, S * sizeof *x);
    memcpy(h->r, h->rhs, S * sizeof *h->r);
    double tol = sqrt((double)S) * DBL_EPSILON * anrm;
    const double complex one = 1.0, mone = -1.0;
    for (int it = 0; ok && it < HILL_REFINE_MAX; it++) {
        for (size_t i = 0; i < S; i++)
            h->rs[i] = (float complex)h->r[i];
        if (LAPACKE_cgetrs_work(LAPACK_COL_MAJOR, 'N', n, 1, h->Hs, n, h->piv,
                                h->rs, n) != 0)
            break;
        for (size_t i = 0; i < S; i++)
            x[i] += (double complex)h->rs[i];
        memcpy(h->r, h->rhs, S * sizeof *h->r);
        cblas_zgemv(CblasColMajor, CblasNoTrans, n, n, &mone, h->H, n, x, 1,
                    &one, h->r, 1);
        if (!isfinite(norm1_max(x, S)))
            break;
        if (norm1_max(h->r, S) <= tol * norm1_max(x, S))
            return 0;
    }
    *used_zgesv = 1;
    memcpy(x, h->rhs, S * sizeof *x);
    return LAPACKE_zgesv_work(LAPACK_COL_MAJOR, n, 1, h->H, n, h->piv, x, n);
}

/* The preconditioner: for each class r of harmonics n ≡ r mod p, the LU
 * of H restricted to it (its diagonal blocks and the couplings a_{±p},
 * a_{±2p}, … between them).  0 when one is singular. */
static int class_factor(st_hill_ws *h)
{
    size_t nw = h->nw, S = h->S, p = h->p;
    double complex *d = h->dlu;
    int *piv = h->dpiv;
    for (size_t r = 0; r < p; r++) {
        size_t g = class_size(h->nh, p, r), ng = g * nw;
        for (size_t b = 0; b < g; b++)
            for (size_t j = 0; j < nw; j++)
                for (size_t a = 0; a < g; a++)
                    memcpy(d + a * nw + (b * nw + j) * ng,
                           h->H + (r + a * p) * nw + ((r + b * p) * nw + j) * S,
                           nw * sizeof *d);
        if (LAPACKE_zgetrf_work(LAPACK_COL_MAJOR, (lapack_int)ng,
                                (lapack_int)ng, d, (lapack_int)ng, piv) != 0)
            return 0;
        d += ng * ng, piv += ng;
    }
    return 1;
}

/* v ← M⁻¹ v, M the classes' restrictions of H: the row interchanges and
 * two triangular solves per class (BLAS ztrsv; zgetrs on one column goes
 * through OpenBLAS's blocked trsm, several times dearer at this size). */
static void class_apply(const st_hill_ws *h, double complex *v)
{
    size_t nw = h->nw, p = h->p;
    const double complex *d = h->dlu;
    const int *piv = h->dpiv;
    double complex *t = h->w2;
    for (size_t r = 0; r < p; r++) {
        size_t g = class_size(h->nh, p, r), ng = g * nw;
        for (size_t a = 0; a < g; a++)
            memcpy(t + a * nw, v + (r + a * p) * nw, nw * sizeof *t);
        for (size_t i = 0; i < ng; i++) { /* LAPACK's ipiv: 1-based */
            size_t q = (size_t)piv[i] - 1;
            double complex s = t[i];
            t[i] = t[q], t[q] = s;
        }
        cblas_ztrsv(CblasColMajor, CblasLower, CblasNoTrans, CblasUnit,
                    (lapack_int)ng, d, (lapack_int)ng, t, 1);
        cblas_ztrsv(CblasColMajor, CblasUpper, CblasNoTrans, CblasNonUnit,
                    (lapack_int)ng, d, (lapack_int)ng, t, 1);
        for (size_t a = 0; a < g; a++)
            memcpy(v + (r + a * p) * nw, t + a * nw, nw * sizeof *t);
        d += ng * ng, piv += ng;
    }
}

/* One GMRES cycle from the residual h->r (‖r‖₂ = beta > 0), at most
 * steps Krylov steps, stopping when the least-squares residual is below
 * stop; x += M⁻¹ V y.  The steps taken. */
static int gmres_cycle(st_hill_ws *h, double beta, double stop, int steps,
                       double complex *x)
{
    size_t S = h->S, ld = (size_t)h->kmax + 1;
    lapack_int n = (lapack_int)S;
    const double complex one = 1.0, mone = -1.0, zero = 0.0;
    double complex *V = h->V, *R = h->R, *g = h->g, *hc = h->hc;
    double complex *h2 = hc + ld, *z = h->w;
    for (size_t i = 0; i < S; i++)
        V[i] = h->r[i] / beta;
    g[0] = beta;
    int j = 0;
    while (j < steps) {
        double complex *w = V + (size_t)(j + 1) * S;
        memcpy(z, V + (size_t)j * S, S * sizeof *z);
        class_apply(h, z);
        cblas_zgemv(CblasColMajor, CblasNoTrans, n, n, &one, h->H, n, z, 1,
                    &zero, w, 1);
        /* classical Gram–Schmidt, twice */
        lapack_int nj = j + 1;
        cblas_zgemv(CblasColMajor, CblasConjTrans, n, nj, &one, V, n, w, 1,
                    &zero, hc, 1);
        cblas_zgemv(CblasColMajor, CblasNoTrans, n, nj, &mone, V, n, hc, 1,
                    &one, w, 1);
        cblas_zgemv(CblasColMajor, CblasConjTrans, n, nj, &one, V, n, w, 1,
                    &zero, h2, 1);
        cblas_zgemv(CblasColMajor, CblasNoTrans, n, nj, &mone, V, n, h2, 1,
                    &one, w, 1);
        for (int i = 0; i <= j; i++)
            hc[i] += h2[i];
        double hn = cblas_dznrm2(n, w, 1);
        if (hn > 0.0)
            cblas_zdscal(n, 1.0 / hn, w, 1);
        /* the earlier rotations, then the one that zeroes h_{j+1,j} */
        for (int i = 0; i < j; i++) {
            double complex t = h->cs[i] * hc[i] + h->sn[i] * hc[i + 1];
            hc[i + 1] = -conj(h->sn[i]) * hc[i] + h->cs[i] * hc[i + 1];
            hc[i] = t;
        }
        double complex b = hn;
        cblas_zrotg(&hc[j], &b, &h->cs[j], &h->sn[j]);
        g[j + 1] = -conj(h->sn[j]) * g[j];
        g[j] *= h->cs[j];
        memcpy(R + (size_t)j * ld, hc, (size_t)(j + 1) * sizeof *hc);
        j++;
        if (!(cabs(g[j]) > stop) || !(hn > 0.0))
            break;
    }
    /* y = R⁻¹ g, x += M⁻¹ V y */
    cblas_ztrsv(CblasColMajor, CblasUpper, CblasNoTrans, CblasNonUnit, j, R,
                (lapack_int)ld, g, 1);
    cblas_zgemv(CblasColMajor, CblasNoTrans, n, j, &one, V, n, g, 1, &zero, z,
                1);
    class_apply(h, z);
    for (size_t i = 0; i < S; i++)
        x[i] += z[i];
    return j;
}

lapack_int st_hill_solve(st_hill_ws *h, double anrm, int max_iter,
                         double complex *x, st_hill_info *info)
{
    size_t S = h->S;
    lapack_int n = (lapack_int)S;
    double tol = sqrt((double)S) * DBL_EPSILON * anrm;
    const double complex one = 1.0, mone = -1.0;
    int its = 0;
    if (max_iter > h->kmax)
        max_iter = h->kmax;
    if (max_iter > 0 && class_factor(h)) {
        memset(x, 0, S * sizeof *x);
        memcpy(h->r, h->rhs, S * sizeof *h->r);
        /* ‖x‖ before there is an x: the block-diagonal solution's */
        memcpy(h->w, h->rhs, S * sizeof *h->w);
        class_apply(h, h->w);
        double xn = norm1_max(h->w, S);
        for (;;) {
            double rn = norm1_max(h->r, S), xm = norm1_max(x, S);
            if (!isfinite(rn) || !isfinite(xm) || !isfinite(xn))
                break;
            if (rn <= tol * xm) {
                if (info)
                    *info = (st_hill_info){its, ST_HILL_GMRES};
                return 0;
            }
            if (its >= max_iter)
                break;
            if (xm > 0.0)
                xn = xm;
            double beta = cblas_dznrm2(n, h->r, 1);
            /* the least-squares residual is a 2-norm: one step more than
             * the max norm needs, at most, before the test above */
            its += gmres_cycle(h, beta, tol * xn, max_iter - its, x);
            memcpy(h->r, h->rhs, S * sizeof *h->r);
            cblas_zgemv(CblasColMajor, CblasNoTrans, n, n, &mone, h->H, n, x,
                        1, &one, h->r, 1);
        }
    }
    int used_zgesv;
    lapack_int rc = st_hill_mixed(h, anrm, x, &used_zgesv);
    if (info)
        *info = (st_hill_info){its, used_zgesv ? ST_HILL_ZGESV : ST_HILL_MIXED};
    return rc;
}
