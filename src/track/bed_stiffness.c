/* src/track/bed_stiffness.c — what the rail feels at the fasteners of
 * one unit: the fasteners in series with the track bed (MODEL.md §2–3).
 *
 * The track bed is its modal compliance at the fastener nodes,
 *     H(p,q) = Σ_i φ_i(p) φ_i(q) / (m_i (ω_i² + i η_i ω_i² − ω² + 2iζ_i ω_i ω)),
 * and a fastener is a two-port between rail and bed, [a b; b c]: a = c = K_p,
 * b = −K_p for a massless pad, or the condensed upper pad + baseplate mass +
 * lower pad.  Eliminating the bed nodes gives the rail-node stiffness
 *     K_r = a I − b² (I + c H)⁻¹ H,
 * which needs no inverse of H (singular for a rigid bed, H = 0: K_r = a I)
 * and no inverse of the compliance I/K_p + H.  The line kinds fold the two
 * rails: symmetric H_LL + H_LR, antisymmetric H_LL − H_LR, or full. */
#include <math.h>
#include <string.h>

#include <cblas.h>
#include <lapacke.h>

#include "track_impl.h"

/* The fastener two-port at omega. */
void st_fastener_port(const st_fastener_params *f, double omega,
                          double complex *a, double complex *b,
                          double complex *c)
{
    double complex k1 = f->stiffness * (1.0 + I * f->loss_factor) +
                        I * omega * f->damping;
    if (!(f->baseplate_mass > 0.0)) {
        *a = *c = k1;
        *b = -k1;
        return;
    }
    double complex k2 = f->lower_stiffness * (1.0 + I * f->lower_loss_factor) +
                        I * omega * f->lower_damping;
    double complex den = k1 + k2 - omega * omega * f->baseplate_mass;
    *a = k1 - k1 * k1 / den;
    *b = -k1 * k2 / den;
    *c = k2 - k2 * k2 / den;
}

/* Modal compliance of the bed at the fastener nodes, folded per kind:
 * H = Φ diag(g) Ψᵀ with g_i the modal receptances, Φ the shapes at the
 * left rail's fasteners (both rails' for the full line) and Ψ the folded
 * ones (t->bed_fold) — its real and imaginary parts from one real product
 * [Φ diag(Re g); Φ diag(Im g)] Ψᵀ (w: 2n (n_modes + n) doubles). */
static void bed_compliance(const st_track *t, double omega, line_kind kind,
                           double complex *H, double *w)
{
    const st_bed_modes *m = t->bed;
    int nf = t->nf, n = kind == LINE_FULL ? 2 * nf : nf;
    int nm = (int)m->n_modes, ld = (int)m->n_nodes, n2 = 2 * n;
    const double *psi = kind == LINE_FULL ? m->shape
                                          : t->bed_fold[kind == LINE_ANTI];
    int ldp = kind == LINE_FULL ? ld : nf;
    double *W = w, *Hs = w + (size_t)n2 * (size_t)nm;
    for (int i = 0; i < nm; i++) {
        /* 1 / (m_i (ω_i² + i η_i ω_i² − ω² + 2iζ_i ω_i ω)) */
        double wi = sqrt(m->omega2[i]);
        double dr = m->modal_mass[i] * (m->omega2[i] - omega * omega);
        double di = m->modal_mass[i] *
                    (m->eta_omega2[i] + 2.0 * m->zeta[i] * wi * omega);
        double sc = 1.0 / (dr * dr + di * di), gr = dr * sc, gi = -di * sc;
        const double *p = m->shape + (size_t)i * ld;
        double *wc = W + (size_t)i * n2;
        for (int r = 0; r < n; r++) {
            wc[r] = p[r] * gr;
            wc[n + r] = p[r] * gi;
        }
    }
    if (nm > 0)
        cblas_dgemm(CblasColMajor, CblasNoTrans, CblasTrans, n2, n, nm, 1.0,
                    W, n2, psi, ldp, 0.0, Hs, n2);
    else
        memset(Hs, 0, (size_t)n2 * (size_t)n * sizeof *Hs);
    for (int q = 0; q < n; q++)
        for (int r = 0; r < n; r++)
            H[r + q * n] = st_complex_make(Hs[r + q * n2], Hs[n + r + q * n2]);
}

int st_bed_rail_stiffness(const st_track *t, double omega, line_kind kind,
                          double complex *kfs, st_rec_ws *ws, st_error *err)
{
    double complex *scratch = ws->mat;
    int *ipiv = ws->ipiv;
    int nf = t->nf;
    int n = kind == LINE_FULL ? 2 * nf : nf;
    double complex a, b, c;
    st_fastener_port(&t->c.fastener, omega, &a, &b, &c);
    memset(kfs, 0, (size_t)(n * n) * sizeof *kfs);
    if (!t->bed) {
        for (int p = 0; p < n; p++)
            kfs[p + p * n] = a;
        return ST_OK;
    }
    /* kfs <- H, scratch <- I + c H, solve scratch X = H, K_r = aI − b² X. */
    bed_compliance(t, omega, kind, kfs, ws->bedw);
    for (int q = 0; q < n; q++)
        for (int p = 0; p < n; p++)
            scratch[p + q * n] = c * kfs[p + q * n] + (p == q ? 1.0 : 0.0);
    lapack_int info = LAPACKE_zgesv_work(LAPACK_COL_MAJOR, n, n, scratch, n, ipiv,
                                    kfs, n);
    if (info != 0)
        ST_ERROR(err, ST_ESING, "fastener/track-bed system singular at "
                 "%.6g Hz", omega / (2.0 * M_PI));
    for (int q = 0; q < n; q++)
        for (int p = 0; p < n; p++)
            kfs[p + q * n] = (p == q ? a : 0.0) - b * b * kfs[p + q * n];
    return ST_OK;
}
