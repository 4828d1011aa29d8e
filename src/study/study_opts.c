/* src/study/study_opts.c — the documented defaults of st_study_opts and
 * st_sweep_opts
 * (include/slabtrack_study.h, slabtrack_power.h, docs/LIBRARY.md). */
#include <string.h>

#include "slabtrack_study.h"
#include "../modes/modes_impl.h" /* ST_CMAP_F_MAX */

void st_study_opts_init(st_study_opts *o)
{
    memset(o, 0, sizeof *o);
    o->formulation = ST_STUDY_STATIONARY;
    o->near_dist = 0.0;
    o->modes = 1;
    o->modes_fmax = ST_CMAP_F_MAX; /* the coupling map's default */
    o->bands = NULL;
    o->n_bands = 0;
    o->n_threads = 0;
}

void st_sweep_opts_init(st_sweep_opts *o)
{
    memset(o, 0, sizeof *o);
    o->key = NULL;
    o->values = NULL;
    o->n_values = 0;
    o->near_dist = 0.0;
    o->n_threads = 0;
    o->modes = 1;
    o->log_spacing = 0;
    o->progress = NULL;
    o->ctx = NULL;
}
