/* src/track/bed_point_map.c — the track-bed displacement at any point
 * of the slab from the rail deflections at the fasteners of its unit.
 *
 * As in st_track_bed_form, the fastener two-port [a b; b c] and the rail-
 * node stiffness K_r give the bed node displacements u_s = S u_r,
 * S = −(aI − K_r)/b, and the forces on the bed f_s = T u_r,
 * T = −(bI + cS).  The forces drive the supported modes,
 *     q_i = Σ_p φ_i(p) f_s(p) / d_i,  d_i = m_i (ω_i² + iη_iω_i² − ω² + 2iζ_iω_iω),
 * and a point P of the slab moves by Σ_i ψ_i(P) q_i, ψ_i its shape there
 * (st_bed_modes_at).  With one rail per line (a mirror-symmetric bed under
 * symmetric loading) both rails' nodes carry the same force: φ_i(p) is
 * then φ_i(L_p) + φ_i(R_p). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bed_point_map.h"
#include "track_impl.h"

#define MAP_MAX_NODES 128 /* R N_f: two rails of 64 fasteners */

int st_track_bed_point_map(const st_track *t, double f_hz, st_rec_ws *ws,
                           const double *shape, size_t ld, size_t n_pts,
                           double complex *G, int *n, st_error *err)
{
    if (!t->bed)
        ST_ERROR(err, ST_EINVAL, "track-bed point: the bed is rigid");
    double omega = 2.0 * M_PI * f_hz;
    int rc = st_rec_begin(t, f_hz, 0, 0, ws, err);
    if (rc == ST_OK)
        rc = st_rec_prepare_lines(t, omega, ST_LOAD_SYMMETRIC, ws, err);
    if (rc != ST_OK)
        return rc;
    const line_state *ls = &ws->line[0];
    const st_bed_modes *m = t->bed;
    int nf = t->nf, nk = ls->R * nf;
    *n = nk;
    if (nk > MAP_MAX_NODES)
        ST_ERROR(err, ST_EINVAL, "track-bed point: %d fasteners per unit is "
                 "too many", nk);
    double complex a, b, c;
    st_fastener_port(&t->c.fastener, omega, &a, &b, &c);
    size_t nn = (size_t)nk * (size_t)nk;
    double complex *S = malloc(2 * nn * sizeof *S), *T = S + nn;
    double complex *qm = malloc(m->n_modes * (size_t)nk * sizeof *qm);
    if (!S || !qm) {
        free(S), free(qm);
        ST_ERROR(err, ST_ENOMEM, "track-bed point: out of memory");
    }
    for (int q = 0; q < nk; q++)
        for (int p = 0; p < nk; p++)
            S[p + q * nk] = -((p == q ? a : 0.0) - ls->kfs[p + q * nk]) / b;
    for (int q = 0; q < nk; q++)
        for (int p = 0; p < nk; p++)
            T[p + q * nk] = -((p == q ? b : 0.0) + c * S[p + q * nk]);
    /* qm[i + q n_modes]: modal coordinate i per unit rail deflection q */
    for (size_t i = 0; i < m->n_modes; i++) {
        double wi = sqrt(m->omega2[i]);
        double complex d =
            m->modal_mass[i] * (m->omega2[i] + I * m->eta_omega2[i] -
                                omega * omega + 2.0 * I * m->zeta[i] * wi * omega);
        const double *phi = m->shape + i * m->n_nodes;
        for (int q = 0; q < nk; q++) {
            double complex s = 0.0;
            for (int p = 0; p < nk; p++) {
                double ph = ls->R == 2 ? phi[p] : phi[p] + phi[nf + p];
                s += ph * T[p + q * nk];
            }
            qm[i + (size_t)q * m->n_modes] = s / d;
        }
    }
    for (int q = 0; q < nk; q++)
        for (size_t k = 0; k < n_pts; k++) {
            double complex s = 0.0;
            for (size_t i = 0; i < m->n_modes; i++)
                s += shape[k + i * ld] * qm[i + (size_t)q * m->n_modes];
            G[k + (size_t)q * n_pts] = s;
        }
    free(S), free(qm);
    return ST_OK;
}
