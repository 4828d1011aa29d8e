/* tests/test_bed_limits.c — sizes refused up front (issue 15): a slab.f_max
 * that asks for more track-bed modes than ST_BED_MAX_MODES is refused
 * before the modes are sampled (plate) or their roots sought (beam), with
 * the key to change, fast:
 *  - the beam's mode-count estimate (two Timoshenko branches, k L/π each,
 *    plus the rigid pair) against the count of exact roots;
 *  - the plate and the beam at slab.f_max = 1e5 Hz refused in well under
 *    the 24-73 s they took, through the library and the CLI (no output);
 *  - the plate basis check (st_plate_basis_check, p against p - 2) on the
 *    thin free square plate against Leissa's table (J. Sound Vib. 31
 *    (1973)): where it passes, the five modes are within 1.2 % of the
 *    table; where it fails (p = 4), they are not; and the CLI warns for the
 *    reference case at p = 14, not at the default p = 24. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "../src/bed/bed_impl.h"
#include "st_test.h"

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* The CLI ($ST_TEST_BUILD/slabtrack) and a fresh temporary folder (dir
 * a mkdtemp template); 1 after a failed check. */
static int cli_setup(char *exe, size_t size, char *dir)
{
    const char *build = getenv("ST_TEST_BUILD");
    snprintf(exe, size, "%s/slabtrack", build && *build ? build : "build");
    if (access(exe, X_OK) != 0 || !mkdtemp(dir))
        return !st_test_true(0, "CLI binary %s and a temporary folder", exe);
    return 0;
}

static void test_beam_count(void)
{
    st_case c;
    st_case_reference(&c);
    c.slab.model = ST_BED_BEAM;
    st_beam b;
    st_error e;
    if (st_beam_from_case(&c, &b, &e) != ST_OK) {
        st_test_true(0, "reference beam: %s", e.msg);
        return;
    }
    static const double fm[] = {2500.0, 10000.0, 20000.0};
    for (size_t i = 0; i < sizeof fm / sizeof *fm; i++) {
        double *om = NULL;
        int *fam = NULL;
        size_t n = 0;
        if (st_beam_roots(&b, 2 * M_PI * fm[i], &om, &fam, &n, &e) != ST_OK) {
            st_test_true(0, "beam roots to %g Hz: %s", fm[i], e.msg);
            continue;
        }
        double est = st_beam_mode_count(&b, 2 * M_PI * fm[i]);
        st_test_abs(est, (double)(n + 2), 0.02 * (double)(n + 2) + 2.0,
                    "reference beam, modes up to %g Hz: estimate vs exact "
                    "roots + the rigid pair (2 %% + 2 modes)", fm[i]);
        free(om);
        free(fam);
    }
}

static void refused(st_case *c, const char *what, const char *needle)
{
    st_bed_modes *m = NULL;
    st_error e;
    double t0 = now();
    int rc = st_bed_modes_for_case(c, 1, &m, &e);
    double dt = now() - t0;
    st_test_true(rc == ST_EINVAL && !m && strstr(e.msg, needle) &&
                 strstr(e.msg, "slab.f_max"),
                 "%s: refused naming slab.f_max: \"%s\"", what,
                 rc ? e.msg : "accepted");
    st_test_le(dt, 10.0, "%s: refused after (s) (it ran 24-73 s)", what);
    st_bed_modes_free(m);
}

static void test_refusals(void)
{
    st_case c;
    st_case_reference(&c);
    c.slab.f_max = 1e5;
    refused(&c, "plate, slab.f_max = 1e5 Hz", "plate modes below it");
    c.slab.model = ST_BED_BEAM;
    refused(&c, "beam, slab.f_max = 1e5 Hz", "beam modes below it");
    st_case_reference(&c);
    st_bed_modes *m = NULL;
    st_error e;
    int rc = st_bed_modes_for_case(&c, 1, &m, &e);
    st_test_true(rc == ST_OK && m && m->n_modes <= ST_BED_MAX_MODES,
                 "the reference plate (slab.f_max = 2500 Hz) is accepted: %zu "
                 "modes", m ? m->n_modes : 0);
    st_bed_modes_free(m);

    char exe[512], dir[] = "/tmp/st_test_bed_limits_XXXXXX", cmd[2048];
    if (cli_setup(exe, sizeof exe, dir))
        return;
    snprintf(cmd, sizeof cmd, "'%s' slab-modes cases/crts3_geotextile.ini "
             "--set slab.f_max=1e5 -o '%s/m.csv' 2> '%s/err' && exit 100; "
             "grep -q 'slab.f_max = 100000 Hz: 1825 plate modes' '%s/err'",
             exe, dir, dir, dir);
    double t0 = now();
    rc = system(cmd);
    double dt = now() - t0;
    snprintf(cmd, sizeof cmd, "%s/m.csv", dir);
    int wrote = access(cmd, F_OK) == 0;
    st_test_true(rc == 0 && !wrote, "slab-modes --set slab.f_max=1e5: refused "
                 "with the mode count and the key, no output (%.1f s)", dt);
    snprintf(cmd, sizeof cmd, "%s/err", dir);
    remove(cmd);
    rmdir(dir);
}

/* The thin square free plate of Leissa's table: 1 m, h = 5 mm, steel,
 * nu = 0.3 (one material in both layers), f_max just above mode 5. */
static double leissa_plate(st_case *c, int p)
{
    st_case_reference(c);
    st_layer steel = {7850.0, 210e9, 0.3, 0.0025, 1.0};
    c->slab.slab = c->slab.filling = steel;
    c->slab.length = 1.0;
    c->slab.basis_order = p;
    c->slab.shear_coefficient = 5.0 / 6.0;
    c->slab.first_fastener = 0.1;
    c->slab.fasteners = 2;
    c->fastener.spacing = 0.8;
    c->rail.centre_distance = 0.5;
    st_section s;
    st_error e;
    st_section_eval(&c->slab, &s, &e);
    double scale = sqrt(s.bending_d / s.mu) / (2.0 * M_PI); /* f = lambda scale */
    c->slab.f_max = 40.0 * scale;
    return scale;
}

static void test_basis_check(void)
{
    /* Leissa's lambda = omega a^2 sqrt(rho h/D); mode 2 is his 19.79, an
     * upper bound 1 % high (converged Kirchhoff value 19.596) */
    static const double leissa[5] = {13.49, 19.596, 24.43, 35.02, 35.02};
    static const int ps[2] = {14, 4};
    for (int k = 0; k < 2; k++) {
        st_case c;
        double scale = leissa_plate(&c, ps[k]);
        st_plate_check pc;
        st_bed_modes *m = NULL;
        st_error e;
        if (st_plate_basis_check(&c, ST_PLATE_BASIS_TOL, &pc, &e) != ST_OK ||
            st_bed_plate_free_modes(&c, &m, &e) != ST_OK) {
            st_test_true(0, "Leissa plate, p = %d: %s", ps[k], e.msg);
            continue;
        }
        double worst = 0.0;
        for (size_t i = 0; i < 5; i++) {
            double lam = 3 + i < m->n_modes
                             ? sqrt(m->omega2[3 + i]) / (2 * M_PI) / scale
                             : INFINITY;
            worst = fmax(worst, fabs(lam - leissa[i]) / leissa[i]);
        }
        int pass = pc.max_diff <= ST_PLATE_BASIS_TOL;
        st_test_note("Leissa plate, p = %d against q = %d: %zu modes, max "
                     "difference %.3g at %.4g Hz (check %s); worst of modes "
                     "1-5 against the table %.3g", pc.p, pc.q, pc.n_modes,
                     pc.max_diff, pc.f_worst, pass ? "passes" : "fails",
                     worst);
        if (ps[k] == 14)
            st_test_true(pass && worst <= 0.012, "p = 14: the check passes "
                         "(%.3g <= %g) and the modes are within 1.2 %% of "
                         "Leissa (%.3g)", pc.max_diff, ST_PLATE_BASIS_TOL,
                         worst);
        else
            st_test_true(!pass && worst > 0.012, "p = 4: the check fails "
                         "(%.3g > %g) and the modes are indeed off Leissa "
                         "(%.3g > 1.2 %%)", pc.max_diff, ST_PLATE_BASIS_TOL,
                         worst);
        st_bed_modes_free(m);
    }
    /* the reference slab: the default passes, p = 14 does not */
    st_case c;
    st_case_reference(&c);
    st_plate_check pc;
    st_error e;
    int rc = st_plate_basis_check(&c, ST_PLATE_BASIS_TOL, &pc, &e);
    st_test_true(rc == ST_OK && pc.max_diff <= ST_PLATE_BASIS_TOL &&
                 pc.n_modes == 99, "reference slab, p = 24, 2500 Hz: %zu "
                 "modes, max difference from p = 22 %.3g (tolerance %g)",
                 pc.n_modes, pc.max_diff, ST_PLATE_BASIS_TOL);
    c.slab.basis_order = 14;
    rc = st_plate_basis_check(&c, ST_PLATE_BASIS_TOL, &pc, &e);
    st_test_true(rc == ST_OK && pc.max_diff > ST_PLATE_BASIS_TOL &&
                 pc.resolved_hz > 0 && pc.resolved_hz < 2500, "reference "
                 "slab, p = 14: max difference %.3g, converged to %.0f Hz",
                 pc.max_diff, pc.resolved_hz);
}

static void test_cli_warning(void)
{
    char exe[512], dir[] = "/tmp/st_test_bed_basis_XXXXXX", cmd[2048];
    if (cli_setup(exe, sizeof exe, dir))
        return;
    for (int p14 = 0; p14 < 2; p14++) {
        snprintf(cmd, sizeof cmd, "'%s' slab-modes cases/crts3_geotextile.ini "
                 "%s -o '%s/m.csv' 2> '%s/err' || exit 100; grep -q "
                 "'slab.basis_order = 14 does not resolve the plate modes up "
                 "to slab.f_max = 2500 Hz' '%s/err'", exe,
                 p14 ? "--set slab.basis_order=14" : "", dir, dir, dir);
        int rc = system(cmd);
        st_test_true(p14 ? rc == 0 : rc != 0 && rc != 100 * 256,
                     "slab-modes with slab.basis_order = %d: runs, %s on "
                     "stderr (status %d)", p14 ? 14 : 24,
                     p14 ? "the warning" : "no warning", rc);
    }
    snprintf(cmd, sizeof cmd, "%s/err", dir);
    remove(cmd);
    snprintf(cmd, sizeof cmd, "%s/m.csv", dir);
    remove(cmd);
    rmdir(dir);
}

int main(void)
{
    test_beam_count();
    test_refusals();
    test_basis_check();
    test_cli_warning();
    return st_test_summary();
}
