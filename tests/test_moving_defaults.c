/* tests/test_moving_defaults.c — the moving formulation's automatic N and
 * κ_max (issue 10, docs/MOVING.md "Automatic N and κ_max"):
 *  - the case reader's "not set" state of solver.harmonics and
 *    solver.kappa_max: absent or "auto" is automatic, a value is the
 *    user's; st_case_get_text reads "auto";
 *  - st_moving_choose on the reference track against the closed form of
 *    its rule (L_u/d = 9 fastener spans per unit, d = 0.63 m);
 *  - more harmonics than the track's band: st_moving_spectra_compute
 *    builds the band needed; a track built for less is refused before any
 *    computing, naming solver.fmax and solver.harmonics;
 *  - the parametric lines at the automatic values against the independent
 *    time-domain solver (src/timedomain, a smooth rail under the static
 *    load): the first three fastener-passing lines on the rigid base and
 *    on the damping mat, and the first four slab-passing lines on the
 *    damping mat (on the uniformly supported rigid base they are zero),
 *    300 km/h, within 2 %. */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "slabtrack.h"
#include "slabtrack_power.h"
#include "slabtrack_timedomain.h"
#include "line_amp.h"
#include "td_case.h"
#include "st_test.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* Rail elements per fastener span of the time domain: its default 6
 * puts 3v/d 1.6 % low against 12 (docs/MOVING.md, "Against the time
 * domain"). */
#define TD_N_EL 12

static double cpu_now(void) { return (double)clock() / CLOCKS_PER_SEC; }

/* ---------------------------------------------- the case reader's "auto" */

static void check_key(const st_case *c, const char *key, const char *want,
                      const char *what)
{
    char buf[64];
    st_error e;
    int rc = st_case_get_text(c, key, buf, sizeof buf, &e);
    st_test_true(rc == ST_OK && !strcmp(buf, want), "%s: %s reads \"%s\" "
                 "(want \"%s\")", what, key, rc == ST_OK ? buf : e.msg, want);
}

static void test_case_auto(void)
{
    st_case c;
    st_error e;
    /* rigid_support.ini has no solver.harmonics nor solver.kappa_max */
    int rc = st_case_load("cases/rigid_support.ini", NULL, 0, &c, &e);
    st_test_true(rc == ST_OK, "load cases/rigid_support.ini: %s",
                 rc == ST_OK ? "ok" : e.msg);
    if (rc != ST_OK)
        return;
    st_test_true(c.solver.harmonics_auto && c.solver.kappa_max_auto,
                 "keys absent: harmonics_auto = %d, kappa_max_auto = %d "
                 "(want 1, 1)", c.solver.harmonics_auto,
                 c.solver.kappa_max_auto);
    check_key(&c, "solver.harmonics", "auto", "absent");
    check_key(&c, "solver.kappa_max", "auto", "absent");
    double v;
    rc = st_case_get_number(&c, "solver.harmonics", &v, &e);
    st_test_true(rc == ST_EINVAL && strstr(e.msg, "auto"), "absent: "
                 "st_case_get_number(solver.harmonics) is ST_EINVAL naming "
                 "\"auto\" (%s)", rc ? e.msg : "no error");

    const char *set[] = {"solver.harmonics=14", "solver.kappa_max = 20"};
    rc = st_case_load("cases/rigid_support.ini", set, 2, &c, &e);
    st_test_true(rc == ST_OK && !c.solver.harmonics_auto &&
                 !c.solver.kappa_max_auto && c.solver.harmonics == 14 &&
                 c.solver.kappa_max == 20.0, "--set solver.harmonics=14, "
                 "solver.kappa_max=20: the user's values (%d, %g), not "
                 "automatic", c.solver.harmonics, c.solver.kappa_max);
    check_key(&c, "solver.harmonics", "14", "--set 14");

    /* crts3_damping.ini says "harmonics = auto" */
    rc = st_case_load("cases/crts3_damping.ini", NULL, 0, &c, &e);
    st_test_true(rc == ST_OK && c.solver.harmonics_auto,
                 "harmonics = auto in the file: automatic (auto = %d)",
                 c.solver.harmonics_auto);
    /* a file that sets both: rigid_support.ini with two [solver] lines */
    char path[] = "/tmp/st_test_mvdef_case_XXXXXX";
    int fd = mkstemp(path);
    FILE *in = fopen("cases/rigid_support.ini", "r");
    FILE *out = fd >= 0 ? fdopen(fd, "w") : NULL;
    char line[1024];
    while (in && out && fgets(line, sizeof line, in)) {
        fputs(line, out);
        if (!strncmp(line, "[solver]", 8))
            fputs("harmonics = 10\nkappa_max = 20\n", out);
    }
    if (in)
        fclose(in);
    if (out)
        fclose(out);
    rc = in && out ? st_case_load(path, NULL, 0, &c, &e) : ST_EIO;
    st_test_true(rc == ST_OK && !c.solver.harmonics_auto &&
                 !c.solver.kappa_max_auto && c.solver.harmonics == 10 &&
                 c.solver.kappa_max == 20.0, "harmonics = 10, kappa_max = 20 "
                 "in the file: set (auto = %d, %d; values %d, %g)",
                 c.solver.harmonics_auto, c.solver.kappa_max_auto,
                 c.solver.harmonics, c.solver.kappa_max);
    const char *aut[] = {"solver.harmonics=auto", "solver.kappa_max=auto"};
    rc = rc == ST_OK ? st_case_load(path, aut, 2, &c, &e) : rc;
    st_test_true(rc == ST_OK && c.solver.harmonics_auto &&
                 c.solver.kappa_max_auto, "--set solver.harmonics=auto over "
                 "the file's 10 and 20: automatic (%d, %d)",
                 c.solver.harmonics_auto, c.solver.kappa_max_auto);
    if (fd >= 0)
        remove(path);
    const char *bad[] = {"solver.harmonics=aut"};
    rc = st_case_load("cases/rigid_support.ini", bad, 1, &c, &e);
    st_test_true(rc != ST_OK && strstr(e.msg, "or auto") &&
                 strstr(e.msg, "solver.harmonics"), "--set "
                 "solver.harmonics=aut refused naming the key and \"or "
                 "auto\": %s", rc ? e.msg : "accepted");
}

/* ---------------------------------------------- the choice and its rule */

static void test_choice(void)
{
    st_case c;
    st_case_reference(&c);
    c.solver.harmonics_auto = c.solver.kappa_max_auto = 1;
    double d = c.fastener.spacing, v = c.vehicle.speed;
    double fL = v / st_case_period(&c);
    int family = 9; /* 5.67 m / 0.63 m */
    st_test_abs(st_case_period(&c) / d, family, 1e-12,
                "reference track: L_u/d (fastener spans per unit)");
    st_moving_choice ch;
    st_moving_choose(&c, 2000.0, &ch);
    st_test_true(ch.harmonics == family + 1 && ch.kappa_max == 12.0,
                 "auto, 2000 Hz: rough-rail Hill system N = L_u/d + 1 = %d, "
                 "kappa_max 12 rad/m (got %d, %g)", family + 1, ch.harmonics,
                 ch.kappa_max);
    st_test_true(ch.par_harmonics == 3 * family + 1 && ch.lines_capped,
                 "auto, 2000 Hz: parametric N = 3 L_u/d + 1 = %d, the "
                 "fastener lines above 3 v/d left out and said (got %d, "
                 "capped %d)", 3 * family + 1, ch.par_harmonics,
                 ch.lines_capped);
    st_test_abs(ch.lines_hz, 3.0 * v / d, 1e-9,
                "auto, 2000 Hz: lines converged up to 3 v/d (Hz)");
    st_test_true(ch.track_fmax >= 2.0 * ch.par_harmonics * fL +
                                      v * ch.par_kappa_max / (2.0 * M_PI) &&
                 ch.track_fmax >= 2000.0 + (ch.harmonics + 1) * fL,
                 "auto: the track's band %.1f Hz covers the parametric "
                 "lattice 2 N f_L + v kappa/2pi and the top sideband",
                 ch.track_fmax);
    double k2 = ch.par_kappa_max;
    st_moving_choose(&c, 300.0, &ch); /* v/d, 2v/d below 300 Hz */
    st_test_true(ch.par_harmonics == 2 * family + 1 && !ch.lines_capped &&
                 ch.par_kappa_max < k2, "auto, 300 Hz: parametric N = 2 L_u/d "
                 "+ 1 = %d, not capped, a smaller kappa (got %d, %g < %g)",
                 2 * family + 1, ch.par_harmonics, ch.par_kappa_max, k2);
    st_moving_choose(&c, 100.0, &ch); /* no fastener line below 100 Hz */
    st_test_true(ch.par_harmonics == family + 1 && ch.par_kappa_max == 12.0,
                 "auto, 100 Hz: parametric N = L_u/d + 1, kappa 12 (got %d, "
                 "%g)", ch.par_harmonics, ch.par_kappa_max);
    /* 4v/d needs N = 5 L_u/d + 1 (4v/d at 4 L_u/d + 1 = 37 was 3.1 %
     * below N = 46, docs/MOVING.md "Lines above 3v/d"); the rule is
     * measured for the first four lines: no claim above, whatever N and
     * κ_max */
    double fc, kn;
    int nn, nc = st_moving_lines_converged(&c, 5 * family, 100.0, &fc, &kn,
                                           &nn);
    st_test_true(nc == 3 && nn == 5 * family + 1, "N = %d, kappa_max = 100: "
                 "3 lines, 4 v/d needs N = 5 L_u/d + 1 = %d (got %d lines, "
                 "next needs %d)", 5 * family, 5 * family + 1, nc, nn);
    nc = st_moving_lines_converged(&c, 60, 100.0, &fc, &kn, &nn);
    st_test_true(nc == 4 && nn == 0 && kn == 0.0 &&
                 fabs(fc - 4.0 * v / d) < 1e-9, "N = 60, kappa_max = 100: "
                 "lines claimed converged up to 4 v/d only, no rule given "
                 "for 5 v/d (got %d lines to %.2f Hz, next needs %d, %g)",
                 nc, fc, nn, kn);
    c.solver.harmonics_auto = c.solver.kappa_max_auto = 0;
    c.solver.harmonics = 5 * family + 1, c.solver.kappa_max = 54.0;
    st_moving_choose(&c, 2000.0, &ch);
    st_test_true(fabs(ch.lines_hz - 4.0 * v / d) < 1e-9 &&
                 ch.par_n_xi_min >= 24 * 4 * family, "set N = %d, kappa_max "
                 "= 54: 4 v/d claimed, with >= 24 positions per unit of its "
                 "harmonic (got %.2f Hz, %d positions)", 5 * family + 1,
                 ch.lines_hz, ch.par_n_xi_min);
    c.solver.harmonics = 14, c.solver.kappa_max = 20.0;
    st_moving_choose(&c, 2000.0, &ch);
    st_test_true(ch.harmonics == 14 && ch.par_harmonics == 14 &&
                 ch.kappa_max == 20.0 && ch.par_kappa_max == 20.0 &&
                 !ch.harmonics_auto && !ch.kappa_max_auto,
                 "set 14 and 20 rad/m: honoured for both uses (%d, %d, %g, "
                 "%g)", ch.harmonics, ch.par_harmonics, ch.kappa_max,
                 ch.par_kappa_max);
}

/* ---------------------------------------------- the CSV header */

/* force --formulation moving on a small band: the header names the values
 * used and whether they were chosen or set. */
static void test_header(void)
{
    const char *build = getenv("ST_TEST_BUILD");
    char dir[] = "/tmp/st_test_mvdef_XXXXXX", cmd[1400], path[600];
    if (!mkdtemp(dir)) {
        st_test_true(0, "header: temporary folder");
        return;
    }
    snprintf(path, sizeof path, "%s/f.csv", dir);
    static const struct {
        const char *set, *want;
    } runs[] = {
        /* the rough rail's κ range per Ω (st_moving_kappa_span: the rows
         * to 20 Hz + N f_L, k_free + π/d) */
        {"solver.fmax=20", "solver.harmonics = 10 (auto), solver.kappa_max = "
                           "per frequency, 6.69-7.51 rad/m (auto); parametric "
                           "lines: 10 harmonics, kappa_max = 12 rad/m"},
        {"solver.harmonics=12", "solver.harmonics = 12 (set), "
                                "solver.kappa_max = per frequency, 6.87-7.76 "
                                "rad/m (auto)"},
        {"solver.kappa_max=9", "solver.kappa_max = 9 rad/m (set)"},
    };
    for (size_t i = 0; i < sizeof runs / sizeof *runs; i++) {
        snprintf(cmd, sizeof cmd, "%s/slabtrack force cases/rigid_support.ini "
                 "--formulation moving --fmin 1 --fmax 20 --df 5 --set %s "
                 "--set vehicle.model=wheel -o %s 2>%s/err",
                 build && *build ? build : "build", runs[i].set, path, dir);
        int rc = system(cmd);
        char buf[8192] = "";
        FILE *fp = fopen(path, "r");
        size_t n = fp ? fread(buf, 1, sizeof buf - 1, fp) : 0;
        buf[n] = '\0';
        if (fp)
            fclose(fp);
        const char *line = strstr(buf, "# moving formulation:");
        char shown[400] = "";
        if (line)
            snprintf(shown, sizeof shown, "%.*s", (int)strcspn(line, "\n"),
                     line);
        st_test_true(rc == 0 && strstr(buf, runs[i].want), "force --set %s: "
                     "header has \"%s\" (%s)", runs[i].set, runs[i].want,
                     line ? shown : "no such line");
        remove(path);
    }
    snprintf(path, sizeof path, "%s/err", dir);
    remove(path);
    rmdir(dir);
}

/* ---------------------------------------------- more harmonics than the band */

static void test_band(void)
{
    st_case c;
    st_case_reference(&c);
    c.vehicle.model = ST_VEHICLE_WHEEL;
    c.slab.model = ST_BED_RIGID;
    c.solver.harmonics = 90;
    c.solver.doppler = 0;
    double f[] = {5.0, 10.0, 15.0, 20.0};
    st_moving_spectra_opts o = {.parametric = 1};
    st_moving_spectra *s = NULL;
    st_error e;
    double t0 = cpu_now();
    int rc = st_moving_spectra_compute(&c, f, 4, &o, &s, &e);
    st_test_true(rc == ST_OK && s && s->par_harmonics == 90, "90 harmonics "
                 "(2 N f_L = %.0f Hz, above the 2500 Hz the track is built "
                 "for by default): the band is built and the run completes "
                 "(%s, %.1f s CPU)", 2.0 * 90 * c.vehicle.speed /
                 st_case_period(&c), rc ? e.msg : "ok", cpu_now() - t0);
    st_moving_spectra_free(s);

    /* a track built for the default band, asked for more: refused before
     * computing, naming the limit and the keys */
    st_track *t = NULL;
    c.solver.doppler = 1;
    rc = st_track_alloc(&c, &t, &e);
    st_test_true(rc == ST_OK, "track for 2000 Hz: %s", rc ? e.msg : "ok");
    if (rc != ST_OK)
        return;
    double complex *Fn = malloc(181 * sizeof *Fn);
    st_moving_opts mo = {.harmonics = 90, .kappa_max = 12.0};
    t0 = cpu_now();
    rc = Fn ? st_moving_parametric(t, &mo, Fn, &e) : ST_ENOMEM;
    double dt = cpu_now() - t0;
    st_test_true(rc == ST_EINVAL && strstr(e.msg, "solver.fmax") &&
                 strstr(e.msg, "solver.harmonics") && strstr(e.msg, "2500"),
                 "parametric, 90 harmonics on a track built for 2500 Hz: "
                 "ST_EINVAL naming the limit and the keys: %s", e.msg);
    st_test_le(dt, 0.5, "... refused before computing (CPU s)");
    st_moving *m = NULL;
    rc = st_moving_solve(t, &mo, 2000.0, 1.0, &m, &e);
    st_test_true(rc == ST_EINVAL && strstr(e.msg, "solver.fmax") && !m,
                 "moving solve, 90 harmonics to 2000 Hz on that track: "
                 "ST_EINVAL naming solver.fmax: %s", e.msg);
    st_moving_free(m);
    free(Fn);
    st_track_free(t);
}

/* ---------------------------------------------- against the time domain */

/* The case of tests/test_timedomain.c with N and κ_max left automatic. */
static void make_case(st_case *c, int bed)
{
    st_td_case(c, bed);
    c->solver.harmonics_auto = c->solver.kappa_max_auto = 1;
}

/* st_moving_parametric at st_moving_choose's parametric values for c up
 * to its solver.fmax (the track built for them, their positions): Fn of
 * 2 N + 1 harmonics, NULL on failure (reported). */
static double complex *parametric_at_choice(const st_case *c,
                                            st_moving_choice *ch,
                                            const char *name, int *n_xi,
                                            double *cpu)
{
    st_moving_choose(c, c->solver.fmax, ch);
    st_case cf = *c;
    cf.solver.fmax = ch->track_fmax;
    st_track *t = NULL;
    st_moving_opts mo = {.harmonics = ch->par_harmonics,
                         .kappa_max = ch->par_kappa_max};
    double complex *Fn = malloc((size_t)(2 * ch->par_harmonics + 1) *
                                sizeof *Fn);
    st_error e;
    double t0 = cpu_now();
    int rc = Fn ? st_track_alloc(&cf, &t, &e) : ST_ENOMEM;
    if (rc == ST_OK)
        mo.n_xi = st_moving_choice_n_xi(ch, t);
    if (rc == ST_OK)
        rc = st_moving_parametric(t, &mo, Fn, &e);
    *cpu = cpu_now() - t0;
    *n_xi = mo.n_xi;
    st_track_free(t);
    if (rc != ST_OK) {
        st_test_true(0, "%s: moving formulation: %s", name,
                     Fn ? e.msg : "out of memory");
        free(Fn);
        return NULL;
    }
    return Fn;
}

static void test_time_domain(int bed)
{
    const char *name = bed ? "damping mat 25 MPa/m" : "rigid base";
    st_case c;
    make_case(&c, bed);
    double L = st_case_period(&c), fL = c.vehicle.speed / L;
    double d = c.fastener.spacing;
    int family = (int)lround(L / d);
    st_td_opts o;
    st_td_opts_init(&o);
    o.rough_fmax = 0.0; /* smooth rail, static load */
    o.duration = 1.0;
    o.n_el = TD_N_EL;
    st_td_result *res = NULL;
    st_error e;
    double t0 = cpu_now();
    if (st_td_run(&c, &o, &res, &e)) {
        st_test_true(0, "%s: time domain: %s", name, e.msg);
        return;
    }
    double t_td = cpu_now() - t0, t_fd;
    st_moving_choice ch;
    int n_xi;
    double complex *Fn = parametric_at_choice(&c, &ch, name, &n_xi, &t_fd);
    if (!Fn) {
        st_td_result_free(res);
        return;
    }
    int N = ch.par_harmonics;
    st_test_note("%s, 300 km/h: time domain %.1f s CPU (n_el %d, dt %g s), "
                 "moving formulation at the automatic N = %d, kappa_max = "
                 "%.4g rad/m, n_xi = %d: %.1f s CPU", name, t_td, o.n_el,
                 o.dt, N, ch.par_kappa_max, n_xi, t_fd);
    /* slab-passing lines n = 1..4 (damping mat), fastener lines 1..3 */
    int lines[7], nl = 0;
    for (int n = 1; bed && n <= 4; n++)
        lines[nl++] = n;
    for (int k = 1; k <= 3; k++)
        lines[nl++] = k * family;
    for (int i = 0; i < nl; i++) {
        int n = lines[i];
        double a_td = st_line_amp(res->force, res->n, res->dt, n * fL);
        double a_fd = 2 * cabs(Fn[n + N]);
        st_test_rel(a_fd, a_td, 0.02, "%s: parametric line n = %d (%s, "
                    "%.2f Hz): moving formulation vs time domain (N)", name,
                    n, n % family ? "slab passing" : "fastener passing",
                    n * fL);
    }
    free(Fn);
    /* the fourth fastener line at the values the rule gives for it, set
     * by the user: N = 5 L_u/d + 1, κ_max = 2π 4/d + 2 + 4·3 */
    st_case c4 = c;
    c4.solver.harmonics_auto = c4.solver.kappa_max_auto = 0;
    c4.solver.harmonics = 5 * family + 1;
    c4.solver.kappa_max = 2.0 * M_PI * 4.0 / d + 2.0 + 12.0;
    Fn = parametric_at_choice(&c4, &ch, name, &n_xi, &t_fd);
    if (Fn) {
        N = ch.par_harmonics;
        st_test_abs(ch.lines_hz, 4.0 * c.vehicle.speed / d, 1e-9,
                    "%s: N = %d, kappa_max = %.4g set: fastener lines "
                    "claimed converged up to 4 v/d (Hz; %d positions, %.1f s "
                    "CPU)", name, N, ch.par_kappa_max, n_xi, t_fd);
        int n = 4 * family;
        double a_td = st_line_amp(res->force, res->n, res->dt, n * fL);
        st_test_rel(2 * cabs(Fn[n + N]), a_td, 0.02, "%s: parametric line "
                    "n = %d (4 v/d, %.2f Hz) at those values: moving "
                    "formulation vs time domain (N)", name, n, n * fL);
        free(Fn);
    }
    st_td_result_free(res);
}

int main(void)
{
    test_case_auto();
    test_choice();
    test_header();
    test_band();
    test_time_domain(0);
    test_time_domain(1);
    return st_test_summary();
}
