/* src/cli/cli_args.c — option parsing shared by the subcommands.
 *
 * Every subcommand: CASE, --set section.key=value (repeatable), -o FILE,
 * --plot FILE, --help, and the frequency options --fmin, --fmax, --df,
 * --points N, --log, which are turned into [solver] overrides so that the
 * case is validated as one.  Numbers are read with strtod and checked. */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

int cli_fail(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    return 1;
}

static int in_list(const char *s, const char *const *list)
{
    for (; list && *list; list++)
        if (strcmp(s, *list) == 0)
            return 1;
    return 0;
}

static int add_set(cli_args *a, const char *s)
{
    if (a->n_sets >= sizeof a->sets / sizeof a->sets[0])
        return cli_fail("%s: too many --set options", s);
    a->sets[a->n_sets++] = s;
    return 0;
}

/* The frequency options become [solver] overrides, kept in static storage
 * (the CLI parses one command line per process). */
static int freq_option(cli_args *a, const char *name, const char *val)
{
    static char buf[5][128];
    static int nb;
    const char *key = strcmp(name, "--fmin") == 0   ? "solver.fmin"
                      : strcmp(name, "--fmax") == 0 ? "solver.fmax"
                      : strcmp(name, "--df") == 0   ? "solver.df"
                      : strcmp(name, "--points") == 0 ? "solver.points"
                                                      : "solver.log";
    if (nb >= 5)
        return cli_fail("%s: given too often", name);
    snprintf(buf[nb], sizeof buf[nb], "%s=%s", key, val);
    return add_set(a, buf[nb++]);
}

int cli_parse(int argc, char **argv, int first, const char *const *cmd_opts,
              const char *const *cmd_flags, cli_args *a)
{
    static const char *const freq_opts[] = {"--fmin", "--fmax", "--df",
                                            "--points", NULL};
    memset(a, 0, sizeof *a);
    a->cmd = argv[first - 1];
    size_t used = 0;
    for (int i = first; i < argc; i++) {
        const char *s = argv[i];
        int l = snprintf(a->cmdline + used, sizeof a->cmdline - used, " %s", s);
        if (l > 0 && used + (size_t)l < sizeof a->cmdline)
            used += (size_t)l;
        int has_val = strcmp(s, "--set") == 0 || strcmp(s, "-o") == 0 ||
                      strcmp(s, "--plot") == 0 || in_list(s, freq_opts) ||
                      in_list(s, cmd_opts);
        if (strcmp(s, "--help") == 0 || strcmp(s, "-h") == 0) {
            a->help = 1;
            continue;
        }
        if (strcmp(s, "--log") == 0) {
            if (freq_option(a, s, "1"))
                return 1;
            continue;
        }
        if (in_list(s, cmd_flags)) {
            if (a->n_opt >= 32)
                return cli_fail("%s: too many options", s);
            a->opt_name[a->n_opt] = s;
            a->opt_val[a->n_opt++] = "1";
            continue;
        }
        if (has_val) {
            if (i + 1 >= argc)
                return cli_fail("%s: needs a value", s);
            const char *v = argv[++i];
            l = snprintf(a->cmdline + used, sizeof a->cmdline - used, " %s", v);
            if (l > 0 && used + (size_t)l < sizeof a->cmdline)
                used += (size_t)l;
            if (strcmp(s, "--set") == 0) {
                if (add_set(a, v))
                    return 1;
            } else if (strcmp(s, "-o") == 0) {
                a->out = v;
            } else if (strcmp(s, "--plot") == 0) {
                a->plot = v;
            } else if (in_list(s, freq_opts)) {
                if (freq_option(a, s, v))
                    return 1;
            } else {
                if (a->n_opt >= 32)
                    return cli_fail("%s: too many options", s);
                a->opt_name[a->n_opt] = s;
                a->opt_val[a->n_opt++] = v;
            }
            continue;
        }
        if (s[0] == '-' && s[1] != '\0')
            return cli_fail("%s: unknown option for '%s' (see %s --help)", s,
                            a->cmd, a->cmd);
        if (a->case_path)
            return cli_fail("%s: a second case file? (the case is %s)", s,
                            a->case_path);
        a->case_path = s;
    }
    if (!a->help && !a->case_path)
        return cli_fail("%s: no case file given (see slabtrack %s --help)",
                        a->cmd, a->cmd);
    if (a->plot) {
        const char *dot = strrchr(a->plot, '.');
        if (!dot || (strcmp(dot, ".png") != 0 && strcmp(dot, ".svg") != 0))
            return cli_fail("--plot %s: the figure must be a .png or .svg file",
                            a->plot);
    }
    return 0;
}

const char *cli_opt(const cli_args *a, const char *name)
{
    const char *v = NULL;
    for (int i = 0; i < a->n_opt; i++)
        if (strcmp(a->opt_name[i], name) == 0)
            v = a->opt_val[i];
    return v;
}

int cli_opt_double(const cli_args *a, const char *name, double *v, int required)
{
    const char *s = cli_opt(a, name);
    if (!s) {
        if (required)
            return cli_fail("%s: option required (see slabtrack %s --help)",
                            name, a->cmd);
        return 0;
    }
    char *end;
    errno = 0;
    double x = strtod(s, &end);
    while (*end == ' ')
        end++;
    if (end == s || *end != '\0' || errno == ERANGE || !isfinite(x))
        return cli_fail("%s %s: not a number", name, s);
    *v = x;
    return 0;
}

void cli_case_inputs(const char *path, const st_case *c)
{
    cli_input_add(path);
    for (size_t s = 0; s < st_case_n_sections; s++)
        for (size_t k = 0; k < st_case_sections[s].n_keys; k++) {
            const st_case_key *key = &st_case_sections[s].keys[k];
            if (key->kind == ST_KIND_PATH)
                cli_input_add((const char *)c + key->offset);
        }
}

int cli_load_case_unchecked(const cli_args *a, st_case *c)
{
    st_error err;
    if (st_case_load(a->case_path, a->sets, a->n_sets, c, &err) != ST_OK)
        return cli_fail("%s", err.msg);
    cli_case_inputs(a->case_path, c);
    return 0;
}

int cli_load_case(const cli_args *a, st_case *c)
{
    if (cli_load_case_unchecked(a, c))
        return 1;
    cli_warn_plate_basis(c);
    return 0;
}

int cli_freq_grid(const st_case *c, cli_freqs *g)
{
    st_error e;
    if (st_case_freq_grid(c, &g->f, &g->n, &e) != ST_OK)
        return cli_fail("%s", e.msg);
    return 0;
}

void cli_freqs_free(cli_freqs *g)
{
    free(g->f);
    g->f = NULL;
}
