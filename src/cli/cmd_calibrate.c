/* src/cli/cmd_calibrate.c — `slabtrack calibrate`: fit case keys of the
 * track bed to measured modes (docs/CALIBRATION.md).  The report goes to
 * stdout; -o writes the case file with the fitted values. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"

#define MAX_FIT_KEYS 16

static const char usage[] =
    "usage: slabtrack calibrate CASE --sensors S.csv --modes M.csv\n"
    "         --fit KEY[:LO:HI][,KEY[:LO:HI]]... [--mac-min M] [--mac-weight W]\n"
    "         [--free] [--max-iter N] [--set section.key=value]...\n"
    "         [-o FILE.ini] [--plot FILE.png|.svg] [--progress]\n"
    "Pairs the measured modes with the track-bed modes of the case by MAC at\n"
    "the sensors (threshold M, default 0.8; MACs within 0.02: the nearer\n"
    "frequency) and fits the keys (numeric case keys, bounds with unit\n"
    "suffixes, default a decade either side) by a trust-region least-squares\n"
    "fit of the relative frequency errors (plus W (1 - MAC) terms), in\n"
    "ln(key), re-pairing as the model moves.  --free: the measured unit was\n"
    "free-free.  Report (stdout): per measured mode before/after, fitted\n"
    "values, standard errors, correlations, condition, identifiability.\n"
    "-o: the case file with the fitted values (comments kept).  --plot: the\n"
    "error per mode before/after and the MAC matrix after.  Progress (the\n"
    "pass and model evaluations) on stderr when it is a terminal, or with\n"
    "--progress: in a log, a line per 2 % of the evaluations' bound (the\n"
    "optimiser's budget, tightened as the fit goes), at each pass and at\n"
    "the end, with the ETA from that bound; never in the report.\n";

static int parse_fit(const char *list, const st_case *c, st_calib_key *keys,
                     size_t *n)
{
    char buf[2048];
    if (!list)
        return cli_fail("--fit: option required (see slabtrack calibrate --help)");
    if (strlen(list) >= sizeof buf)
        return cli_fail("--fit: too long");
    snprintf(buf, sizeof buf, "%s", list);
    *n = 0;
    for (char *s = strtok(buf, ","); s; s = strtok(NULL, ",")) {
        st_error err;
        if (*n == MAX_FIT_KEYS)
            return cli_fail("--fit: more than %d keys", MAX_FIT_KEYS);
        if (st_calib_key_parse(s, c, &keys[*n], &err))
            return cli_fail("--fit %s: %s", s, err.msg);
        (*n)++;
    }
    if (!*n)
        return cli_fail("--fit '%s': no key", list);
    return 0;
}

static void mode_cols(FILE *fp, const st_calib_state *s, const st_measured *m,
                      size_t j)
{
    int i = s->pair[j];
    if (i < 0) {
        fputs(",,unpaired,,,", fp);
        return;
    }
    fprintf(fp, ",%d,%s,%.6f,%.4f,%.4f", i + 1, s->label[i], s->f_model[i],
            100.0 * s->err[j], s->mac[j + (size_t)i * m->n_modes]);
}

static void unpaired_model(FILE *fp, const char *when, const st_calib_state *s,
                           const st_measured *m)
{
    double fhi = 0.0;
    for (size_t j = 0; j < m->n_modes; j++)
        fhi = fmax(fhi, m->freq_hz[j]);
    fprintf(fp, "# model modes up to the highest measured frequency without "
                "a measured partner (%s):", when);
    int any = 0;
    for (size_t i = 0; i < s->n_model && s->f_model[i] <= fhi; i++) {
        int used = 0;
        for (size_t j = 0; j < m->n_modes; j++)
            used |= s->pair[j] == (int)i;
        if (!used && s->f_model[i] >= ST_CALIB_MIN_HZ) {
            fprintf(fp, " %zu %s %.2f Hz;", i + 1, s->label[i], s->f_model[i]);
            any = 1;
        }
    }
    fprintf(fp, "%s\n", any ? "" : " none");
}

/* The free–free basis is truncated at slab.f_max: supported modes near
 * the top are not converged (docs/TRACK_BED.md). */
static int above_basis(const st_case *c, const st_measured *m, double *fhi)
{
    *fhi = 0.0;
    for (size_t j = 0; j < m->n_modes; j++)
        *fhi = fmax(*fhi, m->freq_hz[j]);
    return c->slab.model != ST_BED_FILE && *fhi > 0.8 * c->slab.f_max;
}

static void report(FILE *fp, const st_case *c, const st_calib_key *keys,
                   const st_calib_result *r, const st_measured *m,
                   const st_calib_opts *o)
{
    double fhi;
    if (above_basis(c, m, &fhi))
        fprintf(fp, "# WARNING: measured modes up to %g Hz reach 0.8 "
                    "slab.f_max = %g Hz, where the free-free basis is "
                    "truncated: raise slab.f_max (--set slab.f_max=...)\n",
                fhi, c->slab.f_max);
    fprintf(fp, "# pairing: MAC >= %g at %zu sensors, ties within %g by "
                "frequency; paired %zu of %zu measured modes before, %zu "
                "after\n", o->mac_min, m->n_sensors, ST_CALIB_TIE_MAC,
            r->before.n_paired, m->n_modes, r->after.n_paired);
    fprintf(fp, "# fit: trust region (Levenberg-Marquardt) in ln(key), %d "
                "iterations, %d pairing pass(es), %d model evaluations "
                "(%d free-free solves, the rest re-supported), %s\n",
            r->iterations, r->passes, r->evaluations, r->full_solves,
            r->converged ? "converged" : "NOT converged");
    fprintf(fp, "# max |error| of the paired modes: before %.3f %%, after "
                "%.3f %%; rms weighted residual after %.3g\n",
            100.0 * r->before.max_abs_err, 100.0 * r->after.max_abs_err,
            r->rms);
    fprintf(fp, "# key, start, fitted, std_error, std_error_pct, lower, "
                "upper, at_bound\n");
    for (size_t k = 0; k < r->n_keys; k++) {
        char se[64], pct[64];
        if (isinf(r->std_err[k]))
            snprintf(se, sizeof se, "not identifiable");
        else if (isnan(r->std_err[k]))
            snprintf(se, sizeof se, "n/a (as many modes as keys)");
        else
            snprintf(se, sizeof se, "%.4g", r->std_err[k]);
        if (isfinite(r->std_err[k]))
            snprintf(pct, sizeof pct, "%.3g", 100.0 * r->std_err[k] / r->value[k]);
        else
            snprintf(pct, sizeof pct, "-");
        fprintf(fp, "#   %s, %.6g, %.6g, %s, %s, %.4g, %.4g, %s\n",
                keys[k].key, r->start[k], r->value[k], se, pct, keys[k].lo,
                keys[k].hi, r->at_bound[k] < 0   ? "LOWER"
                            : r->at_bound[k] > 0 ? "UPPER"
                                                 : "no");
    }
    fprintf(fp, "# correlation matrix of the fitted ln(key):\n");
    for (size_t k = 0; k < r->n_keys; k++) {
        fprintf(fp, "#  ");
        for (size_t l = 0; l < r->n_keys; l++) {
            double ckl = r->corr[k + l * r->n_keys];
            if (isnan(ckl))
                fprintf(fp, "       -"); /* not identifiable */
            else
                fprintf(fp, " %+.4f", ckl);
        }
        fputc('\n', fp);
    }
    fprintf(fp, "# condition number of the Jacobian (ln key): %.4g\n", r->cond);
    if (!r->identifiable)
        fprintf(fp, "# WARNING: %s\n", r->warning);
    unpaired_model(fp, "before", &r->before, m);
    unpaired_model(fp, "after", &r->after, m);
    fprintf(fp, "measured,freq_hz,weight,model_before,label_before,"
                "freq_before_hz,error_before_pct,mac_before,model_after,"
                "label_after,freq_after_hz,error_after_pct,mac_after\n");
    for (size_t j = 0; j < m->n_modes; j++) {
        fprintf(fp, "%zu,%.6f,%g", j + 1, m->freq_hz[j], m->weight[j]);
        mode_cols(fp, &r->before, m, j);
        mode_cols(fp, &r->after, m, j);
        fputc('\n', fp);
    }
}

/* Temporary data file for gnuplot; NULL on failure. */
static FILE *tmp_data(char *name)
{
    int fd = mkstemp(name);
    return fd < 0 ? NULL : fdopen(fd, "w");
}

static int plot(const cli_args *a, const st_case *c, const st_calib_result *r,
                const st_measured *m)
{
    char err_dat[] = "/tmp/slabtrack-calib-XXXXXX";
    char mac_dat[] = "/tmp/slabtrack-calib-XXXXXX";
    FILE *fe = tmp_data(err_dat), *fm = fe ? tmp_data(mac_dat) : NULL;
    if (!fe || !fm) {
        if (fe) {
            fclose(fe);
            unlink(err_dat);
        }
        return cli_fail("--plot: cannot create a temporary file");
    }
    const st_calib_state *s = &r->after;
    double fhi = 0.0;
    for (size_t j = 0; j < m->n_modes; j++) {
        fhi = fmax(fhi, m->freq_hz[j]);
        fprintf(fe, "%zu %g %g\n", j + 1,
                isnan(r->before.err[j]) ? NAN : 100.0 * r->before.err[j],
                isnan(s->err[j]) ? NAN : 100.0 * s->err[j]);
    }
    size_t nm = 0; /* model modes up to 1.2 × the highest measured one */
    while (nm < s->n_model && s->f_model[nm] <= 1.2 * fhi)
        nm++;
    if (nm == 0)
        nm = 1;
    for (size_t j = 0; j < m->n_modes; j++) {
        for (size_t i = 0; i < nm && i < s->n_model; i++)
            fprintf(fm, "%s%.4f", i ? " " : "", s->mac[j + i * m->n_modes]);
        fputc('\n', fm);
    }
    fclose(fe);
    fclose(fm);
    char script[4096];
    snprintf(script, sizeof script,
             "set multiplot layout 1,2 title 'slabtrack calibrate: %s'\n"
             "set grid\nset xlabel 'measured mode'\n"
             "set ylabel 'frequency error, model - measured (%%)'\n"
             "set key top right\nset xzeroaxis lt -1\n"
             "plot '%s' u 1:2 w p pt 6 ps 1.5 lc rgb '#c03030' t 'before', "
             "'' u 1:3 w p pt 7 ps 1.2 lc rgb '#2040a0' t 'after'\n"
             "unset grid\nset xlabel 'model mode (after)'\n"
             "set ylabel 'measured mode'\nset cblabel 'MAC'\n"
             "set cbrange [0:1]\nset palette defined (0 'white', 1 '#2040a0')\n"
             "set xrange [0.5:%zu.5]\nset yrange [0.5:%zu.5]\n"
             "plot '%s' matrix u ($1+1):($2+1):3 with image notitle\n"
             "unset multiplot\n",
             cli_plot_text(c->name), err_dat, nm, m->n_modes, mac_dat);
    int rc = cli_gnuplot(a->plot, script);
    unlink(err_dat);
    unlink(mac_dat);
    return rc;
}

/* -o: the case file with the fitted values. */
static int write_case(const char *path, const st_case *c,
                      const st_calib_key *keys, const st_calib_result *r)
{
    FILE *fp = fopen(c->path, "rb");
    if (!fp)
        return cli_fail("-o %s: cannot re-read the case %s", path, c->path);
    char *text = NULL;
    size_t len = 0, cap = 0, n;
    char chunk[8192];
    while ((n = fread(chunk, 1, sizeof chunk, fp)) > 0) {
        if (len + n > cap) {
            cap = 2 * (len + n);
            char *p = realloc(text, cap);
            if (!p) {
                free(text);
                fclose(fp);
                return cli_fail("-o %s: out of memory", path);
            }
            text = p;
        }
        memcpy(text + len, chunk, n);
        len += n;
    }
    fclose(fp);
    char *out = NULL;
    st_error err;
    int rc = st_case_text_update(text, len, keys, r->value, r->n_keys, &out,
                                 &err);
    free(text);
    if (rc)
        return cli_fail("-o %s: %s", path, err.msg);
    cli_out o;
    if ((rc = cli_out_open(&o, path)) == 0) {
        fputs(out, o.fp);
        rc = cli_out_commit(&o);
    }
    free(out);
    return rc;
}

/* The fit's progress on stderr: done of at most (the library's bound of
 * the total, tightened as the fit goes) with an ETA from that bound,
 * rewritten in place on a terminal; else (--progress) a line per 2 % of
 * the bound, at each pass and at the end, for batch logs. */
typedef struct {
    int tty, shown, last_bucket, last_pass;
    double t0;
} progress_state;

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void progress(int evaluations, int at_most, int pass, void *ctx)
{
    progress_state *p = ctx;
    int bucket = at_most > 0 ? (int)(50.0 * evaluations / at_most) : 50;
    if (!p->tty && bucket == p->last_bucket && pass == p->last_pass &&
        evaluations < at_most)
        return;
    p->last_bucket = bucket, p->last_pass = pass;
    double t = now_s() - p->t0;
    double eta = evaluations > 0 ? t / evaluations * (at_most - evaluations)
                                 : 0.0;
    if (p->tty)
        fprintf(stderr, "\rcalibrate [%-25.*s] pass %d, %d of at most %d "
                "model evaluations, ETA at most %.0f s ", bucket / 2,
                "#########################", pass, evaluations, at_most, eta);
    else
        fprintf(stderr, "calibrate: pass %d, %d of at most %d model "
                "evaluations (%.0f %%), ETA at most %.0f s\n", pass,
                evaluations, at_most, 100.0 * evaluations / at_most, eta);
    p->shown = 1;
    fflush(stderr);
}

int cmd_calibrate(int argc, char **argv)
{
    static const char *const opts[] = {"--sensors", "--modes", "--fit",
                                       "--mac-min", "--mac-weight",
                                       "--max-iter", NULL};
    static const char *const flags[] = {"--free", "--progress", NULL};
    cli_args a;
    if (cli_parse(argc, argv, 2, opts, flags, &a))
        return 1;
    if (a.help) {
        fputs(usage, stdout);
        return 0;
    }
    if (a.out && strcmp(a.out, "-") == 0)
        return cli_fail("-o -: the report goes to stdout; -o takes the name "
                        "of the updated case file");
    st_calib_opts o;
    st_calib_opts_init(&o);
    o.free_free = cli_opt(&a, "--free") != NULL;
    progress_state ps = {isatty(STDERR_FILENO), 0, -1, 0, now_s()};
    if (ps.tty || cli_opt(&a, "--progress")) {
        o.progress = progress;
        o.progress_ctx = &ps;
    }
    if (cli_opt_double(&a, "--mac-min", &o.mac_min, 0) ||
        cli_opt_double(&a, "--mac-weight", &o.mac_weight, 0) ||
        cli_int_opt(&a, "--max-iter", 1, &o.max_iter))
        return 1;
    if (!(o.mac_min > 0.0 && o.mac_min <= 1.0))
        return cli_fail("--mac-min %g: must be in (0, 1]", o.mac_min);
    if (!(o.mac_weight >= 0.0) || !isfinite(o.mac_weight))
        return cli_fail("--mac-weight %g: must be >= 0", o.mac_weight);
    const char *sp = cli_opt(&a, "--sensors"), *mp = cli_opt(&a, "--modes");
    if (!sp || !mp)
        return cli_fail("%s: option required (see slabtrack calibrate --help)",
                        sp ? "--modes" : "--sensors");
    st_case c;
    if (cli_load_case(&a, &c))
        return 1;
    st_calib_key keys[MAX_FIT_KEYS];
    size_t nk = 0;
    if (parse_fit(cli_opt(&a, "--fit"), &c, keys, &nk))
        return 1;
    st_sensors *s = NULL;
    st_measured *m = NULL;
    st_calib_result *r = NULL;
    st_error err;
    int rc = cli_load_sensors("--sensors", sp, &c, &s);
    if (!rc)
        rc = cli_load_measured("--modes", mp, s, &m);
    if (!rc) {
        int st = st_calibrate(&c, s, m, keys, nk, &o, &r, &err);
        if (ps.tty && ps.shown)
            fputc('\n', stderr); /* end the line rewritten in place */
        if (st)
            rc = cli_fail("%s", err.msg);
    }
    if (!rc && !r->converged)
        rc = cli_fail("calibrate: the fit did not converge in %d iterations "
                      "(max |error| %.3g %%); raise --max-iter or check the "
                      "bounds and the pairing", r->iterations,
                      100.0 * r->after.max_abs_err);
    if (!rc && a.plot)
        rc = plot(&a, &c, r, m);
    if (!rc && a.out)
        rc = write_case(a.out, &c, keys, r);
    if (!rc) {
        cli_csv_header(stdout, &a, &c);
        report(stdout, &c, keys, r, m, &o);
        if (!r->identifiable)
            fprintf(stderr, "calibrate: warning: %s\n", r->warning);
        rc = fflush(stdout) == 0 ? 0 : cli_fail("stdout: write error");
    }
    st_calib_result_free(r);
    st_measured_free(m);
    st_sensors_free(s);
    return rc;
}
