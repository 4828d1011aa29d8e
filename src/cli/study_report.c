/* src/cli/study_report.c — what a study's table is for (docs/STUDY.md):
 * --rank METRIC[:max] under the --where constraints, the --pareto front of
 * two metrics, a one-page --summary in markdown and the --plot.  Every
 * action reads the finished table's text (the rows as written, whether
 * computed now, read back from the journal or sent by another rank), so
 * its results are the same for any way the study was run. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "study_cli.h"

#define MAX_WHERE 16
#define TOP 10
#define P2_THRESHOLD 0.5 /* the band to avoid: p2_index above this */

typedef struct {
    const study_run *r;
    size_t n_col;
    char **col;     /* column names */
    double *x;      /* n × n_col, NAN where not a number */
} table;

typedef struct {
    size_t col;
    int op;         /* '<', 'l' (<=), '>', 'g' (>=) */
    double v;
    char text[96];
} where;

static void table_free(table *t)
{
    for (size_t k = 0; k < t->n_col; k++)
        free(t->col[k]);
    free(t->col);
    free(t->x);
}

static int table_read(const study_run *r, table *t)
{
    memset(t, 0, sizeof *t);
    t->r = r;
    char *cols = strdup(r->columns);
    if (!cols)
        return cli_fail("out of memory");
    size_t n = 1;
    for (const char *p = cols; *p; p++)
        n += *p == ',';
    t->col = calloc(n, sizeof *t->col);
    t->x = malloc(n * r->n * sizeof *t->x);
    if (!t->col || !t->x) {
        free(cols);
        return cli_fail("out of memory");
    }
    char *save, *tok = strtok_r(cols, ",", &save);
    for (; tok && t->n_col < n; tok = strtok_r(NULL, ",", &save))
        t->col[t->n_col++] = strdup(tok);
    free(cols);
    for (size_t i = 0; i < r->n; i++) {
        const char *p = r->row[i];
        for (size_t k = 0; k < t->n_col; k++) {
            char *end;
            double v = strtod(p, &end);
            t->x[i * t->n_col + k] = (end != p && (*end == ',' || !*end))
                                         ? v : NAN;
            const char *c = strchr(p, ',');
            p = c ? c + 1 : p + strlen(p);
        }
    }
    return 0;
}

static int find_col(const table *t, const char *name, size_t *k)
{
    for (size_t j = 0; j < t->n_col; j++)
        if (strcmp(t->col[j], name) == 0) {
            *k = j;
            return 0;
        }
    return cli_fail("%s: no such column (a key or a metric of the CSV "
                    "header, docs/INTERFACE.md)", name);
}

static double at(const table *t, size_t i, size_t k)
{
    return t->x[i * t->n_col + k];
}

/* "NAME[:max]" -> column, sign (+1 smaller is better, -1 larger). */
static int metric(const table *t, const char *spec, size_t *k, double *sign)
{
    char name[160];
    snprintf(name, sizeof name, "%s", spec);
    char *c = strchr(name, ':');
    *sign = 1.0;
    if (c) {
        if (strcmp(c, ":max") != 0 && strcmp(c, ":min") != 0)
            return cli_fail("%s: expected METRIC, METRIC:min or METRIC:max",
                            spec);
        *sign = strcmp(c, ":max") == 0 ? -1.0 : 1.0;
        *c = '\0';
    }
    return find_col(t, name, k);
}

static int parse_where(const table *t, const char *s, where *w)
{
    static const char *const ops[] = {"<=", ">=", "<", ">"};
    static const char codes[] = {'l', 'g', '<', '>'};
    snprintf(w->text, sizeof w->text, "%s", s);
    for (int o = 0; o < 4; o++) {
        const char *p = strstr(s, ops[o]);
        if (!p)
            continue;
        char name[160], *end;
        snprintf(name, sizeof name, "%.*s", (int)(p - s), s);
        const char *num = p + strlen(ops[o]);
        w->v = strtod(num, &end);
        if (end == num || *end || !isfinite(w->v))
            return cli_fail("--where %s: %s is not a number", s, num);
        w->op = codes[o];
        if (find_col(t, name, &w->col))
            return cli_fail("--where %s: see the CSV header", s);
        return 0;
    }
    return cli_fail("--where %s: expected METRIC<=X, >=, < or >, e.g. "
                    "tl_db>=12", s);
}

static int meets(const table *t, size_t i, const where *w, size_t nw)
{
    for (size_t k = 0; k < nw; k++) {
        double x = at(t, i, w[k].col);
        int ok = w[k].op == 'l' ? x <= w[k].v : w[k].op == 'g' ? x >= w[k].v
                 : w[k].op == '<' ? x < w[k].v : x > w[k].v;
        if (!ok) /* NaN meets nothing */
            return 0;
    }
    return 1;
}

/* Sort key for qsort: the design indices by one column. */
static const table *sort_t;
static size_t sort_k;
static double sort_sign;

static int by_metric(const void *a, const void *b)
{
    size_t i = *(const size_t *)a, j = *(const size_t *)b;
    double x = sort_sign * at(sort_t, i, sort_k);
    double y = sort_sign * at(sort_t, j, sort_k);
    if (x < y)
        return -1;
    if (x > y)
        return 1;
    return i < j ? -1 : i > j;
}

static size_t rank_designs(const table *t, size_t k, double sign,
                           const where *w, size_t nw, size_t *idx)
{
    size_t n = 0;
    for (size_t i = 0; i < t->r->n; i++)
        if (meets(t, i, w, nw) && !isnan(at(t, i, k)))
            idx[n++] = i;
    sort_t = t;
    sort_k = k;
    sort_sign = sign;
    qsort(idx, n, sizeof *idx, by_metric);
    return n;
}

/* The designs (meeting w) that no other is at least as good as in both
 * metrics and better in one; ascending in the first. */
static size_t pareto(const table *t, const size_t k[2], const double s[2],
                     const where *w, size_t nw, size_t *idx)
{
    size_t n = 0;
    for (size_t i = 0; i < t->r->n; i++) {
        double a = s[0] * at(t, i, k[0]), b = s[1] * at(t, i, k[1]);
        if (!meets(t, i, w, nw) || isnan(a) || isnan(b))
            continue;
        int dominated = 0;
        for (size_t j = 0; j < t->r->n && !dominated; j++) {
            double c = s[0] * at(t, j, k[0]), d = s[1] * at(t, j, k[1]);
            if (j == i || !meets(t, j, w, nw) || isnan(c) || isnan(d))
                continue;
            dominated = c <= a && d <= b && (c < a || d < b);
        }
        if (!dominated)
            idx[n++] = i;
    }
    sort_t = t;
    sort_k = k[0];
    sort_sign = s[0];
    qsort(idx, n, sizeof *idx, by_metric);
    return n;
}

/* A markdown table of designs idx[0..n-1]: the keys and the metrics m. */
static void design_table(FILE *fp, const table *t, const size_t *idx, size_t n,
                         const size_t *m, size_t nm)
{
    const study_run *r = t->r;
    fprintf(fp, "| # | design |");
    for (size_t k = 0; k < r->n_keys; k++)
        fprintf(fp, " %s |", r->key[k]);
    for (size_t j = 0; j < nm; j++)
        fprintf(fp, " %s |", t->col[m[j]]);
    fprintf(fp, "\n|---|---|");
    for (size_t k = 0; k < r->n_keys + nm; k++)
        fprintf(fp, "---|");
    fputc('\n', fp);
    for (size_t q = 0; q < n; q++) {
        fprintf(fp, "| %zu | %zu |", q + 1, idx[q] + 1);
        for (size_t k = 0; k < r->n_keys; k++)
            fprintf(fp, " %.4g |", at(t, idx[q], k));
        for (size_t j = 0; j < nm; j++)
            fprintf(fp, " %.4g |", at(t, idx[q], m[j]));
        fputc('\n', fp);
    }
}

/* One key: the ranges of it where p2_index > threshold, edges at the
 * crossing interpolated between neighbouring designs (in log(value) on a
 * log axis), over the designs sorted by the key. */
static size_t avoid_bands(const table *t, size_t *ord, double (*band)[2],
                          size_t max)
{
    size_t n = t->r->n, kp = 0, nb = 0;
    if (find_col(t, "p2_index", &kp))
        return 0;
    for (size_t i = 0; i < n; i++)
        ord[i] = i;
    sort_t = t;
    sort_k = 0;
    sort_sign = 1.0;
    qsort(ord, n, sizeof *ord, by_metric);
    int lg = t->r->key_log[0];
    double lo = NAN;
    for (size_t q = 0; q < n && nb < max; q++) {
        double x = at(t, ord[q], 0), a = at(t, ord[q], kp) - P2_THRESHOLD;
        if (q == 0 && a > 0)
            lo = x;
        if (q + 1 == n) {
            if (a > 0 && !isnan(lo)) {
                band[nb][0] = lo;
                band[nb++][1] = x;
            }
            break;
        }
        double y = at(t, ord[q + 1], 0);
        double b = at(t, ord[q + 1], kp) - P2_THRESHOLD;
        if ((a > 0) == (b > 0) || isnan(a) || isnan(b))
            continue;
        double u = a / (a - b);
        double c = lg ? x * pow(y / x, u) : x + (y - x) * u;
        if (a <= 0) {
            lo = c;
        } else if (!isnan(lo)) {
            band[nb][0] = lo;
            band[nb++][1] = c;
            lo = NAN;
        }
    }
    return nb;
}

/* -------------------------------------------------------------- figure */

/* cli_plot_text into one of 8 rotating buffers (several on one line). */
static const char *tx(const char *s)
{
    static char buf[8][256];
    static int k;
    k = (k + 1) % 8;
    snprintf(buf[k], sizeof buf[k], "%s", cli_plot_text(s));
    return buf[k];
}

static int plot_one_key(const table *t, size_t km, FILE *dat, char *s,
                        size_t cap, const char *datp)
{
    const study_run *r = t->r;
    size_t *ord = malloc(r->n * sizeof *ord), kp = 0;
    double band[16][2];
    if (!ord)
        return cli_fail("out of memory");
    size_t nb = avoid_bands(t, ord, band, 16);
    int have_p2 = find_col(t, "p2_index", &kp) == 0;
    for (size_t q = 0; q < r->n; q++)
        fprintf(dat, "%.9g %.6g %.6g\n", at(t, ord[q], 0), at(t, ord[q], km),
                have_p2 ? at(t, ord[q], kp) : NAN);
    free(ord);
    size_t l = (size_t)snprintf(s, cap, "set multiplot layout 2,1 title "
                                "'slabtrack study: %s'\nset grid\n%s\n",
                                tx(r->c.name),
                                r->key_log[0] ? "set logscale x" : "");
    for (size_t b = 0; b < nb && l < cap - 300; b++)
        l += (size_t)snprintf(s + l, cap - l, "set object %zu rect from %.9g, "
                              "graph 0 to %.9g, graph 1 behind fc rgb "
                              "'#f0a0a0' fs solid 0.35 noborder\n", b + 1,
                              band[b][0], band[b][1]);
    /* a metric no design defines (track-bed power on a rigid bed) gets a
     * panel that says so: gnuplot refuses a plot of undefined points */
    int any_m = 0, any_p2 = 0;
    for (size_t q = 0; q < r->n; q++) {
        any_m |= isfinite(at(t, q, km));
        any_p2 |= have_p2 && isfinite(at(t, q, kp));
    }
    double x0 = at(t, 0, 0), x1 = x0;
    for (size_t q = 1; q < r->n; q++)
        x0 = fmin(x0, at(t, q, 0)), x1 = fmax(x1, at(t, q, 0));
    char why[128];
    l += (size_t)snprintf(s + l, cap - l, "set ylabel '%s'\nunset xlabel\n",
                          tx(t->col[km]));
    if (any_m) {
        l += (size_t)snprintf(s + l, cap - l, "plot '%s' u 1:2 w lp pt 7 ps "
                              "0.6 lw 1.5 t '%s'\n", datp, tx(t->col[km]));
    } else {
        snprintf(why, sizeof why, "%s is not defined for any design (no "
                 "track-bed power: a rigid bed?)", t->col[km]);
        l += (size_t)cli_plot_message_panel(s + l, cap - l, x0, x1, why);
    }
    l += (size_t)snprintf(s + l, cap - l, "set ylabel 'intermodulation "
                          "index'\nset yrange [0:1]\nset xlabel '%s%s'\n",
                          tx(r->key[0]),
                          nb ? " (shaded: band to avoid, p2\\_index > 0.5)"
                             : "");
    if (any_p2)
        l += (size_t)snprintf(s + l, cap - l, "plot '%s' u 1:3 w lp pt 7 ps "
                              "0.6 lw 1.5 t 'p2\\_index', %g w l dt 2 t "
                              "'threshold'\n", datp, P2_THRESHOLD);
    else
        l += (size_t)cli_plot_message_panel(s + l, cap - l, x0, x1,
                                            "p2_index is not defined for any "
                                            "design");
    snprintf(s + l, cap - l, "unset multiplot\n");
    return 0;
}

static void plot_map(const table *t, size_t km, FILE *dat, char *s, size_t cap,
                     const char *datp, const char *contp)
{
    const study_run *r = t->r;
    size_t kp = 0;
    int have_p2 = find_col(t, "p2_index", &kp) == 0;
    int grid = r->grid_n[0] > 1 && r->grid_n[1] > 1;
    double lo = INFINITY, hi = -INFINITY;
    for (size_t i = 0; i < r->n; i++)
        if (isfinite(at(t, i, km)))
            lo = fmin(lo, at(t, i, km)), hi = fmax(hi, at(t, i, km));
    for (size_t i = 0; i < r->n; i++) {
        fprintf(dat, "%.9g %.9g %.6g %.6g\n", at(t, i, 0), at(t, i, 1),
                at(t, i, km), have_p2 ? at(t, i, kp) : NAN);
        if (grid && (i + 1) % r->grid_n[1] == 0)
            fputc('\n', dat);
    }
    size_t l = (size_t)snprintf(s, cap, "set grid\n%s%s",
                                r->key_log[0] ? "set logscale x\n" : "",
                                r->key_log[1] ? "set logscale y\n" : "");
    if (grid && have_p2)
        l += (size_t)snprintf(s + l, cap - l,
                              "set table '%s'\nunset surface\nset contour base\n"
                              "set cntrparam levels discrete %g\nsplot '%s' u "
                              "1:2:4 w l\nunset table\nunset contour\n"
                              "set surface\n", contp, P2_THRESHOLD, datp);
    l += (size_t)snprintf(s + l, cap - l,
                          "set title 'slabtrack study: %s, %s%s'\n"
                          "set xlabel '%s'\nset ylabel '%s'\nset cblabel '%s'\n"
                          "set palette rgbformulae 33,13,10\n"
                          "set cbrange [%.6g:%.6g]\n",
                          tx(r->c.name), tx(t->col[km]),
                          grid && have_p2 ? "; black: p2\\_index = 0.5 (band "
                                            "to avoid inside)" : "",
                          tx(r->key[0]), tx(r->key[1]),
                          tx(t->col[km]), lo < hi ? lo : lo - 1,
                          lo < hi ? hi : lo + 1);
    if (grid)
        snprintf(s + l, cap - l, "set view map\nset pm3d map interpolate 4,4\n"
                 "splot '%s' u 1:2:3 w pm3d notitle%s%s%s\n", datp,
                 have_p2 ? ", '" : "", have_p2 ? contp : "",
                 have_p2 ? "' u 1:2:(0) w l lw 2.5 lc rgb 'black' t "
                           "'p2\\_index = 0.5'" : "");
    else
        snprintf(s + l, cap - l, "plot '%s' u 1:2:3 w p pt 7 ps 1.4 palette "
                 "notitle, '' u 1:2:($4 > %g ? 1 : 1/0) w p pt 6 ps 2 lc rgb "
                 "'black' t 'p2\\_index > 0.5'\n", datp, P2_THRESHOLD);
}

static void plot_matrix(const table *t, size_t km, FILE *dat, char *s,
                        size_t cap, const char *datp)
{
    const study_run *r = t->r;
    size_t nk = r->n_keys > 6 ? 6 : r->n_keys;
    for (size_t i = 0; i < r->n; i++) {
        for (size_t k = 0; k < nk; k++)
            fprintf(dat, "%.9g ", at(t, i, k));
        fprintf(dat, "%.6g\n", at(t, i, km));
    }
    size_t l = (size_t)snprintf(s, cap, "set multiplot layout %zu,%zu title "
                                "'slabtrack study: %s, colour: %s (diagonal: "
                                "it against the key)'\nset palette "
                                "rgbformulae 33,13,10\nunset colorbox\n"
                                "set tics font ',7'\n", nk, nk,
                                tx(r->c.name),
                                tx(t->col[km]));
    for (size_t a = 0; a < nk; a++)
        for (size_t b = 0; b < nk && l < cap - 400; b++) {
            l += (size_t)snprintf(s + l, cap - l, "%s\n%s\nset xlabel '%s' "
                                  "font ',8'\nset ylabel '%s' font ',8'\n",
                                  r->key_log[b] ? "set logscale x"
                                                : "unset logscale x",
                                  a != b && r->key_log[a] ? "set logscale y"
                                                          : "unset logscale y",
                                  a == nk - 1 ? tx(r->key[b]) : "",
                                  b == 0 ? tx(a == b ? t->col[km]
                                                                : r->key[a])
                                         : "");
            if (a == b)
                l += (size_t)snprintf(s + l, cap - l, "plot '%s' u %zu:%zu w p "
                                      "pt 7 ps 0.5 notitle\n", datp, b + 1,
                                      nk + 1);
            else
                l += (size_t)snprintf(s + l, cap - l, "plot '%s' u %zu:%zu:%zu "
                                      "w p pt 7 ps 0.5 palette notitle\n",
                                      datp, b + 1, a + 1, nk + 1);
        }
    snprintf(s + l, cap - l, "unset multiplot\n");
}

static int figure(const table *t, const char *path, const char *what)
{
    size_t km = 0;
    if (find_col(t, what, &km))
        return cli_fail("--plot-metric %s: see the CSV header", what);
    char datp[] = "/tmp/slabtrack-study-XXXXXX";
    char contp[] = "/tmp/slabtrack-contour-XXXXXX";
    int fd = mkstemp(datp), fc = mkstemp(contp);
    if (fd < 0 || fc < 0) {
        if (fd >= 0)
            close(fd), unlink(datp);
        if (fc >= 0)
            close(fc), unlink(contp);
        return cli_fail("--plot: cannot create a temporary file");
    }
    close(fc);
    int slot_d = cli_tmp_register(datp), slot_c = cli_tmp_register(contp);
    FILE *dat = fdopen(fd, "w");
    size_t cap = 65536;
    char *s = malloc(cap);
    int rc = 0;
    if (!dat || !s)
        rc = cli_fail("--plot: out of memory");
    else if (t->r->n_keys == 1)
        rc = plot_one_key(t, km, dat, s, cap, datp);
    else if (t->r->n_keys == 2)
        plot_map(t, km, dat, s, cap, datp, contp);
    else
        plot_matrix(t, km, dat, s, cap, datp);
    if (dat)
        fclose(dat);
    if (rc == 0)
        rc = cli_gnuplot(path, s);
    free(s);
    unlink(datp);
    unlink(contp);
    cli_tmp_forget(slot_d);
    cli_tmp_forget(slot_c);
    return rc;
}

/* ------------------------------------------------------------- summary */

static void summary_head(FILE *fp, const table *t)
{
    const study_run *r = t->r;
    fprintf(fp, "# Design study: %s\n\n", r->c.name);
    fprintf(fp, "Case `%s`; %zu designs over %zu keys (%s formulation, "
                "per rail side, totals over the grid's band); slabtrack %s.\n\n",
            r->c.path, r->n, r->n_keys,
            r->formulation == ST_STUDY_MOVING ? "moving" : "stationary",
            ST_VERSION);
    fprintf(fp, "| key | min | max |\n|---|---|---|\n");
    for (size_t k = 0; k < r->n_keys; k++) {
        double lo = INFINITY, hi = -INFINITY;
        for (size_t i = 0; i < r->n; i++)
            lo = fmin(lo, at(t, i, k)), hi = fmax(hi, at(t, i, k));
        fprintf(fp, "| %s | %.4g | %.4g |\n", r->key[k], lo, hi);
    }
    fputc('\n', fp);
}

/* The band to avoid and the extremes of the bed energy. */
static void summary_tail(FILE *fp, const table *t)
{
    const study_run *r = t->r;
    size_t kp = 0, kb = 0, n_in = 0, imax = 0;
    if (find_col(t, "p2_index", &kp) || find_col(t, "p_bed_w", &kb))
        return;
    for (size_t i = 0; i < r->n; i++) {
        n_in += at(t, i, kp) > P2_THRESHOLD;
        if (at(t, i, kb) > at(t, imax, kb))
            imax = i;
    }
    fprintf(fp, "## Band to avoid (p2_index > %g)\n\n%zu of %zu designs lie "
                "in it.", P2_THRESHOLD, n_in, r->n);
    if (r->n_keys == 1) {
        size_t *ord = malloc(r->n * sizeof *ord);
        double band[16][2];
        size_t nb = ord ? avoid_bands(t, ord, band, 16) : 0;
        for (size_t b = 0; b < nb; b++)
            fprintf(fp, " %s in [%.4g, %.4g].", r->key[0], band[b][0],
                    band[b][1]);
        free(ord);
    }
    fprintf(fp, "\n\nLargest track-bed power: design %zu,", imax + 1);
    for (size_t k = 0; k < r->n_keys; k++)
        fprintf(fp, " %s = %.4g,", r->key[k], at(t, imax, k));
    fprintf(fp, " P_s = %.4g W, p2_index = %.3f.\n", at(t, imax, kb),
            at(t, imax, kp));
}

int study_report(const study_run *r)
{
    const cli_args *a = &r->a;
    const char *rank = cli_opt(a, "--rank"), *par = cli_opt(a, "--pareto");
    const char *sum = cli_opt(a, "--summary");
    if (!rank && !par && !sum && !a->plot && !cli_opt(a, "--where"))
        return 0;
    table t;
    if (table_read(r, &t)) {
        table_free(&t);
        return 1;
    }
    where w[MAX_WHERE];
    size_t nw = 0, km = 0, kp[2] = {0, 0};
    double sign = 1.0, sp[2] = {1.0, 1.0};
    int rc = 0;
    for (int i = 0; i < a->n_opt && rc == 0; i++)
        if (strcmp(a->opt_name[i], "--where") == 0)
            rc = nw == MAX_WHERE ? cli_fail("--where: at most %d", MAX_WHERE)
                                 : parse_where(&t, a->opt_val[i], &w[nw++]);
    if (rc == 0 && rank)
        rc = metric(&t, rank, &km, &sign);
    if (rc == 0 && par) {
        char one[160];
        const char *c = strchr(par, ',');
        snprintf(one, sizeof one, "%.*s", c ? (int)(c - par) : 0, par);
        rc = !c ? cli_fail("--pareto %s: expected M1,M2", par)
                : metric(&t, one, &kp[0], &sp[0]) ||
                      metric(&t, c + 1, &kp[1], &sp[1]);
    }
    size_t *idx = malloc((r->n + 1) * sizeof *idx), *pidx = malloc((r->n + 1) *
                                                                   sizeof *pidx);
    size_t nr = 0, np = 0;
    if (rc == 0 && (!idx || !pidx))
        rc = cli_fail("out of memory");
    if (rc == 0 && rank)
        nr = rank_designs(&t, km, sign, w, nw, idx);
    if (rc == 0 && par)
        np = pareto(&t, kp, sp, w, nw, pidx);
    size_t show[MAX_WHERE + 3], ns = 0;
    if (rank)
        show[ns++] = km;
    for (size_t k = 0; k < nw; k++)
        show[ns++] = w[k].col;
    if (rc == 0 && a->plot) { /* first: a failed figure leaves no summary */
        const char *pm = cli_opt(a, "--plot-metric");
        rc = figure(&t, a->plot, pm ? pm : "vl_bed_db");
    }
    FILE *out[2] = {stdout, NULL};
    cli_out so;
    if (rc == 0 && sum && (rc = cli_out_open(&so, sum)) == 0)
        out[1] = so.fp;
    for (int o = 0; rc == 0 && o < 2; o++) {
        FILE *fp = out[o];
        if (!fp)
            continue;
        if (o == 1)
            summary_head(fp, &t);
        if (rank) {
            fprintf(fp, "%s## Best designs by %s (%s first)", o ? "" : "\n",
                    rank, sign > 0 ? "smallest" : "largest");
            for (size_t k = 0; k < nw; k++)
                fprintf(fp, "%s%s", k ? ", " : " with ", w[k].text);
            fprintf(fp, ": %zu of %zu designs qualify\n\n", nr, r->n);
            design_table(fp, &t, idx, nr < TOP ? nr : TOP, show, ns);
            fputc('\n', fp);
        }
        if (par) {
            fprintf(fp, "## Pareto front of %s (%s%s)\n\n", par,
                    nw ? "designs meeting the constraints" : "all designs",
                    "; no other design is as good in both and better in one");
            design_table(fp, &t, pidx, np, kp, 2);
            fputc('\n', fp);
        }
        if (o == 1)
            summary_tail(fp, &t);
    }
    if (out[1])
        rc = rc ? (cli_out_abort(&so), rc) : cli_out_commit(&so);
    free(idx);
    free(pidx);
    table_free(&t);
    return rc;
}
