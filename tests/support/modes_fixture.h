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

/* One layer k (Pa/m) of a study thread's model: *kept re-bedded (built
 * on the first call) and prepared (its solver chosen: prepare), beside
 * a *fresh model on the same bed (*fresh_bed), both solved below f_max
 * into *a and *b; c's layer is set to k, *kept_bed takes the kept
 * model's bed.  0, or 1 after a failed check (then *fresh and *fresh_bed
 * are freed). */
int st_fx_layer(st_case *c, const st_bed_modes *free_set, double k,
                double f_max, const st_cm_opts *co,
                int (*prepare)(st_cmodel *, st_error *), st_cmodel **kept,
                st_bed_modes **kept_bed, st_cmodel **fresh,
                st_bed_modes **fresh_bed, st_modes **a, st_modes **b);

/* Whether two mode tables are equal bit for bit (frequencies, energies,
 * shapes, labels). */
int st_fx_same_modes(const st_modes *a, const st_modes *b);

#endif
