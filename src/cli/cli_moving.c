/* src/cli/cli_moving.c — the header line that says which N and κ_max a
 * moving-formulation run used and whether the program chose them
 * (st_moving_choose; docs/MOVING.md, "Automatic N and κ_max"), shared by
 * force, power and response; and the memory check before such a run. */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

#include <omp.h>

#include "cli.h"

static const char *how(int is_auto) { return is_auto ? "auto" : "set"; }

void cli_moving_choice(FILE *fp, const st_case *c, double fmax, int parametric)
{
    st_moving_choice ch;
    st_moving_choose(c, fmax, &ch);
    fprintf(fp, "# moving formulation: solver.harmonics = %d (%s)",
            ch.harmonics, how(ch.harmonics_auto));
    if (c->solver.doppler && ch.kappa_max_auto)
        /* the rough-rail correction's range per Ω (docs/MOVING.md,
         * "Session 10: a κ range per Ω") */
        fprintf(fp, ", solver.kappa_max = per frequency, %.3g-%.3g rad/m "
                "(auto)", ch.kappa_lo, ch.kappa_hi);
    else if (c->solver.doppler)
        fprintf(fp, ", solver.kappa_max = %.4g rad/m (%s)", ch.kappa_max,
                how(ch.kappa_max_auto));
    if (parametric) {
        fprintf(fp, "; parametric lines: %d harmonics", ch.par_harmonics);
        if (c->solver.doppler)
            fprintf(fp, ", kappa_max = %.4g rad/m", ch.par_kappa_max);
        if (ch.lines_hz > 0.0)
            fprintf(fp, ", fastener lines converged to 1 %% up to %.4f Hz",
                    ch.lines_hz);
        if (ch.lines_capped)
            fprintf(fp, "; the fastener lines above, to %g Hz, are not "
                        "computed (the automatic choice stops at the first "
                        "three for cost; set solver.harmonics and "
                        "solver.kappa_max for more, docs/MOVING.md)", fmax);
    }
    fputc('\n', fp);
}

/* "--max-memory 2G": bytes, with an optional K, M, G or T (powers of
 * 1000, as the message prints GB); 0 after a message if not such a size. */
static double parse_size(const char *s)
{
    char *end;
    double v = strtod(s, &end);
    static const char units[] = "KMGT";
    const char *u = *end ? strchr(units, toupper((unsigned char)*end)) : NULL;
    if (u && *u) {
        v *= pow(1000.0, (double)(u - units + 1));
        end++;
    }
    if (end == s || *end || !(v >= 1.0) || !isfinite(v)) {
        cli_fail("--max-memory %s: a size in bytes, e.g. 2G or 512M", s);
        return 0.0;
    }
    return v;
}

/* The memory a run may take: --max-memory, else the machine's RAM or the
 * address-space limit (ulimit -v), the smaller; *what names it. */
static double memory_limit(const cli_args *a, const char **what)
{
    const char *v = cli_opt(a, "--max-memory");
    if (v) {
        *what = "--max-memory";
        return parse_size(v);
    }
    double lim = (double)sysconf(_SC_PHYS_PAGES) * (double)sysconf(_SC_PAGE_SIZE);
    *what = "the machine's RAM";
    struct rlimit rl;
    if (getrlimit(RLIMIT_AS, &rl) == 0 && rl.rlim_cur != RLIM_INFINITY &&
        (double)rl.rlim_cur < lim) {
        lim = (double)rl.rlim_cur;
        *what = "the address-space limit (ulimit -v)";
    }
    return lim > 0.0 ? lim : INFINITY;
}

/* Refuse (message, 1) a run up to fmax whose estimate exceeds the limit;
 * 0: go on.  f_band: the band's top, as the message names it. */
static int memory_check(const cli_args *a, const st_case *c, double fmax,
                        double df, int parametric, double f_band)
{
    const char *what;
    double limit = memory_limit(a, &what);
    if (!(limit > 0.0))
        return 1;
    st_moving_memory m;
    st_error e;
    if (st_moving_memory_estimate(c, fmax, df, parametric,
                                  omp_get_max_threads(), &m, &e) != ST_OK)
        return cli_fail("--formulation moving: %s", e.msg);
    if (m.bytes <= limit)
        return 0;
    char fix[160];
    if (strcmp(m.key, "solver.df") == 0)
        snprintf(fix, sizeof fix, "raise solver.df (now %g Hz), lower "
                 "solver.fmax (now %g Hz) or run fewer threads "
                 "(OMP_NUM_THREADS)", df, f_band);
    else
        snprintf(fix, sizeof fix, "set %s lower (now %d)", m.key,
                 m.hill > m.parametric ? m.harmonics : m.par_harmonics);
    return cli_fail("moving formulation: needs about %.3g GB at its peak "
                    "(the Hill coefficients of %zu lattice frequencies with "
                    "N = %d: %.3g GB; then the largest of: the Doppler "
                    "correction on a ring of >= %d units, %d threads: %.3g GB; "
                    "the Hill matrices: %.3g GB; the parametric lines: "
                    "%.3g GB), more than the %.3g GB of %s: %s, or give "
                    "--max-memory (docs/MOVING.md, \"Memory\")",
                    m.bytes / 1e9, m.frequencies, m.harmonics, m.lattice / 1e9,
                    m.ring, m.threads, m.doppler / 1e9, m.hill / 1e9,
                    m.parametric / 1e9, limit / 1e9, what, fix);
}

int cli_moving_memory_check(const cli_args *a, const st_case *c,
                            const double *f, size_t nf, int parametric)
{
    double df = nf > 1 ? (f[nf - 1] - f[0]) / (double)(nf - 1) : 1.0;
    return memory_check(a, c, f[nf - 1], df, parametric, f[nf - 1]);
}

/* st_response_compute: the rough-rail N and κ_max for the parametric lines
 * too, its lattice v κ_max/2π above the band (src/response/response.c). */
int cli_response_memory_check(const cli_args *a, const st_case *c,
                              const double *f, size_t nf, int parametric)
{
    double df = nf > 1 ? (f[nf - 1] - f[0]) / (double)(nf - 1) : 1.0;
    st_moving_choice ch;
    st_moving_choose(c, f[nf - 1], &ch);
    st_case cr = *c;
    cr.solver.harmonics = ch.harmonics;
    cr.solver.kappa_max = ch.kappa_max;
    cr.solver.harmonics_auto = cr.solver.kappa_max_auto = 0;
    return memory_check(a, &cr,
                        f[nf - 1] + c->vehicle.speed * ch.kappa_max / (2.0 * M_PI),
                        df, parametric, f[nf - 1]);
}
