/* src/track/bed_form.c — the track-bed power of one cell as a Hermitian
 * form of the rail deflections at its fasteners.  It belongs to the track
 * (the fastener port and the cell's line state), and force/doppler.c's
 * moving bed power and power/power_flow.c both evaluate it, so it lives
 * below both. */
#include <complex.h>
#include <math.h>
#include <string.h>

#include "track_impl.h"

/* The bed power of a cell as a Hermitian form of the rail deflections at
 * its fasteners (the form fastener_power evaluates): with
 * u_s = S u_r, S = −(aI − K_r)/b, and f_s = T u_r, T = −(bI + cS),
 *     Re Σ f_s* iω u_s = Re(u_rᴴ M u_r),  M = ½(iω TᴴS + (iω TᴴS)ᴴ).
 * Symmetric loading, one rail side, like st_track_power (without its ½). */
int st_track_bed_form(const st_track *t, double f_hz, st_rec_ws *ws,
                      double complex *M, int *n, st_error *err)
{
    double omega = 2.0 * M_PI * f_hz;
    int rc = st_rec_begin(t, f_hz, 0, 0, ws, err);
    if (rc == ST_OK)
        rc = st_rec_prepare_lines(t, omega, ST_LOAD_SYMMETRIC, ws, err);
    if (rc != ST_OK)
        return rc;
    const line_state *ls = &ws->line[0];
    int nk = ls->R * t->nf;
    *n = nk;
    if (!t->bed) {
        memset(M, 0, (size_t)(nk * nk) * sizeof *M);
        return ST_OK;
    }
    /* S and T in the workspace's small dense scratch (2nf × 2nf each, so
     * any number of fasteners; prepare_lines is done with it) */
    double complex a, b, c, *S = ws->sm1, *T = ws->sm2;
    st_fastener_port(&t->c.fastener, omega, &a, &b, &c);
    for (int q = 0; q < nk; q++)
        for (int p = 0; p < nk; p++) {
            double complex s = (p == q ? a : 0.0) - ls->kfs[p + q * nk];
            S[p + q * nk] = -s / b;
        }
    for (int q = 0; q < nk; q++)
        for (int p = 0; p < nk; p++)
            T[p + q * nk] = -((p == q ? b : 0.0) + c * S[p + q * nk]);
    for (int q = 0; q < nk; q++)
        for (int p = 0; p < nk; p++) {
            double complex s = 0.0;
            for (int k = 0; k < nk; k++)
                s += conj(T[k + p * nk]) * S[k + q * nk];
            M[p + q * nk] = I * omega * s;
        }
    for (int q = 0; q < nk; q++)
        for (int p = q; p < nk; p++) {
            double complex h = 0.5 * (M[p + q * nk] + conj(M[q + p * nk]));
            M[p + q * nk] = h;
            M[q + p * nk] = conj(h);
        }
    return ST_OK;
}
