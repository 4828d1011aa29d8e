/* src/cli/cmd_force.c — `slabtrack force`: the wheel–rail force spectrum of
 * every wheel of the train under the case's roughness. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "slabtrack_power.h"

static const char usage[] =
    "usage: slabtrack force CASE [--formulation stationary|moving]\n"
    "         [--set section.key=value]... [--fmin F] [--fmax F]\n"
    "         [--df F | --points N [--log]] [-o FILE.csv|-] [--plot FILE.png|.svg]\n"
    "         [--time-history FILE.csv [--seed S] [--duration T]] [--progress]\n"
    "         [--max-memory SIZE]\n"
    "Wheel-rail contact force of every wheel: force per unit roughness (N/m)\n"
    "and force PSD (N^2/Hz) under the case's roughness (MODEL.md 6), wheels\n"
    "at vehicle.wheel_x - s_j over the infinite periodic track.\n"
    "stationary (default): wheels at fixed positions.  moving: the wheels\n"
    "travel at vehicle.speed; solver.harmonics slab-passing harmonics are\n"
    "coupled (sidebands in the PSD), the frequencies are (k + 1/2) f_L/m,\n"
    "f_L = v/L_u, m = round(f_L/df), and the # lines give the parametric\n"
    "excitation of the static load on a smooth rail at n f_L.  The track's\n"
    "response is the moving-load Green's function (Doppler shift and the\n"
    "track's memory of a passed load, |kappa| <= solver.kappa_max);\n"
    "--set solver.doppler=quasi-static takes the receptance at the force's\n"
    "own frequency instead (faster; wrong on soft layers at speed).\n"
    "Columns: freq_hz, then w<j>_re, w<j>_im, w<j>_psd per wheel j = 1..N\n"
    "(moving: w<j>_re/im is the force at the excitation frequency; then\n"
    "p_impact_psd_w_hz and p_bed_psd_w_hz, the power the whole train puts\n"
    "into the track and into the track bed, one rail side, from the\n"
    "moving-load Green's function, with their totals, per-wheel impact\n"
    "power and transmission loss in the # summary).  The #\n"
    "summary gives the RMS force per wheel and its one-third-octave band\n"
    "levels (dB re 1 N).\n"
    "--time-history writes a roughness realisation and the dynamic contact\n"
    "forces it causes (stationary formulation): columns time_s, roughness_m,\n"
    "w<j>_n; T seconds (default 4) at bins k/T from fmin to fmax, sampled at\n"
    "dt = T/n (n a power of two, > 2 fmax T); random phases from --seed\n"
    "(default 1): the same seed gives the same record.\n"
    "--formulation moving refuses, before computing, a run whose estimated\n"
    "memory exceeds --max-memory SIZE (e.g. 2G; default the machine's RAM or\n"
    "ulimit -v), with the estimate and the key to change.\n";

typedef struct {
    size_t nw, nf;
    double complex *F; /* nf × nw, row f */
    double *psd;       /* nf × nw */
    double *sr;        /* roughness PSD (temporal, filtered), nf */
    double p0, kc;     /* static wheel load, contact stiffness */
    double fL;         /* slab-passing frequency (moving) */
    int moving, N;       /* N: harmonics of the rough-rail Hill system */
    int Np;              /* harmonics of the parametric lines */
    double complex *par; /* parametric excitation, (2Np+1) × nw */
    double *bed;         /* moving, exact: track-bed power PSD (W/Hz), nf */
    double *imp;         /* moving, exact: impact power PSD per wheel, nf × nw */
    double *x;           /* wheel positions, nw */
} force_result;

static int compute(const st_track *t, const st_roughness *rough,
                   const cli_freqs *g, force_result *r)
{
    st_error e;
    if (st_force_spectrum(t, rough, g->f, g->n, 0, r->F, r->sr, r->psd, &e))
        return cli_fail("%s", e.msg);
    return 0;
}

/* Moving formulation (st_moving_spectra_compute): its own grid replaces g;
 * the arrays are taken over from the library's result. */
static int compute_moving(const cli_args *a, const st_case *c, cli_freqs *g,
                          force_result *r)
{
    if (cli_moving_memory_check(a, c, g->f, g->n, 1))
        return 1;
    st_moving_spectra_opts o;
    st_moving_spectra_opts_init(&o);
    o.power = 1;
    o.parametric = 1;
    cli_progress pr;
    if (cli_progress_init(&pr, a)) {
        o.progress = cli_progress_step;
        o.progress_ctx = &pr;
    }
    st_moving_spectra *s;
    st_error e;
    int rc = st_moving_spectra_compute(c, g->f, g->n, &o, &s, &e);
    cli_progress_end(&pr);
    if (rc != ST_OK)
        return cli_fail("moving formulation: %s", e.msg);
    free(g->f);
    g->f = s->f;
    g->n = s->nf;
    r->nw = s->nw;
    r->nf = s->nf;
    r->p0 = s->p0;
    r->kc = st_contact_stiffness(c, s->p0);
    r->fL = s->fL;
    r->N = s->harmonics;
    r->Np = s->par_harmonics;
    r->F = s->F;
    r->psd = s->fpsd;
    r->sr = s->sr;
    r->par = s->par;
    r->bed = s->bed;
    r->imp = s->pt_wheel;
    r->x = s->wheel_x;
    /* what was taken over is no longer the result's; the rest (the total
     * impact power, the deflection PSD, ...) is freed with it */
    s->f = s->fpsd = s->sr = s->bed = s->pt_wheel = s->wheel_x = NULL;
    s->F = s->par = NULL;
    st_moving_spectra_free(s);
    return 0;
}

static void summary(FILE *fp, const cli_freqs *g, const force_result *r)
{
    double *col = malloc(g->n * sizeof *col);
    if (!col)
        return;
    for (size_t j = 0; j < r->nw; j++) {
        for (size_t i = 0; i < g->n; i++)
            col[i] = r->psd[i * r->nw + j];
        double ms = st_band_integral(g->f, col, g->n, g->f[0], g->f[g->n - 1]);
        size_t ipk = 0;
        for (size_t i = 0; i < g->n; i++)
            if (cabs(r->F[i * r->nw + j]) > cabs(r->F[ipk * r->nw + j]))
                ipk = i;
        fprintf(fp, "# summary: wheel %zu: rms force %.4g N over %g-%g Hz; "
                    "peak |F/r| = %.4g N/m at %.2f Hz\n",
                j + 1, sqrt(ms), g->f[0], g->f[g->n - 1],
                cabs(r->F[ipk * r->nw + j]), g->f[ipk]);
        if (j > 0)
            continue;
        fprintf(fp, "# third-octave force levels, wheel 1 (nominal centre Hz: "
                    "dB re 1 N):");
        for (int k = -30; k <= 10; k++) {
            double lo, hi;
            st_third_octave_edges(k, &lo, &hi);
            if (lo < g->f[0] || hi > g->f[g->n - 1])
                continue;
            double b = st_band_integral(g->f, col, g->n, lo, hi);
            if (b > 0) /* a band without roughness has no level */
                fprintf(fp, " %g:%.2f", st_third_octave_nominal(k),
                        10.0 * log10(b));
        }
        fputc('\n', fp);
    }
    free(col);
}

/* Impact and track-bed power under the moving formulation (one rail side,
 * whole train): totals, per wheel, transmission loss, one-third octaves. */
static int power_summary(FILE *fp, const cli_freqs *g, const force_result *r)
{
    size_t n = g->n, nw = r->nw;
    double *pt = malloc(n * sizeof *pt), *col = malloc(n * sizeof *col);
    if (!pt || !col) {
        free(pt), free(col);
        return 1;
    }
    for (size_t i = 0; i < n; i++) {
        pt[i] = 0.0;
        for (size_t j = 0; j < nw; j++)
            pt[i] += r->imp[i * nw + j];
    }
    double f0 = g->f[0], f1 = g->f[n - 1];
    double Pt = st_band_integral(g->f, pt, n, f0, f1);
    double Ps = st_band_integral(g->f, r->bed, n, f0, f1);
    fprintf(fp, "# summary: power (moving, one rail side, whole train) over "
                "%g-%g Hz: P_t = %.5g W (%.2f dB re 1e-12 W), P_s = %.5g W "
                "(%.2f dB), E_TL = %.3f dB\n", f0, f1, Pt,
            10.0 * log10(Pt / 1e-12), Ps, 10.0 * log10(Ps / 1e-12),
            10.0 * log10(Pt / Ps));
    for (size_t j = 0; j < nw; j++) {
        for (size_t i = 0; i < n; i++)
            col[i] = r->imp[i * nw + j];
        double pj = st_band_integral(g->f, col, n, f0, f1);
        fprintf(fp, "# summary: wheel %zu: P_t = %.5g W (%.2f dB)\n", j + 1,
                pj, 10.0 * log10(pj / 1e-12));
    }
    fprintf(fp, "# third-octave power levels (nominal centre Hz: P_t dB, "
                "P_s dB, E_TL dB):");
    for (int k = -30; k <= 10; k++) {
        double lo, hi;
        st_third_octave_edges(k, &lo, &hi);
        if (lo < f0 || hi > f1)
            continue;
        double bt = st_band_integral(g->f, pt, n, lo, hi);
        double bs = st_band_integral(g->f, r->bed, n, lo, hi);
        if (bt > 0.0 && bs > 0.0)
            fprintf(fp, " %g:%.2f,%.2f,%.2f", st_third_octave_nominal(k),
                    10.0 * log10(bt / 1e-12),
                    10.0 * log10(bs / 1e-12), 10.0 * log10(bt / bs));
    }
    fputc('\n', fp);
    free(pt), free(col);
    return 0;
}

/* The figure: the force PSD of wheel 1, the mean over the wheels and
 * their range shaded; below, the one-third-octave levels (dB re 1 N) of the
 * mean with the wheels' range as bars.  Eight lines of eight wheels on one
 * log axis could not be read. */
static int plot(const cli_args *a, const st_case *c, const cli_freqs *g,
                const force_result *r)
{
    char dat[] = "/tmp/slabtrack-plot-XXXXXX", bands[] = "/tmp/slabtrack-bands-XXXXXX";
    int fd = mkstemp(dat), fb = mkstemp(bands);
    FILE *fp = fd >= 0 ? fdopen(fd, "w") : NULL;
    FILE *fq = fb >= 0 ? fdopen(fb, "w") : NULL;
    double *col = malloc(g->n * sizeof *col);
    if (!fp || !fq || !col) {
        if (fp)
            fclose(fp), unlink(dat);
        if (fq)
            fclose(fq), unlink(bands);
        free(col);
        return cli_fail("--plot: cannot create a temporary file");
    }
    int sd = cli_tmp_register(dat), sb = cli_tmp_register(bands);
    for (size_t i = 0; i < g->n; i++) {
        const double *p = r->psd + i * r->nw;
        double lo = p[0], hi = p[0], mean = 0.0;
        for (size_t j = 0; j < r->nw; j++)
            lo = fmin(lo, p[j]), hi = fmax(hi, p[j]), mean += p[j] / (double)r->nw;
        if (mean > 0.0)
            fprintf(fp, "%.6g %.6e %.6e %.6e %.6e\n", g->f[i], p[0], mean,
                    lo > 0.0 ? lo : mean, hi);
    }
    size_t nb = 0;
    for (int k = -30; k <= 10; k++) {
        double lo, hi;
        st_third_octave_edges(k, &lo, &hi);
        if (lo < g->f[0] || hi > g->f[g->n - 1])
            continue;
        double bmin = INFINITY, bmax = 0.0, bmean = 0.0;
        for (size_t j = 0; j < r->nw; j++) {
            for (size_t i = 0; i < g->n; i++)
                col[i] = r->psd[i * r->nw + j];
            double b = st_band_integral(g->f, col, g->n, lo, hi);
            bmin = fmin(bmin, b), bmax = fmax(bmax, b), bmean += b / (double)r->nw;
        }
        if (bmin > 0.0) { /* a band without roughness has no level */
            fprintf(fq, "%g %.3f %.3f %.3f\n", st_third_octave_nominal(k),
                    10.0 * log10(bmean), 10.0 * log10(bmin), 10.0 * log10(bmax));
            nb++;
        }
    }
    fclose(fp);
    fclose(fq);
    free(col);
    char script[8192];
    int n = snprintf(script, sizeof script,
                     "set multiplot layout 2,1 title 'slabtrack force: %s, %.0f km/h, "
                     "%zu wheels, %s'\nset grid\nset logscale x\n"
                     "set xrange [%.6g:%.6g]\nset lmargin 12\nset rmargin 3\n"
                     "set key inside top right opaque box\n"
                     "set logscale y\nset format y '10^{%%L}'\n"
                     "set ylabel 'force PSD (N^2/Hz)'\nunset xlabel\n"
                     "plot '%s' u 1:4:5 w filledcurves lc rgb '#c6d4ea' t 'range of the "
                     "%zu wheels', '' u 1:3 w l lw 1.5 lc rgb '#1f4e9c' t 'mean of the "
                     "wheels', '' u 1:2 w l lw 1 lc rgb '#b03a2e' t 'wheel 1'\n"
                     "unset logscale y\nset format y '%%g'\n"
                     "set ylabel 'one-third-octave level (dB re 1 N)'\n"
                     "set xlabel 'one-third-octave band, nominal centre (Hz)'\n",
                     cli_plot_text(c->name), 3.6 * c->vehicle.speed, r->nw,
                     r->moving ? "moving" : "stationary", g->f[0],
                     g->f[g->n - 1], dat, r->nw);
    if (nb)
        n += snprintf(script + n, sizeof script - (size_t)n,
                      "plot '%s' u 1:2:3:4 w yerrorbars pt 7 ps 0.8 lc rgb "
                      "'#1f4e9c' t 'mean of the wheels (bars: their range)', "
                      "'' u 1:2 w l lw 1 lc rgb '#1f4e9c' notitle\n", bands);
    else
        n += cli_plot_message_panel(script + n, sizeof script - (size_t)n,
                                    g->f[0], g->f[g->n - 1],
                                    "no whole one-third-octave band in the "
                                    "frequency range");
    snprintf(script + n, sizeof script - (size_t)n, "unset multiplot\n");
    int rc = cli_gnuplot(a->plot, script);
    unlink(dat);
    unlink(bands);
    cli_tmp_forget(sd);
    cli_tmp_forget(sb);
    return rc;
}

static int write_csv(const cli_args *a, const st_case *c, const cli_freqs *g,
                     const force_result *r)
{
    cli_out o;
    int rc = cli_out_open(&o, a->out);
    if (rc)
        return rc;
    cli_csv_header(o.fp, a, c);
    if (r->moving)
        fprintf(o.fp, "# formulation: moving, %d slab-passing harmonics, "
                      "f_L = v/L_u = %.5g Hz, frequencies (k + 1/2) %.5g Hz; "
                      "%s",
                r->N, r->fL, g->n > 1 ? g->f[1] - g->f[0] : 0.0,
                c->solver.doppler ? "moving-load Green's function (Doppler "
                                    "included)"
                                  : "quasi-stationary receptance (no Doppler)");
    if (r->moving && c->solver.doppler)
        fprintf(o.fp, ", |kappa| <= %g rad/m (solver.kappa_max)",
                c->solver.kappa_max > 0.0 ? c->solver.kappa_max
                                          : ST_DOPPLER_KAPPA_MAX);
    if (r->moving) {
        fprintf(o.fp, "\n");
        cli_moving_choice(o.fp, c, g->f[g->n - 1], 1);
    } else {
        fprintf(o.fp, "# formulation: stationary\n");
    }
    fprintf(o.fp, "# roughness: %s; speed %.4g m/s; wheels at x =",
            c->roughness.type, c->vehicle.speed);
    for (size_t j = 0; j < r->nw; j++)
        fprintf(o.fp, " %.4g", r->x[j]);
    fprintf(o.fp, " m\n# static wheel load P_0 = %.5g N, contact stiffness %.5g N/m\n",
            r->p0, r->kc);
    fprintf(o.fp, "freq_hz");
    for (size_t j = 0; j < r->nw; j++)
        fprintf(o.fp, ",w%zu_re,w%zu_im,w%zu_psd", j + 1, j + 1, j + 1);
    if (r->bed)
        fprintf(o.fp, ",p_impact_psd_w_hz,p_bed_psd_w_hz");
    fputc('\n', o.fp);
    for (size_t i = 0; i < g->n; i++) {
        fprintf(o.fp, "%.6g", g->f[i]);
        for (size_t j = 0; j < r->nw; j++) {
            double complex F = r->F[i * r->nw + j];
            fprintf(o.fp, ",%.9e,%.9e,%.9e", creal(F), cimag(F),
                    r->psd[i * r->nw + j]);
        }
        if (r->bed) {
            double pt = 0.0;
            for (size_t j = 0; j < r->nw; j++)
                pt += r->imp[i * r->nw + j];
            fprintf(o.fp, ",%.9e,%.9e", pt, r->bed[i]);
        }
        fputc('\n', o.fp);
    }
    summary(o.fp, g, r);
    if (r->bed && power_summary(o.fp, g, r) != 0) {
        cli_out_abort(&o);
        return cli_fail("moving power: out of memory");
    }
    if (r->moving && r->Np > 0) {
        fprintf(o.fp, "# parametric excitation, smooth rail, static load: line "
                      "at n f_L (Hz): amplitude 2|F_n| of wheel 1 .. %zu (N)\n",
                r->nw);
        /* docs/MOVING.md, "Convergence of the parametric lines": the
         * n-th fastener line needs kappa_max and N above it */
        st_moving_choice ch;
        st_moving_choose(c, g->f[g->n - 1], &ch);
        double fc, kn, fd = c->vehicle.speed / c->fastener.spacing;
        int nn, nc = st_moving_lines_converged(c, r->Np, ch.par_kappa_max,
                                               &fc, &kn, &nn);
        if (r->Np * r->fL >= (nc + 1) * fd * (1.0 - 1e-9) && nn > 0)
            fprintf(o.fp, "# parametric excitation: the fastener lines at and "
                          "above %d v/d = %.4f Hz are NOT converged to 1 %% "
                          "(that line needs solver.kappa_max >= %.4g rad/m and "
                          "solver.harmonics >= %d; docs/MOVING.md)\n", nc + 1,
                    (nc + 1) * fd, kn, nn);
        else if (r->Np * r->fL >= (nc + 1) * fd * (1.0 - 1e-9))
            fprintf(o.fp, "# parametric excitation: the fastener lines at and "
                          "above %d v/d = %.4f Hz are NOT known to be "
                          "converged to 1 %% (the rule for solver.harmonics "
                          "and solver.kappa_max is measured up to %d v/d; "
                          "docs/MOVING.md)\n", nc + 1, (nc + 1) * fd, nc);
        for (int n = 1; n <= r->Np; n++) {
            fprintf(o.fp, "# parametric: %.4f", n * r->fL);
            for (size_t j = 0; j < r->nw; j++)
                fprintf(o.fp, " %.5g", 2.0 * cabs(r->par[(size_t)(n + r->Np) * r->nw + j]));
            fputc('\n', o.fp);
        }
    }
    if (a->plot && (rc = plot(a, c, g, r)) != 0) {
        cli_out_abort(&o);
        return rc;
    }
    return cli_out_commit(&o);
}

/* The stationary transfer functions at the bins of a T-second record and
 * the time history they give. */
static int time_history(const cli_args *a, const st_track *t,
                        const st_roughness *rough, size_t nw, double p0)
{
    const st_case *c = st_track_case(t);
    double T = 4.0, seed_d = 1.0;
    if (cli_opt_double(a, "--duration", &T, 0) ||
        cli_opt_double(a, "--seed", &seed_d, 0))
        return 1;
    if (!(T > 0.0) || T > 3600.0)
        return cli_fail("--duration %g: must be in (0, 3600] s", T);
    if (!(seed_d >= 0.0) || seed_d != floor(seed_d) || seed_d > 4294967295.0)
        return cli_fail("--seed %g: must be an integer >= 0", seed_d);
    size_t k0 = (size_t)ceil(c->solver.fmin * T - 1e-9);
    size_t k1 = (size_t)floor(c->solver.fmax * T + 1e-9);
    if (k0 < 1)
        k0 = 1;
    if (k1 < k0)
        return cli_fail("--duration %g: no bin k/T within fmin..fmax", T);
    size_t nk = k1 - k0 + 1, nt = 1024;
    while (nt < 2 * (k1 + 1) + 2)
        nt *= 2;
    double *sr = malloc(nk * sizeof *sr), *r = malloc(nt * sizeof *r);
    double *F = malloc(nt * nw * sizeof *F);
    double complex *H = malloc(nk * nw * sizeof *H);
    if (!sr || !r || !F || !H) {
        free(sr), free(r), free(F), free(H);
        return cli_fail("--time-history: out of memory for %zu samples", nt);
    }
    double *fk = malloc(nk * sizeof *fk);
    st_error e;
    int rc = 0;
    if (!fk)
        rc = cli_fail("--time-history: out of memory for %zu bins", nk);
    for (size_t k = 0; fk && k < nk; k++)
        fk[k] = (double)(k0 + k) / T;
    if (rc == 0 && st_force_spectrum(t, rough, fk, nk, 0, H, sr, NULL, &e))
        rc = cli_fail("--time-history: %s", e.msg);
    free(fk);
    if (rc == 0 && st_time_history(T, k0, nk, sr, H, nw, (unsigned long)seed_d,
                                   nt, r, F, &e) != ST_OK)
        rc = cli_fail("--time-history: %s", e.msg);
    cli_out o;
    if (rc == 0 && (rc = cli_out_open_as(&o, "--time-history",
                                                 cli_opt(a, "--time-history"))) == 0) {
        cli_csv_header(o.fp, a, c);
        fprintf(o.fp, "# time history (stationary formulation): T = %g s, dt = "
                      "%.6g s, bins %g..%g Hz every %g Hz, seed %.0f\n",
                T, T / (double)nt, k0 / T, k1 / T, 1.0 / T, seed_d);
        fprintf(o.fp, "# forces are the dynamic part; the static load P_0 = "
                      "%.6g N is to be added\ntime_s,roughness_m", p0);
        for (size_t j = 0; j < nw; j++)
            fprintf(o.fp, ",w%zu_n", j + 1);
        fputc('\n', o.fp);
        for (size_t n = 0; n < nt; n++) {
            fprintf(o.fp, "%.8g,%.8e", T * (double)n / (double)nt, r[n]);
            for (size_t j = 0; j < nw; j++)
                fprintf(o.fp, ",%.8e", F[j * nt + n]);
            fputc('\n', o.fp);
        }
        rc = cli_out_commit(&o);
    }
    free(sr), free(r), free(F), free(H);
    return rc;
}

int cmd_force(int argc, char **argv)
{
    static const char *const opts[] = {"--formulation", "--time-history",
                                       "--seed", "--duration", "--max-memory",
                                       NULL};
    static const char *const flags[] = {"--progress", NULL};
    cli_args a;
    if (cli_parse(argc, argv, 2, opts, flags, &a))
        return 1;
    if (a.help) {
        fputs(usage, stdout);
        return 0;
    }
    const char *form = cli_opt(&a, "--formulation");
    int moving = form && strcmp(form, "moving") == 0;
    if (form && !moving && strcmp(form, "stationary") != 0)
        return cli_fail("--formulation %s: must be stationary or moving", form);
    if (moving && cli_opt(&a, "--time-history"))
        return cli_fail("--time-history: available with the stationary "
                        "formulation only in this version");
    if (!cli_opt(&a, "--time-history") &&
        (cli_opt(&a, "--seed") || cli_opt(&a, "--duration")))
        return cli_fail("--seed/--duration: only with --time-history");
    st_case c;
    if (cli_load_case(&a, &c))
        return 1;
    cli_freqs g;
    if (cli_freq_grid(&c, &g))
        return 1;
    force_result r = {0};
    r.moving = moving;
    st_error err;
    st_roughness *rough = NULL;
    st_track *t = NULL;
    int rc = 0;
    if (moving) {
        rc = compute_moving(&a, &c, &g, &r);
    } else if (st_roughness_alloc(&c, &rough, &err) != ST_OK ||
               st_track_alloc(&c, &t, &err) != ST_OK) {
        rc = cli_fail("%s", err.msg);
    } else {
        st_force_ws *probe = st_force_ws_alloc(t, &err);
        if (!probe) {
            rc = cli_fail("%s", err.msg);
        } else {
            r.nw = st_force_n_wheels(probe);
            r.p0 = st_force_static_load(probe);
            r.kc = st_contact_stiffness(&c, r.p0);
            r.nf = g.n;
            r.x = malloc(r.nw * sizeof *r.x);
            if (r.x)
                memcpy(r.x, st_force_wheel_x(probe), r.nw * sizeof *r.x);
            r.F = malloc(g.n * r.nw * sizeof *r.F);
            r.psd = malloc(g.n * r.nw * sizeof *r.psd);
            r.sr = malloc(g.n * sizeof *r.sr);
            if (!r.x || !r.F || !r.psd || !r.sr)
                rc = cli_fail("out of memory");
            else
                rc = compute(t, rough, &g, &r);
        }
        st_force_ws_free(probe);
    }
    if (rc == 0)
        rc = write_csv(&a, &c, &g, &r);
    if (rc == 0 && cli_opt(&a, "--time-history"))
        rc = time_history(&a, t, rough, r.nw, r.p0);
    free(r.x), free(r.F), free(r.psd), free(r.sr), free(r.par), free(r.bed);
    free(r.imp);
    cli_freqs_free(&g);
    st_track_free(t);
    st_roughness_free(rough);
    return rc;
}
