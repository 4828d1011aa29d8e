/* src/force/moving_opts.c — the documented defaults of st_moving_opts
 * (include/slabtrack.h, docs/LIBRARY.md). */
#include <string.h>

#include "slabtrack.h"

void st_moving_opts_init(st_moving_opts *o)
{
    memset(o, 0, sizeof *o);
    o->harmonics = 0;   /* the caller's N (st_moving_choose) */
    o->n_xi = 0;        /* automatic */
    o->quasi_static = 0;
    o->kappa_max = ST_DOPPLER_KAPPA_MAX;
    o->reference = 0;
}
