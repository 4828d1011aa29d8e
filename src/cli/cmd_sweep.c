/* src/cli/cmd_sweep.c — `slabtrack sweep`: the design screening.  One row
 * per value of any numeric case key with the summary figures of force,
 * power and modes (st_power_sweep, src/study/sweep.c; docs/POWER.md). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "slabtrack_power.h"
#include "../case/case_impl.h"

static const char usage[] =
    "usage: slabtrack sweep CASE --param SECTION.KEY --from A --to B --n N\n"
    "         [--log] [--near D] [--no-modes] [--threads T]\n"
    "         [--set section.key=value]... [--fmin F] [--fmax F] [--df F]\n"
    "         [--points N] [-o FILE.csv|-] [--plot FILE.png|.svg]\n"
    "Design screening: for N values of the key from A to B (unit suffixes as\n"
    "in the case file; --log: log-spaced values) the case is re-read with\n"
    "--set KEY=value and solved as `slabtrack power` would (stationary\n"
    "formulation, the case's frequencies, totals over the whole band, per\n"
    "rail side).  Columns: value, p2_freqs_hz (';'-separated P2-family\n"
    "eigenfrequencies from the coupling map, or the |F/r| peak of wheel 1 in\n"
    "20-200 Hz if the map is not available or --no-modes), force_rms_n\n"
    "(wheel 1), p_impact_w, p_bed_w, tl_db, then force_rms_max_n,\n"
    "p_bed_near_w, p_rail_w, p_fastener_w, vl_impact_db, vl_bed_db,\n"
    "peak_impact_hz, peak_bed_hz, force_peak_hz, balance_rel.\n"
    "Values run in parallel (OpenMP, --threads T); the rows do not depend on\n"
    "the thread count.  A progress bar is drawn on stderr when it is a\n"
    "terminal.  --plot: impact and track-bed energy against the key, the band\n"
    "to avoid from the coupling analysis shaded.\n"
    "Note: --log spaces the values; with --points it also log-spaces the\n"
    "frequencies.  One key only (a second --param is refused): `slabtrack\n"
    "study --grid KEY=A:B:N[:log]` varies several, under either formulation.\n";

/* cli_parse turns --log into solver.log=1: as given here it spaces the
 * values; keep the override only if --points asks for a log grid too. */
static int take_log(int argc, char **argv, cli_args *a)
{
    int lg = 0, points = 0;
    for (int i = 2; i < argc; i++)
        lg |= strcmp(argv[i], "--log") == 0;
    for (size_t i = 0; i < a->n_sets; i++)
        points |= strncmp(a->sets[i], "solver.points=", 14) == 0;
    if (points)
        return lg;
    size_t k = 0;
    for (size_t i = 0; i < a->n_sets; i++) {
        int given = 0;
        for (int j = 0; j < argc; j++)
            given |= a->sets[i] == argv[j];
        if (given || strcmp(a->sets[i], "solver.log=1") != 0)
            a->sets[k++] = a->sets[i];
    }
    a->n_sets = k;
    return lg;
}

static void progress(size_t done, size_t total, void *ctx)
{
    (void)ctx;
    int w = 40, k = (int)((double)w * (double)done / (double)total);
    fprintf(stderr, "\rsweep [%.*s%*s] %zu/%zu", k,
            "########################################", w - k, "", done, total);
    if (done == total)
        fputc('\n', stderr);
    fflush(stderr);
}

static void write_rows(FILE *fp, const st_sweep *s)
{
    fprintf(fp, "value,p2_freqs_hz,force_rms_n,p_impact_w,p_bed_w,tl_db,"
                "force_rms_max_n,p_bed_near_w,p_rail_w,p_fastener_w,"
                "vl_impact_db,vl_bed_db,peak_impact_hz,peak_bed_hz,"
                "force_peak_hz,balance_rel\n");
    for (size_t i = 0; i < s->n; i++) {
        const st_sweep_row *r = &s->row[i];
        fprintf(fp, "%.9g,", r->value);
        for (size_t k = 0; k < r->n_p2; k++)
            fprintf(fp, "%s%.4f", k ? ";" : "", r->p2_hz[k]);
        fprintf(fp, ",%.9e,%.9e,%.9e,%.6f,%.9e,%.9e,%.9e,%.9e,%.4f,%.4f,"
                    "%.6g,%.6g,%.6g,%.2e\n",
                r->force_rms, r->pt, r->bed, r->tl_db, r->force_rms_max,
                r->bed_near, r->rail, r->fastener, st_power_level_db(r->pt),
                st_power_level_db(r->bed), r->peak_pt_hz, r->peak_bed_hz,
                r->fpeak_hz, r->balance);
    }
}

static int plot(const cli_args *a, const char *key, const char *unit,
                int lg, const st_sweep *s)
{
    char dat[] = "/tmp/slabtrack-sweep-XXXXXX";
    int fd = mkstemp(dat);
    if (fd < 0)
        return cli_fail("--plot: cannot create a temporary file");
    FILE *fp = fdopen(fd, "w");
    for (size_t i = 0; i < s->n; i++) {
        double lb = st_power_level_db(s->row[i].bed);
        fprintf(fp, "%.9g %.6g %.6g %.6g\n", s->row[i].value,
                st_power_level_db(s->row[i].pt), isfinite(lb) ? lb : NAN,
                isfinite(s->row[i].tl_db) ? s->row[i].tl_db : NAN);
    }
    fclose(fp);
    char script[8192];
    int n = snprintf(script, sizeof script,
                     "set multiplot layout 2,1 title 'slabtrack sweep: %s, "
                     "per rail side, totals over the band'\nset grid\n%s\n"
                     "set xrange [%.9g:%.9g]\nset lmargin 10\nset rmargin 24\n"
                     "set key outside right\n", cli_plot_text(key),
                     lg ? "set logscale x" : "",
                     fmin(s->row[0].value, s->row[s->n - 1].value),
                     fmax(s->row[0].value, s->row[s->n - 1].value));
    for (size_t b = 0; b < s->n_bands && n < (int)sizeof script - 300; b++)
        n += snprintf(script + n, sizeof script - (size_t)n,
                      "set object %zu rect from %.9g, graph 0 to %.9g, graph 1 "
                      "behind fc rgb '#f0a0a0' fs solid 0.35 noborder\n",
                      b + 1, s->band[b][0], s->band[b][1]);
    int any_tl = 0;
    for (size_t i = 0; i < s->n; i++)
        any_tl |= isfinite(s->row[i].tl_db);
    n += snprintf(script + n, sizeof script - (size_t)n,
                  "set ylabel 'energy (dB re 1e-12 W)'\nunset xlabel\n"
                  "plot '%s' u 1:2 w lp pt 7 ps 0.5 lw 1.5 t 'impact P_t'%s\n"
                  "set ylabel 'E_{TL} (dB)'\nset xlabel '%s (%s)%s'\n", dat,
                  any_tl ? ", '' u 1:3 w lp pt 7 ps 0.5 lw 1.5 t 'track bed "
                           "P_s'" : "",
                  cli_plot_text(key), unit,
                  s->n_bands ? ", shaded: band to avoid (coupling map)" : "");
    if (any_tl)
        n += snprintf(script + n, sizeof script - (size_t)n,
                      "plot '%s' u 1:4 w lp pt 7 ps 0.5 lw 1.5 t 'E_{TL}'\n",
                      dat);
    else
        n += cli_plot_message_panel(script + n, sizeof script - (size_t)n,
                                    fmin(s->row[0].value, s->row[s->n - 1].value),
                                    fmax(s->row[0].value, s->row[s->n - 1].value),
                                    "no track-bed power (a rigid bed): "
                                    "E_TL is not defined");
    snprintf(script + n, sizeof script - (size_t)n, "unset multiplot\n");
    int rc = cli_gnuplot(a->plot, script);
    unlink(dat);
    return rc;
}

static int write_csv(const cli_args *a, const st_case *c, const st_sweep_opts *o,
                     const char *unit, const st_sweep *s)
{
    cli_out out;
    int rc = cli_out_open(&out, a->out);
    if (rc)
        return rc;
    FILE *fp = out.fp;
    cli_csv_header(fp, a, c);
    fprintf(fp, "# sweep: %s from %.6g to %.6g %s, %zu values%s; stationary "
                "formulation, %g-%g Hz, per rail side; P_s near: within %g m\n",
            o->key, o->values[0], o->values[o->n_values - 1], unit,
            o->n_values, o->log_spacing ? " (log-spaced)" : "", c->solver.fmin,
            c->solver.fmax, o->near_dist);
    if (s->p2_from_modes)
        fprintf(fp, "# p2_freqs_hz: P2-family modes of the coupling map "
                    "(st_cmap_solve, undamped, labels P2*)\n");
    else if (s->note[0])
        fprintf(fp, "# p2_freqs_hz: %s\n", s->note);
    else
        fprintf(fp, "# p2_freqs_hz: peak of |F/r| of wheel 1 in 20-200 Hz "
                    "(--no-modes)\n");
    for (size_t b = 0; b < s->n_bands; b++)
        fprintf(fp, "# band to avoid (coupling map): %s in [%.6g, %.6g] %s\n",
                o->key, s->band[b][0], s->band[b][1], unit);
    write_rows(fp, s);
    double worst = 0.0;
    for (size_t i = 0; i < s->n; i++)
        worst = fmax(worst, s->row[i].balance);
    fprintf(fp, "# energy balance: max |P_t - P_rail - P_fastener - P_s| / P_t "
                "over values and frequencies = %.3e\n", worst);
    if (a->plot && (rc = plot(a, o->key, unit, o->log_spacing, s)) != 0) {
        cli_out_abort(&out);
        return rc;
    }
    return cli_out_commit(&out);
}

int cmd_sweep(int argc, char **argv)
{
    static const char *const opts[] = {"--param", "--from", "--to", "--n",
                                       "--near", "--threads", NULL};
    static const char *const flags[] = {"--no-modes", NULL};
    cli_args a;
    if (cli_parse(argc, argv, 2, opts, flags, &a))
        return 1;
    if (a.help) {
        fputs(usage, stdout);
        return 0;
    }
    int n_param = 0;
    for (int i = 0; i < a.n_opt; i++)
        n_param += strcmp(a.opt_name[i], "--param") == 0;
    if (n_param > 1)
        return cli_fail("--param given %d times: sweep varies one key; for "
                        "several use slabtrack study --grid KEY=FROM:TO:N ...",
                        n_param);
    int lg = take_log(argc, argv, &a);
    st_case c;
    if (cli_load_case(&a, &c))
        return 1;
    const st_case_key *key = NULL;
    double from, to, near = st_case_period(&c);
    int n = 0, nt = 0;
    if (cli_find_key(cli_opt(&a, "--param"), &key) ||
        cli_key_value(&a, "--from", key, &from) || cli_key_value(&a, "--to", key, &to))
        return 1;
    if (!cli_opt(&a, "--n"))
        return cli_fail("--n: option required (number of values >= 1)");
    if (cli_int_opt(&a, "--n", 1, &n) || cli_threads_opt(&a, &nt) ||
        cli_opt_double(&a, "--near", &near, 0))
        return 1;
    if (n > 10000)
        return cli_fail("--n %d: at most 10000 values (each is a full force, "
                        "power and modes computation: seconds each)", n);
    if (lg && !(from > 0.0 && to > 0.0))
        return cli_fail("--log: --from and --to must be > 0 (%g, %g)", from, to);
    if (!(near >= 0.0))
        return cli_fail("--near %g: must be >= 0 m", near);
    double *v = malloc((size_t)n * sizeof *v);
    if (!v)
        return cli_fail("out of memory for %d values", n);
    for (int i = 0; i < n; i++) {
        double u = n > 1 ? (double)i / (double)(n - 1) : 0.0;
        v[i] = lg ? from * pow(to / from, u) : from + (to - from) * u;
    }
    v[n - 1] = n > 1 ? to : from;
    st_sweep_opts o;
    st_sweep_opts_init(&o);
    o.key = cli_opt(&a, "--param");
    o.values = v;
    o.n_values = (size_t)n;
    o.near_dist = near;
    o.n_threads = nt;
    if (cli_opt(&a, "--no-modes"))
        o.modes = 0;
    o.log_spacing = lg;
    if (isatty(STDERR_FILENO))
        o.progress = progress;
    st_sweep *s = NULL;
    st_error e;
    int rc = 0;
    if (st_power_sweep(&c, &o, &s, &e) != ST_OK)
        rc = cli_fail("sweep: %s", e.msg);
    else
        rc = write_csv(&a, &c, &o, st_case_kind_si(key->kind), s);
    st_sweep_free(s);
    free(v);
    return rc;
}
