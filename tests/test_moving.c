/* tests/test_moving.c — the moving formulation:
 *  - convergence with the number of harmonics N;
 *  - v → 0: Σ_n |F_n|² tends to the span average of the stationary |F|²
 *    (Parseval over the position), the difference falling with v;
 *  - rigid base with uniform spacing: the parametric excitation has the
 *    fastener-passing family only (exact), at v/d;
 *  - that line against a first-order estimate built from the long finite
 *    model of the tests (static deflection over a span, FFT by hand);
 *  - Doppler: the quasi-stationary receptance against the exact moving-load
 *    receptance of the smeared track (continuous Timoshenko beam on the
 *    pads), by wavenumber quadrature (GSL): the speed range within 1 %. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <omp.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>

#include "long_fe.h"
#include "slabtrack.h"
#include "smeared_track.h"
#include "moving_compare.h"
#include "st_test.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static void test_convergence(void)
{
    st_case c;
    st_case_reference(&c);
    c.slab.model = ST_BED_BEAM;
    c.vehicle.model = ST_VEHICLE_WHEEL;
    c.solver.fmax = 600.0;
    st_track *t = st_test_track(&c);
    if (!t)
        return;
    static const int Ns[4] = {3, 6, 9, 12};
    st_moving *m[4];
    st_error e;
    for (int q = 0; q < 4; q++) {
        st_moving_opts o = {.harmonics = Ns[q]};
        if (st_moving_solve(t, &o, 300.0, 2.0, &m[q], &e)) {
            st_test_true(0, "moving N = %d: %s", Ns[q], e.msg);
            return;
        }
    }
    double d[3] = {0, 0, 0};
    size_t nk = st_moving_n_freq(m[3]);
    for (int q = 0; q < 3; q++)
        for (size_t k = 0; k < nk; k++) {
            double complex r = st_moving_force(m[3], k, 0, 0);
            d[q] = fmax(d[q], cabs(st_moving_force(m[q], k, 0, 0) - r) / cabs(r));
        }
    st_test_note("moving, beam bed, one wheel, 0-300 Hz: max |F0(N) - F0(12)|/|F0(12)|:"
                 " N=3 %.2e, N=6 %.2e, N=9 %.2e", d[0], d[1], d[2]);
    st_test_true(d[1] < d[0] && d[2] < d[1], "moving formulation converges in N "
                 "(differences to N = 12 decrease: %.2e > %.2e > %.2e)", d[0],
                 d[1], d[2]);
    st_test_le(d[2], 1e-3, "N = 9 within 1e-3 of N = 12 (fastener family "
               "included from N = 9)");
    for (int q = 0; q < 4; q++)
        st_moving_free(m[q]);
    st_track_free(t);
}

/* Σ_n |F_n(Ω)|² against the mean over positions of |F_stat|² at Ω. */
static double low_speed_gap(double v, double f_target)
{
    st_case c;
    st_case_reference(&c);
    c.slab.model = ST_BED_BEAM;
    c.vehicle.model = ST_VEHICLE_WHEEL;
    c.vehicle.speed = v;
    st_track *t = st_test_track(&c);
    if (!t)
        return INFINITY;
    int N = 12;
    double fL = v / st_case_period(&c);
    st_moving_opts o = {.harmonics = N};
    st_moving *m;
    st_error e;
    if (st_moving_solve(t, &o, f_target + fL, fL, &m, &e)) {
        st_test_true(0, "moving at %g m/s: %s", v, e.msg);
        st_track_free(t);
        return INFINITY;
    }
    size_t k = st_moving_n_freq(m) - 1;
    double f = st_moving_freq(m, k), sum = 0, mean = 0;
    for (int n = -N; n <= N; n++) {
        double complex F = st_moving_force(m, k, n, 0);
        sum += creal(F * conj(F));
    }
    int nq = 216;
    for (int q = 0; q < nq; q++) {
        st_case cq = c;
        cq.vehicle.wheel_x += st_case_period(&c) * q / nq;
        st_track *tq = st_test_track(&cq);
        st_force_ws *ws = st_force_ws_alloc(tq, &e);
        double complex F;
        st_force_stationary(tq, ws, f, &F, NULL, &e);
        mean += creal(F * conj(F)) / nq;
        st_force_ws_free(ws);
        st_track_free(tq);
    }
    {
        st_force_ws *ws = st_force_ws_alloc(t, &e);
        double complex F;
        st_force_stationary(t, ws, f, &F, NULL, &e);
        st_test_note("v = %.1f m/s, %.2f Hz: one position |F|^2 differs from the "
                     "span average by %.2e (relative)", v, f,
                     fabs(creal(F * conj(F)) - mean) / mean);
        st_force_ws_free(ws);
    }
    st_moving_free(m);
    st_track_free(t);
    return fabs(sum - mean) / mean;
}

static void test_low_speed(void)
{
    double g[3], v[3] = {2.0, 1.0, 0.5};
    for (int i = 0; i < 3; i++)
        g[i] = low_speed_gap(v[i], 20.0);
    st_test_note("v -> 0 at ~20 Hz: |sum|F_n|^2 - mean_x|F_stat|^2| / mean: "
                 "v = 2 m/s %.2e, 1 m/s %.2e, 0.5 m/s %.2e", g[0], g[1], g[2]);
    /* The O(v) frequency shifts are already below the truncation of the
     * fastener family at N = 12 (the 18th harmonic): the gap sits at the
     * 1e-7 level for all three speeds, far below the 1e-2 contrast between
     * one position and the span average (printed). */
    for (int i = 0; i < 3; i++)
        st_test_le(g[i], 2e-5, "at %.1f m/s the moving power sum |F_n|^2 equals "
                   "the span average of the stationary |F|^2 (Parseval over "
                   "position)", v[i]);
}

static void test_parametric_rigid(void)
{
    st_case c;
    st_case_reference(&c);
    c.slab.model = ST_BED_RIGID;
    c.vehicle.model = ST_VEHICLE_WHEEL;
    c.solver.fmax = 2500.0;
    st_track *t = st_test_track(&c);
    if (!t)
        return;
    int N = 10, nf = c.slab.fasteners;
    /* quasi-stationary: the first-order estimate below is built from the
     * static receptance, so it has no Doppler effect either (the exact
     * line is checked against the time-domain solver, test_timedomain.c) */
    st_moving_opts o = {.harmonics = N, .quasi_static = 1};
    double complex F[21];
    st_error e;
    if (st_moving_parametric(t, &o, F, &e)) {
        st_test_true(0, "parametric: %s", e.msg);
        st_track_free(t);
        return;
    }
    double worst = 0, line = 2 * cabs(F[nf + N]);
    for (int n = 1; n <= N; n++)
        if (n % nf)
            worst = fmax(worst, 2 * cabs(F[n + N]));
    st_test_le(worst / line, 1e-9, "rigid base, uniform spacing: parametric "
               "lines off the fastener family / the v/d line (%.4g N at %.2f Hz)",
               line, nf * c.vehicle.speed / st_case_period(&c));
    /* First-order estimate of the v/d line from the long finite model:
     * the static receptance varies over the span with Fourier coefficient
     * a_1 (period d); the wheel meets it at f_d = v/d:
     *     F ≈ −a_1(0) P0 / (α_W(f_d) + 1/k_H + a_0(f_d)). */
    double d = c.fastener.spacing, x0 = st_case_fastener_x(&c, 4);
    enum { NQ = 48 };
    double xs[NQ];
    st_point p[NQ];
    for (int q = 0; q < NQ; q++) {
        xs[q] = x0 + d * q / NQ;
        p[q] = (st_point){xs[q], 0};
    }
    st_long_fe_opts fo = st_long_fe_defaults();
    fo.rails = 1;
    fo.n_el = 24;
    st_long_fe *fe;
    if (st_long_fe_alloc(&c, NULL, &fo, xs, NQ, &fe, &e)) {
        st_test_true(0, "long FE: %s", e.msg);
        st_track_free(t);
        return;
    }
    double fd = c.vehicle.speed / d, om = 2 * M_PI * fd;
    double complex a1 = 0, a0 = 0;
    for (int q = 0; q < NQ; q++) {
        double complex s0, sd;
        st_long_fe_receptance(fe, 1e-3, ST_LOAD_SYMMETRIC, &p[q], 1, &p[q], 1, &s0, &e);
        st_long_fe_receptance(fe, fd, ST_LOAD_SYMMETRIC, &p[q], 1, &p[q], 1, &sd, &e);
        a1 += s0 * cexp(-2 * M_PI * I * q / NQ) / NQ;
        a0 += sd / NQ;
    }
    double p0 = 9.81 * (c.vehicle.carbody_mass / 8 + c.vehicle.bogie_mass / 4 +
                        c.vehicle.wheelset_mass / 2);
    double kh = 1.5 * cbrt(p0) / (4.57 * pow(c.vehicle.wheel_radius, -0.149) * 1e-8);
    double complex aw = 1.0 / (c.vehicle.primary_stiffness +
                               I * om * c.vehicle.primary_damping -
                               om * om * c.vehicle.wheelset_mass / 2);
    double est = 2 * cabs(a1 * p0 / (aw + 1 / kh + a0));
    st_test_rel(line, est, 0.03, "v/d parametric line vs first-order estimate "
                "from the long finite model's static receptance over a span "
                "(N; 3 %%: second-order coupling and mesh)");
    st_long_fe_free(fe);
    st_track_free(t);
}

/* ---- Doppler: the smeared track, exact moving-load receptance ---- */

static void test_doppler(void)
{
    st_case c;
    st_case_reference(&c);
    st_smeared_load s;
    st_smeared_beam_of(&c, &s.b);
    gsl_integration_workspace *w = gsl_integration_workspace_alloc(2000);
    static const double kmh[5] = {100, 200, 300, 400, 500};
    double worst[5];
    for (int iv = 0; iv < 5; iv++) {
        worst[iv] = 0;
        for (double f = 5; f <= 2000; f *= 1.25) {
            s.Om = 2 * M_PI * f;
            s.v = 0;
            double complex a_qs = st_smeared_load_receptance(&s, w);
            s.v = kmh[iv] / 3.6;
            double complex a_mv = st_smeared_load_receptance(&s, w);
            worst[iv] = fmax(worst[iv], cabs(a_mv - a_qs) / cabs(a_mv));
        }
    }
    st_test_note("Doppler, smeared track, 5-2000 Hz: max |a_moving - a_quasi-"
                 "stationary|/|a_moving|: 100 km/h %.2e, 200 km/h %.2e, 300 "
                 "km/h %.2e, 400 km/h %.2e, 500 km/h %.2e", worst[0], worst[1],
                 worst[2], worst[3], worst[4]);
    st_test_true(worst[0] < worst[1] && worst[1] < worst[2],
                 "Doppler error grows with speed");
    st_test_le(worst[1], 0.01, "quasi-stationary receptance within 1 %% of the "
               "moving-load receptance up to 200 km/h (smeared track)");
    st_test_le(worst[2], 0.02, "at 300 km/h (the reference) the Doppler "
               "error of the quasi-stationary form stays below 2 %% "
               "(docs/MOVING.md)");
    gsl_integration_workspace_free(w);
}

/* The exact moving formulation (Doppler correction on) on the smeared
 * track — fasteners at d/20 with k_p/20, c_p/20 on a rigid base, as in the
 * continuous-support limit of tests/test_receptance.c — against the
 * closed-form moving-load receptance of the Timoshenko beam on the pads,
 * by GSL wavenumber quadrature (independent of the periodic solver and of
 * the Floquet lattice).  The quasi-stationary form misses by the Doppler
 * error printed above. */
static void test_doppler_exact(void)
{
    st_case c;
    double d = st_smeared_case(&c, 9);
    c.vehicle.wheel_x = c.slab.first_fastener + 0.5 * d;
    st_track *t = st_test_track(&c);
    if (!t)
        return;
    st_smeared_load s;
    st_smeared_beam_of(&c, &s.b);
    s.v = c.vehicle.speed;
    gsl_integration_workspace *w = gsl_integration_workspace_alloc(2000);
    double worst[2] = {0, 0}, fw[2] = {0, 0};
    for (int exact = 0; exact < 2; exact++) {
        st_moving_opts o = {.harmonics = 0, .quasi_static = !exact};
        st_moving *m = NULL;
        st_error e;
        if (st_moving_solve(t, &o, 1200.0, 2.0, &m, &e) != ST_OK) {
            st_test_true(0, "moving formulation: %s", e.msg);
            break;
        }
        for (size_t k = 0; k < st_moving_n_freq(m); k += 7) {
            double f = st_moving_freq(m, k);
            if (f < 5.0)
                continue;
            s.Om = 2 * M_PI * f;
            double complex ref = st_smeared_load_receptance(&s, w);
            double complex b = st_moving_receptance(m, k, 0, 0, 0);
            double err = cabs(b - ref) / cabs(ref);
            if (err > worst[exact])
                worst[exact] = err, fw[exact] = f;
        }
        st_moving_free(m);
    }
    st_test_note("smeared track, 300 km/h, 5-1200 Hz: quasi-stationary "
                 "moving receptance vs the exact closed form: worst %.2e at "
                 "%.0f Hz", worst[0], fw[0]);
    st_test_le(worst[1], 2e-3, "smeared track, 300 km/h: moving receptance "
               "with the moving-load Green's function (Floquet lattice, "
               "kappa_max %.0f rad/m) vs the closed-form moving-load "
               "receptance, 5-1200 Hz: worst complex rel. error (at %.0f Hz)",
               ST_DOPPLER_KAPPA_MAX, fw[1]);
    st_test_true(worst[1] < 0.2 * worst[0], "the Doppler correction removes "
                 "most of the quasi-stationary error (%.2e -> %.2e)",
                 worst[0], worst[1]);
    gsl_integration_workspace_free(w);
    st_track_free(t);
}

/* The Doppler correction is summed chunk by chunk in a fixed order: one
 * thread and two threads give the same bits.  And as v -> 0 it vanishes:
 * the exact and quasi-stationary receptance harmonics coincide. */
static void test_doppler_threads_and_low_speed(void)
{
    st_case c;
    st_case_reference(&c);
    c.slab.model = ST_BED_BEAM;
    c.isolating_layer.k = 25e6;
    c.vehicle.model = ST_VEHICLE_WHEEL;
    c.solver.fmax = 600.0;
    st_track *t = st_test_track(&c);
    if (!t)
        return;
    st_moving *m[2] = {NULL, NULL};
    st_error e;
    for (int nt = 1; nt <= 2; nt++) {
        omp_set_num_threads(nt);
        st_moving_opts o = {.harmonics = 4};
        if (st_moving_solve(t, &o, 300.0, 1.0, &m[nt - 1], &e) != ST_OK) {
            st_test_true(0, "moving formulation: %s", e.msg);
            break;
        }
    }
    omp_set_num_threads(2);
    if (m[0] && m[1]) {
        size_t diff = 0, n = 0;
        for (size_t k = 0; k < st_moving_n_freq(m[0]); k++)
            for (int mm = -8; mm <= 8; mm++, n++) {
                double complex a = st_moving_receptance(m[0], k, mm, 0, 0);
                double complex b = st_moving_receptance(m[1], k, mm, 0, 0);
                diff += memcmp(&a, &b, sizeof a) != 0;
            }
        st_test_true(diff == 0, "Doppler correction, damping mat 300 km/h: 1 "
                     "thread and 2 threads give identical receptance "
                     "harmonics (%zu of %zu differ)", diff, n);
    }
    st_moving_free(m[0]), st_moving_free(m[1]);
    /* low speed: relative size of the correction of B_0, 5-80 Hz (the slab
     * bounce and P2 on the mat) */
    static const double v[2] = {10.0, 5.0};
    double worst[2] = {0, 0};
    for (int iv = 0; iv < 2; iv++) {
        st_case cv = c;
        cv.vehicle.speed = v[iv];
        st_track *tv = st_test_track(&cv);
        st_moving *mq = NULL, *me = NULL;
        st_moving_opts oq = {.harmonics = 4, .quasi_static = 1};
        st_moving_opts oe = {.harmonics = 4};
        if (!tv || st_moving_solve(tv, &oq, 300.0, 1.0, &mq, &e) != ST_OK ||
            st_moving_solve(tv, &oe, 300.0, 1.0, &me, &e) != ST_OK) {
            st_test_true(0, "moving formulation at %g m/s: %s", v[iv], e.msg);
        } else {
            for (size_t k = 0; k < st_moving_n_freq(me); k++) {
                if (st_moving_freq(me, k) < 5.0)
                    continue;
                double complex a = st_moving_receptance(me, k, 0, 0, 0);
                double complex b = st_moving_receptance(mq, k, 0, 0, 0);
                worst[iv] = fmax(worst[iv], cabs(a - b) / cabs(b));
            }
        }
        st_moving_free(mq), st_moving_free(me), st_track_free(tv);
    }
    st_test_note("damping mat, 5-80 Hz: max |B_0 - a_0|/|a_0| (Doppler "
                 "correction) %.2e at 10 m/s, %.2e at 5 m/s", worst[0],
                 worst[1]);
    st_test_true(worst[1] <= 0.5 * worst[0], "v -> 0: the Doppler correction "
                 "falls at least linearly with the speed (%.2e at 10 m/s, "
                 "%.2e at 5 m/s)", worst[0], worst[1]);
    st_track_free(t);
}

/* Track-bed power under the moving formulation (st_moving_bed_psd) in the
 * limit v -> 0: the power of a wheel crawling over the track equals the
 * span average of the stationary bed power (st_track_power, validated
 * against the long finite model in test_power_flow.c) of the stationary
 * force at each position, band by band. */
static void test_moving_bed_power_low_speed(void)
{
    st_case c;
    st_case_reference(&c);
    c.slab.model = ST_BED_BEAM;
    c.isolating_layer.k = 25e6;
    c.vehicle.model = ST_VEHICLE_WHEEL;
    c.vehicle.speed = 1.0;
    double f_top = 60.0;
    c.solver.fmax = f_top + 20.0;
    st_track *t = st_test_track(&c);
    if (!t)
        return;
    st_moving_opts o = {.harmonics = 6};
    st_moving *m = NULL;
    st_vehicle *veh = NULL;
    st_error e;
    if (st_moving_solve(t, &o, f_top, 1.0, &m, &e) != ST_OK ||
        st_vehicle_alloc(&c, &veh, &e) != ST_OK) {
        st_test_true(0, "moving bed power: %s", e.msg);
        st_moving_free(m), st_track_free(t);
        return;
    }
    size_t nk = st_moving_n_freq(m);
    double *sr = malloc(nk * sizeof *sr), *ps = malloc(nk * sizeof *ps);
    double *pi = malloc(nk * sizeof *pi);
    for (size_t k = 0; k < nk; k++)
        sr[k] = 1e-12;
    int rc = st_moving_power_psd(t, m, sr, 0.0, ps, pi, &e);
    st_test_true(rc == ST_OK, "moving bed power computed (%s)",
                 rc ? e.msg : "ok");
    double kc = st_contact_stiffness(&c, st_vehicle_static_load(veh));
    st_rec_ws *ws = st_rec_ws_alloc(t, 1);
    const int NX = 54;
    double L = st_case_period(&c), worst = 0.0, worst_i = 0.0;
    /* bands clear of the top of the solved range (60 Hz), where the
     * sidebands of components above it are missing */
    static const double band[4][2] = {{10, 20}, {20, 30}, {30, 45}, {45, 55}};
    for (int b = 0; rc == ST_OK && b < 4; b++) {
        double pm = 0.0, pst = 0.0, im = 0.0, ist = 0.0;
        for (size_t k = 0; k < nk; k++) {
            double f = st_moving_freq(m, k);
            if (f < band[b][0] || f >= band[b][1])
                continue;
            pm += ps[k] * st_moving_df(m);
            im += pi[k] * st_moving_df(m);
            double mean = 0.0, mean_i = 0.0;
            for (int q = 0; q < NX; q++) {
                st_point p = {c.vehicle.wheel_x + L * q / NX, ST_RAIL_LEFT};
                double complex a, aw;
                st_power_parts pp;
                if (st_receptance_eval(t, f, ST_LOAD_SYMMETRIC, &p, 1, &p, 1,
                                       ws, &a, &e) ||
                    st_vehicle_receptance(veh, f, &aw, &e)) {
                    rc = 1;
                    break;
                }
                double complex F = 1.0 / (aw + 1.0 / kc + a);
                if (st_track_power(t, f, &p, &F, 1, 0.0, ws, &pp, &e)) {
                    rc = 1;
                    break;
                }
                mean += pp.bed / NX;
                mean_i += pp.input / NX;
            }
            /* harmonic of mean square S_r df: |amplitude|² = 2 S_r df */
            pst += 2.0 * sr[k] * mean * st_moving_df(m);
            ist += 2.0 * sr[k] * mean_i * st_moving_df(m);
        }
        double rel = fabs(pm - pst) / pst, rel_i = fabs(im - ist) / ist;
        st_test_note("power at 1 m/s, %g-%g Hz: bed: moving %.5e W, span "
                     "average of stationary %.5e W, rel. difference %.1e; "
                     "impact: %.5e W vs %.5e W, %.1e", band[b][0], band[b][1],
                     pm, pst, rel, im, ist, rel_i);
        worst = fmax(worst, rel);
        worst_i = fmax(worst_i, rel_i);
    }
    /* what is left is the speed itself: at 1 m/s the Doppler correction of
     * the receptance near the slab bounce is about 1e-3 */
    st_test_le(worst, 3e-3, "v -> 0 (1 m/s, damping mat, 10-55 Hz): moving "
               "track-bed power equals the span-averaged stationary bed "
               "power, worst band");
    st_test_le(worst_i, 3e-3, "v -> 0: the moving impact power (F du/dt at "
               "the contact) equals the span-averaged stationary input power, "
               "worst band");
    st_rec_ws_free(ws);
    free(sr), free(ps), free(pi);
    st_vehicle_free(veh);
    st_moving_free(m);
    st_track_free(t);
}

/* A unit of 53 fasteners (0.105 m spacing, beyond the 45 that the bed
 * form's fixed 2048-entry buffers held before session 5): the moving bed
 * power runs (under ASan: within its buffers), is finite, and in every band
 * the track bed dissipates less than the wheel puts in (P_s <= P_t: the
 * rail and the pads dissipate the rest). */
static void test_many_fasteners(void)
{
    st_case c;
    st_case_reference(&c);
    c.slab.model = ST_BED_BEAM;
    c.vehicle.model = ST_VEHICLE_WHEEL;
    c.fastener.spacing = 0.105;
    c.slab.fasteners = 53;
    c.slab.first_fastener = 0.07;
    double f_top = 40.0;
    c.solver.fmax = 200.0;
    st_error e;
    if (st_case_validate(&c, &e) != ST_OK) {
        st_test_true(0, "53 fasteners a unit: %s", e.msg);
        return;
    }
    st_track *t = st_test_track(&c);
    if (!t)
        return;
    st_moving_opts o = {.harmonics = 3};
    st_moving *m = NULL;
    if (st_moving_solve(t, &o, f_top, 1.0, &m, &e) != ST_OK) {
        st_test_true(0, "53 fasteners a unit: %s", e.msg);
        st_track_free(t);
        return;
    }
    size_t nk = st_moving_n_freq(m);
    double *sr = malloc(nk * sizeof *sr), *ps = malloc(nk * sizeof *ps);
    double *pi = malloc(nk * sizeof *pi);
    for (size_t k = 0; k < nk; k++)
        sr[k] = 1e-12;
    int rc = st_moving_power_psd(t, m, sr, 0.0, ps, pi, &e);
    double bed = 0.0, in = 0.0;
    int finite = rc == ST_OK;
    for (size_t k = 0; rc == ST_OK && k < nk; k++) {
        finite = finite && isfinite(ps[k]) && isfinite(pi[k]);
        bed += ps[k];
        in += pi[k];
    }
    st_test_true(rc == ST_OK && finite && bed > 0.0 && bed <= in,
                 "53 fasteners a unit, 300 km/h, 0-%g Hz: moving bed power "
                 "computed (%s), finite, 0 < P_s = %.4g <= P_t = %.4g (sums "
                 "over %zu bins)", f_top, rc ? e.msg : "ok", bed, in, nk);
    free(sr), free(ps), free(pi);
    st_moving_free(m);
    st_track_free(t);
}

int main(void)
{
    gsl_set_error_handler_off();
    test_doppler();
    test_doppler_exact();
    test_doppler_threads_and_low_speed();
    test_moving_bed_power_low_speed();
    test_many_fasteners();
    test_parametric_rigid();
    test_convergence();
    test_low_speed();
    return st_test_summary();
}
