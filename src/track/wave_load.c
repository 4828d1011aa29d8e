/* src/track/wave_load.c — response of the infinite periodic track to a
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
#include <stdlib.h>
#include <string.h>

#include <cblas.h>

#include "track_impl.h"

typedef struct {
    double complex W, Psi, Q, M; /* particular field at x = 0 of its phase */
} wave_part;

static inline __attribute__((always_inline)) wave_part
particular(const st_rail_params *r, double omega, double k)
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

/* The equivalent nodal loads K d_p − F_p of a base segment without the
 * phase e^{−iκ(x0 + s_b)} of its start: d_p = (W, Ψ, eW, eΨ), F_p =
 * (−Q, −M, eQ, eM), e = e^{−iκh_b}.  They depend on the segment's length
 * only, so a run of equal segments (every span is cut into equal ones)
 * shares them: the caller keeps the last length's. */
static inline __attribute__((always_inline)) void
segment_load_shape(const wave_part *wp, const double complex *K,
                               double complex e, double complex g[4])
{
    double complex dp[4] = {wp->W, wp->Psi, e * wp->W, e * wp->Psi};
    double complex fp[4] = {-wp->Q, -wp->M, e * wp->Q, e * wp->M};
    for (int i = 0; i < 4; i++) {
        double complex v = -fp[i];
        for (int j = 0; j < 4; j++)
            v += K[i + 4 * j] * dp[j];
        g[i] = v;
    }
}

/* Add the loads ph·g of base segment b to the cell load vector u (every
 * rail of the line loaded alike). */
static inline __attribute__((always_inline)) void
segment_loads(const double complex g[4], double complex ph,
                          size_t b, int R, int nd, double complex *u)
{
    if (R == 1) { /* nd = 2: the segment's four DOFs are contiguous */
        for (int i = 0; i < 4; i++)
            u[2 * b + (size_t)i] += ph * g[i];
        return;
    }
    for (int i = 0; i < 4; i++) {
        double complex v = ph * g[i];
        int node = (int)b + i / 2;
        for (int r = 0; r < R; r++)
            u[node * nd + 2 * r + i % 2] += v;
    }
}

/* The periodic part p(x) = e^{iκx} u(x) for the uniform wavenumbers
 * κ_q = k0 + q dk, q < n_kappa (the moving-load integral's lattice):
 *     p = e^{iκ(x0+s)} d                               on a node,
 *     p = W + e^{iκ(x0+s)} T d − e^{iκ d1} T d_p⁰       inside a segment
 * (d the cell solution, d_p⁰ the particular end values without their
 * phase, d1 the distance from the segment start).  All κ share the
 * frequency's factorisations, and their cell solves are batched (one
 * condensation product, one interior back-substitution with n_kappa right
 * sides, one interior update).  The phases advance by one complex product
 * per κ and are re-seeded exactly every PHASE_RESEED steps, so rounding
 * does not accumulate. */
#define PHASE_RESEED 32

size_t st_wave_load_scratch(const st_track *t, size_t n_resp, size_t n_kappa)
{
    size_t nt = 4 * t->n_base; /* two rails at most */
    /* points 2 n_resp (their distinct d1), segments 4 n_base (phases),
     * cells nt, boundaries 8, W and Ψ 2, and
     * the segments' node phases and e^{−iκh} 2 n_base per κ; the
     * response points' block of PHASE_RESEED κ: their segments' end
     * values d − d_p (8 n_base, two rails at most) and n_resp phases per
     * κ */
    return 2 * n_resp + 4 * t->n_base +
           (8 * t->n_base + n_resp) * PHASE_RESEED +
           (nt + 8 + 2 + 2 * t->n_base) * n_kappa;
}

/* z[0..1] = e^{iκa}, e^{iκb}, re-seeded or advanced by their steps
 * z[2..3] (set once per call). */
static inline __attribute__((always_inline)) void
phase_step(double complex *z, double sa, double sb, double k, int reseed)
{
    if (reseed) {
        z[0] = cexp(I * k * sa);
        z[1] = cexp(I * k * sb);
    } else {
        z[0] *= z[2];
        z[1] *= z[3];
    }
}

ST_HOT_CLONES
int st_wave_load_periodic(const st_track *t, double f_hz, double k0,
                          double dk, size_t n_kappa, const st_point *resp,
                          size_t n_resp, st_rec_ws *ws, double complex *p,
                          double complex *scratch, st_error *err)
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
    int nd = ls->nd, nb = 2 * nd, nt = ls->nt, ni = nt - nb, R = ls->R;
    size_t nseg = t->n_base - 1, nk = n_kappa;
    double complex *zp = scratch;                 /* 2 n_resp: points */
    double complex *zs = zp + 2 * n_resp;         /* 4 n_base: segments */
    double complex *U = zs + 4 * t->n_base;       /* nt × nk: cells */
    double complex *G = U + (size_t)nt * nk;      /* nb × nk: boundary */
    double complex *WP = G + (size_t)nb * nk;     /* 2 × nk: W, Ψ */
    double complex *ZS = WP + 2 * nk;             /* 2 nseg × nk: phases */
    /* the phase steps e^{−iκ dk(x0 + s_b)}, e^{−iκ dk h_b} depend on the
     * segment only: once per call (they were recomputed at every
     * re-seed, the same values) */
    for (size_t b = 0; b < nseg; b++) {
        double h = t->base_s[b + 1] - t->base_s[b];
        zs[4 * b + 2] = cexp(-I * dk * (t->x0 + t->base_s[b]));
        zs[4 * b + 3] = cexp(-I * dk * h);
    }
    /* 1. equivalent nodal loads of every κ */
    memset(U, 0, (size_t)nt * nk * sizeof *U);
    for (size_t q = 0; q < nk; q++) {
        double k = k0 + dk * (double)q;
        wave_part wp = particular(&t->c.rail, omega, k);
        WP[2 * q] = wp.W;
        WP[2 * q + 1] = wp.Psi;
        double complex *u = U + q * (size_t)nt, g[4];
        double h_last = -1.0;
        for (size_t b = 0; b < nseg; b++) {
            double complex *z = zs + 4 * b;
            double h = t->base_s[b + 1] - t->base_s[b];
            phase_step(z, -(t->x0 + t->base_s[b]), -h, k,
                       q % PHASE_RESEED == 0);
            ZS[2 * (b + q * nseg)] = z[0];
            ZS[2 * (b + q * nseg) + 1] = z[1];
            if (fabs(h - h_last) > 1e-12 * h) {
                segment_load_shape(&wp, ws->kseg + 16 * b, z[1], g);
                h_last = h;
            }
            segment_loads(g, z[0], b, R, nd, u);
        }
    }
    /* 2. condensed boundary loads g = f_B − Xᵀ f_I */
    for (size_t q = 0; q < nk; q++)
        for (int a = 0; a < nb; a++)
            G[a + q * nb] = U[q * nt + (a < nd ? a : nt - nb + a)];
    const double complex one = 1.0, mone = -1.0;
    cblas_zgemm(CblasColMajor, CblasTrans, CblasNoTrans, nb, (int)nk, ni, &mone,
                ls->X, ni, U + nd, nt, &one, G, nb);
    /* 3. Floquet closure per κ: u_B = (u_L, λ u_L) into G (the nd × nd
     * system by st_small_zsolve: LAPACKE_zgesv_work's call overhead was
     * several times its arithmetic) */
    for (size_t q = 0; q < nk; q++) {
        double k = k0 + dk * (double)q;
        double complex lam = cexp(-I * k * t->period), il = conj(lam);
        double complex M[16], rhs[4], *g = G + q * nb;
        for (int j = 0; j < nd; j++) {
            for (int i = 0; i < nd; i++)
                M[i + j * nd] = ls->A[i + j * nd] + ls->C[i + j * nd] +
                                lam * ls->B[i + j * nd] + il * ls->B[j + i * nd];
            rhs[j] = g[j] + il * g[nd + j];
        }
        if (st_small_zsolve(nd, M, 1, rhs))
            ST_ERROR(err, ST_ESING, "travelling-wave load: Floquet cell "
                     "singular at kappa = %g rad/m", k);
        for (int j = 0; j < nd; j++) {
            g[j] = rhs[j];
            g[nd + j] = lam * rhs[j];
        }
    }
    /* 4. interior: u_I = D_II⁻¹ f_I − X u_B, all κ at once */
    if (st_interior_solve(&ls->in, U + nd, nt, (int)nk) != ST_OK)
        ST_ERROR(err, ST_ESING, "travelling-wave load: interior solve failed");
    cblas_zgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, ni, (int)nk, nb,
                &mone, ls->X, ni, G, nb, &one, U + nd, nt);
    for (size_t q = 0; q < nk; q++)
        for (int j = 0; j < nd; j++) {
            U[q * nt + j] = G[q * nb + j];
            U[q * nt + nt - nd + j] = G[q * nb + nd + j];
        }
    /* 5. the response points, in blocks of the re-seed's PHASE_RESEED κ
     * with the κ innermost (contiguous, vectorised).  Per segment b (and
     * rail) and κ the phase-free end values r_b = e^{iκ(x0+s_b)} d − d_p⁰
     * are formed once; a point at d1 in it then reads
     * p = W + e^{iκd1} (T r_b), a node e^{iκ(x0+s)} d.  The phases
     * e^{iκd1} are those of the distinct d1 (two for the 81 positions of
     * the reference cell's equal segments), by the same recurrence and
     * re-seeds as per point before.  Non-finite values are caught by one
     * running sum of 0·v (NaN for an inf or NaN, never an overflow). */
    enum { BQ = PHASE_RESEED };
    double complex *RB = ZS + 2 * nseg * nk;      /* 4 nseg R × BQ */
    double complex *ZD = RB + 4 * nseg * (size_t)R * BQ; /* n_resp × BQ */
    int *dix = (int *)zp;                    /* the point's distinct d1 */
    double *dval = (double *)zp + n_resp;    /* the distinct d1 */
    size_t nd1 = 0;
    for (size_t i = 0; i < n_resp; i++) {
        const point_op *qp = &pr[i];
        dix[i] = -1;
        if (qp->node >= 0)
            continue;
        double d1 = qp->s - t->base_s[qp->seg];
        size_t j = 0;
        while (j < nd1 && dval[j] != d1)
            j++;
        if (j == nd1)
            dval[nd1++] = d1;
        dix[i] = (int)j;
    }
    double bad = 0.0;
    for (size_t q0 = 0; q0 < nk; q0 += BQ) {
        size_t nq = nk - q0 < BQ ? nk - q0 : BQ;
        for (size_t c = 0; c < nq; c++) {
            size_t q = q0 + c;
            const double complex *cell = U + q * (size_t)nt;
            const double complex *zq = ZS + 2 * q * nseg;
            double complex W = WP[2 * q], Psi = WP[2 * q + 1];
            for (size_t b = 0; b < nseg; b++) {
                double complex zn = conj(zq[2 * b]), e = zq[2 * b + 1];
                double complex eW = e * W, ePsi = e * Psi;
                for (int r = 0; r < R; r++) {
                    const double complex *ca = cell + b * nd + 2 * r;
                    double complex *o = RB + 4 * (b * R + r) * BQ + c;
                    o[0] = zn * ca[0] - W;
                    o[BQ] = zn * ca[1] - Psi;
                    o[2 * BQ] = zn * ca[nd] - eW;
                    o[3 * BQ] = zn * ca[nd + 1] - ePsi;
                }
            }
        }
        double k = k0 + dk * (double)q0;
        for (size_t j = 0; j < nd1; j++) {
            double complex *z = ZD + j * BQ;
            double complex st = cexp(I * dk * dval[j]);
            z[0] = cexp(I * k * dval[j]);
            for (size_t c = 1; c < nq; c++)
                z[c] = z[c - 1] * st;
        }
        for (size_t i = 0; i < n_resp; i++) {
            const point_op *qp = &pr[i];
            int r = R == 2 ? qp->rail : 0;
            double complex *out = p + i + q0 * n_resp;
            if (qp->node >= 0) {
                const double complex *cn = U + q0 * (size_t)nt +
                                           (size_t)(qp->node * nd + 2 * r);
                const double complex *zn = ZS + 2 * (q0 * nseg +
                                                     (size_t)qp->node);
                double bl = 0.0;
                for (size_t c = 0; c < nq; c++) {
                    double complex v = conj(zn[2 * c * nseg]) * cn[c * nt];
                    bl += 0.0 * creal(v) + 0.0 * cimag(v);
                    out[c * n_resp] = v;
                }
                bad += bl;
                continue;
            }
            const double complex *o = RB + 4 * ((size_t)qp->seg * R + r) * BQ;
            const double complex *z = ZD + (size_t)dix[i] * BQ;
            const double complex *w = WP + 2 * q0;
            double complex T0 = qp->T[0], T1 = qp->T[2], T2 = qp->T[4],
                           T3 = qp->T[6];
            double bl = 0.0; /* per point: one chain through all the
                              * points serialised the loop (perf) */
            for (size_t c = 0; c < nq; c++) {
                double complex v = w[2 * c] +
                                   z[c] * (T0 * o[c] + T1 * o[BQ + c] +
                                           T2 * o[2 * BQ + c] +
                                           T3 * o[3 * BQ + c]);
                bl += 0.0 * creal(v) + 0.0 * cimag(v);
                out[c * n_resp] = v;
            }
            bad += bl;
        }
    }
    if (!isfinite(bad))
        for (size_t q = 0; q < nk; q++)
            for (size_t i = 0; i < n_resp; i++)
                if (!isfinite(creal(p[i + q * n_resp])) ||
                    !isfinite(cimag(p[i + q * n_resp])))
                    ST_ERROR(err, ST_ENAN, "travelling-wave load at %g Hz, "
                             "kappa = %g rad/m: response not finite", f_hz,
                             k0 + dk * (double)q);
    return ST_OK;
}

int st_wave_load_response(const st_track *t, double f_hz, double k0,
                          double dk, size_t n_kappa, const st_point *resp,
                          size_t n_resp, st_rec_ws *ws, double complex *u,
                          st_error *err)
{
    double complex *scr =
        malloc(st_wave_load_scratch(t, n_resp, n_kappa) * sizeof *scr);
    if (!scr)
        ST_ERROR(err, ST_ENOMEM, "travelling-wave load: out of memory");
    int rc = st_wave_load_periodic(t, f_hz, k0, dk, n_kappa, resp, n_resp, ws,
                                   u, scr, err);
    free(scr);
    if (rc != ST_OK)
        return rc;
    for (size_t q = 0; q < n_kappa; q++)
        for (size_t i = 0; i < n_resp; i++)
            u[i + q * n_resp] *= cexp(-I * (k0 + dk * (double)q) * resp[i].x);
    return ST_OK;
}
