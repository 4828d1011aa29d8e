/* src/calib/case_update.c — the text of a case file with some keys'
 * values replaced (calibrate -o FILE.ini).  Line-based, so that the
 * comments, the order and the layout of the input survive: on a line
 * "key = value ; comment" of the right section only the value changes
 * (padded to its old width so aligned comments stay aligned).  A key the
 * file does not set is added after the last line of its section, a
 * missing section at the end. */
#include <ctype.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "calib_impl.h"

typedef struct {
    char *s;
    size_t n, cap;
    int oom;
} strbuf;

static void put(strbuf *b, const char *p, size_t n)
{
    if (b->oom)
        return;
    if (b->n + n + 1 > b->cap) {
        size_t cap = 2 * (b->n + n + 1) + 256;
        char *q = realloc(b->s, cap);
        if (!q) {
            b->oom = 1;
            return;
        }
        b->s = q;
        b->cap = cap;
    }
    memcpy(b->s + b->n, p, n);
    b->n += n;
    b->s[b->n] = '\0';
}

static void putf(strbuf *b, const char *fmt, ...) ST_PRINTF(2, 3);
static void putf(strbuf *b, const char *fmt, ...)
{
    char tmp[512];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(tmp, sizeof tmp, fmt, ap);
    va_end(ap);
    if (n > 0)
        put(b, tmp, (size_t)n < sizeof tmp ? (size_t)n : sizeof tmp - 1);
}

/* The value text of key k: SI number and unit, re-read exactly by the
 * case reader, to 1e-9 of the fitted value. */
static void value_text(const st_calib_key *k, double v, char *buf, size_t n)
{
    char why[64];
    const st_case_key *key = st_calib_key_lookup(k->key, why, sizeof why);
    const char *unit = key ? st_case_kind_si(key->kind) : "";
    int digits = 6; /* the shortest that reads back within 1e-9 */
    char num[40];
    for (;; digits++) {
        snprintf(num, sizeof num, "%.*g", digits, v);
        if (digits >= 17 || fabs(strtod(num, NULL) - v) <= 1e-9 * fabs(v))
            break;
    }
    snprintf(buf, n, "%s%s%s", num, *unit ? " " : "", unit);
}

/* Section name of a header line "[name]" into sec; 0 if not a header. */
static int header_of(const char *p, size_t n, char *sec, size_t sn)
{
    size_t a = 0;
    while (a < n && isspace((unsigned char)p[a]))
        a++;
    if (a >= n || p[a] != '[')
        return 0;
    size_t b = a + 1;
    while (b < n && p[b] != ']')
        b++;
    if (b >= n)
        return 0;
    size_t len = b - a - 1;
    while (len && isspace((unsigned char)p[a + 1]))
        a++, len--;
    while (len && isspace((unsigned char)p[a + len]))
        len--;
    snprintf(sec, sn, "%.*s", (int)(len < sn ? len : sn - 1), p + a + 1);
    return 1;
}

/* Index of the key set on line p (section sec), or −1. */
static long key_on_line(const char *p, size_t n, const char *sec,
                        const st_calib_key *keys, size_t nk, size_t *eq)
{
    size_t a = 0;
    while (a < n && isspace((unsigned char)p[a]))
        a++;
    if (a >= n || p[a] == ';' || p[a] == '#')
        return -1;
    const char *e = memchr(p, '=', n);
    if (!e)
        return -1;
    size_t b = (size_t)(e - p);
    *eq = b;
    while (b > a && isspace((unsigned char)p[b - 1]))
        b--;
    char full[160];
    snprintf(full, sizeof full, "%s.%.*s", sec, (int)(b - a), p + a);
    for (size_t k = 0; k < nk; k++)
        if (strcmp(full, keys[k].key) == 0)
            return (long)k;
    return -1;
}

/* "key = value ; comment" with the new value, comment kept. */
static void replace_value(strbuf *o, const char *p, size_t n, size_t eq,
                          const char *val)
{
    size_t v = eq + 1;
    while (v < n && (p[v] == ' ' || p[v] == '\t'))
        v++;
    size_t c = v; /* an inline comment starts at ; or # after a blank */
    while (c < n && !((p[c] == ';' || p[c] == '#') &&
                      (c == v || isspace((unsigned char)p[c - 1]))))
        c++;
    size_t vend = c;
    while (vend > v && isspace((unsigned char)p[vend - 1]))
        vend--;
    put(o, p, eq + 1);
    putf(o, " %s", val);
    if (c < n) {
        size_t old = c - v, now = strlen(val) + 1; /* width up to the comment */
        size_t pad = old + (v - eq - 1) > now ? old + (v - eq - 1) - now : 1;
        for (size_t i = 0; i < pad; i++)
            put(o, " ", 1);
        put(o, p + c, n - c);
    }
}

int st_case_text_update(const char *text, size_t len,
                        const st_calib_key *keys, const double *values,
                        size_t nk, char **out, st_error *err)
{
    *out = NULL;
    strbuf o = {NULL, 0, 0, 0};
    char *done = calloc(nk ? nk : 1, 1);
    long *insert_after = malloc((nk ? nk : 1) * sizeof *insert_after);
    if (!done || !insert_after) {
        free(done);
        free(insert_after);
        ST_ERROR(err, ST_ENOMEM, "case update: out of memory");
    }
    /* first pass: where each missing key would go (last content line of
     * its section) */
    for (size_t k = 0; k < nk; k++)
        insert_after[k] = -1;
    char sec[64] = "";
    long line = 0;
    for (size_t a = 0; a < len; line++) {
        const char *p = text + a, *nl = memchr(p, '\n', len - a);
        size_t n = nl ? (size_t)(nl - p) : len - a, eq, b = 0;
        a += n + (nl != NULL);
        if (header_of(p, n, sec, sizeof sec))
            ;
        else {
            long k = key_on_line(p, n, sec, keys, nk, &eq);
            if (k >= 0)
                done[k] = 1;
        }
        while (b < n && isspace((unsigned char)p[b]))
            b++;
        for (size_t k = 0; k < nk && b < n; k++) {
            size_t sl = strlen(sec);
            if (!strncmp(keys[k].key, sec, sl) && keys[k].key[sl] == '.')
                insert_after[k] = line;
        }
    }
    putf(&o, "; updated by slabtrack calibrate:");
    for (size_t k = 0; k < nk; k++) {
        char v[96];
        value_text(&keys[k], values[k], v, sizeof v);
        putf(&o, "%s %s = %s", k ? "," : "", keys[k].key, v);
    }
    put(&o, "\n", 1);
    sec[0] = '\0';
    line = 0;
    for (size_t a = 0; a < len; line++) {
        const char *p = text + a, *nl = memchr(p, '\n', len - a);
        size_t n = nl ? (size_t)(nl - p) : len - a, eq;
        a += n + (nl != NULL);
        long k = -1;
        if (!header_of(p, n, sec, sizeof sec))
            k = key_on_line(p, n, sec, keys, nk, &eq);
        if (k >= 0) {
            char v[96];
            value_text(&keys[k], values[k], v, sizeof v);
            replace_value(&o, p, n, eq, v);
        } else {
            put(&o, p, n);
        }
        put(&o, "\n", 1);
        for (size_t j = 0; j < nk; j++)
            if (!done[j] && insert_after[j] == line) {
                char v[96];
                value_text(&keys[j], values[j], v, sizeof v);
                const char *dot = strchr(keys[j].key, '.');
                putf(&o, "%s = %s ; fitted by slabtrack calibrate\n", dot + 1, v);
                done[j] = 1;
            }
    }
    for (size_t j = 0; j < nk; j++)
        if (!done[j]) { /* the section is not in the file */
            char v[96];
            value_text(&keys[j], values[j], v, sizeof v);
            const char *dot = strchr(keys[j].key, '.');
            putf(&o, "\n[%.*s]\n%s = %s ; fitted by slabtrack calibrate\n",
                 (int)(dot - keys[j].key), keys[j].key, dot + 1, v);
            /* later keys of the same section go here too */
            for (size_t l = j + 1; l < nk; l++)
                if (!done[l] && !strncmp(keys[l].key, keys[j].key,
                                         (size_t)(dot - keys[j].key) + 1)) {
                    value_text(&keys[l], values[l], v, sizeof v);
                    putf(&o, "%s = %s ; fitted by slabtrack calibrate\n",
                         strchr(keys[l].key, '.') + 1, v);
                    done[l] = 1;
                }
            done[j] = 1;
        }
    free(done);
    free(insert_after);
    if (o.oom) {
        free(o.s);
        ST_ERROR(err, ST_ENOMEM, "case update: out of memory");
    }
    *out = o.s;
    return ST_OK;
}
