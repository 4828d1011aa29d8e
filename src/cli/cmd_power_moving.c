/* src/cli/cmd_power_moving.c — `slabtrack power CASE --formulation moving`:
 * the impact power of every wheel and the track-bed power of the whole
 * train under the moving formulation (the moving-load Green's function,
 * docs/POWER.md), with the levels, transmission loss, band totals and
 * peaks of the stationary `power`.  The rail / fastener shares and the
 * energy balance are not available under the moving formulation. */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "slabtrack_power.h"

/* The library's result under the names this file prints. */
typedef struct {
    size_t n, nw;
    double *f, *pt, *bed, *ptw, *fpsd; /* n; n; n; n × nw; n × nw */
    double *x;                         /* nw wheel positions */
    double fL;
    int N;
    st_moving_spectra *s;
} moving_power;

static void mp_free(moving_power *p)
{
    st_moving_spectra_free(p->s);
}

static int compute(const cli_args *a, const st_case *c, const cli_freqs *g,
                   moving_power *p)
{
    if (cli_moving_memory_check(a, c, g->f, g->n, 0))
        return 1;
    st_moving_spectra_opts o;
    st_moving_spectra_opts_init(&o);
    o.power = 1;
    cli_progress pr;
    if (cli_progress_init(&pr, a)) {
        o.progress = cli_progress_step;
        o.progress_ctx = &pr;
    }
    st_error e;
    int rc = st_moving_spectra_compute(c, g->f, g->n, &o, &p->s, &e);
    cli_progress_end(&pr);
    if (rc != ST_OK)
        return cli_fail("%s: %s", c->name, e.msg);
    const st_moving_spectra *s = p->s;
    p->n = s->nf;
    p->nw = s->nw;
    p->f = s->f;
    p->pt = s->pt;
    p->bed = s->bed;
    p->ptw = s->pt_wheel;
    p->fpsd = s->fpsd;
    p->x = s->wheel_x;
    p->fL = s->fL;
    p->N = s->harmonics;
    return 0;
}

static void band_line(FILE *fp, const moving_power *p, const char *kind,
                      double lo, double hi)
{
    double bt = st_band_integral(p->f, p->pt, p->n, lo, hi);
    double bs = st_band_integral(p->f, p->bed, p->n, lo, hi);
    fprintf(fp, "# band: %s,%.5g,%.5g,%.6e,%.6e,%.3f,%.3f,%.3f\n", kind, lo,
            hi, bt, bs, st_power_level_db(bt), st_power_level_db(bs),
            st_power_tl_db(bt, bs));
}

static void summary(FILE *fp, const moving_power *p, const double (*user)[2],
                    size_t n_user)
{
    double f0 = p->f[0], f1 = p->f[p->n - 1];
    double Pt = st_band_integral(p->f, p->pt, p->n, f0, f1);
    double Ps = st_band_integral(p->f, p->bed, p->n, f0, f1);
    fprintf(fp, "# total %g-%g Hz (W, per rail side): P_t = %.6g (%.2f dB), "
                "P_s = %.6g (%.2f dB), E_TL = %.3f dB\n", f0, f1, Pt,
            st_power_level_db(Pt), Ps, st_power_level_db(Ps),
            st_power_tl_db(Pt, Ps));
    double *col = malloc(p->n * sizeof *col);
    for (size_t j = 0; col && j < p->nw; j++) {
        for (size_t i = 0; i < p->n; i++)
            col[i] = p->ptw[i * p->nw + j];
        double pj = st_band_integral(p->f, col, p->n, f0, f1);
        for (size_t i = 0; i < p->n; i++)
            col[i] = p->fpsd[i * p->nw + j];
        double fr = sqrt(st_band_integral(p->f, col, p->n, f0, f1));
        fprintf(fp, "# wheel %zu at x = %.4g m: P_t = %.6g W (%.2f dB), rms "
                    "contact force %.5g N\n", j + 1, p->x[j], pj,
                st_power_level_db(pj), fr);
    }
    free(col);
    cli_power_peaks(fp, "P_t", p->f, p->pt, p->n);
    cli_power_peaks(fp, "P_s", p->f, p->bed, p->n);
    fprintf(fp, "# bands: kind,lo_hz,hi_hz,p_impact_w,p_bed_w,vl_impact_db,"
                "vl_bed_db,tl_db\n");
    for (int k = -30; k <= 10; k++) {
        double lo, hi;
        st_third_octave_edges(k, &lo, &hi);
        if (lo >= f0 && hi <= f1)
            band_line(fp, p, "third", lo, hi);
    }
    for (size_t b = 0; b < n_user; b++)
        band_line(fp, p, "user", user[b][0], user[b][1]);
}

static int plot(const cli_args *a, const st_case *c, const moving_power *p)
{
    char dat[] = "/tmp/slabtrack-plot-XXXXXX";
    int fd = mkstemp(dat);
    if (fd < 0)
        return cli_fail("--plot: cannot create a temporary file");
    FILE *fp = fdopen(fd, "w");
    int any_bed = 0;
    for (size_t i = 0; i < p->n; i++) {
        int bed = p->pt[i] > 0.0 && p->bed[i] > 0.0;
        any_bed |= bed;
        fprintf(fp, "%.6g %.6f %.6f %.6f\n", p->f[i],
                p->pt[i] > 0.0 ? st_power_level_db(p->pt[i]) : NAN,
                bed ? st_power_level_db(p->bed[i]) : NAN,
                bed ? st_power_tl_db(p->pt[i], p->bed[i]) : NAN);
    }
    fclose(fp);
    char script[4096];
    int n = snprintf(script, sizeof script,
             "set multiplot layout 2,1 title 'slabtrack power (moving "
             "formulation): %s, %.0f km/h'\nset grid\nset logscale x\n"
             "set ylabel 'level (dB re 1e-12 W, PSD x 1 Hz)'\nunset xlabel\n"
             "plot '%s' u 1:2 w l lw 1.5 t 'impact power P_t'%s%s%s\n"
             "set ylabel 'E_{TL} (dB)'\nset xlabel 'frequency (Hz)'\n",
             cli_plot_text(c->name), 3.6 * c->vehicle.speed, dat,
             any_bed ? ", '" : "", any_bed ? dat : "",
             any_bed ? "' u 1:3 w l lw 1.5 t 'track-bed power P_s'" : "");
    if (any_bed)
        n += snprintf(script + n, sizeof script - (size_t)n,
                      "plot '%s' u 1:4 w l lw 1.5 t 'transmission loss'\n",
                      dat);
    else
        n += cli_plot_message_panel(script + n, sizeof script - (size_t)n,
                                    p->f[0], p->f[p->n - 1],
                                    "no track-bed power (a rigid bed): "
                                    "E_TL is not defined");
    snprintf(script + n, sizeof script - (size_t)n, "unset multiplot\n");
    int rc = cli_gnuplot(a->plot, script);
    remove(dat);
    return rc;
}

int cmd_power_moving(const cli_args *a, const st_case *c,
                     const double (*user)[2], size_t n_user)
{
    if (!c->solver.doppler)
        return cli_fail("--formulation moving: the power needs the moving-load "
                        "Green's function (solver.doppler = exact)");
    if (c->solver.harmonics < 1)
        return cli_fail("--formulation moving: solver.harmonics must be >= 1");
    cli_freqs g;
    if (cli_freq_grid(c, &g))
        return 1;
    moving_power p = {0};
    double g_top = g.f[g.n - 1]; /* the band st_moving_choose is given */
    int rc = compute(a, c, &g, &p);
    cli_freqs_free(&g);
    if (rc)
        return rc;
    cli_out o;
    if ((rc = cli_out_open(&o, a->out)) != 0) {
        mp_free(&p);
        return rc;
    }
    cli_csv_header(o.fp, a, c);
    fprintf(o.fp, "# formulation: moving, %d slab-passing harmonics, f_L = "
                  "%.5g Hz, moving-load Green's function; powers per rail "
                  "side; P_t at the force's frequency (the wheel's frame), P_s "
                  "at the bed's (docs/POWER.md); the rail and fastener shares "
                  "are not available under the moving formulation\n",
            p.N, p.fL);
    cli_moving_choice(o.fp, c, g_top, 0);
    fprintf(o.fp, "# roughness: %s; speed %.4g m/s; %zu wheels at x =",
            c->roughness.type, c->vehicle.speed, p.nw);
    for (size_t j = 0; j < p.nw; j++)
        fprintf(o.fp, " %.4g", p.x[j]);
    fprintf(o.fp, " m\nfreq_hz,p_impact_w,p_bed_w,vl_impact_db,vl_bed_db,tl_db");
    for (size_t j = 0; j < p.nw; j++)
        fprintf(o.fp, ",w%zu_p_impact_w", j + 1);
    fputc('\n', o.fp);
    for (size_t i = 0; i < p.n; i++) {
        fprintf(o.fp, "%.6g,%.9e,%.9e,%.4f,%.4f,%.4f", p.f[i], p.pt[i],
                p.bed[i], st_power_level_db(p.pt[i]),
                st_power_level_db(p.bed[i]), st_power_tl_db(p.pt[i], p.bed[i]));
        for (size_t j = 0; j < p.nw; j++)
            fprintf(o.fp, ",%.9e", p.ptw[i * p.nw + j]);
        fputc('\n', o.fp);
    }
    summary(o.fp, &p, user, n_user);
    if (a->plot && (rc = plot(a, c, &p)) != 0) {
        cli_out_abort(&o);
        mp_free(&p);
        return rc;
    }
    mp_free(&p);
    return cli_out_commit(&o);
}
