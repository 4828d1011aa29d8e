/* src/cli/cmd_coupling_map.c — `slabtrack coupling-map`: the coupled modes
 * of the finite model over a sweep of one case key, tracked by MAC, the
 * intermodulation index and the band of the key to avoid (docs/MODES.md,
 * st_cmap_solve in src/study/coupling_map.c). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "slabtrack_modal.h"
#include "../case/case_impl.h"

static const char usage[] =
    "usage: slabtrack coupling-map CASE --param SECTION.KEY --from A --to B\n"
    "         --n N [--log] [--fmax F] [--threshold T] [--mac-min M]\n"
    "         [--units U] [--elements-per-span E] [--threads P]\n"
    "         [--set section.key=value]... [-o FILE.csv|-] [--plot FILE.png|.svg]\n"
    "         [--progress]\n"
    "The undamped coupled modes (as `slabtrack modes --undamped`) up to F\n"
    "(default 200 Hz) at N values of the key from A to B (unit suffixes as in\n"
    "the case file; --log: log-spaced), tracked across the sweep by the modal\n"
    "assurance criterion (a branch continues with MAC >= M, default 0.3).\n"
    "isolating_layer.k re-supports the free-free track-bed modes per value;\n"
    "any other key re-reads the case with --set KEY=value.  Intermodulation\n"
    "index I = max over the P2-family modes of 4 (e_wheel + e_rail) e_bed;\n"
    "the band to avoid is where I > T (default 0.5), in the # summary and\n"
    "shaded on the figure.  P: OpenMP threads (default: OMP_NUM_THREADS).\n"
    "Columns: value, branch, freq_hz, e_wheel, e_rail, e_bed, mac, index, label.\n";

/* --log is turned into solver.log=1 by cli_parse: look for it as given
 * (drop_log removes that override: here --log spaces the values, not the
 * frequencies); and for an explicit --fmax (else the map's own default,
 * not solver.fmax). */
static void drop_log(int argc, char **argv, cli_args *a)
{
    size_t k = 0;
    for (size_t i = 0; i < a->n_sets; i++) {
        int given = 0; /* a --set of the command line, not from --log */
        for (int j = 0; j < argc; j++)
            given |= a->sets[i] == argv[j];
        if (given || strcmp(a->sets[i], "solver.log=1") != 0)
            a->sets[k++] = a->sets[i];
    }
    a->n_sets = k;
}

static void scan_args(int argc, char **argv, const cli_args *a, int *lg,
                      int *fmax_given)
{
    *lg = *fmax_given = 0;
    for (int i = 2; i < argc; i++)
        if (strcmp(argv[i], "--log") == 0)
            *lg = 1;
    for (size_t i = 0; i < a->n_sets; i++)
        if (strncmp(a->sets[i], "solver.fmax=", 12) == 0)
            *fmax_given = 1;
}

static void write_csv(FILE *fp, const cli_args *a, const st_case *c,
                      const st_cmap_opts *o, const st_cmap *m)
{
    cli_csv_header(fp, a, c);
    fprintf(fp, "# coupling map: %s from %.6g to %.6g, %zu values%s; undamped "
                "modes up to %g Hz; %zu DOFs at the first value; %s\n",
            o->key, o->values[0], o->values[o->n_values - 1], o->n_values,
            o->log_spacing ? " (log-spaced)" : "", o->f_max, m->n_dof,
            m->resupported ? "free-free track-bed modes solved once, "
                             "re-supported per value"
                           : "case re-read and model rebuilt per value");
    fprintf(fp, "# tracking: mass-weighted MAC of physical displacements "
                "(wheel, rail nodes, track-bed grid) between consecutive "
                "values, greedy best match, MAC >= %g; %zu branches\n",
            o->mac_min, m->n_branches);
    fprintf(fp, "# index: I = max over P2-family modes of 4 (e_wheel + "
                "e_rail) e_bed (1: energy shared equally with the track bed, "
                "0: not shared); threshold %g\n", o->threshold);
    fprintf(fp, "value,branch,freq_hz,e_wheel,e_rail,e_bed,mac,index,label\n");
    for (size_t i = 0; i < m->n_points; i++) {
        const st_cmap_point *p = &m->pt[i];
        fprintf(fp, "%.6g,%zu,%.4f,%.5f,%.5f,%.5f,", m->values[p->value],
                p->branch + 1, p->freq_hz, p->e_wheel, p->e_rail, p->e_bed);
        if (isnan(p->mac))
            fprintf(fp, ",");
        else
            fprintf(fp, "%.5f,", p->mac);
        fprintf(fp, "%.5f,%s\n", m->index[p->value], p->label);
    }
    size_t imax = 0;
    for (size_t i = 1; i < m->n_values; i++)
        if (m->index[i] > m->index[imax])
            imax = i;
    fprintf(fp, "# summary: intermodulation index max %.4f at %s = %.6g\n",
            m->index[imax], o->key, m->values[imax]);
    if (m->n_bands == 0)
        fprintf(fp, "# summary: band to avoid (I > %g): none in the sweep\n",
                o->threshold);
    for (size_t b = 0; b < m->n_bands; b++)
        fprintf(fp, "# summary: band to avoid (I > %g): %s from %.6g%s to "
                    "%.6g%s\n", o->threshold, o->key, m->band[b][0],
                m->band_open[b][0] ? " (sweep start: may extend below)" : "",
                m->band[b][1],
                m->band_open[b][1] ? " (sweep end: may extend above)" : "");
}

/* Data blocks: 0 branches as curves, 1 all points, 2 P2 family, 3 index. */
static void plot_data(FILE *fp, const st_cmap *m)
{
    for (size_t b = 0; b < m->n_branches; b++) {
        for (size_t i = 0; i < m->n_points; i++)
            if (m->pt[i].branch == b)
                fprintf(fp, "%.6g %.4f\n", m->values[m->pt[i].value],
                        m->pt[i].freq_hz);
        fprintf(fp, "\n");
    }
    fprintf(fp, "\n");
    for (size_t i = 0; i < m->n_points; i++)
        fprintf(fp, "%.6g %.4f %.4f\n", m->values[m->pt[i].value],
                m->pt[i].freq_hz, m->pt[i].e_bed);
    fprintf(fp, "\n\n");
    int any = 0;
    for (size_t i = 0; i < m->n_points; i++)
        if (strncmp(m->pt[i].label, "P2", 2) == 0) {
            fprintf(fp, "%.6g %.4f\n", m->values[m->pt[i].value],
                    m->pt[i].freq_hz);
            any = 1;
        }
    if (!any)
        fprintf(fp, "nan nan\n");
    fprintf(fp, "\n\n");
    for (size_t i = 0; i < m->n_values; i++)
        fprintf(fp, "%.6g %.5f\n", m->values[i], m->index[i]);
}

static int plot(const cli_args *a, const st_case *c, const st_cmap_opts *o,
                const st_cmap *m, const char *unit)
{
    char dat[] = "/tmp/slabtrack-cmap-XXXXXX";
    int fd = mkstemp(dat);
    if (fd < 0)
        return cli_fail("--plot: cannot create a temporary file");
    FILE *fp = fdopen(fd, "w");
    plot_data(fp, m);
    fclose(fp);
    char script[16384];
    int n = snprintf(script, sizeof script,
                     "set termoption noenhanced\n"
                     "set lmargin at screen 0.08\nset rmargin at screen 0.86\n"
                     "set multiplot title 'slabtrack coupling-map: "
                     "%s, %s (shaded: band to avoid, index > %g)'\n"
                     "%s\nset xrange [%.6g:%.6g]\nset grid\n"
                     "set palette defined (0 '#2c7bb6', 0.5 '#ffffbf', 1 "
                     "'#d7191c')\nset cbrange [0:1]\n",
                     cli_plot_plain(c->name), o->key /* a key of the table */,
                     o->threshold,
                     o->log_spacing ? "set logscale x" : "",
                     fmin(m->values[0], m->values[m->n_values - 1]),
                     fmax(m->values[0], m->values[m->n_values - 1]));
    for (size_t b = 0; b < m->n_bands && n > 0 && (size_t)n < sizeof script; b++)
        n += snprintf(script + n, sizeof script - (size_t)n,
                      "set object %zu rect from %.6g, graph 0 to %.6g, graph 1 "
                      "behind fc rgb '#f0a0a0' fs solid 0.35 noborder\n",
                      b + 1, m->band[b][0], m->band[b][1]);
    if (n > 0 && (size_t)n < sizeof script)
        snprintf(script + n, sizeof script - (size_t)n,
                 "set size 1,0.62\nset origin 0,0.34\n"
                 "set ylabel 'undamped eigenfrequency (Hz)'\nset yrange [0:%g]\n"
                 "set cblabel 'track-bed energy share e_bed'\nset key at graph 0.8, graph 0.15 right top "
                 "opaque\nset format x ''\n"
                 "plot '%s' i 0 u 1:2 w l lw 1 lc rgb '#909090' t 'branches "
                 "(MAC tracking)', '' i 1 u 1:2:3 w p pt 7 ps 0.6 lc palette "
                 "t 'modes', '' i 2 u 1:2 w p pt 6 ps 1.3 lc rgb 'black' "
                 "t 'P2 family'\n"
                 "set size 1,0.34\nset origin 0,0\nunset colorbox\n"
                 "set format x '%%g'\nset xlabel '%s (%s)'\nset tmargin 0.5\n"
                 "set bmargin 3.5\nset key at graph 0.99, graph 0.95 right top opaque box\n"
                 "set ylabel 'index I'\nset yrange [0:1.05]\n"
                 "plot '' i 3 u 1:2 w lp pt 7 ps 0.5 lc rgb '#1f4e9c' "
                 "t 'intermodulation index', %g w l dt 2 lc rgb '#b03a2e' "
                 "t 'threshold'\nunset multiplot\n",
                 o->f_max, dat, o->key, unit, o->threshold);
    int rc = cli_gnuplot(a->plot, script);
    unlink(dat);
    return rc;
}

static int options(int argc, char **argv, const cli_args *a, const st_case *c,
                   st_cmap_opts *o, double *from, double *to, int *n,
                   const char **unit)
{
    const st_case_key *key = NULL;
    int lg, fmax_given, nt = 0;
    if (cli_find_key(cli_opt(a, "--param"), &key) ||
        cli_key_value(a, "--from", key, from) || cli_key_value(a, "--to", key, to))
        return 1;
    *n = 0;
    if (!cli_opt(a, "--n"))
        return cli_fail("--n: option required (number of values >= 2)");
    if (cli_int_opt(a, "--n", 2, n) || cli_int_opt(a, "--units", 1, &o->n_units) ||
        cli_int_opt(a, "--elements-per-span", 1, &o->elems_per_span) ||
        cli_threads_opt(a, &nt) ||
        cli_opt_double(a, "--threshold", &o->threshold, 0) ||
        cli_opt_double(a, "--mac-min", &o->mac_min, 0))
        return 1;
    if (*n > 10000)
        return cli_fail("--n %d: at most 10000 values (each is a full "
                        "coupled-mode eigen analysis)", *n);
    scan_args(argc, argv, a, &lg, &fmax_given);
    if (lg && !(*from > 0.0 && *to > 0.0))
        return cli_fail("--log: --from and --to must be > 0 (%g, %g)", *from,
                        *to);
    if (!(o->mac_min >= 0.0 && o->mac_min <= 1.0))
        return cli_fail("--mac-min %g: must be in [0, 1]", o->mac_min);
    o->key = cli_opt(a, "--param");
    *unit = st_case_kind_si(key->kind);
    o->log_spacing = lg;
    o->n_threads = nt;
    if (fmax_given)
        o->f_max = c->solver.fmax;
    return 0;
}

int cmd_coupling_map(int argc, char **argv)
{
    static const char *const opts[] = {"--param", "--from", "--to", "--n",
                                       "--threshold", "--mac-min", "--units",
                                       "--elements-per-span", "--threads", NULL};
    static const char *const flags[] = {"--progress", NULL};
    cli_args a;
    if (cli_parse(argc, argv, 2, opts, flags, &a))
        return 1;
    if (a.help) {
        fputs(usage, stdout);
        return 0;
    }
    drop_log(argc, argv, &a);
    st_case c;
    if (cli_load_case(&a, &c))
        return 1;
    st_cmap_opts o;
    st_cmap_opts_init(&o);
    double from, to;
    int n;
    const char *unit = "";
    if (options(argc, argv, &a, &c, &o, &from, &to, &n, &unit))
        return 1;
    double *v = malloc((size_t)n * sizeof *v);
    if (!v)
        return cli_fail("out of memory for %d values", n);
    for (int i = 0; i < n; i++) {
        double u = (double)i / (double)(n - 1);
        v[i] = o.log_spacing ? from * pow(to / from, u) : from + (to - from) * u;
    }
    v[n - 1] = to;
    o.values = v;
    o.n_values = (size_t)n;
    st_error err;
    st_cmap *m = NULL;
    cli_progress pr;
    if (cli_progress_init(&pr, &a)) {
        o.progress = cli_progress_step;
        o.progress_ctx = &pr;
    }
    int solved = st_cmap_solve(&c, &o, &m, &err);
    cli_progress_end(&pr);
    if (solved != ST_OK) {
        free(v);
        return cli_fail("%s", err.msg);
    }
    cli_out out;
    int rc = cli_out_open(&out, a.out);
    if (rc == 0) {
        write_csv(out.fp, &a, &c, &o, m);
        if (a.plot && (rc = plot(&a, &c, &o, m, unit)) != 0)
            cli_out_abort(&out);
        else
            rc = cli_out_commit(&out);
    }
    st_cmap_free(m);
    free(v);
    return rc;
}
