/* tests/test_opts_init.c — every public options struct's st_X_opts_init
 * against the defaults documented for it (docs/LIBRARY.md, "Options"):
 * each is initialised twice, once over zeros and once over 0xA5 bytes,
 * and the two must be the same bytes (so _init sets every field: nothing
 * is left to what the caller's memory held), then each field is compared
 * with the documented value, written here from the table, not from the
 * library. */
#include <math.h>
#include <string.h>

#include "slabtrack.h"
#include "slabtrack_study.h"
#include "st_test.h"

/* Initialise *zero over zeros and *junk over 0xA5 bytes and check the
 * two are byte-identical. */
#define INIT_BOTH(type, init, zero, junk)                                     \
    do {                                                                      \
        memset(&(zero), 0, sizeof(zero));                                     \
        memset(&(junk), 0xA5, sizeof(junk));                                  \
        init(&(zero));                                                        \
        init(&(junk));                                                        \
        st_test_true(memcmp(&(zero), &(junk), sizeof(type)) == 0,             \
                     #init ": every byte set (over zeros = over 0xA5, %zu "   \
                     "bytes)", sizeof(type));                                 \
    } while (0)

static void test_study(void)
{
    st_study_opts o, j;
    INIT_BOTH(st_study_opts, st_study_opts_init, o, j);
    st_test_true(o.formulation == ST_STUDY_STATIONARY && o.near_dist == 0.0 &&
                     o.modes == 1 && o.modes_fmax == 200.0 && !o.bands &&
                     o.n_bands == 0 && o.n_threads == 0,
                 "st_study_opts: stationary, near 0 m, modes on to 200 Hz, "
                 "no bands, threads 0");
}

int main(void)
{
    test_study();
    return st_test_summary();
}
