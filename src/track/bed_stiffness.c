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

/* Modal compliance of the bed at the fastener nodes, folded per kind. */
static void bed_compliance(const st_bed_modes *m, int nf, double omega,
                           line_kind kind, double complex *H)
{
    int n = kind == LINE_FULL ? 2 * nf : nf;
    memset(H, 0, (size_t)(n * n) * sizeof *H);
    double sgn = kind == LINE_ANTI ? -1.0 : 1.0;
    for (size_t i = 0; i < m->n_modes; i++) {
        double wi = sqrt(m->omega2[i]);
        double complex den =
            m->modal_mass[i] * (m->omega2[i] + I * m->eta_omega2[i] -
                                omega * omega + 2.0 * I * m->zeta[i] * wi * omega);
        double complex g = 1.0 / den;
        const double *p = m->shape + i * m->n_nodes;
        for (int q = 0; q < n; q++) {
            double pq = kind == LINE_FULL ? p[q] : p[q] + sgn * p[nf + q];
            double complex gq = g * pq;
            for (int r = 0; r < n; r++)
                H[r + q * n] += p[r] * gq;
        }
    }
}

int st_bed_rail_stiffness(const st_track *t, double omega, line_kind kind,
                          double complex *kfs, double complex *scratch,
                          int *ipiv, st_error *err)
{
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
    bed_compliance(t->bed, nf, omega, kind, kfs);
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
