/* src/cli/main.c — `slabtrack`: one executable, one subcommand per task. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

#include <omp.h>

#include <gsl/gsl_errno.h>

/* OpenBLAS's own threads fight the OpenMP loops over frequencies (all our
 * matrices are small): the loops parallelise, BLAS runs on one thread. */
void openblas_set_num_threads(int num_threads);

#include "cli.h"

static const struct {
    const char *name;
    int (*run)(int, char **);
    const char *what;
    const char *example; /* one worked example, printed after --help */
} commands[] = {
    {"receptance", cmd_receptance, "rail receptance of the periodic track",
     "receptance cases/crts3_geotextile.ini --force-at 3.115 -o r.csv --plot r.png"},
    {"slab-modes", cmd_slab_modes, "the track-bed modes (frequencies, masses, labels)",
     "slab-modes cases/crts3_geotextile.ini -o modes.csv"},
    {"force", cmd_force, "wheel-rail force spectrum of every wheel",
     "force cases/crts3_geotextile.ini --formulation moving -o f.csv --plot f.png"},
    {"modes", cmd_modes, "coupled modes of the finite wheel-rail-track-bed model",
     "modes cases/crts3_geotextile.ini -o m.csv --plot m.png"},
    {"power", cmd_power, "impact power, track-bed energy, levels, transmission loss",
     "power cases/crts3_geotextile.ini --vs cases/crts3_damping.ini -o p.csv"},
    {"sweep", cmd_sweep, "design screening: force, power and modes per key value",
     "sweep cases/crts3_geotextile.ini --param isolating_layer.k --from 10MPa/m "
     "--to 1000MPa/m --n 9 --log --threads 2 -o s.csv"},
    {"study", cmd_study, "design study over several keys: grid, sample or table; resumable, MPI",
     "study cases/crts3_geotextile.ini --grid isolating_layer.k=10MPa/m:1000MPa/m:5:log "
     "--grid isolating_layer.loss_factor=0.1:0.3:3 --rank p_bed_w -o st.csv"},
    {"coupling-map", cmd_coupling_map, "coupled modes tracked over a sweep of one key, band to avoid",
     "coupling-map cases/crts3_geotextile.ini --param isolating_layer.k --from "
     "10MPa/m --to 1000MPa/m --n 9 --log --threads 2 -o map.csv"},
    {"calibrate", cmd_calibrate, "fit track-bed keys to measured modes (model updating)",
     "calibrate cases/crts3_geotextile.ini --sensors cases/sensors_example.csv "
     "--modes cases/modes_example.csv --fit slab.slab_youngs_modulus,isolating_layer.k -o fitted.ini"},
    {"response", cmd_response, "rail and slab response at fixed points as the train passes",
     "response cases/crts3_damping.ini --at rail:3.115 --at slab:3.115,0 -o resp.csv --bands-out b.csv"},
    {"compare", cmd_compare, "a time-domain record beside the frequency-domain prediction",
     "compare cases/crts3_geotextile.ini --time-domain record.csv -o cmp.csv"},
};

/* The address space already taken (MB): VmSize of /proc/self/status. */
static double vm_size_mb(void)
{
    FILE *f = fopen("/proc/self/status", "r");
    char line[256];
    double kb = 0.0;
    while (f && fgets(line, sizeof line, f))
        if (sscanf(line, "VmSize: %lf kB", &kb) == 1)
            break;
    if (f)
        fclose(f);
    return kb / 1024.0;
}

/* OpenBLAS takes a 128 MB buffer for every thread that calls it and, when
 * the address-space limit (ulimit -v) refuses it, retries forever: fit the
 * OpenMP threads to the limit, or stop with "out of memory" if even one
 * does not fit.  Measured: 224 MB runs a receptance on one thread, 192 MB
 * hangs. */
static int fit_memory_limit(void)
{
    struct rlimit rl;
    if (getrlimit(RLIMIT_AS, &rl) != 0 || rl.rlim_cur == RLIM_INFINITY)
        return 0;
    /* the first thread: OpenBLAS's 128 MB buffer and its stack; each
     * further thread also the 64 MB of address space glibc reserves for
     * its malloc arena (counting 136 MB for every thread, a 384 MB limit
     * on 2 threads hung now and then in CI) */
    const double per_thread = 136.0, per_extra = 200.0, work = 48.0; /* MB */
    double limit = (double)rl.rlim_cur / 1048576.0, base = vm_size_mb();
    double room = limit - base - work - per_thread;
    int fit = room < 0.0 ? 0 : 1 + (int)floor(room / per_extra);
    if (fit < 1) {
        fprintf(stderr, "slabtrack: out of memory: the address-space limit "
                "(ulimit -v) of %.0f MB is below the %.0f MB one thread "
                "needs (OpenBLAS takes a 128 MB buffer per thread); raise "
                "the limit\n", limit, base + work + per_thread);
        return 1;
    }
    if (fit < omp_get_max_threads()) {
        fprintf(stderr, "slabtrack: note: the address-space limit (ulimit -v) "
                "of %.0f MB allows %d thread%s (OpenBLAS takes a 128 MB "
                "buffer per thread)\n", limit, fit, fit > 1 ? "s" : "");
        omp_set_num_threads(fit);
        cli_thread_cap = fit;
    }
    return 0;
}

static int usage(FILE *fp)
{
    fprintf(fp, "slabtrack %s — frequency-domain slab-track dynamics\n"
                "usage: slabtrack COMMAND CASE.ini [options]  (COMMAND --help)\n",
            ST_VERSION);
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        fprintf(fp, "  %-12s %s\n", commands[i].name, commands[i].what);
    fprintf(fp, "slabtrack help COMMAND: the options of one command, with an "
                "example.\nCase files: every key, its unit and range in "
                "docs/CASE_FILES.md.\n");
    return fp == stdout ? 0 : 2;
}

static int asks_help(int argc, char **argv)
{
    for (int i = 2; i < argc; i++)
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0)
            return 1;
    return 0;
}

/* `slabtrack COMMAND --help`, then the worked example and where the case
 * keys are listed. */
static int run(size_t i, int argc, char **argv)
{
    int rc = commands[i].run(argc, argv);
    if (rc == 0 && asks_help(argc, argv))
        printf("\nExample:\n  slabtrack %s\nCase keys, units and ranges: "
               "docs/CASE_FILES.md.\n",
               commands[i].example);
    return rc;
}

int main(int argc, char **argv)
{
    /* OpenBLAS sizes its buffers for its own thread count when it is
     * loaded, before main, reading the count from the environment only
     * then; under a memory limit (ulimit -v, a cgroup) a buffer it cannot
     * get is retried forever, at 100 % CPU.  One BLAS thread is all we use
     * (below): say so in the environment and start again. */
    if (!getenv("OPENBLAS_NUM_THREADS") &&
        setenv("OPENBLAS_NUM_THREADS", "1", 1) == 0)
        execv("/proc/self/exe", argv); /* on failure: go on as we are */
    gsl_set_error_handler_off(); /* the library checks every GSL status */
    openblas_set_num_threads(1);
    if (fit_memory_limit())
        return 1;
    if (argc < 2)
        return usage(stderr);
    if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0)
        return usage(stdout);
    if (strcmp(argv[1], "--version") == 0) {
        printf("slabtrack %s\n", ST_VERSION);
        return 0;
    }
    if (strcmp(argv[1], "help") == 0) {
        if (argc < 3)
            return usage(stdout);
        for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
            if (strcmp(argv[2], commands[i].name) == 0) {
                char *av[] = {argv[0], argv[2], (char *)"--help", NULL};
                return run(i, 3, av);
            }
        fprintf(stderr, "slabtrack help: unknown command '%s'\n", argv[2]);
        return usage(stderr);
    }
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (strcmp(argv[1], commands[i].name) == 0)
            return run(i, argc, argv);
    fprintf(stderr, "slabtrack: unknown command '%s'\n", argv[1]);
    return usage(stderr);
}
