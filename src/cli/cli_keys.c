/* src/cli/cli_keys.c — options shared by the commands that sweep a case
 * key (sweep, coupling-map) and take integer options (modes). */
#include <math.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"

int cli_key_value(const cli_args *a, const char *opt, const st_case_key *key,
                  double *v)
{
    const char *s = cli_opt(a, opt);
    char why[256];
    if (!s)
        return cli_fail("%s: option required (see slabtrack %s --help)", opt,
                        a->cmd);
    if (st_case_parse_number(s, key->kind, v, why, sizeof why) != ST_OK)
        return cli_fail("%s %s: %s", opt, s, why);
    return 0;
}

int cli_find_key(const char *param, const st_case_key **key)
{
    st_error e;
    if (st_case_numeric_key(param ? param : "", key, &e) != ST_OK)
        return cli_fail("--param %s", e.msg);
    return 0;
}

int cli_thread_cap;

int cli_threads_opt(const cli_args *a, int *v)
{
    /* each thread holds its own workspace and the OpenMP runtime its own
     * stack: a thread count far above the processors only costs memory
     * (100000 threads crashed in GOMP_parallel) */
    long cpus = sysconf(_SC_NPROCESSORS_ONLN);
    int hi = (int)(cpus > 0 ? (cpus < 64 ? 4 * cpus : 256) : 8);
    int n = *v;
    if (cli_int_opt(a, "--threads", 1, &n))
        return 1;
    if (n > hi)
        return cli_fail("--threads %d: at most %d (4 per processor: this "
                        "machine has %ld); more threads only cost memory",
                        n, hi, cpus);
    if (cli_thread_cap > 0 && n > cli_thread_cap)
        return cli_fail("--threads %d: out of memory: the address-space "
                        "limit (ulimit -v) allows %d", n, cli_thread_cap);
    *v = n;
    return 0;
}

int cli_int_opt(const cli_args *a, const char *name, int lo, int *v)
{
    double x = *v;
    if (!cli_opt(a, name))
        return 0;
    if (cli_opt_double(a, name, &x, 1))
        return 1;
    if (x != floor(x) || x < lo || x > 1e6)
        return cli_fail("%s %g: must be an integer >= %d", name, x, lo);
    *v = (int)x;
    return 0;
}
