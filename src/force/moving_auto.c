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
#include <complex.h>
#include <math.h>

#include "force_impl.h"
#include "../rail/rail_impl.h"

/* The rough-rail correction's automatic κ range per Ω (docs/MOVING.md,
 * "Session 10: a κ range per Ω").  A force PSD row at f feels κ up to
 * the wavenumbers where the track's moving-load response has its peaks:
 * the rail's propagating wave k_free(f) with its Bloch partner across the
 * fastener zone edge π/d, so k_free + π/d (at least KAPPA_AUTO_FLOOR);
 * and around the pinned–pinned frequency, where the fasteners couple the
 * wave strongly to its first space harmonic k_free + 2π/d, that
 * harmonic's partner too: k_free + 3π/d.  "Around": while k_free lies in
 * [KAPPA_PP_FROM, KAPPA_PP_TO] π/d.  Measured (session 10, km runs of
 * κ_max 4 … 40, reference track and damping mat, 300 km/h): rows need
 * 4–6 rad/m below 450 Hz (k_free < 0.65 π/d), 14–20 in 450–1150 Hz
 * (0.65–1.15 π/d) for 0.5 % per row, 10–12 above 1200 Hz. */
#define KAPPA_AUTO_FLOOR 6.0
#define KAPPA_PP_FROM 0.6
#define KAPPA_PP_TO 1.2

/* k_free(f): the free Timoshenko rail's propagating bending wavenumber. */
static double free_wavenumber(const st_rail_params *r, double f)
{
    double complex s[2];
    st_rail_wavenumbers(r, 2.0 * M_PI * fmax(f, 1e-3), s);
    return fmax(fabs(cimag(s[0])), fabs(cimag(s[1])));
}

/* The κ a force row at f needs (above). */
static double row_kappa(const st_case *c, double f, double f_from,
                        double f_to)
{
    double pd = M_PI / c->fastener.spacing, kf = free_wavenumber(&c->rail, f);
    double j = f >= f_from && f <= f_to ? 3.0 : 1.0;
    return fmax(KAPPA_AUTO_FLOOR, kf + j * pd);
}

double st_moving_kappa_need(const st_case *c, int N, double f)
{
    double d = c->fastener.spacing, L = st_case_period(c);
    double w = (double)N * c->vehicle.speed / L;
    double f_from = st_timo_pinned_freq(&c->rail, d / KAPPA_PP_FROM);
    double f_to = st_timo_pinned_freq(&c->rail, d / KAPPA_PP_TO);
    /* the rows its sidebands Ω ± n f_L reach, |n| ≤ N (at |f|: the
     * window [max(Ω − N f_L, 0), Ω + N f_L]); both branches of
     * row_kappa grow with f, so their largest is at the window's top and
     * at the pinned–pinned zone's top inside it */
    double lo = fmax(fabs(f) - w, 0.0), hi = fabs(f) + w;
    double need = row_kappa(c, hi, f_from, f_to);
    if (lo <= f_to && hi >= f_from)
        need = fmax(need, row_kappa(c, fmin(hi, f_to), f_from, f_to));
    return need;
}

void st_moving_kappa_span(const st_case *c, int N, double f_top, double *lo,
                          double *hi)
{
    /* both branches grow with Ω, the zone only adds: the least at Ω = 0,
     * the largest at f_top or where the window's top meets the zone's */
    double d = c->fastener.spacing;
    double w = (double)N * c->vehicle.speed / st_case_period(c);
    double f_from = st_timo_pinned_freq(&c->rail, d / KAPPA_PP_FROM);
    double f_to = st_timo_pinned_freq(&c->rail, d / KAPPA_PP_TO);
    *lo = st_moving_kappa_need(c, N, 0.0);
    *hi = st_moving_kappa_need(c, N, f_top);
    if (f_top + w >= f_from)
        *hi = fmax(*hi, st_moving_kappa_need(c, N,
                                             fmax(fmin(f_to - w, f_top), 0.0)));
}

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
    ch->kappa_lo = ch->kappa_hi = ch->kappa_max;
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
    /* the rough-rail correction's κ per Ω (st_moving_kappa_need) over the
     * coefficient rows up to f_top + N f_L */
    if (s->kappa_max_auto)
        st_moving_kappa_span(c, ch->harmonics,
                             f_top + ch->harmonics * v / L, &ch->kappa_lo,
                             &ch->kappa_hi);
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
    cr.solver.kappa_max_auto = s->kappa_max_auto;
    cp.solver.kappa_max_auto = 0;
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
    cr.solver.kappa_max = ch->kappa_max; /* kappa_max_auto: its range per Ω */
    return st_moving_track_fmax(&cr, fmax);
}
