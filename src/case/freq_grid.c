/* src/case/freq_grid.c — the frequency grid of a case's [solver] section,
 * the one every command and the library's studies use (it was written
 * twice, in the CLI and in power/, until session 5). */
#include <math.h>
#include <stdlib.h>

#include "case_impl.h"

int st_case_freq_grid(const st_case *c, double **f, size_t *n, st_error *err)
{
    const st_solver_params *sp = &c->solver;
    size_t m;
    *f = NULL;
    *n = 0;
    if (sp->points > 0)
        m = (size_t)sp->points;
    else if (sp->df > 0.0 && sp->fmax >= sp->fmin)
        m = (size_t)floor((sp->fmax - sp->fmin) / sp->df + 1e-9) + 1;
    else
        m = 0;
    if (m < 1 || m > 10000000)
        ST_ERROR(err, ST_EINVAL, "%s%s%zu frequencies: check solver.fmin, "
                 "fmax, df, points", c->path, c->path[0] ? ": " : "", m);
    *f = malloc(m * sizeof **f);
    if (!*f)
        ST_ERROR(err, ST_ENOMEM, "out of memory for %zu frequencies", m);
    for (size_t i = 0; i < m; i++) {
        double u = m > 1 ? (double)i / (double)(m - 1) : 0.0;
        if (sp->points > 0 && sp->log_spacing)
            (*f)[i] = sp->fmin * pow(sp->fmax / sp->fmin, u);
        else if (sp->points > 0)
            (*f)[i] = sp->fmin + (sp->fmax - sp->fmin) * u;
        else
            (*f)[i] = sp->fmin + (double)i * sp->df;
    }
    *n = m;
    return ST_OK;
}
