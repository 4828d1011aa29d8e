/* src/timedomain/td_solve.c — the window's symmetric positive definite
 * systems s_k K + s_c C + s_m M, factored once and solved every step.
 *
 * The band of the window (about half a unit: a unit's bed modes couple to
 * every fastener node of the unit) is mostly rail nodes between fasteners,
 * which couple only to their neighbours.  Those "interior" rail DOFs (I)
 * are condensed out: with the retained DOFs R (fastener nodes, bed modes,
 * the end node),
 *     S = A_RR − A_RI A_II⁻¹ A_IR,
 *     x_R = S⁻¹ (b_R − A_RI A_II⁻¹ b_I),   x_I = A_II⁻¹ (b_I − A_IR x_R).
 * A_II is banded (band 3: the spans' interior chains, which do not couple
 * to one another), S is banded with about half the window's band on
 * about half its equations, both Cholesky-factored once (LAPACKE_dpbtrf);
 * A_RI is a sparse matrix of a few entries a row.  Exact algebra of the
 * same system: only the rounding differs from a band LU of the whole
 * matrix (the refactoring guard of tests/test_timedomain.c). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <lapacke.h>

#include "timedomain_impl.h"

void td_solver_free(td_solver *s)
{
    if (!s)
        return;
    free(s->ii), free(s->ir), free(s->lii), free(s->ls);
    free(s->rp), free(s->rc), free(s->rv), free(s->ip), free(s->ic);
    free(s->iv), free(s->xi), free(s->xr);
    free(s->bs), free(s->bo), free(s->binv);
    memset(s, 0, sizeof *s);
}

void td_csr_free(td_csr *a)
{
    if (!a)
        return;
    free(a->p), free(a->c), free(a->v1), free(a->v2);
    memset(a, 0, sizeof *a);
}

/* Entry (i, j) of s_k K + s_c C + s_m M (0 outside the band). */
static double entry(const td_model *m, double sk, double sc, double sm,
                    size_t i, size_t j)
{
    size_t d = i > j ? i - j : j - i;
    if (d > m->kl)
        return 0.0;
    size_t at = (m->kl + i - j) + j * (2 * m->kl + 1);
    return sk * m->K[at] + sc * m->C[at] + sm * m->M[at];
}

/* Sparse rows of a pair of full-band matrices (A1, A2) of the model's size
 * on the union of their nonzeros. */
int td_csr_build(const td_model *m, const double *A1, const double *A2,
                 td_csr *a)
{
    size_t n = m->n, kl = m->kl, ld = 2 * kl + 1, nnz = 0;
    memset(a, 0, sizeof *a);
    a->n = n;
    a->p = malloc((n + 1) * sizeof *a->p);
    if (!a->p)
        return ST_ENOMEM;
    for (int pass = 0; pass < 2; pass++) {
        nnz = 0;
        for (size_t i = 0; i < n; i++) {
            if (pass == 0)
                a->p[i] = nnz;
            size_t j0 = i > kl ? i - kl : 0, j1 = i + kl < n ? i + kl : n - 1;
            for (size_t j = j0; j <= j1; j++) {
                size_t at = (kl + i - j) + j * ld;
                if (A1[at] == 0.0 && A2[at] == 0.0)
                    continue;
                if (pass == 1) {
                    a->c[nnz] = j;
                    a->v1[nnz] = A1[at];
                    a->v2[nnz] = A2[at];
                }
                nnz++;
            }
        }
        if (pass == 0) {
            a->p[n] = nnz;
            a->c = malloc((nnz ? nnz : 1) * sizeof *a->c);
            a->v1 = malloc((nnz ? nnz : 1) * sizeof *a->v1);
            a->v2 = malloc((nnz ? nnz : 1) * sizeof *a->v2);
            if (!a->c || !a->v1 || !a->v2) {
                td_csr_free(a);
                return ST_ENOMEM;
            }
        }
    }
    return ST_OK;
}

/* y = A1 x1 + A2 x2. */
void td_csr_mv2(const td_csr *a, const double *x1, const double *x2,
                double *y)
{
    for (size_t i = 0; i < a->n; i++) {
        double s = 0.0;
        for (size_t k = a->p[i]; k < a->p[i + 1]; k++)
            s += a->v1[k] * x1[a->c[k]] + a->v2[k] * x2[a->c[k]];
        y[i] = s;
    }
}

/* Marks the window's equations that are rail DOFs of a node without a
 * fastener (not the end node, not a bed mode). */
static void mark_interior(const td_model *m, unsigned char *in)
{
    memset(in, 0, m->n);
    for (int u = 0; u < m->n_units; u++)
        for (size_t k = 0; k < m->nodes; k++) {
            int fast = 0;
            for (int j = 0; j < m->nf; j++)
                fast |= (size_t)m->fnode[j] == k;
            if (!fast)
                in[(size_t)u * m->block + m->dof[k]] =
                    in[(size_t)u * m->block + m->dof[k] + 1] = 1;
        }
}

/* Band storage (lower, dpbtrf) of the rows/columns idx[0..k) of A. */
static double *lower_band(const td_model *m, double sk, double sc, double sm,
                          const size_t *idx, size_t k, size_t *kd)
{
    size_t w = 0;
    for (size_t c = 0; c < k; c++)
        for (size_t r = c + 1; r < k && idx[r] - idx[c] <= m->kl; r++)
            if (entry(m, sk, sc, sm, idx[r], idx[c]) != 0.0 && r - c > w)
                w = r - c;
    double *ab = calloc((w + 1) * (k ? k : 1), sizeof *ab);
    if (!ab)
        return NULL;
    for (size_t c = 0; c < k; c++)
        for (size_t r = c; r < k && r - c <= w; r++)
            ab[(r - c) + c * (w + 1)] = entry(m, sk, sc, sm, idx[r], idx[c]);
    *kd = w;
    return ab;
}

/* A_II is block diagonal (the interior chain of each span): the explicit
 * inverse of every block, from the band before it is factored, so that a
 * step applies A_II⁻¹ as small dense products (a band-3 triangular solve
 * costs more in call overhead than in arithmetic). */
static int block_inverses(td_solver *s)
{
    size_t ni = s->ni, kd = s->kdi, w = kd + 1;
    s->bs = malloc((ni + 1) * sizeof *s->bs);
    s->bo = malloc((ni + 1) * sizeof *s->bo);
    if (!s->bs || !s->bo)
        return ST_ENOMEM;
    size_t nb = 0, tot = 0;
    for (size_t k = 0; k < ni; k++) {
        int cut = k == 0;
        if (!cut) {
            cut = 1; /* no entry between rows >= k and columns < k */
            for (size_t c = k > kd ? k - kd : 0; c < k && cut; c++)
                for (size_t r = k; r <= c + kd && r < ni; r++)
                    if (s->lii[(r - c) + c * w] != 0.0)
                        cut = 0;
        }
        if (cut) {
            if (nb)
                tot += (k - s->bs[nb - 1]) * (k - s->bs[nb - 1]);
            s->bs[nb++] = k;
        }
    }
    if (nb)
        tot += (ni - s->bs[nb - 1]) * (ni - s->bs[nb - 1]);
    s->bs[nb] = ni;
    s->nblk = nb;
    s->binv = malloc((tot ? tot : 1) * sizeof *s->binv);
    if (!s->binv)
        return ST_ENOMEM;
    size_t off = 0;
    for (size_t b = 0; b < nb; b++) {
        size_t a = s->bs[b], e = s->bs[b + 1], q = e - a;
        double *D = s->binv + off;
        s->bo[b] = off;
        for (size_t c = 0; c < q; c++)
            for (size_t r = 0; r < q; r++) {
                size_t R = a + (r > c ? r : c), C = a + (r > c ? c : r);
                D[r + c * q] = R - C <= kd ? s->lii[(R - C) + C * w] : 0.0;
            }
        lapack_int Q = (lapack_int)q;
        if (LAPACKE_dpotrf(LAPACK_COL_MAJOR, 'L', Q, D, Q) != 0 ||
            LAPACKE_dpotri(LAPACK_COL_MAJOR, 'L', Q, D, Q) != 0)
            return ST_ESING;
        for (size_t c = 0; c < q; c++)
            for (size_t r = 0; r < c; r++)
                D[r + c * q] = D[c + r * q];
        off += q * q;
    }
    return ST_OK;
}

/* x = A_II⁻¹ b (block by block; x and b distinct). */
static void interior_solve(const td_solver *s, const double *b, double *x)
{
    for (size_t k = 0; k < s->nblk; k++) {
        size_t a = s->bs[k], q = s->bs[k + 1] - a;
        const double *D = s->binv + s->bo[k];
        for (size_t r = 0; r < q; r++) {
            double v = 0.0;
            for (size_t c = 0; c < q; c++)
                v += D[r + c * q] * b[a + c];
            x[a + r] = v;
        }
    }
}

int td_solver_build(const td_model *m, double sk, double sc, double sm,
                    td_solver *s, st_error *err)
{
    memset(s, 0, sizeof *s);
    size_t n = m->n;
    s->n = n;
    s->ii = malloc(n * sizeof *s->ii);
    s->ir = malloc(n * sizeof *s->ir);
    s->xi = malloc(2 * n * sizeof *s->xi);
    s->xr = malloc(n * sizeof *s->xr);
    unsigned char *in = malloc(n);
    if (!s->ii || !s->ir || !s->xi || !s->xr || !in) {
        free(in);
        goto nomem;
    }
    mark_interior(m, in);
    for (size_t e = 0; e < n; e++) {
        if (in[e])
            s->ii[s->ni++] = e;
        else
            s->ir[s->nr++] = e;
    }
    size_t ni = s->ni, nr = s->nr;
    s->lii = lower_band(m, sk, sc, sm, s->ii, ni, &s->kdi);
    if (!s->lii) {
        free(in);
        goto nomem;
    }
    lapack_int NI = (lapack_int)ni, KI = (lapack_int)s->kdi;
    if (block_inverses(s) != ST_OK) {
        free(in);
        goto nomem;
    }
    if (ni && LAPACKE_dpbtrf(LAPACK_COL_MAJOR, 'L', NI, KI, s->lii, KI + 1) != 0) {
        free(in);
        ST_ERROR(err, ST_ESING, "time domain: rail matrix not positive "
                 "definite (%zu equations)", ni);
    }
    /* A_RI and A_IR as sparse rows (position of each equation in I, R) */
    size_t *pos = malloc(n * sizeof *pos);
    if (!pos) {
        free(in);
        goto nomem;
    }
    for (size_t k = 0; k < ni; k++)
        pos[s->ii[k]] = k;
    for (size_t k = 0; k < nr; k++)
        pos[s->ir[k]] = k;
    for (int side = 0; side < 2; side++) {
        const size_t *rows = side ? s->ii : s->ir;
        size_t nrow = side ? ni : nr;
        size_t **P = side ? &s->ip : &s->rp, **C = side ? &s->ic : &s->rc;
        double **V = side ? &s->iv : &s->rv;
        *P = malloc((nrow + 1) * sizeof **P);
        if (!*P) {
            free(pos), free(in);
            goto nomem;
        }
        size_t nnz = 0;
        for (int pass = 0; pass < 2; pass++) {
            nnz = 0;
            for (size_t r = 0; r < nrow; r++) {
                if (pass == 0)
                    (*P)[r] = nnz;
                size_t i = rows[r];
                size_t j0 = i > m->kl ? i - m->kl : 0;
                size_t j1 = i + m->kl < n ? i + m->kl : n - 1;
                for (size_t j = j0; j <= j1; j++) {
                    if (in[j] == side)
                        continue; /* A_RI: columns in I; A_IR: in R */
                    double v = entry(m, sk, sc, sm, i, j);
                    if (v == 0.0)
                        continue;
                    if (pass == 1) {
                        (*C)[nnz] = pos[j];
                        (*V)[nnz] = v;
                    }
                    nnz++;
                }
            }
            if (pass == 0) {
                (*P)[nrow] = nnz;
                *C = malloc((nnz ? nnz : 1) * sizeof **C);
                *V = malloc((nnz ? nnz : 1) * sizeof **V);
                if (!*C || !*V) {
                    free(pos), free(in);
                    goto nomem;
                }
            }
        }
    }
    free(pos), free(in);
    /* S = A_RR − A_RI Z, Z = A_II⁻¹ A_IR column by column of R: Z's
     * column c is nonzero on the spans next to c only, so S keeps the
     * band its nonzeros show */
    double *Z = calloc(ni ? ni : 1, sizeof *Z);
    size_t nrr = nr * nr;
    double *Sd = calloc(nrr ? nrr : 1, sizeof *Sd);
    if (!Z || !Sd) {
        free(Z), free(Sd);
        goto nomem;
    }
    for (size_t c = 0; c < nr; c++)
        for (size_t r = 0; r < nr; r++)
            if ((s->ir[r] > s->ir[c] ? s->ir[r] - s->ir[c]
                                     : s->ir[c] - s->ir[r]) <= m->kl)
                Sd[r + c * nr] = entry(m, sk, sc, sm, s->ir[r], s->ir[c]);
    for (size_t c = 0; c < nr && ni; c++) {
        /* column c of A_IR: rows of I with an entry at column c */
        int any = 0;
        memset(Z, 0, ni * sizeof *Z);
        for (size_t r = 0; r < ni; r++)
            for (size_t k = s->ip[r]; k < s->ip[r + 1]; k++)
                if (s->ic[k] == c)
                    Z[r] = s->iv[k], any = 1;
        if (!any)
            continue;
        if (LAPACKE_dpbtrs(LAPACK_COL_MAJOR, 'L', NI, KI, 1, s->lii, KI + 1,
                           Z, NI) != 0) {
            free(Z), free(Sd);
            ST_ERROR(err, ST_ESING, "time domain: condensation failed");
        }
        for (size_t r = 0; r < nr; r++) {
            double v = 0.0;
            for (size_t k = s->rp[r]; k < s->rp[r + 1]; k++)
                v += s->rv[k] * Z[s->rc[k]];
            Sd[r + c * nr] -= v;
        }
    }
    free(Z);
    size_t w = 0;
    for (size_t c = 0; c < nr; c++)
        for (size_t r = c + 1; r < nr; r++)
            if (Sd[r + c * nr] != 0.0 && r - c > w)
                w = r - c;
    s->kdr = w;
    s->ls = calloc((w + 1) * (nr ? nr : 1), sizeof *s->ls);
    if (!s->ls) {
        free(Sd);
        goto nomem;
    }
    for (size_t c = 0; c < nr; c++)
        for (size_t r = c; r < nr && r - c <= w; r++)
            s->ls[(r - c) + c * (w + 1)] = Sd[r + c * nr];
    free(Sd);
    lapack_int NR = (lapack_int)nr, KR = (lapack_int)w;
    if (LAPACKE_dpbtrf(LAPACK_COL_MAJOR, 'L', NR, KR, s->ls, KR + 1) != 0)
        ST_ERROR(err, ST_ESING, "time domain: track matrix not positive "
                 "definite (%zu equations)", n);
    return ST_OK;
nomem:
    ST_ERROR(err, ST_ENOMEM, "time domain: out of memory (solver, %zu "
             "equations)", n);
}

void td_solver_solve(const td_solver *s, double *x)
{
    size_t ni = s->ni, nr = s->nr;
    double *bi = s->xi, *xi = s->xi + ni, *xr = s->xr;
    lapack_int NR = (lapack_int)nr, KR = (lapack_int)s->kdr;
    for (size_t k = 0; k < ni; k++)
        bi[k] = x[s->ii[k]];
    interior_solve(s, bi, xi);
    for (size_t r = 0; r < nr; r++) {
        double v = x[s->ir[r]];
        for (size_t k = s->rp[r]; k < s->rp[r + 1]; k++)
            v -= s->rv[k] * xi[s->rc[k]];
        xr[r] = v;
    }
    LAPACKE_dpbtrs_work(LAPACK_COL_MAJOR, 'L', NR, KR, 1, s->ls, KR + 1, xr,
                        NR);
    for (size_t k = 0; k < ni; k++) {
        double v = bi[k];
        for (size_t q = s->ip[k]; q < s->ip[k + 1]; q++)
            v -= s->iv[q] * xr[s->ic[q]];
        bi[k] = v;
    }
    interior_solve(s, bi, xi);
    for (size_t r = 0; r < nr; r++)
        x[s->ir[r]] = xr[r];
    for (size_t k = 0; k < ni; k++)
        x[s->ii[k]] = xi[k];
}
