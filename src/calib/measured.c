/* src/calib/measured.c — readers of the measured data of a calibration:
 * sensors.csv (name, x_m, y_m) and modes.csv (freq_hz, one column per
 * sensor, optional damping_ratio and weight).  Formats in
 * docs/INTERFACE.md.  Both take the file's text, not a path, so that they
 * can be fuzzed and used on data from anywhere; every fault is
 * "path:line: what is wrong" and nothing is returned. */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "calib_impl.h"

#define MAX_FIELDS 4096

/* One line at a time out of a text buffer (NUL bytes end nothing: they
 * are refused by the field parser as not numbers). */
typedef struct {
    const char *text;
    size_t len, pos;
    int line;
    char *buf;
    size_t cap;
} line_iter;

/* The next line, trimmed, or NULL at the end; sets *oom on failure. */
static char *next_line(line_iter *it, int *oom)
{
    if (it->pos >= it->len)
        return NULL;
    size_t a = it->pos, b = a;
    while (b < it->len && it->text[b] != '\n')
        b++;
    it->pos = b + 1;
    it->line++;
    size_t n = b - a;
    if (n + 1 > it->cap) {
        char *p = realloc(it->buf, n + 1);
        if (!p) {
            *oom = 1;
            return NULL;
        }
        it->buf = p;
        it->cap = n + 1;
    }
    for (size_t k = 0; k < n; k++) /* a NUL inside becomes a visible fault */
        it->buf[k] = it->text[a + k] ? it->text[a + k] : '\x01';
    it->buf[n] = '\0';
    return st_calib_trim(it->buf);
}

char *st_calib_trim(char *s)
{
    while (isspace((unsigned char)*s))
        s++;
    char *e = s + strlen(s);
    while (e > s && isspace((unsigned char)e[-1]))
        *--e = '\0';
    return s;
}

/* Split s at commas into at most max fields (trimmed, in place). */
static int split(char *s, char **f, int max)
{
    int n = 0;
    for (;;) {
        char *c = strchr(s, ',');
        if (c)
            *c = '\0';
        if (n == max)
            return max + 1;
        f[n++] = st_calib_trim(s);
        if (!c)
            return n;
        s = c + 1;
    }
}

/* A number filling the whole field; 0 if it is not one. */
static int number(const char *f, double *v)
{
    if (!*f)
        return 0;
    char *end;
    *v = strtod(f, &end);
    return *end == '\0';
}

static int good_name(const char *s)
{
    if (!*s || strlen(s) >= 64)
        return 0;
    for (; *s; s++)
        if (!isalnum((unsigned char)*s) && *s != '_' && *s != '.' && *s != '-')
            return 0;
    return 1;
}

void st_sensors_free(st_sensors *s)
{
    if (!s)
        return;
    free(s->name);
    free(s->xy);
    free(s->line);
    free(s);
}

static int sensors_grow(st_sensors *s, size_t *cap)
{
    if (s->n < *cap)
        return 0;
    size_t c = *cap ? 2 * *cap : 16;
    void *a = realloc(s->name, c * sizeof *s->name);
    if (!a)
        return 1;
    s->name = a;
    if (!(a = realloc(s->xy, 2 * c * sizeof *s->xy)))
        return 1;
    s->xy = a;
    if (!(a = realloc(s->line, c * sizeof *s->line)))
        return 1;
    s->line = a;
    *cap = c;
    return 0;
}

static int sensor_row(st_sensors *s, char **f, int nf, int line,
                      st_error *err)
{
    const char *p = s->path;
    if (nf != 3)
        ST_ERROR(err, ST_EPARSE, "%s:%d: %d fields, expected 3 (name,x_m,y_m)",
                 p, line, nf > MAX_FIELDS ? MAX_FIELDS : nf);
    if (!good_name(f[0]))
        ST_ERROR(err, ST_EPARSE, "%s:%d: sensor name '%.64s' must be 1..63 "
                 "letters, digits, '_', '.' or '-'", p, line, f[0]);
    for (size_t k = 0; k < s->n; k++)
        if (strcmp(s->name[k], f[0]) == 0)
            ST_ERROR(err, ST_EPARSE, "%s:%d: sensor '%s' again (first on "
                     "line %d)", p, line, f[0], s->line[k]);
    double v[2];
    static const char *const col[2] = {"x_m", "y_m"};
    for (int k = 0; k < 2; k++) {
        if (!number(f[1 + k], &v[k]))
            ST_ERROR(err, ST_EPARSE, "%s:%d: %s '%.64s' is not a number", p,
                     line, col[k], f[1 + k]);
        if (!isfinite(v[k]))
            ST_ERROR(err, ST_EINVAL, "%s:%d: %s of sensor '%s' is not finite",
                     p, line, col[k], f[0]);
    }
    snprintf(s->name[s->n], sizeof s->name[s->n], "%s", f[0]);
    s->xy[2 * s->n] = v[0];
    s->xy[2 * s->n + 1] = v[1];
    s->line[s->n++] = line;
    return ST_OK;
}

int st_sensors_parse(const char *text, size_t len, const char *path,
                     st_sensors **out, st_error *err)
{
    *out = NULL;
    st_sensors *s = calloc(1, sizeof *s);
    char **f = malloc((MAX_FIELDS + 1) * sizeof *f);
    line_iter it = {text, text ? len : 0, 0, 0, NULL, 0};
    size_t cap = 0;
    int rc = ST_OK, header = 0, oom = !s || !f;
    if (oom) {
        free(s);
        free(f);
        ST_ERROR(err, ST_ENOMEM, "%s: out of memory", path ? path : "sensors");
    }
    snprintf(s->path, sizeof s->path, "%s", path ? path : "sensors");
    char *l;
    while (!rc && !oom && (l = next_line(&it, &oom))) {
        if (!*l || *l == '#')
            continue;
        int nf = split(l, f, MAX_FIELDS);
        if (!header) {
            if (nf != 3 || strcmp(f[0], "name") || strcmp(f[1], "x_m") ||
                strcmp(f[2], "y_m"))
                rc = ST_ERROR_SET(err, ST_EPARSE, "%s:%d: expected the header "
                                  "'name,x_m,y_m'", s->path, it.line);
            header = 1;
            continue;
        }
        if (sensors_grow(s, &cap))
            oom = 1;
        else
            rc = sensor_row(s, f, nf, it.line, err);
    }
    if (!rc && oom)
        rc = ST_ERROR_SET(err, ST_ENOMEM, "%s: out of memory", s->path);
    if (!rc && s->n < 2)
        rc = ST_ERROR_SET(err, ST_EPARSE, "%s:%d: %zu sensor(s): a mode shape "
                          "needs at least 2", s->path, it.line > 0 ? it.line : 1,
                          s->n);
    free(f);
    free(it.buf);
    if (rc)
        st_sensors_free(s);
    else
        *out = s;
    return rc;
}

int st_sensors_check(const st_sensors *s, const st_case *c, st_error *err)
{
    for (size_t k = 0; k < s->n; k++) {
        char why[256];
        if (st_bed_point_check(c, s->xy[2 * k], s->xy[2 * k + 1], why,
                               sizeof why))
            ST_ERROR(err, ST_EINVAL, "%s:%d: sensor '%s': %s", s->path,
                     s->line[k], s->name[k], why);
    }
    return ST_OK;
}

/* ------------------------------------------------------------ modes.csv */

void st_measured_free(st_measured *m)
{
    if (!m)
        return;
    free(m->freq_hz);
    free(m->shape);
    free(m->zeta);
    free(m->weight);
    free(m->line);
    free(m);
}

enum { COL_IGNORED = -1, COL_FREQ = -2, COL_ZETA = -3, COL_WEIGHT = -4 };

/* Column roles of the header: a sensor index >= 0 or a COL_* code. */
static int modes_header(const st_measured *m, const st_sensors *s, char **f,
                        int nf, int line, int *role, st_error *err)
{
    static const char *const ignored[] = {"mode", "modal_mass_kg", "label",
                                          "eta_layer"};
    const char *p = m->path;
    int freq = 0, zeta = 0, weight = 0;
    size_t seen = 0;
    if (nf > MAX_FIELDS)
        ST_ERROR(err, ST_EPARSE, "%s:%d: more than %d columns", p, line,
                 MAX_FIELDS);
    for (int k = 0; k < nf; k++) {
        int r = COL_IGNORED, *once = NULL;
        if (strcmp(f[k], "freq_hz") == 0)
            r = COL_FREQ, once = &freq;
        else if (strcmp(f[k], "damping_ratio") == 0)
            r = COL_ZETA, once = &zeta;
        else if (strcmp(f[k], "weight") == 0)
            r = COL_WEIGHT, once = &weight;
        else {
            int known = 0;
            for (size_t i = 0; i < sizeof ignored / sizeof *ignored; i++)
                known |= strcmp(f[k], ignored[i]) == 0;
            for (size_t i = 0; i < s->n && !known; i++)
                if (strcmp(f[k], s->name[i]) == 0) {
                    for (int j = 0; j < k; j++)
                        if (role[j] == (int)i)
                            ST_ERROR(err, ST_EPARSE, "%s:%d: column %d: "
                                     "sensor '%s' again (column %d)", p, line,
                                     k + 1, f[k], j + 1);
                    r = (int)i;
                    seen++;
                    known = 1;
                }
            if (!known)
                ST_ERROR(err, ST_EPARSE, "%s:%d: column %d: unknown sensor "
                         "'%.64s' (not in %s)", p, line, k + 1, f[k], s->path);
        }
        if (once && (*once)++)
            ST_ERROR(err, ST_EPARSE, "%s:%d: column %d: '%s' again", p, line,
                     k + 1, f[k]);
        role[k] = r;
    }
    if (!freq)
        ST_ERROR(err, ST_EPARSE, "%s:%d: no freq_hz column", p, line);
    if (seen < s->n)
        for (size_t i = 0; i < s->n; i++) {
            int found = 0;
            for (int k = 0; k < nf; k++)
                found |= role[k] == (int)i;
            if (!found)
                ST_ERROR(err, ST_EPARSE, "%s:%d: no column for sensor '%s' "
                         "(%s:%d)", p, line, s->name[i], s->path, s->line[i]);
        }
    return ST_OK;
}

static int modes_grow(st_measured *m, size_t *cap)
{
    if (m->n_modes < *cap)
        return 0;
    size_t c = *cap ? 2 * *cap : 16, ns = m->n_sensors;
    void *a;
#define GROW(field, count)                                                    \
    if (!(a = realloc(m->field, (count) * sizeof *m->field)))                 \
        return 1;                                                             \
    m->field = a;
    GROW(freq_hz, c)
    GROW(shape, c * ns)
    GROW(zeta, c)
    GROW(weight, c)
    GROW(line, c)
#undef GROW
    *cap = c;
    return 0;
}

static int mode_row(st_measured *m, const st_sensors *s, char **f, int nf,
                    const int *role, int ncol, int line, st_error *err)
{
    const char *p = m->path;
    size_t j = m->n_modes, ns = m->n_sensors;
    if (nf != ncol)
        ST_ERROR(err, ST_EPARSE, "%s:%d: %d fields, the header has %d", p,
                 line, nf > MAX_FIELDS ? MAX_FIELDS : nf, ncol);
    double *shape = m->shape + j * ns, big = 0.0;
    m->zeta[j] = NAN;
    m->weight[j] = 1.0;
    for (int k = 0; k < nf; k++) {
        double v;
        if (role[k] == COL_IGNORED)
            continue;
        const char *name = role[k] >= 0 ? s->name[role[k]]
                           : role[k] == COL_FREQ ? "freq_hz"
                           : role[k] == COL_ZETA ? "damping_ratio"
                                                 : "weight";
        if (!number(f[k], &v))
            ST_ERROR(err, ST_EPARSE, "%s:%d: column %d (%s): '%.64s' is not a "
                     "number", p, line, k + 1, name, f[k]);
        if (!isfinite(v))
            ST_ERROR(err, ST_EINVAL, "%s:%d: column %d (%s) is not finite", p,
                     line, k + 1, name);
        if (role[k] >= 0) {
            shape[role[k]] = v;
            big = fmax(big, fabs(v));
        } else if (role[k] == COL_FREQ) {
            if (!(v > 0.0))
                ST_ERROR(err, ST_EINVAL, "%s:%d: frequency %g Hz must be > 0",
                         p, line, v);
            m->freq_hz[j] = v;
        } else if (role[k] == COL_ZETA) {
            if (!(v >= 0.0 && v < 1.0))
                ST_ERROR(err, ST_EINVAL, "%s:%d: damping ratio %g is outside "
                         "[0, 1)", p, line, v);
            m->zeta[j] = v;
        } else {
            if (!(v > 0.0))
                ST_ERROR(err, ST_EINVAL, "%s:%d: weight %g must be > 0", p,
                         line, v);
            m->weight[j] = v;
        }
    }
    if (!(big > 0.0))
        ST_ERROR(err, ST_EINVAL, "%s:%d: the mode shape is zero at every "
                 "sensor", p, line);
    m->line[j] = line;
    m->n_modes++;
    return ST_OK;
}

int st_measured_parse(const char *text, size_t len, const char *path,
                      const st_sensors *s, st_measured **out, st_error *err)
{
    *out = NULL;
    st_measured *m = calloc(1, sizeof *m);
    char **f = malloc((MAX_FIELDS + 1) * sizeof *f);
    int *role = malloc((MAX_FIELDS + 1) * sizeof *role);
    line_iter it = {text, text ? len : 0, 0, 0, NULL, 0};
    size_t cap = 0;
    int rc = ST_OK, ncol = 0, oom = !m || !f || !role;
    if (oom) {
        free(m);
        free(f);
        free(role);
        ST_ERROR(err, ST_ENOMEM, "%s: out of memory", path ? path : "modes");
    }
    snprintf(m->path, sizeof m->path, "%s", path ? path : "modes");
    m->n_sensors = s->n;
    char *l;
    while (!rc && !oom && (l = next_line(&it, &oom))) {
        if (!*l || *l == '#')
            continue;
        int nf = split(l, f, MAX_FIELDS);
        if (!ncol) {
            rc = modes_header(m, s, f, nf, it.line, role, err);
            ncol = nf;
        } else if (modes_grow(m, &cap))
            oom = 1;
        else
            rc = mode_row(m, s, f, nf, role, ncol, it.line, err);
    }
    if (!rc && oom)
        rc = ST_ERROR_SET(err, ST_ENOMEM, "%s: out of memory", m->path);
    m->last_line = it.line > 0 ? it.line : 1;
    if (!rc && !ncol)
        rc = ST_ERROR_SET(err, ST_EPARSE, "%s:%d: no header (freq_hz and one "
                          "column per sensor)", m->path, m->last_line);
    if (!rc && m->n_modes == 0)
        rc = ST_ERROR_SET(err, ST_EPARSE, "%s:%d: no modes (one row per mode "
                          "expected)", m->path, m->last_line);
    free(f);
    free(role);
    free(it.buf);
    if (rc)
        st_measured_free(m);
    else
        *out = m;
    return rc;
}
