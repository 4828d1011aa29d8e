/* tests/test_case.c — the case-file reader: units, errors, --set, files.
 *
 * References, all independent of the parser:
 *  - unit conversions against hand values ("30 MN/m" = 3e7 N/m, ...);
 *  - the crts3 files against st_case_reference(), a hand-typed table, field
 *    by field and exactly (the unit conversions are designed to be exact);
 *  - every bad-input class as a small case file written here, whose line
 *    numbers the test knows because it wrote them: return code, the
 *    "file:line:" prefix and the key or problem named in the message. */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

#include "../src/case/case_impl.h"
#include "st_test.h"

/* A valid plate case, one line per entry; sections start with '['. */
static const char *const base[] = {
    "[rail]", "mass = 60.64 kg/m", "youngs_modulus = 206 GPa",
    "poisson_ratio = 0.3", "density = 7850 kg/m^3",
    "second_moment = 3.217e-5 m^4", "shear_coefficient = 0.4",
    "loss_factor = 0.01", "centre_distance = 1.505 m",
    "[fastener]", "stiffness = 30 MN/m", "damping = 30 kN*s/m",
    "spacing = 0.63 m",
    "[slab]", "model = plate", "length = 5.6 m", "gap = 0.07 m",
    "fasteners = 9", "first_fastener = 0.28 m",
    "slab_density = 2450", "slab_youngs_modulus = 42.5 GPa",
    "slab_poisson_ratio = 0.2", "slab_height = 210 mm", "slab_width = 2.5 m",
    "filling_density = 2350", "filling_youngs_modulus = 40 GPa",
    "filling_poisson_ratio = 0.2", "filling_height = 0.1", "filling_width = 2.5",
    "[isolating_layer]", "k = 900 MPa/m",
    "[solver]", "fmin = 1 Hz", "fmax = 2000 Hz",
};
#define N_BASE (sizeof base / sizeof base[0])

/* An edit of the base case: match is "section.key" (replace that line),
 * "[section]" (insert after its header), "END" (append) or "TOP"
 * (insert before line 1); text NULL deletes the line. */
typedef struct {
    const char *match, *text;
} edit;

static char tmpdir[256];
static int n_files;

static int matches(const char *sec, const char *line, const char *match)
{
    const char *dot = strchr(match, '.');
    size_t ks = dot ? (size_t)(dot - match) : 0, kl;
    if (!dot || strlen(sec) != ks || strncmp(sec, match, ks))
        return 0;
    kl = strlen(dot + 1);
    return !strncmp(line, dot + 1, kl) && line[kl] == ' ';
}

/* Write the base case with edits to a new file; *line = the line of the
 * first edit in the written file (0 for a deletion). */
static void write_case(char *path, size_t n, const edit *ed, size_t n_ed,
                       int *line)
{
    snprintf(path, n, "%s/case%02d.ini", tmpdir, ++n_files);
    FILE *f = fopen(path, "w");
    if (!f) {
        st_test_true(0, "cannot write %s", path);
        return;
    }
    char sec[64] = "";
    int at = 0;
    *line = 0;
    for (size_t e = 0; e < n_ed; e++)
        if (!strcmp(ed[e].match, "TOP")) {
            fprintf(f, "%s\n", ed[e].text);
            if (e == 0)
                *line = 1;
            at++;
        }
    for (size_t i = 0; i < N_BASE; i++) {
        const char *l = base[i];
        int done = 0;
        if (l[0] == '[')
            snprintf(sec, sizeof sec, "%.*s", (int)(strlen(l) - 2), l + 1);
        for (size_t e = 0; e < n_ed && !done; e++)
            if (matches(sec, l, ed[e].match)) {
                done = 1;
                if (ed[e].text) {
                    fprintf(f, "%s\n", ed[e].text);
                    at++;
                    if (e == 0)
                        *line = at;
                }
            }
        if (!done) {
            fprintf(f, "%s\n", l);
            at++;
        }
        for (size_t e = 0; e < n_ed; e++)
            if (l[0] == '[' && !strcmp(ed[e].match, l)) {
                fprintf(f, "%s\n", ed[e].text);
                at++;
                if (e == 0)
                    *line = at;
            }
    }
    for (size_t e = 0; e < n_ed; e++)
        if (!strcmp(ed[e].match, "END")) {
            fprintf(f, "%s\n", ed[e].text);
            at++;
            if (e == 0)
                *line = at;
        }
    fclose(f);
}

/* Line of "section.key" in the base case with no edits. */
static int base_line(const char *match)
{
    char sec[64] = "";
    for (size_t i = 0; i < N_BASE; i++) {
        if (base[i][0] == '[')
            snprintf(sec, sizeof sec, "%.*s", (int)(strlen(base[i]) - 2),
                     base[i] + 1);
        else if (matches(sec, base[i], match))
            return (int)i + 1;
    }
    return -1;
}

/* Load path (with sets) and check the code, the message prefix ("path:line:"
 * for line > 0, "path: " for line 0, prefix itself if given) and a needle. */
static void expect(const char *what, const char *path, const char *const *sets,
                   size_t n_sets, int code, int line, const char *prefix,
                   const char *needle)
{
    st_case c;
    st_error err = {0};
    char pre[700];
    int rc = st_case_load(path, sets, n_sets, &c, &err);
    if (prefix)
        snprintf(pre, sizeof pre, "%s", prefix);
    else if (line > 0)
        snprintf(pre, sizeof pre, "%s:%d: ", path, line);
    else
        snprintf(pre, sizeof pre, "%s: ", path);
    st_test_true(rc == code, "%s: return code %d (%s), expected %d", what, rc,
                 st_strerror(rc), code);
    st_test_true(rc != 0 && !strncmp(err.msg, pre, strlen(pre)) &&
                 strstr(err.msg, needle) != NULL,
                 "%s: message \"%s\" starts with \"%s\" and names \"%s\"",
                 what, rc ? err.msg : "", pre, needle);
}

/* One edit, error expected at the edited line (or at line). */
static void bad1(const char *what, const char *match, const char *text,
                 int code, int line, const char *needle)
{
    char path[512];
    int at;
    edit e = {match, text};
    write_case(path, sizeof path, &e, 1, &at);
    expect(what, path, NULL, 0, code, line >= 0 ? line : at, NULL, needle);
}

static int load_ok(const char *what, const char *path,
                   const char *const *sets, size_t n, st_case *c)
{
    st_error err = {0};
    int rc = st_case_load(path, sets, n, c, &err);
    st_test_true(rc == ST_OK, "%s loads (%s)", what, rc ? err.msg : "ok");
    return rc == ST_OK;
}

static void test_units(void)
{
    static const struct {
        const char *text;
        st_kind kind;
        double ref;
    } u[] = {
        {"30 MN/m", ST_KIND_STIFFNESS, 3e7},
        {"1.1 MN/m", ST_KIND_STIFFNESS, 1.1e6},
        {"1.17 GN/m", ST_KIND_STIFFNESS, 1.17e9},
        {"250kN/m", ST_KIND_STIFFNESS, 2.5e5},
        {"30 kN*s/m", ST_KIND_DAMPING, 3e4},
        {"12.5 Ns/m", ST_KIND_DAMPING, 12.5},
        {"900MPa/m", ST_KIND_AREA_STIFFNESS, 9e8},
        {"25 MN/m^3", ST_KIND_AREA_STIFFNESS, 2.5e7},
        {"42.5 GPa", ST_KIND_MODULUS, 4.25e10},
        {"32.5 N/mm^2", ST_KIND_MODULUS, 3.25e7},
        {"300 km/h", ST_KIND_SPEED, 83.333333333333333},
        {"108 km/h", ST_KIND_SPEED, 30.0},
        {"83.3 m/s", ST_KIND_SPEED, 83.3},
        {"630 mm", ST_KIND_LENGTH, 0.63},
        {"63 cm", ST_KIND_LENGTH, 0.63},
        {"1e3mm", ST_KIND_LENGTH, 1.0},
        {"-2.5e-1 m", ST_KIND_LENGTH, -0.25},
        {"  5.6  m ", ST_KIND_LENGTH, 5.6},
        {"2 kHz", ST_KIND_FREQUENCY, 2000.0},
        {"40 t", ST_KIND_MASS, 40000.0},
        {"60.64 kg/m", ST_KIND_MASS_LENGTH, 60.64},
        {"7.85 t/m^3", ST_KIND_DENSITY, 7850.0},
        {"3217 cm^4", ST_KIND_MOMENT2, 3.217e-5},
        {"2.0e6 kg*m^2", ST_KIND_INERTIA, 2.0e6},
        {"0.63", ST_KIND_LENGTH, 0.63},
        {"0.3", ST_KIND_NONE, 0.3},
    };
    for (size_t i = 0; i < sizeof u / sizeof u[0]; i++) {
        double v = NAN;
        char why[200] = "";
        int rc = st_case_parse_number(u[i].text, u[i].kind, &v, why, sizeof why);
        st_test_true(rc == ST_OK, "units: '%s' parses (%s)", u[i].text,
                     rc ? why : "ok");
        st_test_rel(v, u[i].ref, 1e-15, "units: '%s' in SI", u[i].text);
    }
    /* Decimal scales are exact: the same double as the SI literal. */
    double v = 0;
    char why[200];
    st_case_parse_number("1.1 MN/m", ST_KIND_STIFFNESS, &v, why, sizeof why);
    st_test_abs(v, 1.1e6, 0.0, "units: '1.1 MN/m' is exactly 1.1e6");
    st_case_parse_number("210 mm", ST_KIND_LENGTH, &v, why, sizeof why);
    st_test_abs(v, 0.21, 0.0, "units: '210 mm' is exactly 0.21");
    st_case_parse_number("300 km/h", ST_KIND_SPEED, &v, why, sizeof why);
    st_test_abs(v, 300.0 / 3.6, 0.0, "units: '300 km/h' is exactly 300/3.6");

    static const struct {
        const char *text;
        st_kind kind;
        const char *needle;
    } b[] = {
        {"30 MN/m", ST_KIND_LENGTH, "unit 'MN/m' is not a length"},
        {"30 m", ST_KIND_STIFFNESS, "unit 'm' is not a stiffness"},
        {"0.3 mm", ST_KIND_NONE, "unit 'mm' is not allowed"},
        {"30 GPa/m", ST_KIND_AREA_STIFFNESS, "unknown unit 'GPa/m'"},
        {"30 MN/m x", ST_KIND_STIFFNESS, "unexpected text 'x'"},
        {"30 40", ST_KIND_STIFFNESS, "unexpected text '40'"},
        {"1.5.3 m", ST_KIND_LENGTH, "unexpected text '.3 m'"},
        {"abc", ST_KIND_LENGTH, "'abc' is not a number"},
        {"", ST_KIND_LENGTH, "is not a number"},
        {"nan", ST_KIND_LENGTH, "not a finite number"},
        {"inf m", ST_KIND_LENGTH, "not a finite number"},
        {"1e999", ST_KIND_LENGTH, "not a finite number"},
    };
    for (size_t i = 0; i < sizeof b / sizeof b[0]; i++) {
        char w[200] = "";
        int rc = st_case_parse_number(b[i].text, b[i].kind, &v, w, sizeof w);
        st_test_true(rc == ST_EPARSE && strstr(w, b[i].needle),
                     "units: '%s' refused: \"%s\" names \"%s\"", b[i].text, w,
                     b[i].needle);
    }
}

/* Compare every field of a loaded crts3 case with st_case_reference(). */
static void test_reference_files(void)
{
    static const struct {
        const char *file;
        double k_g;
    } f[] = {{"cases/crts3_geotextile.ini", 900e6},
             {"cases/crts3_cushion.ini", 100e6},
             {"cases/crts3_damping.ini", 25e6}};
#undef LAYER
#define D(m) {#m, offsetof(st_case, m), 0}
#define N(m) {#m, offsetof(st_case, m), 1}
#define S(m) {#m, offsetof(st_case, m), 2}
#define LAYER(l) D(slab.l.density), D(slab.l.youngs_modulus), \
    D(slab.l.poisson_ratio), D(slab.l.height), D(slab.l.width)
    static const struct {
        const char *name;
        size_t off;
        int type; /* 0 double, 1 int, 2 string */
    } fld[] = {
        D(rail.mass), D(rail.youngs_modulus), D(rail.poisson_ratio),
        D(rail.density), D(rail.second_moment), D(rail.shear_coefficient),
        D(rail.loss_factor), D(rail.centre_distance),
        D(fastener.stiffness), D(fastener.damping), D(fastener.loss_factor),
        D(fastener.spacing), D(fastener.baseplate_mass),
        D(fastener.lower_stiffness), D(fastener.lower_damping),
        D(fastener.lower_loss_factor),
        N(slab.model), D(slab.f_max), D(slab.length), D(slab.gap),
        N(slab.fasteners), D(slab.first_fastener), D(slab.damping_ratio),
        D(slab.shear_coefficient), N(slab.basis_order), N(slab.beam_elements),
        LAYER(slab), LAYER(filling), LAYER(baseplate), S(slab.modes_file),
        D(isolating_layer.loss_factor),
        N(vehicle.model), N(vehicle.n_cars), D(vehicle.wheel_x),
        D(vehicle.speed), D(vehicle.carbody_mass),
        D(vehicle.carbody_pitch_inertia), D(vehicle.bogie_mass),
        D(vehicle.bogie_pitch_inertia), D(vehicle.wheelset_mass),
        D(vehicle.primary_stiffness), D(vehicle.primary_damping),
        D(vehicle.secondary_stiffness), D(vehicle.secondary_damping),
        D(vehicle.wheelbase), D(vehicle.bogie_distance), D(vehicle.car_gap),
        D(vehicle.wheel_radius),
        N(contact.filter), D(contact.stiffness),
        S(roughness.type), D(roughness.sato_a), S(roughness.file),
        D(solver.fmin), D(solver.fmax), D(solver.df), N(solver.points),
        N(solver.log_spacing), N(solver.harmonics), N(solver.n_units),
    };
    st_case ref;
    st_case_reference(&ref);
    for (size_t i = 0; i < sizeof f / sizeof f[0]; i++) {
        st_case c;
        if (!load_ok(f[i].file, f[i].file, NULL, 0, &c))
            continue;
        size_t n = sizeof fld / sizeof fld[0], bad = 0;
        for (size_t j = 0; j < n; j++) {
            const char *a = (const char *)&c + fld[j].off;
            const char *r = (const char *)&ref + fld[j].off;
            int same;
            if (fld[j].type == 0) {
                double x, y;
                memcpy(&x, a, sizeof x);
                memcpy(&y, r, sizeof y);
                same = x == y;
                if (!same)
                    st_test_note("%s: %s = %.17g, reference %.17g", f[i].file,
                                 fld[j].name, x, y);
            } else if (fld[j].type == 1) {
                int x, y;
                memcpy(&x, a, sizeof x);
                memcpy(&y, r, sizeof y);
                same = x == y;
                if (!same)
                    st_test_note("%s: %s = %d, reference %d", f[i].file,
                                 fld[j].name, x, y);
            } else {
                same = !strcmp(a, r);
                if (!same)
                    st_test_note("%s: %s = '%s', reference '%s'", f[i].file,
                                 fld[j].name, a, r);
            }
            bad += !same;
        }
        st_test_true(bad == 0, "%s: %zu of %zu fields equal to "
                     "st_case_reference() exactly", f[i].file, n - bad, n);
        st_test_abs(c.isolating_layer.k, f[i].k_g, 0.0, "%s: isolating_layer.k",
                    f[i].file);
        char name[64];
        snprintf(name, sizeof name, "%.*s", (int)(strlen(f[i].file) - 10),
                 f[i].file + 6);
        st_test_true(!strcmp(c.name, name) && !strcmp(c.path, f[i].file),
                     "%s: name '%s' (expected '%s'), path kept", f[i].file,
                     c.name, name);
    }
}

static void test_shipped(void)
{
    st_case c;
    if (load_ok("cases/rigid_support.ini", "cases/rigid_support.ini", NULL, 0,
                &c)) {
        st_test_true(c.slab.model == ST_BED_RIGID, "rigid_support: model rigid");
        st_test_rel(st_case_fastener_x(&c, 4), 2.80, 1e-15,
                    "rigid_support: fastener 4 at x = 2.80 m");
        st_test_rel(c.fastener.stiffness, 30e6, 0, "rigid_support: k_p");
    }
    if (load_ok("cases/double_block.ini", "cases/double_block.ini", NULL, 0,
                &c)) {
        st_test_true(c.slab.fasteners == 10 && c.slab.model == ST_BED_PLATE,
                     "double_block: 10 fastener pairs, plate model");
        st_test_rel(st_case_period(&c), 6.52, 1e-15, "double_block: period");
        st_test_rel(st_case_fastener_x(&c, 9), 6.175, 1e-14,
                    "double_block: last fastener x");
        st_test_rel(c.slab.slab.height + c.slab.filling.height, 0.30, 1e-15,
                    "double_block: layer thickness");
    }
    st_case ref;
    st_error err = {0};
    st_case_reference(&ref);
    st_test_true(st_case_validate(&ref, &err) == ST_OK,
                 "st_case_validate(reference) ok (%s)", err.msg);
    ref.fastener.spacing = 0.0;
    int rc = st_case_validate(&ref, &err);
    st_test_true(rc == ST_EINVAL && !strncmp(err.msg, "reference: ", 11) &&
                 strstr(err.msg, "fastener.spacing"),
                 "st_case_validate(spacing = 0): %d \"%s\"", rc, err.msg);
}

static void test_syntax_and_keys(void)
{
    bad1("unknown section", "END", "[wheelset]", ST_EPARSE, -1,
         "unknown section [wheelset]");
    bad1("unknown key", "[rail]", "masss = 60 kg/m", ST_EPARSE, -1,
         "unknown key 'masss' in section [rail]");
    bad1("duplicated key", "rail.density", "mass = 61 kg/m", ST_EPARSE, -1,
         "duplicated key [rail] mass (first at line 2)");
    bad1("no '='", "rail.mass", "mass 60.64", ST_EPARSE, -1, "syntax error");
    bad1("no ']'", "END", "[solver", ST_EPARSE, -1, "missing ']'");
    bad1("key before any section", "TOP", "mass = 60", ST_EPARSE, 1,
         "before any [section]");
    bad1("indented continuation line", "rail.mass",
         "mass = 60.64 kg/m\n   61", ST_EPARSE, base_line("rail.mass") + 1,
         "indented line after key rail.mass");
    char longline[300];
    memset(longline, 'x', sizeof longline - 1);
    longline[0] = ';';
    longline[sizeof longline - 1] = '\0';
    bad1("over-long line", "[fastener]", longline, ST_EPARSE, -1,
         "line longer than");
    bad1("unknown unit", "fastener.stiffness", "stiffness = 30 MN/mm",
         ST_EPARSE, -1, "unknown unit 'MN/mm' (key fastener.stiffness)");
    bad1("unit of another kind", "fastener.spacing", "spacing = 30 MN/m",
         ST_EPARSE, -1, "unit 'MN/m' is not a length (key fastener.spacing)");
    bad1("non-numeric", "rail.mass", "mass = heavy", ST_EPARSE, -1,
         "'heavy' is not a number (key rail.mass)");
    bad1("trailing junk", "fastener.stiffness", "stiffness = 30 MN/m x",
         ST_EPARSE, -1, "unexpected text 'x' after the value (key "
         "fastener.stiffness)");
    bad1("NaN", "rail.youngs_modulus", "youngs_modulus = nan", ST_EPARSE, -1,
         "not a finite number");
    bad1("inf", "rail.youngs_modulus", "youngs_modulus = inf GPa", ST_EPARSE,
         -1, "not a finite number");
    bad1("not an integer", "slab.fasteners", "fasteners = 9.5", ST_EPARSE, -1,
         "'9.5' is not an integer (key slab.fasteners)");
    bad1("bad model name", "slab.model", "model = plat", ST_EPARSE, -1,
         "'plat' is not one of rigid, beam, plate, file (key slab.model)");
    bad1("bad boolean", "[solver]", "log = maybe", ST_EPARSE, -1,
         "(key solver.log)");
    bad1("missing key", "rail.second_moment", NULL, ST_EINVAL, 1,
         "missing key [rail] second_moment");
    bad1("missing bed key", "slab.slab_width", NULL, ST_EINVAL,
         base_line("slab.model") - 1, "missing key [slab] slab_width");

    char path[512];
    int at;
    edit nosec[] = {{"isolating_layer.k", NULL}};
    /* A "[section]" match inserts: delete the header by hand. */
    write_case(path, sizeof path, nosec, 1, &at);
    FILE *f = fopen(path, "r");
    char text[4096] = "", l[256];
    while (f && fgets(l, sizeof l, f))
        if (strcmp(l, "[isolating_layer]\n"))
            strcat(text, l);
    if (f)
        fclose(f);
    f = fopen(path, "w");
    if (f) {
        fputs(text, f);
        fclose(f);
    }
    expect("missing section", path, NULL, 0, ST_EINVAL, 0, NULL,
           "missing key [isolating_layer] k (no [isolating_layer] section)");

    snprintf(path, sizeof path, "%s/empty.ini", tmpdir);
    f = fopen(path, "w");
    if (f)
        fclose(f);
    expect("empty file", path, NULL, 0, ST_EINVAL, 0, NULL,
           "missing key [rail] mass (no [rail] section)");
    snprintf(path, sizeof path, "%s/does_not_exist.ini", tmpdir);
    expect("unreadable file", path, NULL, 0, ST_EIO, 0, NULL,
           "cannot open: No such file or directory");
}

static void test_ranges(void)
{
    bad1("negative mass", "rail.mass", "mass = -60.64 kg/m", ST_EINVAL, -1,
         "out of range: must be > 0 kg/m (key rail.mass)");
    bad1("zero spacing", "fastener.spacing", "spacing = 0 mm", ST_EINVAL, -1,
         "must be > 0 m (key fastener.spacing)");
    bad1("poisson 0.5", "rail.poisson_ratio", "poisson_ratio = 0.5",
         ST_EINVAL, -1, "must be in (-1, 0.5) (key rail.poisson_ratio)");
    bad1("poisson -1", "slab.slab_poisson_ratio", "slab_poisson_ratio = -1",
         ST_EINVAL, -1, "(key slab.slab_poisson_ratio)");
    bad1("negative loss factor", "[fastener]", "loss_factor = -0.1",
         ST_EINVAL, -1, "must be in [0, 1] (key fastener.loss_factor)");
    bad1("rail loss factor 0", "rail.loss_factor", "loss_factor = 0",
         ST_EINVAL, -1, "must be in (0, 1] (key rail.loss_factor)");
    bad1("f_max 0", "[slab]", "f_max = 0 Hz", ST_EINVAL, -1,
         "(key slab.f_max)");
    bad1("fmin 0", "solver.fmin", "fmin = 0", ST_EINVAL, -1,
         "(key solver.fmin)");
    bad1("basis_order 1", "[slab]", "basis_order = 1", ST_EINVAL, -1,
         "must be in [2, 30] (key slab.basis_order)");
    bad1("basis_order 31", "[slab]", "basis_order = 31", ST_EINVAL, -1,
         "(key slab.basis_order)");
    bad1("zero fasteners", "slab.fasteners", "fasteners = 0", ST_EINVAL, -1,
         "(key slab.fasteners)");
    bad1("negative gap", "slab.gap", "gap = -1 mm", ST_EINVAL, -1,
         "must be >= 0 m (key slab.gap)");
    bad1("speed 300 without km/h", "END", "[vehicle]\nspeed = 300",
         ST_EINVAL, (int)N_BASE + 2, "(key vehicle.speed)");
    bad1("negative k_g", "isolating_layer.k", "k = -5 MPa/m", ST_EINVAL, -1,
         "(key isolating_layer.k)");
    /* values that parse but cannot be physical (issue 15): the bound of
     * the unit kind applies to keys without an upper bound of their own */
    bad1("modulus 1e308", "rail.youngs_modulus", "youngs_modulus = 1e308",
         ST_EINVAL, -1, "must be in (0, 1e+13] Pa (key rail.youngs_modulus)");
    bad1("fastener stiffness 1e308", "fastener.stiffness",
         "stiffness = 1e308", ST_EINVAL, -1,
         "must be in (0, 1e+13] N/m (key fastener.stiffness)");
    bad1("slab f_max 1e9", "[slab]", "f_max = 1e9", ST_EINVAL, -1,
         "must be in (0, 100000] Hz (key slab.f_max)");
    bad1("first fastener -1e308", "slab.first_fastener",
         "first_fastener = -1e308", ST_EINVAL, -1,
         "must be in [-10000, 10000] m (key slab.first_fastener)");
    bad1("hexadecimal float", "fastener.stiffness", "stiffness = 0x1p25",
         ST_EPARSE, -1, "hexadecimal numbers are not accepted");
    bad1("hexadecimal with a unit", "fastener.stiffness",
         "stiffness = 0x10 MN/m", ST_EPARSE, -1,
         "hexadecimal numbers are not accepted");
    const char *sets[] = {"fastener.stiffness=1e308"};
    char path[512];
    int at;
    write_case(path, sizeof path, NULL, 0, &at);
    expect("--set fastener.stiffness=1e308", path, sets, 1, ST_EINVAL, 0,
           "--set fastener.stiffness=1e308: ", "out of range");
}

/* Bytes a text reader must not take at face value: a NUL inside a line,
 * a line far over the limit (reported without holding it in memory), a
 * read error (a folder), each an error with its place. */
static void test_hostile_bytes(void)
{
    char path[512], bad[600];
    int at;
    write_case(path, sizeof path, NULL, 0, &at);
    snprintf(bad, sizeof bad, "%s/nul.ini", tmpdir);
    FILE *in = fopen(path, "r"), *out = fopen(bad, "w");
    int line = 0, ch, nul_line = base_line("rail.mass");
    if (!in || !out) {
        st_test_true(0, "cannot write %s", bad);
        if (in)
            fclose(in);
        if (out)
            fclose(out);
        return;
    }
    /* "mass = 60\0.64 kg/m": without the check the value would read 60 */
    while ((ch = getc(in)) != EOF) {
        putc(ch, out);
        if (ch == '\n' && ++line == nul_line - 1) {
            fputs("mass = 60", out);
            putc('\0', out);
            while ((ch = getc(in)) != EOF && ch != '\n')
                ;
            fputs(".64 kg/m\n", out);
            line++;
        }
    }
    fclose(in);
    fclose(out);
    expect("NUL byte inside a line", bad, NULL, 0, ST_EPARSE, nul_line, NULL,
           "NUL byte in the line");
    remove(bad);
    /* a 20 MB line: refused at its line, the process grows by far less */
    snprintf(bad, sizeof bad, "%s/long.ini", tmpdir);
    out = fopen(bad, "w");
    if (out) {
        fputs("; a long line\n", out);
        for (int i = 0; i < 20 * 1024 * 1024; i++)
            putc('a', out);
        fputs("\n[rail]\n", out);
        fclose(out);
        struct rusage ru0, ru1;
        getrusage(RUSAGE_SELF, &ru0);
        expect("20 MB line", bad, NULL, 0, ST_EPARSE, 2, NULL,
               "line longer than");
        getrusage(RUSAGE_SELF, &ru1);
        st_test_le((double)(ru1.ru_maxrss - ru0.ru_maxrss), 4096.0,
                   "growth of the peak resident size reading the 20 MB line "
                   "(KB)");
        remove(bad);
    }
    expect("a folder as the case", tmpdir, NULL, 0, ST_EIO, 1, NULL,
           "cannot read: Is a directory");
}

static void test_cross_keys(void)
{
    char path[512];
    int at;
    bad1("first fastener before the slab", "slab.first_fastener",
         "first_fastener = -0.1 m", ST_EINVAL, -1,
         "fasteners outside the slab");
    bad1("last fastener beyond the slab", "slab.length", "length = 5.3 m",
         ST_EINVAL, base_line("slab.fasteners"), "fasteners outside the slab");
    bad1("spacing too long", "fastener.spacing", "spacing = 0.7 m", ST_EINVAL,
         base_line("slab.fasteners"), "lies beyond slab.length = 5.6 m");
    edit joint[] = {{"slab.gap", "gap = 0"}, {"slab.first_fastener",
                    "first_fastener = 0"}, {"fastener.spacing", "spacing = 0.7"}};
    write_case(path, sizeof path, joint, 3, &at);
    expect("zero joint span", path, NULL, 0, ST_EINVAL, at, NULL,
           "joint span");
    bad1("rails outside the plate", "slab.slab_width", "slab_width = 1.4 m",
         ST_EINVAL, -1, "outside the plate's half-width");
    edit beam[] = {{"slab.slab_width", "slab_width = 1.4 m"},
                   {"slab.model", "model = beam"}};
    write_case(path, sizeof path, beam, 2, &at);
    st_case c;
    load_ok("narrow beam (rails off the width allowed)", path, NULL, 0, &c);
    bad1("file model without modes_file", "slab.model", "model = file",
         ST_EINVAL, -1, "needs [slab] modes_file");
    bad1("unknown roughness", "END", "[roughness]\ntype = sato+german_hi",
         ST_EINVAL, (int)N_BASE + 2, "'german_hi'");
    bad1("roughness file missing", "END", "[roughness]\ntype = sato+file",
         ST_EINVAL, (int)N_BASE + 2, "needs [roughness] file");
    bad1("baseplate mass without lower pad", "[fastener]",
         "baseplate_mass = 5 kg", ST_EINVAL, -1, "lower_stiffness");
    bad1("fmax <= fmin", "solver.fmax", "fmax = 0.5 Hz", ST_EINVAL, -1,
         "must be > solver.fmin");
    bad1("one point", "[solver]", "points = 1", ST_EINVAL, -1,
         "solver.points = 1");
    bad1("log without points", "[solver]", "log = true", ST_EINVAL, -1,
         "needs solver.points > 0");
    bad1("bogies overlap", "END", "[vehicle]\nbogie_distance = 2 m",
         ST_EINVAL, (int)N_BASE + 2, "must exceed vehicle.wheelbase");

    edit good[] = {{"END", "[roughness]\ntype = sato+china_hsr\n"
                           "[solver]\npoints = 200\nlog = true"},
                   {"slab.model", "model = file\nmodes_file = modes.csv"}};
    write_case(path, sizeof path, good, 2, &at);
    if (load_ok("file model, combined roughness, log points", path, NULL, 0,
                &c)) {
        char want[600];
        snprintf(want, sizeof want, "%s/modes.csv", tmpdir);
        st_test_true(!strcmp(c.slab.modes_file, want),
                     "modes_file '%s' relative to the case file ('%s')",
                     c.slab.modes_file, want);
        st_test_true(c.solver.log_spacing == 1 && c.solver.points == 200 &&
                     !strcmp(c.roughness.type, "sato+china_hsr"),
                     "log = true -> log_spacing 1, points 200");
    }
    edit rigid[] = {{"slab.model", "model = rigid"}, {"isolating_layer.k", NULL},
                    {"slab.slab_width", NULL}, {"slab.filling_height", NULL}};
    write_case(path, sizeof path, rigid, 4, &at);
    load_ok("rigid model without bed keys", path, NULL, 0, &c);
}

static void test_sets(void)
{
    char path[512];
    int at;
    st_case c;
    edit none[] = {{"TOP", "; the base case"}};
    write_case(path, sizeof path, none, 1, &at);
    const char *ok[] = {"isolating_layer.k=60MPa/m", "vehicle.speed=300 km/h",
                        "fastener.spacing = 630 mm", "fastener.stiffness=1 MN/m",
                        "fastener.stiffness=30 MN/m", "slab.modes_file=m.csv"};
    if (load_ok("--set overrides", path, ok, 6, &c)) {
        st_test_abs(c.isolating_layer.k, 6e7, 0, "--set isolating_layer.k=60MPa/m");
        st_test_rel(c.vehicle.speed, 83.333333333333333, 1e-15,
                    "--set vehicle.speed=300 km/h");
        st_test_abs(c.fastener.spacing, 0.63, 0, "--set fastener.spacing = 630 mm");
        st_test_abs(c.fastener.stiffness, 3e7, 0, "the later --set wins");
        st_test_true(!strcmp(c.slab.modes_file, "m.csv"),
                     "--set path kept relative to the current directory");
    }
    const char *rig[] = {"slab.model=rigid"};
    if (load_ok("--set slab.model=rigid", path, rig, 1, &c))
        st_test_true(c.slab.model == ST_BED_RIGID, "--set slab.model=rigid");
    edit miss[] = {{"rail.second_moment", NULL}};
    write_case(path, sizeof path, miss, 1, &at);
    const char *fill[] = {"rail.second_moment=3217 cm^4"};
    if (load_ok("--set gives a missing key", path, fill, 1, &c))
        st_test_abs(c.rail.second_moment, 3.217e-5, 0, "rail.second_moment");

    write_case(path, sizeof path, none, 1, &at);
    static const struct {
        const char *set, *needle;
        int code;
    } b[] = {
        {"rail.mass", "expected section.key=value", ST_EPARSE},
        {"mass=3", "expected section.key=value", ST_EPARSE},
        {"wheel.mass=3", "unknown section [wheel]", ST_EPARSE},
        {"rail.masss=3", "unknown key 'masss' in section [rail]", ST_EPARSE},
        {"rail.mass=abc", "'abc' is not a number (key rail.mass)", ST_EPARSE},
        {"fastener.spacing=30MN/m", "unit 'MN/m' is not a length", ST_EPARSE},
        {"rail.mass=-1", "out of range", ST_EINVAL},
        {"slab.length=5.0", "fasteners outside the slab", ST_EINVAL},
        {"slab.slab_width=1 m", "outside the plate's half-width", ST_EINVAL},
    };
    for (size_t i = 0; i < sizeof b / sizeof b[0]; i++) {
        const char *sets[] = {"solver.df=2 Hz", b[i].set};
        char pre[128], what[160];
        snprintf(pre, sizeof pre, "--set %s: ", b[i].set);
        snprintf(what, sizeof what, "--set %s", b[i].set);
        expect(what, path, sets, 2, b[i].code, 0, pre, b[i].needle);
    }
}

/* st_case_freq_grid against the grids written out by hand: a df grid
 * (fmin + i df, the last point the largest not above fmax), a linear and
 * a log points grid (ends exactly fmin and fmax, a constant step or
 * ratio), and an empty grid refused. */
static void test_freq_grid(void)
{
    st_case c;
    st_case_reference(&c);
    c.solver.points = 0;
    c.solver.fmin = 2.0;
    c.solver.fmax = 10.3;
    c.solver.df = 0.5;
    double *f = NULL;
    size_t n = 0;
    st_error e;
    int rc = st_case_freq_grid(&c, &f, &n, &e);
    double worst = 0.0;
    for (size_t i = 0; rc == ST_OK && i < n; i++)
        worst = fmax(worst, fabs(f[i] - (2.0 + 0.5 * (double)i)));
    st_test_true(rc == ST_OK && n == 17 && worst == 0.0,
                 "df grid 2..10.3 Hz every 0.5 Hz: %zu points (17), last %g "
                 "(10), worst |f_i - (2 + 0.5 i)| = %g", n, n ? f[n - 1] : 0.0,
                 worst);
    free(f);
    c.solver.points = 40;
    c.solver.fmax = 2000.0;
    for (int lg = 0; lg <= 1; lg++) {
        c.solver.log_spacing = lg;
        rc = st_case_freq_grid(&c, &f, &n, &e);
        worst = 0.0;
        for (size_t i = 1; rc == ST_OK && i < n; i++) {
            double step = lg ? log(f[i] / f[i - 1]) - log(1000.0) / 39.0
                             : (f[i] - f[i - 1]) - 1998.0 / 39.0;
            worst = fmax(worst, fabs(step));
        }
        st_test_true(rc == ST_OK && n == 40 && f[0] == 2.0 && f[39] == 2000.0 &&
                     worst < 1e-12, "%s grid of 40 points 2..2000 Hz: ends "
                     "%g, %g; worst step error %.2g", lg ? "log" : "linear",
                     n ? f[0] : 0.0, n ? f[n - 1] : 0.0, worst);
        free(f);
    }
    c.solver.points = 0;
    c.solver.fmax = 1.0;
    rc = st_case_freq_grid(&c, &f, &n, &e);
    st_test_true(rc == ST_EINVAL && !f && n == 0, "fmax < fmin: refused (%s)",
                 rc ? e.msg : "accepted");
}

int main(void)
{
    snprintf(tmpdir, sizeof tmpdir, "/tmp/st_test_case_XXXXXX");
    if (!mkdtemp(tmpdir)) {
        st_test_true(0, "mkdtemp %s", tmpdir);
        return st_test_summary();
    }
    test_units();
    test_reference_files();
    test_shipped();
    test_syntax_and_keys();
    test_ranges();
    test_cross_keys();
    test_sets();
    test_hostile_bytes();
    test_freq_grid();
    char path[600];
    for (int i = 1; i <= n_files; i++) {
        snprintf(path, sizeof path, "%s/case%02d.ini", tmpdir, i);
        remove(path);
    }
    snprintf(path, sizeof path, "%s/empty.ini", tmpdir);
    remove(path);
    rmdir(tmpdir);
    return st_test_summary();
}
