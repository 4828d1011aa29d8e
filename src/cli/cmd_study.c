/* src/cli/cmd_study.c — `slabtrack study`: design studies over several
 * keys (docs/STUDY.md).  The designs come from a grid, a space-filling
 * sample or a table; every design is checked before anything is computed;
 * the library (st_study_run, src/study/) computes them; each finished
 * design is journalled (study_journal.c) so that --resume computes only
 * the missing ones; the CSV appears complete or not at all. */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "study_cli.h"

static const char usage[] =
    "usage: slabtrack study CASE -o FILE.csv\n"
    "         (--grid SECTION.KEY=FROM:TO:N[:log] ...\n"
    "          | --sample N --range SECTION.KEY=FROM:TO[:log] ... [--seed S]\n"
    "            [--method sobol|lhs]\n"
    "          | --table DESIGNS.csv)\n"
    "         [--formulation stationary|moving] [--bands LO-HI,...]\n"
    "         [--near D] [--no-modes] [--threads T] [--resume]\n"
    "         [--rank METRIC[:max]] [--where METRIC<=X ...]\n"
    "         [--pareto M1[:max],M2[:max]] [--summary FILE.md]\n"
    "         [--plot FILE.png|.svg [--plot-metric METRIC]]\n"
    "         [--set section.key=value]... [--fmin F] [--fmax F]\n"
    "         [--df F | --points N [--log]]\n"
    "A design study: every design is the case with the study's keys set to\n"
    "its values (unit suffixes as in the case file), solved like `power`\n"
    "(stationary, or --formulation moving: the moving-load Green's\n"
    "function), one CSV row per design in design order.  --grid: the full\n"
    "factorial grid over its keys (repeat it), the first key slowest.\n"
    "--sample N: N designs filling the --range box, Sobol (default,\n"
    "digitally shifted by --seed, default 1; 0: plain Sobol) or a Latin\n"
    "hypercube from --seed.  --table: a CSV whose header names the keys.\n"
    "Columns: the keys (SI), p2_freqs_hz, p2_index, force_rms_n,\n"
    "p_impact_w, p_bed_w, tl_db, force_rms_max_n, p_bed_near_w, p_rail_w,\n"
    "p_fastener_w, vl_impact_db, vl_bed_db, peak_impact_hz, peak_bed_hz,\n"
    "force_peak_hz, balance_rel, defl_rms_max_m, then per one-third octave\n"
    "(nominal centre C) force_db_C, vl_impact_db_C, vl_bed_db_C, and per\n"
    "--bands band p_impact_w_LO-HI, p_bed_w_LO-HI (docs/INTERFACE.md).\n"
    "Finished designs go to FILE.csv.journal as they finish; --resume\n"
    "computes the missing ones only, the CSV is the same bytes.  Under\n"
    "mpirun (slabtrack-mpi) the designs are dealt to the ranks.\n"
    "--rank: the best designs (smallest METRIC, :max largest) meeting every\n"
    "--where; --pareto: the designs no other beats in both metrics; both in\n"
    "--summary (markdown) and on stdout when -o is a file.  --plot: one key,\n"
    "the metric against the key, the band to avoid (p2_index > 0.5) shaded;\n"
    "two keys, a map with the p2_index = 0.5 contour; more, a scatter\n"
    "matrix.  Default metric vl_bed_db.\n";

#define MAX_KEYS ST_STUDY_MAX_KEYS

/* ---------------------------------------------------------- key specs */

/* "KEY=FROM:TO[:N][:log]": the key, its axis; n_parts 3 for a grid
 * (FROM:TO:N), 2 for a range.  Values are checked against the key's
 * range on the case. */
static int parse_axis(const char *opt, const char *spec, int grid,
                      const st_case *c, const char **key_out, char *key_buf,
                      size_t key_len, const st_case_key **kd,
                      st_design_axis *ax)
{
    const char *eq = strchr(spec, '=');
    if (!eq || eq == spec || (size_t)(eq - spec) >= key_len)
        return cli_fail("%s %s: expected SECTION.KEY=FROM:TO%s[:log]", opt,
                        spec, grid ? ":N" : "");
    snprintf(key_buf, key_len, "%.*s", (int)(eq - spec), spec);
    st_error e;
    if (st_case_numeric_key(key_buf, kd, &e) != ST_OK)
        return cli_fail("%s %s: %s", opt, spec, e.msg);
    char parts[5][128];
    size_t np = 0;
    const char *p = eq + 1;
    while (np < 5) {
        const char *q = strchr(p, ':');
        size_t l = q ? (size_t)(q - p) : strlen(p);
        if (l >= sizeof parts[0])
            return cli_fail("%s %s: value too long", opt, spec);
        snprintf(parts[np++], sizeof parts[0], "%.*s", (int)l, p);
        if (!q)
            break;
        p = q + 1;
    }
    size_t need = grid ? 3 : 2;
    memset(ax, 0, sizeof *ax);
    if (np == need + 1 && strcmp(parts[need], "log") == 0)
        ax->log_spacing = 1;
    else if (np != need)
        return cli_fail("%s %s: expected SECTION.KEY=FROM:TO%s[:log]", opt,
                        spec, grid ? ":N" : "");
    char why[256];
    double v[2];
    for (int k = 0; k < 2; k++) {
        if (st_case_parse_number(parts[k], (*kd)->kind, &v[k], why,
                                 sizeof why) != ST_OK)
            return cli_fail("%s %s: %s: %s", opt, spec, parts[k], why);
        st_case t = *c;
        if (st_case_set_number(&t, key_buf, v[k], &e) != ST_OK)
            return cli_fail("%s %s: %s", opt, spec, e.msg);
    }
    ax->lo = v[0];
    ax->hi = v[1];
    if (grid) {
        char *end;
        errno = 0;
        long n = strtol(parts[2], &end, 10);
        if (end == parts[2] || *end || errno || n < 1 || n > 1000000)
            return cli_fail("%s %s: N = %s: must be an integer >= 1", opt, spec,
                            parts[2]);
        ax->n = (size_t)n;
        if (n > 1 && v[0] == v[1])
            return cli_fail("%s %s: empty range (FROM = TO with N > 1)", opt,
                            spec);
    } else if (!(v[1] > v[0])) {
        return cli_fail("%s %s: empty range (need FROM < TO)", opt, spec);
    }
    if (ax->log_spacing && !(v[0] > 0.0 && v[1] > 0.0))
        return cli_fail("%s %s: log spacing needs FROM and TO > 0", opt, spec);
    *key_out = key_buf;
    return 0;
}

/* -------------------------------------------------------------- table */

static void trim(char **s)
{
    while (**s == ' ' || **s == '\t')
        (*s)++;
    size_t l = strlen(*s);
    while (l && ((*s)[l - 1] == ' ' || (*s)[l - 1] == '\t' ||
                 (*s)[l - 1] == '\r' || (*s)[l - 1] == '\n'))
        (*s)[--l] = '\0';
}

/* Split line s at commas into at most max fields (in place). */
static size_t split(char *s, char **f, size_t max)
{
    size_t n = 0;
    while (n < max) {
        char *c = strchr(s, ',');
        if (c)
            *c = '\0';
        f[n] = s;
        trim(&f[n]);
        n++;
        if (!c)
            break;
        s = c + 1;
    }
    return n;
}

static int blank(const char *s)
{
    while (*s == ' ' || *s == '\t' || *s == '\r' || *s == '\n')
        s++;
    return *s == '\0' || *s == '#';
}

/* The header of the table: its keys.  Returns the line number read. */
static int table_header(FILE *fp, const char *path, study_run *r,
                        char (*names)[160], int *line)
{
    char buf[8192];
    while (fgets(buf, sizeof buf, fp)) {
        ++*line;
        if (blank(buf))
            continue;
        char *f[MAX_KEYS + 1];
        size_t n = split(buf, f, MAX_KEYS + 1);
        if (n > MAX_KEYS)
            return cli_fail("%s:%d: more than %d columns", path, *line,
                            MAX_KEYS);
        for (size_t k = 0; k < n; k++) {
            st_error e;
            snprintf(names[k], 160, "%s", f[k]);
            if (st_case_numeric_key(names[k], &r->kd[k], &e) != ST_OK)
                return cli_fail("%s:%d: column %zu: %s", path, *line, k + 1,
                                e.msg);
            for (size_t j = 0; j < k; j++)
                if (strcmp(names[j], names[k]) == 0)
                    return cli_fail("%s:%d: column %zu: key %s given twice",
                                    path, *line, k + 1, names[k]);
            r->key[k] = names[k];
        }
        r->n_keys = n;
        return 0;
    }
    return cli_fail("%s: no header line (the keys, e.g. isolating_layer.k,"
                    "isolating_layer.loss_factor)", path);
}

/* The rows of the table, each design checked on the case as it is read. */
static int table_rows(FILE *fp, const char *path, study_run *r, int *line)
{
    char buf[8192];
    size_t cap = 0;
    while (fgets(buf, sizeof buf, fp)) {
        ++*line;
        if (strlen(buf) == sizeof buf - 1 && buf[sizeof buf - 2] != '\n')
            return cli_fail("%s:%d: line too long", path, *line);
        if (blank(buf))
            continue;
        char *f[MAX_KEYS + 1];
        size_t n = split(buf, f, MAX_KEYS + 1);
        if (n != r->n_keys)
            return cli_fail("%s:%d: %zu values, the header has %zu keys", path,
                            *line, n, r->n_keys);
        if (r->n == cap) {
            cap = cap ? 2 * cap : 64;
            double *v = realloc(r->values, cap * r->n_keys * sizeof *v);
            if (!v)
                return cli_fail("%s: out of memory", path);
            r->values = v;
        }
        double *v = r->values + r->n * r->n_keys;
        for (size_t k = 0; k < n; k++) {
            char why[256];
            if (!*f[k])
                return cli_fail("%s:%d: %s: empty value", path, *line,
                                r->key[k]);
            if (st_case_parse_number(f[k], r->kd[k]->kind, &v[k], why,
                                     sizeof why) != ST_OK)
                return cli_fail("%s:%d: %s = %s: %s", path, *line, r->key[k],
                                f[k], why);
        }
        st_case c;
        st_error e;
        if (st_study_design_case(r->st, v, &c, &e) != ST_OK)
            return cli_fail("%s:%d: %s", path, *line, e.msg);
        r->n++;
    }
    if (ferror(fp))
        return cli_fail("%s: read error", path);
    if (r->n == 0)
        return cli_fail("%s: no design (only the header)", path);
    return 0;
}

/* ------------------------------------------------------ the study set-up */

static int parse_bands(study_run *r)
{
    const char *b = cli_opt(&r->a, "--bands");
    st_error e;
    if (b && st_power_parse_bands(b, r->bands, ST_STUDY_MAX_BANDS, &r->n_bands,
                                  &e) != ST_OK)
        return cli_fail("--bands %s: %s", b, e.msg);
    return 0;
}

static int alloc_study(study_run *r)
{
    st_study_opts o;
    st_study_opts_init(&o);
    o.formulation = r->formulation;
    o.near_dist = st_case_period(&r->c);
    if (cli_opt(&r->a, "--no-modes"))
        o.modes = 0;
    o.bands = (const double (*)[2])r->bands;
    o.n_bands = r->n_bands;
    int nt = 0;
    if (cli_opt_double(&r->a, "--near", &o.near_dist, 0) ||
        cli_int_opt(&r->a, "--threads", 1, &nt))
        return 1;
    if (!(o.near_dist >= 0.0))
        return cli_fail("--near %g: must be >= 0 m", o.near_dist);
    o.n_threads = nt;
    st_error e;
    if (!r->have_given) {
        r->given = study_mpi_bed_recv(r);
        r->have_given = 1;
    }
    int rc = st_study_alloc_with_bed(&r->c, r->key, r->n_keys, &o, r->given,
                                     &r->st, &e);
    st_bed_modes_free(r->given);
    r->given = NULL;
    study_mpi_bed_send(r);
    if (rc != ST_OK)
        return cli_fail("study: %s", e.msg);
    return 0;
}

int study_table_read(study_run *r, const char *path, char (*names)[160])
{
    FILE *fp = fopen(path, "r");
    if (!fp)
        return cli_fail("--table %s: cannot open: %s", path, strerror(errno));
    int line = 0;
    int rc = table_header(fp, path, r, names, &line);
    if (rc == 0)
        rc = alloc_study(r);
    if (rc == 0)
        rc = table_rows(fp, path, r, &line);
    fclose(fp);
    return rc;
}

static size_t count_opt(const cli_args *a, const char *name)
{
    size_t n = 0;
    for (int i = 0; i < a->n_opt; i++)
        n += strcmp(a->opt_name[i], name) == 0;
    return n;
}

/* Designs from --grid / --sample --range / --table, every one checked. */
static int make_designs(study_run *r, char (*names)[160])
{
    size_t ng = count_opt(&r->a, "--grid"), nr = count_opt(&r->a, "--range");
    const char *table = cli_opt(&r->a, "--table");
    const char *sample = cli_opt(&r->a, "--sample");
    if ((ng > 0) + (sample != NULL) + (table != NULL) != 1)
        return cli_fail("study: give the designs by one of --grid, --sample "
                        "(with --range) or --table");
    if (nr && !sample)
        return cli_fail("--range: only with --sample N");
    if ((cli_opt(&r->a, "--seed") || cli_opt(&r->a, "--method")) && !sample)
        return cli_fail("--seed/--method: only with --sample N");
    if (count_opt(&r->a, "--table") > 1 || count_opt(&r->a, "--sample") > 1)
        return cli_fail("--table/--sample: give it once");
    if (table) {
        cli_input_add(table); /* no output may overwrite it */
        return study_table_read(r, table, names);
    }
    st_design_axis ax[MAX_KEYS];
    const char *opt = sample ? "--range" : "--grid";
    for (int i = 0; i < r->a.n_opt; i++) {
        if (strcmp(r->a.opt_name[i], opt) != 0)
            continue;
        if (r->n_keys == MAX_KEYS)
            return cli_fail("%s: at most %d keys", opt, MAX_KEYS);
        size_t k = r->n_keys;
        if (parse_axis(opt, r->a.opt_val[i], !sample, &r->c, &r->key[k],
                       names[k], 160, &r->kd[k], &ax[k]))
            return 1;
        for (size_t j = 0; j < k; j++)
            if (r->kd[j] == r->kd[k])
                return cli_fail("%s %s: key given twice", opt, r->a.opt_val[i]);
        r->key_log[k] = ax[k].log_spacing;
        r->grid_n[k] = sample ? 0 : ax[k].n;
        r->n_keys++;
    }
    if (r->n_keys == 0)
        return cli_fail("--sample: give the keys with --range KEY=FROM:TO");
    if (alloc_study(r))
        return 1;
    st_error e;
    int rc;
    if (sample) {
        int n = 0, method = ST_SAMPLE_SOBOL;
        double seed = 1.0;
        const char *m = cli_opt(&r->a, "--method");
        if (m && strcmp(m, "lhs") == 0)
            method = ST_SAMPLE_LHS;
        else if (m && strcmp(m, "sobol") != 0)
            return cli_fail("--method %s: sobol or lhs", m);
        if (cli_int_opt(&r->a, "--sample", 1, &n) ||
            cli_opt_double(&r->a, "--seed", &seed, 0))
            return 1;
        if (!(seed >= 0.0) || seed != floor(seed) || seed > 4294967295.0)
            return cli_fail("--seed %g: must be an integer >= 0", seed);
        rc = st_design_sample(method, ax, r->n_keys, (size_t)n,
                              (unsigned long)seed, &r->values, &e);
        r->n = (size_t)n;
    } else {
        rc = st_design_grid(ax, r->n_keys, &r->values, &r->n, &e);
    }
    if (rc != ST_OK)
        return cli_fail("%s: %s", opt, e.msg);
    for (size_t i = 0; i < r->n; i++) {
        st_case c;
        if (st_study_design_case(r->st, r->values + i * r->n_keys, &c, &e)) {
            char d[512];
            size_t l = 0;
            for (size_t k = 0; k < r->n_keys && l < sizeof d - 64; k++)
                l += (size_t)snprintf(d + l, sizeof d - l, "%s%s=%.6g",
                                      k ? ", " : "", r->key[k],
                                      r->values[i * r->n_keys + k]);
            return cli_fail("design %zu (%s): %s", i + 1, d, e.msg);
        }
    }
    return 0;
}

/* ------------------------------------------------------------- the rows */

static int columns(study_run *r)
{
    size_t cap = 256 + r->n_keys * 64 + 64 * 96 + r->n_bands * 96, l = 0;
    char *s = malloc(cap);
    if (!s)
        return cli_fail("out of memory");
    for (size_t k = 0; k < r->n_keys; k++)
        l += (size_t)snprintf(s + l, cap - l, "%s,", r->key[k]);
    l += (size_t)snprintf(s + l, cap - l, "p2_freqs_hz,p2_index,force_rms_n,"
                          "p_impact_w,p_bed_w,tl_db,force_rms_max_n,"
                          "p_bed_near_w,p_rail_w,p_fastener_w,vl_impact_db,"
                          "vl_bed_db,peak_impact_hz,peak_bed_hz,force_peak_hz,"
                          "balance_rel,defl_rms_max_m");
    for (size_t b = 0; b < st_study_n_thirds(r->st); b++) {
        int k;
        st_study_third_centre(r->st, b, &k);
        double c = st_third_octave_nominal(k);
        l += (size_t)snprintf(s + l, cap - l, ",force_db_%g,vl_impact_db_%g,"
                              "vl_bed_db_%g", c, c, c);
    }
    for (size_t b = 0; b < r->n_bands; b++)
        l += (size_t)snprintf(s + l, cap - l, ",p_impact_w_%g-%g,p_bed_w_%g-%g",
                              r->bands[b][0], r->bands[b][1], r->bands[b][0],
                              r->bands[b][1]);
    r->columns = s;
    return 0;
}

/* A number as text, NaN always "nan" (its sign bit is not a result). */
static size_t num(char *s, size_t n, const char *fmt, double x)
{
    if (isnan(x))
        return (size_t)snprintf(s, n, ",nan");
    return (size_t)snprintf(s, n, fmt, x);
}

static double level_db(double p, double ref)
{
    return p > 0.0 ? 10.0 * log10(p / ref) : (p == 0.0 ? -INFINITY : NAN);
}

char *study_format_row(const study_run *r, size_t i, const st_design_metrics *m)
{
    size_t cap = 512 + r->n_keys * 32 + st_study_n_thirds(r->st) * 40 +
                 r->n_bands * 40, l = 0;
    char *s = malloc(cap);
    if (!s)
        return NULL;
    const double *v = r->values + i * r->n_keys;
    for (size_t k = 0; k < r->n_keys; k++)
        l += (size_t)snprintf(s + l, cap - l, "%s%.9g", k ? "," : "", v[k]);
    l += (size_t)snprintf(s + l, cap - l, ",");
    for (size_t k = 0; k < m->n_p2; k++)
        if (!isnan(m->p2_hz[k]))
            l += (size_t)snprintf(s + l, cap - l, "%s%.4f", k ? ";" : "",
                                  m->p2_hz[k]);
    l += num(s + l, cap - l, ",%.4f", m->p2_index);
    l += num(s + l, cap - l, ",%.9e", m->force_rms);
    l += num(s + l, cap - l, ",%.9e", m->pt);
    l += num(s + l, cap - l, ",%.9e", m->bed);
    l += num(s + l, cap - l, ",%.6f", m->tl_db);
    l += num(s + l, cap - l, ",%.9e", m->force_rms_max);
    l += num(s + l, cap - l, ",%.9e", m->bed_near);
    l += num(s + l, cap - l, ",%.9e", m->rail);
    l += num(s + l, cap - l, ",%.9e", m->fastener);
    l += num(s + l, cap - l, ",%.4f", st_power_level_db(m->pt));
    l += num(s + l, cap - l, ",%.4f", st_power_level_db(m->bed));
    l += num(s + l, cap - l, ",%.6g", m->peak_pt_hz);
    l += num(s + l, cap - l, ",%.6g", m->peak_bed_hz);
    l += num(s + l, cap - l, ",%.6g", m->fpeak_hz);
    l += num(s + l, cap - l, ",%.2e", m->balance);
    l += num(s + l, cap - l, ",%.6e", m->defl_rms_max);
    for (size_t b = 0; b < st_study_n_thirds(r->st); b++) {
        l += num(s + l, cap - l, ",%.2f", level_db(m->third_force[b], 1.0));
        l += num(s + l, cap - l, ",%.2f", st_power_level_db(m->third_pt[b]));
        l += num(s + l, cap - l, ",%.2f", st_power_level_db(m->third_bed[b]));
    }
    for (size_t b = 0; b < r->n_bands; b++) {
        l += num(s + l, cap - l, ",%.9e", m->user_pt[b]);
        l += num(s + l, cap - l, ",%.9e", m->user_bed[b]);
    }
    return s;
}

/* ------------------------------------------------------------ progress */

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* A bar on a terminal; otherwise a line every 5 % (batch logs). */
static void progress(study_run *r)
{
    if (r->rank != 0 || r->n_todo == 0)
        return;
    double dt = now_s() - r->t0;
    double rate = dt > 0.0 ? (double)r->n_run / dt : 0.0;
    double eta = rate > 0.0 ? (double)(r->n_todo - r->n_run) / rate : 0.0;
    int done = r->n_run == r->n_todo;
    if (r->tty) {
        int w = 30, k = (int)((double)w * (double)r->n_run / (double)r->n_todo);
        fprintf(stderr, "\rstudy [%.*s%*s] %zu/%zu designs, %.3g/s, ETA %.0f s ",
                k, "##############################", w - k, "", r->n_done,
                r->n, rate, eta);
        if (done)
            fputc('\n', stderr);
    } else {
        int step = (int)(20.0 * (double)r->n_run / (double)r->n_todo);
        if (step == r->last_step && !done)
            return;
        r->last_step = step;
        fprintf(stderr, "study: %zu/%zu designs (%.0f %%), %.3g designs/s, "
                        "ETA %.0f s\n", r->n_done, r->n,
                100.0 * (double)r->n_done / (double)r->n, rate, eta);
    }
    fflush(stderr);
}

int study_finished(study_run *r, size_t i, char *row)
{
    if (!row)
        return cli_fail("study: out of memory");
    if (r->row[i]) { /* already there: a design is never counted twice */
        free(row);
        return 0;
    }
    if (study_journal_append(r, i, row)) {
        free(row);
        return 1;
    }
    r->row[i] = row;
    r->n_done++;
    r->n_run++;
    progress(r);
    return 0;
}

static int on_design(size_t i, const st_design_metrics *m, void *ctx)
{
    study_run *r = ctx;
    return study_finished(r, i, study_format_row(r, i, m));
}

/* -------------------------------------------------------------- output */

/* The options that change the rows (not --resume, --threads, the report
 * options), for the header and the journal's fingerprint. */
static void header(study_run *r, int argc, char **argv)
{
    static const char *const skip1[] = {"--resume", NULL};
    static const char *const skip2[] = {"-o", "--threads", "--rank", "--where",
                                        "--pareto", "--summary", "--plot",
                                        "--plot-metric", NULL};
    char opts[2048];
    size_t l = 0;
    for (int i = 2; i < argc && l < sizeof opts - 1; i++) {
        int drop = 0;
        for (size_t k = 0; skip1[k]; k++)
            drop |= strcmp(argv[i], skip1[k]) == 0;
        for (size_t k = 0; skip2[k]; k++)
            if (strcmp(argv[i], skip2[k]) == 0 && i + 1 < argc) {
                drop = 1;
                i++;
            }
        if (!drop)
            l += (size_t)snprintf(opts + l, sizeof opts - l, " %s", argv[i]);
    }
    size_t nf;
    const double *f = st_study_freqs(r->st, &nf);
    snprintf(r->header, sizeof r->header,
             "# slabtrack %s study\n# case: %s (%s)\n# options:%s\n"
             "# study: %zu designs over %zu keys; %s formulation%s; %g-%g Hz; "
             "per rail side; totals over the band; levels: vl_* dB re 1e-12 W, "
             "force_db dB re 1 N\n",
             ST_VERSION, r->c.name, r->c.path, opts, r->n, r->n_keys,
             r->formulation == ST_STUDY_MOVING ? "moving" : "stationary",
             r->formulation == ST_STUDY_MOVING
                 ? " (moving-load Green's function; no rail/fastener shares, "
                   "energy balance or deflection: nan)"
                 : "",
             f[0], f[nf - 1]);
}

static int write_csv(study_run *r)
{
    cli_out o;
    int rc = cli_out_open(&o, r->a.out);
    if (rc)
        return rc;
    fputs(r->header, o.fp);
    fprintf(o.fp, "%s\n", r->columns);
    for (size_t i = 0; i < r->n; i++)
        fprintf(o.fp, "%s\n", r->row[i]);
    if ((rc = study_report(r)) != 0) {
        cli_out_abort(&o);
        return rc;
    }
    return cli_out_commit(&o);
}

/* Rank 0's free-free set from rank 1, received during the basis check. */
static const st_bed_modes *received_set(void *ctx)
{
    study_run *r = ctx;
    r->given = study_mpi_bed_recv(r);
    r->have_given = 1;
    return r->given;
}

/* The case, and on rank 0 the plate-basis warning.  With several ranks,
 * rank 1 builds the free-free set meanwhile (alloc_study), so rank 0
 * solves only the check's p ∓ 2 basis and takes p's frequencies from the
 * set it then receives: callgrind, reference case, rank 0's set-up before
 * it waits 1.05 G instructions (both solves) → 0.22 G, rank 1's 0.43 G. */
static int load_case(study_run *r)
{
    if (r->rank != 0)
        return cli_load_case_unchecked(&r->a, &r->c);
    if (r->n_ranks < 2)
        return cli_load_case(&r->a, &r->c);
    if (cli_load_case_unchecked(&r->a, &r->c))
        return 1;
    cli_warn_plate_basis_given(&r->c, received_set, r);
    return 0;
}

static void run_free(study_run *r)
{
    st_bed_modes_free(r->given);
    for (size_t i = 0; r->row && i < r->n; i++)
        free(r->row[i]);
    free(r->row);
    free(r->values);
    free(r->columns);
    st_study_free(r->st);
}

static int compute(study_run *r, int size)
{
    st_error e;
    r->n_todo = r->n - r->n_done;
    r->t0 = now_s();
    if (r->rank == 0 && r->n_done)
        fprintf(stderr, "study: resuming, %zu of %zu designs done\n", r->n_done,
                r->n);
    int rc = study_mpi_run(r, size, &e);
    if (rc == -1) {
        unsigned char *skip = calloc(r->n, 1);
        if (!skip)
            return cli_fail("study: out of memory");
        for (size_t i = 0; i < r->n; i++)
            skip[i] = r->row[i] != NULL;
        rc = st_study_run(r->st, r->values, r->n, skip, on_design, r, &e);
        free(skip);
    }
    if (rc != ST_OK)
        return cli_fail("study: %s", e.msg);
    if (r->rank == 0)
        fprintf(stderr, "study: %zu designs: %zu computed in this run, %zu "
                        "from the journal\n", r->n, r->n_run,
                r->n - r->n_todo);
    return 0;
}

int cmd_study(int argc, char **argv)
{
    static const char *const opts[] = {
        "--grid", "--sample", "--range", "--seed", "--method", "--table",
        "--formulation", "--near", "--bands", "--threads", "--rank", "--where",
        "--pareto", "--summary", "--plot-metric", NULL};
    static const char *const flags[] = {"--no-modes", "--resume", NULL};
    int rank = 0, size = 1;
    if (study_mpi_init(&argc, &argv, &rank, &size))
        return 1;
    study_run *r = calloc(1, sizeof *r);
    static char names[MAX_KEYS][160];
    int rc = r ? 0 : cli_fail("out of memory");
    if (rc == 0) {
        r->jfd = -1;
        r->rank = rank;
        r->n_ranks = size;
        r->tty = isatty(STDERR_FILENO);
        rc = cli_parse(argc, argv, 2, opts, flags, &r->a);
    }
    if (rc == 0 && r->a.help) {
        if (rank == 0)
            fputs(usage, stdout);
    } else if (rc == 0) {
        const char *form = cli_opt(&r->a, "--formulation");
        if (form && strcmp(form, "moving") == 0)
            r->formulation = ST_STUDY_MOVING;
        else if (form && strcmp(form, "stationary") != 0)
            rc = cli_fail("--formulation %s: stationary or moving", form);
        if (rc == 0 && r->formulation == ST_STUDY_MOVING &&
            cli_opt(&r->a, "--near"))
            rc = cli_fail("--near: stationary formulation only");
        if (rc == 0 && !r->a.out)
            rc = cli_fail("study: -o FILE.csv required (the journal of "
                          "finished designs lives beside it)");
        if (rc == 0 && strcmp(r->a.out, "-") == 0)
            rc = cli_fail("study: -o -: give a file (the study is journalled "
                          "beside it)");
        if (rc == 0)
            rc = load_case(r) ||
                 parse_bands(r) ||
                 make_designs(r, names);
        if (rc == 0)
            rc = columns(r);
        if (rc == 0 && !(r->row = calloc(r->n, sizeof *r->row)))
            rc = cli_fail("study: out of memory for %zu designs", r->n);
        if (rc == 0) {
            header(r, argc, argv);
            rc = rank == 0 ? study_journal_open(r, cli_opt(&r->a, "--resume")
                                                       != NULL)
                           : 0;
        }
        study_mpi_bcast_rc(size, &rc);
        if (rc == 0)
            rc = compute(r, size);
        if (rc == 0 && rank == 0)
            rc = write_csv(r);
        if (rank == 0)
            study_journal_close(r, rc == 0);
    }
    if (r)
        run_free(r);
    free(r);
    study_mpi_finalize();
    return rc;
}
