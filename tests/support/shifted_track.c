/* tests/support/shifted_track.c — see shifted_track.h. */
#include "shifted_track.h"
#include "st_test.h"

int st_shifted_track(double shift, const char *name, st_case *c,
                     st_track **t)
{
    st_case_reference(c);
    c->slab.model = ST_BED_BEAM;
    c->slab.first_fastener += shift;
    *t = NULL;
    st_error e;
    if (st_case_validate(c, &e) != ST_OK || st_track_alloc(c, t, &e) != ST_OK) {
        st_test_true(0, "%s: track: %s", name, e.msg);
        return 1;
    }
    return 0;
}
