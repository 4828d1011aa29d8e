/* tests/support/shifted_track.h — the mirror-symmetry tests' track
 * (tests/test_bed_power_mirror.c, tests/test_doppler_mirror.c). */
#ifndef SHIFTED_TRACK_H
#define SHIFTED_TRACK_H

#include "slabtrack.h"

/* The reference case on the beam bed with its fasteners moved by shift
 * (0: the cell symmetric about its fasteners' centre; otherwise not),
 * validated and built into *t.  Returns 0, or 1 after a failed check
 * naming `name` (then *t is NULL). */
int st_shifted_track(double shift, const char *name, st_case *c,
                     st_track **t);

#endif
