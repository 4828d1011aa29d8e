/* tests/test_bed_limits.c — sizes refused up front (issue 15): a slab.f_max
 * that asks for more track-bed modes than ST_BED_MAX_MODES is refused
 * before the modes are sampled (plate) or their roots sought (beam), with
 * the key to change, fast:
 *  - the beam's mode-count estimate (two Timoshenko branches, k L/π each,
 *    plus the rigid pair) against the count of exact roots;
 *  - the plate and the beam at slab.f_max = 1e5 Hz refused in well under
 *    the 24-73 s they took, through the library and the CLI (no output). */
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

    const char *build = getenv("ST_TEST_BUILD");
    char exe[512], dir[] = "/tmp/st_test_bed_limits_XXXXXX", cmd[2048];
    snprintf(exe, sizeof exe, "%s/slabtrack", build && *build ? build : "build");
    if (access(exe, X_OK) != 0 || !mkdtemp(dir)) {
        st_test_true(0, "CLI binary %s and a temporary folder", exe);
        return;
    }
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

int main(void)
{
    test_beam_count();
    test_refusals();
    return st_test_summary();
}
