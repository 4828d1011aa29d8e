/* src/cli/cmd_slab_modes.c — `slabtrack slab-modes`: the modes of one slab
 * unit, on its isolating layer (default) or free–free (--free). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"

static const char usage[] =
    "usage: slabtrack slab-modes CASE [--free] [--at SENSORS.csv]\n"
    "         [--set section.key=value]... [-o FILE.csv|-] [--plot FILE.png|.svg]\n"
    "The track-bed modes of one unit: natural frequency, modal mass (for the\n"
    "shape normalised to a peak deflection of 1 over the unit), label.\n"
    "Default: on the isolating layer; --free: free-free.  --plot draws the\n"
    "shapes of the first 8 modes at the left-rail fasteners.\n"
    "Columns: mode, freq_hz, modal_mass_kg, label, damping_ratio, eta_layer;\n"
    "with --at, then w at each sensor of SENSORS.csv (name,x_m,y_m; the\n"
    "column is the sensor's name), same normalisation (peak 1).  The beam\n"
    "ignores y; a modes file is interpolated between its fastener nodes.\n";

static int plot(const cli_args *a, const st_case *c, const st_bed_modes *m)
{
    char dat[] = "/tmp/slabtrack-plot-XXXXXX";
    int fd = mkstemp(dat);
    if (fd < 0)
        return cli_fail("--plot: cannot create a temporary file");
    FILE *fp = fdopen(fd, "w");
    size_t nm = m->n_modes < 8 ? m->n_modes : 8, nf = m->n_nodes / 2;
    for (size_t j = 0; j < nf; j++) {
        fprintf(fp, "%.4f", st_case_fastener_x(c, (int)j));
        for (size_t i = 0; i < nm; i++) {
            double pk = m->peak[i] > 0 ? m->peak[i] : 1.0;
            fprintf(fp, " %.5f", m->shape[i * m->n_nodes + j] / pk);
        }
        fputc('\n', fp);
    }
    fclose(fp);
    char script[8192];
    int n = snprintf(script, sizeof script,
                     "set title 'slabtrack slab-modes: %s (left-rail fasteners)'\n"
                     "set grid\nset xlabel 'x from slab start (m)'\n"
                     "set ylabel 'w / peak w'\nset key outside right\nplot ",
                     cli_plot_text(c->name));
    for (size_t i = 0; i < nm && n > 0 && (size_t)n < sizeof script; i++)
        n += snprintf(script + n, sizeof script - (size_t)n,
                      "%s'%s' u 1:%zu w lp lw 2 t '%zu %s %.0f Hz'",
                      i ? ", " : "", dat, i + 2, i + 1, m->label[i],
                      sqrt(m->omega2[i]) / (2 * M_PI));
    int rc = cli_gnuplot(a->plot, script);
    unlink(dat);
    return rc;
}

int cmd_slab_modes(int argc, char **argv)
{
    static const char *const flags[] = {"--free", NULL};
    static const char *const opts[] = {"--at", NULL};
    cli_args a;
    if (cli_parse(argc, argv, 2, opts, flags, &a))
        return 1;
    if (a.help) {
        fputs(usage, stdout);
        return 0;
    }
    int free_ff = cli_opt(&a, "--free") != NULL;
    st_case c;
    if (cli_load_case(&a, &c))
        return 1;
    st_bed_modes *m;
    st_error err;
    st_sensors *s = NULL;
    const char *at = cli_opt(&a, "--at");
    if (at && cli_load_sensors("--at", at, &c, &s))
        return 1;
    size_t ns = s ? s->n : 0;
    if (st_bed_modes_at(&c, !free_ff, s ? s->xy : NULL, ns, &m, &err)) {
        st_sensors_free(s);
        return cli_fail("%s", err.msg);
    }
    if (!m)
        st_sensors_free(s);
    if (!m)
        return cli_fail("%s: slab.model = rigid has no track-bed modes",
                        c.path);
    cli_out o;
    int rc = cli_out_open(&o, a.out);
    if (rc == 0) {
        cli_csv_header(o.fp, &a, &c);
        fprintf(o.fp, "# %s modes, %zu below slab.f_max = %g Hz\n",
                free_ff ? "free-free" : "supported", m->n_modes, c.slab.f_max);
        fprintf(o.fp, "mode,freq_hz,modal_mass_kg,label,damping_ratio,eta_layer");
        for (size_t k = 0; k < ns; k++)
            fprintf(o.fp, ",%s", s->name[k]);
        fputc('\n', o.fp);
        for (size_t i = 0; i < m->n_modes; i++) {
            double pk = m->peak[i] > 0 ? m->peak[i] : 1.0;
            double w2 = m->omega2[i];
            fprintf(o.fp, "%zu,%.6f,%.6g,%s,%.4g,%.4g", i + 1,
                    sqrt(w2 > 0 ? w2 : 0) / (2 * M_PI),
                    m->modal_mass[i] / (pk * pk), m->label[i], m->zeta[i],
                    w2 > 0 ? m->eta_omega2[i] / w2 : 0.0);
            const double *w = m->grid_shape + i * m->n_grid + m->n_grid - ns;
            for (size_t k = 0; k < ns; k++)
                fprintf(o.fp, ",%.6g", w[k] / pk);
            fputc('\n', o.fp);
        }
        if (a.plot && (rc = plot(&a, &c, m)) != 0)
            cli_out_abort(&o);
        else
            rc = cli_out_commit(&o);
    }
    st_bed_modes_free(m);
    st_sensors_free(s);
    return rc;
}
