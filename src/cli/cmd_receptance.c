/* src/cli/cmd_receptance.c — `slabtrack receptance`: the rail receptance of
 * the infinite periodic track between two positions, over frequency. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "first_error.h"

static const char usage[] =
    "usage: slabtrack receptance CASE --force-at X [--response-at Y]\n"
    "         [--loading symmetric|single] [--rail left|right]\n"
    "         [--response-rail left|right] [--set section.key=value]...\n"
    "         [--fmin F] [--fmax F] [--df F | --points N [--log]]\n"
    "         [-o FILE.csv|-] [--plot FILE.png|.svg]\n"
    "Rail receptance (m/N) of the infinite periodic track: deflection at Y per\n"
    "unit force at X (m from a slab start).  Symmetric loading (default): a\n"
    "unit force on each rail at X, deflection of one rail.  Single: a force on\n"
    "--rail only, response on --response-rail (default the same rail).\n"
    "Columns: freq_hz, re, im, abs, phase_deg.\n";

static int rail_side(const char *opt, const char *v, int *out)
{
    if (!v)
        return 0;
    if (strcmp(v, "left") == 0)
        *out = ST_RAIL_LEFT;
    else if (strcmp(v, "right") == 0)
        *out = ST_RAIL_RIGHT;
    else
        return cli_fail("%s %s: must be left or right", opt, v);
    return 0;
}

static int compute(const st_track *t, const cli_freqs *g, st_loading lo,
                   st_point fp, st_point rp, double complex *a)
{
    st_first_error fe;
    st_first_error_init(&fe);
#pragma omp parallel
    {
        st_rec_ws *ws = st_rec_ws_alloc(t, 1);
        st_error e = {0};
#pragma omp for schedule(static)
        for (size_t i = 0; i < g->n; i++) {
            if (st_first_error_skip(&fe, i))
                continue;
            int rc = ws ? st_receptance_eval(t, g->f[i], lo, &fp, 1, &rp, 1, ws,
                                             &a[i], &e)
                        : ST_ERROR_SET(&e, ST_ENOMEM, "out of memory");
            if (rc != ST_OK)
                st_first_error_set(&fe, i, &e);
        }
        st_rec_ws_free(ws);
    }
    if (st_first_error_failed(&fe))
        return cli_fail("receptance at %g Hz: %s",
                        g->f[st_first_error_index(&fe)], fe.err.msg);
    return 0;
}

static int plot(const cli_args *a, const st_case *c, const cli_freqs *g,
                const double complex *al, double x, double y)
{
    char dat[] = "/tmp/slabtrack-plot-XXXXXX";
    int fd = mkstemp(dat);
    if (fd < 0)
        return cli_fail("--plot: cannot create a temporary file");
    FILE *fp = fdopen(fd, "w");
    for (size_t i = 0; i < g->n; i++)
        fprintf(fp, "%.6g %.6e %.3f\n", g->f[i], cabs(al[i]),
                carg(al[i]) * 180.0 / M_PI);
    fclose(fp);
    char script[4096];
    snprintf(script, sizeof script,
             "set multiplot layout 2,1 title 'slabtrack receptance: %s, force "
             "at x = %.3f m, response at x = %.3f m'\n"
             "set grid\nset logscale xy\nset format y '10^{%%L}'\n"
             "set ylabel '|{/Symbol a}| (m/N)'\nunset xlabel\n"
             "plot '%s' u 1:2 w l lw 2 lc rgb '#1f4e9c' notitle\n"
             "unset logscale y\nset format y '%%g'\nset yrange [-180:0]\n"
             "set ytics 45\nset ylabel 'phase (deg)'\nset xlabel 'frequency (Hz)'\n"
             "plot '%s' u 1:3 w l lw 2 lc rgb '#b03a2e' notitle\n"
             "unset multiplot\n",
             cli_plot_text(c->name), x, y, dat, dat);
    int rc = cli_gnuplot(a->plot, script);
    unlink(dat);
    return rc;
}

static void summary(FILE *fp, const cli_freqs *g, const double complex *al)
{
    size_t ipk = 0;
    for (size_t i = 1; i < g->n; i++)
        if (cabs(al[i]) > cabs(al[ipk]))
            ipk = i;
    fprintf(fp, "# summary: peak |alpha| = %.4e m/N at %.2f Hz; "
                "|alpha| at %.2f Hz = %.4e m/N\n",
            cabs(al[ipk]), g->f[ipk], g->f[0], cabs(al[0]));
}

int cmd_receptance(int argc, char **argv)
{
    static const char *const opts[] = {"--force-at", "--response-at", "--rail",
                                       "--response-rail", "--loading", NULL};
    cli_args a;
    if (cli_parse(argc, argv, 2, opts, NULL, &a))
        return 1;
    if (a.help) {
        fputs(usage, stdout);
        return 0;
    }
    double x, y;
    if (cli_opt_double(&a, "--force-at", &x, 1))
        return 1;
    y = x;
    if (cli_opt_double(&a, "--response-at", &y, 0))
        return 1;
    st_loading lo = ST_LOAD_SYMMETRIC;
    const char *ls = cli_opt(&a, "--loading");
    if (ls && strcmp(ls, "single") == 0)
        lo = ST_LOAD_SINGLE;
    else if (ls && strcmp(ls, "symmetric") != 0)
        return cli_fail("--loading %s: must be symmetric or single", ls);
    int rf = ST_RAIL_LEFT, rr;
    if (rail_side("--rail", cli_opt(&a, "--rail"), &rf))
        return 1;
    rr = rf;
    if (rail_side("--response-rail", cli_opt(&a, "--response-rail"), &rr))
        return 1;
    st_case c;
    if (cli_load_case(&a, &c))
        return 1;
    cli_freqs g;
    if (cli_freq_grid(&c, &g))
        return 1;
    st_track *t;
    st_error err;
    if (st_track_alloc(&c, &t, &err) != ST_OK) {
        cli_freqs_free(&g);
        return cli_fail("%s", err.msg);
    }
    double complex *al = malloc(g.n * sizeof *al);
    int rc = al ? compute(t, &g, lo, (st_point){x, rf}, (st_point){y, rr}, al)
                : cli_fail("out of memory");
    cli_out o;
    if (rc == 0 && (rc = cli_out_open(&o, a.out)) == 0) {
        cli_csv_header(o.fp, &a, &c);
        fprintf(o.fp, "# loading: %s, force at x = %g m (%s rail), response at "
                      "x = %g m (%s rail)\n",
                lo == ST_LOAD_SYMMETRIC ? "symmetric" : "single", x,
                rf ? "right" : "left", y, rr ? "right" : "left");
        fprintf(o.fp, "freq_hz,re,im,abs,phase_deg\n");
        for (size_t i = 0; i < g.n; i++)
            fprintf(o.fp, "%.6g,%.9e,%.9e,%.9e,%.4f\n", g.f[i], creal(al[i]),
                    cimag(al[i]), cabs(al[i]), carg(al[i]) * 180.0 / M_PI);
        summary(o.fp, &g, al);
        if (a.plot && (rc = plot(&a, &c, &g, al, x, y)) != 0)
            cli_out_abort(&o);
        else
            rc = cli_out_commit(&o);
    }
    free(al);
    cli_freqs_free(&g);
    st_track_free(t);
    return rc;
}
