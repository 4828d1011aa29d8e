/* src/force/moving_memory.c — what the moving formulation will allocate,
 * before anything is (issue 15: a fine --df, many harmonics or a long ring
 * asked for gigabytes and ran out of memory, or hung under a limit, late
 * in the run).  Counted from the sizes st_moving_solve and
 * st_moving_parametric allocate (src/force/moving.c):
 *   - the Hill coefficients a_m(Ω) of every wheel pair at every lattice
 *     frequency, ni (4N + 1) n_w² complex values, with
 *     δ = f_L / round(f_L/df), ni = floor(fmax/δ − ½) + 1 + N round(f_L/df)
 *     (the ring of the lattice is v/(δ L_u) units: a fine df is a long
 *     ring), and their A_W, ni n_w²;
 *   - the forces, nk n_w (2N + 1);
 *   - per thread, two Hill matrices of S² complex values, S = n_w (2N+1);
 *   - the parametric lines' coefficients (their own N) when asked for,
 *     with the shortest ring their Doppler lattice can have (a lower
 *     bound: the ring is sized from the built track's wave decay);
 *   - a fixed part, ST_MOVING_BASE_BYTES: the program, the case, the track
 *     and its bed, at the least measured (a run refused before its
 *     lattice peaked at 18-32 MB; 30 MB was once taken, and a lower bound
 *     that the next saving elsewhere breaks is none: after session 6's
 *     savings the reference case's 20-200 Hz run at 1 Hz on one thread
 *     peaks at 56.0 MB, of which the parts above are 28.1 MB).
 * The Doppler lattice's per-thread row buffers change with its tuning
 * (doppler.c) and are in the fixed part.  Every part is counted at or
 * below what is allocated, so a run refused on this estimate would have
 * needed at least as much; docs/MOVING.md has it against measured peaks. */
#include <math.h>

#include "st_impl.h"

#define CPLX 16.0 /* bytes of a double complex */
#define PARAMETRIC_RING_MIN 12.0 /* DOPPLER_RING_MIN of doppler.c */

static double lattice_bytes(double fL, double fmax, double df, int N,
                            double nw, size_t *ni_out)
{
    double m_sub = floor(fL / df + 0.5);
    if (m_sub < 1.0)
        m_sub = 1.0;
    double delta = fL / m_sub;
    double nk = floor(fmax / delta - 0.5) + 1.0;
    double ni = nk + (double)N * m_sub;
    if (ni_out)
        *ni_out = (size_t)ni;
    return CPLX * (ni * (4.0 * N + 1.0) * nw * nw + ni * nw * nw +
                   nk * nw * (2.0 * N + 1.0));
}

int st_moving_memory_estimate(const st_case *c, double fmax, double df,
                              int parametric, int n_threads,
                              st_moving_memory *out, st_error *err)
{
    *out = (st_moving_memory){0};
    if (!(fmax > 0.0) || !(df > 0.0) || !isfinite(fmax) || !isfinite(df) ||
        !(c->vehicle.speed > 0.0))
        ST_ERROR(err, ST_EINVAL, "moving memory estimate: need fmax > 0, "
                 "df > 0 and vehicle.speed > 0 (%g Hz, %g Hz, %g m/s)", fmax,
                 df, c->vehicle.speed);
    st_vehicle *veh = NULL;
    int rc = st_vehicle_alloc(c, &veh, err);
    if (rc != ST_OK)
        return rc;
    double nw = (double)st_vehicle_n_wheels(veh);
    st_vehicle_free(veh);
    st_moving_choice ch;
    st_moving_choose(c, fmax, &ch);
    double fL = c->vehicle.speed / st_case_period(c);
    int N = ch.harmonics;
    double S = nw * (2.0 * N + 1.0);
    out->harmonics = N;
    out->lattice = lattice_bytes(fL, fmax, df, N, nw, &out->frequencies);
    out->hill = (n_threads > 0 ? n_threads : 1) * 2.0 * CPLX * S * S;
    if (parametric && ch.par_harmonics > 0) {
        /* its coefficients at n f_L, n = 0..2P, its Hill matrix, and its
         * Doppler correction on f_L/M over 2P M + 1 frequencies, M the
         * ring's units: at least PARAMETRIC_RING_MIN (the ring is sized
         * from the track's wave decay, not known before the track is
         * built), so this part is a lower bound */
        double P = ch.par_harmonics, Sp = nw * 2.0 * P;
        out->par_harmonics = ch.par_harmonics;
        out->parametric = CPLX * ((2.0 * P + 1.0) * (4.0 * P + 1.0) * nw * nw +
                                  Sp * Sp +
                                  (2.0 * P * PARAMETRIC_RING_MIN + 1.0) *
                                      (4.0 * P + 1.0) * nw * nw);
    }
    out->bytes = ST_MOVING_BASE_BYTES + out->lattice + out->hill +
                 out->parametric;
    /* the key that shrinks the largest part */
    if (out->hill > out->lattice && out->hill > out->parametric)
        out->key = "solver.harmonics";
    else if (out->parametric > out->lattice)
        out->key = "solver.harmonics (the parametric lines')";
    else
        out->key = "solver.df";
    return ST_OK;
}
