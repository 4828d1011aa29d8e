/* tests/support/modes_fixture.h — the re-bedded coupled model of the
 * modes' cache and Lanczos tests (tests/test_modes_cache.c,
 * tests/test_modes_lanczos.c). */
#ifndef MODES_FIXTURE_H
#define MODES_FIXTURE_H

#include "../../src/modes/modes_impl.h"

/* The free-free set supported on an isolating layer of k (Pa/m) with the
 * case's loss factor, as a study thread re-beds it.  0, or 1 after a
 * failed check. */
int st_fx_bed_at(const st_case *c, const st_bed_modes *free_set, double k,
                 st_bed_modes **bed);

/* The undamped modes of cm below f_max (Hz).  0, or 1 after a failed
 * check. */
int st_fx_solve(const st_cmodel *cm, double f_max, st_modes **s);

/* Whether two mode tables are equal bit for bit (frequencies, energies,
 * shapes, labels). */
int st_fx_same_modes(const st_modes *a, const st_modes *b);

#endif
