/* src/moving_load/moving_auto.c — the moving formulation's number of
 * harmonics N and wavenumber range κ_max when the case leaves them to the
 * program (solver.harmonics, solver.kappa_max absent or "auto"), chosen
 * from the band of the run and the slab and fastener passing frequencies
 * (docs/MOVING.md, "Automatic N and κ_max").
 *
 * Two uses of N and κ_max converge differently, so they are chosen apart:
 *  - the Hill system of the rough rail (st_moving_solve): the contact
 *    forces converge once the fastener-passing harmonic L_u/d is coupled
 *    (tests/test_moving.c: 2e-7 against N = 12 from N = 9 on the reference
 *    track), and the Doppler correction to 0.008 dB at κ_max = 12 rad/m;
 *  - the parametric lines of the static load (st_moving_parametric): line
 *    n v/d needs the harmonic n L_u/d and the wavenumbers 2πn/d around it
 *    (st_moving_lines_converged, the measured rule).  Every fastener line
 *    below the band's top is covered, at most MOVING_AUTO_LINES of them:
 *    the cost of the parametric lattice grows like the square of the
 *    lines covered (docs/MOVING.md gives the measured cost), and the lines
 *    above are then not computed (lines_capped says so).
 * A value the user set is used as it is for both. */
#include <math.h>

#include "force_impl.h"

/* Fastener lines the automatic choice converges at most (v/d, 2v/d,
 * 3v/d: 397 Hz at 300 km/h on the reference track). */
#define MOVING_AUTO_LINES 3
/* Positions per period for the Fourier coefficients of the receptance, per
 * unit of the highest fastener harmonic h the lines use: the coefficients
 * of the fastener family decay like 1/m² (a kink over each fastener), so
 * sampling aliases a relative (h/n_xi)² onto them; at the default 216
 * positions (12 h for 2v/d) 2v/d came out 2.2 % above the time domain, at
 * 432 within 0.4 % (docs/MOVING.md, "Against the time domain"). */
#define MOVING_AUTO_XI_PER_HARMONIC 16
/* ... and from the fourth line on, per unit of the highest converged
 * line's own harmonic n L_u/d: 4v/d came out 1.1 % low at 729 positions
 * (16 per unit of the harmonic 45 that N = 46 reaches), within 0.3 % at
 * 864 = 24 × 36 and 1188 (docs/MOVING.md, "Lines above 3v/d"). */
#define MOVING_AUTO_XI_LINE_FROM 4
#define MOVING_AUTO_XI_PER_LINE_HARMONIC 24

/* N and κ_max that converge the first k fastener lines by the rule of
 * st_moving_lines_converged (k ≥ 1): its "next line needs" from k − 1. */
static void lines_need(const st_case *c, int k, int *N, double *kappa)
{
    int n = 0, nn = 0;
    double kap = 1e-9, f, kn = 0.0;
    for (int j = 0; j < k; j++) {
        st_moving_lines_converged(c, n, kap, &f, &kn, &nn);
        n = nn > n ? nn : n;
        kap = kn > kap ? kn : kap;
    }
    *N = n;
    *kappa = kap;
}

int st_moving_choose(const st_case *c, double f_top, st_moving_choice *ch)
{
    const st_solver_params *s = &c->solver;
    double d = c->fastener.spacing, v = c->vehicle.speed;
    double L = st_case_period(c);
    int family = (int)lround(L / d); /* the fastener-passing harmonic */
    ch->harmonics_auto = s->harmonics_auto;
    ch->kappa_max_auto = s->kappa_max_auto;
    ch->lines_capped = 0;
    /* the roughness Hill system */
    ch->harmonics = s->harmonics_auto ? family + 1 : s->harmonics;
    ch->kappa_max = s->kappa_max_auto || !(s->kappa_max > 0.0)
                        ? ST_DOPPLER_KAPPA_MAX : s->kappa_max;
    if (!(v > 0.0) || !(d > 0.0) || !(L > 0.0)) {
        /* no passing frequencies (st_moving_solve refuses the case): the
         * values as they are, for the caller's message */
        ch->par_harmonics = ch->harmonics;
        ch->par_kappa_max = ch->kappa_max;
        ch->lines_hz = 0.0;
        ch->track_fmax = f_top;
        ch->par_n_xi_min = 0;
        return ST_OK;
    }
    /* the parametric lines: the fastener lines below f_top, at most
     * MOVING_AUTO_LINES, and at least the first (N ≥ the family + 1) */
    double lines_below = floor(f_top * d / v + 1e-9);
    int want = lines_below < MOVING_AUTO_LINES + 1.0 ? (int)fmax(lines_below, 0.0)
                                                    : MOVING_AUTO_LINES + 1;
    if (want > MOVING_AUTO_LINES) {
        want = MOVING_AUTO_LINES;
        ch->lines_capped = 1;
    }
    /* a value the user set limits the lines the other can converge */
    double fx, kx;
    int nx;
    if (!s->harmonics_auto) {
        int n_N = st_moving_lines_converged(c, s->harmonics, 1e9, &fx, &kx, &nx);
        want = n_N < want ? n_N : want;
    }
    if (!s->kappa_max_auto) {
        int n_K = st_moving_lines_converged(c, 1000000, ch->kappa_max, &fx,
                                            &kx, &nx);
        want = n_K < want ? n_K : want;
    }
    if (want < 1)
        want = 1;
    int n_need;
    double k_need;
    lines_need(c, want, &n_need, &k_need);
    ch->par_harmonics = s->harmonics_auto ? n_need : s->harmonics;
    if (s->kappa_max_auto)
        ch->par_kappa_max = fmax(k_need, ST_DOPPLER_KAPPA_MAX);
    else
        ch->par_kappa_max = s->kappa_max > 0.0 ? s->kappa_max
                                               : ST_DOPPLER_KAPPA_MAX;
    if (!s->harmonics_auto || !s->kappa_max_auto)
        ch->lines_capped = 0; /* the user's values: the note of
                               * st_moving_lines_converged tells */
    /* what the values converge, and the band the track needs */
    double f_conv, kn;
    int nn;
    st_moving_lines_converged(c, ch->par_harmonics, ch->par_kappa_max,
                              &f_conv, &kn, &nn);
    ch->lines_hz = f_conv;
    st_case cr = *c, cp = *c;
    cr.solver.harmonics = ch->harmonics, cr.solver.kappa_max = ch->kappa_max;
    cp.solver.harmonics = ch->par_harmonics;
    cp.solver.kappa_max = ch->par_kappa_max;
    ch->track_fmax = fmax(st_moving_track_fmax(&cr, f_top),
                          st_moving_track_fmax(&cp, 0.0));
    /* the highest fastener harmonic of the lines computed */
    int h = family * (ch->par_harmonics > family
                          ? (ch->par_harmonics - 1) / family : 1);
    ch->par_n_xi_min = MOVING_AUTO_XI_PER_HARMONIC * h;
    int lines = (int)lround(f_conv * d / v);
    if (lines >= MOVING_AUTO_XI_LINE_FROM &&
        ch->par_n_xi_min < MOVING_AUTO_XI_PER_LINE_HARMONIC * family * lines)
        ch->par_n_xi_min = MOVING_AUTO_XI_PER_LINE_HARMONIC * family * lines;
    return ST_OK;
}

int st_moving_choice_n_xi(const st_moving_choice *ch, const st_track *t)
{
    int nseg = (int)st_track_n_segments(t);
    if (ch->par_n_xi_min <= 0 || nseg < 1)
        return 0;
    int n = nseg * ((ch->par_n_xi_min + nseg - 1) / nseg);
    /* never fewer than the default takes (moving.c: ≥ 4N + 1 and 192) */
    int least = 4 * ch->par_harmonics + 1 > 192 ? 4 * ch->par_harmonics + 1 : 192;
    while (n < least)
        n += nseg;
    return n;
}

double st_moving_spectra_track_fmax(const st_case *c,
                                    const st_moving_choice *ch, double fmax,
                                    int parametric)
{
    if (parametric)
        return ch->track_fmax;
    st_case cr = *c;
    cr.solver.harmonics = ch->harmonics;
    cr.solver.kappa_max = ch->kappa_max;
    return st_moving_track_fmax(&cr, fmax);
}
