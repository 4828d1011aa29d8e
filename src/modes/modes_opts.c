/* src/modes/modes_opts.c — the documented defaults of the finite model's
 * and the mode solver's options (include/slabtrack_modal.h,
 * docs/LIBRARY.md). */
#include <string.h>

#include "modes_impl.h"

void st_cm_opts_init(st_cm_opts *o)
{
    memset(o, 0, sizeof *o);
    o->n_units = 0; /* the case's solver.n_units, resolved at the build */
    o->elems_per_span = 6;
    o->rail_clamped = 0;
    o->no_wheel = 0;
    o->free_ends = 0;
}

void st_modes_opts_init(st_modes_opts *o)
{
    memset(o, 0, sizeof *o);
    o->f_max = ST_CMAP_F_MAX;
    o->cut_factor = ST_MODES_CUT_FACTOR;
    o->damped = 1;
    o->progress = NULL;
    o->progress_ctx = NULL;
}
