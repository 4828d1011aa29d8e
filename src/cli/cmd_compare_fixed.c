/* src/cli/cmd_compare_fixed.c — `slabtrack compare` of fixed-point
 * records: accelerometers on the rail, the slab (or the baseplate) as the
 * train passes, beside the prediction of `slabtrack response` at the same
 * points (st_fp_compare_compute, docs/COMPARE.md).  Parses the points and
 * the record, calls the library, prints the spectra, the band levels and
 * the figure. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "compare_cli.h"
#include "slabtrack_compare.h"

#define MAX_POINTS 16

typedef struct {
    size_t n;
    st_at at[MAX_POINTS];
    const char *col[MAX_POINTS];
    char spec[MAX_POINTS][64]; /* "rail:3.115" as given, for the header */
} points;

/* "KIND:X[,Y]=COLUMN" into point k; 1 after the message. */
static int parse_point(const char *s, points *p)
{
    const char *eq = strrchr(s, '=');
    if (!eq || eq[1] == '\0' || (size_t)(eq - s) >= sizeof p->spec[0])
        return cli_fail("--point %s: must be KIND:COORDS=COLUMN (rail:X=COL, "
                        "slab:X,Y=COL, baseplate:X[,Y]=COL)", s);
    size_t k = p->n;
    char *where = p->spec[k], *end;
    memcpy(where, s, (size_t)(eq - s));
    where[eq - s] = '\0';
    p->col[k] = eq + 1;
    st_at *at = &p->at[k];
    const char *num = strchr(where, ':');
    int kind = -1;
    if (num && strncmp(where, "rail:", 5) == 0)
        kind = ST_AT_RAIL;
    else if (num && strncmp(where, "slab:", 5) == 0)
        kind = ST_AT_SLAB;
    else if (num && strncmp(where, "baseplate:", 10) == 0)
        kind = ST_AT_BASEPLATE; /* on a [foundation]; the library refuses
                                 * it on the rigid ground */
    else
        return cli_fail("--point %s: the point must be rail:X, slab:X,Y or "
                        "baseplate:X[,Y]", s);
    at->kind = kind;
    at->x = strtod(num + 1, &end);
    at->y = 0.0;
    int ok = end != num + 1 && isfinite(at->x);
    /* slab:X,Y needs Y; baseplate:X takes an optional ,Y (0: the centre
     * line), as `response --at` does */
    if (ok && (kind == ST_AT_SLAB || (kind == ST_AT_BASEPLATE && *end == ','))) {
        const char *ys = end + 1;
        ok = *end == ',';
        at->y = ok ? strtod(ys, &end) : 0.0;
        ok = ok && end != ys && isfinite(at->y);
    }
    if (!ok || *end != '\0')
        return cli_fail("--point %s: %s", s,
                        kind == ST_AT_RAIL   ? "rail:X needs a number X (m from "
                                               "a slab start)"
                        : kind == ST_AT_SLAB ? "slab:X,Y needs two numbers (m)"
                                             : "baseplate:X[,Y] needs one or "
                                               "two numbers (m)");
    p->n++;
    return 0;
}

static int parse_points(const cli_args *a, points *p)
{
    p->n = 0;
    for (int i = 0; i < a->n_opt; i++) {
        if (strcmp(a->opt_name[i], "--point") != 0)
            continue;
        if (p->n >= MAX_POINTS)
            return cli_fail("--point: at most %d points", MAX_POINTS);
        if (parse_point(a->opt_val[i], p))
            return 1;
    }
    return 0;
}

/* The time column: --time-col, none with --rate, else t_s or time_s
 * (whichever the header has). */
static int time_column(const cli_args *a, const char *path, double *rate,
                       const char **tcol)
{
    *rate = 0.0;
    *tcol = cli_opt(a, "--time-col");
    if (cli_opt(a, "--rate")) {
        if (*tcol)
            return cli_fail("--rate: not with --time-col (a record has a time "
                            "column or a sampling rate)");
        return cli_opt_double(a, "--rate", rate, 1);
    }
    if (*tcol)
        return 0;
    if (cli_record_has(path, "t_s"))
        *tcol = "t_s";
    else if (cli_record_has(path, "time_s"))
        *tcol = "time_s";
    else if (access(path, R_OK) == 0)
        return cli_fail("%s: no time column t_s or time_s in the header: name "
                        "it with --time-col, or give the sampling rate with "
                        "--rate HZ", path);
    else
        *tcol = "t_s"; /* the reader says the file cannot be opened */
    return 0;
}

static int options(const cli_args *a, st_fp_compare_opts *o)
{
    double seg = 0.0;
    if (cli_opt_double(a, "--band-lo", &o->band_lo, 0) ||
        cli_opt_double(a, "--band-hi", &o->band_hi, 0) ||
        cli_opt_double(a, "--seg", &seg, 0) ||
        cli_opt_double(a, "--window", &o->window_s, 0))
        return 1;
    if ((cli_opt(a, "--band-lo") && !(o->band_lo > 0 && o->band_lo < 1e6)) ||
        (cli_opt(a, "--band-hi") && !(o->band_hi > 0 && o->band_hi < 1e6)))
        return cli_fail("--band-lo/--band-hi: frequencies > 0 Hz");
    if (cli_opt(a, "--seg") && (seg != floor(seg) || seg < 8 || seg > 1e9))
        return cli_fail("--seg %g: an integer number of samples >= 8", seg);
    if (cli_opt(a, "--window") && !(o->window_s > 0.0 && o->window_s < 1e6))
        return cli_fail("--window %s: must be a duration > 0 s",
                        cli_opt(a, "--window"));
    o->seg = (size_t)seg;
    o->roughness_only = cli_opt(a, "--roughness-only") != NULL;
    return 0;
}

static void header(FILE *fp, const cli_args *a, const st_case *c,
                   const char *path, const cli_record *rec, const points *p,
                   const st_fp_compare *r)
{
    cli_csv_header(fp, a, c);
    fprintf(fp, "# record: %s, %zu rows, dt %.6g s (%.6g s); Welch: Hann "
                "segments of %zu samples (%.4g Hz bins), %zu segments, 50 %% "
                "overlap: Welch length T_w = %.6g s\n",
            path, rec->n, rec->dt, (double)rec->n * rec->dt, r->seg, r->f[1],
            r->n_seg, r->welch_s);
    const st_response *q = r->pred;
    fprintf(fp, "# prediction: `response` at the points, moving formulation, "
                "%d slab-passing harmonics, f_L = %.5g Hz, %zu wheels, bins of "
                "%.6g Hz, excitation: roughness%s; PSD = ESD/T over the "
                "passage window T = %.6g s (%s)\n",
            q->harmonics, q->fL, q->n_wheels, q->delta,
            q->parametric ? " + parametric" : " only (--roughness-only)",
            r->window_s, cli_opt(a, "--window") ? "--window" : "= T_w");
    for (size_t k = 0; k < p->n; k++)
        fprintf(fp, "# p%zu: %s, column %s, effective duration T_e = %.4g s\n",
                k + 1, p->spec[k], p->col[k], r->t_e[k]);
}

static void write_spectra(FILE *fp, const st_fp_compare *r)
{
    fputs("freq_hz", fp);
    for (size_t k = 0; k < r->n_ch; k++)
        fprintf(fp, ",p%zu_rec_psd,p%zu_pred_psd", k + 1, k + 1);
    fputc('\n', fp);
    for (size_t i = 1; i < r->nb; i++) {
        fprintf(fp, "%.6g", r->f[i]);
        for (size_t k = 0; k < r->n_ch; k++)
            fprintf(fp, ",%.6e,%.6e", r->rec_psd[i * r->n_ch + k],
                    r->pred_psd[i * r->n_ch + k]);
        fputc('\n', fp);
    }
}

static void write_band_lines(FILE *fp, const st_fp_compare *r)
{
    fprintf(fp, "# band,point,nominal_hz,centre_hz,record_db,predicted_db,"
                "diff_db,stat_db,prediction_converged (dB re 1e-6 m/s^2)\n");
    for (size_t k = 0; k < r->n_ch; k++) {
        double worst = 0.0, wfc = 0.0;
        for (size_t b = 0; b < r->n_bands; b++) {
            size_t z = b * r->n_ch + k;
            double fc = st_third_octave_nominal(r->band[b]);
            fprintf(fp, "# band,p%zu,%g,%.5g,%.3f,%.3f,%+.3f,%.3f,%d\n", k + 1,
                    fc, st_third_octave_centre(r->band[b]), r->rec_db[z],
                    r->pred_db[z], r->diff_db[z], r->stat_db[z],
                    r->pred_converged[b]);
            if (fabs(r->diff_db[z]) > fabs(worst))
                worst = r->diff_db[z], wfc = fc;
        }
        fprintf(fp, "# summary: p%zu: worst band difference %+.2f dB at %g Hz\n",
                k + 1, worst, wfc);
    }
    if (r->n_bands && !r->pred_converged[0])
        fprintf(fp, "# prediction: bands with prediction_converged = 0 hold "
                    "fewer than 5 bins of %.4g Hz: NOT converged (up to 3 dB); "
                    "a smaller --df resolves them (docs/RESPONSE.md)\n",
                r->pred->delta);
}

static void write_bands_csv(FILE *fp, const st_fp_compare *r)
{
    fputs("band_hz,centre_hz", fp);
    for (size_t k = 0; k < r->n_ch; k++)
        fprintf(fp, ",p%zu_rec_db,p%zu_pred_db,p%zu_diff_db,p%zu_stat_db",
                k + 1, k + 1, k + 1, k + 1);
    fputs(",pred_converged\n", fp);
    for (size_t b = 0; b < r->n_bands; b++) {
        fprintf(fp, "%g,%.5g", st_third_octave_nominal(r->band[b]),
                st_third_octave_centre(r->band[b]));
        for (size_t k = 0; k < r->n_ch; k++) {
            size_t z = b * r->n_ch + k;
            fprintf(fp, ",%.3f,%.3f,%+.3f,%.3f", r->rec_db[z], r->pred_db[z],
                    r->diff_db[z], r->stat_db[z]);
        }
        fprintf(fp, ",%d\n", r->pred_converged[b]);
    }
}

/* One panel a point: the band levels of the record (with its statistical
 * error) and of the prediction.  User strings (case name, points, columns)
 * go through cli_plot_text. */
static int plot(const cli_args *a, const st_case *c, const points *p,
                const st_fp_compare *r)
{
    char dat[] = "/tmp/slabtrack-plot-XXXXXX";
    int fd = mkstemp(dat);
    if (fd < 0)
        return cli_fail("--plot: cannot create a temporary file");
    int slot = cli_tmp_register(dat);
    FILE *fp = fdopen(fd, "w");
    if (!fp) {
        close(fd);
        unlink(dat);
        cli_tmp_forget(slot);
        return cli_fail("--plot: cannot write a temporary file");
    }
    for (size_t b = 0; b < r->n_bands; b++) {
        fprintf(fp, "%.6g", st_third_octave_centre(r->band[b]));
        for (size_t k = 0; k < r->n_ch; k++) {
            size_t z = b * r->n_ch + k;
            fprintf(fp, " %.4f %.4f %.4f", r->rec_db[z], r->pred_db[z],
                    r->stat_db[z]);
        }
        fputc('\n', fp);
    }
    fclose(fp);
    size_t cap = 1024 + 1024 * r->n_ch;
    char *script = malloc(cap);
    if (!script) {
        unlink(dat);
        cli_tmp_forget(slot);
        return cli_fail("--plot: out of memory");
    }
    double lo, hi, d;
    st_third_octave_edges(r->band[0], &lo, &d);
    st_third_octave_edges(r->band[r->n_bands - 1], &d, &hi);
    int n = snprintf(script, cap, "set multiplot layout %zu,1 title "
                     "'slabtrack compare: %s, %.0f km/h'\nset grid\n"
                     "set logscale x\nset xrange [%g:%g]\n"
                     "set xlabel 'one-third-octave band (Hz)'\n"
                     "set ylabel 'acceleration (dB re 1e-6 m/s^2)'\n"
                     "set key bottom right\n", r->n_ch,
                     cli_plot_text(c->name), 3.6 * c->vehicle.speed, lo, hi);
    for (size_t k = 0; k < r->n_ch; k++) {
        char where[256], col[256];
        snprintf(where, sizeof where, "%s", cli_plot_text(p->spec[k]));
        snprintf(col, sizeof col, "%s", cli_plot_text(p->col[k]));
        int u = 2 + 3 * (int)k;
        n += snprintf(script + n, cap - (size_t)n,
                      "set title '%s (column %s)'\n"
                      "plot '%s' u 1:%d:%d w yerrorbars pt 7 ps 0.6 t "
                      "'record (Welch, ±1 s.d.)', '%s' u 1:%d w lp lw 1.5 "
                      "pt 6 t 'prediction (response)'\n",
                      where, col, dat, u, u + 2, dat, u + 1);
    }
    snprintf(script + n, cap - (size_t)n, "unset multiplot\n");
    int rc = cli_gnuplot(a->plot, script);
    free(script);
    unlink(dat);
    cli_tmp_forget(slot);
    return rc;
}

static int write_out(const cli_args *a, const st_case *c, const char *path,
                     const cli_record *rec, const points *p,
                     const st_fp_compare *r)
{
    cli_out o, bo;
    const char *bp = cli_opt(a, "--bands-out");
    int rc = cli_out_open(&o, a->out);
    if (rc == 0 && bp && (rc = cli_out_open_as(&bo, "--bands-out", bp)) != 0)
        cli_out_abort(&o);
    if (rc)
        return rc;
    header(o.fp, a, c, path, rec, p, r);
    write_spectra(o.fp, r);
    write_band_lines(o.fp, r);
    if (bp) {
        header(bo.fp, a, c, path, rec, p, r);
        write_bands_csv(bo.fp, r);
    }
    if (a->plot && (rc = plot(a, c, p, r)) != 0) {
        if (bp)
            cli_out_abort(&bo);
        cli_out_abort(&o);
        return rc;
    }
    if (bp && (rc = cli_out_commit(&bo)) != 0) {
        cli_out_abort(&o);
        return rc;
    }
    return cli_out_commit(&o);
}

int cmd_compare_fixed(const cli_args *a, const st_case *c, const char *path)
{
    points p;
    if (parse_points(a, &p))
        return 1;
    st_error e;
    if (st_response_check(c, p.at, p.n, &e) != ST_OK)
        return cli_fail("--point: %s", e.msg);
    st_fp_compare_opts o;
    st_fp_compare_opts_init(&o);
    double rate;
    const char *tcol;
    if (options(a, &o) || time_column(a, path, &rate, &tcol))
        return 1;
    cli_record rec;
    if (cli_record_read("--time-domain", path, tcol, rate, p.col, p.n, &rec))
        return 1;
    st_fp_record in = {.n = rec.n, .dt = rec.dt, .n_ch = p.n, .at = p.at,
                       .accel = (const double *const *)rec.x};
    cli_progress pr;
    if (cli_progress_init(&pr, a)) {
        o.progress = cli_progress_step;
        o.progress_ctx = &pr;
    }
    st_fp_compare *r = NULL;
    int rc = st_fp_compare_compute(c, &in, &o, &r, &e);
    cli_progress_end(&pr);
    if (rc != ST_OK)
        rc = cli_fail("%s:%ld: %s", path, rec.last_line, e.msg);
    else {
        if (r->narrowed)
            fprintf(stderr, "slabtrack compare: note: %s: the bands are "
                    "narrowed to %g-%g Hz, what the record carries\n", path,
                    st_third_octave_nominal(r->band[0]),
                    st_third_octave_nominal(r->band[r->n_bands - 1]));
        rc = write_out(a, c, path, &rec, &p, r);
    }
    st_fp_compare_free(r);
    cli_record_free(&rec);
    return rc;
}
