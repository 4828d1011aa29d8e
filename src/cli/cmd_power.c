/* src/cli/cmd_power.c — `slabtrack power`: impact power, track-bed
 * vibration energy, levels and transmission loss under the case's
 * roughness (MODEL.md §7, docs/POWER.md), and the side-by-side comparison
 * of two designs (--vs, --vs-set). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "slabtrack_power.h"

static const char usage[] =
    "usage: slabtrack power CASE [--formulation stationary|moving] [--near D]\n"
    "         [--bands LO-HI,LO-HI,...] [--vs OTHER.ini | --vs-set key=value ...]\n"
    "         [--set section.key=value]... [--fmin F] [--fmax F]\n"
    "         [--df F | --points N [--log]] [-o FILE.csv|-] [--plot FILE.png|.svg]\n"
    "         [--progress] [--max-memory SIZE]\n"
    "Power flow into the track under the case's roughness, per rail side\n"
    "(docs/POWER.md): impact power P_t of the wheels (sum), track-bed\n"
    "vibration energy P_s over every fastener of the infinite periodic\n"
    "track, power spectral densities in W/Hz; levels E_VL = 10 lg(PSD x 1 Hz\n"
    "/ 1e-12 W); transmission loss E_TL = 10 lg(P_t/P_s).\n"
    "Columns: freq_hz, p_impact_w, p_bed_w, vl_impact_db, vl_bed_db, tl_db,\n"
    "p_rail_w, p_fastener_w, p_bed_near_w, balance_rel, w<j>_p_impact_w;\n"
    "with --vs: b_p_impact_w, b_p_bed_w, b_vl_impact_db, b_vl_bed_db,\n"
    "b_tl_db, d_vl_impact_db, d_vl_bed_db (design B - design A).\n"
    "The # summary gives band totals (W) over one-third octaves and the\n"
    "--bands, the energy balance P_t = P_rail + P_fastener + P_s per band,\n"
    "E_TL over the whole band, the peaks of P_t and P_s (prominence >= 3 dB)\n"
    "and the RMS contact force and rail velocity of every wheel.\n"
    "--near D: P_s near the wheels counts the fasteners within D m of a wheel\n"
    "(default: one slab period L_u).  --vs OTHER.ini: design B read with the\n"
    "same --set options; --vs-set key=value (repeatable): design B is CASE\n"
    "with these extra overrides.  Design B uses design A's frequencies.\n"
    "A rigid base gives P_s = 0: vl_bed_db = -inf, tl_db = inf.\n"
    "--formulation moving: the wheels travel (the moving-load Green's\n"
    "function): P_t of every wheel at its force's frequency, P_s at the\n"
    "bed's; columns freq_hz .. tl_db and w<j>_p_impact_w; band totals,\n"
    "peaks and RMS forces as above; no rail / fastener shares, no --vs;\n"
    "refused up front when its estimated memory exceeds --max-memory SIZE\n"
    "(e.g. 2G; default the machine's RAM or ulimit -v).\n";

#define MAX_BANDS 64
#define MAX_PEAKS 8

typedef struct {
    st_case c;
    st_power_spectra *s;
} design;

static int compute(const st_case *c, const double *f, size_t nf, double near,
                   st_power_spectra **s)
{
    st_error e;
    st_roughness *rough = NULL;
    st_track *t = NULL;
    st_power_opts o;
    st_power_opts_init(&o);
    o.near_dist = near;
    int rc = st_roughness_alloc(c, &rough, &e);
    if (rc == ST_OK)
        rc = st_track_alloc(c, &t, &e);
    if (rc == ST_OK)
        rc = st_power_spectra_compute(t, rough, f, nf, &o, s, &e);
    st_track_free(t);
    st_roughness_free(rough);
    return rc == ST_OK ? 0 : cli_fail("%s: %s", c->name, e.msg);
}

/* The bands of the table: every one-third octave inside the grid, then
 * the user's bands. */
static size_t band_list(const st_power_spectra *s, const double (*user)[2],
                        size_t n_user, double (*b)[2], char *kind)
{
    size_t n = 0;
    double f0 = s->f[0], f1 = s->f[s->nf - 1];
    for (int k = -30; k <= 13 && n < MAX_BANDS; k++) {
        double lo, hi;
        st_third_octave_edges(k, &lo, &hi);
        if (lo < f0 || hi > f1)
            continue;
        b[n][0] = lo;
        b[n][1] = hi;
        kind[n++] = 't';
    }
    for (size_t i = 0; i < n_user && n < 2 * MAX_BANDS; i++) {
        b[n][0] = user[i][0];
        b[n][1] = user[i][1];
        kind[n++] = 'u';
    }
    return n;
}

/* The peaks of a power PSD y[0..n-1] at f, as the # peaks line of `power`
 * (shared with the moving formulation's, cmd_power_moving.c). */
void cli_power_peaks(FILE *fp, const char *what, const double *f,
                     const double *y, size_t n)
{
    size_t idx[MAX_PEAKS];
    size_t np = st_power_peaks(y, n, ST_POWER_PROMINENCE_DB, MAX_PEAKS, idx);
    fprintf(fp, "# peaks of %s (local maxima, prominence >= %g dB, the %d "
                "most prominent; Hz:dB):", what, ST_POWER_PROMINENCE_DB,
            MAX_PEAKS);
    for (size_t k = 0; k < np; k++)
        fprintf(fp, " %.2f:%.2f", f[idx[k]], st_power_level_db(y[idx[k]]));
    fprintf(fp, np ? "\n" : " none\n");
}

static void summary(FILE *fp, const design *A, const design *B,
                    const double (*user)[2], size_t n_user)
{
    const st_power_spectra *s = A->s;
    double f0 = s->f[0], f1 = s->f[s->nf - 1];
    st_power_band w, wb;
    double *ptw = malloc(s->nw * sizeof *ptw);
    st_power_band_total(s, f0, f1, &w, ptw);
    fprintf(fp, "# energy balance: max over f of |P_t - P_rail - P_fastener - "
                "P_s| / P_t = %.3e; |sum of wheels - P_t| / P_t = %.3e\n",
            s->balance, s->wheel_sum);
    fprintf(fp, "# total %g-%g Hz (W, per rail side): P_t = %.6g (%.2f dB), "
                "P_s = %.6g (%.2f dB), P_s within %g m = %.6g, E_TL = %.3f dB\n",
            f0, f1, w.pt, st_power_level_db(w.pt), w.bed,
            st_power_level_db(w.bed), s->near_dist, w.bed_near,
            st_power_tl_db(w.pt, w.bed));
    fprintf(fp, "# bookkeeping %g-%g Hz: P_t = P_rail + P_fastener + P_s: "
                "%.6g = %.6g + %.6g + %.6g W (residual %.2e)\n",
            f0, f1, w.pt, w.rail, w.fastener, w.bed,
            (w.pt - w.rail - w.fastener - w.bed) / w.pt);
    for (size_t j = 0; ptw && j < s->nw; j++)
        fprintf(fp, "# wheel %zu at x = %.4g m: P_t = %.6g W (%.2f dB), rms "
                    "contact force %.5g N, rms rail velocity %.5g m/s\n",
                j + 1, s->wheel_x[j], ptw[j], st_power_level_db(ptw[j]),
                st_power_force_rms(s, j, f0, f1),
                st_power_velocity_rms(s, j, f0, f1));
    free(ptw);
    cli_power_peaks(fp, "P_t", s->f, s->pt, s->nf);
    cli_power_peaks(fp, "P_s", s->f, s->bed, s->nf);
    double b[2 * MAX_BANDS][2];
    char kind[2 * MAX_BANDS];
    size_t nb = band_list(s, user, n_user, b, kind);
    fprintf(fp, "# bands: kind,lo_hz,hi_hz,p_impact_w,p_rail_w,p_fastener_w,"
                "p_bed_w,p_bed_near_w,vl_impact_db,vl_bed_db,tl_db,residual%s\n",
            B ? ",b_p_impact_w,b_p_bed_w,b_vl_impact_db,b_vl_bed_db,b_tl_db,"
                "d_vl_impact_db,d_vl_bed_db,d_tl_db" : "");
    for (size_t k = 0; k < nb; k++) {
        st_power_band_total(s, b[k][0], b[k][1], &w, NULL);
        double vt = st_power_level_db(w.pt), vs = st_power_level_db(w.bed);
        double tl = st_power_tl_db(w.pt, w.bed);
        fprintf(fp, "# band: %s,%.5g,%.5g,%.6e,%.6e,%.6e,%.6e,%.6e,%.3f,%.3f,"
                    "%.3f,%.2e", kind[k] == 't' ? "third" : "user", b[k][0],
                b[k][1], w.pt, w.rail, w.fastener, w.bed, w.bed_near, vt, vs,
                tl, w.pt > 0 ? (w.pt - w.rail - w.fastener - w.bed) / w.pt : 0.0);
        if (B) {
            st_power_band_total(B->s, b[k][0], b[k][1], &wb, NULL);
            double bt = st_power_level_db(wb.pt), bs = st_power_level_db(wb.bed);
            double btl = st_power_tl_db(wb.pt, wb.bed);
            fprintf(fp, ",%.6e,%.6e,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f", wb.pt,
                    wb.bed, bt, bs, btl, bt - vt, bs - vs, btl - tl);
        }
        fputc('\n', fp);
    }
    if (B) {
        st_power_band_total(B->s, f0, f1, &wb, NULL);
        st_power_band_total(s, f0, f1, &w, NULL);
        fprintf(fp, "# compare %g-%g Hz: design A %s: P_t %.2f dB, P_s %.2f dB, "
                    "E_TL %.3f dB; design B %s: P_t %.2f dB, P_s %.2f dB, E_TL "
                    "%.3f dB; B - A: %.3f, %.3f, %.3f dB\n",
                f0, f1, A->c.name, st_power_level_db(w.pt),
                st_power_level_db(w.bed), st_power_tl_db(w.pt, w.bed),
                B->c.name, st_power_level_db(wb.pt), st_power_level_db(wb.bed),
                st_power_tl_db(wb.pt, wb.bed),
                st_power_level_db(wb.pt) - st_power_level_db(w.pt),
                st_power_level_db(wb.bed) - st_power_level_db(w.bed),
                st_power_tl_db(wb.pt, wb.bed) - st_power_tl_db(w.pt, w.bed));
    }
}

/* A finite number for gnuplot, or NaN (skipped). */
static double fin(double x)
{
    return isfinite(x) ? x : NAN;
}

static int any_bed_power(const st_power_spectra *s)
{
    for (size_t i = 0; i < s->nf; i++)
        if (s->bed[i] > 0.0)
            return 1;
    return 0;
}

static int plot(const cli_args *a, const design *A, const design *B)
{
    const st_power_spectra *s = A->s;
    char dat[] = "/tmp/slabtrack-power-XXXXXX", bars[] = "/tmp/slabtrack-bars-XXXXXX";
    int fd = mkstemp(dat), fb = mkstemp(bars);
    if (fd < 0 || fb < 0) {
        if (fd >= 0)
            close(fd), unlink(dat);
        if (fb >= 0)
            close(fb), unlink(bars);
        return cli_fail("--plot: cannot create a temporary file");
    }
    FILE *fp = fdopen(fd, "w"), *fq = fdopen(fb, "w");
    for (size_t i = 0; i < s->nf; i++) {
        fprintf(fp, "%.6g %.6g %.6g %.6g", s->f[i], st_power_level_db(s->pt[i]),
                fin(st_power_level_db(s->bed[i])),
                fin(st_power_tl_db(s->pt[i], s->bed[i])));
        if (B)
            fprintf(fp, " %.6g %.6g %.6g", st_power_level_db(B->s->pt[i]),
                    fin(st_power_level_db(B->s->bed[i])),
                    fin(st_power_tl_db(B->s->pt[i], B->s->bed[i])));
        fputc('\n', fp);
    }
    double b[2 * MAX_BANDS][2];
    char kind[2 * MAX_BANDS];
    size_t nb = band_list(s, NULL, 0, b, kind);
    for (size_t k = 0; k < nb; k++) {
        st_power_band w, wb;
        st_power_band_total(s, b[k][0], b[k][1], &w, NULL);
        double vt = st_power_level_db(w.pt), vs = st_power_level_db(w.bed);
        if (B) {
            st_power_band_total(B->s, b[k][0], b[k][1], &wb, NULL);
            vt = st_power_level_db(wb.pt) - vt;
            vs = st_power_level_db(wb.bed) - vs;
        }
        fprintf(fq, "%zu %g %.6g %.6g\n", k,
                st_third_octave_nominal(st_third_octave_index(
                    sqrt(b[k][0] * b[k][1]))), fin(vt), fin(vs));
    }
    fclose(fp);
    fclose(fq);
    char script[8192], name_a[300];
    /* cli_plot_text returns a static buffer: copy the first name */
    snprintf(name_a, sizeof name_a, "%s", cli_plot_text(A->c.name));
    int n = snprintf(script, sizeof script,
        "set multiplot layout 3,1 title 'slabtrack power: %s%s%s, %.0f km/h, "
        "per rail side'\nset grid\nset logscale x\nset xrange [%g:%g]\n"
        "set key outside right\n"
        "set ylabel 'E_{VL} of PSD x 1 Hz (dB re 1e-12 W)'\nunset xlabel\n"
        "plot '%s' u 1:2 w l lw 1.5 t 'P_t %s', '%s' u 1:3 w l lw 1.5 t 'P_s %s'",
        name_a, B ? " vs " : "", B ? cli_plot_text(B->c.name) : "",
        3.6 * A->c.vehicle.speed, s->f[0], s->f[s->nf - 1], dat, B ? "A" : "", dat, B ? "A" : "");
    if (B)
        n += snprintf(script + n, sizeof script - (size_t)n,
                      ", '%s' u 1:5 w l lw 1.5 dt 2 t 'P_t B', '%s' u 1:6 w l "
                      "lw 1.5 dt 2 t 'P_s B'", dat, dat);
    n += snprintf(script + n, sizeof script - (size_t)n,
                  "\nset ylabel 'E_{TL} (dB)'\nset xlabel 'frequency (Hz)'\n");
    if (!any_bed_power(s) && (!B || !any_bed_power(B->s)))
        n += cli_plot_message_panel(script + n, sizeof script - (size_t)n,
                                    s->f[0], s->f[s->nf - 1],
                                    "no track-bed power (a rigid bed): "
                                    "E_TL is not defined");
    else
        n += snprintf(script + n, sizeof script - (size_t)n,
                      "plot '%s' u 1:4 w l lw 1.5 t 'E_{TL}%s'%s%s%s\n",
                      dat, B ? " A" : "", B ? ", '" : "", B ? dat : "",
                      B ? "' u 1:7 w l lw 1.5 dt 2 t 'E_{TL} B'" : "");
    snprintf(script + n, sizeof script - (size_t)n,
             "unset logscale x\nset autoscale x\nset style data histograms\nset style fill solid 0.7\n"
             "set boxwidth 0.8\nset xtics rotate by -60 font ',8'\n"
             "set ylabel '%s'\nset xlabel 'one-third-octave band centre (Hz)'\n"
             "plot '%s' u 3:xtic(sprintf('%%g',$2)) t 'P_t'%s\n"
             "unset multiplot\n",
             B ? "band level B - A (dB)" : "band level (dB re 1e-12 W)", bars,
             any_bed_power(s) && (!B || any_bed_power(B->s)) ? ", '' u 4 t 'P_s'"
                                                             : "");
    int rc = cli_gnuplot(a->plot, script);
    unlink(dat);
    unlink(bars);
    return rc;
}

static void write_rows(FILE *fp, const design *A, const design *B)
{
    const st_power_spectra *s = A->s;
    fprintf(fp, "freq_hz,p_impact_w,p_bed_w,vl_impact_db,vl_bed_db,tl_db,"
                "p_rail_w,p_fastener_w,p_bed_near_w,balance_rel");
    for (size_t j = 0; j < s->nw; j++)
        fprintf(fp, ",w%zu_p_impact_w", j + 1);
    if (B)
        fprintf(fp, ",b_p_impact_w,b_p_bed_w,b_vl_impact_db,b_vl_bed_db,"
                    "b_tl_db,d_vl_impact_db,d_vl_bed_db");
    fputc('\n', fp);
    for (size_t i = 0; i < s->nf; i++) {
        double pt = s->pt[i], ps = s->bed[i];
        double res = pt > 0 ? (pt - s->rail[i] - s->fastener[i] - ps) / pt : 0;
        fprintf(fp, "%.6g,%.9e,%.9e,%.4f,%.4f,%.4f,%.9e,%.9e,%.9e,%.2e",
                s->f[i], pt, ps, st_power_level_db(pt), st_power_level_db(ps),
                st_power_tl_db(pt, ps), s->rail[i], s->fastener[i],
                s->bed_near[i], res);
        for (size_t j = 0; j < s->nw; j++)
            fprintf(fp, ",%.9e", s->pt_wheel[i * s->nw + j]);
        if (B) {
            double bt = B->s->pt[i], bs = B->s->bed[i];
            fprintf(fp, ",%.9e,%.9e,%.4f,%.4f,%.4f,%.4f,%.4f", bt, bs,
                    st_power_level_db(bt), st_power_level_db(bs),
                    st_power_tl_db(bt, bs),
                    st_power_level_db(bt) - st_power_level_db(pt),
                    st_power_level_db(bs) - st_power_level_db(ps));
        }
        fputc('\n', fp);
    }
}

static int write_csv(const cli_args *a, const design *A, const design *B,
                     const double (*user)[2], size_t n_user)
{
    cli_out o;
    int rc = cli_out_open(&o, a->out);
    if (rc)
        return rc;
    const st_power_spectra *s = A->s;
    cli_csv_header(o.fp, a, &A->c);
    fprintf(o.fp, "# formulation: stationary; powers per rail side; PSDs "
                  "(W/Hz) = 2 S_r x power per unit roughness amplitude\n");
    fprintf(o.fp, "# roughness: %s; speed %.4g m/s; %zu wheels at x =",
            A->c.roughness.type, A->c.vehicle.speed, s->nw);
    for (size_t j = 0; j < s->nw; j++)
        fprintf(o.fp, " %.4g", s->wheel_x[j]);
    fprintf(o.fp, " m; P_s near: fasteners within %g m of a wheel\n",
            s->near_dist);
    if (B)
        fprintf(o.fp, "# design B: %s (%s); columns b_* and d_* = B - A\n",
                B->c.name, B->c.path);
    write_rows(o.fp, A, B);
    summary(o.fp, A, B, user, n_user);
    if (a->plot && (rc = plot(a, A, B)) != 0) {
        cli_out_abort(&o);
        return rc;
    }
    return cli_out_commit(&o);
}

/* Design B: --vs OTHER.ini (same overrides) or CASE + --vs-set ones. */
static int load_b(const cli_args *a, st_case *cb)
{
    const char *vs = cli_opt(a, "--vs");
    const char *sets[CLI_MAX_SETS + 40];
    size_t n = 0;
    for (size_t i = 0; i < a->n_sets; i++)
        sets[n++] = a->sets[i];
    for (int i = 0; i < a->n_opt; i++)
        if (strcmp(a->opt_name[i], "--vs-set") == 0 &&
            n < sizeof sets / sizeof sets[0])
            sets[n++] = a->opt_val[i];
    st_error e;
    if (st_case_load(vs ? vs : a->case_path, sets, n, cb, &e) != ST_OK)
        return cli_fail("%s%s", vs ? "--vs: " : "", e.msg);
    cli_case_inputs(vs ? vs : a->case_path, cb);
    if (!vs) { /* a name that tells the two apart in the table and figure */
        char nm[sizeof cb->name];
        snprintf(nm, sizeof nm, "%.60s + %.60s%s", cb->name, sets[a->n_sets],
                 n > a->n_sets + 1 ? " ..." : "");
        memcpy(cb->name, nm, sizeof nm);
    }
    return 0;
}

int cmd_power(int argc, char **argv)
{
    static const char *const opts[] = {"--formulation", "--near", "--bands",
                                       "--vs", "--vs-set", "--max-memory", NULL};
    static const char *const flags[] = {"--progress", NULL};
    cli_args a;
    if (cli_parse(argc, argv, 2, opts, flags, &a))
        return 1;
    if (a.help) {
        fputs(usage, stdout);
        return 0;
    }
    const char *form = cli_opt(&a, "--formulation");
    if (form && strcmp(form, "stationary") != 0 && strcmp(form, "moving") != 0)
        return cli_fail("--formulation %s: stationary or moving", form);
    int moving = form && strcmp(form, "moving") == 0;
    if (moving && (cli_opt(&a, "--vs") || cli_opt(&a, "--vs-set") ||
                   cli_opt(&a, "--near")))
        return cli_fail("--formulation moving: --vs, --vs-set and --near are "
                        "available with the stationary formulation only");
    if (cli_opt(&a, "--vs") && cli_opt(&a, "--vs-set"))
        return cli_fail("--vs and --vs-set: give one of them");
    double user[MAX_BANDS][2];
    size_t n_user = 0;
    st_error e;
    const char *bands = cli_opt(&a, "--bands");
    if (bands && st_power_parse_bands(bands, user, MAX_BANDS, &n_user, &e))
        return cli_fail("%s", e.msg);
    design A = {0}, B = {0};
    int compare = cli_opt(&a, "--vs") || cli_opt(&a, "--vs-set");
    if (cli_load_case(&a, &A.c) || (compare && load_b(&a, &B.c)))
        return 1;
    if (moving)
        return cmd_power_moving(&a, &A.c, (const double (*)[2])user, n_user);
    double near = st_case_period(&A.c);
    if (cli_opt_double(&a, "--near", &near, 0))
        return 1;
    if (!(near >= 0.0))
        return cli_fail("--near %g: must be >= 0 m", near);
    cli_freqs g;
    if (cli_freq_grid(&A.c, &g))
        return 1;
    int rc = compute(&A.c, g.f, g.n, near, &A.s);
    if (rc == 0 && compare)
        rc = compute(&B.c, g.f, g.n, near, &B.s);
    if (rc == 0)
        rc = write_csv(&a, &A, compare ? &B : NULL, user, n_user);
    st_power_spectra_free(A.s);
    st_power_spectra_free(B.s);
    cli_freqs_free(&g);
    return rc;
}
