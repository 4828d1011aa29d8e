/* src/roughness/roughness_file.c — user roughness from [roughness] file.
 *
 * Two kinds of CSV, told apart by the header line (the first line that is
 * neither blank nor a '#' comment):
 *   wavelength_m, level_db   one-third-octave levels (dB re 1 µm), one band
 *                            a row, contiguous bands in either order;
 *   x_m, r_m                 a measured profile at a constant step.
 * The levels become a PSD exactly as iso3095 does (each band's mean square
 * spread evenly in n over the band).  The profile's PSD is the Welch
 * estimate (welch.c) over its usable band (roughness_impl.h,
 * docs/ROUGHNESS_MODELS.md), 0 outside.  Every fault is refused with
 * "file:line: what is wrong". */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "roughness_impl.h"

/* Steps of a profile must agree with the mean step to 1 %, and positions
 * with x_0 + i·dx to 5 % of a step, or the FFT's frequencies are wrong. */
static const double step_tol = 0.01, drift_tol = 0.05;
static const double r_max = 0.1;      /* m: larger is a unit mistake */
static const double level_max = 100.0; /* dB re 1 µm = 0.1 m rms */

typedef struct {
    const char *path;
    FILE *fp;
    char *buf;
    size_t cap;
    int line;
} reader;

typedef struct {
    double *a, *b; /* the two columns */
    int *line;     /* file line of each row */
    size_t n, cap;
} table;

static void trim(char **s)
{
    char *p = *s, *e;
    while (*p == ' ' || *p == '\t')
        p++;
    e = p + strlen(p);
    while (e > p && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\r' ||
                     e[-1] == '\n'))
        *--e = '\0';
    *s = p;
}

/* Next line that is neither blank nor a comment; NULL at the end. */
static char *next_line(reader *rd)
{
    while (getline(&rd->buf, &rd->cap, rd->fp) >= 0) {
        rd->line++;
        char *p = rd->buf;
        trim(&p);
        if (*p && *p != '#')
            return p;
    }
    return NULL;
}

/* Split "a, b" into exactly two trimmed fields. */
static int two_fields(const reader *rd, char *p, char **f0, char **f1,
                      st_error *err)
{
    char *c = strchr(p, ',');
    int count = 1;
    for (char *q = p; (q = strchr(q, ',')); q++)
        count++;
    if (count != 2)
        ST_ERROR(err, ST_EPARSE,
                 "%s:%d: expected 2 comma-separated fields, found %d",
                 rd->path, rd->line, count);
    *c = '\0';
    *f0 = p;
    *f1 = c + 1;
    trim(f0);
    trim(f1);
    return ST_OK;
}

static int number(const reader *rd, const char *f, double *v, st_error *err)
{
    char *end;
    errno = 0;
    *v = strtod(f, &end);
    if (end == f || *end || errno == ERANGE || !isfinite(*v))
        ST_ERROR(err, ST_EPARSE, "%s:%d: '%s' is not a finite number",
                 rd->path, rd->line, f);
    return ST_OK;
}

static int push(table *t, double a, double b, int line)
{
    if (t->n == t->cap) {
        size_t cap = t->cap ? 2 * t->cap : 1024;
        double *na = realloc(t->a, cap * sizeof *na);
        if (na)
            t->a = na;
        double *nb = realloc(t->b, cap * sizeof *nb);
        if (nb)
            t->b = nb;
        int *nl = realloc(t->line, cap * sizeof *nl);
        if (nl)
            t->line = nl;
        if (!na || !nb || !nl)
            return ST_ENOMEM;
        t->cap = cap;
    }
    t->a[t->n] = a;
    t->b[t->n] = b;
    t->line[t->n] = line;
    t->n++;
    return ST_OK;
}

static int read_rows(reader *rd, table *t, st_error *err)
{
    char *p, *f0, *f1;
    while ((p = next_line(rd))) {
        double a, b;
        int st = two_fields(rd, p, &f0, &f1, err);
        if (!st)
            st = number(rd, f0, &a, err);
        if (!st)
            st = number(rd, f1, &b, err);
        if (st)
            return st;
        if (push(t, a, b, rd->line))
            ST_ERROR(err, ST_ENOMEM, "%s:%d: out of memory", rd->path,
                     rd->line);
    }
    if (ferror(rd->fp))
        ST_ERROR(err, ST_EIO, "%s:%d: read error", rd->path, rd->line);
    if (t->n == 0)
        ST_ERROR(err, ST_EINVAL, "%s:%d: no data rows after the header",
                 rd->path, rd->line);
    return ST_OK;
}

/* ------------------------------------------------- one-third octaves */

static int case_band(const st_case *c, double *lo, double *hi);

static int load_bands(const reader *rd, const table *t, const st_case *c,
                      int alone, st_rough_source *s, st_error *err)
{
    int *k = malloc(t->n * sizeof *k);
    if (!k)
        ST_ERROR(err, ST_ENOMEM, "%s: out of memory", rd->path);
    int st = ST_OK;
    for (size_t i = 0; i < t->n && !st; i++) {
        double lam = t->a[i], lev = t->b[i];
        int line = t->line[i];
        if (!(lam > 0.0))
            st = ST_ERROR_SET(err, ST_EINVAL,
                              "%s:%d: wavelength %g m is not > 0", rd->path,
                              line, lam);
        else if (!st_rough_band_index(lam, &k[i]))
            st = ST_ERROR_SET(err, ST_EINVAL,
                              "%s:%d: %g m is not a one-third-octave band "
                              "centre (nearest %.4g m)",
                              rd->path, line, lam,
                              st_rough_band_centre(
                                  (int)floor(3.0 * log2(lam) + 0.5)));
        else if (lev > level_max)
            st = ST_ERROR_SET(err, ST_EINVAL,
                              "%s:%d: level %g dB re 1 um is above %g dB "
                              "(a 0.1 m rms roughness): wrong unit?",
                              rd->path, line, lev, level_max);
        else if (i > 0 && (abs(k[i] - k[i - 1]) != 1 ||
                           (i > 1 && k[i] - k[i - 1] != k[i - 1] - k[i - 2])))
            st = ST_ERROR_SET(err, ST_EINVAL,
                              "%s:%d: band %g m does not follow %g m: bands "
                              "must be contiguous one-third octaves in one "
                              "order",
                              rd->path, line, lam, t->a[i - 1]);
    }
    if (!st)
        st = st_rough_bands_source(k, t->b, t->n, s, err);
    free(k);
    /* as for a profile: bands outside the file would be silently zero
     * (-inf dB, and an RMS force printed as if complete) */
    double b_lo, b_hi;
    if (!st && case_band(c, &b_lo, &b_hi) &&
        (alone ? (s->n_lo > b_lo * (1 + 1e-9) || s->n_hi < b_hi * (1 - 1e-9))
               : (s->n_lo >= b_hi || s->n_hi <= b_lo))) {
        st = ST_ERROR_SET(err, ST_EINVAL,
                          "%s:%d: the one-third-octave levels cover "
                          "wavelengths %.4g-%.4g m only, %s the %.4g-%.4g m "
                          "that solver.fmin-fmax at vehicle.speed ask for: "
                          "add the missing bands, narrow the band%s",
                          rd->path, t->line[t->n - 1], 1.0 / s->n_hi,
                          1.0 / s->n_lo, alone ? "short of" : "none of",
                          1.0 / b_hi, 1.0 / b_lo,
                          alone ? ", or add a second source that covers the "
                                  "rest (type = china_hsr+file)" : "");
        st_rough_source_clear(s);
    }
    return st;
}

/* ------------------------------------------------------------ profile */

static int check_profile(const reader *rd, const table *t, double *dx,
                         st_error *err)
{
    size_t n = t->n;
    for (size_t i = 0; i < n; i++) {
        if (fabs(t->b[i]) > r_max)
            ST_ERROR(err, ST_EINVAL,
                     "%s:%d: r = %g m exceeds %g m: roughness must be in "
                     "metres",
                     rd->path, t->line[i], t->b[i], r_max);
        if (i > 0 && !(t->a[i] > t->a[i - 1]))
            ST_ERROR(err, ST_EINVAL,
                     "%s:%d: x = %g m does not increase (previous %g m)",
                     rd->path, t->line[i], t->a[i], t->a[i - 1]);
    }
    size_t need = 4 * ST_PROFILE_MIN_SEG;
    if (n < need)
        ST_ERROR(err, ST_EINVAL,
                 "%s:%d: the profile ends after %zu samples: at least %zu "
                 "are needed (7 overlapped Welch segments of %d points)",
                 rd->path, t->line[n - 1], n, need, ST_PROFILE_MIN_SEG);
    double h = (t->a[n - 1] - t->a[0]) / (double)(n - 1);
    for (size_t i = 1; i < n; i++) {
        double step = t->a[i] - t->a[i - 1];
        double drift = t->a[i] - (t->a[0] + (double)i * h);
        if (fabs(step - h) > step_tol * h || fabs(drift) > drift_tol * h)
            ST_ERROR(err, ST_EINVAL,
                     "%s:%d: uneven step: x = %.9g m after %.9g m, but the "
                     "mean step is %.6g m (steps must agree to %g %%, "
                     "positions to %g %% of a step)",
                     rd->path, t->line[i], t->a[i], t->a[i - 1], h,
                     100 * step_tol, 100 * drift_tol);
    }
    *dx = h;
    return ST_OK;
}

/* The case's band in n, [fmin/v, fmax/v]; 0 if there is none. */
static int case_band(const st_case *c, double *lo, double *hi)
{
    double v = c->vehicle.speed;
    if (!(v > 0.0) || !(c->solver.fmax > c->solver.fmin))
        return 0;
    *lo = c->solver.fmin / v;
    *hi = c->solver.fmax / v;
    return 1;
}

static int load_profile(const reader *rd, const table *t, const st_case *c,
                        int alone, st_rough_source *s, st_error *err)
{
    double dx = 0.0;
    int st = check_profile(rd, t, &dx, err);
    if (st)
        return st;
    size_t seg = ST_PROFILE_MIN_SEG;
    while (2 * seg <= t->n / 4)
        seg *= 2;
    size_t k0 = ST_PROFILE_MIN_BIN, k1 = seg / ST_PROFILE_SAMPLES_PER_WAVE;
    double n_lo = (double)k0 / ((double)seg * dx);
    double n_hi = (double)k1 / ((double)seg * dx);
    double b_lo, b_hi;
    int last = t->line[t->n - 1];
    if (case_band(c, &b_lo, &b_hi) &&
        (alone ? (n_lo > b_lo * (1 + 1e-9) || n_hi < b_hi * (1 - 1e-9))
               : (n_lo >= b_hi || n_hi <= b_lo)))
        ST_ERROR(err, ST_EINVAL,
                 "%s:%d: the profile (%zu samples, step %g m) gives the PSD "
                 "for wavelengths %.4g-%.4g m only, %s the %.4g-%.4g m that "
                 "solver.fmin-fmax at vehicle.speed ask for: lengthen the "
                 "record or refine its step, narrow the band%s",
                 rd->path, last, t->n, dx, 1.0 / n_hi, 1.0 / n_lo,
                 alone ? "short of" : "none of", 1.0 / b_hi, 1.0 / b_lo,
                 alone ? ", or add a long-wave source (type = china_hsr+file)"
                       : "");

    double *psd = malloc((seg / 2 + 1) * sizeof *psd);
    memset(s, 0, sizeof *s);
    s->m = k1 - k0 + 1;
    s->n = malloc(s->m * sizeof *s->n);
    s->s = malloc(s->m * sizeof *s->s);
    if (!psd || !s->n || !s->s) {
        free(psd);
        st_rough_source_clear(s);
        ST_ERROR(err, ST_ENOMEM, "%s: out of memory", rd->path);
    }
    size_t n_out;
    st = st_welch_psd(t->b, t->n, dx, seg, psd, &n_out, err);
    if (!st) {
        s->kind = ST_RS_PROFILE;
        s->n_lo = n_lo;
        s->n_hi = n_hi;
        for (size_t k = k0; k <= k1; k++) {
            s->n[k - k0] = (double)k / ((double)seg * dx);
            s->s[k - k0] = psd[k];
        }
    } else {
        st_rough_source_clear(s);
    }
    free(psd);
    return st;
}

/* --------------------------------------------------------------- entry */

int st_rough_file_load(const st_case *c, int alone, st_rough_source *s,
                       st_error *err)
{
    reader rd = {.path = c->roughness.file};
    table t = {0};
    memset(s, 0, sizeof *s);
    if (!rd.path[0])
        ST_ERROR(err, ST_EINVAL, "roughness type 'file' needs [roughness] file");
    rd.fp = fopen(rd.path, "r");
    if (!rd.fp)
        ST_ERROR(err, ST_EIO, "%s: cannot open: %s", rd.path, strerror(errno));

    int st = ST_OK, kind = 0;
    char *p = next_line(&rd), *f0, *f1;
    if (!p)
        st = ST_ERROR_SET(err, ST_EPARSE, "%s:%d: empty file: no header line",
                          rd.path, rd.line);
    else if (!(st = two_fields(&rd, p, &f0, &f1, err))) {
        if (!strcmp(f0, "wavelength_m") && !strcmp(f1, "level_db"))
            kind = 1;
        else if (!strcmp(f0, "x_m") && !strcmp(f1, "r_m"))
            kind = 2;
        else
            st = ST_ERROR_SET(err, ST_EPARSE,
                              "%s:%d: header '%s, %s' is neither "
                              "'wavelength_m, level_db' (one-third-octave "
                              "levels) nor 'x_m, r_m' (a profile)",
                              rd.path, rd.line, f0, f1);
    }
    if (!st)
        st = read_rows(&rd, &t, err);
    if (!st)
        st = kind == 1 ? load_bands(&rd, &t, c, alone, s, err)
                       : load_profile(&rd, &t, c, alone, s, err);
    fclose(rd.fp);
    free(rd.buf);
    free(t.a);
    free(t.b);
    free(t.line);
    return st;
}
