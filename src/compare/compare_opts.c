/* src/compare/compare_opts.c — the documented defaults of
 * st_fp_compare_opts (include/slabtrack_compare.h, docs/LIBRARY.md): each
 * 0 means "the default" where the comparison is set up. */
#include <string.h>

#include "slabtrack_compare.h"

void st_fp_compare_opts_init(st_fp_compare_opts *o)
{
    memset(o, 0, sizeof *o);
    o->band_lo = o->band_hi = 0.0;
    o->seg = 0;
    o->window_s = 0.0;
    o->df = 0.0;
    o->roughness_only = 0;
    o->progress = NULL;
    o->progress_ctx = NULL;
}
