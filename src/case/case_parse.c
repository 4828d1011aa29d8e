/* src/case/case_parse.c — st_case_load(): INI case file -> st_case.
 *
 * inih does the INI syntax; everything else is driven by one static key
 * table per section (below): the unit kind of each key, its range, whether
 * it is required, its default and its place in st_case.  The file is read
 * through our own line reader, which counts lines (inih's handler has no
 * line number in the Debian build), sees every section header (inih does
 * not report empty ones) and refuses over-long lines instead of letting
 * them be split.
 *
 * Order of the checks: the file (first error by line wins), then the --set
 * overrides in their order, then the required keys, then the cross-key
 * checks of case_validate.c, which get the origin of every key so that
 * they point at the file line or the --set of one of the keys involved. */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ini.h>

#include "case_impl.h"

#define INF HUGE_VAL
#define AT(f) offsetof(st_case, f)
#define SIZE(f) sizeof(((st_case *)0)->f)
/* A numeric key: name, kind, member, range, flags, default. */
#define NUM(n, kind, f, lo, hi, fl, d) {n, kind, AT(f), 0, lo, hi, fl, d, NULL, NULL, 0}
/* A numeric key that may be left to the program (absent or "auto"); a is
 * its flag member (st_solver_params). */
#define AUTO(n, kind, f, lo, hi, fl, d, a)                                   \
    {n, kind, AT(f), 0, lo, hi, (fl) | ST_KEY_AUTO, d, NULL, NULL, AT(a)}
#define OPEN (ST_KEY_MIN_OPEN | ST_KEY_MAX_OPEN)
#define POS ST_KEY_MIN_OPEN
#define TEXT(n, kind, f, fl, d) {n, kind, AT(f), SIZE(f), -INF, INF, fl, 0, d, NULL, 0}
#define NAMES(n, f, list, fl, d) {n, ST_KIND_ENUM, AT(f), 0, -INF, INF, fl, d, NULL, list, 0}
/* The five keys of a layer; d0..d4 their defaults. */
#define LAYER_D(p, f, fl, d0, d1, d2, d3, d4)                                 \
    NUM(#p "_density", ST_KIND_DENSITY, slab.f.density, 0, INF, POS | fl, d0),\
    NUM(#p "_youngs_modulus", ST_KIND_MODULUS, slab.f.youngs_modulus, 0, INF, \
        POS | fl, d1),                                                        \
    NUM(#p "_poisson_ratio", ST_KIND_NONE, slab.f.poisson_ratio, -1, 0.5,     \
        OPEN | fl, d2),                                                       \
    NUM(#p "_height", ST_KIND_LENGTH, slab.f.height, 0, INF, POS | fl, d3),   \
    NUM(#p "_width", ST_KIND_LENGTH, slab.f.width, 0, INF, POS | fl, d4)
#define LAYER(p, f, fl) LAYER_D(p, f, fl, 0, 0, 0, 0, 0)

enum { REQ = ST_KEY_REQ, RBED = ST_KEY_REQ_BED | ST_KEY_BED, BED = ST_KEY_BED };

static const char *const bed_models[] = {"rigid", "beam", "plate", "file", NULL};
static const char *const vehicle_models[] = {"train", "wheel", NULL};
static const char *const filters[] = {"none", "hertz1d", NULL};
static const char *const dopplers[] = {"quasi-static", "exact", NULL};
static const char *const baseplates[] = {"elastic", "rigid", NULL};

static const st_case_key rail_keys[] = {
    NUM("mass", ST_KIND_MASS_LENGTH, rail.mass, 0, INF, POS | REQ, 0),
    NUM("youngs_modulus", ST_KIND_MODULUS, rail.youngs_modulus, 0, INF, POS | REQ, 0),
    NUM("poisson_ratio", ST_KIND_NONE, rail.poisson_ratio, -1, 0.5, OPEN | REQ, 0),
    NUM("density", ST_KIND_DENSITY, rail.density, 0, INF, POS | REQ, 0),
    NUM("second_moment", ST_KIND_MOMENT2, rail.second_moment, 0, INF, POS | REQ, 0),
    NUM("shear_coefficient", ST_KIND_NONE, rail.shear_coefficient, 0, 1, POS | REQ, 0),
    /* > 0: the periodic solver needs some damping in the rail. */
    NUM("loss_factor", ST_KIND_NONE, rail.loss_factor, 0, 1, POS | REQ, 0),
    NUM("centre_distance", ST_KIND_LENGTH, rail.centre_distance, 0, INF, POS | REQ, 0),
};

static const st_case_key fastener_keys[] = {
    NUM("stiffness", ST_KIND_STIFFNESS, fastener.stiffness, 0, INF, POS | REQ, 0),
    NUM("damping", ST_KIND_DAMPING, fastener.damping, 0, INF, 0, 0),
    NUM("loss_factor", ST_KIND_NONE, fastener.loss_factor, 0, 1, 0, 0),
    NUM("spacing", ST_KIND_LENGTH, fastener.spacing, 0, INF, POS | REQ, 0),
    NUM("baseplate_mass", ST_KIND_MASS, fastener.baseplate_mass, 0, INF, 0, 0),
    NUM("lower_stiffness", ST_KIND_STIFFNESS, fastener.lower_stiffness, 0, INF, 0, 0),
    NUM("lower_damping", ST_KIND_DAMPING, fastener.lower_damping, 0, INF, 0, 0),
    NUM("lower_loss_factor", ST_KIND_NONE, fastener.lower_loss_factor, 0, 1, 0, 0),
};

static const st_case_key slab_keys[] = {
    NAMES("model", slab.model, bed_models, REQ, ST_BED_PLATE),
    NUM("f_max", ST_KIND_FREQUENCY, slab.f_max, 0, INF, POS | BED, 2500.0),
    NUM("length", ST_KIND_LENGTH, slab.length, 0, INF, POS | REQ, 0),
    NUM("gap", ST_KIND_LENGTH, slab.gap, 0, INF, REQ, 0),
    NUM("fasteners", ST_KIND_INT, slab.fasteners, 1, 1000, REQ, 0),
    /* Any x here: "outside the slab" is a cross-key check with a clear
     * message (case_validate.c). */
    NUM("first_fastener", ST_KIND_LENGTH, slab.first_fastener, -INF, INF, REQ, 0),
    NUM("damping_ratio", ST_KIND_NONE, slab.damping_ratio, 0, 1,
        ST_KEY_MAX_OPEN | BED, 0.02),
    NUM("shear_coefficient", ST_KIND_NONE, slab.shear_coefficient, 0, 1,
        POS | BED, 5.0 / 6.0),
    NUM("basis_order", ST_KIND_INT, slab.basis_order, 2, 30, ST_KEY_PLATE, 24),
    TEXT("modes_file", ST_KIND_PATH, slab.modes_file, 0, NULL),
    LAYER(slab, slab, RBED),
    LAYER(filling, filling, RBED),
    /* The CRTS-III baseplate: used only on a [foundation]. */
    LAYER_D(baseplate, baseplate, BED | ST_KEY_ZERO_OK, 2350.0, 38e9, 0.2,
            0.20, 2.9),
};

static const st_case_key isolating_keys[] = {
    NUM("k", ST_KIND_AREA_STIFFNESS, isolating_layer.k, 0, INF, POS | RBED, 0),
    NUM("loss_factor", ST_KIND_NONE, isolating_layer.loss_factor, 0, 1, BED, 0.1),
};

/* Absent (stiffness 0) the baseplate is the rigid ground, as before the
 * section existed; a [foundation] header without stiffness is an error. */
static const st_case_key foundation_keys[] = {
    NUM("stiffness", ST_KIND_AREA_STIFFNESS, foundation.stiffness, 0, INF,
        POS | ST_KEY_ZERO_OK | ST_KEY_REQ_SECTION | BED, 0),
    NUM("loss_factor", ST_KIND_NONE, foundation.loss_factor, 0, 1, BED, 0.1),
    NAMES("baseplate", foundation.baseplate, baseplates, BED,
          ST_BASEPLATE_ELASTIC),
};

/* The vehicle defaults are the reference vehicle of MODEL.md §9. */
static const st_case_key vehicle_keys[] = {
    NAMES("model", vehicle.model, vehicle_models, 0, ST_VEHICLE_TRAIN),
    NUM("n_cars", ST_KIND_INT, vehicle.n_cars, 1, 50, 0, 2),
    NUM("wheel_x", ST_KIND_LENGTH, vehicle.wheel_x, -INF, INF, 0, 3.115),
    /* The upper bound catches a speed in km/h typed without its unit. */
    NUM("speed", ST_KIND_SPEED, vehicle.speed, 0, 170, 0, 300.0 / 3.6),
    NUM("carbody_mass", ST_KIND_MASS, vehicle.carbody_mass, 0, INF, POS, 40000.0),
    NUM("carbody_pitch_inertia", ST_KIND_INERTIA, vehicle.carbody_pitch_inertia,
        0, INF, POS, 2.0e6),
    NUM("bogie_mass", ST_KIND_MASS, vehicle.bogie_mass, 0, INF, POS, 3300.0),
    NUM("bogie_pitch_inertia", ST_KIND_INERTIA, vehicle.bogie_pitch_inertia,
        0, INF, POS, 3000.0),
    NUM("wheelset_mass", ST_KIND_MASS, vehicle.wheelset_mass, 0, INF, POS, 1750.0),
    NUM("primary_stiffness", ST_KIND_STIFFNESS, vehicle.primary_stiffness,
        0, INF, POS, 1.1e6),
    NUM("primary_damping", ST_KIND_DAMPING, vehicle.primary_damping, 0, INF, 0, 10e3),
    NUM("secondary_stiffness", ST_KIND_STIFFNESS, vehicle.secondary_stiffness,
        0, INF, POS, 0.24e6),
    NUM("secondary_damping", ST_KIND_DAMPING, vehicle.secondary_damping,
        0, INF, 0, 20e3),
    NUM("wheelbase", ST_KIND_LENGTH, vehicle.wheelbase, 0, INF, POS, 2.5),
    NUM("bogie_distance", ST_KIND_LENGTH, vehicle.bogie_distance, 0, INF, POS, 17.5),
    NUM("car_gap", ST_KIND_LENGTH, vehicle.car_gap, 0, INF, POS, 5.0),
    NUM("wheel_radius", ST_KIND_LENGTH, vehicle.wheel_radius, 0, INF, POS, 0.43),
};

static const st_case_key contact_keys[] = {
    NAMES("filter", contact.filter, filters, 0, 0),
    /* 0 = linearised Hertz spring from the static wheel load. */
    NUM("stiffness", ST_KIND_STIFFNESS, contact.stiffness, 0, INF, 0, 0),
};

static const st_case_key roughness_keys[] = {
    TEXT("type", ST_KIND_STRING, roughness.type, 0, "sato"),
    NUM("sato_a", ST_KIND_NONE, roughness.sato_a, 0, INF, POS, 4.15e-8),
    TEXT("file", ST_KIND_PATH, roughness.file, 0, NULL),
};

static const st_case_key solver_keys[] = {
    NUM("fmin", ST_KIND_FREQUENCY, solver.fmin, 0, INF, POS, 1.0),
    NUM("fmax", ST_KIND_FREQUENCY, solver.fmax, 0, INF, POS, 2000.0),
    NUM("df", ST_KIND_FREQUENCY, solver.df, 0, INF, POS, 1.0),
    NUM("points", ST_KIND_INT, solver.points, 0, 1e7, 0, 0),
    NUM("log", ST_KIND_BOOL, solver.log_spacing, 0, 1, 0, 0),
    /* Absent or "auto": chosen from the band and the passing frequencies
     * (src/moving_load/moving_auto.c); 10 and 12 rad/m are the fallback. */
    AUTO("harmonics", ST_KIND_INT, solver.harmonics, 0, 1000, 0, 10,
         solver.harmonics_auto),
    NUM("n_units", ST_KIND_INT, solver.n_units, 1, 1000, 0, 5),
    NAMES("doppler", solver.doppler, dopplers, 0, 1),
    AUTO("kappa_max", ST_KIND_NONE, solver.kappa_max, 0, 1000, POS,
         ST_DOPPLER_KAPPA_MAX, solver.kappa_max_auto),
};

#define SECTION(n, t) {n, t, sizeof t / sizeof t[0]}
const st_case_section st_case_sections[] = {
    SECTION("rail", rail_keys),
    SECTION("fastener", fastener_keys),
    SECTION("slab", slab_keys),
    SECTION("isolating_layer", isolating_keys),
    SECTION("foundation", foundation_keys),
    SECTION("vehicle", vehicle_keys),
    SECTION("contact", contact_keys),
    SECTION("roughness", roughness_keys),
    SECTION("solver", solver_keys),
};
const size_t st_case_n_sections =
    sizeof st_case_sections / sizeof st_case_sections[0];

size_t st_case_key_index(size_t s, size_t k)
{
    size_t i = 0;
    for (size_t j = 0; j < s; j++)
        i += st_case_sections[j].n_keys;
    return i + k;
}

static int find_section(const char *name, size_t len, size_t *s)
{
    for (size_t j = 0; j < st_case_n_sections; j++)
        if (strlen(st_case_sections[j].name) == len &&
            !strncmp(st_case_sections[j].name, name, len)) {
            *s = j;
            return 0;
        }
    return -1;
}

int st_case_key_find(const char *section, const char *key, size_t *s,
                     size_t *k)
{
    if (find_section(section, strlen(section), s))
        return -1;
    const st_case_section *sec = &st_case_sections[*s];
    for (size_t j = 0; j < sec->n_keys; j++)
        if (!strcmp(sec->keys[j].name, key)) {
            *k = j;
            return 0;
        }
    return -1;
}

/* ------------------------------------------------------------ values */

static int parse_int(const char *v, long lo, long hi, long *out, char *why,
                     size_t n)
{
    char *end;
    errno = 0;
    long x = strtol(v, &end, 10);
    while (*end == ' ' || *end == '\t')
        end++;
    if (end == v || *end || errno == ERANGE) {
        snprintf(why, n, "'%s' is not an integer", v);
        return ST_EPARSE;
    }
    if (x < lo || x > hi) {
        snprintf(why, n, "value %ld is out of range: must be in [%ld, %ld]",
                 x, lo, hi);
        return ST_EINVAL;
    }
    *out = x;
    return ST_OK;
}

static int parse_name(const char *v, const char *const *names, long *out,
                      char *why, size_t n)
{
    for (long i = 0; names[i]; i++)
        if (!strcmp(names[i], v)) {
            *out = i;
            return ST_OK;
        }
    int w = snprintf(why, n, "'%s' is not one of", v);
    for (long i = 0; names[i] && w >= 0 && (size_t)w < n; i++)
        w += snprintf(why + w, n - (size_t)w, "%s %s", i ? "," : "", names[i]);
    return ST_EPARSE;
}

static const char *const bool_names[] = {"0", "1", "false", "true", "no",
                                         "yes", "off", "on", NULL};

static int store_text(char *dst, size_t size, const char *dir, const char *v,
                      int is_path, char *why, size_t n)
{
    int len;
    if (is_path && !*v) {
        snprintf(why, n, "empty path");
        return ST_EPARSE;
    }
    if (is_path && v[0] != '/' && *dir)
        len = snprintf(dst, size, "%s%s%s", dir,
                       strcmp(dir, "/") ? "/" : "", v);
    else
        len = snprintf(dst, size, "%s", v);
    if (len < 0 || (size_t)len >= size) {
        dst[0] = '\0';
        snprintf(why, n, "'%s' is too long (at most %zu characters)", v,
                 size - 1);
        return ST_EINVAL;
    }
    return ST_OK;
}

/* Convert text v for key and store it in c; dir resolves relative paths.
 * On error, why gets the reason, without place or key. */
static int assign(st_case *c, const st_case_key *key, const char *v,
                  const char *dir, char *why, size_t n)
{
    char *base = (char *)c + key->offset;
    long x;
    int st;
    if (key->flags & ST_KEY_AUTO) {
        /* "auto" is the key's absent state: the fallback value, the flag */
        int is_auto = !strcmp(v, "auto");
        memcpy((char *)c + key->auto_offset, &is_auto, sizeof is_auto);
        if (is_auto) {
            if (key->kind == ST_KIND_INT) {
                int i = (int)key->def;
                memcpy(base, &i, sizeof i);
            } else {
                memcpy(base, &key->def, sizeof key->def);
            }
            return ST_OK;
        }
    }
    switch (key->kind) {
    case ST_KIND_INT:
        st = parse_int(v, (long)key->min, (long)key->max, &x, why, n);
        break;
    case ST_KIND_BOOL:
        st = parse_name(v, bool_names, &x, why, n);
        x %= 2;
        break;
    case ST_KIND_ENUM:
        st = parse_name(v, key->names, &x, why, n);
        break;
    case ST_KIND_STRING:
    case ST_KIND_PATH:
        return store_text(base, key->size, dir, v,
                          key->kind == ST_KIND_PATH, why, n);
    default: {
        double d;
        st = st_case_parse_number(v, key->kind, &d, why, n);
        if (!st) {
            char r[200];
            st = st_case_check_range(key, d, r, sizeof r);
            if (st)
                snprintf(why, n, "value %s is %s", v, r);
        }
        if (!st)
            memcpy(base, &d, sizeof d);
        else if (key->flags & ST_KEY_AUTO) {
            size_t w = strlen(why);
            snprintf(why + w, n - w, "; or auto");
        }
        return st;
    }
    }
    if (!st) {
        int i = (int)x;
        memcpy(base, &i, sizeof i);
    } else if (key->flags & ST_KEY_AUTO) {
        size_t w = strlen(why);
        snprintf(why + w, n - w, "; or auto");
    }
    return st;
}

static void set_defaults(st_case *c)
{
    memset(c, 0, sizeof *c);
    for (size_t s = 0; s < st_case_n_sections; s++)
        for (size_t k = 0; k < st_case_sections[s].n_keys; k++) {
            const st_case_key *key = &st_case_sections[s].keys[k];
            char *base = (char *)c + key->offset;
            if (key->kind == ST_KIND_STRING || key->kind == ST_KIND_PATH) {
                if (key->def_str)
                    snprintf(base, key->size, "%s", key->def_str);
            } else if (key->kind >= ST_KIND_INT) {
                int i = (int)key->def;
                memcpy(base, &i, sizeof i);
            } else {
                memcpy(base, &key->def, sizeof key->def);
            }
            if (key->flags & ST_KEY_AUTO) {
                int one = 1;
                memcpy((char *)c + key->auto_offset, &one, sizeof one);
            }
        }
}

int st_case_key_is_auto(const st_case *c, const st_case_key *key)
{
    int a = 0;
    if (key->flags & ST_KEY_AUTO)
        memcpy(&a, (const char *)c + key->auto_offset, sizeof a);
    return a;
}

/* ------------------------------------------------------------ the file */

typedef struct {
    st_case *c;
    st_case_origin *o;
    st_error *err;
    FILE *fp;
    int read_errno;  /* errno of a failed read, 0 if none */
    int line;       /* lines read so far = line of the current one */
    int indented;   /* the current line starts with a blank */
    int status;     /* first error found by us, and its line */
    int err_line;
    int last_line;  /* line of the last key handled */
    char last_key[200];
    char dir[512];  /* directory of the case file ("" = current) */
} st_parser;

static void fail(st_parser *p, int code, const char *fmt, ...) ST_PRINTF(3, 4);

/* Record the first error of the file, at the current line. */
static void fail(st_parser *p, int code, const char *fmt, ...)
{
    if (p->status)
        return;
    p->status = code;
    p->err_line = p->line;
    ST_ERROR_SET(p->err, code, "%s:%d: ", p->o->path, p->line);
    size_t w = strlen(p->err->msg);
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(p->err->msg + w, sizeof p->err->msg - w, fmt, ap);
    va_end(ap);
}

/* Section headers as inih sees them: first non-blank '[', name up to ']'. */
static void header(st_parser *p, const char *s)
{
    if (p->line == 1 && !strncmp(s, "\xEF\xBB\xBF", 3))
        s += 3;
    while (*s == ' ' || *s == '\t')
        s++;
    if (*s != '[')
        return;
    const char *e = strchr(s, ']');
    if (!e) {
        fail(p, ST_EPARSE, "missing ']' in section header");
        return;
    }
    size_t sec;
    if (find_section(s + 1, (size_t)(e - s - 1), &sec)) {
        char name[128];
        snprintf(name, sizeof name, "%.*s", (int)(e - s - 1), s + 1);
        fail(p, ST_EPARSE, "unknown section [%s]", name);
        return;
    }
    if (!p->o->section_line[sec])
        p->o->section_line[sec] = p->line;
}

/* The fgets-like reader given to inih.  It reads one character at a time
 * into inih's buffer, so a line longer than the limit is reported without
 * ever being held whole (a 1 GB line costs no memory); a NUL byte is an
 * error (the text after it would be silently dropped), and a read error
 * is remembered (read_file reports it) instead of passing for the end. */
static char *reader(char *str, int num, void *stream)
{
    st_parser *p = stream;
    if (num < 2)
        return NULL;
    size_t len = 0, max = (size_t)num - 1;
    int ch, nul = 0, too_long = 0;
    while ((ch = getc(p->fp)) != EOF) {
        if (ch == '\0')
            nul = 1;
        else if (len < max)
            str[len++] = (char)ch;
        else
            too_long = 1;
        if (ch == '\n')
            break;
    }
    if (ch == EOF) {
        if (ferror(p->fp)) {
            p->read_errno = errno;
            return NULL;
        }
        if (len == 0 && !nul && !too_long)
            return NULL;
    }
    str[len] = '\0';
    p->line++;
    if (too_long)
        fail(p, ST_EPARSE, "line longer than %d characters", num - 3);
    else if (nul)
        fail(p, ST_EPARSE, "NUL byte in the line (is this a text file?)");
    p->indented = str[0] == ' ' || str[0] == '\t';
    header(p, str);
    return str;
}

static int handler(void *user, const char *section, const char *name,
                   const char *value)
{
    st_parser *p = user;
    size_t s, k;
    char why[600], full[200];
    if (p->status)
        return 1; /* the first error is kept; inih goes on reading */
    snprintf(full, sizeof full, "%s.%s", section, name);
    if (p->indented && p->last_line && !strcmp(full, p->last_key) &&
        p->line != p->last_line) {
        fail(p, ST_EPARSE, "indented line after key %s (continuation lines "
             "are not supported; remove the indentation)", full);
        return 0;
    }
    if (!*section) {
        fail(p, ST_EPARSE, "key '%s' before any [section]", name);
        return 0;
    }
    if (find_section(section, strlen(section), &s)) {
        fail(p, ST_EPARSE, "unknown section [%s]", section);
        return 0;
    }
    if (st_case_key_find(section, name, &s, &k)) {
        fail(p, ST_EPARSE, "unknown key '%s' in section [%s]", name,
             section);
        return 0;
    }
    snprintf(p->last_key, sizeof p->last_key, "%s", full);
    p->last_line = p->line;
    int *origin = &p->o->key_line[st_case_key_index(s, k)];
    if (*origin > 0) {
        fail(p, ST_EPARSE, "duplicated key [%s] %s (first at line %d)",
             section, name, *origin);
        return 0;
    }
    *origin = p->line;
    int st = assign(p->c, &st_case_sections[s].keys[k], value, p->dir, why,
                    sizeof why);
    if (st) {
        fail(p, st, "%s (key %s)", why, full);
        return 0;
    }
    return 1;
}

static int read_file(st_parser *p)
{
    p->fp = fopen(p->o->path, "r");
    if (!p->fp)
        ST_ERROR(p->err, ST_EIO, "%s: cannot open: %s", p->o->path,
                 strerror(errno));
    p->read_errno = 0;
    int r = ini_parse_stream(reader, p, handler, p);
    int bad_read = ferror(p->fp);
    int read_errno = p->read_errno ? p->read_errno : errno;
    fclose(p->fp);
    if (bad_read)
        ST_ERROR(p->err, ST_EIO, "%s:%d: cannot read: %s", p->o->path,
                 p->line + 1, strerror(read_errno));
    if (r == -2)
        ST_ERROR(p->err, ST_ENOMEM, "%s: out of memory", p->o->path);
    if (r > 0 && (!p->status || r < p->err_line))
        ST_ERROR(p->err, ST_EPARSE, "%s:%d: syntax error: expected "
                 "'[section]' or 'key = value'", p->o->path, r);
    return p->status;
}

/* ------------------------------------------------------------ overrides */

static int apply_set(st_case *c, st_case_origin *o, size_t i, st_error *err)
{
    const char *set = o->sets[i];
    const char *eq = strchr(set, '=');
    const char *dot = strchr(set, '.');
    char sec[64], key[96], why[600];
    if (!eq || !dot || dot > eq)
        ST_ERROR(err, ST_EPARSE, "--set %s: expected section.key=value", set);
    const char *k0 = set, *k1 = eq;
    while (*k0 == ' ')
        k0++;
    while (k1 > k0 && k1[-1] == ' ')
        k1--;
    snprintf(sec, sizeof sec, "%.*s", (int)(dot - k0), k0);
    snprintf(key, sizeof key, "%.*s", (int)(k1 - dot - 1), dot + 1);
    size_t s, k;
    if (find_section(sec, strlen(sec), &s))
        ST_ERROR(err, ST_EPARSE, "--set %s: unknown section [%s]", set, sec);
    if (st_case_key_find(sec, key, &s, &k))
        ST_ERROR(err, ST_EPARSE, "--set %s: unknown key '%s' in section [%s]",
                 set, key, sec);
    const char *v = eq + 1;
    while (*v == ' ')
        v++;
    char val[512];
    size_t vl = strlen(v);
    while (vl && v[vl - 1] == ' ')
        vl--;
    snprintf(val, sizeof val, "%.*s", (int)vl, v);
    /* Paths on the command line are relative to the current directory. */
    int st = assign(c, &st_case_sections[s].keys[k], val, "", why, sizeof why);
    if (st)
        ST_ERROR(err, st, "--set %s: %s (key %s.%s)", set, why, sec, key);
    o->key_line[st_case_key_index(s, k)] = -(int)i - 1;
    return ST_OK;
}

static int check_required(const st_case *c, const st_case_origin *o,
                          st_error *err)
{
    for (size_t s = 0; s < st_case_n_sections; s++) {
        const st_case_section *sec = &st_case_sections[s];
        for (size_t k = 0; k < sec->n_keys; k++) {
            unsigned f = sec->keys[k].flags;
            int need = (f & ST_KEY_REQ) ||
                       ((f & ST_KEY_REQ_BED) && c->slab.model != ST_BED_RIGID) ||
                       ((f & ST_KEY_REQ_SECTION) && o->section_line[s]);
            if (!need || o->key_line[st_case_key_index(s, k)])
                continue;
            if (o->section_line[s])
                ST_ERROR(err, ST_EINVAL, "%s:%d: missing key [%s] %s",
                         o->path, o->section_line[s], sec->name,
                         sec->keys[k].name);
            ST_ERROR(err, ST_EINVAL, "%s: missing key [%s] %s (no [%s] "
                     "section)", o->path, sec->name, sec->keys[k].name,
                     sec->name);
        }
    }
    return ST_OK;
}

static int set_names(st_case *c, st_parser *p, const char *path, st_error *err)
{
    if (snprintf(c->path, sizeof c->path, "%s", path) >= (int)sizeof c->path)
        ST_ERROR(err, ST_EINVAL, "%s: path too long (at most %zu characters)",
                 path, sizeof c->path - 1);
    const char *slash = strrchr(path, '/');
    const char *base = slash ? slash + 1 : path;
    size_t len = strlen(base);
    if (len > 4 && !strcmp(base + len - 4, ".ini"))
        len -= 4;
    if (len >= sizeof c->name)
        len = sizeof c->name - 1;
    snprintf(c->name, sizeof c->name, "%.*s", (int)len, base);
    if (slash == path)
        strcpy(p->dir, "/");
    else if (slash)
        snprintf(p->dir, sizeof p->dir, "%.*s", (int)(slash - path), path);
    return ST_OK;
}

int st_case_load(const char *path, const char *const *sets, size_t n_sets,
                 st_case *out, st_error *err)
{
    st_case_origin o;
    st_parser p;
    memset(&o, 0, sizeof o);
    memset(&p, 0, sizeof p);
    o.path = path;
    o.sets = sets;
    p.c = out;
    p.o = &o;
    p.err = err;
    set_defaults(out);
    int st = set_names(out, &p, path, err);
    if (!st)
        st = read_file(&p);
    for (size_t i = 0; !st && i < n_sets; i++)
        st = apply_set(out, &o, i, err);
    if (!st)
        st = check_required(out, &o, err);
    if (!st)
        st = st_case_check(out, &o, err);
    return st;
}
