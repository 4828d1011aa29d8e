/* tests/support/td_case.h — the case of the time-domain cross-checks
 * (tests/test_timedomain.c, tests/test_moving_defaults.c). */
#ifndef TD_CASE_H
#define TD_CASE_H

#include "slabtrack.h"

/* The reference case with viscous damping only (the time domain makes
 * hysteretic terms viscous at one frequency: rail loss factor 1e-3, none
 * in the pads and the layer) and one wheel; bed 0 the rigid base, 1 the
 * beam bed on the 25 MPa/m damping mat. */
void st_td_case(st_case *c, int bed);

#endif
