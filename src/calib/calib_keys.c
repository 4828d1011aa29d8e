/* src/calib/calib_keys.c — the keys a calibration fits: "section.key" of
 * the case tables, stored as a double, with bounds. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "calib_impl.h"

const st_case_key *st_calib_key_lookup(const char *name, char *why, size_t n)
{
    char sec[64];
    const char *dot = strchr(name, '.');
    size_t s, k;
    if (!dot || (size_t)(dot - name) >= sizeof sec) {
        snprintf(why, n, "'%.96s' is not SECTION.KEY", name);
        return NULL;
    }
    memcpy(sec, name, (size_t)(dot - name));
    sec[dot - name] = '\0';
    if (st_case_key_find(sec, dot + 1, &s, &k)) {
        snprintf(why, n, "no case key '%.96s' (docs/CASE_FILES.md)", name);
        return NULL;
    }
    const st_case_key *key = &st_case_sections[s].keys[k];
    if (key->kind == ST_KIND_STRING || key->kind == ST_KIND_PATH ||
        key->kind == ST_KIND_ENUM || key->kind == ST_KIND_BOOL ||
        key->kind == ST_KIND_INT) {
        snprintf(why, n, "'%.96s' is not a continuous numeric key", name);
        return NULL;
    }
    return key;
}

/* A bound: the number with the key's unit suffixes, inside its range. */
static int bound(const char *text, const st_case_key *key, const char *what,
                 double *v, st_error *err)
{
    char why[256];
    if (st_case_parse_number(text, key->kind, v, why, sizeof why))
        ST_ERROR(err, ST_EPARSE, "%s bound '%s': %s", what, text, why);
    if (st_case_check_range(key, *v, why, sizeof why))
        ST_ERROR(err, ST_EINVAL, "%s bound %g %s is %s", what, *v,
                 st_case_kind_si(key->kind), why);
    return ST_OK;
}

int st_calib_key_parse(const char *spec, const st_case *c, st_calib_key *k,
                       st_error *err)
{
    char buf[256], why[256];
    if (strlen(spec) >= sizeof buf)
        ST_ERROR(err, ST_EPARSE, "'%.64s...' is too long", spec);
    snprintf(buf, sizeof buf, "%s", spec);
    char *lo = strchr(buf, ':'), *hi = NULL;
    if (lo) {
        *lo++ = '\0';
        hi = strchr(lo, ':');
        if (!hi)
            ST_ERROR(err, ST_EPARSE, "'%s': bounds are KEY:LO:HI", spec);
        *hi++ = '\0';
        if (strchr(hi, ':'))
            ST_ERROR(err, ST_EPARSE, "'%s': bounds are KEY:LO:HI", spec);
    }
    const st_case_key *key = st_calib_key_lookup(buf, why, sizeof why);
    if (!key)
        ST_ERROR(err, ST_EINVAL, "%s", why);
    size_t len = strlen(buf);
    if (len >= sizeof k->key)
        ST_ERROR(err, ST_EINVAL, "key name '%s' is too long", buf);
    memcpy(k->key, buf, len + 1); /* (snprintf: a false truncation warning
                                   * at -O1, the length being checked) */
    double start = *(const double *)((const char *)c + key->offset);
    if (!(start > 0.0) || !isfinite(start))
        ST_ERROR(err, ST_EINVAL, "%s = %g: a fitted key must start > 0 (the "
                 "fit is in its logarithm)", buf, start);
    if (lo) {
        int rc = bound(lo, key, "lower", &k->lo, err);
        if (!rc)
            rc = bound(hi, key, "upper", &k->hi, err);
        if (rc)
            return rc;
    } else {
        /* a decade either side, inside the key's admissible range */
        k->lo = start / 10.0;
        k->hi = start * 10.0;
        if (st_case_check_range(key, k->lo, why, sizeof why))
            k->lo = 0.5 * (start + key->min);
        if (st_case_check_range(key, k->hi, why, sizeof why))
            k->hi = 0.5 * (start + key->max);
    }
    if (!(k->lo > 0.0) || !(k->lo < start && start < k->hi))
        ST_ERROR(err, ST_EINVAL, "%s: the start value %g %s must lie inside "
                 "the bounds (%g, %g), lower bound > 0", buf, start,
                 st_case_kind_si(key->kind), k->lo, k->hi);
    return ST_OK;
}
