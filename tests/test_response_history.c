/* tests/test_response_history.c — the synthesised passage at fixed points
 * (src/response/response_history.c, docs/RESPONSE.md "Time history"):
 *  - the static load passing, on the smeared track, against the closed
 *    form of a constant load moving on the Timoshenko beam on the pads,
 *    u(t) = (P_0/π) ∫_0^κmax Re[G(κ, κv) e^{−iκξ}] dκ, ξ = x − X_0 − vt
 *    (GSL quadrature; the same |κ| ≤ κ_max as the lattice), and, at 1 m/s,
 *    the static bowl of the stationary track (G(κ, 0)); the static
 *    Winkler bowl P β/(2k) e^{−β|ξ|}(cos βξ + sin βξ) beside them;
 *  - Parseval: the record's energy in a band (its spectrum by FFTW)
 *    against the ESD integrated over the band, the mean over seeds within
 *    4 standard errors of the mean (random phases: each seed's band energy
 *    scatters), and the running RMS / peaks against the record;
 *  - the command: the same seed gives a byte-identical file, another seed
 *    another file. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <complex.h>
#include <fftw3.h>
#include <gsl/gsl_integration.h>

#include "slabtrack.h"
#include "smeared_track.h"
#include "st_test.h"
#include "../src/response/response_history.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

typedef struct {
    st_smeared_beam sb;
    double v, xi;
} bowl;

static double bowl_integrand(double k, void *p)
{
    const bowl *b = p;
    return creal(st_smeared_symbol(&b->sb, k, k * b->v) * cexp(-I * k * b->xi));
}

/* The static load passing at speed v (m/s), the record's band up to
 * f_top (Hz, above v κ_max/2π); stat_tol: the static bowl's distance
 * from the record, relative to the peak (the speed's effect). */
static void test_static_bowl(double speed, double f_top, double stat_tol)
{
    st_case c;
    double d = st_smeared_case(&c, 9);
    c.vehicle.speed = speed;
    /* (almost) no hysteretic rail loss: it is rate-independent, so it
     * would not vanish as v → 0 (the pads' viscous drag does: 0.45 % of
     * the peak at 10 m/s, 0.05 % at 1 m/s) */
    c.rail.loss_factor = 1e-6; /* the case accepts only > 0 */
    st_track *t = NULL;
    st_error e;
    if (st_track_alloc(&c, &t, &e) != ST_OK) {
        st_test_true(0, "smeared track: %s", e.msg);
        return;
    }
    bowl b;
    st_smeared_beam_of(&c, &b.sb);
    b.v = c.vehicle.speed;
    double v = b.v, fL = v / st_case_period(&c), kmax = ST_DOPPLER_KAPPA_MAX;
    long ring = (long)floor(fL / 2.0 + 0.5);
    double delta = fL / (double)ring, P0 = 1e5, x = 0.5 * d;
    size_t nb = (size_t)ceil(f_top / delta), nk = 4;
    double complex F[4] = {0, 0, 0, 0}, amp[4] = {0, 0, 0, 0}, par = P0;
    double sr[4] = {0, 0, 0, 0};
    st_at at = {ST_AT_RAIL, x, 0};
    double x0 = 0.0;
    st_response_lattice in = {
        .speed = v, .n_wheels = 1, .wheel_x = &x0, .harmonics = 0,
        .delta = delta, .ring = ring, .n_comp = nk, .force = F, .sr = sr,
        .kappa_max = kmax, .at = &at, .n_at = 1, .i0 = 0, .n_out = nb,
        .par = &par, .amp = amp, .span_m = 0.0};
    long r = st_response_rows(t, &in);
    size_t rows = nb * (size_t)r;
    double complex *spec = malloc(rows * sizeof *spec);
    double *esd = malloc(nb * sizeof *esd);
    st_response *rec = calloc(1, sizeof *rec); /* st_response_free frees it */
    in.spec = spec;
    double drow = delta / (double)r, Pd = 1.0 / drow;
    /* the wheel passes x in the middle of the record: X_0 = x − v P/2 */
    x0 = x - 0.5 * v * Pd;
    double shift = 0.0;
    if (st_response_esd(t, &in, esd, &e) != ST_OK ||
        st_response_records(spec, rows, 1, drow, &shift, rec, &e) != ST_OK) {
        st_test_true(0, "static load passing: %s", e.msg);
        goto done;
    }
    gsl_integration_workspace *w = gsl_integration_workspace_alloc(2000);
    gsl_function G = {bowl_integrand, &b};
    double worst = 0, peak = 0, wink = 0, stat = 0;
    double k = b.sb.kf, beta = pow(k / (4 * b.sb.EI), 0.25);
    for (size_t n = 0; n < rec->nt; n += 3) {
        b.xi = x - x0 - v * (double)n * rec->dt;
        double res, res0, er;
        gsl_integration_qag(&G, 0.0, kmax, 1e-16, 1e-10, w->limit,
                            GSL_INTEG_GAUSS31, w, &res, &er);
        /* the static bowl of the stationary track: G(κ, 0) */
        b.v = 0.0;
        gsl_integration_qag(&G, 0.0, kmax, 1e-16, 1e-10, w->limit,
                            GSL_INTEG_GAUSS31, w, &res0, &er);
        b.v = v;
        double ref = P0 * res / M_PI, got = rec->th_disp[n];
        worst = fmax(worst, fabs(got - ref));
        stat = fmax(stat, fabs(got - P0 * res0 / M_PI));
        peak = fmax(peak, fabs(ref));
        double xa = fabs(b.xi);
        double st = P0 * beta / (2 * k) * exp(-beta * xa) * (cos(beta * xa) + sin(beta * xa));
        wink = fmax(wink, fabs(got - st));
    }
    gsl_integration_workspace_free(w);
    st_test_note("static load passing at %.4g m/s: peak %.6e m (closed form "
                 "%.6e m), Winkler static bowl P beta/2k = %.6e m; record "
                 "%.3f s, %zu samples, the images %.0f m apart", v,
                 rec->peak_disp[0], peak, P0 * beta / (2 * k), Pd, rec->nt, v * Pd);
    st_test_le(worst / peak, 1e-4, "smeared track, a constant 100 kN passing "
               "at %.4g m/s: the record vs (P0/pi) int_0^kmax Re[G(k, kv) "
               "e^{-ik xi}] dk (max error / peak)", v);
    st_test_note("... the static Winkler (Euler) bowl P beta/2k e^{-beta|x|}"
                 "(cos + sin) is %.2e of the peak from the record (the rail's "
                 "shear flexibility)", wink / peak);
    if (stat_tol > 0)
        st_test_le(stat / peak, stat_tol, "... and vs the static bowl of the "
                   "stationary track, (P0/pi) int_0^kmax Re[G(k, 0) e^{-ik xi}] "
                   "dk (the Timoshenko beam on the pads; max error / peak)");
    else
        st_test_note("... the static bowl of the stationary track (G(k, 0)) is "
                     "%.2e of the peak from the record (the speed and the pads' "
                     "viscous drag)", stat / peak);
done:
    free(spec), free(esd);
    st_response_free(rec);
    st_track_free(t);
}

/* The record's energy over the lattice rows [lo, hi): the 2P-periodic
 * sequence (u, −u) has the rows at its odd bins, X_i = DFT/(N drow). */
static double band_energy(const double *u, size_t nt, size_t stride,
                          double dt, size_t lo, size_t hi)
{
    size_t N = 2 * nt;
    double *in = fftw_malloc(N * sizeof *in);
    fftw_complex *out = fftw_malloc((N / 2 + 1) * sizeof *out);
    fftw_plan p = fftw_plan_dft_r2c_1d((int)N, in, out, FFTW_ESTIMATE);
    for (size_t n = 0; n < nt; n++)
        in[n] = u[n * stride], in[nt + n] = -u[n * stride];
    fftw_execute(p);
    double e = 0, T = (double)N * dt;
    for (size_t i = lo; i < hi; i++) {
        /* the DFT Y_j = Σ u_n e^{-2πijn/N}; X = Y dt (the Fourier integral),
         * and u = 2 Re Σ X Δ e^{...} = Σ_j (Y_j/N) e^{...}: X = Y/(NΔ)
         * = Y dt/2 (Δ = 2/T); the energy over 1/Δ = T/2 is 2 Σ |X|² Δ */
        double complex X = out[2 * i + 1] * dt / 2.0;
        e += 2.0 * creal(X * conj(X)) * (2.0 / T);
    }
    fftw_destroy_plan(p);
    fftw_free(in), fftw_free(out);
    return e;
}

/* Exact Parseval: one roughness component at Ω > v κ_max/2π has no field
 * at negative frequencies, so its record's energy does not depend on the
 * phase: in every band it equals the ESD integrated over the band. */
static void test_parseval_exact(void)
{
    st_case c;
    double d = st_smeared_case(&c, 9);
    st_track *t = NULL;
    st_error e;
    if (st_track_alloc(&c, &t, &e) != ST_OK) {
        st_test_true(0, "smeared track: %s", e.msg);
        return;
    }
    double v = c.vehicle.speed, fL = v / st_case_period(&c);
    long ring = (long)floor(fL / 2.0 + 0.5);
    double delta = fL / (double)ring, kmax = ST_DOPPLER_KAPPA_MAX;
    size_t ko = (size_t)floor(300.0 / delta), nk = ko + 1;
    size_t nb = (size_t)ceil(500.0 / delta);
    double complex *F = calloc(nk, sizeof *F), *amp = calloc(nk, sizeof *amp);
    double *sr = calloc(nk, sizeof *sr), x0 = 0.3 * d, shift = 0.0;
    F[ko] = 1.0, sr[ko] = 2e-12;
    amp[ko] = sqrt(2.0 * sr[ko] * delta) * cexp(0.7 * I);
    st_at at = {ST_AT_RAIL, 0.5 * d, 0};
    st_response_lattice in = {
        .speed = v, .n_wheels = 1, .wheel_x = &x0, .harmonics = 0,
        .delta = delta, .ring = ring, .n_comp = nk, .force = F, .sr = sr,
        .kappa_max = kmax, .at = &at, .n_at = 1, .i0 = 0, .n_out = nb,
        .amp = amp};
    long r = st_response_rows(t, &in);
    size_t rows = nb * (size_t)r;
    double complex *spec = malloc(rows * sizeof *spec);
    double *esd = malloc(nb * sizeof *esd);
    st_response *rec = calloc(1, sizeof *rec);
    in.spec = spec;
    if (st_response_esd(t, &in, esd, &e) != ST_OK ||
        st_response_records(spec, rows, 1, delta / (double)r, &shift, rec, &e) != ST_OK) {
        st_test_true(0, "one component: %s", e.msg);
    } else {
        static const double bands[3][2] = {{150, 250}, {250, 350}, {350, 460}};
        for (int q = 0; q < 3; q++) {
            size_t lo = (size_t)floor(bands[q][0] / delta), hi = (size_t)floor(bands[q][1] / delta);
            double ref = 0;
            for (size_t i = lo; i < hi; i++)
                ref += esd[i] * delta;
            double got = band_energy(rec->th_disp, rec->nt, 1, rec->dt, lo * (size_t)r,
                                     hi * (size_t)r);
            st_test_rel(got, ref, 1e-9, "one roughness component at %.1f Hz on the "
                        "smeared track: the record's energy in %g-%g Hz (FFT of "
                        "the record) vs the ESD integrated over the band (m^2 s)",
                        (ko + 0.5) * delta, bands[q][0], bands[q][1]);
        }
    }
    free(F), free(amp), free(sr), free(spec), free(esd);
    st_response_free(rec);
    st_track_free(t);
}

static void test_parseval(void)
{
    st_case c;
    st_case_reference(&c);
    c.slab.model = ST_BED_BEAM;
    c.vehicle.model = ST_VEHICLE_WHEEL;
    c.solver.harmonics = 2;
    st_at at[2] = {{ST_AT_RAIL, 3.115, 0}, {ST_AT_SLAB, 2.0, 0.0}};
    enum { SEEDS = 12 };
    static const double band[2][2] = {{20, 60}, {60, 150}};
    double e[SEEDS][2][2], ref[2][2] = {{0, 0}, {0, 0}};
    st_error er;
    int ok = 1;
    for (int s = 0; s < SEEDS && ok; s++) {
        st_response_opts o = {.fmin = 0.01, .fmax = 150, .df = 1,
                              .roughness_only = 1, .time_history = 1,
                              .seed = (unsigned long)(101 + s)};
        st_response *r = NULL;
        if (st_response_compute(&c, at, 2, &o, &r, &er) != ST_OK) {
            st_test_true(0, "response: %s", er.msg);
            ok = 0;
            break;
        }
        size_t rows = r->nt / 4, rr = rows / r->nf;
        for (int q = 0; q < 2; q++)
            for (int k = 0; k < 2; k++) {
                size_t lo = (size_t)floor(band[q][0] / r->delta);
                size_t hi = (size_t)floor(band[q][1] / r->delta);
                e[s][q][k] = band_energy(r->th_disp + k, r->nt, 2, r->dt,
                                         lo * rr, hi * rr);
                if (s == 0) {
                    for (size_t i = lo; i < hi; i++)
                        ref[q][k] += r->esd[i * 2 + k] * r->delta;
                }
            }
        if (s == 0) {
            /* the running RMS and peaks against the record itself */
            double pk = 0, best = 0;
            size_t wn = (size_t)floor(1.0 / r->dt + 0.5);
            for (size_t n = 0; n < r->nt; n++) {
                double a = r->th_accel[2 * n], sum = 0;
                pk = fmax(pk, fabs(a));
                if (n % 50)
                    continue;
                for (size_t m = n + 1 > wn ? n + 1 - wn : 0; m <= n; m++)
                    sum += r->th_accel[2 * m] * r->th_accel[2 * m];
                best = fmax(best, sqrt(sum * r->dt));
            }
            st_test_rel(r->peak_accel[0], pk, 1e-15, "rail acceleration peak "
                        "of the record (m/s^2)");
            st_test_true(r->rms_accel_max[0] >= best * (1 - 1e-12) &&
                         r->rms_accel_max[0] <= pk,
                         "running RMS (1 s) max %.6e m/s^2 >= the direct sum "
                         "at every 50th sample %.6e and <= the peak",
                         r->rms_accel_max[0], best);
            st_test_note("record %.3f s, dt %.4g s, %zu rows per bin", r->nt * r->dt,
                         r->dt, rr);
        }
        st_response_free(r);
    }
    if (!ok)
        return;
    for (int q = 0; q < 2; q++)
        for (int k = 0; k < 2; k++) {
            double m = 0, v = 0;
            for (int s = 0; s < SEEDS; s++)
                m += e[s][q][k] / SEEDS;
            for (int s = 0; s < SEEDS; s++)
                v += pow(e[s][q][k] - m, 2) / (SEEDS - 1);
            double sem = sqrt(v / SEEDS);
            st_test_note("%s, %g-%g Hz: record energy mean %.5e (seed scatter "
                         "%.1f %%), ESD integral %.5e m^2 s", k ? "slab" : "rail",
                         band[q][0], band[q][1], m, 100 * sqrt(v) / m, ref[q][k]);
            st_test_le(fabs(m - ref[q][k]), 4 * sem, "%s point, %g-%g Hz: mean "
                       "record energy over %d seeds - ESD integral, within 4 "
                       "standard errors of the mean (%.2f %% of it)",
                       k ? "slab" : "rail", band[q][0], band[q][1], SEEDS,
                       100 * 4 * sem / ref[q][k]);
        }
}

/* the command: same seed, same bytes; another seed, another record */
static int run(const char *exe, const char *dir, const char *name, int seed)
{
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "'%s' response cases/crts3_damping.ini --at "
             "rail:3.115 --set solver.harmonics=2 --fmin 1 --fmax 40 -o "
             "'%s/r.csv' --time-history '%s/%s' --seed %d > '%s/out.txt'",
             exe, dir, dir, name, seed, dir);
    return system(cmd);
}

/* a bad option stops the command before computing: exit 1, the message,
 * no output file */
static void refused(const char *exe, const char *dir, const char *opts,
                    const char *needle)
{
    char cmd[2048], th[600], err[600], msg[1024] = "";
    snprintf(th, sizeof th, "%s/bad.csv", dir);
    snprintf(err, sizeof err, "%s/err.txt", dir);
    snprintf(cmd, sizeof cmd, "'%s' response cases/crts3_damping.ini %s -o "
             "'%s/bad_o.csv' 2> '%s'", exe, opts, dir, err);
    char full[2600];
    snprintf(full, sizeof full, cmd, th);
    int rc = system(full);
    FILE *f = fopen(err, "r");
    size_t n = f ? fread(msg, 1, sizeof msg - 1, f) : 0;
    msg[n] = '\0';
    if (f)
        fclose(f);
    char *nl = strchr(msg, '\n');
    if (nl)
        *nl = '\0';
    char o[700];
    snprintf(o, sizeof o, "%s/bad_o.csv", dir);
    int wrote = access(th, F_OK) == 0 || access(o, F_OK) == 0;
    st_test_true(rc != 0 && strstr(msg, needle) && !wrote, "slabtrack response "
                 "%s: non-zero exit, no output, \"%s\"", opts, msg);
    remove(th), remove(o), remove(err);
}

static int same_file(const char *a, const char *b)
{
    FILE *fa = fopen(a, "rb"), *fb = fopen(b, "rb");
    int same = fa && fb;
    while (same) {
        int ca = fgetc(fa), cb = fgetc(fb);
        same = ca == cb;
        if (ca == EOF)
            break;
    }
    if (fa)
        fclose(fa);
    if (fb)
        fclose(fb);
    return same;
}

static void test_cli(void)
{
    const char *build = getenv("ST_TEST_BUILD");
    char exe[512], dir[] = "/tmp/st_test_response_th_XXXXXX", p[3][600];
    snprintf(exe, sizeof exe, "%s/slabtrack", build && *build ? build : "build");
    if (access(exe, X_OK) != 0 || !mkdtemp(dir)) {
        st_test_true(0, "CLI binary %s and a temporary folder", exe);
        return;
    }
    /* one output name (the header quotes the command line), kept aside */
    int seeds[3] = {7, 7, 8}, rc = 0;
    char th[600];
    snprintf(th, sizeof th, "%s/th.csv", dir);
    for (int i = 0; i < 3; i++) {
        snprintf(p[i], sizeof p[i], "%s/run%d.csv", dir, i);
        rc |= run(exe, dir, "th.csv", seeds[i]);
        rc |= rename(th, p[i]);
    }
    st_test_true(rc == 0, "slabtrack response --time-history ran three times");
    st_test_true(same_file(p[0], p[1]), "--seed 7 twice: byte-identical files");
    st_test_true(!same_file(p[0], p[2]), "--seed 7 and --seed 8: the files differ");
    refused(exe, dir, "--at rail:1 --seed 3", "only with --time-history");
    refused(exe, dir, "--at rail:1 --time-history '%s' --seed -1",
            "must be an integer >= 0");
    refused(exe, dir, "--at rail:1 --time-history '%s' --seed 2.5",
            "must be an integer >= 0");
    refused(exe, dir, "--at slab:5.64,0 --time-history '%s'",
            "gap between slabs");
    char q[700];
    for (int i = 0; i < 3; i++)
        remove(p[i]);
    snprintf(q, sizeof q, "%s/r.csv", dir);
    remove(q);
    snprintf(q, sizeof q, "%s/out.txt", dir);
    remove(q);
    rmdir(dir);
}

int main(void)
{
    /* 300 km/h: the moving bowl differs from the static one by the speed
     * and the pads' drag (a note); 1 m/s: the static limit */
    test_static_bowl(300 / 3.6, 200.0, 0.0);
    test_static_bowl(1.0, 2.5, 1e-3);
    test_parseval_exact();
    test_parseval();
    test_cli();
    return st_test_summary();
}
