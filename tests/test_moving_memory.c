/* tests/test_moving_memory.c — the moving formulation's memory estimate
 * (src/force/moving_memory.c) and the CLI's refusal of a run that would
 * exhaust the machine (issue 15).
 *
 * Checked against things independent of the estimate's own arithmetic:
 *  - the lattice sizes of an actual st_moving_solve (its frequencies and
 *    wheels, read back from the solved object);
 *  - the peak resident memory (getrusage of the child) of real
 *    `force --formulation moving` runs on one and two threads and of a
 *    `response`: the estimate within 0.8-1.25x of it (docs/MOVING.md,
 *    "Memory", has the band on the longer runs);
 *  - the CLI refusing, before it allocates, a grid of 0.001 Hz (98 GB),
 *    under `ulimit -v` and under --max-memory, with the key to change and
 *    no output file (force, power and response). */
#define _DEFAULT_SOURCE /* wait4: the child's own peak RSS */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <fcntl.h>
#include <gsl/gsl_errno.h>

#include "slabtrack.h"
#include "st_test.h"

static const char ref_case[] = "cases/crts3_geotextile.ini";
static char tmpdir[256];

static void test_lattice(void)
{
    st_case c;
    st_error e;
    const char *sets[] = {"solver.fmin=20", "solver.fmax=100", "solver.df=0.5"};
    if (!st_test_true(st_case_load(ref_case, sets, 3, &c, &e) == ST_OK,
                      "load %s (%s)", ref_case, e.msg))
        return;
    double fmax = 100.0, df = 0.5;
    st_moving_choice ch;
    st_moving_choose(&c, fmax, &ch);
    c.solver.fmax = st_moving_track_fmax(&c, fmax);
    st_track *t = NULL;
    st_moving *m = NULL;
    st_moving_opts o;
    st_moving_opts_init(&o);
    o.harmonics = ch.harmonics;
    o.quasi_static = 1; /* the lattice is the same; no Doppler lattice */
    if (!st_test_true(st_track_alloc(&c, &t, &e) == ST_OK &&
                          st_moving_solve(t, &o, fmax, df, &m, &e) == ST_OK,
                      "quasi-static moving solve to %g Hz at %g Hz (%s)",
                      fmax, df, e.msg)) {
        st_track_free(t);
        return;
    }
    size_t nk = st_moving_n_freq(m), nw = st_moving_n_wheels(m);
    double fL = st_moving_passing_hz(m), delta = st_moving_df(m);
    size_t m_sub = (size_t)floor(fL / delta + 0.5);
    size_t ni = nk + (size_t)ch.harmonics * m_sub;
    double N = ch.harmonics;
    double want = 16.0 * ((double)ni * (4 * N + 1) * (double)(nw * nw) +
                          (double)ni * (double)(nw * nw) +
                          (double)nk * (double)nw * (2 * N + 1));
    st_moving_memory est;
    int rc = st_moving_memory_estimate(&c, fmax, df, 0, 1, &est, &e);
    st_test_true(rc == ST_OK && est.frequencies == ni &&
                     est.harmonics == ch.harmonics,
                 "lattice frequencies: estimate %zu = the solve's %zu output "
                 "+ N %d x %zu sub-steps", est.frequencies, nk, ch.harmonics,
                 m_sub);
    st_test_rel(est.lattice, want, 1e-12, "lattice bytes = 16 (ni (4N+1) nw^2 "
                "+ ni nw^2 + nk nw (2N+1)) from the solve's sizes (nw %zu)",
                nw);
    st_test_true(est.key && strcmp(est.key, "solver.df") == 0,
                 "the key that shrinks it: %s", est.key ? est.key : "(none)");
    st_moving_memory bad;
    st_test_true(st_moving_memory_estimate(&c, fmax, 0.0, 0, 1, &bad, &e) ==
                     ST_EINVAL, "df = 0 refused: %s", e.msg);
    st_moving_free(m);
    st_track_free(t);
}

/* Run the CLI with stderr into errpath, OMP_NUM_THREADS=threads, an
 * address-space limit of as_bytes (0: none); exit status (-1: not normal),
 * peak RSS (bytes) and wall seconds. */
static int run_threads(char *const argv[], const char *errpath,
                       double as_bytes, const char *threads, double *rss,
                       double *secs)
{
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    pid_t pid = fork();
    if (pid < 0)
        return -1;
    if (pid == 0) {
        int fd = open(errpath, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (fd >= 0)
            dup2(fd, 2);
        if (as_bytes > 0.0) {
            struct rlimit rl = {(rlim_t)as_bytes, (rlim_t)as_bytes};
            setrlimit(RLIMIT_AS, &rl);
        }
        setenv("OMP_NUM_THREADS", threads, 1);
        execv(argv[0], argv);
        _exit(127);
    }
    int status = 0;
    struct rusage ru;
    if (wait4(pid, &status, 0, &ru) != pid)
        return -1;
    clock_gettime(CLOCK_MONOTONIC, &t1);
    *rss = 1024.0 * (double)ru.ru_maxrss;
    *secs = (double)(t1.tv_sec - t0.tv_sec) +
            1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

static int run(char *const argv[], const char *errpath, double as_bytes,
               double *rss, double *secs)
{
    return run_threads(argv, errpath, as_bytes, "1", rss, secs);
}

/* The estimate of `cmd` (force --formulation moving or response) on the
 * reference case from fmin to fmax at df on `threads` threads against the
 * run's measured peak RSS. */
static void test_peak(const char *exe, const char *cmd, double fmin,
                      double fmax, double df, int threads)
{
    char out[512], errp[512], s1[64], s2[64], s3[64], nt[8];
    snprintf(out, sizeof out, "%s/peak.csv", tmpdir);
    snprintf(errp, sizeof errp, "%s/peak.err", tmpdir);
    snprintf(s1, sizeof s1, "solver.fmin=%g", fmin);
    snprintf(s2, sizeof s2, "solver.fmax=%g", fmax);
    snprintf(s3, sizeof s3, "solver.df=%g", df);
    snprintf(nt, sizeof nt, "%d", threads);
    int response = strcmp(cmd, "response") == 0;
    char *argv[] = {(char *)exe, (char *)cmd, (char *)ref_case,
                    (char *)(response ? "--at" : "--formulation"),
                    (char *)(response ? "rail:3.115" : "moving"),
                    (char *)"--set", s1, (char *)"--set", s2,
                    (char *)"--set", s3, (char *)"-o", out, NULL};
    double rss = 0, secs = 0;
    int code = run_threads(argv, errp, 0.0, nt, &rss, &secs);
    st_case c;
    st_error e;
    const char *sets[] = {s1, s2, s3};
    st_moving_memory est = {0};
    int rc = st_case_load(ref_case, sets, 3, &c, &e);
    double f_top = fmax;
    if (rc == ST_OK && response) {
        /* st_response_compute: the rough-rail N for the parametric lines,
         * its lattice v kappa_max / 2 pi above the band */
        st_moving_choice ch;
        st_moving_choose(&c, fmax, &ch);
        c.solver.harmonics = ch.harmonics;
        c.solver.kappa_max = ch.kappa_max;
        c.solver.harmonics_auto = c.solver.kappa_max_auto = 0;
        f_top += c.vehicle.speed * ch.kappa_max / (2.0 * M_PI);
    }
    if (rc == ST_OK)
        rc = st_moving_memory_estimate(&c, f_top, df, 1, threads, &est, &e);
    if (!st_test_true(code == 0 && rc == ST_OK, "%s %g-%g Hz at %g Hz on %d "
                      "thread(s) ran (exit %d, %.1f s) and was estimated (%s)",
                      cmd, fmin, fmax, df, threads, code, secs,
                      rc ? e.msg : "ok"))
        return;
#ifndef __SANITIZE_ADDRESS__ /* ASan's shadow memory is in the RSS */
    double ratio = est.bytes / rss;
    st_test_true(ratio >= 0.8 && ratio <= 1.25, "%s %g-%g Hz, %d thread(s): "
                 "the estimate %.1f MB (lattice %.1f, Doppler %.1f on a ring "
                 ">= %d units, parametric %.1f) / the measured peak RSS "
                 "%.1f MB = %.3f, within 0.8-1.25", cmd, fmin, fmax, threads,
                 est.bytes / 1e6, est.lattice / 1e6, est.doppler / 1e6,
                 est.ring, est.parametric / 1e6, rss / 1e6, ratio);
#else
    st_test_note("%s: estimate %.1f MB, peak %.1f MB under ASan (its shadow "
                 "memory is in the RSS: the band is not checked)", cmd,
                 est.bytes / 1e6, rss / 1e6);
#endif
    remove(out), remove(errp);
}

static void expect_refused(const char *exe, const char *what,
                           const char *cmd, const char *set, const char *opt,
                           const char *val, double as_bytes,
                           const char *want1, const char *want2)
{
    char out[512], errp[512], err[4096];
    snprintf(out, sizeof out, "%s/refused.csv", tmpdir);
    snprintf(errp, sizeof errp, "%s/refused.err", tmpdir);
    char *argv[16];
    int a = 0;
    argv[a++] = (char *)exe;
    argv[a++] = (char *)cmd;
    argv[a++] = (char *)ref_case;
    int response = strcmp(cmd, "response") == 0; /* always moving */
    argv[a++] = (char *)(response ? "--at" : "--formulation");
    argv[a++] = (char *)(response ? "rail:3.115" : "moving");
    if (set) {
        argv[a++] = (char *)"--set";
        argv[a++] = (char *)set;
    }
    if (opt) {
        argv[a++] = (char *)opt;
        argv[a++] = (char *)val;
    }
    argv[a++] = (char *)"-o";
    argv[a++] = out;
    argv[a] = NULL;
    double rss = 0, secs = 0;
    int code = run(argv, errp, as_bytes, &rss, &secs);
    st_test_slurp(errp, err, sizeof err);
    st_test_true(code == 1 && strstr(err, want1) && strstr(err, want2),
                 "%s: exit %d, stderr has \"%s\" and \"%s\": %s", what, code,
                 want1, want2, err);
    st_test_true(access(out, F_OK) != 0 && secs < 30.0,
                 "%s: refused before computing (%.2f s, peak %.0f MB), no "
                 "output file", what, secs, rss / 1e6);
    remove(out), remove(errp);
}

int main(void)
{
    gsl_set_error_handler_off();
    const char *build = getenv("ST_TEST_BUILD");
    char exe[512];
    snprintf(exe, sizeof exe, "%s/slabtrack", build && *build ? build : "build");
    snprintf(tmpdir, sizeof tmpdir, "/tmp/st_test_mem_XXXXXX");
    if (!st_test_true(mkdtemp(tmpdir) != NULL, "mkdtemp: %s", strerror(errno)))
        return st_test_summary();
    test_lattice();
    test_peak(exe, "force", 20.0, 200.0, 1.0, 1);
    test_peak(exe, "force", 20.0, 200.0, 1.0, 2);
    test_peak(exe, "response", 20.0, 100.0, 1.0, 1);
    expect_refused(exe, "force at solver.df = 0.001 Hz (about 98 GB)", "force",
                   "solver.df=0.001", NULL, NULL, 0.0, "needs about",
                   "raise solver.df (now 0.001 Hz)");
#ifndef __SANITIZE_ADDRESS__ /* ASan reserves its shadow beyond any ulimit -v */
    expect_refused(exe, "power at 0.05 Hz under ulimit -v 600 MB", "power",
                   "solver.df=0.05", NULL, NULL, 600e6,
                   "address-space limit (ulimit -v)", "raise solver.df");
#else
    st_test_note("ulimit -v refusal not run under ASan (its shadow memory "
                 "cannot live under an address-space limit)");
#endif
    expect_refused(exe, "force with --max-memory 40M", "force",
                   "solver.fmax=200", "--max-memory", "40M", 0.0,
                   "more than the 0.04 GB of --max-memory", "solver.df");
    expect_refused(exe, "response at solver.df = 0.001 Hz (about 98 GB)",
                   "response", "solver.df=0.001", NULL, NULL, 0.0,
                   "needs about", "raise solver.df (now 0.001 Hz)");
    expect_refused(exe, "response with --max-memory 40M", "response",
                   "solver.fmax=200", "--max-memory", "40M", 0.0,
                   "more than the 0.04 GB of --max-memory", "solver.df");
    expect_refused(exe, "a --max-memory that is not a size", "force", NULL,
                   "--max-memory", "5x", 0.0, "--max-memory 5x",
                   "a size in bytes");
    rmdir(tmpdir);
    return st_test_summary();
}
