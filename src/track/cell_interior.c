/* src/track/cell_interior.c — the interior D_II of the base cell (both
 * boundary nodes clamped), factorised by substructuring.
 *
 * The cell's nodes are its fastener nodes (span ends) and, between them,
 * the sub-nodes that keep every rail segment short.  A sub-node is coupled
 * by the rail only, to its neighbours inside its span; the fasteners and
 * the track bed couple the fastener nodes, all with all.  So, with s the
 * sub-nodes' DOFs of one span and e its two end nodes:
 *  1. per span, K_s = D_ss (the span's interior, its ends clamped) is
 *     inverted and Y = K_s⁻¹ D_se;  spans alike (the same segments, the
 *     same entries bit for bit) share them: one inverse a cell for evenly
 *     spaced fasteners;
 *  2. the coarse matrix on the fastener nodes, D_ee − Σ_spans D_es Y
 *     (each span condensed to its exact end stiffness, plus the fasteners
 *     and the bed), is split into the boundary nodes B and the interior
 *     fastener nodes f, and K_ff is LU-factorised (m = (nf − 1) nd DOFs);
 *  3. D_II x = b is then   z_s = K_s⁻¹ b_s,  x_f = K_ff⁻¹ (b_f − Σ D_fs z_s),
 *     x_s = z_s − Y x_e   (x_e = 0 on the clamped boundaries).
 * For the reference cell (28 nodes, ni = 52) this is one 4 × 4 inverse and
 * one 16 × 16 LU instead of a 52 × 52 LU.  K_s is singular only at the
 * clamped–clamped frequencies of a span (1405 Hz for the reference rail's
 * 0.63 m span: inside the band), and the rail loss factor
 * (> 0, the case's range) moves them off the real axis: there the results
 * stay within 1e-13 of the dense LU (tests/test_cell_interior.c spots
 * them).  A span block of reciprocal condition below ST_INTERIOR_RCOND_MIN
 * (a rail of little damping near that resonance: η_r = 1e-4 at 4 of 81
 * frequencies in 1395–1415 Hz), a singular block or coarse matrix
 * falls back to the dense LU of D_II (st_interior_dense), which is also
 * the path before this one (the refactoring guard's reference). */
#include <stdlib.h>
#include <string.h>

#include <lapacke.h>

#include "track_impl.h"

int st_interior_alloc(cell_interior *in, int nt, int n_nodes)
{
    memset(in, 0, sizeof *in);
    size_t n = (size_t)nt, nn = (size_t)n_nodes;
    in->span_a = malloc(nn * sizeof *in->span_a);
    in->span_b = malloc(nn * sizeof *in->span_b);
    in->span_src = malloc(nn * sizeof *in->span_src);
    in->span_off = malloc(nn * sizeof *in->span_off);
    in->span_koff = malloc(nn * sizeof *in->span_koff);
    in->work = malloc(n * n * sizeof *in->work);
    in->coarse = malloc(nn * sizeof *in->coarse);
    in->kinv = malloc(n * n * sizeof *in->kinv);
    in->y = malloc(8 * n * sizeof *in->y);
    in->dend = malloc(8 * n * sizeof *in->dend);
    in->kff = malloc(n * n * sizeof *in->kff);
    in->pf = malloc(n * sizeof *in->pf);
    in->scr = malloc(n * ST_INTERIOR_CHUNK * sizeof *in->scr);
    return in->span_a && in->span_b && in->span_src && in->span_off &&
                   in->span_koff && in->work &&
                   in->coarse && in->kinv && in->y && in->dend && in->kff &&
                   in->pf && in->scr
               ? ST_OK
               : ST_ENOMEM;
}

void st_interior_free(cell_interior *in)
{
    free(in->span_a), free(in->span_b), free(in->span_src);
    free(in->span_off), free(in->span_koff), free(in->work), free(in->coarse), free(in->kinv), free(in->y);
    free(in->dend), free(in->kff), free(in->pf), free(in->scr);
    memset(in, 0, sizeof *in);
}

/* Dense LU of D_II (nt × nt cell matrix D, packed in place): the path
 * before the substructured one, and its fallback.  The factors go to kff. */
static int dense_factor(cell_interior *in, double complex *D, int nt, int nd)
{
    int ni = nt - 2 * nd;
    for (int j = 0; j < ni; j++)
        memmove(D + (size_t)j * ni, D + (size_t)(nd + j) * nt + nd,
                (size_t)ni * sizeof *D);
    memcpy(in->kff, D, (size_t)ni * (size_t)ni * sizeof *D);
    in->dense = 1;
    return LAPACKE_zgetrf_work(LAPACK_COL_MAJOR, ni, ni, in->kff, ni, in->pf)
               ? ST_ESING
               : ST_OK;
}

/* The span layout: ends at the fastener nodes and the two boundaries. */
static void spans(cell_interior *in, const st_track *t)
{
    int nn = (int)t->n_base, k = 0, m = 0, last = 0;
    for (int i = 0; i < nn; i++)
        in->coarse[i] = -1;
    for (int i = 1; i < nn; i++) {
        if (i < nn - 1 && t->base_fastener[i] < 0)
            continue;
        in->span_a[k] = last;
        in->span_b[k++] = i;
        if (i < nn - 1)
            in->coarse[i] = m++;
        last = i;
    }
    in->n_span = k;
    in->m_nodes = m;
}

#define DD(a, b) D[(size_t)(a) + (size_t)(b) * (size_t)nt]

/* Do spans j and o have the same interior block and end coupling? */
static int same_span(const cell_interior *in, const double complex *D,
                     int nt, int nd, int j, int o)
{
    int a = in->span_a[j], b = in->span_b[j], a2 = in->span_a[o];
    if (b - a != in->span_b[o] - a2)
        return 0;
    int s0 = (a + 1) * nd, s1 = b * nd, d = (a2 - a) * nd; /* DOF shift */
    for (int q = a * nd; q < (b + 1) * nd; q++)
        for (int p = s0; p < s1; p++)
            if (DD(p, q) != DD(p + d, q + d) || DD(q, p) != DD(q + d, p + d))
                return 0;
    return 1;
}

/* Step 1 for span j: K_s⁻¹, Y = K_s⁻¹ D_se and D_es at span_off[j]. */
static int span_blocks(cell_interior *in, const double complex *D, int nt,
                       int nd, int j)
{
    int a = in->span_a[j], b = in->span_b[j], s = (b - a - 1) * nd;
    int ne = 2 * nd, s0 = (a + 1) * nd, *ipiv = in->pf;
    double complex *scratch = in->work, *ki = in->kinv + in->span_koff[j];
    double complex *y = in->y + in->span_off[j];
    double complex *de = in->dend + in->span_off[j];
    double anorm = 0.0, rcond = 0.0;
    for (int q = 0; q < s; q++) {
        double col = 0.0;
        for (int p = 0; p < s; p++) {
            scratch[p + q * s] = DD(s0 + p, s0 + q);
            ki[p + q * s] = p == q ? 1.0 : 0.0;
            col += cabs(scratch[p + q * s]);
        }
        anorm = col > anorm ? col : anorm;
    }
    /* a span without sub-nodes (b = a + 1) has nothing to condense: LAPACK
     * refuses n = 0 with lda = 0, which sent every frequency of such a
     * track to the dense LU (and printed ZGESV's complaint each time) */
    if (s > 0 &&
        (LAPACKE_zgesv_work(LAPACK_COL_MAJOR, s, s, scratch, s, ipiv, ki, s) ||
        LAPACKE_zgecon_work(LAPACK_COL_MAJOR, '1', s, scratch, s, anorm,
                            &rcond, scratch + s * s, (double *)(scratch + 3 * s * s)) ||
         !(rcond >= ST_INTERIOR_RCOND_MIN)))
        return ST_ESING; /* near the span's resonance: the dense LU */
    for (int e = 0; e < ne; e++) {
        int ce = e < nd ? a * nd + e : b * nd + e - nd;
        for (int p = 0; p < s; p++)
            de[e + p * ne] = DD(ce, s0 + p);
        for (int p = 0; p < s; p++) {
            double complex v = 0.0;
            for (int q = 0; q < s; q++)
                v += ki[p + q * s] * DD(s0 + q, ce);
            y[p + e * s] = v;
        }
    }
    return ST_OK;
}

/* Coarse DOF of cell DOF (node, d): interior fastener nodes first (f),
 * then the two boundary nodes (B). */
static int coarse_dof(const cell_interior *in, int node, int d, int nd,
                      int nn)
{
    int m = in->m_nodes * nd;
    if (node == 0)
        return m + d;
    if (node == nn - 1)
        return m + nd + d;
    return in->coarse[node] * nd + d;
}

int st_interior_factor(cell_interior *in, const st_track *t, int R,
                       const double complex *D, double complex *S)
{
    int nd = 2 * R, nn = (int)t->n_base, nt = nn * nd, ni = nt - 2 * nd;
    int nb = 2 * nd, ne = 2 * nd;
    in->ni = ni;
    in->nd = nd;
    in->dense = 0;
    spans(in, t);
    /* 1. the span blocks, shared between spans alike */
    size_t off = 0, koff = 0;
    for (int j = 0; j < in->n_span; j++) {
        in->span_src[j] = j;
        for (int o = 0; o < j; o++)
            if (in->span_src[o] == o && same_span(in, D, nt, nd, j, o)) {
                in->span_src[j] = o;
                break;
            }
        if (in->span_src[j] != j) {
            in->span_off[j] = in->span_off[in->span_src[j]];
            in->span_koff[j] = in->span_koff[in->span_src[j]];
            continue;
        }
        size_t s = (size_t)(in->span_b[j] - in->span_a[j] - 1) * nd;
        if (s > ST_INTERIOR_SPAN_MAX)
            return ST_ESING; /* a span of many sub-nodes: the dense LU */
        in->span_off[j] = off;
        in->span_koff[j] = koff;
        off += s * (size_t)ne;
        koff += s * s;
        if (span_blocks(in, D, nt, nd, j) != ST_OK)
            return ST_ESING;
    }
    /* 2. the coarse matrix, interior fastener nodes first */
    int m = in->m_nodes * nd, nc = m + nb;
    in->m = m;
    double complex *K = in->work;
    for (int jn = 0; jn < nn; jn++) {
        if (jn > 0 && jn < nn - 1 && in->coarse[jn] < 0)
            continue;
        for (int in_ = 0; in_ < nn; in_++) {
            if (in_ > 0 && in_ < nn - 1 && in->coarse[in_] < 0)
                continue;
            for (int q = 0; q < nd; q++)
                for (int p = 0; p < nd; p++)
                    K[coarse_dof(in, in_, p, nd, nn) +
                      coarse_dof(in, jn, q, nd, nn) * nc] =
                        DD(in_ * nd + p, jn * nd + q);
        }
    }
    double complex C[64]; /* D_es Y of the span, shared with spans alike */
    for (int j = 0; j < in->n_span; j++) {
        int a = in->span_a[j], b = in->span_b[j], s = (b - a - 1) * nd;
        if (j == 0 || in->span_src[j] != in->span_src[j - 1])
            st_small_mm(ne, ne, s, in->dend + in->span_off[j],
                        in->y + in->span_off[j], C);
        for (int f = 0; f < ne; f++) {
            int cf = coarse_dof(in, f < nd ? a : b, f % nd, nd, nn);
            for (int e = 0; e < ne; e++)
                K[coarse_dof(in, e < nd ? a : b, e % nd, nd, nn) + cf * nc] -=
                    C[e + f * ne];
        }
    }
    /* K_ff LU; X_f = K_ff⁻¹ K_fB into the coarse B columns; S */
    for (int q = 0; q < m; q++)
        memcpy(in->kff + (size_t)q * m, K + (size_t)q * nc,
               (size_t)m * sizeof *K);
    if (m > 0 &&
        (LAPACKE_zgetrf_work(LAPACK_COL_MAJOR, m, m, in->kff, m, in->pf) ||
         LAPACKE_zgetrs_work(LAPACK_COL_MAJOR, 'N', m, nb, in->kff, m, in->pf,
                             K + (size_t)m * nc, nc)))
        return ST_ESING;
    for (int b = 0; b < nb; b++)
        for (int a = 0; a < nb; a++) {
            double complex v = K[(m + a) + (size_t)(m + b) * nc];
            for (int k = 0; k < m; k++)
                v -= K[(m + a) + (size_t)k * nc] * K[k + (size_t)(m + b) * nc];
            S[a + b * nb] = v;
        }
    /* keep X_f (m × nb) at the front of K's B columns: in->xf */
    for (int b = 0; b < nb; b++)
        memmove(K + (size_t)b * m, K + (size_t)(m + b) * nc,
                (size_t)m * sizeof *K);
    return ST_OK;
}
#undef DD

/* The interior operator X (ni × nb, u_I = −X u_B) from X_f (m × nb, in
 * xf): the fastener nodes' rows are X_f; a span's sub-nodes follow from
 * its ends, u_s = −Y u_e. */
void st_interior_x(const cell_interior *in, int n_nodes, double complex *X)
{
    const double complex *xf = in->work;
    int nd = in->nd, ni = in->ni, nb = 2 * nd, ne = 2 * nd, m = in->m;
    for (int b = 0; b < nb; b++)
        for (int i = 0; i < n_nodes - 2; i++) {
            int node = i + 1;
            if (in->coarse[node] < 0)
                continue;
            for (int d = 0; d < nd; d++)
                X[(size_t)(i * nd + d) + (size_t)b * ni] =
                    xf[in->coarse[node] * nd + d + b * m];
        }
    for (int j = 0; j < in->n_span; j++) {
        int a = in->span_a[j], bn = in->span_b[j], s = (bn - a - 1) * nd;
        const double complex *y = in->y + in->span_off[j];
        for (int b = 0; b < nb; b++) {
            /* W: the ends' −u per unit boundary displacement b */
            double complex w[8];
            for (int e = 0; e < ne; e++) {
                int node = e < nd ? a : bn, d = e % nd;
                if (node == 0 || node == n_nodes - 1) {
                    int bb = (node == 0 ? 0 : nd) + d;
                    w[e] = bb == b ? -1.0 : 0.0;
                } else {
                    w[e] = xf[in->coarse[node] * nd + d + b * m];
                }
            }
            for (int p = 0; p < s; p++) {
                double complex v = 0.0;
                for (int e = 0; e < ne; e++)
                    v += y[p + e * s] * w[e];
                X[(size_t)(a * nd + p) + (size_t)b * ni] = -v;
            }
        }
    }
}

/* The coarse DOF offset of a span's end node, or −1 on a boundary. */
static int end_offset(const cell_interior *in, int node, int n_nodes)
{
    return node == 0 || node == n_nodes - 1 ? -1 : in->coarse[node] * in->nd;
}

/* Forward step of one span over nc columns: z_s = K_s⁻¹ b_s in place and
 * g_f −= D_fs z_s at its two end nodes (ca, cb: coarse offsets or −1).
 * Inlined with s and nd constant for the common spans, so that the
 * products of order 4 are unrolled; the span's blocks are reused over
 * all the columns (they were reloaded per column and span). */
static inline __attribute__((always_inline)) void
span_forward(const int s, const int nd, const double complex *ki,
             const double complex *de, int ca, int cb, double complex *x,
             int ld, double complex *g, int m, int nc)
{
    const int ne = 2 * nd;
    for (int c = 0; c < nc; c++) {
        double complex *xs = x + (size_t)c * ld, *gc = g + (size_t)c * m;
        double complex z[ST_INTERIOR_SPAN_MAX];
        int zero = 1; /* a point load leaves most spans unloaded */
        for (int p = 0; p < s && zero; p++)
            zero = xs[p] == 0.0;
        if (zero)
            continue;
        for (int p = 0; p < s; p++) {
            double complex v = 0.0;
            for (int q = 0; q < s; q++)
                v += ki[p + q * s] * xs[q];
            z[p] = v;
        }
        for (int p = 0; p < s; p++)
            xs[p] = z[p];
        for (int e = 0; e < ne; e++) {
            int off = e < nd ? ca : cb;
            if (off < 0)
                continue;
            double complex v = 0.0;
            for (int p = 0; p < s; p++)
                v += de[e + p * ne] * z[p];
            gc[off + e % nd] -= v;
        }
    }
}

/* Back step of one span: x_s −= Y x_e, x_e the end nodes' coarse solution
 * (0 on a boundary). */
static inline __attribute__((always_inline)) void
span_back(const int s, const int nd, const double complex *y, int ca, int cb,
          double complex *x, int ld, const double complex *g, int m, int nc)
{
    const int ne = 2 * nd;
    for (int c = 0; c < nc; c++) {
        double complex *xs = x + (size_t)c * ld;
        const double complex *gc = g + (size_t)c * m;
        double complex xe[8];
        for (int e = 0; e < ne; e++) {
            int off = e < nd ? ca : cb;
            xe[e] = off < 0 ? 0.0 : gc[off + e % nd];
        }
        for (int p = 0; p < s; p++) {
            double complex v = 0.0;
            for (int e = 0; e < ne; e++)
                v += y[p + e * s] * xe[e];
            xs[p] -= v;
        }
    }
}

/* One chunk of columns: x (ni × nc, leading dimension ld) in place, span
 * by span over all the columns. */
ST_HOT_CLONES
static int solve_chunk(const cell_interior *in, double complex *x, int ld,
                       int nc, int n_nodes)
{
    int nd = in->nd, m = in->m;
    double complex *g = in->scr;
    /* g_f = b_f */
    for (int c = 0; c < nc; c++) {
        const double complex *xc = x + (size_t)c * ld;
        double complex *gc = g + (size_t)c * m;
        for (int node = 1; node < n_nodes - 1; node++)
            if (in->coarse[node] >= 0)
                for (int d = 0; d < nd; d++)
                    gc[in->coarse[node] * nd + d] = xc[(node - 1) * nd + d];
    }
    /* z_s = K_s⁻¹ b_s in place; g_f −= Σ D_fs z_s */
    for (int j = 0; j < in->n_span; j++) {
        int a = in->span_a[j], b = in->span_b[j], s = (b - a - 1) * nd;
        const double complex *ki = in->kinv + in->span_koff[j];
        const double complex *de = in->dend + in->span_off[j];
        int ca = end_offset(in, a, n_nodes), cb = end_offset(in, b, n_nodes);
        double complex *xs = x + a * nd;
        if (nd == 2 && s == 4)
            span_forward(4, 2, ki, de, ca, cb, xs, ld, g, m, nc);
        else if (nd == 4 && s == 8)
            span_forward(8, 4, ki, de, ca, cb, xs, ld, g, m, nc);
        else
            span_forward(s, nd, ki, de, ca, cb, xs, ld, g, m, nc);
    }
    if (m > 0 && LAPACKE_zgetrs_work(LAPACK_COL_MAJOR, 'N', m, nc, in->kff, m,
                                     in->pf, g, m) != 0)
        return ST_ESING;
    /* x_f, then x_s = z_s − Y x_e */
    for (int c = 0; c < nc; c++) {
        double complex *xc = x + (size_t)c * ld;
        const double complex *gc = g + (size_t)c * m;
        for (int node = 1; node < n_nodes - 1; node++)
            if (in->coarse[node] >= 0)
                for (int d = 0; d < nd; d++)
                    xc[(node - 1) * nd + d] = gc[in->coarse[node] * nd + d];
    }
    for (int j = 0; j < in->n_span; j++) {
        int a = in->span_a[j], b = in->span_b[j], s = (b - a - 1) * nd;
        const double complex *y = in->y + in->span_off[j];
        int ca = end_offset(in, a, n_nodes), cb = end_offset(in, b, n_nodes);
        double complex *xs = x + a * nd;
        if (nd == 2 && s == 4)
            span_back(4, 2, y, ca, cb, xs, ld, g, m, nc);
        else if (nd == 4 && s == 8)
            span_back(8, 4, y, ca, cb, xs, ld, g, m, nc);
        else
            span_back(s, nd, y, ca, cb, xs, ld, g, m, nc);
    }
    return ST_OK;
}

int st_interior_solve(const cell_interior *in, double complex *x, int ld,
                      int nrhs)
{
    if (in->dense)
        return LAPACKE_zgetrs_work(LAPACK_COL_MAJOR, 'N', in->ni, nrhs,
                                   in->kff, in->ni, in->pf, x, ld)
                   ? ST_ESING
                   : ST_OK;
    int n_nodes = in->ni / in->nd + 2;
    for (int c = 0; c < nrhs; c += ST_INTERIOR_CHUNK) {
        int nc = nrhs - c < ST_INTERIOR_CHUNK ? nrhs - c : ST_INTERIOR_CHUNK;
        if (solve_chunk(in, x + (size_t)c * ld, ld, nc, n_nodes) != ST_OK)
            return ST_ESING;
    }
    return ST_OK;
}

int st_interior_dense(cell_interior *in, double complex *D, int nt, int nd)
{
    in->ni = nt - 2 * nd;
    in->nd = nd;
    return dense_factor(in, D, nt, nd);
}
