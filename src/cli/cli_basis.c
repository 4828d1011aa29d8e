/* src/cli/cli_basis.c — the warning of every command whose case asks the
 * plate basis for modes it does not resolve (st_plate_basis_check,
 * docs/TRACK_BED.md "Resolution"): on stderr, with the keys to change. */
#include <math.h>

#include "cli.h"

void cli_warn_plate_basis(const st_case *c)
{
    cli_warn_plate_basis_given(c, NULL, NULL);
}

void cli_warn_plate_basis_given(const st_case *c,
                                const st_bed_modes *(*free_set)(void *ctx),
                                void *ctx)
{
    if (c->slab.model != ST_BED_PLATE)
        return;
    st_plate_check k;
    st_error e;
    if (st_plate_basis_check_given(c, ST_PLATE_BASIS_TOL, free_set, ctx, &k,
                                   &e) != ST_OK)
        return; /* the computation itself reports a failing plate */
    if (k.max_diff <= ST_PLATE_BASIS_TOL)
        return;
    fprintf(stderr, "slabtrack: warning: slab.basis_order = %d does not "
            "resolve the plate modes up to slab.f_max = %g Hz: they move by "
            "up to %.3g %% (the mode at %.0f Hz) from basis order %d "
            "(tolerance %g %%); the modes are converged up to %.0f Hz only. "
            "Raise slab.basis_order (at most 30) or lower slab.f_max "
            "(docs/TRACK_BED.md)\n", k.p, c->slab.f_max,
            isfinite(k.max_diff) ? 100.0 * k.max_diff : INFINITY, k.f_worst,
            k.q, 100.0 * ST_PLATE_BASIS_TOL, k.resolved_hz);
}
