/* bench/bench_response.c — `slabtrack response` at 3 points (rail, two
 * slab points) for the reference train (cases/crts3_geotextile.ini, 8
 * wheels, 1–2000 Hz at 1 Hz, ±10 harmonics) against `force --formulation
 * moving` of the same case in the same run (issue 13: target ≤ 1.5×), and
 * the response with a synthesised passage (--time-history) beside them.
 *
 * Each command is the CLI binary beside this bench's folder, run as a
 * child: its CPU time (user + system) and peak resident memory are its own
 * (wait4); the ratio uses CPU time, the steadier figure on a shared
 * machine.  Run from the source tree (the case path is relative). */
#define _DEFAULT_SOURCE /* wait4 */
#include <libgen.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <sys/resource.h>
#include <sys/time.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#define CASE "cases/crts3_geotextile.ini"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Run argv in a child (stdout/stderr to dir/log): 0 and its wall, CPU
 * time and peak RSS on success. */
static int run(const char *const *argv, const char *log, double *wall, double *cpu,
               double *rss_mb)
{
    double t0 = now();
    fflush(stdout); /* not the child's to print */
    pid_t pid = fork();
    if (pid < 0)
        return 1;
    if (pid == 0) {
        if (!freopen(log, "w", stdout) || !freopen(log, "a", stderr))
            _exit(127);
        execv(argv[0], (char *const *)argv);
        _exit(127);
    }
    int status = 0;
    struct rusage ru;
    if (wait4(pid, &status, 0, &ru) != pid)
        return 1;
    *wall = now() - t0;
    *cpu = (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec +
           (double)ru.ru_stime.tv_sec + 1e-6 * (double)ru.ru_stime.tv_usec;
    *rss_mb = (double)ru.ru_maxrss / 1024.0;
    return !WIFEXITED(status) || WEXITSTATUS(status) != 0;
}

int main(int argc, char **argv)
{
    (void)argc;
    char self[4096], exe[4200], dir[] = "/tmp/st_bench_response_XXXXXX";
    snprintf(self, sizeof self, "%s", argv[0]);
    snprintf(exe, sizeof exe, "%s/../slabtrack", dirname(self));
    if (access(exe, X_OK) != 0 || !mkdtemp(dir)) {
        fprintf(stderr, "bench: %s and a temporary folder are needed\n", exe);
        return 1;
    }
    char out[3][4300], th[4300], log[4300];
    for (int k = 0; k < 3; k++)
        snprintf(out[k], sizeof out[k], "%s/out%d.csv", dir, k);
    snprintf(th, sizeof th, "%s/th.csv", dir);
    snprintf(log, sizeof log, "%s/log.txt", dir);
    const char *force[] = {exe, "force", CASE, "--formulation", "moving", "-o",
                     out[0], NULL};
    const char *resp[] = {exe, "response", CASE, "--at", "rail:3.115", "--at",
                    "slab:3.115,0", "--at", "slab:2.8,0.75", "-o", out[1], NULL};
    const char *hist[] = {exe, "response", CASE, "--at", "rail:3.115", "--at",
                    "slab:3.115,0", "--at", "slab:2.8,0.75", "-o", out[2],
                    "--time-history", th, "--seed", "1", NULL};
    const char *const *runs[3] = {force, resp, hist};
    static const char *what[3] = {
        "force --formulation moving (forces, powers, lines)",
        "response, 3 points (rail, 2 slab points)",
        "response, 3 points, with --time-history"};
    printf("reference train (%s, 8 wheels, 1-2000 Hz at 1 Hz, N = 10), "
           "CLI as a child, CPU time = user + system\n", CASE);
    double base = 0.0;
    int bad = 0;
    for (int k = 0; k < 3 && !bad; k++) {
        double wall, cpu, rss;
        if (run(runs[k], log, &wall, &cpu, &rss) != 0) {
            fprintf(stderr, "bench: %s failed (log %s)\n", what[k], log);
            bad = 1;
            break;
        }
        if (k == 0)
            base = cpu;
        printf("  %-52s %7.2f s wall %7.2f s CPU  %5.2f x force  peak RSS "
               "%4.0f MB%s\n", what[k], wall, cpu, cpu / base, rss,
               k == 1 ? "  (target <= 1.5)" : "");
    }
    for (int k = 0; k < 3; k++)
        remove(out[k]);
    remove(th);
    remove(log);
    rmdir(dir);
    return bad;
}
