/* tests/test_parametric_lines.c — the Doppler correction on the grid of
 * the parametric excitation (st_moving_parametric: frequencies q f_L / M,
 * phi = 0, the static load at Ω = 0 its first row):
 *  - on the smeared track (fasteners at d/20, the continuous-support
 *    limit of tests/test_moving.c), the receptance B_0(q f_L) = quasi-
 *    stationary a_0 + the lattice's correction against the closed-form
 *    moving-load receptance of the Timoshenko beam on the pads (GSL
 *    wavenumber quadrature), q = 0 (the static load) to 4;
 *  - the thinned κ lattice equals the full one (a guard);
 *  - the correction of the static row does not depend on the ring M once
 *    M is long enough (it grew with M when the static row was solved at
 *    1e-6 δ, where the rail segments' stiffness loses its digits). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>

#include "slabtrack.h"
#include "smeared_track.h"
#include "moving_compare.h"
#include "st_test.h"
#include "../src/force/force_impl.h"

/* ---- the smeared track's closed form (as tests/test_moving.c) ---- */

/* The smeared track of tests/test_moving.c: 20 fasteners per span d. */
static void smeared_case(st_case *c, st_smeared_load *s)
{
    double d = st_smeared_case(c, 9);
    c->vehicle.wheel_x = c->slab.first_fastener + 0.5 * d;
    c->solver.fmax = 2500.0;
    st_smeared_beam_of(c, &s->b);
    s->v = c->vehicle.speed;
}

static st_track *smeared_track(st_case *c, st_smeared_load *s)
{
    smeared_case(c, s);
    return st_test_track(c);
}

/* The quasi-stationary a_0 at f: the point receptance averaged over nx
 * positions of the period (the m = 0 Fourier coefficient). */
static int qs_a0(const st_track *t, double x0, double f, int nx,
                 double complex *a0)
{
    double L = st_case_period(st_track_case(t));
    st_rec_ws *ws = st_rec_ws_alloc(t, 1);
    st_error e;
    *a0 = 0.0;
    for (int q = 0; q < nx; q++) {
        st_point p = {x0 + L * q / nx, ST_RAIL_LEFT};
        double complex a;
        if (!ws || st_receptance_eval(t, f, ST_LOAD_SYMMETRIC, &p, 1, &p, 1, ws,
                                      &a, &e) != ST_OK) {
            st_rec_ws_free(ws);
            return 1;
        }
        *a0 += a / nx;
    }
    st_rec_ws_free(ws);
    return 0;
}

/* The correction of B_0 at q f_L, q < nq, on the grid of the parametric
 * excitation with a ring of M units, into corr[q]: lines 0, the full
 * lattice on the grid f_L / M (every κ of every row, the path of before
 * st_doppler_correct_lines); 1, st_doppler_correct_lines (the rows q M
 * solve every κ, the rows between one residue). */
static int smeared_correction(const st_track *t, const st_case *c, int lines,
                              int M, int nx, int nq, double complex *corr)
{
    double fL = c->vehicle.speed / st_case_period(c), x0 = c->vehicle.wheel_x;
    st_error e;
    int rc;
    if (lines) {
        rc = st_doppler_correct_lines(t, c->vehicle.speed, &x0, 1, 0, nx, fL,
                                      (size_t)nq, M, 12.0, corr, &e);
    } else {
        size_t ni = (size_t)(nq - 1) * (size_t)M + 1;
        double complex *all = calloc(ni, sizeof *all);
        rc = all ? st_doppler_correct(t, c->vehicle.speed, &x0, 1, 0, nx,
                                      fL / M, 0.0, ni, 12.0, 0, all, &e)
                 : ST_ENOMEM;
        for (int q = 0; rc == ST_OK && q < nq; q++)
            corr[q] = all[(size_t)q * (size_t)M];
        free(all);
    }
    if (rc != ST_OK)
        st_test_true(0, "Doppler correction on the parametric grid (%s): %s",
                     lines ? "st_doppler_correct_lines" : "full lattice",
                     rc == ST_ENOMEM ? "out of memory" : e.msg);
    return rc;
}

static void test_smeared_closed_form(void)
{
    st_case c;
    st_smeared_load s;
    st_track *t = smeared_track(&c, &s);
    if (!t)
        return;
    double L = st_case_period(&c), fL = c.vehicle.speed / L;
    /* ring of M units = 42 m, the ring of test_moving.c's closed-form
     * check (df = 2 Hz there); N = 0, the point harmonic B_0 only */
    enum { M = 147, nx = 64, nq = 5 };
    double complex corr[2][nq];
    double x0 = c.vehicle.wheel_x;
    gsl_integration_workspace *w = gsl_integration_workspace_alloc(4000);
    for (int lines = 0; lines < 2; lines++) {
        if (smeared_correction(t, &c, lines, M, nx, nq, corr[lines]) != ST_OK)
            break;
        const char *path = lines ? "st_doppler_correct_lines"
                                 : "the full lattice";
        double worst = 0.0, err0 = 0.0, qs0 = 0.0;
        for (int q = 0; q < nq; q++) {
            /* the static load: the quasi-stationary receptance well above
             * the rail segments' loss of digits (it is the same for any f
             * this far below the first resonance) */
            double f = q == 0 ? 0.01 : q * fL;
            double complex a0;
            if (qs_a0(t, x0, f, nx, &a0)) {
                st_test_true(0, "quasi-stationary receptance at %g Hz", f);
                break;
            }
            s.Om = 2 * M_PI * q * fL;
            double complex ref = st_smeared_load_receptance(&s, w);
            double complex b = a0 + corr[lines][q];
            double err = cabs(b - ref) / cabs(ref),
                   eq = cabs(a0 - ref) / cabs(ref);
            st_test_note("smeared track, 300 km/h, %s, Omega = %d f_L = "
                         "%.1f Hz: |B_0| = %.5e m/N, closed form %.5e, rel. "
                         "error %.2e (quasi-stationary %.2e)", path, q,
                         q * fL, cabs(b), cabs(ref), err, eq);
            worst = fmax(worst, err);
            if (q == 0)
                err0 = err, qs0 = eq;
        }
        /* 2e-3: test_moving.c's bound on the (k + ½) δ grid, the smearing */
        st_test_le(worst, 2e-3, "smeared track, parametric grid q f_L / M "
                   "(phi = 0, M = %d, kappa_max 12 rad/m), %s, Omega = 0 .. "
                   "4 f_L: B_0 = a_0 + Doppler correction vs the closed-form "
                   "moving-load receptance, worst complex rel. error", M,
                   path);
        st_test_true(err0 < 0.2 * qs0, "%s: at the static load (Omega = 0) "
                     "the correction removes most of the quasi-stationary "
                     "error (%.2e -> %.2e)", path, qs0, err0);
        if (lines) {
            double d = 0.0, big = 0.0;
            for (int q = 0; q < nq; q++) {
                d = fmax(d, cabs(corr[1][q] - corr[0][q]));
                big = fmax(big, cabs(corr[0][q]));
            }
            /* not equal to rounding: the travelling-wave solves depend on
             * where their batch of κ starts (the phase recurrence; 1e-11 …
             * 1e-10 of p at 2–80 Hz on this track, measured) and the
             * correction is a difference a few hundred times smaller than
             * its terms; the new path's sample grid is also the one
             * symmetric about the slab's middle fastener (aliasing) */
            st_test_le(d / big, 1e-5, "guard: st_doppler_correct_lines vs "
                       "the full lattice, smeared track, Omega = 0 .. 4 f_L: "
                       "max |diff| / max |correction|");
        }
    }
    gsl_integration_workspace_free(w);
    st_track_free(t);
}

/* The rigid-base track of cases/rigid_support.ini (the reference rail on
 * its fasteners, a uniformly supported rail of period d), one wheel. */
static st_track *rigid_track(st_case *c, double *x0)
{
    st_case_reference(c);
    c->slab.model = ST_BED_RIGID;
    c->vehicle.model = ST_VEHICLE_WHEEL;
    c->vehicle.speed = 300 / 3.6;
    c->solver.fmax = 2500.0;
    *x0 = c->vehicle.wheel_x;
    return st_test_track(c);
}

/* The static row (Ω = 0) continues the rows Ω = δ, 2δ, 3δ: B_m − a_m is
 * continuous from above at Ω = 0 (a_m at 0+, the sign hysteretic damping
 * takes), so row 0 equals the cubic extrapolation 3c_1 − 3c_2 + c_3 of the
 * next three to O(δ³).  The harmonics of the fastener family, m = ±9, ±18,
 * ±27, are those that drive the lines v/d, 2v/d, 3v/d.  With the static
 * row solved at 1e-6 δ they were off by 2 % to 300 %. */
static void test_static_row(void)
{
    st_case c;
    double x0;
    st_track *t = rigid_track(&c, &x0);
    if (!t)
        return;
    int N = 14, M = 12, nx = 64; /* |m| <= 2N = 28 */
    size_t nm = (size_t)(4 * N + 1), ni = 4;
    double fL = c.vehicle.speed / st_case_period(&c);
    double complex *corr = calloc(ni * nm, sizeof *corr);
    st_error e;
    if (!corr || st_doppler_correct(t, c.vehicle.speed, &x0, 1, N, nx, fL / M,
                                    0.0, ni, 12.0, 0, corr, &e) != ST_OK) {
        st_test_true(0, "Doppler correction: %s", corr ? e.msg : "no memory");
        free(corr), st_track_free(t);
        return;
    }
    static const int ms[7] = {0, 9, -9, 18, -18, 27, -27};
    double worst = 0.0;
    int wm = 0;
    for (int z = 0; z < 7; z++) {
        const double complex *c0 = corr + (size_t)(ms[z] + 2 * N);
        double complex r[4];
        for (int i = 0; i < 4; i++)
            r[i] = c0[(size_t)i * nm];
        double complex ex = 3.0 * r[1] - 3.0 * r[2] + r[3];
        double big = fmax(cabs(r[1]), fmax(cabs(r[2]), cabs(r[3])));
        double d = cabs(r[0] - ex) / big;
        st_test_note("rigid base, 300 km/h, M = %d: correction of B_%d at "
                     "Omega = 0: |row 0 - extrapolation of rows 1-3| / max "
                     "|rows 1-3| = %.2e", M, ms[z], d);
        if (d > worst)
            worst = d, wm = ms[z];
    }
    st_test_le(worst, 5e-3, "the static row of the parametric grid continues "
               "the rows delta, 2 delta, 3 delta (worst harmonic m = %d)", wm);
    free(corr);
    st_track_free(t);
}

/* Guard: on the parametric grid (phi = 0, the static row its own mirror)
 * the thinned κ lattice (sk = 3: a ring of 42 units thinned to 14) equals
 * the full one.  Their difference is the images of a 79 m ring. */
static void test_thinning_guard(void)
{
    st_case c;
    double x0;
    st_track *t = rigid_track(&c, &x0);
    if (!t)
        return;
    int N = 5, M = 42, nx = 64; /* |m| <= 10: the v/d harmonic 9 */
    size_t nm = (size_t)(4 * N + 1), ni = (size_t)M + 1;
    double fL = c.vehicle.speed / st_case_period(&c);
    double complex *a = calloc(ni * nm, sizeof *a), *b = calloc(ni * nm, sizeof *b);
    st_error e;
    int rc = !a || !b;
    for (int thin = 0; !rc && thin < 2; thin++)
        rc = st_doppler_correct(t, c.vehicle.speed, &x0, 1, N, nx, fL / M,
                                0.0, ni, 6.0, thin, thin ? b : a, &e);
    if (rc) {
        st_test_true(0, "Doppler correction: %s", a && b ? e.msg : "no memory");
    } else {
        double worst = 0.0, all = 0.0;
        for (size_t i = 0; i < ni; i++) {
            double big = 0.0, d = 0.0;
            for (size_t z = 0; z < nm; z++) {
                big = fmax(big, cabs(a[i * nm + z]));
                d = fmax(d, cabs(a[i * nm + z] - b[i * nm + z]));
            }
            all = fmax(all, d / big);
            if (i % (size_t)M == 0)
                worst = fmax(worst, d / big);
        }
        /* between the multiples of sk the thinned lattice's nodes miss
         * ω = 0, where hysteretic damping jumps: an O(dk) error there, on
         * rows the parametric excitation does not use */
        st_test_note("thinned vs full lattice, every row 0..M: %.2e", all);
        st_test_le(worst, 2e-3, "parametric grid, rigid base, 300 km/h, M = "
                   "%d, kappa_max 6: thinned lattice (sk = 3) vs the full "
                   "one at Omega = 0 and f_L (the rows q M the parametric "
                   "excitation uses): max_m |diff| / max_m |corr|", M);
    }
    free(a), free(b);
    st_track_free(t);
}

/* Decay (dB/m) of the slowest wave of the smeared track at f: the roots
 * K = k² of the Timoshenko beam on the pads, D(k, ω) = 0 (st_smeared_symbol),
 * a quadratic in K; the slowest wave has the smallest |Im k|. */
static double smeared_decay(const st_smeared_load *sm, double f)
{
    const st_smeared_beam *s = &sm->b;
    double w = 2 * M_PI * f;
    double complex EI = s->EI * (1 + I * s->eta), kga = s->kga * (1 + I * s->eta);
    double complex kf = s->kf + I * w * s->cf;
    double complex A = kga * EI;
    double complex B = kga * (kga - s->ri * w * w) + EI * (kf - s->ra * w * w) - kga * kga;
    double complex C = (kf - s->ra * w * w) * (kga - s->ri * w * w);
    double complex sq = csqrt(B * B - 4 * A * C);
    double complex K[2] = {(-B + sq) / (2 * A), (-B - sq) / (2 * A)};
    double slow = INFINITY;
    for (int j = 0; j < 2; j++)
        slow = fmin(slow, fabs(cimag(csqrt(K[j]))));
    return 20 * log10(exp(1.0)) * slow;
}

/* The ring's decay rate on the smeared track against the slowest wave of
 * the continuous beam on the pads (closed form, the same 2 % frequency
 * grid from 1 Hz), and the ring it gives. */
static void test_ring_decay(void)
{
    st_case c;
    st_smeared_load s;
    st_track *t = smeared_track(&c, &s);
    if (!t)
        return;
    double x0 = c.vehicle.wheel_x, f_top = 1200.0, ref = INFINITY, fref = 0;
    for (double f = 1.0; f < f_top * 1.02; f *= 1.02) {
        double fe = fmin(f, f_top), dd = smeared_decay(&s, fe);
        if (dd < ref)
            ref = dd, fref = fe;
    }
    st_moving_ring ring;
    st_error e;
    if (st_moving_parametric_ring(t, &x0, 1, f_top, &ring, &e) != ST_OK) {
        st_test_true(0, "parametric ring: %s", e.msg);
        st_track_free(t);
        return;
    }
    double L = st_case_period(&c);
    st_test_note("smeared track, 1-%g Hz: slowest wave %.4f dB/m at %.1f Hz "
                 "(closed form %.4f dB/m at %.1f Hz); ring %d units = %.1f m",
                 f_top, ring.decay_db_m, ring.decay_hz, ref, fref, ring.units,
                 ring.units * L);
    st_test_rel(ring.decay_db_m, ref, 0.05, "parametric ring: decay rate of "
                "the slowest wave (point receptance's fall over 3-6 m) vs the "
                "beam on the pads (dB/m)");
    st_test_true(ring.units * L * ring.decay_db_m >= 80.0 &&
                 (ring.units - 1) * L * ring.decay_db_m < 80.0,
                 "the ring (%d units) is the least with >= 80 dB of decay",
                 ring.units);
    st_track_free(t);
}

/* Guard: st_moving_parametric's lines (the lattice of
 * st_doppler_correct_lines) against the same with the full lattice of
 * before (every κ of every row), the reference train (8 wheels), rigid base and the beam
 * bed on the 25 MPa/m damping mat, at 300 and 100 km/h, N and κ_max
 * converging v/d (N = L_u/d + 1, 12 rad/m): every line n = 1..N of every
 * wheel within 0.01 dB.  The slab-passing lines of the uniformly supported
 * rigid base are zero (2e-7 of v/d, docs/MOVING.md): lines below 1e-4 of
 * the largest are compared as complex differences relative to it. */
#define GUARD_DB 0.01
#define GUARD_FLOOR 1e-4

static void test_lines_guard(int bed, double kmh)
{
    st_case c;
    st_case_reference(&c);
    c.slab.model = bed ? ST_BED_BEAM : ST_BED_RIGID;
    if (bed)
        c.isolating_layer.k = 25e6;
    c.vehicle.speed = kmh / 3.6;
    c.solver.fmax = 2500.0;
    const char *name = bed ? "damping mat 25 MPa/m" : "rigid base";
    int N = (int)lround(st_case_period(&c) / c.fastener.spacing) + 1;
    st_track *t = st_test_track(&c);
    size_t nw = 8, nl = (size_t)(2 * N + 1) * nw;
    double complex *F[2] = {calloc(nl, sizeof **F), calloc(nl, sizeof **F)};
    double cpu[2] = {0.0, 0.0};
    int rc = t && F[0] && F[1] ? ST_OK : ST_ENOMEM;
    st_error e;
    for (int ref = 0; rc == ST_OK && ref < 2; ref++) {
        st_moving_opts o = {.harmonics = N, .kappa_max = 12.0};
        clock_t c0 = clock();
        rc = st_moving_parametric_lattice(t, &o, ref, F[ref], &e);
        cpu[ref] = (double)(clock() - c0) / CLOCKS_PER_SEC;
    }
    if (rc != ST_OK) {
        st_test_true(0, "%s, %g km/h: parametric excitation: %s", name, kmh,
                     rc == ST_ENOMEM ? "out of memory" : e.msg);
    } else {
        double big = 0.0, worst_db = 0.0, worst_small = 0.0;
        int wn = 0, n_db = 0;
        for (size_t z = (size_t)(N + 1) * nw; z < nl; z++)
            big = fmax(big, cabs(F[1][z]));
        for (int n = 1; n <= N; n++)
            for (size_t j = 0; j < nw; j++) {
                double complex a = F[0][(size_t)(n + N) * nw + j],
                               b = F[1][(size_t)(n + N) * nw + j];
                if (cabs(b) < GUARD_FLOOR * big) {
                    worst_small = fmax(worst_small, cabs(a - b) / big);
                    continue;
                }
                double db = fabs(20.0 * log10(cabs(a) / cabs(b)));
                n_db++;
                if (db >= worst_db)
                    worst_db = db, wn = n;
            }
        st_test_note("%s, %g km/h, 8 wheels, N = %d, kappa_max 12: "
                     "st_moving_parametric %.2f s CPU, with the full "
                     "lattice %.2f s CPU; %d lines compared in dB, the rest (below "
                     "%g of the largest) differ by %.1e of it", name, kmh, N,
                     cpu[0], cpu[1], n_db, GUARD_FLOOR, worst_small);
        st_test_le(worst_db, GUARD_DB, "guard: %s, %g km/h: parametric "
                   "lines 2|F_n|, n = 1..%d, every wheel, lattice of "
                   "st_doppler_correct_lines vs the full one, worst |dL| "
                   "(dB, at n = %d)", name, kmh, N, wn);
        st_test_le(worst_small, 1e-6, "guard: %s, %g km/h: the lines below "
                   "%g of the largest, |diff| / largest line", name, kmh,
                   GUARD_FLOOR);
    }
    free(F[0]), free(F[1]);
    st_track_free(t);
}

int main(void)
{
    gsl_set_error_handler_off();
    test_smeared_closed_form();
    test_static_row();
    test_thinning_guard();
    test_ring_decay();
    for (int bed = 0; bed < 2; bed++) {
        test_lines_guard(bed, 300.0);
        test_lines_guard(bed, 100.0);
    }
    return st_test_summary();
}
