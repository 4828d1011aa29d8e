/* bench/bench_modes.c — timings of the coupled-mode analysis (issue 4).
 *
 * 1. One `modes` run of the reference case (st_case_reference, CRTS-III on
 *    the 900 MPa/m geotextile): free–free plate modes, support, assembly,
 *    damped modes up to solver.fmax; one core; best of 2.  Target < 1 s.
 * 2. A coupling map of 100 log-spaced values of isolating_layer.k,
 *    10 MPa/m .. 1 GPa/m, undamped modes up to 200 Hz, on 2 OpenMP threads:
 *    the bench runs with OMP_NUM_THREADS=1 (bench/run_bench.sh), so it sets
 *    omp_set_num_threads(2) for this measurement.  Target < 10 s.  Also the
 *    same map on 1 thread, for the speed-up. */
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "slabtrack_modal.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int fail(const char *what, const st_error *e)
{
    fprintf(stderr, "bench: %s: %s\n", what, e->msg);
    return 1;
}

/* One `modes` run: what `slabtrack modes` computes. */
static int modes_run(const st_case *c, size_t *n_modes, size_t *n_dof,
                     st_error *e)
{
    st_bed_modes *bed = NULL;
    st_cmodel *cm = NULL;
    st_modes *s = NULL;
    st_cm_opts co;
    st_cm_opts_init(&co);
    st_modes_opts mo;
    st_modes_opts_init(&mo);
    mo.f_max = c->solver.fmax;
    int rc = st_bed_modes_for_case(c, 1, &bed, e);
    if (!rc)
        rc = st_cmodel_alloc(c, bed, &co, &cm, e);
    if (!rc)
        rc = st_modes_solve(cm, &mo, &s, e);
    if (!rc) {
        *n_modes = s->n_modes;
        *n_dof = st_cmodel_n_dof(cm);
    }
    st_modes_free(s);
    st_cmodel_free(cm);
    st_bed_modes_free(bed);
    return rc;
}

static int map_run(const st_case *c, int threads, double *dt, st_cmap **out,
                   st_error *e)
{
    enum { N = 100 };
    double v[N];
    for (int i = 0; i < N; i++)
        v[i] = 10e6 * pow(100.0, (double)i / (N - 1));
    st_cmap_opts o;
    st_cmap_opts_init(&o);
    o.key = "isolating_layer.k";
    o.values = v;
    o.n_values = N;
    o.log_spacing = 1;
    omp_set_num_threads(threads);
    double t0 = now();
    int rc = st_cmap_solve(c, &o, out, e);
    *dt = now() - t0;
    return rc;
}

int main(void)
{
    st_case c;
    st_case_reference(&c);
    st_error e;
    size_t nm = 0, nd = 0;
    double best = INFINITY;
    for (int rep = 0; rep < 2; rep++) {
        double t0 = now();
        if (modes_run(&c, &nm, &nd, &e))
            return fail("modes", &e);
        best = fmin(best, now() - t0);
    }
    printf("reference case, `modes` (plate modes + support + assembly + damped "
           "modes up to %.0f Hz: %zu modes, %zu DOFs), 1 core: %8.3f s  "
           "(target < 1 s)\n", c.solver.fmax, nm, nd, best);

    st_cmap *m2 = NULL, *m1 = NULL;
    double t2, t1;
    if (map_run(&c, 2, &t2, &m2, &e))
        return fail("coupling map", &e);
    printf("coupling map, 100 values of isolating_layer.k (10 MPa/m..1 GPa/m, "
           "log), undamped modes up to 200 Hz, %zu DOFs, 2 threads "
           "(omp_set_num_threads(2) in the bench): %8.3f s  (target < 10 s)  "
           "%.1f ms/value\n", m2->n_dof, t2, 1e3 * t2 / 100);
    if (map_run(&c, 1, &t1, &m1, &e))
        return fail("coupling map (1 thread)", &e);
    printf("coupling map, the same on 1 thread: %8.3f s  %.1f ms/value  "
           "(speed-up %.2f)\n", t1, 1e3 * t1 / 100, t1 / t2);
    size_t same = m1->n_points == m2->n_points;
    for (size_t i = 0; same && i < m1->n_points; i++)
        same = m1->pt[i].freq_hz == m2->pt[i].freq_hz &&
               m1->pt[i].branch == m2->pt[i].branch;
    printf("  %zu points on %zu branches; 1 thread = 2 threads bit for bit: "
           "%s; bands of index > 0.5: %zu", m2->n_points, m2->n_branches,
           same ? "yes" : "NO", m2->n_bands);
    for (size_t b = 0; b < m2->n_bands; b++)
        printf(" [%.4g, %.4g] MPa/m", m2->band[b][0] / 1e6,
               m2->band[b][1] / 1e6);
    printf("\n");
    st_cmap_free(m1);
    st_cmap_free(m2);
    omp_set_num_threads(1);
    return 0;
}
