/* src/case/case_set.c — overrides of a case in memory (no file is read):
 * the designs of a study are a loaded case with some numeric keys set to
 * other values.  The same key tables as the parser (case_parse.c) name the
 * key, give its place in st_case and its range, so a design value is
 * checked exactly as the same value given with --set would be. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "case_impl.h"

int st_case_key_by_name(const char *name, const st_case_key **key,
                        st_error *err)
{
    char sec[64];
    const char *dot = name ? strchr(name, '.') : NULL;
    size_t s, k;
    if (!dot || (size_t)(dot - name) >= sizeof sec || !dot[1])
        ST_ERROR(err, ST_EINVAL, "%s: need SECTION.KEY, e.g. "
                 "isolating_layer.k", name ? name : "(null)");
    memcpy(sec, name, (size_t)(dot - name));
    sec[dot - name] = '\0';
    if (st_case_key_find(sec, dot + 1, &s, &k))
        ST_ERROR(err, ST_EINVAL, "%s: no such case key (docs/CASE_FILES.md)",
                 name);
    *key = &st_case_sections[s].keys[k];
    return ST_OK;
}

int st_case_numeric_key(const char *name, const st_case_key **key,
                        st_error *err)
{
    const st_case_key *kk;
    int rc = st_case_key_by_name(name, &kk, err);
    if (rc != ST_OK)
        return rc;
    if (kk->kind == ST_KIND_STRING || kk->kind == ST_KIND_PATH ||
        kk->kind == ST_KIND_ENUM || kk->kind == ST_KIND_BOOL)
        ST_ERROR(err, ST_EINVAL, "%s: not a numeric key", name);
    if (key)
        *key = kk;
    return ST_OK;
}

int st_case_set_number(st_case *c, const char *name, double v, st_error *err)
{
    const st_case_key *key;
    int rc = st_case_numeric_key(name, &key, err);
    if (rc != ST_OK)
        return rc;
    char why[200];
    if (!isfinite(v))
        ST_ERROR(err, ST_EINVAL, "%s = %g: not a finite number", name, v);
    char *base = (char *)c + key->offset;
    if (key->flags & ST_KEY_AUTO) { /* a value given: no longer automatic */
        int zero = 0;
        memcpy((char *)c + key->auto_offset, &zero, sizeof zero);
    }
    if (key->kind == ST_KIND_INT) {
        if (v != floor(v) || v < key->min || v > key->max)
            ST_ERROR(err, ST_EINVAL, "%s = %g: must be an integer in [%g, %g]",
                     name, v, key->min, key->max);
        int i = (int)v;
        memcpy(base, &i, sizeof i);
        return ST_OK;
    }
    if (st_case_check_range(key, v, why, sizeof why) != ST_OK)
        ST_ERROR(err, ST_EINVAL, "%s = %g%s%s: %s", name, v,
                 *st_case_kind_si(key->kind) ? " " : "",
                 st_case_kind_si(key->kind), why);
    memcpy(base, &v, sizeof v);
    return ST_OK;
}

int st_case_with_number(const st_case *base, const char *name, double v,
                        st_case *out, st_error *err)
{
    *out = *base;
    int rc = st_case_set_number(out, name, v, err);
    return rc != ST_OK ? rc : st_case_validate(out, err);
}
