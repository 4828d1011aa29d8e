/* tests/test_compare_fixed.c — `compare` of fixed-point records
 * (src/compare/fixed_point.c, src/cli/cmd_compare_fixed.c):
 *  - sines of known amplitude at band centres: each record band level is
 *    10 lg(Σ A²/2 / a_0²), the closed form, to 0.01 dB;
 *  - white Gaussian noise of variance σ²: band level σ² B/(f_s/2), the
 *    differences within the stated statistical error (their spread ~ 1
 *    standard deviation);
 *  - a transient synthesised from the prediction's own energy spectral
 *    density (random phases, exact amplitudes, FFTW), silent before and
 *    after: the record's levels equal the prediction's within the stated
 *    statistical error, and their mean within twice its standard error,
 *    which checks the passage window T_w of the Welch estimate (the
 *    record's length instead, 0.38 dB off, is shown to fail it);
 *  - bad records refused by the CLI with FILE:LINE and no output file:
 *    time not increasing, NaN, too short for the lowest band, an unknown
 *    column, a baseplate point. */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <fftw3.h>

#include "slabtrack.h"
#include "slabtrack_compare.h"
#include "st_test.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* xorshift64*: a reproducible uniform (0, 1) without libc's state */
static double uniform(unsigned long long *s)
{
    *s ^= *s >> 12;
    *s ^= *s << 25;
    *s ^= *s >> 27;
    return ((double)((*s * 2685821657736338717ULL) >> 11) + 0.5) / 9007199254740992.0;
}

static double gauss(unsigned long long *s)
{
    double u = uniform(s), v = uniform(s);
    return sqrt(-2.0 * log(u)) * cos(2.0 * M_PI * v);
}

/* The small case of the tests: beam bed, one wheel, 3 harmonics. */
static void small_case(st_case *c)
{
    st_case_reference(c);
    c->slab.model = ST_BED_BEAM;
    c->vehicle.model = ST_VEHICLE_WHEEL;
    c->solver.harmonics = 3;
}

static const st_at points[2] = {{ST_AT_RAIL, 3.115, 0.0}, {ST_AT_SLAB, 2.0, 0.0}};
static const double FS = 2048.0;    /* Hz */
static const double BAND_LO = 125.0, BAND_HI = 315.0;

static st_fp_compare *run_window(const st_case *c, double *const *x,
                                 size_t n, double window, const char *what)
{
    st_fp_record rec = {.n = n, .dt = 1.0 / FS, .n_ch = 2, .at = points,
                        .accel = (const double *const *)x};
    st_fp_compare_opts o = {.band_lo = BAND_LO, .band_hi = BAND_HI,
                            .window_s = window};
    st_fp_compare *r = NULL;
    st_error e;
    if (st_fp_compare_compute(c, &rec, &o, &r, &e) != ST_OK) {
        st_test_true(0, "%s: %s", what, e.msg);
        return NULL;
    }
    return r;
}

static st_fp_compare *run(const st_case *c, double *const *x, size_t n,
                          const char *what)
{
    return run_window(c, x, n, 0.0, what);
}

/* The mean band difference over the bands and points, and its standard
 * error from the stated statistical errors (dB). */
static double mean_difference(const st_fp_compare *r, double *se)
{
    double m = 0.0, v = 0.0;
    size_t nz = r->n_bands * r->n_ch;
    for (size_t z = 0; z < nz; z++) {
        m += r->diff_db[z];
        v += r->stat_db[z] * r->stat_db[z];
    }
    *se = sqrt(v) / (double)nz;
    return m / (double)nz;
}

/* ---- closed forms: sines, and white noise ---- */
static void test_closed_forms(void)
{
    st_case c;
    small_case(&c);
    size_t n = (size_t)(8 * FS);
    double *x[2] = {malloc(n * sizeof(double)), malloc(n * sizeof(double))};
    int kb[5];
    double amp[5], lvl[5];
    for (int b = 0; b < 5; b++) {
        kb[b] = st_third_octave_index(BAND_LO) + b;
        amp[b] = 0.5 * (b + 1); /* m/s² */
        lvl[b] = 10 * log10(0.5 * amp[b] * amp[b] / 1e-12);
    }
    unsigned long long s = 12345;
    double sigma = 3.0; /* m/s² */
    for (size_t i = 0; i < n; i++) {
        double t = (double)i / FS, v = 0.0;
        for (int b = 0; b < 5; b++)
            v += amp[b] * sin(2 * M_PI * st_third_octave_centre(kb[b]) * t + b);
        x[0][i] = v;
        x[1][i] = sigma * gauss(&s);
    }
    st_fp_compare *r = run(&c, x, n, "sines and noise");
    if (r) {
        st_test_true(r->n_bands == 5 && r->band[0] == kb[0],
                     "bands 125-315 Hz: %zu, first %g Hz", r->n_bands,
                     st_third_octave_nominal(r->band[0]));
        double worst = 0.0, chi = 0.0, wz = 0.0;
        for (size_t b = 0; b < r->n_bands && b < 5; b++) {
            worst = fmax(worst, fabs(r->rec_db[b * 2] - lvl[b]));
            double lo, hi;
            st_third_octave_edges(r->band[b], &lo, &hi);
            double ref = 10 * log10(sigma * sigma * (hi - lo) / (FS / 2) / 1e-12);
            double z = (r->rec_db[b * 2 + 1] - ref) / r->stat_db[b * 2 + 1];
            st_test_note("white noise, %g Hz band: %.3f dB, closed form %.3f "
                         "dB, difference %+.3f dB = %+.2f statistical s.d. "
                         "(%.3f dB)", st_third_octave_nominal(r->band[b]),
                         r->rec_db[b * 2 + 1], ref, r->rec_db[b * 2 + 1] - ref,
                         z, r->stat_db[b * 2 + 1]);
            chi += z * z;
            wz = fmax(wz, fabs(z));
        }
        st_test_le(worst, 0.01, "sines at the band centres, 125-315 Hz: worst "
                   "band level error against 10 lg(A^2/2 / a_0^2) (dB)");
        st_test_le(wz, 3.0, "white noise, 125-315 Hz: worst band difference "
                   "from sigma^2 B/(f_s/2), in statistical s.d.");
        st_test_le(sqrt(chi / 5), 2.0, "white noise: RMS of the band "
                   "differences in statistical s.d. (the error is not "
                   "understated)");
        st_test_rel(r->t_e[1], r->welch_s, 0.05, "stationary noise: effective "
                    "duration T_e = the Welch length T_w (s)");
    }
    st_fp_compare_free(r);
    free(x[0]), free(x[1]);
}

/* The transient of duration ts (s) whose ESD is the line spectrum of the
 * acceleration ESD esd(f) at f_m = m/ts: a_m = sqrt(2 E(f_m))/ts, random
 * phases, synthesised by FFTW's c2r (x_j = Σ X_m e^{2πijm/N}, so
 * X_m = a_m e^{iφ}/2). */
static void synthesise(const st_response *p, size_t k, double ts,
                       unsigned long long *s, double *x, size_t nx)
{
    size_t N = (size_t)(ts * FS), nk = N / 2 + 1;
    double *out = fftw_malloc(N * sizeof *out);
    fftw_complex *X = fftw_malloc(nk * sizeof *X);
    fftw_plan plan = fftw_plan_dft_c2r_1d((int)N, X, out, FFTW_ESTIMATE);
    for (size_t m = 0; m < nk; m++) {
        double f = (double)m / ts, e = 0.0;
        /* the acceleration ESD: PSD over the window times the window,
         * linear between the prediction's bins, 0 outside */
        for (size_t i = 0; i + 1 < p->nf; i++)
            if (f >= p->f[i] && f <= p->f[i + 1]) {
                double u = (f - p->f[i]) / (p->f[i + 1] - p->f[i]);
                e = ((1 - u) * p->accel[i * p->n_at + k] +
                     u * p->accel[(i + 1) * p->n_at + k]) * p->window_s;
            }
        double a = sqrt(2.0 * e) / ts, ph = 2 * M_PI * uniform(s);
        X[m] = m == 0 || 2 * m == N ? 0.0 : 0.5 * a * cexp(I * ph);
    }
    fftw_execute(plan);
    size_t off = (nx - N) / 2;
    memset(x, 0, nx * sizeof *x);
    memcpy(x + off, out, N * sizeof *out);
    fftw_destroy_plan(plan);
    fftw_free(out);
    fftw_free(X);
}

static void test_own_esd(void)
{
    st_case c;
    small_case(&c);
    /* 3 s of passage inside 6 s of record: 1.5 s of silence each side,
     * more than half a Welch segment (1 s) */
    size_t n = (size_t)(6 * FS);
    double *x[2] = {malloc(n * sizeof(double)), malloc(n * sizeof(double))};
    unsigned long long s = 777;
    for (size_t i = 0; i < n; i++)
        x[0][i] = gauss(&s), x[1][i] = gauss(&s);
    /* the prediction the comparison makes for a record of this length */
    st_fp_compare *r0 = run(&c, x, n, "the prediction (noise record)");
    if (!r0)
        goto done;
    for (size_t k = 0; k < 2; k++)
        synthesise(r0->pred, k, 3.0, &s, x[k], n);
    st_fp_compare *r = run(&c, x, n, "the record from the prediction's ESD");
    if (r) {
        const char *name[2] = {"rail", "slab"};
        for (size_t k = 0; k < 2; k++) {
            double wz = 0.0, wd = 0.0;
            for (size_t b = 0; b < r->n_bands; b++) {
                size_t z = b * 2 + k;
                st_test_note("%s, %g Hz band: record %.3f dB, prediction %.3f "
                             "dB, difference %+.3f dB, statistical s.d. %.3f "
                             "dB", name[k], st_third_octave_nominal(r->band[b]),
                             r->rec_db[z], r->pred_db[z], r->diff_db[z],
                             r->stat_db[z]);
                wz = fmax(wz, fabs(r->diff_db[z]) / r->stat_db[z]);
                wd = fmax(wd, fabs(r->diff_db[z]));
            }
            st_test_le(wz, 2.0, "%s: record synthesised from the prediction's "
                       "ESD (3 s transient in 6 s), 125-315 Hz: worst |band "
                       "difference| %.3f dB, in statistical s.d.", name[k], wd);
        }
        double se, mean = mean_difference(r, &se);
        st_test_le(fabs(mean), 2.0 * se, "mean band difference over the 5 "
                   "bands and 2 points %+.3f dB, against twice its standard "
                   "error", mean);
        /* the same record against the prediction over the whole record,
         * T = 6 s instead of T_w = 5.5 s (0.38 dB): the check sees it */
        st_fp_compare *rt = run_window(&c, x, n, (double)n / FS,
                                       "window = the record's length");
        if (rt) {
            double set, mt = mean_difference(rt, &set);
            st_test_true(fabs(mt) > 2.0 * set, "with the window T = 6 s (not "
                         "T_w) the mean difference %+.3f dB exceeds twice its "
                         "standard error %.3f dB: the check resolves the "
                         "window", mt, set);
        }
        st_fp_compare_free(rt);
        st_test_rel(r->window_s, r->welch_s, 1e-15, "default window = T_w");
        st_test_rel(r->welch_s, (double)r->n_seg * (double)(r->seg / 2) / FS,
                    1e-15, "T_w = K (seg/2) dt (s)");
        st_test_rel(r->t_e[0], 3.0, 0.25, "effective duration of the 3 s "
                    "transient (s)");
    }
    st_fp_compare_free(r);
done:
    st_fp_compare_free(r0);
    free(x[0]), free(x[1]);
}

/* ---- the library refuses bad input ---- */
static void test_refusals(void)
{
    st_case c;
    small_case(&c);
    size_t n = 4096;
    double *x = calloc(n, sizeof *x);
    for (size_t i = 0; i < n; i++)
        x[i] = sin(0.3 * (double)i);
    double *xs[1] = {x};
    st_fp_record rec = {.n = n, .dt = 1.0 / FS, .n_ch = 1, .at = points,
                        .accel = (const double *const *)xs};
    st_error e;
    struct {
        const char *what, *needle;
        double lo, hi;
    } cases[] = {
        {"2 s record asked for the 1 Hz band", "too short for the 1 Hz band", 1.0, 100.0},
        {"2048 Hz sampling asked for the 1000 Hz band", "aliasing", 100.0, 1000.0},
    };
    for (size_t i = 0; i < 2; i++) {
        st_fp_compare_opts o = {.band_lo = cases[i].lo, .band_hi = cases[i].hi};
        st_fp_compare *r = NULL;
        int rc = st_fp_compare_compute(&c, &rec, &o, &r, &e);
        st_test_true(rc == ST_EINVAL && !r && strstr(e.msg, cases[i].needle),
                     "%s: refused: \"%s\"", cases[i].what, rc ? e.msg : "accepted");
    }
    x[100] = NAN;
    st_fp_compare_opts o = {0};
    st_fp_compare *r = NULL;
    int rc = st_fp_compare_compute(&c, &rec, &o, &r, &e);
    st_test_true(rc == ST_EINVAL && !r && strstr(e.msg, "sample 101"),
                 "a NaN sample: refused: \"%s\"", rc ? e.msg : "accepted");
    free(x);
}

/* ---- the command line: bad records, FILE:LINE, nothing written ---- */
static const char *exe_path(void)
{
    static char exe[512];
    const char *build = getenv("ST_TEST_BUILD");
    snprintf(exe, sizeof exe, "%s/slabtrack", build && *build ? build : "build");
    return exe;
}

/* A record of 2 s at 2048 Hz, row `bad` (1-based data row) replaced. */
static void write_record(const char *path, size_t bad, const char *row,
                         size_t rows)
{
    FILE *f = fopen(path, "w");
    if (!f)
        return;
    fprintf(f, "# a record\nt_s,acc_rail,acc_slab\n");
    for (size_t i = 1; i <= rows; i++) {
        if (i == bad)
            fprintf(f, "%s\n", row);
        else
            fprintf(f, "%.9f,%.6f,%.6f\n", (double)(i - 1) / FS,
                    sin(0.37 * (double)i), 0.1 * cos(0.21 * (double)i));
    }
    fclose(f);
}

static void cli_refuses(const char *dir, const char *what, const char *opts,
                        const char *needle)
{
    char cmd[4096], msg[1024] = "", out[600], err[600];
    snprintf(out, sizeof out, "%s/out.csv", dir);
    snprintf(err, sizeof err, "%s/err.txt", dir);
    snprintf(cmd, sizeof cmd, "'%s' compare cases/crts3_damping.ini "
             "--time-domain '%s/rec.csv' %s -o '%s' --bands-out '%s/b.csv' "
             "2> '%s'", exe_path(), dir, opts, out, dir, err);
    int rc = system(cmd);
    FILE *f = fopen(err, "r");
    size_t nr = f ? fread(msg, 1, sizeof msg - 1, f) : 0;
    msg[nr] = '\0';
    if (f)
        fclose(f);
    char *nl = strchr(msg, '\n');
    if (nl)
        *nl = '\0';
    char b[700];
    snprintf(b, sizeof b, "%s/b.csv", dir);
    int wrote = access(out, F_OK) == 0 || access(b, F_OK) == 0;
    st_test_true(rc != 0 && strstr(msg, needle) && !wrote,
                 "compare --point, %s: non-zero exit, no output file, \"%s\" "
                 "has \"%s\"", what, msg, needle);
    remove(out);
    remove(b);
}

/* A record of numbers only (no header, no time column: --rate), columns
 * by number, a column name and a figure name that would run a shell
 * command if they reached gnuplot unescaped. */
static void cli_runs(const char *dir)
{
    char rec[600], cmd[4096], fig[900], pwn[700], out[700], bands[700];
    char top[512], exe[1024];
    if (!getcwd(top, sizeof top)) {
        st_test_true(0, "the working folder");
        return;
    }
    if (exe_path()[0] == '/')
        snprintf(exe, sizeof exe, "%s", exe_path());
    else
        snprintf(exe, sizeof exe, "%s/%s", top, exe_path());
    snprintf(rec, sizeof rec, "%s/numbers.csv", dir);
    /* gnuplot runs in the folder the command is started from: dir */
    snprintf(pwn, sizeof pwn, "%s/PWNED", dir);
    snprintf(fig, sizeof fig, "%s/x';system('touch PWNED');'.png", dir);
    snprintf(out, sizeof out, "%s/ok.csv", dir);
    snprintf(bands, sizeof bands, "%s/ok_bands.csv", dir);
    FILE *f = fopen(rec, "w");
    if (!f)
        return;
    unsigned long long s = 99;
    for (int i = 0; i < 3 * 2048; i++)
        fprintf(f, "%.6f,%.6f\n", (double)i, 3.0 * gauss(&s));
    fclose(f);
    snprintf(cmd, sizeof cmd, "cd '%s' && '%s' compare "
             "'%s/cases/crts3_damping.ini' --set slab.model=beam --set "
             "vehicle.model=wheel --set solver.harmonics=3 --time-domain '%s' "
             "--rate 2048 --point rail:3.115=2 --band-lo 125 --band-hi 200 -o "
             "'%s' --bands-out '%s' --plot \"x';system('touch PWNED');'.png\" "
             "2> '%s/err.txt'", dir, exe, top, rec, out, bands, dir);
    int rc = system(cmd);
    char text[65536] = "";
    f = fopen(out, "r");
    size_t n = f ? fread(text, 1, sizeof text - 1, f) : 0;
    text[n] = '\0';
    if (f)
        fclose(f);
    st_test_true(rc == 0 && strstr(text, "\n# band,p1,125,") &&
                 strstr(text, "# band,p1,200,") &&
                 strstr(text, "freq_hz,p1_rec_psd,p1_pred_psd\n"),
                 "compare --rate 2048 --point rail:3.115=2 on a file of numbers "
                 "only: exit %d, spectra and the 125-200 Hz band lines", rc);
    st_test_true(access(fig, F_OK) == 0 && access(pwn, F_OK) != 0,
                 "--plot named x';system('touch ...');'.png: the figure is "
                 "written and no command ran");
    /* the 3 s of white noise, sigma = 3 m/s^2: the 160 Hz band's level */
    double lo, hi, got = NAN;
    st_third_octave_edges(st_third_octave_index(160), &lo, &hi);
    const char *l = strstr(text, "# band,p1,160,");
    if (l)
        sscanf(l, "# band,p1,160,%*[^,],%lf", &got);
    double ref = 10 * log10(9.0 * (hi - lo) / 1024.0 / 1e-12);
    st_test_abs(got, ref, 1.0, "the 160 Hz band level of the printed record "
                "(white noise, sigma^2 B/(f_s/2)) (dB; 1 dB ~ 2.3 s.d.)");
    remove(rec), remove(out), remove(bands), remove(fig), remove(pwn);
}

static void test_cli(void)
{
    char dir[] = "/tmp/st_test_compare_fixed_XXXXXX", rec[600];
    if (access(exe_path(), X_OK) != 0 || !mkdtemp(dir)) {
        st_test_true(0, "CLI binary %s and a temporary folder", exe_path());
        return;
    }
    snprintf(rec, sizeof rec, "%s/rec.csv", dir);
    const char *pts = "--point rail:3.115=acc_rail --point slab:3.115,0=acc_slab";
    char o[512];
    write_record(rec, 1001, "0.1,1,1", 4096);
    cli_refuses(dir, "time not increasing", pts, "rec.csv:1003: time 0.1 s does not increase");
    write_record(rec, 700, "0.3369140625,nan,0", 4096);
    cli_refuses(dir, "NaN", pts, "rec.csv:702: 'nan' is not a number");
    write_record(rec, 0, "", 4096);
    snprintf(o, sizeof o, "%s --band-lo 2", pts);
    cli_refuses(dir, "2 s too short for the 2 Hz band", o, "rec.csv:4098: a record of 2 s");
    cli_refuses(dir, "unknown column", "--point rail:3.115=acc_foot",
                "rec.csv:2: no column 'acc_foot' in the header");
    cli_refuses(dir, "baseplate point without [foundation]",
                "--point baseplate:3.115=acc_rail", "no [foundation]");
    cli_refuses(dir, "baseplate point without a number",
                "--point baseplate:x=acc_rail", "baseplate:X[,Y] needs");
    cli_refuses(dir, "--rate with --time-col", "--point rail:1=2 --rate 2048 "
                "--time-col t_s", "--rate: not with --time-col");
    cli_refuses(dir, "--dynamic with --point", "--point rail:1=2 --dynamic",
                "--dynamic: for the moving contact's record");
    write_record(rec, 0, "", 100);
    snprintf(o, sizeof o, "%s --band-hi 200", pts);
    cli_refuses(dir, "100 rows at 2048 Hz, bands up to 200 Hz", o,
                "no one-third-octave band of 20-200 Hz");
    cli_runs(dir);
    char b[700];
    snprintf(b, sizeof b, "%s/err.txt", dir);
    remove(b);
    remove(rec);
    rmdir(dir);
}

/* st_spectrum_at: exact on a straight line, with a stride, 0 outside. */
static void test_spectrum_at(void)
{
    double f[5] = {1, 2, 4, 8, 16}, S[10];
    for (int i = 0; i < 5; i++)
        S[2 * i] = 3.0 * f[i] - 1.0, S[2 * i + 1] = -1.0;
    double worst = 0.0;
    for (double v = 1.0; v <= 16.0; v += 0.37)
        worst = fmax(worst, fabs(st_spectrum_at(f, S, 2, 5, v) - (3.0 * v - 1.0)));
    st_test_le(worst, 1e-13, "st_spectrum_at on 3f - 1 sampled at 1, 2, 4, "
               "8, 16 (stride 2): worst error");
    st_test_true(st_spectrum_at(f, S, 2, 5, 0.5) == 0.0 &&
                 st_spectrum_at(f, S, 2, 5, 16.5) == 0.0 &&
                 st_spectrum_at(f, S, 2, 5, NAN) == 0.0,
                 "st_spectrum_at: 0 below, above the samples and at NaN");
}

/* ---- a baseplate point on a [foundation] ---- */
/* The damping mat (25 MPa/m) on a 40 MPa/m foundation with a rigid
 * baseplate: a slab and a baseplate accelerometer.  The records are
 * synthesised from the comparison's own prediction for each point (as
 * test_own_esd), so the baseplate path through compare (the point, its
 * prediction, its Welch levels) must agree within the statistical error;
 * and the baseplate's prediction must differ from the slab's (it is its
 * own point, not the slab's field read twice). */
static void test_baseplate_point(void)
{
    st_case c;
    small_case(&c);
    c.isolating_layer.k = 25e6;
    c.foundation.stiffness = 40e6;
    c.foundation.loss_factor = 0.1;
    c.foundation.baseplate = ST_BASEPLATE_RIGID;
    static const st_at at[2] = {{ST_AT_SLAB, 2.0, 0.0},
                                {ST_AT_BASEPLATE, 2.0, 0.0}};
    size_t n = (size_t)(6 * FS);
    double *x[2] = {malloc(n * sizeof(double)), malloc(n * sizeof(double))};
    unsigned long long s = 4242;
    for (size_t i = 0; i < n; i++)
        x[0][i] = gauss(&s), x[1][i] = gauss(&s);
    st_fp_record rec = {.n = n, .dt = 1.0 / FS, .n_ch = 2, .at = at,
                        .accel = (const double *const *)x};
    st_fp_compare_opts o = {.band_lo = 40.0, .band_hi = 100.0};
    st_fp_compare *r0 = NULL, *r = NULL;
    st_error e;
    if (st_fp_compare_compute(&c, &rec, &o, &r0, &e) != ST_OK) {
        st_test_true(0, "baseplate point on a [foundation]: %s", e.msg);
        goto done;
    }
    for (size_t k = 0; k < 2; k++)
        synthesise(r0->pred, k, 3.0, &s, x[k], n);
    if (st_fp_compare_compute(&c, &rec, &o, &r, &e) != ST_OK) {
        st_test_true(0, "baseplate point, second run: %s", e.msg);
        goto done;
    }
    double wz = 0.0, wd = 0.0, apart = 0.0;
    for (size_t b = 0; b < r->n_bands; b++) {
        size_t z = b * 2 + 1;
        st_test_note("baseplate, %g Hz band: record %.3f dB, prediction %.3f "
                     "dB (slab %.3f dB), difference %+.3f dB, s.d. %.3f dB",
                     st_third_octave_nominal(r->band[b]), r->rec_db[z],
                     r->pred_db[z], r->pred_db[z - 1], r->diff_db[z],
                     r->stat_db[z]);
        wz = fmax(wz, fabs(r->diff_db[z]) / r->stat_db[z]);
        wd = fmax(wd, fabs(r->diff_db[z]));
        apart = fmax(apart, fabs(r->pred_db[z] - r->pred_db[z - 1]));
    }
    st_test_le(wz, 2.0, "baseplate point (damping mat on a 40 MPa/m "
               "foundation), record from its own prediction, 40-100 Hz: worst "
               "|band difference| %.3f dB, in statistical s.d.", wd);
    st_test_true(apart > 0.5, "the baseplate's predicted levels differ from "
                 "the slab's (largest difference %.2f dB over the bands)",
                 apart);
done:
    st_fp_compare_free(r0);
    st_fp_compare_free(r);
    free(x[0]), free(x[1]);
}

int main(void)
{
    test_spectrum_at();
    test_closed_forms();
    test_own_esd();
    test_baseplate_point();
    test_refusals();
    test_cli();
    return st_test_summary();
}
