/* tests/support/td_case.c — see td_case.h. */
#include "td_case.h"

void st_td_case(st_case *c, int bed)
{
    st_case_reference(c);
    c->vehicle.model = ST_VEHICLE_WHEEL;
    c->rail.loss_factor = 1e-3;
    c->fastener.loss_factor = 0.0;
    c->isolating_layer.loss_factor = 0.0;
    if (bed) {
        c->slab.model = ST_BED_BEAM;
        c->isolating_layer.k = 25e6;
    } else {
        c->slab.model = ST_BED_RIGID;
    }
}
