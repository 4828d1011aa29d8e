/* src/cli/cmd_response.c — `slabtrack response`: what an accelerometer at a
 * fixed point of the rail or the slab measures as the train passes
 * (docs/RESPONSE.md).  Parses the points, calls st_response_compute,
 * prints the spectra and the one-third-octave levels. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

static const char usage[] =
    "usage: slabtrack response CASE --at rail:X | slab:X,Y | baseplate:X[,Y]\n"
    "         [--at ...]...\n"
    "         [--window T] [--bands-out FILE.csv] [--roughness-only]\n"
    "         [--time-history FILE.csv [--seed S]] [--max-memory SIZE]\n"
    "         [--set section.key=value]...\n"
    "         [--fmin F] [--fmax F] [--df F] [-o FILE.csv|-]\n"
    "The vertical response at fixed points of the track as the whole train\n"
    "passes at vehicle.speed under the case's roughness, from the moving\n"
    "formulation (solver.harmonics, solver.doppler, solver.kappa_max): the\n"
    "Floquet field of every wheel's force of every roughness component and\n"
    "sideband at the point, and of the parametric excitation (the static\n"
    "loads passing, with their slab- and fastener-passing harmonics; not\n"
    "with --roughness-only).  rail:X is the rail at X m from a slab start;\n"
    "slab:X,Y the slab surface at X m from its start, Y m across (left rail\n"
    "at +g/2), from the track-bed modes there; baseplate:X[,Y] the baseplate\n"
    "(Y = 0 by default) of a case with a [foundation], from the baseplate\n"
    "part of the same coupled modes (without one the baseplate is the\n"
    "rigid ground and does not move: refused).\n"
    "The response is a transient (each wheel comes and goes); the columns\n"
    "are its PSD over the passage window T_p = ESD/T_p (default T_p = (train\n"
    "length + 2 L_u)/v, stated in the header), which is what the Welch\n"
    "spectrum of a record of length T_p around the passage estimates.\n"
    "Columns: freq_hz, then pK_disp_psd (m^2/Hz), pK_vel_psd ((m/s)^2/Hz),\n"
    "pK_accel_psd ((m/s^2)^2/Hz) for every --at point K = 1, 2, ... in order.\n"
    "--bands-out: band_hz (nominal one-third-octave centre), then pK_accel_db\n"
    "(dB re 1e-6 m/s^2, ISO 1683) and pK_vel_db (dB re 1e-9 m/s).\n"
    "--time-history: one synthesised passage, the train entering and leaving\n"
    "(the static loads' deflection bowls passing, plus one roughness\n"
    "realisation with random phases from --seed, default 1: the same seed\n"
    "gives the same file), band-limited to 0..fmax: t_s, then pK_disp_m,\n"
    "pK_vel_m_s, pK_accel_m_s2; the header and stdout give each point's\n"
    "peaks and running-RMS maxima (unweighted, linear over the last 1 s:\n"
    "ISO 2631-1's MTVV).\n"
    "Refused before computing when the moving formulation's memory estimate\n"
    "exceeds --max-memory SIZE (e.g. 2G; default the machine's RAM or\n"
    "ulimit -v), as for force (docs/MOVING.md, \"Memory\").\n";

#define MAX_AT 16

/* "rail:X" or "slab:X,Y" into *p; 1 after the message. */
static int parse_at(const char *s, st_at *p)
{
    char *end;
    if (strncmp(s, "rail:", 5) == 0) {
        p->kind = ST_AT_RAIL;
        p->x = strtod(s + 5, &end);
        p->y = 0.0;
        if (end == s + 5 || *end != '\0' || !isfinite(p->x))
            return cli_fail("--at %s: rail:X needs a number X (m from a slab "
                            "start)", s);
        return 0;
    }
    if (strncmp(s, "slab:", 5) == 0) {
        p->kind = ST_AT_SLAB;
        p->x = strtod(s + 5, &end);
        if (end == s + 5 || *end != ',')
            return cli_fail("--at %s: slab:X,Y needs two numbers (m)", s);
        const char *ys = end + 1;
        p->y = strtod(ys, &end);
        if (end == ys || *end != '\0' || !isfinite(p->x) || !isfinite(p->y))
            return cli_fail("--at %s: slab:X,Y needs two numbers (m)", s);
        return 0;
    }
    if (strncmp(s, "baseplate:", 10) == 0) {
        /* baseplate:X on its centre line, or baseplate:X,Y */
        p->kind = ST_AT_BASEPLATE;
        p->x = strtod(s + 10, &end);
        p->y = 0.0;
        if (end != s + 10 && *end == ',') {
            const char *ys = end + 1;
            p->y = strtod(ys, &end);
            if (end == ys)
                end = (char *)s; /* fails below */
        }
        if (end == s + 10 || end == s || *end != '\0' || !isfinite(p->x) ||
            !isfinite(p->y))
            return cli_fail("--at %s: baseplate:X or baseplate:X,Y needs "
                            "numbers (m)", s);
        return 0;
    }
    return cli_fail("--at %s: must be rail:X, slab:X,Y or baseplate:X[,Y]", s);
}

static void write_spectra(FILE *fp, const st_response *r)
{
    fputs("freq_hz", fp);
    for (size_t k = 0; k < r->n_at; k++)
        fprintf(fp, ",p%zu_disp_psd,p%zu_vel_psd,p%zu_accel_psd", k + 1,
                k + 1, k + 1);
    fputc('\n', fp);
    for (size_t i = 0; i < r->nf; i++) {
        fprintf(fp, "%.6g", r->f[i]);
        for (size_t k = 0; k < r->n_at; k++) {
            size_t z = i * r->n_at + k;
            fprintf(fp, ",%.9e,%.9e,%.9e", r->disp[z], r->vel[z], r->accel[z]);
        }
        fputc('\n', fp);
    }
}

static int write_bands(FILE *fp, const st_response *r)
{
    enum { MAXB = 64 };
    int band[MAXB];
    double (*a)[MAXB] = malloc(r->n_at * sizeof *a);
    double (*v)[MAXB] = malloc(r->n_at * sizeof *v);
    if (!a || !v) {
        free(a), free(v);
        return cli_fail("--bands-out: out of memory");
    }
    size_t nb = 0;
    for (size_t k = 0; k < r->n_at; k++)
        nb = st_response_bands(r, k, band, a[k], v[k], MAXB);
    /* docs/RESPONSE.md, "Resolution": a band narrower than BAND_MIN_BINS
     * bins of the grid is not converged (the passage spectrum has ~1 Hz
     * features below 25 Hz: 2-3 dB at df = 1 Hz, against 0.44 dB from
     * 25 Hz up) */
    const double BAND_MIN_BINS = 5.0, rel_width = 0.2308; /* 10^.05 - 10^-.05 */
    double f_ok = BAND_MIN_BINS * r->delta / rel_width;
    if (nb && st_third_octave_centre(band[0]) < f_ok)
        fprintf(fp, "# bands below %.4g Hz hold fewer than %.0f bins of %.4g "
                    "Hz: their levels are NOT converged (up to 3 dB at df = 1 "
                    "Hz); a smaller --df resolves them (docs/RESPONSE.md)\n",
                f_ok, BAND_MIN_BINS, r->delta);
    fputs("band_hz", fp);
    for (size_t k = 0; k < r->n_at; k++)
        fprintf(fp, ",p%zu_accel_db,p%zu_vel_db", k + 1, k + 1);
    fputc('\n', fp);
    for (size_t b = 0; b < nb; b++) {
        fprintf(fp, "%g", st_third_octave_nominal(band[b]));
        for (size_t k = 0; k < r->n_at; k++)
            fprintf(fp, ",%.3f,%.3f", a[k][b], v[k][b]);
        fputc('\n', fp);
    }
    free(a), free(v);
    return 0;
}

static void header(FILE *fp, const cli_args *a, const st_case *c,
                   const st_at *at, const st_response *r)
{
    cli_csv_header(fp, a, c);
    fprintf(fp, "# fixed-point response, moving formulation: %d slab-passing "
                "harmonics, f_L = %.5g Hz, %zu wheels at %.4g m/s, |kappa| <= "
                "%g rad/m, bins of %.6g Hz\n",
            r->harmonics, r->fL, r->n_wheels, c->vehicle.speed, r->kappa_max,
            r->delta);
    cli_moving_choice(fp, c, c->solver.fmax, 0);
    fprintf(fp, "# excitation: roughness (%s)%s\n", c->roughness.type,
            r->parametric ? " + the parametric excitation (the static loads "
                            "passing and their harmonics at n f_L), "
                            "uncorrelated: their ESDs add"
                          : " only (--roughness-only)");
    /* docs/MOVING.md: the 2v/d and higher fastener lines are not converged */
    double f2 = 2.0 * c->vehicle.speed / c->fastener.spacing;
    if (r->parametric && r->harmonics * r->fL >= f2 * (1.0 - 1e-9))
        fprintf(fp, "# parametric excitation: its lines at and above 2 v/d = "
                    "%.4f Hz are NOT converged (they change by 10-50 %% with "
                    "solver.df, solver.harmonics and solver.kappa_max; "
                    "docs/MOVING.md)\n", f2);
    fprintf(fp, "# passage window T_p = %.6g s: PSD = ESD/T_p, ESD the "
                "expected energy spectral density of one passage "
                "(docs/RESPONSE.md)\n", r->window_s);
    for (size_t k = 0; k < r->n_at; k++) {
        if (at[k].kind == ST_AT_RAIL)
            fprintf(fp, "# p%zu: rail at x = %g m\n", k + 1, at[k].x);
        else
            fprintf(fp, "# p%zu: %s at x = %g m, y = %g m\n", k + 1,
                    at[k].kind == ST_AT_SLAB ? "slab" : "baseplate", at[k].x,
                    at[k].y);
    }
}

static void history_stats(FILE *fp, const char *lead, const st_response *r)
{
    for (size_t k = 0; k < r->n_at; k++)
        fprintf(fp, "%sp%zu: peak %.4e m, %.4e m/s, %.4e m/s^2; running RMS "
                    "(%g s, linear) max %.4e m/s, %.4e m/s^2\n", lead, k + 1,
                r->peak_disp[k], r->peak_vel[k], r->peak_accel[k],
                r->rms_window_s, r->rms_vel_max[k], r->rms_accel_max[k]);
}

static int write_history(const cli_args *a, const st_case *c, const st_at *at,
                         const st_response *r, unsigned long seed, cli_out *o)
{
    FILE *fp = o->fp;
    header(fp, a, c, at, r);
    fprintf(fp, "# time history: one passage, seed %lu (roughness phases; the "
                "static loads' part is deterministic), %s, band 0..%.6g Hz, "
                "dt = %.6g s, %zu samples; the first wheel %.4g m before the "
                "first point at the start, the last %.4g m past the last at "
                "the end; t_s from the start\n", seed,
            r->parametric ? "roughness + the static loads passing" : "roughness only",
            r->f[r->nf - 1] + 0.5 * r->delta, r->dt, r->nt, r->lead_m, r->lead_m);
    history_stats(fp, "# ", r);
    fputs("t_s", fp);
    for (size_t k = 0; k < r->n_at; k++)
        fprintf(fp, ",p%zu_disp_m,p%zu_vel_m_s,p%zu_accel_m_s2", k + 1, k + 1,
                k + 1);
    fputc('\n', fp);
    for (size_t n = 0; n < r->nt; n++) {
        fprintf(fp, "%.8g", (double)n * r->dt);
        for (size_t k = 0; k < r->n_at; k++) {
            size_t z = n * r->n_at + k;
            fprintf(fp, ",%.8e,%.8e,%.8e", r->th_disp[z], r->th_vel[z],
                    r->th_accel[z]);
        }
        fputc('\n', fp);
    }
    return 0;
}

int cmd_response(int argc, char **argv)
{
    static const char *const opts[] = {"--at", "--window", "--bands-out",
                                       "--time-history", "--seed",
                                       "--max-memory", NULL};
    static const char *const flags[] = {"--roughness-only", NULL};
    cli_args a;
    if (cli_parse(argc, argv, 2, opts, flags, &a))
        return 1;
    if (a.help) {
        fputs(usage, stdout);
        return 0;
    }
    st_at at[MAX_AT];
    size_t n_at = 0;
    for (int i = 0; i < a.n_opt; i++) {
        if (strcmp(a.opt_name[i], "--at") != 0)
            continue;
        if (n_at >= MAX_AT)
            return cli_fail("--at: at most %d points", MAX_AT);
        if (parse_at(a.opt_val[i], &at[n_at]))
            return 1;
        n_at++;
    }
    if (n_at == 0)
        return cli_fail("response: give at least one --at rail:X, "
                        "slab:X,Y or baseplate:X[,Y]");
    st_response_opts o;
    st_response_opts_init(&o);
    o.roughness_only = cli_opt(&a, "--roughness-only") != NULL;
    if (cli_opt_double(&a, "--window", &o.window_s, 0))
        return 1;
    if (cli_opt(&a, "--window") && !(o.window_s > 0.0 && o.window_s < 1e6))
        return cli_fail("--window %s: must be a duration > 0 s",
                        cli_opt(&a, "--window"));
    const char *thp = cli_opt(&a, "--time-history");
    double seed_d = (double)o.seed;
    if (!thp && cli_opt(&a, "--seed"))
        return cli_fail("--seed: only with --time-history");
    if (cli_opt_double(&a, "--seed", &seed_d, 0))
        return 1;
    if (!(seed_d >= 0.0) || seed_d != floor(seed_d) || seed_d > 4294967295.0)
        return cli_fail("--seed %g: must be an integer >= 0", seed_d);
    o.time_history = thp != NULL;
    o.seed = (unsigned long)seed_d;
    st_case c;
    if (cli_load_case(&a, &c))
        return 1;
    st_error e;
    if (st_response_check(&c, at, n_at, &e) != ST_OK)
        return cli_fail("--at: %s", e.msg);
    cli_freqs g;
    if (cli_freq_grid(&c, &g))
        return 1;
    if (cli_response_memory_check(&a, &c, g.f, g.n, !o.roughness_only)) {
        cli_freqs_free(&g);
        return 1;
    }
    o.fmin = g.f[0];
    o.fmax = g.f[g.n - 1];
    o.df = g.n > 1 ? (o.fmax - o.fmin) / (double)(g.n - 1) : 1.0;
    cli_freqs_free(&g);
    st_response *r = NULL;
    if (st_response_compute(&c, at, n_at, &o, &r, &e) != ST_OK)
        return cli_fail("%s: %s", c.name, e.msg);
    cli_out out, bo, ho;
    int rc = cli_out_open(&out, a.out);
    const char *bp = cli_opt(&a, "--bands-out");
    if (rc == 0 && bp && (rc = cli_out_open_as(&bo, "--bands-out", bp)) != 0)
        cli_out_abort(&out);
    if (rc == 0 && thp && (rc = cli_out_open_as(&ho, "--time-history", thp)) != 0) {
        if (bp)
            cli_out_abort(&bo);
        cli_out_abort(&out);
    }
    if (rc == 0 && thp)
        write_history(&a, &c, at, r, o.seed, &ho);
    if (rc == 0) {
        header(out.fp, &a, &c, at, r);
        write_spectra(out.fp, r);
        if (bp) {
            header(bo.fp, &a, &c, at, r);
            if ((rc = write_bands(bo.fp, r)) != 0) {
                cli_out_abort(&bo);
                cli_out_abort(&out);
                if (thp)
                    cli_out_abort(&ho);
            }
        }
    }
    if (rc == 0 && thp && (rc = cli_out_commit(&ho)) != 0) {
        if (bp)
            cli_out_abort(&bo);
        cli_out_abort(&out);
    }
    if (rc == 0 && bp && (rc = cli_out_commit(&bo)) != 0)
        cli_out_abort(&out);
    if (rc == 0)
        rc = cli_out_commit(&out);
    if (rc == 0 && thp)
        history_stats(out.to_stdout ? stderr : stdout, "time history ", r);
    st_response_free(r);
    return rc;
}
