/* bloch.h -- the slow Bloch waves of the condensed cell at f (the 2 x 2
 * quadratic eigenproblem lambda^2 B + lambda (A + C) + B^T = 0, lambda =
 * e^{-i kappa L}), shared by decay.c and img.c.  Include after
 * slabtrack.h, track_impl.h and lapacke.h. */
static int bloch(const st_track *t, st_rec_ws *ws, double f, const st_point *r,
                 double complex *kap, double L, st_error *e)
{
    double complex u;
    int rc = st_wave_load_response(t, fabs(f) < 1e-3 ? 1e-3 : fabs(f), 0.1, 0.0,
                                   1, r, 1, ws, &u, e);
    if (rc != ST_OK)
        return rc;
    const line_state *ls = &ws->line[0];
    int nd = ls->nd, n = 2 * nd;
    double complex Am[64] = {0}, Bm[64] = {0}, al[8], be[8], vl[1], vr[1];
    /* [0 I; -B^T -(A+C)] v = lambda [I 0; 0 B] v */
    for (int i = 0; i < nd; i++) {
        Am[i + (nd + i) * n] = 1.0;
        Bm[i + i * n] = 1.0;
        for (int j = 0; j < nd; j++) {
            Am[nd + i + j * n] = -ls->B[j + i * nd];
            Am[nd + i + (nd + j) * n] = -(ls->A[i + j * nd] + ls->C[i + j * nd]);
            Bm[nd + i + (nd + j) * n] = ls->B[i + j * nd];
        }
    }
    int info = LAPACKE_zggev(LAPACK_COL_MAJOR, 'N', 'N', n, Am, n, Bm, n, al,
                             be, vl, 1, vr, 1);
    if (info != 0)
        return ST_EINVAL;
    for (int i = 0; i < n; i++) {
        double complex lam = al[i] / be[i];
        kap[i] = I * clog(lam) / L; /* lambda = e^{-ikL} */
    }
    for (int i = n; i < 4; i++)
        kap[i] = NAN;
    return ST_OK;
}
