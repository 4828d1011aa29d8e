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

typedef struct {
    size_t n, nw;
    double *f, *pt, *bed, *ptw, *fpsd; /* n; n; n; n × nw; n × nw */
    double *x;                         /* nw wheel positions */
    double fL;
    int N;
} moving_power;

static void mp_free(moving_power *p)
{
    free(p->f), free(p->pt), free(p->bed), free(p->ptw), free(p->fpsd);
    free(p->x);
}

static int compute(const st_case *c0, const cli_freqs *g, moving_power *p)
{
    st_case c = *c0;
    double fmin = g->f[0], fmax = g->f[g->n - 1];
    double df = g->n > 1 ? (fmax - fmin) / (double)(g->n - 1) : 1.0;
    c.solver.fmax = st_moving_track_fmax(&c, fmax); /* every frequency used */
    st_error e;
    st_roughness *rough = NULL;
    st_track *t = NULL;
    st_vehicle *veh = NULL;
    st_moving *m = NULL;
    st_moving_opts o = {.harmonics = c.solver.harmonics,
                        .kappa_max = c.solver.kappa_max};
    int rc = st_roughness_alloc(&c, &rough, &e);
    if (rc == ST_OK)
        rc = st_track_alloc(&c, &t, &e);
    if (rc == ST_OK)
        rc = st_vehicle_alloc(&c, &veh, &e);
    if (rc == ST_OK)
        rc = st_moving_solve(t, &o, fmax, df, &m, &e);
    st_wheel_input wi;
    if (rc == ST_OK)
        rc = st_wheel_input_init(&c, rough, st_vehicle_static_load(veh), &wi, &e);
    size_t nk = m ? st_moving_n_freq(m) : 0, nw = m ? st_moving_n_wheels(m) : 0;
    double *sr = NULL, *bed = NULL, *imp = NULL, *fp = NULL;
    if (rc == ST_OK) {
        sr = malloc(nk * sizeof *sr);
        bed = malloc(nk * sizeof *bed);
        imp = malloc(nk * nw * sizeof *imp);
        fp = malloc(nk * nw * sizeof *fp);
        if (!sr || !bed || !imp || !fp)
            rc = ST_ERROR_SET(&e, ST_ENOMEM, "moving power: out of memory");
    }
    if (rc == ST_OK) {
        for (size_t k = 0; k < nk; k++)
            sr[k] = st_wheel_input_psd(&wi, st_moving_freq(m, k));
        st_moving_psd(m, sr, fp);
        rc = st_moving_power_psd(t, m, sr, c.solver.kappa_max, bed, imp, &e);
    }
    size_t k0 = 0;
    while (rc == ST_OK && k0 < nk && st_moving_freq(m, k0) < fmin)
        k0++;
    if (rc == ST_OK && k0 >= nk)
        rc = ST_ERROR_SET(&e, ST_EINVAL, "moving power: no frequency in the "
                          "band");
    if (rc == ST_OK) {
        memset(p, 0, sizeof *p);
        p->n = nk - k0;
        p->nw = nw;
        p->fL = st_moving_passing_hz(m);
        p->N = c.solver.harmonics;
        p->f = malloc(p->n * sizeof *p->f);
        p->pt = malloc(p->n * sizeof *p->pt);
        p->bed = malloc(p->n * sizeof *p->bed);
        p->ptw = malloc(p->n * nw * sizeof *p->ptw);
        p->fpsd = malloc(p->n * nw * sizeof *p->fpsd);
        p->x = malloc(nw * sizeof *p->x);
        if (!p->f || !p->pt || !p->bed || !p->ptw || !p->fpsd || !p->x) {
            rc = ST_ERROR_SET(&e, ST_ENOMEM, "moving power: out of memory");
        } else {
            const double *s = st_vehicle_wheel_offsets(veh);
            for (size_t j = 0; j < nw; j++)
                p->x[j] = c.vehicle.wheel_x - s[j];
            for (size_t i = 0; i < p->n; i++) {
                size_t k = k0 + i;
                p->f[i] = st_moving_freq(m, k);
                p->bed[i] = bed[k];
                p->pt[i] = 0.0;
                for (size_t j = 0; j < nw; j++) {
                    p->ptw[i * nw + j] = imp[k * nw + j];
                    p->fpsd[i * nw + j] = fp[k * nw + j];
                    p->pt[i] += imp[k * nw + j];
                }
            }
        }
    }
    free(sr), free(bed), free(imp), free(fp);
    st_moving_free(m);
    st_vehicle_free(veh);
    st_track_free(t);
    st_roughness_free(rough);
    return rc == ST_OK ? 0 : cli_fail("%s: %s", c0->name, e.msg);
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
        double fc = st_third_octave_centre(k);
        double lo = fc * pow(2.0, -1.0 / 6.0), hi = fc * pow(2.0, 1.0 / 6.0);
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
    for (size_t i = 0; i < p->n; i++)
        if (p->pt[i] > 0.0 && p->bed[i] > 0.0)
            fprintf(fp, "%.6g %.6f %.6f %.6f\n", p->f[i],
                    st_power_level_db(p->pt[i]), st_power_level_db(p->bed[i]),
                    st_power_tl_db(p->pt[i], p->bed[i]));
    fclose(fp);
    char script[4096];
    snprintf(script, sizeof script,
             "set multiplot layout 2,1 title 'slabtrack power (moving "
             "formulation): %s, %.0f km/h'\nset grid\nset logscale x\n"
             "set ylabel 'level (dB re 1e-12 W, PSD x 1 Hz)'\nunset xlabel\n"
             "plot '%s' u 1:2 w l lw 1.5 t 'impact power P_t', '%s' u 1:3 w l "
             "lw 1.5 t 'track-bed power P_s'\nset ylabel 'E_{TL} (dB)'\n"
             "set xlabel 'frequency (Hz)'\nplot '%s' u 1:4 w l lw 1.5 t "
             "'transmission loss'\nunset multiplot\n",
             cli_plot_text(c->name), 3.6 * c->vehicle.speed, dat, dat, dat);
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
    int rc = compute(c, &g, &p);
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
