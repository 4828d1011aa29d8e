/* src/roughness/roughness.c — the roughness and irregularity spectra of
 * docs/ROUGHNESS.md and their sum (formulas, units and ranges in
 * docs/ROUGHNESS_MODELS.md).
 *
 * Every source is a one-sided spatial PSD S_n(n) in m²/(1/m), n = 1/λ in
 * 1/m.  The spectra published per rad/m (Sato, German) are converted with
 * S_n(n) = 2π S_Ω(2πn); the Chinese one, published in mm²/(1/m), with
 * 1 mm² = 1e-6 m².  A source is 0 outside its defined range. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gsl_scope.h"
#include "roughness_impl.h"

static const double r0_sq = 1e-12; /* (1 µm)², reference of the levels */

/* TB/T 3352-2014, vertical profile of ballastless track: S_n = A/n^k in
 * mm²/(1/m), segment i for n below china_break[i] (the last above all). */
static const double china_break[3] = {0.0187, 0.0474, 0.1533};
static const double china_a[4] = {1.0544e-5, 3.5588e-3, 1.9784e-2, 3.9488e-4};
static const double china_k[4] = {3.3891, 1.9271, 1.3643, 3.4516};
/* Defined for 2 m <= λ <= 200 m. */
static const double china_n_lo = 1.0 / 200.0, china_n_hi = 1.0 / 2.0;

/* German high-speed spectra (rad/m), used for 0.5 m <= λ <= 80 m. */
static const double german_wc = 0.8246, german_wr = 0.0206;
static const double german_av_low = 4.032e-7, german_av_high = 1.080e-6;
static const double german_n_lo = 1.0 / 80.0, german_n_hi = 1.0 / 0.5;

/* EN ISO 3095 rail roughness limit, dB re 1 µm, bands k = -2 (63 cm) down
 * to k = -25 (0.315 cm).  The table's "≥ 40 cm" entry is taken to cover the
 * 40, 50 and 63 cm bands (docs/ROUGHNESS_MODELS.md). */
static const int iso_k_first = -2;
static const double iso_level[] = {
    17.1, 17.1, 17.1, 15.0, 13.0, 11.0, 9.0,  7.0,  4.9,  2.9,   0.9,  -1.1,
    -3.2, -5.0, -5.6, -6.2, -6.8, -7.4, -8.0, -8.6, -9.2, -9.8, -10.4, -11.0};
#define ISO_N_BANDS (sizeof iso_level / sizeof iso_level[0])

/* ------------------------------------------------------------- bands */

double st_rough_band_centre(int k) { return pow(2.0, k / 3.0); }

int st_rough_band_index(double lambda_c, int *k)
{
    if (!(lambda_c > 0.0) || !isfinite(lambda_c))
        return 0;
    double t = 3.0 * log2(lambda_c);
    double kr = floor(t + 0.5);
    if (fabs(t - kr) > 0.25 || fabs(kr) > 1e6) /* 1/12 octave = 0.25 k */
        return 0;
    *k = (int)kr;
    return 1;
}

void st_rough_band_edges(double lambda_c, double *n_lo, double *n_hi)
{
    int k;
    double lc = st_rough_band_index(lambda_c, &k) ? st_rough_band_centre(k)
                                                  : lambda_c;
    double e = pow(2.0, 1.0 / 6.0);
    *n_lo = 1.0 / (lc * e);
    *n_hi = e / lc;
}

int st_rough_bands_source(const int *k, const double *level_db, size_t m,
                          st_rough_source *s, st_error *err)
{
    memset(s, 0, sizeof *s);
    if (m == 0)
        ST_ERROR(err, ST_EINVAL, "no one-third-octave bands");
    int step = m > 1 && k[1] < k[0] ? -1 : 1;
    for (size_t i = 1; i < m; i++)
        if (k[i] != k[i - 1] + step)
            ST_ERROR(err, ST_EINVAL, "one-third-octave bands not contiguous");
    s->kind = ST_RS_BANDS;
    s->m = m;
    s->n = malloc(sizeof(double) * (m + 1));
    s->s = malloc(sizeof(double) * m);
    if (!s->n || !s->s) {
        st_rough_source_clear(s);
        ST_ERROR(err, ST_ENOMEM, "one-third-octave bands: out of memory");
    }
    /* Band i of the source is the i-th in ascending n, i.e. descending k. */
    for (size_t i = 0; i < m; i++) {
        size_t j = step < 0 ? i : m - 1 - i;
        double lo, hi;
        st_rough_band_edges(st_rough_band_centre(k[j]), &lo, &hi);
        s->n[i] = lo;
        s->n[i + 1] = hi;
        s->s[i] = pow(10.0, level_db[j] / 10.0) * r0_sq / (hi - lo);
    }
    s->n_lo = s->n[0];
    s->n_hi = s->n[m];
    return ST_OK;
}

void st_rough_source_clear(st_rough_source *s)
{
    if (!s)
        return;
    free(s->n);
    free(s->s);
    memset(s, 0, sizeof *s);
}

/* ------------------------------------------------------------- PSD */

/* Index i with x[i] <= v < x[i+1] in ascending x[0..m-1], v in range. */
static size_t bracket(const double *x, size_t m, double v)
{
    size_t lo = 0, hi = m - 1;
    while (hi - lo > 1) {
        size_t mid = lo + (hi - lo) / 2;
        if (x[mid] <= v)
            lo = mid;
        else
            hi = mid;
    }
    return lo;
}

static double china_psd(double n)
{
    int i = 0;
    while (i < 3 && n >= china_break[i])
        i++;
    return 1e-6 * china_a[i] * pow(n, -china_k[i]); /* mm² → m² */
}

static double german_psd(double av, double n)
{
    double w = 2.0 * M_PI * n, wc2 = german_wc * german_wc;
    double s_omega = av * wc2 /
                     ((w * w + german_wr * german_wr) * (w * w + wc2));
    return 2.0 * M_PI * s_omega;
}

/* Log-log interpolation between the Welch bins: exact for a power law,
 * which is what roughness spectra are between neighbouring bins. */
static double profile_psd(const st_rough_source *s, double n)
{
    if (s->m == 1)
        return s->s[0];
    size_t i = bracket(s->n, s->m, n);
    double x0 = s->n[i], x1 = s->n[i + 1], y0 = s->s[i], y1 = s->s[i + 1];
    if (!(y0 > 0.0) || !(y1 > 0.0))
        return y0 + (y1 - y0) * (n - x0) / (x1 - x0);
    return y0 * pow(n / x0, log(y1 / y0) / log(x1 / x0));
}

double st_rough_source_psd(const st_rough_source *s, double n)
{
    if (!(n > 0.0) || n < s->n_lo || n > s->n_hi)
        return 0.0;
    switch (s->kind) {
    case ST_RS_SATO: {
        double w = 2.0 * M_PI * n;
        return 2.0 * M_PI * s->a / (w * w * w); /* S_n = 2π S_Ω(2πn) */
    }
    case ST_RS_CHINA_HSR:
        return china_psd(n);
    case ST_RS_GERMAN:
        return german_psd(s->a, n);
    case ST_RS_BANDS:
        if (n >= s->n[s->m])
            return s->s[s->m - 1];
        return s->s[bracket(s->n, s->m + 1, n)];
    case ST_RS_PROFILE:
        return profile_psd(s, n);
    default:
        return 0.0;
    }
}

/* ------------------------------------------------------------ integrals */

static double gl_integrand(double u, void *p)
{
    double n = exp(u);
    return st_rough_source_psd(p, n) * n; /* dn = n du */
}

/* Gauss–Legendre in u = ln n on pieces of at most 1/6 octave: the
 * closed-form spectra are power laws or smooth rational functions of n
 * there, integrated to rounding error. */
static double gl_piece(const st_rough_source *s, double a, double b,
                       const gsl_integration_glfixed_table *gl)
{
    if (!(b > a))
        return 0.0;
    double ua = log(a), ub = log(b), h = log(2.0) / 6.0;
    int pieces = (int)ceil((ub - ua) / h);
    if (pieces < 1)
        pieces = 1;
    gsl_function F = {gl_integrand, (void *)s};
    double sum = 0.0, du = (ub - ua) / pieces;
    for (int i = 0; i < pieces; i++)
        sum += gsl_integration_glfixed(&F, ua + i * du, ua + (i + 1) * du, gl);
    return sum;
}

/* ∫ of y0 (n/x0)^p between a and b (log-log interpolation piece). */
static double power_integral(double x0, double y0, double p, double a,
                             double b)
{
    if (fabs(p + 1.0) < 1e-12)
        return y0 * x0 * log(b / a);
    return y0 * x0 / (p + 1.0) *
           (pow(b / x0, p + 1.0) - pow(a / x0, p + 1.0));
}

static double profile_integral(const st_rough_source *s, double a, double b)
{
    double sum = 0.0;
    if (s->m == 1)
        return 0.0; /* a single bin has no band */
    for (size_t i = 0; i + 1 < s->m; i++) {
        double x0 = s->n[i], x1 = s->n[i + 1];
        double lo = fmax(a, x0), hi = fmin(b, x1);
        if (!(hi > lo))
            continue;
        double y0 = s->s[i], y1 = s->s[i + 1];
        if (y0 > 0.0 && y1 > 0.0)
            sum += power_integral(x0, y0, log(y1 / y0) / log(x1 / x0), lo, hi);
        else /* linear piece */
            sum += (hi - lo) * (st_rough_source_psd(s, lo) +
                                st_rough_source_psd(s, hi)) / 2.0;
    }
    return sum;
}

double st_rough_source_integral(const st_rough_source *s, double a, double b,
                                const gsl_integration_glfixed_table *gl)
{
    a = fmax(a, s->n_lo);
    b = fmin(b, s->n_hi);
    if (!(b > a) || !(a > 0.0))
        return 0.0;
    switch (s->kind) {
    case ST_RS_BANDS: {
        double sum = 0.0;
        for (size_t i = 0; i < s->m; i++) {
            double lo = fmax(a, s->n[i]), hi = fmin(b, s->n[i + 1]);
            if (hi > lo)
                sum += s->s[i] * (hi - lo);
        }
        return sum;
    }
    case ST_RS_PROFILE:
        return profile_integral(s, a, b);
    case ST_RS_CHINA_HSR: { /* integrate segment by segment */
        double sum = 0.0, lo = a;
        for (int i = 0; i <= 3; i++) {
            double hi = i < 3 ? fmin(b, china_break[i]) : b;
            if (hi > lo) {
                sum += gl_piece(s, lo, hi, gl);
                lo = hi;
            }
        }
        return sum;
    }
    default:
        return gl_piece(s, a, b, gl);
    }
}

/* --------------------------------------------------------------- sum */

static int add_source(st_roughness *r, const st_case *c, const char *name,
                      size_t len, int alone, st_error *err)
{
    if (r->n_src == ST_ROUGH_MAX_SOURCES)
        ST_ERROR(err, ST_EINVAL, "roughness.type: more than %d sources",
                 ST_ROUGH_MAX_SOURCES);
    st_rough_source *s = &r->src[r->n_src];
    memset(s, 0, sizeof *s);
#define IS(lit) (len == sizeof(lit) - 1 && !strncmp(name, lit, len))
    if (IS("sato")) {
        if (!(c->roughness.sato_a > 0.0) || !isfinite(c->roughness.sato_a))
            ST_ERROR(err, ST_EINVAL, "roughness.sato_a = %g is not > 0",
                     c->roughness.sato_a);
        *s = (st_rough_source){.kind = ST_RS_SATO, .a = c->roughness.sato_a,
                               .n_lo = 0.0, .n_hi = INFINITY};
    } else if (IS("china_hsr")) {
        *s = (st_rough_source){.kind = ST_RS_CHINA_HSR, .n_lo = china_n_lo,
                               .n_hi = china_n_hi};
    } else if (IS("german_low") || IS("german_high")) {
        *s = (st_rough_source){.kind = ST_RS_GERMAN,
                               .a = IS("german_low") ? german_av_low
                                                     : german_av_high,
                               .n_lo = german_n_lo, .n_hi = german_n_hi};
    } else if (IS("iso3095")) {
        int k[ISO_N_BANDS];
        for (size_t i = 0; i < ISO_N_BANDS; i++)
            k[i] = iso_k_first - (int)i;
        int st = st_rough_bands_source(k, iso_level, ISO_N_BANDS, s, err);
        if (st)
            return st;
    } else if (IS("file")) {
        int st = st_rough_file_load(c, alone, s, err);
        if (st)
            return st;
    } else {
        ST_ERROR(err, ST_EINVAL,
                 "roughness.type: '%.*s' is not one of sato, china_hsr, "
                 "german_low, german_high, iso3095, file",
                 (int)len, name);
    }
#undef IS
    r->n_src++;
    return ST_OK;
}

int st_roughness_alloc(const st_case *c, st_roughness **out, st_error *err)
{
    *out = NULL;
    st_roughness *r = calloc(1, sizeof *r);
    if (!r)
        ST_ERROR(err, ST_ENOMEM, "roughness: out of memory");
    r->gl = st_gsl_glfixed_table_alloc(20);
    if (!r->gl) {
        free(r);
        ST_ERROR(err, ST_ENOMEM, "roughness: out of memory");
    }
    const char *t = c->roughness.type;
    int alone = !strchr(t, '+');
    for (const char *p = t;;) {
        const char *e = strchr(p, '+');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        int st = add_source(r, c, p, len, alone, err);
        if (st) {
            st_roughness_free(r);
            return st;
        }
        if (!e)
            break;
        p = e + 1;
    }
    *out = r;
    return ST_OK;
}

void st_roughness_free(st_roughness *r)
{
    if (!r)
        return;
    for (size_t i = 0; i < r->n_src; i++)
        st_rough_source_clear(&r->src[i]);
    if (r->gl)
        gsl_integration_glfixed_table_free(r->gl);
    free(r);
}

double st_roughness_psd_n(const st_roughness *r, double n)
{
    double sum = 0.0;
    for (size_t i = 0; i < r->n_src; i++)
        sum += st_rough_source_psd(&r->src[i], n);
    return sum;
}

double st_roughness_psd_f(const st_roughness *r, double f_hz, double v)
{
    if (!(v > 0.0))
        return 0.0; /* a vehicle at rest sees no roughness spectrum */
    return st_roughness_psd_n(r, f_hz / v) / v;
}

double st_roughness_band_level(const st_roughness *r, double lambda_c)
{
    double lo, hi, ms = 0.0;
    st_rough_band_edges(lambda_c, &lo, &hi);
    for (size_t i = 0; i < r->n_src; i++)
        ms += st_rough_source_integral(&r->src[i], lo, hi, r->gl);
    return 10.0 * log10(ms / r0_sq); /* -inf when there is none */
}
