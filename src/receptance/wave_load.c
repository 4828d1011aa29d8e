/* src/receptance/wave_load.c — response of the infinite periodic track to a
 * travelling-wave load q(x) = e^{−iκx} (N/m on each rail) at frequency ω:
 * the building block of the moving-load Green's function (Sheng, Jones &
 * Thompson 2005; docs/MOVING.md).
 *
 * The response is Floquet-periodic, u(x + L_u) = λ u(x), λ = e^{−iκL_u}, so
 * one cell carries it.  On each exact rail segment the load has the
 * particular solution w_p = W e^{−iκx}, ψ_p = Ψ e^{−iκx} of
 *     κGA (w'' − ψ') + ρA ω² w + q = 0,   EI ψ'' + κGA (w' − ψ) + ρI ω² ψ = 0,
 *     W = N / D,  Ψ = −iκ κGA W / N,
 *     N = EI κ² + κGA − ρI ω²,  D = (κGA κ² − ρA ω²) N − (κGA)² κ²
 * (the free rail's own answer), and the segment's end forces are
 * K (d − d_p) + F_p, F_p the end forces of the particular field.  The cell
 * thus sees the equivalent nodal loads f = Σ_seg (K d_p − F_p); condensed
 * on its boundaries (g = f_B − Xᵀ f_I) and closed by periodicity, the left
 * boundary solves
 *     (A + C + λ B + λ⁻¹ Bᵀ) u_L = g_L + λ⁻¹ g_R,
 * the interior u_I = D_II⁻¹ f_I − X u_B, and a point inside a segment reads
 * w = T (d − d_p) + w_p: exact, like the point receptances, and sharing the
 * frequency's set-up (segment stiffnesses, condensed cell, shape functions)
 * across every κ. */
#include <math.h>
#include <string.h>

#include <lapacke.h>

#include "receptance_impl.h"

typedef struct {
    double complex W, Psi, Q, M; /* particular field at x = 0 of its phase */
} wave_part;

static wave_part particular(const st_rail_params *r, double omega, double k)
{
    double area = r->mass / r->density;
    double g = r->youngs_modulus / (2.0 * (1.0 + r->poisson_ratio));
    double complex loss = 1.0 + I * r->loss_factor;
    double complex ei = r->youngs_modulus * r->second_moment * loss;
    double complex kga = r->shear_coefficient * g * area * loss;
    double ra = r->mass, ri = r->density * r->second_moment, w2 = omega * omega;
    double complex N = ei * k * k + kga - ri * w2;
    double complex D = (kga * k * k - ra * w2) * N - kga * kga * k * k;
    wave_part p;
    double complex sig = -I * k;
    p.W = N / D;
    p.Psi = kga * sig * p.W / N;
    p.Q = kga * (sig * p.W - p.Psi); /* Q = κGA (w' − ψ) */
    p.M = ei * sig * p.Psi;          /* M = EI ψ' */
    return p;
}

/* Particular end values d_p and end forces F_p of base segment b. */
static void segment_particular(const st_track *t, const wave_part *wp,
                               double k, size_t b, double complex dp[4],
                               double complex fp[4])
{
    double s0 = t->base_s[b], h = t->base_s[b + 1] - s0;
    double complex ph = cexp(-I * k * (t->x0 + s0)), e = cexp(-I * k * h);
    dp[0] = ph * wp->W;
    dp[1] = ph * wp->Psi;
    dp[2] = ph * e * wp->W;
    dp[3] = ph * e * wp->Psi;
    fp[0] = -ph * wp->Q;
    fp[1] = -ph * wp->M;
    fp[2] = ph * e * wp->Q;
    fp[3] = ph * e * wp->M;
}

/* Displacements of the base cell (nt DOFs, into u) under e^{−iκx}. */
static int cell_solve(const st_track *t, const st_rec_ws *ws,
                      const line_state *ls, const wave_part *wp, double k,
                      double complex *u, st_error *err)
{
    int nd = ls->nd, nb = 2 * nd, nt = ls->nt, ni = nt - nb, R = ls->R;
    memset(u, 0, (size_t)nt * sizeof *u);
    for (size_t b = 0; b + 1 < t->n_base; b++) {
        double complex dp[4], fp[4];
        segment_particular(t, wp, k, b, dp, fp);
        const double complex *K = ws->kseg + 16 * b;
        for (int i = 0; i < 4; i++) {
            double complex v = -fp[i];
            for (int j = 0; j < 4; j++)
                v += K[i + 4 * j] * dp[j];
            int node = (int)b + i / 2;
            for (int r = 0; r < R; r++)
                u[node * nd + 2 * r + i % 2] += v;
        }
    }
    /* condense on the boundaries and close the cell by periodicity */
    double complex g[8], M[16], rhs[4];
    for (int a = 0; a < nb; a++) {
        double complex v = a < nd ? u[a] : u[nt - nb + a];
        for (int i = 0; i < ni; i++)
            v -= ls->X[i + a * ni] * u[nd + i];
        g[a] = v;
    }
    double complex lam = cexp(-I * k * t->period), il = 1.0 / lam;
    for (int j = 0; j < nd; j++) {
        for (int i = 0; i < nd; i++)
            M[i + j * nd] = ls->A[i + j * nd] + ls->C[i + j * nd] +
                            lam * ls->B[i + j * nd] + il * ls->B[j + i * nd];
        rhs[j] = g[j] + il * g[nd + j];
    }
    lapack_int piv[4];
    if (LAPACKE_zgesv_work(LAPACK_COL_MAJOR, nd, 1, M, nd, piv, rhs, nd) != 0)
        ST_ERROR(err, ST_ESING, "travelling-wave load: Floquet cell singular "
                 "at kappa = %g rad/m", k);
    double complex ub[8];
    for (int j = 0; j < nd; j++) {
        ub[j] = rhs[j];
        ub[nd + j] = lam * rhs[j];
    }
    if (LAPACKE_zgetrs_work(LAPACK_COL_MAJOR, 'N', ni, 1, ls->lu, ni, ls->piv,
                            u + nd, nt) != 0)
        ST_ERROR(err, ST_ESING, "travelling-wave load: interior solve failed");
    for (int i = 0; i < ni; i++) {
        double complex v = 0.0;
        for (int a = 0; a < nb; a++)
            v += ls->X[i + a * ni] * ub[a];
        u[nd + i] -= v;
    }
    for (int j = 0; j < nd; j++) {
        u[j] = ub[j];
        u[nt - nd + j] = ub[nd + j];
    }
    return ST_OK;
}

/* w at point q (its cell's Floquet factor applied) from the cell solution. */
static double complex point_w(const st_track *t, const line_state *ls,
                              const wave_part *wp, double k,
                              const point_op *q, int r,
                              const double complex *u)
{
    int nd = ls->nd;
    double complex w;
    if (q->node >= 0) {
        w = u[q->node * nd + 2 * r];
    } else {
        double complex dp[4], fp[4];
        segment_particular(t, wp, k, (size_t)q->seg, dp, fp);
        int a = q->seg * nd + 2 * r, b = (q->seg + 1) * nd + 2 * r;
        w = wp->W * cexp(-I * k * (t->x0 + q->s)) +
            q->T[0] * (u[a] - dp[0]) + q->T[2] * (u[a + 1] - dp[1]) +
            q->T[4] * (u[b] - dp[2]) + q->T[6] * (u[b + 1] - dp[3]);
    }
    return w * cexp(-I * k * t->period * (double)q->cell);
}

int st_wave_load_response(const st_track *t, double f_hz, const double *kappa,
                          size_t n_kappa, const st_point *resp, size_t n_resp,
                          st_rec_ws *ws, double complex *u, st_error *err)
{
    double omega = 2.0 * M_PI * f_hz;
    int rc = st_rec_begin(t, f_hz, 0, n_resp, ws, err);
    if (rc == ST_OK)
        rc = st_rec_prepare_points(t, omega, NULL, 0, resp, n_resp, ws, err);
    if (rc == ST_OK)
        rc = st_rec_prepare_lines(t, omega, ST_LOAD_SYMMETRIC, ws, err);
    if (rc != ST_OK)
        return rc;
    ws->n_last = 0; /* ws->u is overwritten below */
    const line_state *ls = &ws->line[0];
    const point_op *pr = ws->pts + ws->max_points;
    double complex *cell = ws->u;
    for (size_t q = 0; q < n_kappa; q++) {
        if (!isfinite(kappa[q]))
            ST_ERROR(err, ST_EINVAL, "travelling-wave load: kappa not finite");
        wave_part wp = particular(&t->c.rail, omega, kappa[q]);
        rc = cell_solve(t, ws, ls, &wp, kappa[q], cell, err);
        if (rc != ST_OK)
            return rc;
        for (size_t i = 0; i < n_resp; i++) {
            int r = ls->R == 2 ? pr[i].rail : 0;
            double complex w = point_w(t, ls, &wp, kappa[q], &pr[i], r, cell);
            if (!isfinite(creal(w)) || !isfinite(cimag(w)))
                ST_ERROR(err, ST_ENAN, "travelling-wave load at %g Hz, kappa "
                         "= %g rad/m: response not finite", f_hz, kappa[q]);
            u[i + q * n_resp] = w;
        }
    }
    return ST_OK;
}

/* The periodic part p(x) = e^{iκx} u(x) for the uniform wavenumbers
 * κ_q = k0 + q dk, q < n_kappa (the moving-load integral's lattice):
 *     p = e^{iκ(x0+s)} d                               on a node,
 *     p = W + e^{iκ(x0+s)} T d − e^{iκ d1} T d_p⁰       inside a segment
 * (d the cell solution, d_p⁰ the particular end values without their
 * phase, d1 the distance from the segment start).  The phases advance by
 * one complex product per κ and are re-seeded exactly every PHASE_RESEED
 * steps, so rounding does not accumulate. */
#define PHASE_RESEED 32

int st_wave_load_periodic(const st_track *t, double f_hz, double k0,
                          double dk, size_t n_kappa, const st_point *resp,
                          size_t n_resp, st_rec_ws *ws, double complex *p,
                          double complex *phase, st_error *err)
{
    double omega = 2.0 * M_PI * f_hz;
    int rc = st_rec_begin(t, f_hz, 0, n_resp, ws, err);
    if (rc == ST_OK)
        rc = st_rec_prepare_points(t, omega, NULL, 0, resp, n_resp, ws, err);
    if (rc == ST_OK)
        rc = st_rec_prepare_lines(t, omega, ST_LOAD_SYMMETRIC, ws, err);
    if (rc != ST_OK)
        return rc;
    if (!isfinite(k0) || !isfinite(dk))
        ST_ERROR(err, ST_EINVAL, "travelling-wave load: kappa not finite");
    ws->n_last = 0;
    const line_state *ls = &ws->line[0];
    const point_op *pr = ws->pts + ws->max_points;
    double complex *cell = ws->u;
    int nd = ls->nd;
    /* phase[6 i ..]: e^{iκ(x0+s)}, e^{iκ d1}, e^{−iκh} (h: the segment's
     * length) and their steps */
    for (size_t q = 0; q < n_kappa; q++) {
        double k = k0 + dk * (double)q;
        int reseed = q % PHASE_RESEED == 0;
        for (size_t i = 0; i < n_resp; i++) {
            double complex *z = phase + 6 * i;
            double xs = t->x0 + pr[i].s;
            int sg = pr[i].seg;
            double d1 = pr[i].node >= 0 ? 0.0 : pr[i].s - t->base_s[sg];
            double h = pr[i].node >= 0 ? 0.0 : t->base_s[sg + 1] - t->base_s[sg];
            if (reseed) {
                z[0] = cexp(I * k * xs);
                z[1] = cexp(I * k * d1);
                z[2] = cexp(-I * k * h);
                z[3] = cexp(I * dk * xs);
                z[4] = cexp(I * dk * d1);
                z[5] = cexp(-I * dk * h);
            } else {
                z[0] *= z[3];
                z[1] *= z[4];
                z[2] *= z[5];
            }
        }
        wave_part wp = particular(&t->c.rail, omega, k);
        rc = cell_solve(t, ws, ls, &wp, k, cell, err);
        if (rc != ST_OK)
            return rc;
        for (size_t i = 0; i < n_resp; i++) {
            const point_op *qp = &pr[i];
            const double complex *z = phase + 6 * i;
            int r = ls->R == 2 ? qp->rail : 0;
            double complex v;
            if (qp->node >= 0) {
                v = z[0] * cell[qp->node * nd + 2 * r];
            } else {
                double complex e = z[2];
                int a0 = qp->seg * nd + 2 * r, b0 = (qp->seg + 1) * nd + 2 * r;
                double complex td = qp->T[0] * cell[a0] + qp->T[2] * cell[a0 + 1] +
                                    qp->T[4] * cell[b0] + qp->T[6] * cell[b0 + 1];
                double complex tp = (qp->T[0] + qp->T[4] * e) * wp.W +
                                    (qp->T[2] + qp->T[6] * e) * wp.Psi;
                v = wp.W + z[0] * td - z[1] * tp;
            }
            if (!isfinite(creal(v)) || !isfinite(cimag(v)))
                ST_ERROR(err, ST_ENAN, "travelling-wave load at %g Hz, kappa "
                         "= %g rad/m: response not finite", f_hz, k);
            p[i + q * n_resp] = v;
        }
    }
    return ST_OK;
}
