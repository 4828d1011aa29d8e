/* src/study/study_opts.c — the documented defaults of st_study_opts
 * (include/slabtrack_study.h, docs/LIBRARY.md). */
#include <string.h>

#include "slabtrack_study.h"

void st_study_opts_init(st_study_opts *o)
{
    memset(o, 0, sizeof *o);
    o->formulation = ST_STUDY_STATIONARY;
    o->near_dist = 0.0;
    o->modes = 1;
    o->modes_fmax = 200.0; /* the coupling map's default (ST_CMAP_F_MAX) */
    o->bands = NULL;
    o->n_bands = 0;
    o->n_threads = 0;
}
