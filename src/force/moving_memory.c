/* src/force/moving_memory.c — what the moving formulation will allocate,
 * before its lattice is (issue 15: a fine --df, many harmonics or a long
 * ring asked for gigabytes and ran out of memory, or hung under a limit,
 * late in the run).  Counted from the sizes st_moving_spectra_compute's
 * steps allocate (src/force/moving.c, doppler.c), in the order they hold
 * them:
 *   - the Hill coefficients a_m(Ω) of every wheel pair at every lattice
 *     frequency, ni (4N + 1) n_w² complex values, with
 *     δ = f_L / round(f_L/df), ni = floor(fmax/δ − ½) + 1 + N round(f_L/df),
 *     their A_W, ni n_w², and the forces, nk n_w (2N + 1): held to the end;
 *   - then, one at a time (the peak is the largest of them):
 *     - the rough-rail Doppler correction: its sums over the kept Ω and
 *       every thread's row buffers (st_doppler_correct_bytes, on the ring
 *       moving.c sizes from the built track: refined r times when v/δ is
 *       shorter, thinned when far longer);
 *     - every thread's two Hill matrices of S² complex values,
 *       S = n_w (2N+1);
 *     - the parametric lines (their own N): coefficients, Hill matrix and
 *       their Doppler correction on the ring of st_moving_parametric_ring;
 *   - a fixed part, ST_MOVING_BASE_BYTES: the program, the case, the track
 *     and its bed (the reference track built to 2321 Hz: 16.2 MB).
 * The two rings need the track's wave decay, so the track is built here
 * (0.2-0.7 s on the reference case) and freed.  The run's own rules are
 * called, not copied: the positions per period and the design band
 * (st_moving_n_xi_doppler, st_moving_correction_n_xi,
 * st_moving_design_band), the wheel separations (st_doppler_separations)
 * the correction's lattice (st_doppler_correct_bytes) and the rough ring
 * (st_moving_rough_ring) and the track st_moving_spectra_compute builds
 * (st_moving_spectra_track_fmax).  docs/MOVING.md, "Memory", has the
 * estimate against measured peaks (0.8-1.25x). */
#include <math.h>
#include <stdlib.h>

#include "force_impl.h"
#include "../track/track_impl.h"

#define CPLX 16.0 /* bytes of a double complex */

static double lattice_bytes(double fL, double fmax, double df, int N,
                            double nw, size_t *ni_out, double *delta_out)
{
    double m_sub = floor(fL / df + 0.5);
    if (m_sub < 1.0)
        m_sub = 1.0;
    double delta = fL / m_sub;
    double nk = floor(fmax / delta - 0.5) + 1.0;
    double ni = nk + (double)N * m_sub;
    if (ni_out)
        *ni_out = (size_t)ni;
    if (delta_out)
        *delta_out = delta;
    return CPLX * (ni * (4.0 * N + 1.0) * nw * nw + ni * nw * nw +
                   nk * nw * (2.0 * N + 1.0));
}

/* Positions per period of the parametric lines' correction: moving.c's
 * rule on the n_xi of st_moving_choice_n_xi. */
static int n_xi_lines(const st_track *t, const st_moving_choice *ch)
{
    return st_moving_correction_n_xi(t, ch->par_harmonics,
                                     st_moving_choice_n_xi(ch, t));
}

/* The Doppler parts: the rough-rail correction's (*rough) and the
 * parametric lines' (*lines, when P > 0), on T threads, each on the ring
 * the run will size from the built track. */
static int doppler_parts(const st_case *c, const st_moving_choice *ch,
                         double f_max, double delta, size_t ni, int parametric,
                         double T, st_moving_memory *out, st_error *err)
{
    /* the track the run builds */
    st_case cb = *c;
    cb.solver.fmax = st_moving_spectra_track_fmax(c, ch, f_max, parametric);
    st_track *t = NULL;
    st_vehicle *veh = NULL;
    int rc = st_track_alloc(&cb, &t, err);
    if (rc == ST_OK)
        rc = st_vehicle_alloc(&cb, &veh, err);
    size_t nw = rc == ST_OK ? st_vehicle_n_wheels(veh) : 0;
    double *x0 = rc == ST_OK ? malloc((nw + nw * nw) * sizeof *x0) : NULL;
    if (rc == ST_OK && !x0)
        rc = ST_ERROR_SET(err, ST_ENOMEM, "moving memory estimate: out of "
                          "memory");
    double v = c->vehicle.speed, L = st_case_period(c);
    double band = st_moving_design_band(&cb);
    size_t nu = 0;
    if (rc == ST_OK) {
        const double *s = st_vehicle_wheel_offsets(veh);
        for (size_t j = 0; j < nw; j++)
            x0[j] = c->vehicle.wheel_x - s[j];
        nu = st_doppler_separations(x0, nw, L, x0 + nw, NULL);
        if (!nu)
            rc = ST_ERROR_SET(err, ST_ENOMEM, "moving memory estimate: out "
                              "of memory");
    }
    st_moving_ring ring = {0};
    /* the rough-rail lattice's κ range: with solver.kappa_max automatic the
     * largest of its ranges per Ω (its buffers hold that many columns) */
    double k_rough = ch->kappa_max_auto ? ch->kappa_hi : ch->kappa_max;
    if (rc == ST_OK) {
        /* the rough-rail ring, by moving.c's rule */
        rc = st_moving_rough_ring(t, x0, nw, ni, delta, k_rough, &ring, err);
    }
    if (rc == ST_OK) {
        double sh = 0.0, pt = 0.0;
        rc = st_doppler_correct_bytes(t, v, nu, ch->harmonics,
                                      st_moving_n_xi_doppler(t, ch->harmonics), delta,
                                      0.5, ni, k_rough, 1, ring.units,
                                      &sh, &pt, err);
        out->doppler = sh + T * pt;
        out->ring = ring.units;
    }
    if (rc == ST_OK && parametric && ch->par_harmonics > 0) {
        int P = ch->par_harmonics;
        double fL = v / L;
        double f_top = fmin(2.0 * P * fL + v * ch->par_kappa_max / (2.0 * M_PI),
                            band);
        rc = st_moving_parametric_ring(t, x0, nw, f_top, &ring, err);
        if (rc == ST_OK) {
            double sh = 0.0, pt = 0.0;
            rc = st_doppler_correct_bytes(t, v, nu, P, n_xi_lines(t, ch), fL,
                                          0.0, (size_t)(2 * P + 1),
                                          ch->par_kappa_max, 1, ring.units,
                                          &sh, &pt, err);
            out->parametric += sh + T * pt;
            out->par_ring = ring.units;
        }
    }
    free(x0);
    st_vehicle_free(veh);
    st_track_free(t);
    return rc;
}

int st_moving_memory_estimate(const st_case *c, double f_max, double df,
                              int parametric, int n_threads,
                              st_moving_memory *out, st_error *err)
{
    *out = (st_moving_memory){0};
    if (!(f_max > 0.0) || !(df > 0.0) || !isfinite(f_max) || !isfinite(df) ||
        !(c->vehicle.speed > 0.0))
        ST_ERROR(err, ST_EINVAL, "moving memory estimate: need fmax > 0, "
                 "df > 0 and vehicle.speed > 0 (%g Hz, %g Hz, %g m/s)", f_max,
                 df, c->vehicle.speed);
    st_vehicle *veh = NULL;
    int rc = st_vehicle_alloc(c, &veh, err);
    if (rc != ST_OK)
        return rc;
    double nw = (double)st_vehicle_n_wheels(veh);
    st_vehicle_free(veh);
    st_moving_choice ch;
    st_moving_choose(c, f_max, &ch);
    double fL = c->vehicle.speed / st_case_period(c), delta;
    double T = n_threads > 0 ? n_threads : 1;
    int N = ch.harmonics;
    double S = nw * (2.0 * N + 1.0);
    out->threads = (int)T;
    out->harmonics = N;
    out->lattice = lattice_bytes(fL, f_max, df, N, nw, &out->frequencies, &delta);
    out->hill = T * 2.0 * CPLX * S * S;
    parametric = parametric && ch.par_harmonics > 0;
    if (parametric) {
        /* its coefficients at n f_L, n = 0..2P, its A_W and Hill matrix */
        double P = ch.par_harmonics, Sp = nw * 2.0 * P;
        out->par_harmonics = ch.par_harmonics;
        out->parametric = CPLX * ((2.0 * P + 1.0) * (4.0 * P + 2.0) * nw * nw +
                                  Sp * Sp);
    }
    if (c->solver.doppler) {
        rc = doppler_parts(c, &ch, f_max, delta, out->frequencies, parametric, T,
                           out, err);
        if (rc != ST_OK)
            return rc;
    }
    /* the steps after the lattice hold their parts one at a time */
    double step = fmax(out->doppler, fmax(out->hill, out->parametric));
    out->bytes = ST_MOVING_BASE_BYTES + out->lattice + step;
    /* the key that shrinks the largest part */
    if (out->lattice >= step || step == out->doppler)
        out->key = "solver.df";
    else if (step == out->hill)
        out->key = "solver.harmonics";
    else
        out->key = "solver.harmonics (the parametric lines')";
    return ST_OK;
}
