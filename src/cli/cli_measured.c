/* src/cli/cli_measured.c — the measured data files of `slab-modes --at`
 * and `calibrate`: read whole, handed to the library's readers (which
 * give the "file:line: ..." messages). */
#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

#define MAX_MEASURED_BYTES (64u << 20) /* a larger file is not a test record */

static int read_text(const char *opt, const char *path, char **buf,
                     size_t *len)
{
    FILE *fp = fopen(path, "rb");
    *buf = NULL;
    *len = 0;
    if (!fp)
        return cli_fail("%s %s: cannot open: %s", opt, path, strerror(errno));
    size_t cap = 0;
    char chunk[65536];
    size_t n;
    int rc = 0;
    while (!rc && (n = fread(chunk, 1, sizeof chunk, fp)) > 0) {
        if (*len + n > MAX_MEASURED_BYTES) {
            rc = cli_fail("%s %s: larger than %u MB", opt, path,
                          MAX_MEASURED_BYTES >> 20);
            break;
        }
        if (*len + n > cap) {
            cap = 2 * (*len + n);
            char *p = realloc(*buf, cap);
            if (!p) {
                rc = cli_fail("%s %s: out of memory", opt, path);
                break;
            }
            *buf = p;
        }
        memcpy(*buf + *len, chunk, n);
        *len += n;
    }
    if (!rc && ferror(fp))
        rc = cli_fail("%s %s: read error", opt, path);
    fclose(fp);
    if (rc) {
        free(*buf);
        *buf = NULL;
    }
    return rc;
}

int cli_load_sensors(const char *opt, const char *path, const st_case *c,
                     st_sensors **out)
{
    char *buf;
    size_t len;
    st_error err;
    *out = NULL;
    if (read_text(opt, path, &buf, &len))
        return 1;
    int rc = st_sensors_parse(buf, len, path, out, &err);
    free(buf);
    if (!rc && (rc = st_sensors_check(*out, c, &err))) {
        st_sensors_free(*out);
        *out = NULL;
    }
    return rc ? cli_fail("%s", err.msg) : 0;
}

int cli_load_measured(const char *opt, const char *path, const st_sensors *s,
                      st_measured **out)
{
    char *buf;
    size_t len;
    st_error err;
    *out = NULL;
    if (read_text(opt, path, &buf, &len))
        return 1;
    int rc = st_measured_parse(buf, len, path, s, out, &err);
    free(buf);
    return rc ? cli_fail("%s", err.msg) : 0;
}
