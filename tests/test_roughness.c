/* tests/test_roughness.c — roughness and irregularity spectra against
 * their published forms, computed here by hand (closed-form band integrals
 * of Sato's A/Ω³, the Chinese A/n^k segments, the German rational form,
 * the EN ISO 3095 table), unit conversions, the temporal form S_f at speed v
 * against GSL quadrature, the Welch estimator against exact properties
 * (a sine's power, white noise, Parseval with a line fit by gsl_fit), and
 * the user files: a one-third-octave file and a synthesised profile of known
 * PSD, and every class of bad file refused with "file:line:". */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <fftw3.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_fit.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "slabtrack.h"
#include "st_test.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static const double A_sato = 4.15e-8;

static st_roughness *make(const char *type, const char *file, double speed,
                          double fmin, double fmax)
{
    st_case c;
    st_error err = {0};
    st_roughness *r = NULL;
    st_case_reference(&c);
    snprintf(c.roughness.type, sizeof c.roughness.type, "%s", type);
    c.roughness.sato_a = A_sato;
    if (file)
        snprintf(c.roughness.file, sizeof c.roughness.file, "%s", file);
    if (speed > 0) {
        c.vehicle.speed = speed;
        c.solver.fmin = fmin;
        c.solver.fmax = fmax;
    }
    if (st_roughness_alloc(&c, &r, &err))
        st_test_true(0, "st_roughness_alloc(%s): %s", type, err.msg);
    return r;
}

/* Exact band of nominal centre lam: 2^{k/3} m, edges ×2^{±1/6}. */
static void band(double lam, double *n_lo, double *n_hi)
{
    double lc = pow(2.0, round(3.0 * log2(lam)) / 3.0);
    *n_lo = 1.0 / (lc * pow(2.0, 1.0 / 6.0));
    *n_hi = pow(2.0, 1.0 / 6.0) / lc;
}

/* ------------------------------------------------------------- Sato */

static void test_sato(void)
{
    st_roughness *r = make("sato", NULL, 0, 0, 0);
    if (!r)
        return;
    const double ns[] = {0.037, 0.385, 2.385, 31.7};
    for (int i = 0; i < 4; i++) {
        double om = 2 * M_PI * ns[i];
        double s_omega = A_sato / (om * om * om); /* m²/(rad/m) */
        st_test_rel(st_roughness_psd_n(r, ns[i]), 2 * M_PI * s_omega, 1e-12,
                    "sato S_n(%g 1/m) = 2π A/Ω³", ns[i]);
    }
    /* 10 cm band: ∫ A/Ω³ dΩ = A/2 (Ω_lo⁻² − Ω_hi⁻²), Ω = 2πn. */
    double lo, hi;
    band(0.1, &lo, &hi);
    double wl = 2 * M_PI * lo, wh = 2 * M_PI * hi;
    double ms = A_sato / 2 * (1 / (wl * wl) - 1 / (wh * wh));
    double lref = 10 * log10(ms / 1e-12);
    double lev = st_roughness_band_level(r, 0.1);
    st_test_abs(lev, lref, 1e-6,
                "sato A=4.15e-8, 10 cm band level vs closed form (dB)");
    st_test_abs(lev, 4.0, 0.5,
                "sato 10 cm band level 'about 4 dB' (ROUGHNESS.md; ISO 3095 "
                "limit 4.9 dB)");
    st_test_true(st_roughness_psd_n(r, 0.0) == 0.0 &&
                     st_roughness_psd_n(r, -1.0) == 0.0,
                 "sato S_n = 0 at n <= 0");
    st_roughness_free(r);
}

/* ------------------------------------------------------ China, German */

static double china_hand(double n)
{
    /* TB/T 3352-2014 table, mm²/(1/m) → m²/(1/m) */
    if (n < 0.0187)
        return 1.0544e-5 * pow(n, -3.3891) * 1e-6;
    if (n < 0.0474)
        return 3.5588e-3 * pow(n, -1.9271) * 1e-6;
    if (n < 0.1533)
        return 1.9784e-2 * pow(n, -1.3643) * 1e-6;
    return 3.9488e-4 * pow(n, -3.4516) * 1e-6;
}

static double german_hand(double av, double n)
{
    double om = 2 * M_PI * n, wc = 0.8246, wr = 0.0206;
    return 2 * M_PI * av * wc * wc /
           ((om * om + wr * wr) * (om * om + wc * wc));
}

static void test_track_irregularity(void)
{
    st_roughness *ch = make("china_hsr", NULL, 0, 0, 0);
    st_roughness *gl = make("german_low", NULL, 0, 0, 0);
    st_roughness *gh = make("german_high", NULL, 0, 0, 0);
    if (!ch || !gl || !gh)
        goto out;
    const double br[] = {0.0187, 0.0474, 0.1533};
    for (int i = 0; i < 3; i++) {
        double below = st_roughness_psd_n(ch, br[i] * (1 - 1e-12));
        double above = st_roughness_psd_n(ch, br[i]);
        st_test_rel(above, below, 0.005,
                    "china_hsr segments meet at n = %g 1/m", br[i]);
    }
    const double ns[] = {0.006, 0.0123, 0.03, 0.1, 0.2, 0.45};
    for (int i = 0; i < 6; i++)
        st_test_rel(st_roughness_psd_n(ch, ns[i]), china_hand(ns[i]), 1e-12,
                    "china_hsr S_n(%g 1/m) = A/n^k mm² → m²", ns[i]);
    /* A few magnitudes read off the table by hand, in mm²/(1/m). */
    st_test_rel(st_roughness_psd_n(ch, 0.1) * 1e6, 0.45777, 1e-4,
                "china_hsr S_n(0.1) in mm²/(1/m) = 1.9784e-2·10^1.3643");
    st_test_true(st_roughness_psd_n(ch, 1.0 / 201) == 0.0 &&
                     st_roughness_psd_n(ch, 1.0 / 1.99) == 0.0,
                 "china_hsr is 0 outside 2-200 m");

    for (int i = 2; i < 6; i++) { /* inside 0.5-80 m */
        double n = ns[i];
        st_test_rel(st_roughness_psd_n(gh, n) / st_roughness_psd_n(gl, n),
                    1.080e-6 / 4.032e-7, 1e-12,
                    "german_high/german_low at n = %g", n);
        st_test_rel(st_roughness_psd_n(gl, n), german_hand(4.032e-7, n),
                    1e-12, "german_low S_n(%g) = 2π S_Ω(2πn)", n);
    }
    double ratio = st_roughness_psd_n(gl, 0.1) / st_roughness_psd_n(ch, 0.1);
    st_test_note("german_low / china_hsr at λ = 10 m: %.3f", ratio);
    st_test_true(ratio > 6 && ratio < 12,
                 "german_low/china_hsr at 10 m = %.2f is 'roughly nine' "
                 "(6..12)", ratio);
    st_test_true(st_roughness_psd_n(gl, 1.0 / 81) == 0.0 &&
                     st_roughness_psd_n(gl, 1.0 / 0.49) == 0.0,
                 "german is 0 outside 0.5-80 m");
out:
    st_roughness_free(ch);
    st_roughness_free(gl);
    st_roughness_free(gh);
}

/* ------------------------------------------------------------ ISO 3095 */

/* Nominal centres (m) and levels of the table; "≥ 40" as 63, 50, 40 cm. */
static const double iso_lam[] = {
    0.63,   0.5,    0.4,   0.315,  0.25,  0.2,    0.16,  0.125,
    0.1,    0.08,   0.063, 0.05,   0.04,  0.0315, 0.025, 0.02,
    0.016,  0.0125, 0.01,  0.008,  0.0063, 0.005, 0.004, 0.00315};
static const double iso_db[] = {
    17.1, 17.1, 17.1, 15.0, 13.0, 11.0, 9.0,  7.0,  4.9,  2.9,   0.9,  -1.1,
    -3.2, -5.0, -5.6, -6.2, -6.8, -7.4, -8.0, -8.6, -9.2, -9.8, -10.4, -11.0};
#define ISO_N 24

static void test_iso3095(void)
{
    st_roughness *r = make("iso3095", NULL, 0, 0, 0);
    if (!r)
        return;
    double worst = 0;
    for (int i = 0; i < ISO_N; i++) {
        double e = fabs(st_roughness_band_level(r, iso_lam[i]) - iso_db[i]);
        worst = fmax(worst, e);
        st_test_abs(st_roughness_band_level(r, iso_lam[i]), iso_db[i], 0.01,
                    "iso3095 round trip, band %g cm (dB)", 100 * iso_lam[i]);
    }
    st_test_note("iso3095 round trip: worst error %.2e dB", worst);
    /* The PSD inside the 10 cm band is the band's mean square over its
     * width in n. */
    double lo, hi;
    band(0.1, &lo, &hi);
    st_test_rel(st_roughness_psd_n(r, 0.5 * (lo + hi)),
                pow(10, 0.49) * 1e-12 / (hi - lo), 1e-12,
                "iso3095 S_n in the 10 cm band = 10^{4.9/10} µm²/Δn");
    st_test_true(st_roughness_psd_n(r, 1.0 / 0.8) == 0.0 &&
                     st_roughness_psd_n(r, 1.0 / 0.0025) == 0.0,
                 "iso3095 is 0 outside its bands (0.276-70.7 cm)");
    st_roughness_free(r);
}

/* ------------------------------------------- temporal form and the sum */

typedef struct {
    const st_roughness *r;
    double v;
} tparams;

static double f_sn(double n, void *p) { return st_roughness_psd_n(p, n); }
static double f_sf(double f, void *p)
{
    const tparams *t = p;
    return st_roughness_psd_f(t->r, f, t->v);
}

static void test_temporal_and_sum(void)
{
    double v = 300 / 3.6;
    st_roughness *sum = make("sato+china_hsr", NULL, 0, 0, 0);
    st_roughness *sa = make("sato", NULL, 0, 0, 0);
    st_roughness *ch = make("china_hsr", NULL, 0, 0, 0);
    if (!sum || !sa || !ch)
        goto out;
    double f = 37.3;
    st_test_rel(st_roughness_psd_f(sum, f, v),
                st_roughness_psd_n(sum, f / v) / v, 1e-14,
                "S_f(37.3 Hz) = S_n(f/v)/v at 300 km/h");
    /* The sum is the sum, finite and positive over 83 m .. 4 cm. */
    int ok = 1;
    for (int i = 0; i <= 2000; i++) {
        double n = (1.0 / v) * pow(2000.0, i / 2000.0);
        double s = st_roughness_psd_n(sum, n);
        double e = st_roughness_psd_n(sa, n) + st_roughness_psd_n(ch, n);
        if (!(s > 0) || !isfinite(s) || fabs(s - e) > 1e-14 * e)
            ok = 0;
    }
    st_test_true(ok, "sato+china_hsr = sato + china_hsr, finite and > 0 "
                     "for λ from 83 m to 4 cm (2001 points)");
    st_test_note("sato+china_hsr jump where china_hsr ends at 2 m: x%.3f",
                 st_roughness_psd_n(sum, 0.5) /
                     st_roughness_psd_n(sum, 0.5 * (1 + 1e-9)));

    /* Variance over 1..2000 Hz, two ways, GSL QAGP with the breakpoints
     * of china_hsr (range ends and segments). */
    gsl_integration_workspace *w = gsl_integration_workspace_alloc(2000);
    double pn[] = {1 / v, 0.0187, 0.0474, 0.1533, 0.5, 2000 / v};
    double pf[6];
    for (int i = 0; i < 6; i++)
        pf[i] = pn[i] * v;
    tparams tp = {sum, v};
    gsl_function Fn = {f_sn, sum}, Ff = {f_sf, &tp};
    double in, iff, en, ef;
    int s1 = gsl_integration_qagp(&Fn, pn, 6, 0, 1e-10, 2000, w, &in, &en);
    int s2 = gsl_integration_qagp(&Ff, pf, 6, 0, 1e-10, 2000, w, &iff, &ef);
    st_test_true(!s1 && !s2, "QAGP converged (%s, %s)", gsl_strerror(s1),
                 gsl_strerror(s2));
    st_test_rel(iff, in, 1e-8,
                "∫S_f df over 1-2000 Hz = ∫S_n dn over f/v, sato+china_hsr");
    st_test_note("rms roughness 1-2000 Hz at 300 km/h: %.4g mm", 1e3 * sqrt(in));
    /* The code's own band integral (Gauss–Legendre) against QAGP over a
     * band straddling china_hsr's segment breakpoint and its 2 m end. */
    double lo, hi;
    band(2.0, &lo, &hi);
    double ib, eb, pb[3] = {lo, 0.5, hi};
    int s3 = gsl_integration_qagp(&Fn, pb, 3, 0, 1e-11, 2000, w, &ib, &eb);
    st_test_abs(st_roughness_band_level(sum, 2.0), 10 * log10(ib / 1e-12),
                1e-6, "band level at 2 m (china_hsr ends inside) vs QAGP "
                "(%s)", gsl_strerror(s3));
    gsl_integration_workspace_free(w);
out:
    st_roughness_free(sum);
    st_roughness_free(sa);
    st_roughness_free(ch);
}

/* --------------------------------------------------------------- Welch */

static void test_welch(gsl_rng *rng)
{
    size_t N = 65536, seg = 1024, nk;
    double dx = 0.01, A = 0.7;
    double *x = malloc(N * sizeof *x), *psd = malloc((N / 2 + 1) * sizeof *psd);
    st_error err;

    /* A sine between bins: its power A²/2. */
    double f0 = 13.37 / (seg * dx);
    for (size_t j = 0; j < N; j++)
        x[j] = A * sin(2 * M_PI * f0 * j * dx + 0.3);
    st_welch_psd(x, N, dx, seg, psd, &nk, &err);
    double tot = 0, df = 1 / (seg * dx);
    size_t kmax = 0;
    for (size_t k = 0; k < nk; k++) {
        tot += psd[k] * df;
        if (psd[k] > psd[kmax])
            kmax = k;
    }
    st_test_rel(tot, A * A / 2, 0.01, "welch: sine, Σ psd Δf = A²/2");
    st_test_true(kmax == 13, "welch: sine peak at bin %zu (13.37)", kmax);

    /* White noise σ²: psd = σ²/(f_s/2).  Welch (1967): for Hann, 50 %
     * overlap, Var/mean² = (1 + 2·0.167²)/K per bin; the mean over M bins
     * (adjacent Hann bins correlate, counted as M/2 independent ones) has
     * σ_mean = sqrt(1.056/K · 2/M); tolerance 4 σ_mean. */
    double sig = 0.3;
    seg = 256;
    for (size_t j = 0; j < N; j++)
        x[j] = gsl_ran_gaussian(rng, sig);
    st_welch_psd(x, N, dx, seg, psd, &nk, &err);
    double K = 2.0 * N / seg - 1, ref = sig * sig / (0.5 / dx);
    double m1 = 0, m2 = 0;
    size_t M = 0;
    for (size_t k = 2; k < nk - 1; k++, M++) {
        m1 += psd[k];
        m2 += psd[k] * psd[k];
    }
    m1 /= M;
    double cv = sqrt(m2 / M - m1 * m1) / m1, cv_ref = sqrt(1.056 / K);
    double tol = 4 * cv_ref * sqrt(2.0 / M);
    st_test_rel(m1, ref, tol, "welch: white noise mean level = σ²/(f_s/2) "
                              "(K = %.0f, M = %zu, 4σ)", K, M);
    st_test_rel(cv, cv_ref, 0.15, "welch: white noise bin scatter = "
                                  "sqrt(1.056/K)");

    /* Parseval on a coloured record with offset and slope, seg not a power
     * of two: Σ psd Δf = mean over segments of Σ w² d² / Σ w², d the
     * residual of a least-squares line (gsl_fit_linear). */
    size_t n2 = 5003;
    seg = 500;
    double y = 0;
    for (size_t j = 0; j < n2; j++) {
        y = 0.9 * y + gsl_ran_gaussian(rng, 1.0);
        x[j] = 2.5 + 0.001 * j + y;
    }
    st_welch_psd(x, n2, dx, seg, psd, &nk, &err);
    tot = 0;
    for (size_t k = 0; k < nk; k++)
        tot += psd[k] / (seg * dx);
    double *t = malloc(seg * sizeof *t), direct = 0, U = 0;
    for (size_t j = 0; j < seg; j++) {
        t[j] = j;
        double wj = 0.5 * (1 - cos(2 * M_PI * j / seg));
        U += wj * wj;
    }
    size_t ns = (n2 - seg) / (seg / 2) + 1;
    for (size_t s = 0; s < ns; s++) {
        const double *xs = x + s * seg / 2;
        double c0, c1, cov00, cov01, cov11, sumsq, acc = 0;
        gsl_fit_linear(t, 1, xs, 1, seg, &c0, &c1, &cov00, &cov01, &cov11,
                       &sumsq);
        for (size_t j = 0; j < seg; j++) {
            double wj = 0.5 * (1 - cos(2 * M_PI * j / seg));
            double d = xs[j] - (c0 + c1 * j);
            acc += wj * wj * d * d;
        }
        direct += acc / U;
    }
    direct /= ns;
    st_test_rel(tot, direct, 1e-10,
                "welch Parseval: Σ psd Δf = Hann-weighted variance of the "
                "detrended segments (%zu segments)", ns);
    st_test_true(nk == seg / 2 + 1, "welch n_out = seg/2 + 1");
    st_test_true(st_welch_psd(x, 100, dx, 128, psd, &nk, &err) == ST_EINVAL,
                 "welch refuses n < seg: %s", err.msg);
    st_test_true(st_welch_psd(x, 100, dx, 4, psd, &nk, &err) == ST_EINVAL,
                 "welch refuses seg < 8: %s", err.msg);
    free(t);
    free(x);
    free(psd);
}

/* ---------------------------------------------------------- file input */

static char tmpdir[64];

static const char *tmp_path(const char *name)
{
    static char p[4][160];
    static int i;
    i = (i + 1) % 4;
    snprintf(p[i], sizeof p[i], "%s/%s", tmpdir, name);
    return p[i];
}

static void write_text(const char *path, const char *text)
{
    FILE *fp = fopen(path, "w");
    if (fp)
        fputs(text, fp), fclose(fp);
}

static void test_file_bands(void)
{
    const char *p = tmp_path("iso.csv");
    FILE *fp = fopen(p, "w");
    if (!fp)
        return;
    fprintf(fp, "# EN ISO 3095 limit, short wavelengths first\n\n"
                "wavelength_m, level_db\n");
    for (int i = ISO_N - 1; i >= 0; i--)
        fprintf(fp, "%g, %g\n", iso_lam[i], iso_db[i]);
    fclose(fp);
    /* a band the file covers: 100-2000 Hz at 50 m/s is 0.025-0.5 m */
    st_roughness *f = make("file", p, 50.0, 100.0, 2000.0);
    st_roughness *iso = make("iso3095", NULL, 0, 0, 0);
    if (f && iso) {
        double worst = 0;
        for (int i = 0; i <= 400; i++) {
            double n = 1.0 / 0.8 * pow(0.8 / 0.0025, i / 400.0);
            double a = st_roughness_psd_n(f, n), b = st_roughness_psd_n(iso, n);
            worst = fmax(worst, b > 0 ? fabs(a / b - 1) : fabs(a));
        }
        st_test_le(worst, 1e-12, "file of the iso3095 table: S_n = iso3095 "
                                 "at 401 n, worst relative difference");
    }
    st_roughness_free(f);
    st_roughness_free(iso);
    unlink(p);
}

static double sato_band_ms(double lo, double hi)
{
    double wl = 2 * M_PI * lo, wh = 2 * M_PI * hi;
    return A_sato / 2 * (1 / (wl * wl) - 1 / (wh * wh));
}

/* Random phases on the Sato spectrum at the record's own FFT frequencies
 * n_m = m/(N dx), amplitudes sqrt(2 S_n Δn), synthesised by FFTW c2r. */
static void test_file_profile(gsl_rng *rng)
{
    size_t N = 32768;
    double dx = 0.005, dn = 1.0 / (N * dx);
    double *r = fftw_malloc(N * sizeof *r);
    fftw_complex *X = fftw_malloc((N / 2 + 1) * sizeof *X);
    fftw_plan pl = fftw_plan_dft_c2r_1d((int)N, X, r, FFTW_ESTIMATE);
    X[0] = X[N / 2] = 0;
    for (size_t m = 1; m < N / 2; m++) {
        double n = m * dn, om = 2 * M_PI * n;
        double a = sqrt(2 * 2 * M_PI * A_sato / (om * om * om) * dn);
        X[m] = 0.5 * a * cexp(I * 2 * M_PI * gsl_rng_uniform(rng));
    }
    fftw_execute(pl);
    const char *p = tmp_path("profile.csv");
    FILE *fp = fopen(p, "w");
    fprintf(fp, "# synthesised Sato profile\nx_m, r_m\n");
    for (size_t j = 0; j < N; j++)
        fprintf(fp, "%.6f, %.9e\n", 12.0 + j * dx, r[j]);
    fclose(fp);
    fftw_destroy_plan(pl);
    fftw_free(X);
    fftw_free(r);

    /* Usable band: seg = N/4 = 8192, λ from seg·dx/2 = 20.48 m to 4 dx. */
    double seg = N / 4, K = 2.0 * N / seg - 1;
    double nlo = 2 / (seg * dx), nhi = 1 / (4 * dx);
    st_roughness *f = make("file", p, 20.0, 20.0 * nlo, 20.0 * nhi);
    if (f) {
        int bad = 0, nb = 0;
        double worst_sig = 0;
        for (int k = 12; k >= -17; k--) {
            double lo, hi;
            band(pow(2.0, k / 3.0), &lo, &hi);
            if (lo < nlo || hi > nhi)
                continue;
            double ms = sato_band_ms(lo, hi);
            double got = pow(10, st_roughness_band_level(f, pow(2.0, k / 3.0))
                                     / 10) * 1e-12;
            /* Welch bins in the band, at least the two the interpolation
             * spans; σ of a band of M bins = sqrt(1.056/(K M)) (Gaussian
             * amplitudes: an upper bound for random phases). */
            double M = fmax((hi - lo) * seg * dx, 2.0);
            double sig = sqrt(1.056 / (K * M));
            double e = fabs(got / ms - 1);
            worst_sig = fmax(worst_sig, e / sig);
            nb++;
            if (e > 4 * sig) {
                bad++;
                st_test_note("band %.4g m: ratio %.4f, σ %.3f", pow(2.0, k / 3.0),
                             got / ms, sig);
            }
        }
        st_test_true(nb >= 25 && bad == 0,
                     "file profile: %d one-third-octave bands inside the usable "
                     "band (20.5 m - 2 cm) within 4σ of Sato's (worst %.2fσ)",
                     nb, worst_sig);
        st_test_true(st_roughness_psd_n(f, 0.9 * nlo) == 0 &&
                         st_roughness_psd_n(f, 1.1 * nhi) == 0,
                     "file profile is 0 outside its usable band");
    }
    st_roughness_free(f);
    unlink(p);
}

typedef struct {
    const char *name, *text; /* text NULL: no such file */
    int code, line;         /* line 0: "path: " */
    int alone_band;         /* 1: ask for a band the record cannot cover */
} bad_case;

static char *profile_text(size_t n, size_t bad_row, double bad_dx, double r)
{
    size_t cap = 64 + 40 * n;
    char *s = malloc(cap), *q = s;
    q += sprintf(q, "# comment\nx_m, r_m\n");
    for (size_t i = 0; i < n; i++)
        q += sprintf(q, "%.6f, %.3e\n", 0.001 * i + (i == bad_row ? bad_dx : 0),
                     i == bad_row ? r : 1e-6 * sin(0.1 * i));
    return s;
}

static void test_bad_files(void)
{
    char *short_rec = profile_text(100, 0, 0, 1e-6);
    char *uneven = profile_text(300, 150, 0.0004, 1e-6);
    char *backwards = profile_text(300, 40, -0.0015, 1e-6);
    char *big_r = profile_text(300, 77, 0, 2.0);
    char *fine = profile_text(300, 0, 0, 1e-6);
    const bad_case cs[] = {
        {"missing", NULL, ST_EIO, 0, 0},
        {"empty", "# nothing\n\n", ST_EPARSE, 2, 0},
        {"header", "# c\nlambda, L\n0.1, 3\n", ST_EPARSE, 2, 0},
        {"no_header", "0.1, 3\n0.08, 2\n", ST_EPARSE, 1, 0},
        {"no_rows", "wavelength_m, level_db\n# none\n", ST_EINVAL, 2, 0},
        {"fields", "wavelength_m, level_db\n0.1, 3\n0.08, 2, 1\n", ST_EPARSE,
         3, 0},
        {"number", "wavelength_m, level_db\n0.1, 3\n\n0.08, 2dB\n", ST_EPARSE,
         4, 0},
        {"nan", "wavelength_m, level_db\n0.1, nan\n", ST_EPARSE, 2, 0},
        {"centre", "wavelength_m, level_db\n0.1, 3\n0.07, 2\n", ST_EINVAL, 3,
         0},
        {"gap", "wavelength_m, level_db\n0.1, 3\n0.08, 2\n0.05, 1\n",
         ST_EINVAL, 4, 0},
        {"order", "wavelength_m, level_db\n0.1, 3\n0.08, 2\n0.1, 1\n",
         ST_EINVAL, 4, 0},
        {"negative", "wavelength_m, level_db\n-0.1, 3\n", ST_EINVAL, 2, 0},
        {"level", "wavelength_m, level_db\n0.1, 3\n0.08, 150\n", ST_EINVAL, 3,
         0},
        {"short", short_rec, ST_EINVAL, 102, 0},
        {"uneven", uneven, ST_EINVAL, 153, 0},
        {"backwards", backwards, ST_EINVAL, 43, 0},
        {"big_r", big_r, ST_EINVAL, 80, 0},
        {"band", fine, ST_EINVAL, 302, 1},
        /* one-third octaves covering 0.063-0.1 m of the 0.042-83 m asked */
        {"bands_short", "wavelength_m, level_db\n0.1, 3\n0.08, 2\n0.063, 1\n",
         ST_EINVAL, 4, 1},
    };
    for (size_t i = 0; i < sizeof cs / sizeof cs[0]; i++) {
        char name[64];
        snprintf(name, sizeof name, "bad_%s.csv", cs[i].name);
        const char *p = tmp_path(name);
        if (cs[i].text)
            write_text(p, cs[i].text);
        st_case c;
        st_case_reference(&c);
        strcpy(c.roughness.type, "file");
        snprintf(c.roughness.file, sizeof c.roughness.file, "%s", p);
        if (!cs[i].alone_band)
            c.vehicle.speed = 0; /* no band requirement */
        st_roughness *r = NULL;
        st_error err = {0};
        int st = st_roughness_alloc(&c, &r, &err);
        char want[200];
        if (cs[i].line)
            snprintf(want, sizeof want, "%s:%d: ", p, cs[i].line);
        else
            snprintf(want, sizeof want, "%s: ", p);
        st_test_true(st == cs[i].code && !r &&
                         !strncmp(err.msg, want, strlen(want)),
                     "bad file '%s' refused (%s) with \"%s\": %s", cs[i].name,
                     st_strerror(st), want, err.msg);
        st_roughness_free(r);
        unlink(p);
    }
    /* the same partial bands with a second source covering the rest */
    const char *pp = tmp_path("partial.csv");
    write_text(pp, "wavelength_m, level_db\n0.1, 3\n0.08, 2\n0.063, 1\n");
    st_roughness *pr = make("china_hsr+file", pp, 0, 0, 0);
    st_test_true(pr != NULL, "partial one-third-octave file accepted beside "
                 "china_hsr, which covers the rest of the band");
    st_roughness_free(pr);
    unlink(pp);
    st_case c;
    st_case_reference(&c);
    strcpy(c.roughness.type, "sato+rough");
    st_roughness *r = NULL;
    st_error err = {0};
    st_test_true(st_roughness_alloc(&c, &r, &err) == ST_EINVAL && !r,
                 "unknown source refused: %s", err.msg);
    char *texts[] = {short_rec, uneven, backwards, big_r, fine};
    for (int i = 0; i < 5; i++)
        free(texts[i]);
}

int main(void)
{
    gsl_set_error_handler_off();
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, 20240611);
    snprintf(tmpdir, sizeof tmpdir, "/tmp/st_rough_%ld", (long)getpid());
    char cmd[128];
    snprintf(cmd, sizeof cmd, "mkdir -p %s", tmpdir);
    if (system(cmd))
        return 1;

    test_sato();
    test_track_irregularity();
    test_iso3095();
    test_temporal_and_sum();
    test_welch(rng);
    test_file_bands();
    test_file_profile(rng);
    test_bad_files();

    rmdir(tmpdir);
    gsl_rng_free(rng);
    fftw_cleanup();
    return st_test_summary();
}
