/* bench/bench_force.c — the wheel–rail force spectrum of the reference
 * case (8 wheels, plate track bed) on one core (issues 3 and 10): the
 * stationary formulation at 2000 frequencies, and the moving formulation
 * with ±10 slab-passing harmonics (quasi-stationary receptance, moving-load
 * Green's function; a 20–25 Hz band at df 0.05 Hz, band-limited by
 * st_moving_opts.fmin as `force --fmin` runs it; 5 m/s), each as a time
 * and as a ratio to the stationary force measured in the same run; and
 * `force --formulation moving` with the shipped automatic N and κ_max
 * (st_moving_spectra_compute: the forces, the parametric lines at their
 * own N and κ_max, the powers).
 *
 * Every moving run is a child process: its peak resident memory is its own
 * (getrusage of the child), its CPU time is reported beside the wall time
 * (the machine is shared: CPU time is the steadier figure, and the ratios
 * use it), and a run that exceeds RUN_LIMIT_S is stopped and reported as
 * such instead of holding up the bench. */
#define _DEFAULT_SOURCE /* wait4: the child's own resource use */
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <omp.h>
#include <sys/resource.h>
#include <sys/time.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "slabtrack.h"

#define RUN_LIMIT_S 120 /* a moving run longer than this is stopped */

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef struct {
    const char *what;
    double fmin, fmax, df, speed; /* speed 0: the case's */
    int quasi_static, threads;
} run_spec;

/* `force --formulation moving` with the shipped automatic N and κ_max
 * (st_moving_spectra_compute: forces, parametric lines, powers), not ±10
 * harmonics: the last run. */
static const run_spec automatic_spec = {
    "force --formulation moving, automatic N, kappa (+lines)", 1, 2000, 1, 0,
    0, 1};

/* The library call of `slabtrack force --formulation moving` on the
 * reference case with solver.harmonics and solver.kappa_max left
 * automatic, fmin..fmax at df. */
static int automatic_run(const run_spec *r, size_t *nk)
{
    st_case c;
    st_case_reference(&c);
    c.solver.harmonics_auto = c.solver.kappa_max_auto = 1;
    size_t nf = (size_t)floor((r->fmax - r->fmin) / r->df + 0.5) + 1;
    double *f = malloc(nf * sizeof *f);
    if (!f)
        return 1;
    for (size_t i = 0; i < nf; i++)
        f[i] = r->fmin + r->df * (double)i;
    st_moving_spectra_opts o = {.power = 1, .parametric = 1};
    st_moving_spectra *s = NULL;
    st_error e;
    int rc = st_moving_spectra_compute(&c, f, nf, &o, &s, &e);
    free(f);
    if (rc != ST_OK) {
        fprintf(stderr, "bench: %s\n", e.msg);
        return 1;
    }
    *nk = s->nf;
    st_moving_spectra_free(s);
    return 0;
}

/* One moving run in this process: 0 on success, the frequencies in *nk. */
static int moving_run(const run_spec *r, size_t *nk)
{
    if (r == &automatic_spec)
        return automatic_run(r, nk);
    st_case c;
    st_case_reference(&c);
    if (r->speed > 0.0)
        c.vehicle.speed = r->speed;
    double fL = c.vehicle.speed / st_case_period(&c);
    c.solver.fmax = r->fmax + 11 * fL;
    st_error e;
    st_track *t;
    if (st_track_alloc(&c, &t, &e) != ST_OK) {
        fprintf(stderr, "bench: %s\n", e.msg);
        return 1;
    }
    /* fmin: the band-limited solve (only what the band's sidebands need) */
    st_moving_opts o = {.harmonics = 10, .quasi_static = r->quasi_static,
                        .fmin = r->fmin};
    st_moving *m;
    int rc = st_moving_solve(t, &o, r->fmax, r->df, &m, &e);
    if (rc != ST_OK)
        fprintf(stderr, "bench: %s\n", e.msg);
    else
        *nk = st_moving_n_freq(m);
    st_moving_free(m);
    st_track_free(t);
    return rc != ST_OK;
}

/* Run r in a child; print its wall and CPU time, ratio, peak RSS. */
static int moving_child(const run_spec *r, double t_stat)
{
    int fd[2];
    if (pipe(fd) != 0)
        return 1;
    pid_t pid = fork();
    if (pid < 0)
        return 1;
    if (pid == 0) {
        close(fd[0]);
        omp_set_num_threads(r->threads);
        size_t nk = 0;
        double t0 = now(), c0 = cpu_now();
        int bad = moving_run(r, &nk);
        double res[3] = {now() - t0, cpu_now() - c0, (double)nk};
        if (write(fd[1], res, sizeof res) != (ssize_t)sizeof res)
            bad = 1;
        _exit(bad);
    }
    close(fd[1]);
    double t0 = now(), res[3] = {0};
    int status = 0, stopped = 0;
    struct rusage ru;
    for (;;) {
        pid_t w = wait4(pid, &status, WNOHANG, &ru);
        if (w == pid)
            break;
        if (w < 0)
            return 1;
        if (!stopped && now() - t0 > RUN_LIMIT_S) {
            kill(pid, SIGKILL);
            stopped = 1;
        }
        nanosleep(&(struct timespec){0, 20000000L}, NULL);
    }
    ssize_t got = read(fd[0], res, sizeof res);
    close(fd[0]);
    double rss_mb = (double)ru.ru_maxrss / 1024.0;
    if (stopped) {
        printf("  %-58s stopped after %d s (peak RSS %.0f MB)\n", r->what,
               RUN_LIMIT_S, rss_mb);
        return 0;
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 ||
        got != (ssize_t)sizeof res)
        return 1;
    printf("  %-58s %7.3f s wall %7.3f s CPU  %6.1f x stationary  "
           "%5.0f freq  peak RSS %4.0f MB\n", r->what, res[0], res[1],
           res[1] / t_stat, res[2], rss_mb);
    return 0;
}

/* bench_force [N | =K]: only the first N moving runs, or only run K (all
 * by default). */
int main(int argc, char **argv)
{
    size_t n_runs = (size_t)-1, only = (size_t)-1;
    if (argc > 1 && argv[1][0] == '=')
        only = (size_t)atoi(argv[1] + 1);
    else if (argc > 1)
        n_runs = (size_t)atoi(argv[1]);
    st_case c;
    st_case_reference(&c);
    c.solver.fmax = 2000.0 + 11 * c.vehicle.speed / st_case_period(&c);
    st_error e;
    st_track *t;
    double t0 = now();
    if (st_track_alloc(&c, &t, &e) != ST_OK) {
        fprintf(stderr, "bench: %s\n", e.msg);
        return 1;
    }
    double t_setup = now() - t0;
    st_force_ws *ws = st_force_ws_alloc(t, &e);
    size_t nw = st_force_n_wheels(ws);
    double complex F[64];
    double best = INFINITY, best_cpu = INFINITY;
    for (int rep = 0; rep < 3; rep++) {
        t0 = now();
        double c0 = cpu_now();
        for (int i = 0; i < 2000; i++)
            if (st_force_stationary(t, ws, 1.0 + i, F, NULL, &e) != ST_OK) {
                fprintf(stderr, "bench: %s\n", e.msg);
                return 1;
            }
        best = fmin(best, now() - t0);
        best_cpu = fmin(best_cpu, cpu_now() - c0);
    }
    st_force_ws_free(ws);
    st_track_free(t);
    printf("reference case, %zu wheels, plate track bed (set-up %.3f s), "
           "+-10 harmonics, times on 1 core unless said\n", nw, t_setup);
    printf("  %-58s %7.3f s wall %7.3f s CPU  (target < 1 s)  %.1f "
           "us/frequency\n", "stationary force, 2000 frequencies", best,
           best_cpu, 1e6 * best_cpu / 2000);
    static const run_spec runs[] = {
        {"moving, quasi-stationary, 1-2000 Hz at 1 Hz", 0, 2000, 1, 0, 1, 1},
        {"moving, moving-load Green's function, 1-2000 Hz at 1 Hz", 0, 2000,
         1, 0, 0, 1},
        {"moving, moving-load Green's function, 2 cores", 0, 2000, 1, 0, 0, 2},
        {"moving, Green's function, 20-25 Hz at 0.05 Hz", 20, 25, 0.05, 0, 0,
         1},
        {"moving, Green's function, 1-2000 Hz at 1 Hz, 5 m/s", 0, 2000, 1, 5,
         0, 1},
    };
    for (size_t k = 0; k < sizeof runs / sizeof runs[0] && k < n_runs; k++) {
        if (only != (size_t)-1 && k != only)
            continue;
        fflush(stdout);
        if (moving_child(&runs[k], best_cpu) != 0) {
            fprintf(stderr, "bench: %s failed\n", runs[k].what);
            return 1;
        }
    }
    size_t k_auto = sizeof runs / sizeof runs[0];
    if (k_auto < n_runs && (only == (size_t)-1 || only == k_auto)) {
        fflush(stdout);
        if (moving_child(&automatic_spec, best_cpu) != 0) {
            fprintf(stderr, "bench: %s failed\n", automatic_spec.what);
            return 1;
        }
    }
    return 0;
}
