/* src/case/case_units.c — numbers with unit suffixes, and range checks.
 *
 * A value is a number in SI units, or a number followed by a unit suffix,
 * optionally separated by blanks: "30 MN/m", "0.63", "630mm".  Each key has
 * a unit kind and accepts only the suffixes of that kind; a suffix of
 * another kind or an unknown suffix is refused.
 *
 * Exactness: a decimal scale (MN/m = 10^6 N/m, mm = 10^-3 m) is applied by
 * shifting the decimal exponent of the text and converting once with
 * strtod, so "1.1 MN/m" gives exactly the double of 1.1e6 and "630 mm"
 * exactly that of 0.63, as if the SI value had been typed.  Only km/h is
 * not decimal: v / 3.6. */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "case_impl.h"

typedef struct {
    const char *sym;
    st_kind kind;
    int exp10;    /* SI value = number * 10^exp10 ... */
    double div;   /* ... / div (0: no division) */
} st_unit;

static const st_unit units[] = {
    {"GN/m", ST_KIND_STIFFNESS, 9, 0},
    {"MN/m", ST_KIND_STIFFNESS, 6, 0},
    {"kN/m", ST_KIND_STIFFNESS, 3, 0},
    {"N/m", ST_KIND_STIFFNESS, 0, 0},
    {"MN*s/m", ST_KIND_DAMPING, 6, 0},
    {"kN*s/m", ST_KIND_DAMPING, 3, 0},
    {"N*s/m", ST_KIND_DAMPING, 0, 0},
    {"kNs/m", ST_KIND_DAMPING, 3, 0},
    {"Ns/m", ST_KIND_DAMPING, 0, 0},
    {"MPa/m", ST_KIND_AREA_STIFFNESS, 6, 0},
    {"kPa/m", ST_KIND_AREA_STIFFNESS, 3, 0},
    {"Pa/m", ST_KIND_AREA_STIFFNESS, 0, 0},
    {"MN/m^3", ST_KIND_AREA_STIFFNESS, 6, 0},
    {"N/m^3", ST_KIND_AREA_STIFFNESS, 0, 0},
    {"GPa", ST_KIND_MODULUS, 9, 0},
    {"MPa", ST_KIND_MODULUS, 6, 0},
    {"kPa", ST_KIND_MODULUS, 3, 0},
    {"Pa", ST_KIND_MODULUS, 0, 0},
    {"N/mm^2", ST_KIND_MODULUS, 6, 0},
    {"N/m^2", ST_KIND_MODULUS, 0, 0},
    {"km/h", ST_KIND_SPEED, 0, 3.6},
    {"m/s", ST_KIND_SPEED, 0, 0},
    {"m", ST_KIND_LENGTH, 0, 0},
    {"cm", ST_KIND_LENGTH, -2, 0},
    {"mm", ST_KIND_LENGTH, -3, 0},
    {"Hz", ST_KIND_FREQUENCY, 0, 0},
    {"kHz", ST_KIND_FREQUENCY, 3, 0},
    {"kg", ST_KIND_MASS, 0, 0},
    {"t", ST_KIND_MASS, 3, 0},
    {"kg/m", ST_KIND_MASS_LENGTH, 0, 0},
    {"kg/m^3", ST_KIND_DENSITY, 0, 0},
    {"t/m^3", ST_KIND_DENSITY, 3, 0},
    {"m^4", ST_KIND_MOMENT2, 0, 0},
    {"cm^4", ST_KIND_MOMENT2, -8, 0},
    {"mm^4", ST_KIND_MOMENT2, -12, 0},
    {"kg*m^2", ST_KIND_INERTIA, 0, 0},
    {"t*m^2", ST_KIND_INERTIA, 3, 0},
};

static const struct {
    const char *si, *phrase;
} kinds[] = {
    [ST_KIND_NONE] = {"", "dimensionless"},
    [ST_KIND_STIFFNESS] = {"N/m", "a stiffness"},
    [ST_KIND_DAMPING] = {"N*s/m", "a damping"},
    [ST_KIND_AREA_STIFFNESS] = {"Pa/m", "a stiffness per area"},
    [ST_KIND_MODULUS] = {"Pa", "a modulus"},
    [ST_KIND_SPEED] = {"m/s", "a speed"},
    [ST_KIND_LENGTH] = {"m", "a length"},
    [ST_KIND_FREQUENCY] = {"Hz", "a frequency"},
    [ST_KIND_MASS] = {"kg", "a mass"},
    [ST_KIND_MASS_LENGTH] = {"kg/m", "a mass per length"},
    [ST_KIND_DENSITY] = {"kg/m^3", "a density"},
    [ST_KIND_MOMENT2] = {"m^4", "a second moment of area"},
    [ST_KIND_INERTIA] = {"kg*m^2", "a moment of inertia"},
    [ST_KIND_INT] = {"", "an integer"},
    [ST_KIND_BOOL] = {"", "a boolean"},
    [ST_KIND_ENUM] = {"", "a name"},
    [ST_KIND_STRING] = {"", "a text"},
    [ST_KIND_PATH] = {"", "a path"},
};

const char *st_case_kind_si(st_kind kind)
{
    return kinds[kind].si;
}

const char *st_case_kind_phrase(st_kind kind)
{
    return kinds[kind].phrase;
}

static const st_unit *find_unit(const char *sym, size_t len)
{
    for (size_t i = 0; i < sizeof units / sizeof units[0]; i++)
        if (strlen(units[i].sym) == len && !strncmp(units[i].sym, sym, len))
            return &units[i];
    return NULL;
}

/* The number text s[0..len-1] times 10^p, converted once by strtod (see
 * the file comment); hexadecimal text is refused before. */
static double shift_decimal(const char *s, size_t len, int p)
{
    char buf[160];
    if (p == 0)
        return strtod(s, NULL);
    if (len > 100)
        return strtod(s, NULL) * pow(10.0, p);
    size_t mlen = len;
    long e = 0;
    for (size_t i = 0; i < len; i++)
        if (s[i] == 'e' || s[i] == 'E') {
            mlen = i;
            e = strtol(s + i + 1, NULL, 10);
            break;
        }
    snprintf(buf, sizeof buf, "%.*se%ld", (int)mlen, s, e + p);
    return strtod(buf, NULL);
}

int st_case_parse_number(const char *text, st_kind kind, double *out,
                         char *why, size_t n)
{
    const char *s = text;
    while (isspace((unsigned char)*s))
        s++;
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s) {
        snprintf(why, n, "'%s' is not a number", text);
        return ST_EPARSE;
    }
    /* strtod also reads C99 hexadecimal floats ("0x1p3"): not a way to
     * write a track parameter, and "0x10" would silently mean 16 */
    for (const char *q = s; q < end; q++)
        if (*q == 'x' || *q == 'X') {
            snprintf(why, n, "'%.*s': hexadecimal numbers are not accepted "
                     "(write the value in decimal)", (int)(end - s), s);
            return ST_EPARSE;
        }
    if (errno == ERANGE || !isfinite(v)) {
        snprintf(why, n, "'%.*s' is not a finite number in the range of a "
                 "double", (int)(end - s), s);
        return ST_EPARSE;
    }
    size_t nlen = (size_t)(end - s);
    const char *u = end;
    while (isspace((unsigned char)*u))
        u++;
    if (*u == '\0') {
        *out = v;
        return ST_OK;
    }
    size_t ulen = 0;
    while (u[ulen] && !isspace((unsigned char)u[ulen]))
        ulen++;
    const char *rest = u + ulen;
    while (isspace((unsigned char)*rest))
        rest++;
    const st_unit *unit = find_unit(u, ulen);
    if (*rest || (!unit && (isdigit((unsigned char)*u) ||
                            strchr("+-.,", *u)))) {
        const char *junk = *rest && unit ? rest : u;
        snprintf(why, n, "unexpected text '%s' after the value", junk);
        return ST_EPARSE;
    }
    if (!unit) {
        snprintf(why, n, "unknown unit '%s'", u);
        return ST_EPARSE;
    }
    if (unit->kind != kind) {
        snprintf(why, n, "unit '%s' is not %s", unit->sym,
                 kind == ST_KIND_NONE ? "allowed for a dimensionless value"
                                      : st_case_kind_phrase(kind));
        return ST_EPARSE;
    }
    v = shift_decimal(s, nlen, unit->exp10);
    if (unit->div != 0.0)
        v /= unit->div;
    if (!isfinite(v) || (v != 0.0 && fabs(v) < 1e-300)) {
        snprintf(why, n, "'%s' is not a finite number in the range of a "
                 "double", text);
        return ST_EPARSE;
    }
    *out = v;
    return ST_OK;
}

/* The largest magnitude a value of each unit kind may have when its key
 * declares no bound of its own: generous for any track (a diamond's
 * modulus is 1.2e12 Pa, a rigid fastener 1e10 N/m, osmium 22600 kg/m^3),
 * so that 1e308 for a modulus is an input error with its file:line and
 * not an overflow deep in the numerics. */
static double kind_bound(st_kind kind)
{
    switch (kind) {
    case ST_KIND_STIFFNESS: return 1e13;       /* N/m */
    case ST_KIND_DAMPING: return 1e10;         /* N s/m */
    case ST_KIND_AREA_STIFFNESS: return 1e14;  /* Pa/m */
    case ST_KIND_MODULUS: return 1e13;         /* Pa */
    case ST_KIND_SPEED: return 1e3;            /* m/s */
    case ST_KIND_LENGTH: return 1e4;           /* m */
    case ST_KIND_FREQUENCY: return 1e5;        /* Hz */
    case ST_KIND_MASS: return 1e8;             /* kg */
    case ST_KIND_MASS_LENGTH: return 1e5;      /* kg/m */
    case ST_KIND_DENSITY: return 1e5;          /* kg/m^3 */
    case ST_KIND_MOMENT2: return 1e2;          /* m^4 */
    case ST_KIND_INERTIA: return 1e10;         /* kg m^2 */
    case ST_KIND_NONE: return 1e6;             /* dimensionless */
    default: return HUGE_VAL;
    }
}

int st_case_check_range(const st_case_key *key, double v, char *why,
                        size_t n)
{
    if ((key->flags & ST_KEY_ZERO_OK) && v == 0.0)
        return ST_OK;
    int lo_open = (key->flags & ST_KEY_MIN_OPEN) != 0;
    int hi_open = (key->flags & ST_KEY_MAX_OPEN) != 0;
    double lo = key->min, hi = key->max;
    int in_key = isfinite(v) &&
                 (!isfinite(lo) || (lo_open ? v > lo : v >= lo)) &&
                 (!isfinite(hi) || (hi_open ? v < hi : v <= hi));
    if (in_key) {
        /* within the key's own range: the kind's bound, closed, applies
         * where the key has none (the message then gives both) */
        double bound = kind_bound(key->kind);
        if (!isfinite(lo))
            lo = -bound, lo_open = 0;
        if (!isfinite(hi))
            hi = bound, hi_open = 0;
    }
    int has_lo = isfinite(lo), has_hi = isfinite(hi);
    int ok = isfinite(v);
    if (has_lo)
        ok = ok && (lo_open ? v > lo : v >= lo);
    if (has_hi)
        ok = ok && (hi_open ? v < hi : v <= hi);
    if (ok)
        return ST_OK;
    const char *si = st_case_kind_si(key->kind);
    const char *sp = *si ? " " : "";
    if (has_lo && has_hi)
        snprintf(why, n, "out of range: must be in %c%g, %g%c%s%s",
                 lo_open ? '(' : '[', lo, hi, hi_open ? ')' : ']', sp, si);
    else if (has_lo)
        snprintf(why, n, "out of range: must be %s %g%s%s",
                 lo_open ? ">" : ">=", lo, sp, si);
    else if (has_hi)
        snprintf(why, n, "out of range: must be %s %g%s%s",
                 hi_open ? "<" : "<=", hi, sp, si);
    else
        snprintf(why, n, "not a finite number");
    return ST_EINVAL;
}
