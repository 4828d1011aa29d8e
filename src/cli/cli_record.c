/* src/cli/cli_record.c — a uniformly sampled CSV record: '#' comment
 * lines, an optional header of column names, rows of numbers.  Read whole
 * and checked (a field that is not a finite number, a row of another
 * length, time not increasing, steps off the uniform grid, too few rows,
 * an implausible step), every error naming FILE:LINE, so that nothing is
 * computed from a bad record. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "cli_record.h"

#define MAX_FIELDS 256
enum { MIN_ROWS = 64 };

/* Split a CSV line in place; returns the number of fields. */
static size_t split(char *s, char **f, size_t max)
{
    size_t n = 0;
    for (;;) {
        while (*s == ' ' || *s == '\t')
            s++;
        if (n < max)
            f[n] = s;
        n++;
        char *e = strchr(s, ',');
        char *end = e ? e : s + strlen(s);
        while (end > s && (end[-1] == ' ' || end[-1] == '\t' ||
                           end[-1] == '\r' || end[-1] == '\n'))
            end--;
        char *next = e ? e + 1 : NULL;
        *end = '\0';
        if (!next)
            return n;
        s = next;
    }
}

static int find_col(char **f, size_t nf, const char *name)
{
    for (size_t i = 0; i < nf && i < MAX_FIELDS; i++)
        if (strcmp(f[i], name) == 0)
            return (int)i;
    return -1;
}

static int blank_or_comment(const char *s)
{
    return *s == '#' || *s == '\n' || *s == '\r' || *s == '\0';
}

static const char *skip_space(const char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    return s;
}

int cli_record_has(const char *path, const char *name)
{
    FILE *fp = fopen(path, "r");
    if (!fp)
        return 0;
    char *line = NULL, *f[MAX_FIELDS];
    size_t cap = 0;
    int has = 0;
    while (getline(&line, &cap, fp) > 0) {
        char *s = (char *)skip_space(line);
        if (blank_or_comment(s))
            continue;
        size_t nf = split(s, f, MAX_FIELDS);
        has = find_col(f, nf, name) >= 0;
        break;
    }
    free(line);
    fclose(fp);
    return has;
}

static int is_number(const char *s, double *v)
{
    char *e;
    *v = strtod(s, &e);
    return e != s && *e == '\0' && isfinite(*v);
}

/* Column of name in the header (or a 1-based number), -1 if none. */
static int column_of(char **f, size_t nh, int has_header, const char *name)
{
    int c = has_header ? find_col(f, nh, name) : -1;
    if (c >= 0)
        return c;
    char *e;
    long k = strtol(name, &e, 10);
    if (e != name && *e == '\0' && k >= 1 && (size_t)k <= nh)
        return (int)(k - 1);
    return -1;
}

/* Room for row i in every array of the record. */
static int grow(cli_record *r, double **t, size_t **lno, size_t *cap, size_t i)
{
    if (i < *cap)
        return 0;
    size_t nc = *cap ? 2 * *cap : 4096;
    double *pt = realloc(*t, nc * sizeof *pt);
    if (pt)
        *t = pt;
    size_t *pl = realloc(*lno, nc * sizeof *pl);
    if (pl)
        *lno = pl;
    int bad = !pt || !pl;
    for (size_t q = 0; q < r->n_col; q++)
        if (r->x[q]) {
            double *px = realloc(r->x[q], nc * sizeof *px);
            if (px)
                r->x[q] = px;
            bad |= !px;
        }
    if (!bad)
        *cap = nc;
    return bad;
}

void cli_record_free(cli_record *r)
{
    for (size_t q = 0; q < CLI_RECORD_MAX_COLS; q++)
        free(r->x[q]);
    memset(r->x, 0, sizeof r->x);
}

/* The columns of the header (or first data) line: col[q] for cols[q],
 * col[n_col] the time column. */
static int map_columns(const char *opt, const char *path, long ln, char **f,
                       size_t nf, int has_header, const char *tcol,
                       const char *const *cols, cli_record *r, int *col)
{
    if (tcol && (col[r->n_col] = column_of(f, nf, has_header, tcol)) < 0)
        return cli_fail("%s:%ld: no time column '%s' in the header (use "
                        "--time-col, or --rate HZ for a record without one)",
                        path, ln, tcol);
    for (size_t q = 0; q < r->n_col; q++) {
        if (!cols[q])
            continue;
        if ((col[q] = column_of(f, nf, has_header, cols[q])) < 0)
            return cli_fail("%s:%ld: no column '%s' in the %s (%zu columns)",
                            path, ln, cols[q],
                            has_header ? "header" : "rows (no header: "
                                                    "columns by number)", nf);
        if (!(r->x[q] = malloc(sizeof(double))))
            return cli_fail("%s %s: out of memory", opt, path);
    }
    return 0;
}

/* The uniform grid: every time within 1 % of a step of it. */
static int check_grid(const char *path, const double *t, const size_t *lno,
                      cli_record *r)
{
    r->t0 = t[0];
    r->dt = (t[r->n - 1] - t[0]) / (double)(r->n - 1);
    if (!(r->dt >= 1e-9 && r->dt <= 1.0))
        return cli_fail("%s:%zu: time step %.3g s (from %zu rows over %.3g s): "
                        "the record must be sampled at 1 Hz-1 GHz (is the time "
                        "column in seconds?)", path, lno[r->n - 1], r->dt,
                        r->n, t[r->n - 1] - t[0]);
    for (size_t i = 1; i < r->n; i++) {
        double off = (t[i] - t[0] - (double)i * r->dt) / r->dt;
        if (fabs(off) > 0.01)
            return cli_fail("%s:%zu: time %.9g s is %.3g steps off the "
                            "uniform grid of step %.6g s: uneven time steps "
                            "(resample the record to a constant step)", path,
                            lno[i], t[i], off, r->dt);
    }
    return 0;
}

int cli_record_read(const char *opt, const char *path, const char *tcol,
                    double rate, const char *const *cols, size_t n_col,
                    cli_record *r)
{
    memset(r, 0, sizeof *r);
    if (n_col > CLI_RECORD_MAX_COLS)
        return cli_fail("%s %s: at most %d columns", opt, path,
                        CLI_RECORD_MAX_COLS);
    if (!tcol && !(rate >= 1.0 && rate <= 1e9))
        return cli_fail("--rate %g: a sampling rate of 1 Hz-1 GHz", rate);
    r->n_col = n_col;
    FILE *fp = fopen(path, "r");
    if (!fp)
        return cli_fail("%s %s: cannot open: %s", opt, path, strerror(errno));
    char *line = NULL, *f[MAX_FIELDS];
    size_t lcap = 0, cap = 0, nh = 0;
    int col[CLI_RECORD_MAX_COLS + 1], rc = 0;
    for (size_t q = 0; q <= n_col; q++)
        col[q] = -1;
    double *t = NULL;
    size_t *lno = NULL;
    long ln = 0;
    errno = 0;
    while (rc == 0 && getline(&line, &lcap, fp) > 0) {
        ln++;
        char *s = (char *)skip_space(line);
        if (blank_or_comment(s))
            continue;
        size_t nf = split(s, f, MAX_FIELDS);
        if (!nh) {
            /* a first line of numbers only is data: no header */
            int data = nf <= MAX_FIELDS;
            double v;
            for (size_t i = 0; data && i < nf; i++)
                data = is_number(f[i], &v);
            nh = nf;
            rc = map_columns(opt, path, ln, f, nf, !data, tcol, cols, r, col);
            if (!data || rc)
                continue;
        }
        if (nf != nh) {
            rc = cli_fail("%s:%ld: %zu fields, the first line has %zu", path,
                          ln, nf, nh);
            break;
        }
        double v[CLI_RECORD_MAX_COLS + 1];
        for (size_t q = 0; q <= n_col && rc == 0; q++)
            if (col[q] >= 0 && !is_number(f[col[q]], &v[q]))
                rc = cli_fail("%s:%ld: '%s' is not a number (column %d)",
                              path, ln, f[col[q]], col[q] + 1);
        if (rc)
            break;
        size_t i = r->n;
        if (grow(r, &t, &lno, &cap, i)) {
            rc = cli_fail("%s %s: out of memory", opt, path);
            break;
        }
        for (size_t q = 0; q < n_col; q++)
            if (col[q] >= 0)
                r->x[q][i] = v[q];
        t[i] = tcol ? v[n_col] : (double)i / rate;
        lno[i] = (size_t)ln;
        if (i > 0 && !(t[i] > t[i - 1]))
            rc = cli_fail("%s:%ld: time %.9g s does not increase (previous "
                          "row %.9g s)", path, ln, t[i], t[i - 1]);
        r->n++;
    }
    if (rc == 0 && ferror(fp))
        rc = cli_fail("%s:%ld: read error: %s", path, ln + 1,
                      strerror(errno ? errno : EIO));
    free(line);
    fclose(fp);
    r->last_line = ln;
    if (rc == 0 && !nh)
        rc = cli_fail("%s:%ld: no header line and no data", path, ln);
    if (rc == 0 && r->n < MIN_ROWS)
        rc = cli_fail("%s:%ld: %zu rows: too short for a spectrum (need >= "
                      "%d)", path, ln, r->n, MIN_ROWS);
    if (rc == 0)
        rc = check_grid(path, t, lno, r);
    free(t), free(lno);
    if (rc)
        cli_record_free(r);
    return rc;
}
