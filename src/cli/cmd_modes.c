/* src/cli/cmd_modes.c — `slabtrack modes`: the coupled modes of the finite
 * wheel–rail–track-bed model (MODEL.md §8, docs/MODES.md). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "../modes/modes_impl.h"

static const char usage[] =
    "usage: slabtrack modes CASE [--n N] [--fmax F] [--units U]\n"
    "         [--elements-per-span E] [--undamped] [--set section.key=value]...\n"
    "         [-o FILE.csv|-] [--plot FILE.png|.svg [--modes 1,2,...]]\n"
    "         [--bed-shift F] [--progress]\n"
    "Coupled modes of the finite model: U slab units (default solver.n_units),\n"
    "both rails as Timoshenko elements (<= d/E, E = 6), fasteners, the track\n"
    "bed's supported modes and one wheel at vehicle.wheel_x in the middle unit.\n"
    "Damped complex modes up to F (default solver.fmax), the first N (default\n"
    "all); --undamped: the undamped modes.  --plot draws the shapes (wheel,\n"
    "rail, track bed under the fasteners) of the modes listed by --modes\n"
    "(default the first four).\n"
    "Columns: mode, freq_hz, damping_ratio, e_wheel, e_rail, e_bed, label.\n"
    "--bed-shift F: instead, each track-bed mode below F Hz on the layer alone\n"
    "and in the coupled system (undamped, paired by MAC in the wheel's unit):\n"
    "bed_mode, label, f_layer_hz, f_coupled_hz, shift_pct, one_minus_mac,\n"
    "coupled_mode, coupled_label.\n";

#define PLOT_MAX 8

static int parse_list(const char *s, size_t *idx, size_t *n)
{
    *n = 0;
    while (s && *s) {
        char *end;
        long v = strtol(s, &end, 10);
        if (end == s || v < 1 || *n >= PLOT_MAX)
            return cli_fail("--modes %s: a list of up to %d mode numbers "
                            ">= 1, e.g. 1,2,5", s, PLOT_MAX);
        idx[(*n)++] = (size_t)(v - 1);
        s = *end == ',' ? end + 1 : end;
        if (*end && *end != ',')
            return cli_fail("--modes: bad list near '%s'", end);
    }
    return 0;
}

/* The vertical displacements a panel shows, scaled so that the largest
 * of them is 1: the mode's own normalisation (largest entry = 1) may sit
 * in a rotation, leaving the drawn shape at 0.02 with ticks no one reads.
 * Block 1: rail; block 2: bed under the fasteners; block 3: wheel. */
static void shape_data(FILE *fp, const st_cmodel *cm, const double complex *x)
{
    double big = 0.0;
    for (size_t k = 0; k < cm->n_nodes && cm->has_rail; k++)
        big = fmax(big, fabs(creal(x[cm->rail_dof[k]])));
    for (int u = 0; u < cm->n_units; u++)
        for (int j = 0; j < cm->nf; j++)
            big = fmax(big, fabs(creal(st_cmodel_bed_w(cm, x, u, j, 0))));
    if (cm->n_wheels)
        big = fmax(big, fabs(creal(x[cm->wheel_dof[0]])));
    double sc = big > 0.0 ? 1.0 / big : 1.0;
    for (size_t k = 0; k < cm->n_nodes && cm->has_rail; k++)
        fprintf(fp, "%.4f %.5f\n", cm->node_x[k],
                sc * creal(x[cm->rail_dof[k]]));
    fprintf(fp, "\n\n");
    for (int u = 0; u < cm->n_units; u++)
        for (int j = 0; j < cm->nf; j++)
            fprintf(fp, "%.4f %.5f\n", cm->node_x[cm->fast_node[u * cm->nf + j]],
                    sc * creal(st_cmodel_bed_w(cm, x, u, j, 0)));
    fprintf(fp, "\n\n");
    if (cm->n_wheels)
        fprintf(fp, "%.4f %.5f\n", cm->wheel_x, sc * creal(x[cm->wheel_dof[0]]));
    else
        fprintf(fp, "%.4f 0\n", cm->wheel_x);
    fprintf(fp, "\n\n");
}

static int plot(const cli_args *a, const st_case *c, const st_cmodel *cm,
                const st_modes *s, const size_t *idx, size_t np)
{
    char dat[] = "/tmp/slabtrack-plot-XXXXXX";
    int fd = mkstemp(dat);
    if (fd < 0)
        return cli_fail("--plot: cannot create a temporary file");
    FILE *fp = fdopen(fd, "w");
    for (size_t p = 0; p < np; p++)
        shape_data(fp, cm, s->shape + idx[p] * cm->n);
    fclose(fp);
    char script[16384];
    /* one legend (above the first panel), the same margins and y range in
     * every panel, three y ticks */
    int n = snprintf(script, sizeof script,
                     "set termoption noenhanced\n"
                     "set multiplot layout %zu,1 title 'slabtrack modes: %s "
                     "(vertical displacement, real part, scaled to the "
                     "largest shown = 1)'\nset grid\n"
                     "set lmargin 8\nset rmargin 3\nset yrange [-1.15:1.15]\n"
                     "set ytics -1, 1, 1\nset ylabel 'w'\n"
                     "set key horizontal top right opaque box\n",
                     np, cli_plot_plain(c->name));
    for (size_t p = 0; p < np && n > 0 && (size_t)n < sizeof script; p++) {
        size_t r = idx[p];
        n += snprintf(script + n, sizeof script - (size_t)n,
                      "set title 'mode %zu: %.1f Hz, ζ = %.3f, %s "
                      "(e_w %.2f, e_r %.2f, e_b %.2f)'\n%s%s"
                      "plot '%s' i %zu u 1:2 w l lw 2 lc rgb '#1f4e9c' t 'rail', "
                      "'' i %zu u 1:2 w lp pt 7 lc rgb '#b03a2e' t 'track bed', "
                      "'' i %zu u 1:2 w p pt 9 ps 2 lc rgb '#2e7d32' t 'wheel'\n",
                      r + 1, s->freq_hz[r], s->damping_ratio[r], s->label[r],
                      s->e_wheel[r], s->e_rail[r], s->e_bed[r],
                      p == 1 ? "unset key\n" : "",
                      p + 1 == np ? "set xlabel 'x (m)'\n" : "", dat, 3 * p,
                      3 * p + 1, 3 * p + 2);
    }
    if (n > 0 && (size_t)n < sizeof script)
        snprintf(script + n, sizeof script - (size_t)n, "unset multiplot\n");
    int rc = cli_gnuplot(a->plot, script);
    unlink(dat);
    return rc;
}


static void write_csv(FILE *fp, const cli_args *a, const st_case *c,
                      const st_cmodel *cm, const st_modes *s, size_t nprint,
                      int damped)
{
    cli_csv_header(fp, a, c);
    fprintf(fp, "# model: %d units, %zu rail nodes per rail, %d rail(s)%s, "
                "%zu bed modes per unit, %zu DOFs; k_H = %.4g N/m, "
                "P0 = %.4g N, f_pp = %.1f Hz\n",
            cm->n_units, cm->n_nodes, cm->R,
            cm->R == 1 ? " (symmetric loading folded)" : "", cm->n_bed, cm->n,
            cm->k_contact, cm->p0, cm->f_pp);
    fprintf(fp, "# %s modes up to %g Hz; damped basis: %zu undamped modes; "
                "%zu overdamped roots omitted\n",
            damped ? "damped" : "undamped", c->solver.fmax, s->n_basis,
            s->n_overdamped);
    fprintf(fp, "mode,freq_hz,damping_ratio,e_wheel,e_rail,e_bed,label\n");
    for (size_t r = 0; r < nprint; r++)
        fprintf(fp, "%zu,%.4f,%.5f,%.5f,%.5f,%.5f,%s\n", r + 1, s->freq_hz[r],
                s->damping_ratio[r], s->e_wheel[r], s->e_rail[r], s->e_bed[r],
                s->label[r]);
    for (size_t r = 0; r < s->n_modes; r++)
        if (strncmp(s->label[r], "P2", 2) == 0)
            fprintf(fp, "# summary: %s mode %zu at %.2f Hz, damping ratio "
                        "%.4f, e_wheel %.3f, e_bed %.3f\n",
                    s->label[r], r + 1, s->freq_hz[r], s->damping_ratio[r],
                    s->e_wheel[r], s->e_bed[r]);
}

/* --bed-shift: the bed modes with and without the wheel–rail system. */
static int write_shift(FILE *fp, const cli_args *a, const st_case *c,
                       const st_cmodel *cm, const st_modes *s, double f_bed)
{
    st_bed_shift *b = NULL;
    st_error err;
    if (st_bed_shift_solve(cm, s, f_bed, &b, &err))
        return cli_fail("%s", err.msg);
    cli_csv_header(fp, a, c);
    fprintf(fp, "# track-bed modes up to %g Hz: on the layer alone (one unit) "
                "and in the coupled model (%d units, %s, undamped modes up to "
                "%g Hz), paired by the mass-weighted MAC of the bed motion in "
                "the wheel's unit %d\n",
            f_bed, cm->n_units, cm->R == 1 ? "symmetric loading folded: "
            "antisymmetric bed modes not excited, not listed" : "both rails",
            1.5 * f_bed, cm->n_units / 2 + 1);
    fprintf(fp, "bed_mode,label,f_layer_hz,f_coupled_hz,shift_pct,"
                "one_minus_mac,coupled_mode,coupled_label\n");
    for (size_t k = 0; k < b->n; k++) {
        size_t r = b->coupled[k];
        if (r >= s->n_modes) {
            fprintf(fp, "%zu,%s,%.4f,,,,,none\n", b->bed_mode[k] + 1,
                    cm->bed->label[b->bed_mode[k]], b->f_layer[k]);
            continue;
        }
        fprintf(fp, "%zu,%s,%.4f,%.4f,%.3f,%.4g,%zu,%s\n", b->bed_mode[k] + 1,
                cm->bed->label[b->bed_mode[k]], b->f_layer[k], b->f_coupled[k],
                100.0 * (b->f_coupled[k] / b->f_layer[k] - 1.0),
                1.0 - b->mac[k], r + 1, s->label[r]);
    }
    st_bed_shift_free(b);
    return 0;
}

int cmd_modes(int argc, char **argv)
{
    static const char *const opts[] = {"--n", "--units", "--elements-per-span",
                                       "--modes", "--bed-shift", NULL};
    static const char *const flags[] = {"--undamped", "--progress", NULL};
    cli_args a;
    if (cli_parse(argc, argv, 2, opts, flags, &a))
        return 1;
    if (a.help) {
        fputs(usage, stdout);
        return 0;
    }
    st_case c;
    if (cli_load_case(&a, &c))
        return 1;
    st_cm_opts co;
    st_cm_opts_init(&co);
    int nprint = -1;
    size_t pidx[PLOT_MAX] = {0, 1, 2, 3}, np = 4;
    if (cli_int_opt(&a, "--units", 1, &co.n_units) ||
        cli_int_opt(&a, "--elements-per-span", 1, &co.elems_per_span) ||
        cli_int_opt(&a, "--n", 1, &nprint) ||
        (cli_opt(&a, "--modes") && parse_list(cli_opt(&a, "--modes"), pidx, &np)))
        return 1;
    st_modes_opts mo;
    st_modes_opts_init(&mo);
    mo.f_max = c.solver.fmax; /* the command's band is the case's */
    if (cli_opt(&a, "--undamped"))
        mo.damped = 0;
    double f_bed = 0.0;
    if (cli_opt(&a, "--bed-shift")) {
        if (cli_opt_double(&a, "--bed-shift", &f_bed, 1))
            return 1;
        if (!(f_bed > 0.0) || !isfinite(f_bed))
            return cli_fail("--bed-shift %g: a frequency > 0 Hz", f_bed);
        if (a.plot)
            return cli_fail("--plot: not with --bed-shift");
        if (c.slab.model == ST_BED_RIGID)
            return cli_fail("--bed-shift: slab.model = rigid has no track-bed "
                            "modes");
        mo.f_max = 1.5 * f_bed; /* room for modes shifted upwards */
        mo.damped = 0;
    }
    st_error err;
    st_bed_modes *bed = NULL;
    st_cmodel *cm = NULL;
    st_modes *s = NULL;
    cli_progress pr;
    int show = cli_progress_init(&pr, &a), bad;
    if (show)
        cli_progress_step(1, mo.damped ? 5 : 4, "track-bed modes", &pr);
    bad = st_bed_modes_for_case(&c, 1, &bed, &err) != ST_OK;
    if (!bad && show)
        cli_progress_step(2, mo.damped ? 5 : 4,
                          "the coupled wheel-rail-track-bed model", &pr);
    bad = bad || st_cmodel_alloc(&c, bed, &co, &cm, &err) != ST_OK;
    if (show) { /* the eigen solve's own steps follow the two above */
        pr.offset = 2;
        mo.progress = cli_progress_step;
        mo.progress_ctx = &pr;
    }
    bad = bad || st_modes_solve(cm, &mo, &s, &err) != ST_OK;
    cli_progress_end(&pr);
    if (bad) {
        st_cmodel_free(cm);
        st_bed_modes_free(bed);
        return cli_fail("%s", err.msg);
    }
    size_t npr = nprint > 0 && (size_t)nprint < s->n_modes ? (size_t)nprint
                                                           : s->n_modes;
    int rc = 0;
    for (size_t p = 0; a.plot && p < np && !rc; p++)
        if (pidx[p] >= s->n_modes)
            rc = cli_fail("--modes: mode %zu does not exist (%zu modes up to "
                          "%g Hz)", pidx[p] + 1, s->n_modes, c.solver.fmax);
    if (a.plot && np > s->n_modes)
        np = s->n_modes;
    cli_out o;
    if (rc == 0 && (rc = cli_out_open(&o, a.out)) == 0) {
        if (f_bed > 0.0)
            rc = write_shift(o.fp, &a, &c, cm, s, f_bed);
        else
            write_csv(o.fp, &a, &c, cm, s, npr, mo.damped);
        if (rc)
            cli_out_abort(&o);
        else if (a.plot && np && (rc = plot(&a, &c, cm, s, pidx, np)) != 0)
            cli_out_abort(&o);
        else
            rc = cli_out_commit(&o);
    }
    st_modes_free(s);
    st_cmodel_free(cm);
    st_bed_modes_free(bed);
    return rc;
}
