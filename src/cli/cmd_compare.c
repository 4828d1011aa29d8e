/* src/cli/cmd_compare.c — `slabtrack compare`: a user's time-domain record
 * beside the frequency-domain prediction (docs/TIMEDOMAIN.md).
 *
 * The record is read whole, checked for sampling problems (uneven steps,
 * too short for the lowest bands, sampling too slow for the highest), its
 * spectra estimated with the library's Welch estimator, and the moving
 * formulation's prediction for the same case computed and written beside
 * it: the PSDs at the Welch bins, the one-third-octave band levels and
 * their differences (# band lines), and an overlay figure. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "compare_cli.h"
#include "slabtrack_timedomain.h"

static const char usage[] =
    "usage: slabtrack compare CASE --time-domain FILE.csv [--time-col NAME]\n"
    "         [--force-col NAME] [--accel-col NAME] [--bed-accel-col NAME]\n"
    "         [--wheel J] [--dynamic] [--seg N] [--band-lo F] [--band-hi F]\n"
    "         [--set section.key=value]... [-o FILE.csv|-] [--plot FILE.png|.svg]\n"
    "       slabtrack compare CASE --time-domain FILE.csv --point P=COLUMN...\n"
    "         [--time-col NAME | --rate HZ] [--window T] [--roughness-only]\n"
    "         [--seg N] [--band-lo F] [--band-hi F] [--df F] [--progress]\n"
    "         [--bands-out FILE.csv] [-o FILE.csv|-] [--plot FILE.png|.svg]\n"
    "A time-domain result beside the frequency-domain prediction of the case\n"
    "(moving formulation, solver.harmonics harmonics, roughness of the case\n"
    "from solver.fmin).  FILE.csv: '#' comment lines, a header line of column\n"
    "names, then uniformly sampled rows.  Columns (defaults): time in s\n"
    "(time_s), wheel-rail contact force of wheel J in N (force_n), rail\n"
    "acceleration under the moving contact in m/s^2 (rail_accel_ms2; d2/dt2\n"
    "of the rail deflection under the wheel).  --dynamic: the record holds\n"
    "the dynamic part only (no static load), so the parametric lines of the\n"
    "static load at n v/L_u are not added to the prediction.  A record of\n"
    "`slabtrack force --time-history` is read as it is (column w<J>_n, the\n"
    "dynamic part) without column options.  Spectra: Welch,\n"
    "Hann segments of N samples (default: the power of two >= 0.8 s),\n"
    "50 % overlap.  Bands: the one-third octaves of IEC 61260-1 (exact\n"
    "centres 1000 10^(k/10) Hz, labelled with the nominal 20, 25, 31.5, ...)\n"
    "from the one nearest --band-lo to the one nearest --band-hi (default 20\n"
    "and 1000 Hz).  Output: freq_hz, then <q>_time_psd,\n"
    "<q>_freq_psd per quantity q (force: N^2/Hz, rail_accel: (m/s^2)^2/Hz);\n"
    "'# band,' lines: quantity, nominal centre Hz, exact centre Hz, time dB,\n"
    "frequency dB, difference\n"
    "dB (force re 1 N, acceleration re 1e-6 m/s^2), statistical error dB.\n"
    "\n"
    "Fixed-point records (--point, repeatable, at most 16): accelerometers at\n"
    "fixed points as the train passes, m/s^2, beside `slabtrack response` at\n"
    "the same points.  P is rail:X (X m from a slab start), slab:X,Y or, on\n"
    "a [foundation], baseplate:X[,Y] (as response --at); COLUMN a header\n"
    "name, or a 1-based column number.  The\n"
    "time column is t_s or time_s (or --time-col); a record without one (a\n"
    "header, or numbers only) takes --rate HZ.  The prediction is the\n"
    "passage's energy spectral density over the record's Welch length T_w =\n"
    "K (N/2) dt (what the Welch estimate of a record holding the whole\n"
    "passage estimates; --window T sets another).  Bands given with\n"
    "--band-lo/--band-hi that the record cannot carry are refused; the\n"
    "defaults are narrowed to what it carries.  -o: freq_hz, pK_rec_psd,\n"
    "pK_pred_psd ((m/s^2)^2/Hz), '# band,pK,...' lines: nominal and exact\n"
    "centre, record dB, predicted dB, difference, statistical s.d. dB (re\n"
    "1e-6 m/s^2), prediction converged (1/0); --bands-out: the same as a table\n"
    "(band_hz, centre_hz, pK_rec_db, pK_pred_db, pK_diff_db, pK_stat_db).\n"
    "Example: slabtrack compare cases/crts3_damping.ini --time-domain rec.csv\n"
    "  --point rail:3.115=acc_rail --point slab:3.115,0=acc_slab --plot c.png\n";

enum { Q_FORCE, Q_ACCEL, N_Q };
static const char *const q_name[N_Q] = {"force", "rail_accel"};
static const double q_ref2[N_Q] = {1.0, 1e-12};

/* The record of the moving contact: column q of cli_record is quantity q. */
typedef cli_record record;

static void record_free(record *r)
{
    cli_record_free(r);
}

static int read_record(const char *path, const char *tcol, const char *qcol[N_Q],
                       record *r)
{
    return cli_record_read("--time-domain", path, tcol, 0.0,
                           (const char *const *)qcol, N_Q, r);
}

typedef struct {
    size_t seg, nb, segs;
    double *f, *psd[N_Q];
    int k_lo, k_hi;   /* bands kept */
} estimate;

/* Welch segment and the bands the record can carry; warnings on stderr. */
static int plan(const char *path, const record *r, const cli_args *a,
                estimate *e)
{
    double lo = 20.0, hi = 1000.0, sd = 0.0;
    if (cli_opt_double(a, "--band-lo", &lo, 0) ||
        cli_opt_double(a, "--band-hi", &hi, 0) ||
        cli_opt_double(a, "--seg", &sd, 0))
        return 1;
    if (!(lo > 0 && hi >= lo))
        return cli_fail("--band-lo %g --band-hi %g: need 0 < lo <= hi", lo, hi);
    size_t seg = 8;
    if (sd > 0) {
        if (sd != floor(sd) || sd < 8 || sd > (double)r->n)
            return cli_fail("--seg %g: must be an integer in 8..%zu (the rows)",
                            sd, r->n);
        seg = (size_t)sd;
    } else {
        /* bounded: with a step below ~1e-20 s the doubling would wrap
         * to 0 and never end */
        while ((double)seg * r->dt < 0.8 && seg < ((size_t)1 << 40))
            seg *= 2;
        while (seg > 64 && r->n < 2 * seg)
            seg /= 2;
    }
    if (seg > r->n)
        return cli_fail("%s: %zu rows, segments of %zu", path, r->n, seg);
    double df = 1.0 / ((double)seg * r->dt), fs = 1.0 / r->dt;
    double T = (double)r->n * r->dt, r20 = pow(10.0, 1.0 / 20.0);
    /* the bands whose exact centres are nearest to lo and hi */
    int k_lo = st_third_octave_index(lo);
    int k_hi = st_third_octave_index(hi), k0 = k_lo, k1 = k_hi;
    /* a band needs two Welch bins; and its top edge below fs/2.5 */
    while (k_lo <= k_hi &&
           st_third_octave_centre(k_lo) * (r20 - 1 / r20) < 2 * df)
        k_lo++;
    while (k_hi >= k_lo && st_third_octave_centre(k_hi) * r20 > fs / 2.5)
        k_hi--;
    if (k_lo > k0)
        fprintf(stderr, "slabtrack compare: warning: %s: %.3g s sampled in "
                "segments of %.3g s (%.3g Hz bins) is too short for the bands "
                "below %.4g Hz: they are left out (a band needs two bins: the "
                "%.4g Hz band needs segments of %.3g s and a record of "
                "several)\n", path, T, (double)seg * r->dt, df,
                st_third_octave_nominal(k_lo), st_third_octave_nominal(k0),
                2.0 / (st_third_octave_centre(k0) * (r20 - 1 / r20)));
    if (k_hi < k1)
        fprintf(stderr, "slabtrack compare: warning: %s: sampling frequency "
                "%.5g Hz is below 2.5 times the top edge of the %.4g Hz band "
                "(aliasing risk): bands above %.4g Hz are left out\n", path,
                fs, st_third_octave_nominal(k1), st_third_octave_nominal(k_hi));
    if (k_lo > k_hi)
        return cli_fail("%s: no one-third-octave band of %g-%g Hz can be "
                        "estimated from %.3g s sampled at %.5g Hz", path, lo, hi,
                        T, fs);
    e->seg = seg;
    e->k_lo = k_lo;
    e->k_hi = k_hi;
    e->segs = (r->n - seg) / (seg / 2) + 1;
    if (e->segs < 4)
        fprintf(stderr, "slabtrack compare: warning: %s: only %zu Welch "
                "segments: band levels have a large statistical error\n",
                path, e->segs);
    return 0;
}

static int welch(const record *r, estimate *e)
{
    size_t nk = e->seg / 2 + 1;
    e->f = malloc(nk * sizeof *e->f);
    if (!e->f)
        return cli_fail("out of memory");
    for (size_t k = 0; k < nk; k++)
        e->f[k] = (double)k / ((double)e->seg * r->dt);
    for (int q = 0; q < N_Q; q++) {
        if (!r->x[q])
            continue;
        st_error err;
        e->psd[q] = malloc(nk * sizeof(double));
        if (!e->psd[q] ||
            st_welch_psd(r->x[q], r->n, r->dt, e->seg, e->psd[q], &e->nb, &err))
            return cli_fail("Welch estimate: %s", e->psd[q] ? err.msg : "out of memory");
    }
    return 0;
}

static void estimate_free(estimate *e)
{
    free(e->f);
    for (int q = 0; q < N_Q; q++)
        free(e->psd[q]);
}

/* Linear interpolation of the prediction at f (0 outside). */
static double interp(const double *x, const double *y, size_t n, double f)
{
    return st_spectrum_at(x, y, 1, n, f);
}

/* Band power of the prediction: the continuous PSD plus the lines in it. */
static double fd_band(const st_td_prediction *p, int q, int with_lines,
                      double lo, double hi)
{
    const double *s = q == Q_FORCE ? p->force_psd : p->accel_psd;
    double b = st_band_integral(p->f, s, p->n, lo, hi);
    const double *amp = q == Q_FORCE ? p->line_force : p->line_accel;
    for (size_t i = 0; with_lines && i < p->n_lines; i++)
        if (p->line_f[i] >= lo && p->line_f[i] < hi)
            b += 0.5 * amp[i] * amp[i];
    return b;
}

static int plot(const cli_args *a, const st_case *c, const record *r,
                const estimate *e, const st_td_prediction *p)
{
    char dat[] = "/tmp/slabtrack-plot-XXXXXX";
    int fd = mkstemp(dat);
    if (fd < 0)
        return cli_fail("--plot: cannot create a temporary file");
    FILE *fp = fdopen(fd, "w");
    for (size_t k = 1; k < e->nb; k++) {
        fprintf(fp, "%.6g", e->f[k]);
        for (int q = 0; q < N_Q; q++)
            if (r->x[q]) {
                const double *s = q == Q_FORCE ? p->force_psd : p->accel_psd;
                fprintf(fp, " %.6e %.6e", e->psd[q][k], interp(p->f, s, p->n, e->f[k]));
            }
        fputc('\n', fp);
    }
    fclose(fp);
    char script[4096];
    int nq = (r->x[0] != NULL) + (r->x[1] != NULL), n, colno = 2;
    n = snprintf(script, sizeof script, "set multiplot layout %d,1 title "
                 "'slabtrack compare: %s, %.0f km/h'\nset grid\nset logscale xy\n"
                 "set format y '10^{%%L}'\nset xrange [%g:%g]\n", nq,
                 cli_plot_text(c->name), 3.6 * c->vehicle.speed,
                 st_third_octave_centre(e->k_lo) / 1.2,
                 st_third_octave_centre(e->k_hi) * 1.2);
    for (int q = 0; q < N_Q; q++) {
        if (!r->x[q])
            continue;
        n += snprintf(script + n, sizeof script - (size_t)n,
                      "set ylabel '%s PSD (%s)'\nset xlabel 'frequency (Hz)'\n"
                      "plot '%s' u 1:%d w l lw 1.2 t 'time domain (Welch)', "
                      "'%s' u 1:%d w l lw 1.5 t 'frequency domain (moving)'\n",
                      q == Q_FORCE ? "force" : "rail acceleration",
                      q == Q_FORCE ? "N^2/Hz" : "(m/s^2)^2/Hz", dat, colno, dat,
                      colno + 1);
        colno += 2;
    }
    snprintf(script + n, sizeof script - (size_t)n, "unset multiplot\n");
    int rc = cli_gnuplot(a->plot, script);
    unlink(dat);
    return rc;
}

static int write_out(const cli_args *a, const st_case *c, const char *path,
                     const record *r, const estimate *e,
                     const st_td_prediction *p, int with_lines)
{
    cli_out o;
    int rc = cli_out_open(&o, a->out);
    if (rc)
        return rc;
    cli_csv_header(o.fp, a, c);
    fprintf(o.fp, "# time domain: %s, %zu rows, dt %.6g s (%.6g s), Welch "
                  "segments of %zu samples (%.4g Hz bins), %zu segments\n",
            path, r->n, r->dt, (double)r->n * r->dt, e->seg,
            e->f[1], e->segs);
    fprintf(o.fp, "# frequency domain: moving formulation, %zu harmonics of "
                  "f_L = %.5g Hz, static load %.6g N, contact %.5g N/m, "
                  "parametric lines %s\nfreq_hz", p->n_lines, p->f_pass, p->p0,
            p->k_h, with_lines ? "added to the bands" : "not added (--dynamic)");
    for (int q = 0; q < N_Q; q++)
        if (r->x[q])
            fprintf(o.fp, ",%s_time_psd,%s_freq_psd", q_name[q], q_name[q]);
    fputc('\n', o.fp);
    for (size_t k = 1; k < e->nb; k++) {
        fprintf(o.fp, "%.6g", e->f[k]);
        for (int q = 0; q < N_Q; q++)
            if (r->x[q]) {
                const double *s = q == Q_FORCE ? p->force_psd : p->accel_psd;
                fprintf(o.fp, ",%.6e,%.6e", e->psd[q][k],
                        interp(p->f, s, p->n, e->f[k]));
            }
        fputc('\n', o.fp);
    }
    fprintf(o.fp, "# band,quantity,nominal_hz,centre_hz,time_db,freq_db,"
                  "diff_db,stat_db\n");
    for (int q = 0; q < N_Q; q++) {
        if (!r->x[q])
            continue;
        double worst = 0, wfc = 0;
        for (int k = e->k_lo; k <= e->k_hi; k++) {
            double fc = st_third_octave_nominal(k), lo, hi;
            st_third_octave_edges(k, &lo, &hi);
            double bt = st_band_integral(e->f, e->psd[q], e->nb, lo, hi);
            double bf = fd_band(p, q, with_lines, lo, hi);
            double lt = 10 * log10(bt / q_ref2[q]), lf = 10 * log10(bf / q_ref2[q]);
            double bins = (hi - lo) / e->f[1];
            double sd = 10 * log10(1 + 1 / sqrt((double)e->segs * bins));
            fprintf(o.fp, "# band,%s,%g,%.5g,%.3f,%.3f,%+.3f,%.3f\n",
                    q_name[q], fc, st_third_octave_centre(k), lt, lf, lt - lf,
                    sd);
            if (fabs(lt - lf) > fabs(worst))
                worst = lt - lf, wfc = fc;
        }
        fprintf(o.fp, "# summary: %s: worst band difference %+.2f dB at %.5g Hz\n",
                q_name[q], worst, wfc);
    }
    if (a->plot && (rc = plot(a, c, r, e, p)) != 0) {
        cli_out_abort(&o);
        return rc;
    }
    return cli_out_commit(&o);
}

static int predict(const cli_args *a, st_case *c, const estimate *e,
                   st_td_prediction **p)
{
    double wd = 1.0;
    if (cli_opt_double(a, "--wheel", &wd, 0))
        return 1;
    if (!(wd >= 1) || wd != floor(wd))
        return cli_fail("--wheel %g: must be an integer >= 1", wd);
    int N = c->solver.harmonics;
    double fL = c->vehicle.speed / st_case_period(c);
    /* roughness up to N f_L above the top band reaches it as a sideband */
    double top_edge, bottom_edge;
    st_third_octave_edges(e->k_hi, &bottom_edge, &top_edge);
    double top = top_edge + N * fL;
    double df = c->solver.df > 0 ? c->solver.df : 1.0;
    /* the track's band: the library's sideband rule (and the Doppler
     * shifts of the moving-load Green's function) above the top */
    c->solver.fmax = st_moving_track_fmax(c, top);
    st_track *t = NULL;
    st_error err;
    if (st_track_alloc(c, &t, &err) != ST_OK)
        return cli_fail("%s", err.msg);
    int rc = st_td_predict(t, N, top, df, c->solver.fmin, (size_t)wd - 1, p, &err);
    st_track_free(t);
    return rc == ST_OK ? 0 : cli_fail("prediction: %s", err.msg);
}

int cmd_compare(int argc, char **argv)
{
    static const char *const opts[] = {"--time-domain", "--time-col",
                                       "--force-col", "--accel-col",
                                       "--bed-accel-col", "--wheel", "--seg",
                                       "--band-lo", "--band-hi", "--point",
                                       "--rate", "--window", "--bands-out",
                                       NULL};
    static const char *const flags[] = {"--dynamic", "--roughness-only",
                                        "--progress", NULL};
    cli_args a;
    if (cli_parse(argc, argv, 2, opts, flags, &a))
        return 1;
    if (a.help) {
        fputs(usage, stdout);
        return 0;
    }
    const char *path = cli_opt(&a, "--time-domain");
    if (!path)
        return cli_fail("compare: --time-domain FILE.csv is required");
    if (cli_opt(&a, "--point")) {
        static const char *const contact_only[] = {
            "--force-col", "--accel-col", "--bed-accel-col", "--wheel",
            "--dynamic"};
        for (size_t i = 0; i < sizeof contact_only / sizeof *contact_only; i++)
            if (cli_opt(&a, contact_only[i]))
                return cli_fail("%s: for the moving contact's record, not "
                                "with --point (fixed-point records)",
                                contact_only[i]);
        st_case fc;
        if (cli_load_case(&a, &fc))
            return 1;
        cli_input_add(path);
        return cmd_compare_fixed(&a, &fc, path);
    }
    static const char *const fixed_only[] = {"--rate", "--window",
                                             "--bands-out", "--roughness-only"};
    for (size_t i = 0; i < sizeof fixed_only / sizeof *fixed_only; i++)
        if (cli_opt(&a, fixed_only[i]))
            return cli_fail("%s: only with --point (fixed-point records)",
                            fixed_only[i]);
    if (cli_opt(&a, "--bed-accel-col"))
        return cli_fail("--bed-accel-col: the track-bed acceleration has no "
                        "frequency-domain prediction under a moving load in "
                        "this version (force and rail acceleration only)");
    const char *tcol = cli_opt(&a, "--time-col") ? cli_opt(&a, "--time-col") : "time_s";
    const char *qcol[N_Q] = {cli_opt(&a, "--force-col"), cli_opt(&a, "--accel-col")};
    int explicit_cols = qcol[0] || qcol[1], own_history = 0;
    char wcol[32];
    st_case c;
    if (cli_load_case(&a, &c))
        return 1;
    cli_input_add(path);
    if (!explicit_cols) {
        /* the defaults, each where the header has it */
        if (cli_record_has(path, "force_n"))
            qcol[Q_FORCE] = "force_n";
        if (cli_record_has(path, "rail_accel_ms2"))
            qcol[Q_ACCEL] = "rail_accel_ms2";
        /* slabtrack force --time-history: wheel J's force in w<J>_n, the
         * dynamic part only (its header says so) */
        double wd = 1.0;
        if (cli_opt_double(&a, "--wheel", &wd, 0))
            return 1;
        snprintf(wcol, sizeof wcol, "w%.0f_n", wd);
        if (!qcol[0] && !qcol[1] && cli_record_has(path, "roughness_m") &&
            cli_record_has(path, wcol)) {
            qcol[Q_FORCE] = wcol;
            own_history = 1;
        }
        if (!qcol[0] && !qcol[1] && access(path, R_OK) == 0)
            return cli_fail("%s: no column force_n or rail_accel_ms2 in the "
                            "header: name the columns with --force-col / "
                            "--accel-col", path);
    }
    record r;
    if (read_record(path, tcol, qcol, &r))
        return 1;
    estimate e = {0};
    st_td_prediction *p = NULL;
    cli_progress pr;
    int show = cli_progress_init(&pr, &a);
    int rc = plan(path, &r, &a, &e);
    if (rc == 0 && show)
        cli_progress_step(1, 2, "Welch spectra of the record", &pr);
    if (rc == 0)
        rc = welch(&r, &e);
    if (rc == 0 && show)
        cli_progress_step(2, 2, "prediction (moving formulation)", &pr);
    if (rc == 0)
        rc = predict(&a, &c, &e, &p);
    cli_progress_end(&pr);
    if (rc == 0)
        rc = write_out(&a, &c, path, &r, &e, p,
                       !cli_opt(&a, "--dynamic") && !own_history);
    st_td_prediction_free(p);
    estimate_free(&e);
    record_free(&r);
    return rc;
}
