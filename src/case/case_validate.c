/* src/case/case_validate.c — st_case_validate(): checks of a whole case.
 *
 * Two kinds of checks, on the filled st_case (so that a case built by hand
 * gets them too):
 *  - the range of every key in use, from the key tables (a track-bed key is
 *    not in use with slab.model = rigid, basis_order only with the plate);
 *  - cross-key consistency: fasteners on the slab, a positive joint span,
 *    rails on the plate, files named where a model needs them, a frequency
 *    band, a vehicle whose wheels are in order.
 *
 * Each error names the place of one of the keys involved: the latest --set
 * among them if any, else the first of them found in the file (the keys
 * are listed most-likely-culprit first), else the header of its section,
 * else the file alone. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "case_impl.h"

/* Positions are compared to 1 nm, so that a fastener typed exactly at the
 * slab end is accepted despite the rounding of x_0 + (N_f - 1) d. */
static const double geom_eps = 1e-9;

static const char *const roughness_names[] = {
    "sato", "china_hsr", "german_low", "german_high", "iso3095", "file", NULL};

typedef struct {
    const st_case *c;
    const st_case_origin *o; /* NULL: a case built by hand */
    st_error *err;
} st_check;

#define KEYS(...) ((const char *const[]){__VA_ARGS__, NULL})
#define FAIL(k, keys, ...) return bad((k), (keys), __LINE__, __VA_ARGS__)

static int origin_of(const st_case_origin *o, const char *full, size_t *sec)
{
    char s[64];
    const char *dot = strchr(full, '.');
    size_t k;
    snprintf(s, sizeof s, "%.*s", (int)(dot - full), full);
    if (st_case_key_find(s, dot + 1, sec, &k))
        return 0;
    return o->key_line[st_case_key_index(*sec, k)];
}

/* Write the place prefix ("file:12", "--set k=v", "file") for keys. */
static void place(const st_check *k, const char *const *keys, char *buf,
                  size_t n)
{
    const st_case_origin *o = k->o;
    if (!o) {
        const char *who = k->c->path[0] ? k->c->path
                          : k->c->name[0] ? k->c->name : "case";
        snprintf(buf, n, "%s", who);
        return;
    }
    int best_set = 0, first_line = 0, header = 0;
    for (size_t i = 0; keys[i]; i++) {
        size_t sec = 0;
        int at = origin_of(o, keys[i], &sec);
        if (at < best_set)
            best_set = at;
        if (at > 0 && !first_line)
            first_line = at;
        if (!header && o->section_line[sec])
            header = o->section_line[sec];
    }
    if (best_set < 0)
        snprintf(buf, n, "--set %s", o->sets[-best_set - 1]);
    else if (first_line || header)
        snprintf(buf, n, "%s:%d", o->path, first_line ? first_line : header);
    else
        snprintf(buf, n, "%s", o->path);
}

static int bad(const st_check *k, const char *const *keys, int line,
               const char *fmt, ...) ST_PRINTF(4, 5);

static int bad(const st_check *k, const char *const *keys, int line,
               const char *fmt, ...)
{
    char where[600], what[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    place(k, keys, where, sizeof where);
    return st_error_set(k->err, ST_EINVAL, __FILE__, line, "%s: %s", where,
                        what);
}

/* The range of every numeric key in use. */
static int check_ranges(const st_check *k)
{
    const st_case *c = k->c;
    for (size_t s = 0; s < st_case_n_sections; s++) {
        const st_case_section *sec = &st_case_sections[s];
        for (size_t j = 0; j < sec->n_keys; j++) {
            const st_case_key *key = &sec->keys[j];
            const char *base = (const char *)c + key->offset;
            char full[128], why[200];
            double v;
            if ((key->flags & ST_KEY_BED) && c->slab.model == ST_BED_RIGID)
                continue;
            if ((key->flags & ST_KEY_PLATE) && c->slab.model != ST_BED_PLATE)
                continue;
            if (key->kind == ST_KIND_STRING || key->kind == ST_KIND_PATH)
                continue;
            if (key->kind >= ST_KIND_INT) {
                int i;
                memcpy(&i, base, sizeof i);
                v = i;
                if (key->kind == ST_KIND_ENUM) {
                    size_t m = 0;
                    while (key->names[m])
                        m++;
                    if (i < 0 || (size_t)i >= m)
                        v = NAN;
                }
            } else {
                memcpy(&v, base, sizeof v);
            }
            snprintf(full, sizeof full, "%s.%s", sec->name, key->name);
            if (st_case_check_range(key, v, why, sizeof why))
                FAIL(k, KEYS(full), "value %g%s%s is %s (key %s)", v,
                     *st_case_kind_si(key->kind) ? " " : "",
                     st_case_kind_si(key->kind), why, full);
        }
    }
    return ST_OK;
}

/* Fasteners on the slab and a positive joint span. */
static int check_fasteners(const st_check *k)
{
    const st_case *c = k->c;
    double x0 = c->slab.first_fastener, d = c->fastener.spacing;
    int nf = c->slab.fasteners;
    double last = st_case_fastener_x(c, nf - 1);
    if (x0 < -geom_eps)
        FAIL(k, KEYS("slab.first_fastener"),
             "fasteners outside the slab: the first fastener at "
             "slab.first_fastener = %g m lies before the slab start x = 0",
             x0);
    if (last > c->slab.length + geom_eps)
        FAIL(k, KEYS("slab.fasteners", "slab.first_fastener",
                     "fastener.spacing", "slab.length"),
             "fasteners outside the slab: the last fastener at "
             "first_fastener + (fasteners - 1) * spacing = %g + %d * %g = "
             "%g m lies beyond slab.length = %g m",
             x0, nf - 1, d, last, c->slab.length);
    double joint = x0 + st_case_period(c) - last;
    if (!(joint > geom_eps))
        FAIL(k, KEYS("slab.gap", "slab.first_fastener", "slab.length",
                     "slab.fasteners", "fastener.spacing"),
             "joint span (first_fastener + length + gap - last fastener) "
             "= %g m must be > 0: the last fastener of a unit would meet "
             "the first of the next", joint);
    return ST_OK;
}

static int check_bed(const st_check *k)
{
    const st_case *c = k->c;
    if (c->slab.model == ST_BED_PLATE &&
        c->rail.centre_distance / 2 > c->slab.slab.width / 2 + geom_eps)
        FAIL(k, KEYS("slab.slab_width", "rail.centre_distance"),
             "the rails at y = +-centre_distance/2 = +-%g m lie outside the "
             "plate's half-width slab_width/2 = %g m",
             c->rail.centre_distance / 2, c->slab.slab.width / 2);
    if (c->slab.model == ST_BED_FILE && !c->slab.modes_file[0])
        FAIL(k, KEYS("slab.model", "slab.modes_file"),
             "slab.model = file needs [slab] modes_file");
    if (c->fastener.baseplate_mass > 0 && !(c->fastener.lower_stiffness > 0))
        FAIL(k, KEYS("fastener.lower_stiffness", "fastener.baseplate_mass"),
             "a baseplate mass (fastener.baseplate_mass = %g kg) needs "
             "fastener.lower_stiffness > 0", c->fastener.baseplate_mass);
    return ST_OK;
}

/* The baseplate on a [foundation]: a slab model that knows its shapes
 * over the unit, and a baseplate under the whole slab. */
static int check_foundation(const st_check *k)
{
    const st_case *c = k->c;
    const st_layer *b = &c->slab.baseplate;
    if (!(c->foundation.stiffness > 0))
        return ST_OK;
    if (c->slab.model == ST_BED_RIGID || c->slab.model == ST_BED_FILE)
        FAIL(k, KEYS("foundation.stiffness", "slab.model"),
             "a [foundation] needs slab.model = plate or beam (%s): the "
             "coupling of slab and baseplate through the isolating layer "
             "needs the slab's shapes over the whole unit",
             c->slab.model == ST_BED_RIGID
                 ? "rigid puts the fasteners on rigid ground"
                 : "a modes file knows the shapes at the fasteners only");
    if (!(b->height > 0) || !(b->width > 0) || !(b->density > 0) ||
        !(b->youngs_modulus > 0))
        FAIL(k, KEYS("slab.baseplate_height", "slab.baseplate_width",
                     "slab.baseplate_density", "slab.baseplate_youngs_modulus",
                     "foundation.stiffness"),
             "the baseplate on a [foundation] needs [slab] baseplate_height, "
             "baseplate_width, baseplate_density and baseplate_youngs_modulus "
             "> 0 (given %g m, %g m, %g kg/m^3, %g Pa)", b->height, b->width,
             b->density, b->youngs_modulus);
    if (b->width < c->slab.slab.width - geom_eps)
        FAIL(k, KEYS("slab.baseplate_width", "slab.slab_width"),
             "slab.baseplate_width = %g m is narrower than slab.slab_width = "
             "%g m: the isolating layer under the slab must lie on the "
             "baseplate", b->width, c->slab.slab.width);
    return ST_OK;
}

static int check_roughness(const st_check *k)
{
    const char *t = k->c->roughness.type;
    int has_file = 0;
    for (const char *p = t;;) {
        size_t len = strcspn(p, "+");
        size_t i = 0;
        while (roughness_names[i] && (strlen(roughness_names[i]) != len ||
                                      strncmp(roughness_names[i], p, len)))
            i++;
        if (!roughness_names[i])
            FAIL(k, KEYS("roughness.type"),
                 "roughness type '%.*s' (in '%s') is not one of sato, "
                 "china_hsr, german_low, german_high, iso3095, file",
                 (int)len, p, t);
        has_file |= !strcmp(roughness_names[i], "file");
        if (!p[len])
            break;
        p += len + 1;
    }
    if (has_file && !k->c->roughness.file[0])
        FAIL(k, KEYS("roughness.type", "roughness.file"),
             "roughness type 'file' needs [roughness] file");
    return ST_OK;
}

static int check_solver_vehicle(const st_check *k)
{
    const st_solver_params *s = &k->c->solver;
    const st_vehicle_params *v = &k->c->vehicle;
    if (!(s->fmax > s->fmin))
        FAIL(k, KEYS("solver.fmax", "solver.fmin"),
             "solver.fmax = %g Hz must be > solver.fmin = %g Hz", s->fmax,
             s->fmin);
    if (s->points == 1)
        FAIL(k, KEYS("solver.points"),
             "solver.points = 1: give at least 2 points (or 0 to use df)");
    if (s->log_spacing && s->points == 0)
        FAIL(k, KEYS("solver.log", "solver.points"),
             "solver.log = 1 needs solver.points > 0 (log spacing has no "
             "constant df)");
    if (v->model == ST_VEHICLE_TRAIN && !(v->bogie_distance > v->wheelbase))
        FAIL(k, KEYS("vehicle.bogie_distance", "vehicle.wheelbase"),
             "vehicle.bogie_distance = %g m must exceed vehicle.wheelbase = "
             "%g m (wheels of a car at 0, a, L_b, L_b + a)",
             v->bogie_distance, v->wheelbase);
    return ST_OK;
}

int st_case_check(const st_case *c, const st_case_origin *o, st_error *err)
{
    st_check k = {c, o, err};
    int st = check_ranges(&k);
    if (!st)
        st = check_fasteners(&k);
    if (!st)
        st = check_bed(&k);
    if (!st)
        st = check_foundation(&k);
    if (!st)
        st = check_roughness(&k);
    if (!st)
        st = check_solver_vehicle(&k);
    return st;
}

int st_case_validate(const st_case *c, st_error *err)
{
    if (!c)
        ST_ERROR(err, ST_EINVAL, "case: no case given");
    return st_case_check(c, NULL, err);
}
