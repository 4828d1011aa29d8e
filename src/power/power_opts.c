/* src/power/power_opts.c — the documented defaults of st_power_opts and
 * st_moving_spectra_opts (include/slabtrack_power.h, docs/LIBRARY.md). */
#include <string.h>

#include "slabtrack_power.h"

void st_power_opts_init(st_power_opts *o)
{
    memset(o, 0, sizeof *o);
    o->near_dist = 0.0; /* no bed_near */
    o->n_threads = 0;
}

void st_moving_spectra_opts_init(st_moving_spectra_opts *o)
{
    memset(o, 0, sizeof *o);
    o->power = 0;
    o->parametric = 0;
    o->rough = NULL;
    o->bed = NULL;
    o->progress = NULL;
    o->progress_ctx = NULL;
}
