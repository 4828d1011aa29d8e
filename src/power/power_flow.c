/* src/power/power_flow.c — where the power of the wheel forces goes
 * (MODEL.md §7), over the infinite periodic track.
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
 * so input = rail + fastener + bed is a real check of the solution.
 *
 * Cost (issue 10).  Only a cell holding a force needs its whole field; any
 * other cell is driven through its two boundaries alone, so its powers are
 * Hermitian forms of its 2nd boundary displacements (far_forms, built once
 * per frequency) and its per-fastener fields (for the bed power near the
 * forces) linear maps of them.  Right of the loaded cells the boundary
 * values of all forces are carried as one sum (the propagation is linear);
 * the split segments' stiffnesses are the ones the receptance set-up at the
 * same frequency computed (st_rec_split_segment).  The path before this is
 * st_track_power_reference (power_flow_reference.c), the refactoring
 * guard's reference. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cblas.h>

#include "../track/track_impl.h"

#define POWER_TOL 1e-12
#define POWER_MAX_CELLS 200000

/* Scratch of st_track_power_flow, sized at allocation from the track. */
struct st_power_flow_ws {
    size_t max_forces;
    int cap_nt, cap_nk;        /* cell DOFs, fasteners × rails (R = 2) */
    size_t cap_seg;            /* rail segments of a cell */
    double complex *uj;        /* max_forces × cap_nt loaded-cell solutions */
    double complex *u;         /* cap_nt: the field of a loaded cell */
    double complex *bnd;       /* max_forces × 8 boundary values */
    double complex *U;         /* 8 × cap_nt: fields of unit boundary values */
    double complex *Y;         /* 8 × cap_nt: H_cell U (the rail's forms) */
    double complex *fur, *fus, *ffs, *ffr; /* 8 × cap_nk: their fastener fields */
    double complex *ur, *us;   /* cap_nk */
    double *hseg;              /* 16 × cap_seg: (K − Kᴴ)/2i = Im K per
                                * segment (K symmetric: real) */
    double *fx;                /* max_forces */
    const point_op **here;     /* max_forces */
    double complex *fk;        /* max_forces */
    double complex *run;       /* 2 × 8 × cap_run: boundary values carried
                                * through the loaded span, right and left */
    size_t cap_run;            /* cells; grows with the span of the forces */
};

st_power_flow_ws *st_power_flow_ws_alloc(const st_track *t, size_t max_forces,
                                         st_error *err)
{
    if (max_forces < 1) {
        ST_ERROR_SET(err, ST_EINVAL, "power workspace: at least one force");
        return NULL;
    }
    st_power_flow_ws *w = calloc(1, sizeof *w);
    if (!w) {
        ST_ERROR_SET(err, ST_ENOMEM, "power workspace: out of memory");
        return NULL;
    }
    w->max_forces = max_forces;
    w->cap_nt = (int)(4 * t->n_base); /* two rails: 4 DOFs a node */
    w->cap_nk = 2 * t->nf;
    w->cap_seg = t->n_base - 1;
    size_t nt = (size_t)w->cap_nt, nk = (size_t)w->cap_nk;
    w->uj = malloc(max_forces * nt * sizeof *w->uj);
    w->u = malloc(nt * sizeof *w->u);
    w->bnd = malloc(max_forces * 8 * sizeof *w->bnd);
    w->U = malloc(8 * nt * sizeof *w->U);
    w->Y = malloc(8 * nt * sizeof *w->Y);
    w->fur = malloc(8 * nk * sizeof *w->fur);
    w->fus = malloc(8 * nk * sizeof *w->fus);
    w->ffs = malloc(8 * nk * sizeof *w->ffs);
    w->ffr = malloc(8 * nk * sizeof *w->ffr);
    w->ur = malloc(nk * sizeof *w->ur);
    w->us = malloc(nk * sizeof *w->us);
    w->hseg = malloc(16 * w->cap_seg * sizeof *w->hseg);
    w->fx = malloc(max_forces * sizeof *w->fx);
    w->here = malloc(max_forces * sizeof *w->here);
    w->fk = malloc(max_forces * sizeof *w->fk);
    if (!w->uj || !w->u || !w->bnd || !w->U || !w->Y || !w->fur || !w->fus ||
        !w->ffs || !w->ffr || !w->ur || !w->us || !w->hseg || !w->fx ||
        !w->here || !w->fk) {
        st_power_flow_ws_free(w);
        ST_ERROR_SET(err, ST_ENOMEM, "power workspace: out of memory (%zu "
                     "forces, %zu cell DOFs)", max_forces, nt);
        return NULL;
    }
    return w;
}

void st_power_flow_ws_free(st_power_flow_ws *w)
{
    if (!w)
        return;
    free(w->uj), free(w->u), free(w->bnd), free(w->U), free(w->Y);
    free(w->fur), free(w->fus), free(w->ffs), free(w->ffr);
    free(w->ur), free(w->us), free(w->hseg);
    free(w->fx), free(w->here), free(w->fk), free(w->run);
    free(w);
}

size_t st_power_flow_ws_max_forces(const st_power_flow_ws *w)
{
    return w->max_forces;
}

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

/* ½ω uᴴ H u for a real symmetric 4×4 H: the upper triangle only. */
static double herm_power(const double *H, const double complex *u,
                         double omega)
{
    double s = 0.0;
    for (int j = 0; j < 4; j++) {
        double complex c = 0.0;
        for (int i = 0; i < j; i++)
            c += conj(u[i]) * H[i + 4 * j];
        s += H[j + 4 * j] * creal(u[j] * conj(u[j])) +
             2.0 * creal(c * u[j]);
    }
    return 0.5 * omega * s;
}

/* Rail power of rail r of a loaded cell with base-node displacements u; the
 * forces of this cell (pf[k], amplitude Fk[k]) split their segments. */
static int rail_power(const st_track *t, double omega, const line_state *ls,
                      const st_rec_ws *ws, const st_power_flow_ws *pw,
                      const double complex *u, int r,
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
            p += herm_power(pw->hseg + 16 * b, ue, omega);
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
        double complex K1[16], K2[16];
        int rc = st_rec_split_segment(t, omega, pt, ws, K1, K2, err);
        if (rc != ST_OK)
            return rc;
        double complex u1[4] = {ue[0], ue[1], up[0], up[1]};
        double complex u2[4] = {up[0], up[1], ue[2], ue[3]};
        p += seg_power(K1, u1, omega) + seg_power(K2, u2, omega);
    }
    *out += p;
    return ST_OK;
}

/* Rail deflections at the fasteners of a cell field u, rail-major. */
static void fastener_ur(const st_track *t, const line_state *ls,
                        const double complex *u, double complex *ur)
{
    for (size_t i = 0; i < t->n_base; i++) {
        int f = t->base_fastener[i];
        if (f < 0)
            continue;
        for (int r = 0; r < ls->R; r++)
            ur[r * t->nf + f] = u[i * ls->nd + 2 * r];
    }
}

/* u_s = −(aI − K_r) u_r / b (zero on the rigid base). */
static void fastener_us(const st_track *t, const line_state *ls,
                        double complex a, double complex b,
                        const double complex *ur, double complex *us)
{
    int nk = ls->R * t->nf;
    double complex mib = t->bed ? -1.0 / b : 0.0, alpha = -mib, beta = mib * a;
    /* us = mib (a ur − K_r ur) */
    for (int p = 0; p < nk; p++)
        us[p] = ur[p];
    cblas_zgemv(CblasColMajor, CblasNoTrans, nk, nk, &alpha, ls->kfs, nk, ur,
                1, &beta, us, 1);
}

/* Position of fastener p (rail-major index) of cell m. */
static double fastener_pos(const st_track *t, long m, int p)
{
    return t->x0 + (double)m * t->period +
           (st_case_fastener_x(&t->c, p % t->nf) - t->x0);
}

static int near_force(double x, const double *fx, size_t n, double near_dist)
{
    for (size_t j = 0; j < n; j++)
        if (fabs(x - fx[j]) <= near_dist)
            return 1;
    return 0;
}

/* Fastener and bed power of a cell (index m) with base-node displacements u. */
static void fastener_power(const st_track *t, double omega,
                           const line_state *ls, const double complex *u,
                           long m, const double *fx, size_t n,
                           double near_dist, st_power_flow_ws *pw,
                           cell_power *cp)
{
    int nk = ls->R * t->nf;
    double complex a, b, c, *ur = pw->ur, *us = pw->us;
    st_fastener_port(&t->c.fastener, omega, &a, &b, &c);
    const st_fastener_params *fp = &t->c.fastener;
    int massless = !(fp->baseplate_mass > 0.0);
    double imk = fp->stiffness * fp->loss_factor + omega * fp->damping;
    fastener_ur(t, ls, u, ur);
    fastener_us(t, ls, a, b, ur, us);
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
        if (near_force(fastener_pos(t, m, p), fx, n, near_dist))
            cp->near += pb;
    }
}

/* Base-node displacements of a cell from its boundary values. */
static void from_boundary(const line_state *ls, const double complex *ub,
                          double complex *u)
{
    int nd = ls->nd, nb = 2 * nd, nt = ls->nt, ni = nt - nb;
    const double complex zero = 0.0, mone = -1.0;
    memcpy(u, ub, (size_t)nd * sizeof *u);
    memcpy(u + nt - nd, ub + nd, (size_t)nd * sizeof *u);
    cblas_zgemv(CblasColMajor, CblasNoTrans, ni, nb, &mone, ls->X, ni, ub, 1,
                &zero, u + nd, 1);
}

/* Cells without a force are driven only through their boundaries, so each
 * of their powers is a Hermitian form of the boundary displacements,
 * P = Re(u_Bᴴ M u_B).  The three M are built once per frequency from the
 * cell fields U_b of unit boundary displacements (u_I = −X e_b), with the
 * bilinear forms whose diagonals are the powers of rail_power and
 * fastener_power:
 *   rail   ½ω u1ᴴ H u2 per segment, H = (K − Kᴴ)/(2i),
 *   pads   ½ω Im(K_p) Δu1* Δu2 (massless), or ¼iω(f_r1* u_r2 − u_r1* f_r2)
 *          minus the bed's,
 *   bed    ¼iω (f_s1* u_s2 − u_s1* f_s2).
 * The fastener fields of the U_b stay in the workspace for the bed power
 * near the forces (near_bed).  Also fills pw->hseg for rail_power.
 *
 * A rail segment's K is symmetric, bit for bit (st_rail_wave_segment
 * symmetrises it), so H = (K − Kᴴ)/(2i) = Im K is real: the products with
 * it are real × complex, the same numbers as the complex products with a
 * zero imaginary part they replace (the powers bit for bit; callgrind, a
 * later design of the reference study: the power flow 0.38 → 0.29 G).
 * A K that is not symmetric is refused (ST_EINVAL).  The forms are
 * Hermitian and only their upper triangles are read (forms), so only those
 * are built. */
static int far_forms(const st_track *t, double omega, const line_state *ls,
                     const st_rec_ws *ws, st_power_flow_ws *pw,
                     double complex M[3][64], st_error *err)
{
    int nd = ls->nd, nb = 2 * nd, nt = ls->nt, ni = nt - nb, R = ls->R;
    int nk = R * t->nf, ck = pw->cap_nk;
    const st_fastener_params *fp = &t->c.fastener;
    int massless = !(fp->baseplate_mass > 0.0);
    double imk = fp->stiffness * fp->loss_factor + omega * fp->damping;
    double complex a, b, c;
    st_fastener_port(&t->c.fastener, omega, &a, &b, &c);
    for (int e = 0; e < nb; e++) {
        double complex *Ue = pw->U + (size_t)e * (size_t)pw->cap_nt;
        for (int i = 0; i < nd; i++) /* the boundaries; the interior below */
            Ue[i] = Ue[nt - nd + i] = 0.0;
        Ue[e < nd ? e : nt - nb + e] = 1.0;
        for (int i = 0; i < ni; i++)
            Ue[nd + i] = -ls->X[i + e * ni];
        double complex *ur = pw->fur + e * ck, *us = pw->fus + e * ck;
        fastener_ur(t, ls, Ue, ur);
        fastener_us(t, ls, a, b, ur, us);
        for (int p = 0; p < nk; p++) {
            pw->ffs[e * ck + p] = -(b * ur[p] + c * us[p]);
            pw->ffr[e * ck + p] = a * ur[p] + b * us[p];
        }
    }
    for (int q = 0; q < 3; q++)
        for (int k = 0; k < nb * nb; k++)
            M[q][k] = 0.0;
    /* rail: U_eᴴ H_cell U_f, H_cell the segments' H = (K − Kᴴ)/(2i)
     * assembled; Y = H_cell U first, then the upper triangle e ≤ f */
    size_t cnt = (size_t)pw->cap_nt;
    memset(pw->Y, 0, (size_t)nb * cnt * sizeof *pw->Y);
    for (size_t g = 0; g + 1 < t->n_base; g++) {
        const double complex *K = ws->kseg + 16 * g;
        double *H = pw->hseg + 16 * g;
        for (int j = 0; j < 4; j++)
            for (int i = 0; i <= j; i++) {
                if (K[i + 4 * j] != K[j + 4 * i])
                    ST_ERROR(err, ST_EINVAL, "power: rail segment %zu's "
                             "stiffness is not symmetric", g);
                H[i + 4 * j] = H[j + 4 * i] = cimag(K[i + 4 * j]);
            }
        for (int r = 0; r < R; r++) {
            int d[4] = {(int)g * nd + 2 * r, (int)g * nd + 2 * r + 1,
                        (int)(g + 1) * nd + 2 * r, (int)(g + 1) * nd + 2 * r + 1};
            for (int e = 0; e < nb; e++) {
                const double complex *Ue = pw->U + (size_t)e * cnt;
                double complex *Ye = pw->Y + (size_t)e * cnt;
                double complex w[4] = {Ue[d[0]], Ue[d[1]], Ue[d[2]], Ue[d[3]]};
                for (int i = 0; i < 4; i++)
                    Ye[d[i]] += H[i] * w[0] + H[i + 4] * w[1] +
                                H[i + 8] * w[2] + H[i + 12] * w[3];
            }
        }
    }
    for (int e = 0; e < nb; e++)
        for (int f = e; f < nb; f++) {
            const double complex *Ue = pw->U + (size_t)e * cnt;
            const double complex *Yf = pw->Y + (size_t)f * cnt;
            double complex v;
            cblas_zdotc_sub(nt, Ue, 1, Yf, 1, &v);
            M[0][e + nb * f] = 0.5 * omega * v;
        }
    for (int e = 0; e < nb; e++)
        for (int f = e; f < nb; f++) {
            double complex fast = 0.0, bed = 0.0;
            const double complex *ur1 = pw->fur + e * ck, *ur2 = pw->fur + f * ck;
            const double complex *us1 = pw->fus + e * ck, *us2 = pw->fus + f * ck;
            const double complex *fs1 = pw->ffs + e * ck, *fs2 = pw->ffs + f * ck;
            const double complex *fr1 = pw->ffr + e * ck, *fr2 = pw->ffr + f * ck;
            for (int p = 0; p < nk; p++) {
                double complex pb = 0.25 * I * omega *
                                    (conj(fs1[p]) * us2[p] - conj(us1[p]) * fs2[p]);
                bed += pb;
                if (massless)
                    fast += 0.5 * omega * imk * conj(ur1[p] - us1[p]) *
                            (ur2[p] - us2[p]);
                else
                    fast += 0.25 * I * omega * (conj(fr1[p]) * ur2[p] -
                                                conj(ur1[p]) * fr2[p]) -
                            pb;
            }
            M[1][e + nb * f] = fast;
            M[2][e + nb * f] = bed;
        }
    return ST_OK;
}

/* The three powers Re(xᴴ M_q x) of the Hermitian forms at once: the
 * diagonal plus twice the upper triangle. */
static void forms(const double complex M[3][64], const double complex *x,
                  int nb, cell_power *cp)
{
    double s[3] = {0, 0, 0};
    for (int c = 0; c < nb; c++) {
        double d = creal(x[c] * conj(x[c]));
        for (int q = 0; q < 3; q++)
            s[q] += creal(M[q][c + nb * c]) * d;
        for (int b = 0; b < c; b++) {
            double complex p = conj(x[b]) * x[c];
            for (int q = 0; q < 3; q++)
                s[q] += 2.0 * creal(M[q][b + nb * c] * p);
        }
    }
    cp->rail = s[0], cp->fast = s[1], cp->bed = s[2];
}

/* Bed power into the fasteners of cell m within near_dist of a force, the
 * cell driven through its boundary values ub: the fastener fields of the
 * unit boundary values (far_forms) superposed. */
static double near_bed(const st_track *t, double omega, const line_state *ls,
                       const st_power_flow_ws *pw, const double complex *ub,
                       long m, const double *fx, size_t n, double near_dist)
{
    int nb = 2 * ls->nd, nk = ls->R * t->nf, ck = pw->cap_nk;
    double s = 0.0;
    for (int p = 0; p < nk; p++) {
        if (!near_force(fastener_pos(t, m, p), fx, n, near_dist))
            continue;
        double complex us = 0.0, fs = 0.0;
        for (int e = 0; e < nb; e++) {
            us += pw->fus[e * ck + p] * ub[e];
            fs += pw->ffs[e * ck + p] * ub[e];
        }
        s += 0.5 * creal(conj(fs) * I * omega * us);
    }
    return s;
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

/* Power put in by the forces of a loaded cell with field u. */
static double input_power(const line_state *ls, double omega,
                          const double complex *u, const point_op *const *here,
                          const double complex *fk, int nk)
{
    int nd = ls->nd;
    double input = 0.0;
    for (int k = 0; k < nk; k++) {
        const point_op *q = here[k];
        for (int r = 0; r < ls->R; r++) {
            double complex w;
            if (q->node >= 0) {
                w = u[q->node * nd + 2 * r];
            } else {
                const double complex *ua = u + q->seg * nd + 2 * r;
                const double complex *ub = u + (q->seg + 1) * nd + 2 * r;
                w = q->T[0] * ua[0] + q->T[2] * ua[1] + q->T[4] * ub[0] +
                    q->T[6] * ub[1] + q->G[0] * fk[k];
            }
            input += 0.5 * creal(conj(fk[k]) * I * omega * w);
        }
    }
    return input;
}

int st_track_power_flow(const st_track *t, double f_hz, const st_point *pts,
                        const double complex *F, size_t n, double near_dist,
                        st_rec_ws *ws, st_power_flow_ws *pw,
                        st_power_parts *out, st_error *err)
{
    memset(out, 0, sizeof *out);
    double omega = 2.0 * M_PI * f_hz;
    if (n < 1 || n > pw->max_forces)
        ST_ERROR(err, ST_EINVAL, "power: %zu forces; the power workspace "
                 "holds 1 to %zu (st_power_flow_ws_alloc)", n, pw->max_forces);
    int rc = st_rec_begin(t, f_hz, n, n, ws, err);
    if (rc == ST_OK)
        rc = st_rec_prepare_points(t, omega, pts, n, pts, n, ws, err);
    if (rc == ST_OK)
        rc = st_rec_prepare_lines(t, omega, ST_LOAD_SYMMETRIC, ws, err);
    if (rc != ST_OK)
        return rc;
    line_state *ls = &ws->line[0];
    int nd = ls->nd, nt = ls->nt, nb = 2 * nd, R = ls->R;
    if (nt > pw->cap_nt || R * t->nf > pw->cap_nk)
        ST_ERROR(err, ST_EINVAL, "power: the workspace was allocated for "
                 "another track (%d cell DOFs, capacity %d)", nt, pw->cap_nt);
    const point_op *pf = ws->pts;
    double *fx = pw->fx;
    long cmin = pf[0].cell, cmax = pf[0].cell;
    for (size_t j = 0; j < n; j++) {
        fx[j] = pts[j].x;
        cmin = pf[j].cell < cmin ? pf[j].cell : cmin;
        cmax = pf[j].cell > cmax ? pf[j].cell : cmax;
    }
    /* loaded-cell solutions of every force, scaled by its amplitude: those
     * the receptance of the same forces at this frequency left in the
     * workspace, or solved here */
    double complex *uj = pw->uj, *u = pw->u;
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
                return rc;
        }
        cblas_zscal(nt, &F[j], uj + j * nt, 1);
    }
    /* Boundary values of the cells cmin − 1 .. cmax + 1 (slot m − cmin + 1)
     * from the forces left of them (Rr) and right of them (Rl), carried
     * one cell at a time: each force's field is free of loads beyond its
     * own cell, so the sums propagate as one. */
    size_t span = (size_t)(cmax - cmin) + 3;
    if (span > pw->cap_run) {
        double complex *g = realloc(pw->run, 16 * span * sizeof *g);
        if (!g)
            ST_ERROR(err, ST_ENOMEM, "power: out of memory (forces over %zu "
                     "cells)", span - 2);
        pw->run = g;
        pw->cap_run = span;
    }
    double complex *Rr = pw->run, *Rl = pw->run + 8 * span;
    memset(pw->run, 0, 16 * span * sizeof *pw->run);
    for (size_t k = 1; k + 1 < span; k++) { /* cell m = cmin + k − 1 */
        long m = cmin + (long)k - 1;
        double complex ub[8];
        st_rec_far_boundary(ls, Rr + 8 * k + nd, 0, 1, Rr + 8 * (k + 1));
        for (size_t j = 0; j < n; j++)
            if (pf[j].cell == m) {
                st_rec_far_boundary(ls, uj + j * nt + nt - nd, 0, 1, ub);
                for (int d = 0; d < nb; d++)
                    Rr[8 * (k + 1) + d] += ub[d];
            }
    }
    for (size_t k = span - 2; k >= 1; k--) {
        long m = cmin + (long)k - 1;
        double complex ub[8];
        st_rec_far_boundary(ls, Rl + 8 * k, 0, 0, Rl + 8 * (k - 1));
        for (size_t j = 0; j < n; j++)
            if (pf[j].cell == m) {
                st_rec_far_boundary(ls, uj + j * nt, 0, 0, ub);
                for (int d = 0; d < nb; d++)
                    Rl[8 * (k - 1) + d] += ub[d];
            }
    }
    double complex Mf[3][64];
    if ((rc = far_forms(t, omega, ls, ws, pw, Mf, err)) != ST_OK)
        return rc;
    double input = 0.0, total = 0.0;
    cell_power sum = {0, 0, 0, 0};
    long cells = 0;
    /* Cells in [cmin, cmax], then outwards to the right and to the left. */
    for (int dir = 0; dir < 3 && rc == ST_OK; dir++) {
        long m = dir == 0 ? cmin : dir == 1 ? cmax + 1 : cmin - 1;
        int quiet = 0;
        double complex ubsum[8];
        for (;; m += dir == 2 ? -1 : 1) {
            if (dir == 0 && m > cmax)
                break;
            int nk = 0;
            if (dir == 0 || m == cmax + 1 || m == cmin - 1) {
                /* the carried sums of the forces left and right of m */
                size_t k = (size_t)(m - cmin + 1);
                for (int d = 0; d < nb; d++)
                    ubsum[d] = Rr[8 * k + d] + Rl[8 * k + d];
                for (size_t j = 0; j < n; j++)
                    if (pf[j].cell == m) {
                        pw->here[nk] = &pf[j];
                        pw->fk[nk++] = F[j];
                    }
            } else { /* one more cell out: the sum carried along */
                double complex ub[8];
                st_rec_far_boundary(ls, dir == 1 ? ubsum + nd : ubsum, 0,
                                    dir == 1, ub);
                memcpy(ubsum, ub, sizeof ub);
            }
            cell_power cp = {0, 0, 0, 0};
            if (nk > 0) { /* a loaded cell: its whole field */
                if ((size_t)nk < n) {
                    from_boundary(ls, ubsum, u);
                } else {
                    memset(u, 0, (size_t)nt * sizeof *u);
                }
                for (size_t j = 0; j < n; j++)
                    if (pf[j].cell == m)
                        for (int d = 0; d < nt; d++)
                            u[d] += uj[j * nt + d];
                for (int r = 0; r < R && rc == ST_OK; r++)
                    rc = rail_power(t, omega, ls, ws, pw, u, r, pw->here,
                                    pw->fk, nk, &cp.rail, err);
                fastener_power(t, omega, ls, u, m, fx, n, near_dist, pw, &cp);
                input += input_power(ls, omega, u, pw->here, pw->fk, nk);
            } else {
                forms(Mf, ubsum, nb, &cp);
                if (!far_cell(t, m, fx, n, near_dist))
                    cp.near = near_bed(t, omega, ls, pw, ubsum, m, fx, n,
                                       near_dist);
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

int st_track_power(const st_track *t, double f_hz, const st_point *pts,
                   const double complex *F, size_t n, double near_dist,
                   st_rec_ws *ws, st_power_parts *out, st_error *err)
{
    st_power_flow_ws *pw = st_power_flow_ws_alloc(t, n > 0 ? n : 1, err);
    if (!pw)
        return err->code ? err->code : ST_ENOMEM;
    int rc = st_track_power_flow(t, f_hz, pts, F, n, near_dist, ws, pw, out,
                                 err);
    st_power_flow_ws_free(pw);
    return rc;
}
