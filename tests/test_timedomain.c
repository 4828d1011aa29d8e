/* tests/test_timedomain.c — the time-domain solution against the moving
 * formulation (docs/TIMEDOMAIN.md).
 *
 * Two independent methods for the same linear model: src/timedomain
 * integrates the finite window in time (Newmark, rail elements, modal bed,
 * moving wheel); src/force solves the Hill system of the infinite
 * periodic track in the frequency domain (exact rail segments, cyclic
 * reduction).  They share only the case data and the supported bed modes.
 *
 *  - rough rail: Welch PSD of the time-domain contact force vs
 *    st_moving_psd with the same roughness PSD, one-third-octave bands
 *    20–1000 Hz, rigid case and vibration-damping case (beam bed, 25 MPa/m);
 *  - rough rail, damping case at 300 km/h: also the track-bed power (the
 *    energy spectra of the slab units passing through the window vs
 *    st_moving_bed_psd);
 *  - smooth rail: the fastener-passing line v/d of the contact force
 *    (frequency and amplitude) vs st_moving_parametric, 72 and 300 km/h.
 *  - refactoring guard (issue 10): the condensed Cholesky solver against
 *    the band LU of the whole window it replaced (st_td_opts.reference),
 *    rigid and beam beds: one solve with K_eff within 1e-12; static load +
 *    roughness, 400 steps: every recorded history within 1e-10 of its
 *    largest value (the rounding of the two solvers, 1e-16 a solve, is
 *    carried along by the undamped Newmark rule: 1e-11 after 400 steps).
 * The frequency domain uses the moving-load Green's function (Doppler);
 * its quasi-stationary form misses the damping mat and the smooth-rail
 * line at 300 km/h by up to 7.6 dB (docs/MOVING.md). */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <lapacke.h>

#include "slabtrack.h"
#include "slabtrack_timedomain.h"
#include "line_amp.h"
#include "td_case.h"
#include "st_test.h"
#include "../src/timedomain/timedomain_impl.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define N_HARM 10

typedef struct {
    size_t n;
    double *f, *psd;
} spectrum;

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The moving-formulation PSDs of the contact force and of the rail
 * deflection under the contact (st_td_predict: u_n = r δ_n0 − (A_W F_n)
 * − F_n/k_H, its acceleration PSD divided by ω⁴) under the roughness band
 * of o, on a grid of step df. */
static int fd_spectrum(const st_case *c0, const st_td_opts *o, double df,
                       spectrum *s, spectrum *su, spectrum *sb, spectrum *si)
{
    st_case c = *c0;
    double fL = c.vehicle.speed / st_case_period(&c);
    c.solver.fmax = o->rough_fmax + (N_HARM + 1) * fL;
    st_error e;
    st_track *t = NULL;
    st_td_prediction *p = NULL;
    double t0 = now();
    if (st_track_alloc(&c, &t, &e) ||
        st_td_predict(t, N_HARM, o->rough_fmax, df, o->rough_fmin, 0, &p, &e)) {
        st_test_true(0, "frequency domain: %s", e.msg);
        st_track_free(t);
        return 1;
    }
    st_test_note("frequency domain: moving formulation, %d harmonics, %zu "
                 "frequencies up to %g Hz in %.2f s", N_HARM, p->n,
                 o->rough_fmax, now() - t0);
    s->n = su->n = p->n;
    s->f = malloc(p->n * sizeof *s->f);
    s->psd = malloc(p->n * sizeof *s->psd);
    su->f = malloc(p->n * sizeof *su->f);
    su->psd = malloc(p->n * sizeof *su->psd);
    for (size_t k = 0; k < p->n; k++) {
        double w2 = pow(2 * M_PI * p->f[k], 2);
        s->f[k] = su->f[k] = p->f[k];
        s->psd[k] = p->force_psd[k];
        su->psd[k] = p->accel_psd[k] / (w2 * w2);
    }
    si->n = 0;
    if (p->impact_psd) {
        si->n = p->n;
        si->f = malloc(p->n * sizeof *si->f);
        si->psd = malloc(p->n * sizeof *si->psd);
        for (size_t k = 0; k < p->n; k++) {
            si->f[k] = p->f[k];
            si->psd[k] = p->impact_psd[k];
        }
    }
    sb->n = 0;
    if (p->bed_psd) {
        sb->n = p->n;
        sb->f = malloc(p->n * sizeof *sb->f);
        sb->psd = malloc(p->n * sizeof *sb->psd);
        for (size_t k = 0; k < p->n; k++) {
            sb->f[k] = p->f[k];
            sb->psd[k] = p->bed_psd[k];
        }
    }
    st_td_prediction_free(p);
    st_track_free(t);
    return 0;
}

static int td_spectrum(const st_td_result *res, const double *x, size_t seg,
                       spectrum *s, size_t *segs)
{
    st_error e;
    s->psd = malloc((seg / 2 + 1) * sizeof *s->psd);
    s->f = malloc((seg / 2 + 1) * sizeof *s->f);
    if (st_welch_psd(x, res->n, res->dt, seg, s->psd, &s->n, &e)) {
        st_test_true(0, "welch: %s", e.msg);
        return 1;
    }
    for (size_t k = 0; k < s->n; k++)
        s->f[k] = (double)k / ((double)seg * res->dt);
    *segs = (res->n - seg) / (seg / 2) + 1;
    return 0;
}

/* The impact power PSD of the record, Re S_{F v} of the contact force and
 * the rail velocity under it, by polarisation of two Welch PSDs:
 * Re S_xy = (S_{x+ay} − S_{x−ay}) / 4a (a scales v to the force). */
static int td_impact(const st_td_result *res, size_t seg, spectrum *s,
                     size_t *segs)
{
    double *x = malloc(res->n * sizeof *x), a = 0.0, fs = 0.0, vs = 0.0;
    for (size_t i = 0; i < res->n; i++)
        fs += res->force[i] * res->force[i], vs += res->rail_v[i] * res->rail_v[i];
    a = vs > 0.0 ? sqrt(fs / vs) : 1.0;
    spectrum sp = {0}, sm = {0};
    st_td_result r = *res;
    r.force = x;
    int bad = !x;
    for (int sg = 0; !bad && sg < 2; sg++) {
        for (size_t i = 0; i < res->n; i++)
            x[i] = res->force[i] + (sg ? -a : a) * res->rail_v[i];
        bad = td_spectrum(&r, x, seg, sg ? &sm : &sp, segs);
    }
    if (!bad) {
        s->n = sp.n;
        s->f = sp.f;
        s->psd = sp.psd;
        for (size_t k = 0; k < sp.n; k++)
            s->psd[k] = (sp.psd[k] - sm.psd[k]) / (4.0 * a);
        sp.f = sp.psd = NULL;
    }
    free(x), free(sp.f), free(sp.psd), free(sm.f), free(sm.psd);
    return bad;
}

static void spectrum_free(spectrum *s)
{
    free(s->f), free(s->psd);
}

/* The record as a user's time-domain code would write it: time, contact
 * force, rail acceleration under the contact (second differences of the
 * rail deflection there). */
static int write_record(const st_td_result *r, const char *path)
{
    FILE *fp = fopen(path, "w");
    if (!fp)
        return 1;
    fprintf(fp, "# slabtrack time-domain solver, dt %g s\n"
                "time_s,force_n,rail_disp_m,rail_accel_ms2\n", r->dt);
    for (size_t i = 0; i < r->n; i++) {
        size_t a = i > 0 ? i - 1 : 0, b = i + 1 < r->n ? i + 1 : r->n - 1;
        size_t m = a == i ? i + 1 : b == i ? i - 1 : i;
        a = m - 1, b = m + 1;
        double acc = (r->rail_u[b] - 2 * r->rail_u[m] + r->rail_u[a]) /
                     (r->dt * r->dt);
        fprintf(fp, "%.10g,%.10e,%.10e,%.10e\n", (double)i * r->dt,
                r->force[i], r->rail_u[i], acc);
    }
    return fclose(fp) != 0;
}

/* Rough rail, dynamic part only (no static load, so no parametric lines):
 * one-third-octave bands k_lo..k_hi of the two force PSDs.  assert = 0
 * prints the bands without a check (a known disagreement, see the doc). */
/* Worst band difference found (dB), for the compare check. */
static double last_worst;

static void rough_agreement(const st_case *c, const st_td_opts *o, size_t seg,
                            double df, int k_lo, int k_hi, int assert,
                            const char *what, const char *csv)
{
    st_td_result *res = NULL;
    st_error e;
    if (st_td_run(c, o, &res, &e)) {
        st_test_true(0, "%s: time domain: %s", what, e.msg);
        return;
    }
    st_test_note("%s: time domain %zu equations, band %zu, dt %g s, %.2f s "
                 "of travel in %.2f s", what, res->n_dof, res->kl, o->dt,
                 o->run_in + o->duration, res->seconds);
    if (csv && write_record(res, csv))
        st_test_true(0, "%s: cannot write %s", what, csv);
    spectrum td = {0}, fd = {0}, tdu = {0}, fdu = {0}, fdb = {0}, tdi = {0},
             fdi = {0};
    size_t segs = 0;
    if (td_spectrum(res, res->force, seg, &td, &segs) ||
        td_spectrum(res, res->rail_u, seg, &tdu, &segs) ||
        td_impact(res, seg, &tdi, &segs) ||
        fd_spectrum(c, o, df, &fd, &fdu, &fdb, &fdi)) {
        spectrum_free(&td), spectrum_free(&fd), st_td_result_free(res);
        spectrum_free(&tdu), spectrum_free(&fdu), spectrum_free(&fdb);
        spectrum_free(&tdi), spectrum_free(&fdi);
        return;
    }
    spectrum tdb = {res->n_bed, res->bed_f, res->bed_psd};
    static const char *qty[4] = {"contact-force", "rail-deflection (under "
                                 "the contact)", "impact power", "track-bed "
                                 "power"};
    for (int iq = 0; iq < 4; iq++) {
        const spectrum *sa[4] = {&td, &tdu, &tdi, &tdb};
        const spectrum *sb[4] = {&fd, &fdu, &fdi, &fdb};
        const spectrum *a = sa[iq], *b = sb[iq];
        if (a->n == 0 || b->n == 0)
            continue;
        double worst = 0, worst_fc = 0, worst_sd = 0, sd_max = 0;
        for (int k = k_lo; k <= k_hi; k++) {
            double fc = st_third_octave_centre(k), lo, hi;
            st_third_octave_edges(k, &lo, &hi);
            double bt = st_band_integral(a->f, a->psd, a->n, lo, hi);
            double bf = st_band_integral(b->f, b->psd, b->n, lo, hi);
            double d = 10 * log10(bt / bf);
            /* relative std of a band of a Welch estimate ≈ 1/sqrt(K bins);
             * bed power: K the units passed, a bin 1 / passage time */
            double bins = (hi - lo) * (double)seg * res->dt;
            double sd = 10 * log10(1 + 1 / sqrt((double)segs * bins));
            if (iq == 3) {
                double pass = o->n_units * st_case_period(c) / c->vehicle.speed;
                sd = 10 * log10(1 + 1 / sqrt((double)res->bed_units *
                                             fmax(1.0, (hi - lo) * pass)));
            }
            sd_max = fmax(sd_max, sd);
            st_test_note("%s, %s: band %7.2f Hz: time %.4e, frequency %.4e, "
                         "diff %+.2f dB (stat. %.2f dB)", what, qty[iq], fc,
                         bt, bf, d, sd);
            if (fabs(d) > fabs(worst))
                worst = d, worst_fc = fc, worst_sd = sd;
        }
        if (iq == 0)
            last_worst = worst;
        if (assert)
            st_test_le(fabs(worst), 1.0, "%s: worst 1/3-octave band %.0f-%.0f "
                       "Hz of the %s PSD, |time domain - moving formulation| "
                       "(dB), at %.1f Hz (%zu %s, stat. error there %.2f dB, "
                       "at most %.2f dB)", what, st_third_octave_centre(k_lo),
                       st_third_octave_centre(k_hi), qty[iq], worst_fc,
                       iq == 3 ? res->bed_units : segs,
                       iq == 3 ? "unit passages" : "Welch segments", worst_sd,
                       sd_max);
        else
            st_test_note("%s: NOT ASSERTED: %s worst band %+.2f dB at %.1f Hz "
                         "(stat. %.2f dB)", what, qty[iq], worst, worst_fc,
                         worst_sd);
    }
    spectrum_free(&td), spectrum_free(&fd), st_td_result_free(res);
    spectrum_free(&tdu), spectrum_free(&fdu), spectrum_free(&fdb);
    spectrum_free(&tdi), spectrum_free(&fdi);
}

/* Smooth rail, static load: the fastener-passing line of the contact force
 * at speed v (assert = 0: printed only). */
static void smooth_line(double v, int assert)
{
    st_case c;
    st_td_case(&c, 0);
    c.vehicle.speed = v;
    st_td_opts o;
    st_td_opts_init(&o);
    o.rough_fmax = 0.0;
    o.duration = 1.0;
    st_td_result *res = NULL;
    st_error e;
    if (st_td_run(&c, &o, &res, &e)) {
        st_test_true(0, "smooth rail: time domain: %s", e.msg);
        return;
    }
    double lu = st_case_period(&c), fL = c.vehicle.speed / lu;
    int nd = (int)lround(lu / c.fastener.spacing);
    double fd_hz = nd * fL, best = 0, f_pk = 0, mean = 0;
    for (size_t i = 0; i < res->n; i++)
        mean += res->force[i] / (double)res->n;
    for (double f = fd_hz - 10; f <= fd_hz + 10; f += 0.005) {
        double a = st_line_amp(res->force, res->n, res->dt, f);
        if (a > best)
            best = a, f_pk = f;
    }
    double a_td = st_line_amp(res->force, res->n, res->dt, fd_hz);
    st_case cf = c;
    cf.solver.fmax = 300.0;
    st_track *t = NULL;
    st_moving_opts mo = {.harmonics = N_HARM};
    double complex Fn[2 * N_HARM + 1];
    if (st_track_alloc(&cf, &t, &e) || st_moving_parametric(t, &mo, Fn, &e)) {
        st_test_true(0, "smooth rail: moving formulation: %s", e.msg);
        st_track_free(t), st_td_result_free(res);
        return;
    }
    double a_fd = 2 * cabs(Fn[nd + N_HARM]), kmh = 3.6 * v;
    if (!assert) {
        st_test_note("smooth rail, %.0f km/h: NOT ASSERTED: line at v/d = %.2f "
                     "Hz: time %.2f N, moving formulation %.2f N, %+.2f dB "
                     "(peak at %.3f Hz)", kmh, fd_hz, a_td, a_fd,
                     20 * log10(a_td / a_fd), f_pk);
        st_track_free(t), st_td_result_free(res);
        return;
    }
    st_test_rel(mean, res->p0, 1e-3, "smooth rail, %.0f km/h: mean contact "
                "force = the static load P_0 (N)", kmh);
    st_test_abs(f_pk, fd_hz, 0.05, "smooth rail, %.0f km/h: frequency of the "
                "largest line within 10 Hz of v/d in the time-domain force "
                "(Hz) vs v/d", kmh);
    st_test_le(fabs(20 * log10(a_td / a_fd)), 1.0, "smooth rail, %.0f km/h: "
               "fastener-passing line at v/d = %.2f Hz, |20 lg(time %.2f N / "
               "moving formulation %.2f N)| (dB)", kmh, fd_hz, a_td, a_fd);
    st_track_free(t), st_td_result_free(res);
}

static char tmpdir[256], exe[512];

/* Runs `slabtrack compare` on rec with extra options; returns the exit
 * status, stderr in err. */
static int run_compare(const char *rec, const char *extra, const char *out,
                       char *err, size_t n)
{
    char cmd[2048], errpath[512];
    snprintf(errpath, sizeof errpath, "%s/stderr.txt", tmpdir);
    snprintf(cmd, sizeof cmd, "%s compare cases/rigid_support.ini --set "
             "vehicle.model=wheel --set rail.loss_factor=1e-3 --set "
             "solver.fmin=2 --time-domain %s %s -o %s 2> %s", exe, rec, extra,
             out, errpath);
    int rc = system(cmd);
    st_test_slurp(errpath, err, n);
    remove(errpath);
    return rc;
}

/* compare on the record of the rigid rough run reproduces the agreement. */
static void compare_record(const char *rec)
{
    char out[512], err[4096], *buf = malloc(1 << 20);
    snprintf(out, sizeof out, "%s/cmp.csv", tmpdir);
    int rc = run_compare(rec, "--dynamic", out, err, sizeof err);
    st_test_true(rc == 0, "compare on the time-domain record: exit 0 (got %d; "
                 "stderr: %s)", rc, err);
    st_test_slurp(out, buf, 1 << 20);
    double wf = NAN, wa = NAN;
    char *p = strstr(buf, "# summary: force: worst band difference ");
    if (p)
        wf = strtod(p + strlen("# summary: force: worst band difference "), NULL);
    p = strstr(buf, "# summary: rail_accel: worst band difference ");
    if (p)
        wa = strtod(p + strlen("# summary: rail_accel: worst band difference "), NULL);
    st_test_abs(wf, last_worst, 0.01, "compare: worst force band difference "
                "(dB) reproduces the in-process comparison");
    st_test_le(fabs(wa), 1.0, "compare: worst band 20-1000 Hz of the rail "
               "acceleration under the contact, |time - frequency| (dB)");
    remove(out);
    free(buf);
}

/* A malformed record: clear error with file:line, no output file. */
static void compare_bad(const char *what, int bad_row, const char *bad_text,
                        int jitter, const char *want)
{
    char rec[512], out[512], err[4096], place[600];
    snprintf(rec, sizeof rec, "%s/bad.csv", tmpdir);
    snprintf(out, sizeof out, "%s/bad_out.csv", tmpdir);
    FILE *fp = fopen(rec, "w");
    fprintf(fp, "# a record\ntime_s,force_n\n");
    for (int i = 0; i < 2000; i++) {
        double t = i * 1e-4 + (jitter && i == bad_row ? 3e-5 : 0.0);
        if (i == bad_row && bad_text)
            fprintf(fp, "%.6g,%s\n", t, bad_text);
        else
            fprintf(fp, "%.6g,%.6g\n", t, 65000.0 + 100 * sin(600 * t));
    }
    fclose(fp);
    remove(out);
    int rc = run_compare(rec, "", out, err, sizeof err);
    snprintf(place, sizeof place, "%s:%d:", rec, bad_row + 3);
    char *nl = strchr(err, '\n');
    if (nl && nl[1] == '\0')
        *nl = '\0';
    st_test_true(rc != 0 && strstr(err, place) && strstr(err, want),
                 "compare, %s: non-zero exit and stderr \"%s\" has \"%s\" "
                 "and \"%s\"", what, err, place, want);
    st_test_true(access(out, F_OK) != 0, "compare, %s: no output file", what);
    remove(rec);
}

/* The fast solver = the reference one (rounding only): one solve with
 * K_eff = K + (2/Δt) C + (4/Δt²) M against LAPACK's band LU. */
static void solve_guard(const st_case *c, const char *what)
{
    st_td_opts o;
    st_td_opts_init(&o);
    st_error e;
    st_bed_modes *b = NULL;
    td_model m;
    if ((c->slab.model != ST_BED_RIGID && st_bed_modes_for_case(c, 1, &b, &e)) ||
        td_model_build(c, b, &o, &m, &e)) {
        st_test_true(0, "solve guard: %s", e.msg);
        st_bed_modes_free(b);
        return;
    }
    size_t n = m.n, kl = m.kl, ld = 3 * kl + 1, lf = 2 * kl + 1;
    double dt = o.dt, sc = 2.0 / dt, sm = 4.0 / (dt * dt);
    double *ab = calloc(ld * n, sizeof *ab), *x1 = malloc(n * sizeof *x1),
           *x2 = malloc(n * sizeof *x2);
    lapack_int *ip = malloc(n * sizeof *ip);
    td_solver s;
    for (size_t j = 0; j < n; j++)
        for (size_t d = 0; d < lf; d++) {
            size_t at = d + j * lf;
            ab[kl + d + j * ld] = m.K[at] + sc * m.C[at] + sm * m.M[at];
        }
    for (size_t i = 0; i < n; i++)
        x1[i] = x2[i] = sin(0.37 * (double)i) + (i % 7 == 0);
    lapack_int N = (lapack_int)n, L = (lapack_int)kl;
    int ok = LAPACKE_dgbtrf(LAPACK_COL_MAJOR, N, N, L, L, ab, (lapack_int)ld,
                            ip) == 0 &&
             LAPACKE_dgbtrs(LAPACK_COL_MAJOR, 'N', N, L, L, 1, ab,
                            (lapack_int)ld, ip, x1, N) == 0 &&
             td_solver_build(&m, 1.0, sc, sm, &s, &e) == ST_OK;
    if (ok) {
        td_solver_solve(&s, x2);
        double big = 0, d = 0;
        for (size_t i = 0; i < n; i++) {
            big = fmax(big, fabs(x1[i]));
            d = fmax(d, fabs(x1[i] - x2[i]));
        }
        st_test_le(d / big, 1e-12, "%s: refactoring guard, K_eff x = b "
                   "(%zu equations, band %zu): condensed Cholesky (%zu "
                   "retained, band %zu) vs band LU of the window: max "
                   "|difference| / max |x|", what, n, kl, s.nr, s.kdr);
    } else {
        st_test_true(0, "solve guard: %s: factorisation failed", what);
    }
    td_solver_free(&s);
    free(ab), free(x1), free(x2), free(ip);
    td_model_free(&m);
    st_bed_modes_free(b);
}

/* The histories of the fast solver = those of the reference one. */
static void solver_guard(int bed)
{
    st_case c;
    st_td_case(&c, bed);
    const char *what = bed ? "beam bed 25 MPa/m" : "rigid";
    solve_guard(&c, what);
    st_td_opts o;
    st_td_opts_init(&o);
    o.run_in = 0.0;
    o.duration = 0.02;
    st_td_result *r[2] = {NULL, NULL};
    st_error e;
    for (int k = 0; k < 2; k++) {
        o.reference = k;
        if (st_td_run(&c, &o, &r[k], &e)) {
            st_test_true(0, "solver guard: time domain: %s", e.msg);
            st_td_result_free(r[0]);
            return;
        }
    }
    static const char *name[5] = {"contact force", "rail deflection",
                                  "wheel displacement", "bed displacement",
                                  "rail velocity"};
    for (int q = 0; q < 5; q++) {
        const double *a[2];
        for (int k = 0; k < 2; k++) {
            const double *h[5] = {r[k]->force, r[k]->rail_u, r[k]->wheel_u,
                                  r[k]->bed_u, r[k]->rail_v};
            a[k] = h[q];
        }
        double big = 0, d = 0;
        for (size_t i = 0; i < r[0]->n; i++) {
            big = fmax(big, fabs(a[1][i]));
            d = fmax(d, fabs(a[0][i] - a[1][i]));
        }
        if (big == 0.0) /* the rigid base does not move */
            continue;
        st_test_le(d / big, 1e-10, "%s: refactoring guard, condensed "
                   "Cholesky vs band LU of the whole window, %zu steps: max "
                   "|difference| / max |reference| of the %s", what,
                   r[0]->n, name[q]);
    }
    st_test_note("time domain, %s, %zu steps: %.3f s with the condensed "
                 "solver, %.3f s with the band LU (set-up included)", what,
                 r[0]->n, r[0]->seconds, r[1]->seconds);
    st_td_result_free(r[0]);
    st_td_result_free(r[1]);
}

int main(void)
{
    solver_guard(0);
    solver_guard(1);
    st_case c;
    st_td_opts o;
    st_td_opts_init(&o);
    o.dynamic_only = 1;
    o.duration = 4.0;
    st_td_case(&c, 0);
    const char *build = getenv("ST_TEST_BUILD");
    snprintf(exe, sizeof exe, "%s/slabtrack", build && *build ? build : "build");
    snprintf(tmpdir, sizeof tmpdir, "/tmp/st_test_td_XXXXXX");
    int have_dir = mkdtemp(tmpdir) != NULL, have_cli = access(exe, X_OK) == 0;
    char rec[600];
    snprintf(rec, sizeof rec, "%s/td.csv", tmpdir);
    rough_agreement(&c, &o, 16384, 1.0, -17, 0, 1, "rigid, 300 km/h",
                    have_dir ? rec : NULL);
    if (!have_dir || !have_cli) {
        st_test_true(0, "compare: CLI %s or temporary folder missing (build "
                     "with `make` first)", exe);
    } else {
        compare_record(rec);
        compare_bad("text in a number field", 700, "abc", 0, "is not a number");
        compare_bad("uneven time step", 900, NULL, 1, "uneven time steps");
        compare_bad("missing field", 1200, "", 0, "is not a number");
    }
    remove(rec);
    if (have_dir)
        rmdir(tmpdir);
    smooth_line(20.0, 1);
    smooth_line(300.0 / 3.6, 1); /* Doppler: the quasi-stationary form was 1.7 dB low */
    /* 25 MPa/m at 18 km/h: the slab resonances are slow compared with the
     * time a wheel spends on a slab, so the moving formulation's
     * quasi-stationary receptance holds; 20-200 Hz. */
    st_td_case(&c, 1);
    c.vehicle.speed = 5.0;
    st_td_opts_init(&o);
    o.dynamic_only = 1;
    o.dt = 2e-4, o.n_el = 4, o.n_units = 9, o.end_units = 2;
    o.duration = 8.0, o.rough_fmax = 300.0;
    rough_agreement(&c, &o, 8192, 0.25, -17, -7, 1, "beam bed 25 MPa/m, 18 km/h", NULL);
    /* The same at 300 km/h, where the slab bounce rings longer than a
     * wheel takes to cross a slab: the moving formulation needs the
     * moving-load Green's function (the quasi-stationary receptance was
     * 7.6 dB off at 25 Hz; docs/MOVING.md).  The track-bed power of the
     * time domain is the energy each slab unit takes in while it passes
     * through the window: 17 units, so that the slab bounce has rung down
     * (energy left at exit about 3 %) before a unit leaves; the 20 Hz band
     * moves from +1.7 dB (9 units) to -1.0 (13) to -0.2 (17). */
    st_td_case(&c, 1);
    st_td_opts_init(&o);
    o.dynamic_only = 1;
    o.n_el = 4, o.n_units = 17, o.end_units = 3, o.duration = 6.0;
    rough_agreement(&c, &o, 16384, 1.0, -17, 0, 1, "beam bed 25 MPa/m, 300 km/h", NULL);
    return st_test_summary();
}
