/* src/response/response_opts.c — the documented defaults of
 * st_response_opts (include/slabtrack.h, docs/LIBRARY.md). */
#include <string.h>

#include "slabtrack.h"

void st_response_opts_init(st_response_opts *o)
{
    memset(o, 0, sizeof *o);
    o->fmin = o->fmax = o->df = 0.0; /* no default band: the caller's */
    o->window_s = 0.0;               /* the default passage window */
    o->roughness_only = 0;
    o->time_history = 0;
    o->seed = 1;
}
