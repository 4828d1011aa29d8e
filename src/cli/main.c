/* src/cli/main.c — `slabtrack`: one executable, one subcommand per task. */
#include <stdio.h>
#include <string.h>

#include <gsl/gsl_errno.h>

/* OpenBLAS's own threads fight the OpenMP loops over frequencies (all our
 * matrices are small): the loops parallelise, BLAS runs on one thread. */
void openblas_set_num_threads(int num_threads);

#include "cli.h"

static const struct {
    const char *name;
    int (*run)(int, char **);
    const char *what;
} commands[] = {
    {"receptance", cmd_receptance, "rail receptance of the periodic track"},
    {"slab-modes", cmd_slab_modes, "the track-bed modes (frequencies, masses, labels)"},
    {"force", cmd_force, "wheel-rail force spectrum of every wheel"},
    {"modes", cmd_modes, "coupled modes of the finite wheel-rail-track-bed model"},
    {"power", cmd_power, "impact power, track-bed energy, levels, transmission loss"},
    {"sweep", cmd_sweep, "design screening: force, power and modes per key value"},
    {"study", cmd_study, "design study over several keys: grid, sample or table; resumable, MPI"},
    {"coupling-map", cmd_coupling_map, "coupled modes tracked over a sweep of one key, band to avoid"},
    {"compare", cmd_compare, "a time-domain record beside the frequency-domain prediction"},
};

static int usage(FILE *fp)
{
    fprintf(fp, "slabtrack %s — frequency-domain slab-track dynamics\n"
                "usage: slabtrack COMMAND CASE.ini [options]  (COMMAND --help)\n",
            ST_VERSION);
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        fprintf(fp, "  %-12s %s\n", commands[i].name, commands[i].what);
    return fp == stdout ? 0 : 2;
}

int main(int argc, char **argv)
{
    gsl_set_error_handler_off(); /* the library checks every GSL status */
    openblas_set_num_threads(1);
    if (argc < 2)
        return usage(stderr);
    if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0)
        return usage(stdout);
    if (strcmp(argv[1], "--version") == 0) {
        printf("slabtrack %s\n", ST_VERSION);
        return 0;
    }
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (strcmp(argv[1], commands[i].name) == 0)
            return commands[i].run(argc, argv);
    fprintf(stderr, "slabtrack: unknown command '%s'\n", argv[1]);
    return usage(stderr);
}
