/* src/api/case_get.c — read one key of a loaded case by its case-file
 * name, for callers that do not compile against st_case (FFI, scripts):
 * the key tables of the case reader say where the value lives and what
 * it is, so every key the reader knows can be read back. */
#include <stdio.h>
#include <string.h>

#include "../case/case_impl.h"

int st_case_get_number(const st_case *c, const char *name, double *value,
                       st_error *err)
{
    const st_case_key *key;
    int rc = st_case_key_by_name(name, &key, err);
    if (rc != ST_OK)
        return rc;
    const char *p = (const char *)c + key->offset;
    if (st_case_key_is_auto(c, key))
        ST_ERROR(err, ST_EINVAL, "%s: automatic (not set in the case): the "
                 "moving formulation chooses it per run from its band "
                 "(st_moving_choose, docs/MOVING.md); st_case_get_text "
                 "gives \"auto\"", name);
    switch (key->kind) {
    case ST_KIND_STRING:
    case ST_KIND_PATH:
        ST_ERROR(err, ST_EINVAL, "%s: a text key (st_case_get_text)", name);
    case ST_KIND_INT:
    case ST_KIND_BOOL:
    case ST_KIND_ENUM: {
        int v;
        memcpy(&v, p, sizeof v);
        *value = v;
        return ST_OK;
    }
    default:
        memcpy(value, p, sizeof *value);
        return ST_OK;
    }
}

int st_case_get_text(const st_case *c, const char *name, char *buf,
                     size_t size, st_error *err)
{
    const st_case_key *key;
    int rc = st_case_key_by_name(name, &key, err);
    if (rc != ST_OK)
        return rc;
    const char *p = (const char *)c + key->offset;
    int n;
    if (st_case_key_is_auto(c, key)) {
        n = snprintf(buf, size, "auto");
    } else if (key->kind == ST_KIND_STRING || key->kind == ST_KIND_PATH) {
        n = snprintf(buf, size, "%s", p);
    } else if (key->kind == ST_KIND_ENUM) {
        int v, count = 0;
        memcpy(&v, p, sizeof v);
        while (key->names[count])
            count++;
        if (v < 0 || v >= count) /* a hand-built case: not a name */
            ST_ERROR(err, ST_EINVAL, "%s = %d: not one of the key's %d choices",
                     name, v, count);
        n = snprintf(buf, size, "%s", key->names[v]);
    } else {
        double v;
        if ((rc = st_case_get_number(c, name, &v, err)) != ST_OK)
            return rc;
        n = snprintf(buf, size, "%.17g", v);
    }
    if (n < 0 || (size_t)n >= size)
        ST_ERROR(err, ST_EINVAL, "%s: value longer than the %zu bytes given",
                 name, size);
    return ST_OK;
}
