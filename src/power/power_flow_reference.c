/* src/power/power_flow_reference.c — the power flow as it was before
 * issue 10 (st_track_power_reference), kept as the reference of the
 * refactoring guard of tests/test_power_flow.c: st_track_power
 * (power_flow.c) must equal it to 1e-12.  Not used by the library.
 *
 * Where the power of the wheel forces goes (MODEL.md §7), over the
 * infinite periodic track.
 *
 * The base-node displacements of every cell follow from the loaded-cell
 * Green's matrix (the cells holding forces) and the propagators P, Q with
 * the interior operator X (all the others).  Per cell:
 *   rail      ½ ω Im(uᴴ K u) of every exact segment (a segment holding a
 *             force is split at it, the point's motion from its shape
 *             functions plus its clamped-segment term);
 *   fastener  ½ ω Im(K_p) |u_r − u_s|², the pad's own dissipation;
 *   bed       ½ Re(f_s* iω u_s), the power into the track bed.
 * With the fastener two-port [a b; b c] and K_r = aI − b²(I + cH)⁻¹H:
 *     u_s = −(aI − K_r) u_r / b,    f_s = −(b u_r + c u_s).
 * Cells are summed outwards from the loaded ones until a cell adds less
 * than POWER_TOL (1e-12) of the total.  The three parts are computed separately,
 * so input = rail + fastener + bed is a real check of the solution. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "../track/track_impl.h"
#include "power_impl.h"

#define POWER_TOL 1e-12
#define POWER_MAX_CELLS 200000

typedef struct {
    double rail, fast, bed, near;
} cell_power;

static double seg_power(const double complex *K, const double complex *u,
                        double omega)
{
    double complex s = 0.0;
    for (int i = 0; i < 4; i++) {
        double complex ku = 0.0;
        for (int j = 0; j < 4; j++)
            ku += K[i + 4 * j] * u[j];
        s += conj(u[i]) * ku;
    }
    return 0.5 * omega * cimag(s);
}

/* Rail power of one rail r of a cell with base-node displacements u; the
 * forces of this cell (pf[k], amplitude Fk[k]) split their segments. */
static int rail_power(const st_track *t, double omega, const line_state *ls,
                      const st_rec_ws *ws, const double complex *u, int r,
                      const point_op *const *pf, const double complex *Fk,
                      int nk, double *out, st_error *err)
{
    int nd = ls->nd;
    double p = 0.0;
    for (size_t b = 0; b + 1 < t->n_base; b++) {
        double complex ue[4] = {u[b * nd + 2 * r], u[b * nd + 2 * r + 1],
                                u[(b + 1) * nd + 2 * r],
                                u[(b + 1) * nd + 2 * r + 1]};
        int k = 0;
        while (k < nk && !(pf[k]->node < 0 && pf[k]->seg == (int)b))
            k++;
        if (k == nk) {
            p += seg_power(ws->kseg + 16 * b, ue, omega);
            continue;
        }
        for (int q = k + 1; q < nk; q++)
            if (pf[q]->node < 0 && pf[q]->seg == (int)b)
                ST_ERROR(err, ST_EINVAL, "power: two forces in one rail "
                         "segment of %.3g m", t->base_s[b + 1] - t->base_s[b]);
        const point_op *pt = pf[k];
        /* the point's (w, ψ): shape functions + its own clamped term */
        double complex up[2];
        for (int i = 0; i < 2; i++) {
            up[i] = pt->G[i] * Fk[k];
            for (int j = 0; j < 4; j++)
                up[i] += pt->T[i + 2 * j] * ue[j];
        }
        double d1 = pt->s - t->base_s[b], d2 = t->base_s[b + 1] - pt->s;
        double complex K1[16], K2[16];
        int rc = st_timoshenko_segment(&t->c.rail, omega, d1, K1, err);
        if (rc == ST_OK)
            rc = st_timoshenko_segment(&t->c.rail, omega, d2, K2, err);
        if (rc != ST_OK)
            return rc;
        double complex u1[4] = {ue[0], ue[1], up[0], up[1]};
        double complex u2[4] = {up[0], up[1], ue[2], ue[3]};
        p += seg_power(K1, u1, omega) + seg_power(K2, u2, omega);
    }
    *out += p;
    return ST_OK;
}

/* Fastener and bed power of a cell (index m) with base-node displacements u. */
static void fastener_power(const st_track *t, double omega,
                           const line_state *ls, const double complex *u,
                           long m, const double *fx, size_t n,
                           double near_dist, cell_power *cp)
{
    int nd = ls->nd, R = ls->R, nf = t->nf, nk = R * nf;
    double complex a, b, c, ur[128], us[128];
    st_fastener_port(&t->c.fastener, omega, &a, &b, &c);
    const st_fastener_params *fp = &t->c.fastener;
    int massless = !(fp->baseplate_mass > 0.0);
    double imk = fp->stiffness * fp->loss_factor + omega * fp->damping;
    for (size_t i = 0; i < t->n_base; i++) {
        int f = t->base_fastener[i];
        if (f < 0)
            continue;
        for (int r = 0; r < R; r++)
            ur[r * nf + f] = u[i * nd + 2 * r];
    }
    double complex mib = t->bed ? -1.0 / b : 0.0;
    for (int p = 0; p < nk; p++) { /* u_s = −(aI − K_r) u_r / b */
        double complex s = a * ur[p];
        for (int q = 0; q < nk; q++)
            s -= ls->kfs[p + q * nk] * ur[q];
        us[p] = mib * s;
    }
    for (int p = 0; p < nk; p++) {
        double complex fs = -(b * ur[p] + c * us[p]);
        double pb = 0.5 * creal(conj(fs) * I * omega * us[p]);
        double pf;
        if (massless) {
            double complex du = ur[p] - us[p];
            pf = 0.5 * omega * imk * creal(du * conj(du));
        } else { /* the pads + baseplate: what enters minus what passes */
            double complex fr = a * ur[p] + b * us[p];
            pf = 0.5 * creal(conj(fr) * I * omega * ur[p]) - pb;
        }
        cp->bed += pb;
        cp->fast += pf;
        double x = t->x0 + (double)m * t->period +
                   (st_case_fastener_x(&t->c, p % nf) - t->x0);
        for (size_t j = 0; j < n; j++)
            if (fabs(x - fx[j]) <= near_dist) {
                cp->near += pb;
                break;
            }
    }
}

/* Base-node displacements of a far cell from its boundary values. */
static void from_boundary(const line_state *ls, const double complex *ub,
                          double complex *u)
{
    int nd = ls->nd, nb = 2 * nd, nt = ls->nt, ni = nt - nb;
    memcpy(u, ub, (size_t)nd * sizeof *u);
    memcpy(u + nt - nd, ub + nd, (size_t)nd * sizeof *u);
    for (int i = 0; i < ni; i++) {
        double complex s = 0.0;
        for (int b = 0; b < nb; b++)
            s -= ls->X[i + b * ni] * ub[b];
        u[nd + i] = s;
    }
}

/* Far cells (no force inside, no fastener near a force) are driven only
 * through their boundaries, so each of their powers is a Hermitian form
 * of the boundary displacements, P = Re(u_Bᴴ M u_B).  The three M are
 * built once per frequency from the cell fields of unit boundary
 * displacements, with the bilinear forms whose diagonals are the powers
 * of rail_power and fastener_power:
 *   rail   ½ω u1ᴴ (K − Kᴴ)/(2i) u2 per segment,
 *   pads   ½ω Im(K_p) Δu1* Δu2 (massless), or ¼iω(f_r1* u_r2 − u_r1* f_r2)
 *          minus the bed's,
 *   bed    ¼iω (f_s1* u_s2 − u_s1* f_s2). */
typedef struct {
    double complex ur[128], us[128], fs[128], fr[128];
} fastener_field;

static void fastener_fields(const st_track *t, double omega,
                            const line_state *ls, const double complex *u,
                            fastener_field *ff)
{
    int nd = ls->nd, R = ls->R, nf = t->nf, nk = R * nf;
    double complex a, b, c;
    st_fastener_port(&t->c.fastener, omega, &a, &b, &c);
    for (size_t i = 0; i < t->n_base; i++) {
        int f = t->base_fastener[i];
        if (f < 0)
            continue;
        for (int r = 0; r < R; r++)
            ff->ur[r * nf + f] = u[i * nd + 2 * r];
    }
    double complex mib = t->bed ? -1.0 / b : 0.0;
    for (int p = 0; p < nk; p++) {
        double complex s = a * ff->ur[p];
        for (int q = 0; q < nk; q++)
            s -= ls->kfs[p + q * nk] * ff->ur[q];
        ff->us[p] = mib * s;
    }
    for (int p = 0; p < nk; p++) {
        ff->fs[p] = -(b * ff->ur[p] + c * ff->us[p]);
        ff->fr[p] = a * ff->ur[p] + b * ff->us[p];
    }
}

static void far_forms(const st_track *t, double omega, const line_state *ls,
                      const st_rec_ws *ws, double complex (*U)[4096],
                      fastener_field *F, double complex M[3][64])
{
    int nd = ls->nd, nb = 2 * nd, R = ls->R, nk = R * t->nf;
    const st_fastener_params *fp = &t->c.fastener;
    int massless = !(fp->baseplate_mass > 0.0);
    double imk = fp->stiffness * fp->loss_factor + omega * fp->damping;
    for (int b = 0; b < nb; b++) {
        double complex e[8] = {0, 0, 0, 0, 0, 0, 0, 0};
        e[b] = 1.0;
        from_boundary(ls, e, U[b]);
        fastener_fields(t, omega, ls, U[b], &F[b]);
    }
    for (int q = 0; q < 3; q++)
        for (int k = 0; k < nb * nb; k++)
            M[q][k] = 0.0;
    /* rail: per segment H = (K − Kᴴ)/(2i), then U_bᴴ H U_c for all b, c */
    for (size_t g = 0; g + 1 < t->n_base; g++) {
        const double complex *K = ws->kseg + 16 * g;
        double complex H[16];
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++)
                H[i + 4 * j] = -0.5 * I * (K[i + 4 * j] - conj(K[j + 4 * i]));
        for (int r = 0; r < R; r++) {
            int d[4] = {(int)g * nd + 2 * r, (int)g * nd + 2 * r + 1,
                        (int)(g + 1) * nd + 2 * r, (int)(g + 1) * nd + 2 * r + 1};
            double complex V[8][4];
            for (int c = 0; c < nb; c++)
                for (int i = 0; i < 4; i++) {
                    double complex v = 0.0;
                    for (int j = 0; j < 4; j++)
                        v += H[i + 4 * j] * U[c][d[j]];
                    V[c][i] = v;
                }
            for (int b = 0; b < nb; b++)
                for (int c = 0; c < nb; c++) {
                    double complex v = 0.0;
                    for (int i = 0; i < 4; i++)
                        v += conj(U[b][d[i]]) * V[c][i];
                    M[0][b + nb * c] += 0.5 * omega * v;
                }
        }
    }
    for (int b = 0; b < nb; b++)
        for (int c = 0; c < nb; c++) {
            double complex fast = 0.0, bed = 0.0;
            const fastener_field *f1 = &F[b], *f2 = &F[c];
            for (int p = 0; p < nk; p++) {
                double complex pb = 0.25 * I * omega *
                                    (conj(f1->fs[p]) * f2->us[p] -
                                     conj(f1->us[p]) * f2->fs[p]);
                bed += pb;
                if (massless)
                    fast += 0.5 * omega * imk * conj(f1->ur[p] - f1->us[p]) *
                            (f2->ur[p] - f2->us[p]);
                else
                    fast += 0.25 * I * omega * (conj(f1->fr[p]) * f2->ur[p] -
                                                conj(f1->ur[p]) * f2->fr[p]) -
                            pb;
            }
            M[1][b + nb * c] = fast;
            M[2][b + nb * c] = bed;
        }
}

static double form(const double complex *M, const double complex *x, int nb)
{
    double complex s = 0.0;
    for (int b = 0; b < nb; b++)
        for (int c = 0; c < nb; c++)
            s += conj(x[b]) * M[b + nb * c] * x[c];
    return creal(s);
}

/* Is every fastener of cell m farther than near_dist from every force? */
static int far_cell(const st_track *t, long m, const double *fx, size_t n,
                    double near_dist)
{
    double lo = t->x0 + (double)m * t->period, hi = lo + t->period;
    for (size_t j = 0; j < n; j++) {
        double d = fx[j] < lo ? lo - fx[j] : fx[j] > hi ? fx[j] - hi : 0.0;
        if (d <= near_dist)
            return 0;
    }
    return 1;
}

int st_track_power_reference(const st_track *t, double f_hz,
                             const st_point *pts, const double complex *F,
                             size_t n, double near_dist, st_rec_ws *ws,
                             st_power_parts *out, st_error *err)
{
    memset(out, 0, sizeof *out);
    double omega = 2.0 * M_PI * f_hz;
    if (n < 1 || n > 64)
        ST_ERROR(err, ST_EINVAL, "power: 1 to 64 forces (%zu)", n);
    int rc = st_rec_begin(t, f_hz, n, n, ws, err);
    if (rc == ST_OK)
        rc = st_rec_prepare_points(t, omega, pts, n, pts, n, ws, err);
    if (rc == ST_OK)
        rc = st_rec_prepare_lines(t, omega, ST_LOAD_SYMMETRIC, ws, err);
    if (rc != ST_OK)
        return rc;
    line_state *ls = &ws->line[0];
    int nd = ls->nd, nt = ls->nt, R = ls->R;
    if (nt > 4096)
        ST_ERROR(err, ST_EINVAL, "power: cell too large");
    const point_op *pf = ws->pts;
    double fx[64];
    long cmin = pf[0].cell, cmax = pf[0].cell;
    for (size_t j = 0; j < n; j++) {
        fx[j] = pts[j].x;
        cmin = pf[j].cell < cmin ? pf[j].cell : cmin;
        cmax = pf[j].cell > cmax ? pf[j].cell : cmax;
    }
    /* loaded-cell solutions of every force, scaled by its amplitude */
    double complex *uj = malloc(n * (size_t)nt * sizeof *uj);
    double complex *u = malloc((size_t)nt * sizeof *u);
    double complex *bnd = malloc(n * 8 * sizeof *bnd);
    int have_run[64];
    /* the far forms' unit fields (heap: this path is the tests' only) */
    double complex (*Uf)[4096] = malloc(8 * sizeof *Uf);
    fastener_field *Ff = malloc(8 * sizeof *Ff);
    if (!uj || !u || !bnd || !Uf || !Ff) {
        free(uj), free(u), free(bnd), free(Uf), free(Ff);
        ST_ERROR(err, ST_ENOMEM, "power: out of memory");
    }
    /* the loaded-cell solutions: those the receptance of the same forces
     * at this frequency left in the workspace, or solved here */
    int reuse = ws->n_last == n;
    for (size_t j = 0; reuse && j < n; j++)
        reuse = ws->last_pts[j].x == pts[j].x && ws->last_pts[j].rail == pts[j].rail;
    for (size_t j = 0; j < n; j++) {
        if (reuse) {
            memcpy(uj + j * nt, ws->u + j * (size_t)nt, (size_t)nt * sizeof *uj);
        } else {
            sparse_load L;
            st_rec_force_load(ls, ST_LOAD_SYMMETRIC, &pf[j], &L);
            if ((rc = st_rec_solve_load(ls, &L, uj + j * nt, err)) != ST_OK)
                break;
        }
        for (int d = 0; d < nt; d++)
            uj[j * nt + d] *= F[j];
    }
    double input = 0.0, total = 0.0;
    double complex Mf[3][64];
    int have_forms = 0;
    cell_power sum = {0, 0, 0, 0};
    long cells = 0;
    /* Cells in [cmin, cmax], then outwards to the right and to the left. */
    for (int dir = 0; dir < 3 && rc == ST_OK; dir++) {
        long m = dir == 0 ? cmin : dir == 1 ? cmax + 1 : cmin - 1;
        int quiet = 0;
        memset(have_run, 0, sizeof have_run);
        for (;; m += dir == 2 ? -1 : 1) {
            if (dir == 0 && m > cmax)
                break;
            memset(u, 0, (size_t)nt * sizeof *u);
            double complex ubsum[8] = {0, 0, 0, 0, 0, 0, 0, 0};
            int nfar = 0;
            const point_op *here[64];
            double complex fk[64];
            int nk = 0;
            for (size_t j = 0; j < n; j++) {
                double complex ub[8];
                if (pf[j].cell == m) {
                    for (int d = 0; d < nt; d++)
                        u[d] += uj[j * nt + d];
                    here[nk] = &pf[j];
                    fk[nk++] = F[j];
                    continue;
                }
                /* boundary values of cell m for force j: carried along
                 * one cell at a time in the outward sweeps */
                double complex *run = bnd + j * 8;
                if (dir == 0 || !have_run[j]) {
                    long hops = m > pf[j].cell ? m - pf[j].cell - 1
                                               : pf[j].cell - m - 1;
                    const double complex *src = uj + j * nt;
                    st_rec_far_boundary(ls, m > pf[j].cell ? src + nt - nd : src,
                                        hops, m > pf[j].cell, run);
                    have_run[j] = dir != 0;
                } else {
                    st_rec_far_boundary(ls, dir == 1 ? run + nd : run, 0,
                                        dir == 1, ub);
                    memcpy(run, ub, (size_t)(2 * nd) * sizeof *ub);
                }
                memcpy(ub, run, (size_t)(2 * nd) * sizeof *ub);
                /* the far forces act on this cell through its boundaries
                 * only: add their boundary values, one interior solve */
                for (int d = 0; d < 2 * nd; d++)
                    ubsum[d] += ub[d];
                nfar++;
            }
            if (nfar && !(dir != 0 && far_cell(t, m, fx, n, near_dist))) {
                double complex *uc = Uf[0]; /* free until the forms */
                from_boundary(ls, ubsum, uc);
                for (int d = 0; d < nt; d++)
                    u[d] += uc[d];
            }
            cell_power cp = {0, 0, 0, 0};
            if (dir != 0 && far_cell(t, m, fx, n, near_dist)) {
                if (!have_forms) {
                    far_forms(t, omega, ls, ws, Uf, Ff, Mf);
                    have_forms = 1;
                }
                cp.rail = form(Mf[0], ubsum, 2 * nd);
                cp.fast = form(Mf[1], ubsum, 2 * nd);
                cp.bed = form(Mf[2], ubsum, 2 * nd);
            } else {
                for (int r = 0; r < R && rc == ST_OK; r++)
                    rc = rail_power(t, omega, ls, ws, u, r, here, fk, nk,
                                    &cp.rail, err);
                fastener_power(t, omega, ls, u, m, fx, n, near_dist, &cp);
            }
            /* the input at the forces of this cell */
            for (int k = 0; k < nk; k++) {
                const point_op *q = here[k];
                for (int r = 0; r < R; r++) {
                    double complex w;
                    if (q->node >= 0) {
                        w = u[q->node * nd + 2 * r];
                    } else {
                        const double complex *ua = u + q->seg * nd + 2 * r;
                        const double complex *ub2 = u + (q->seg + 1) * nd + 2 * r;
                        w = q->T[0] * ua[0] + q->T[2] * ua[1] + q->T[4] * ub2[0] +
                            q->T[6] * ub2[1] + q->G[0] * fk[k];
                    }
                    input += 0.5 * creal(conj(fk[k]) * I * omega * w);
                }
            }
            sum.rail += cp.rail;
            sum.fast += cp.fast;
            sum.bed += cp.bed;
            sum.near += cp.near;
            cells++;
            double add = fabs(cp.rail) + fabs(cp.fast) + fabs(cp.bed);
            total += add;
            if (rc != ST_OK || dir == 0)
                continue;
            quiet = add <= POWER_TOL * total ? quiet + 1 : 0;
            if (quiet >= 2)
                break;
            if (cells > POWER_MAX_CELLS) {
                rc = ST_ERROR_SET(err, ST_ENOCONV, "power at %g Hz: the "
                                  "response does not decay along the track",
                                  f_hz);
                break;
            }
        }
    }
    free(uj), free(u), free(bnd), free(Uf), free(Ff);
    if (rc != ST_OK)
        return rc;
    /* per rail side: a two-rail line carries both sides */
    double side = R == 2 ? 0.5 : 1.0;
    out->input = side * input;
    out->rail = side * sum.rail;
    out->fastener = side * sum.fast;
    out->bed = side * sum.bed;
    out->bed_near = side * sum.near;
    out->cells = cells;
    if (!isfinite(out->input) || !isfinite(out->bed))
        ST_ERROR(err, ST_ENAN, "power at %g Hz is not finite", f_hz);
    return ST_OK;
}
