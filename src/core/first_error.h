/* src/core/first_error.h — the first error of a parallel loop.
 *
 * A loop over items 0..n-1 run by several threads keeps the error of the
 * LOWEST failing index, so the message does not depend on the thread
 * count or on timing; and items above a failure already recorded are
 * skipped (they could not change the outcome), so one failing thread stops
 * the others early.  Items below it still run: the lowest failing index
 * is always found.  Usage:
 *
 *     st_first_error fe;
 *     st_first_error_init(&fe);
 *     #pragma omp parallel for
 *     for (size_t i = 0; i < n; i++) {
 *         if (st_first_error_skip(&fe, i)) continue;
 *         st_error e;
 *         if (work(i, &e) != ST_OK) st_first_error_set(&fe, i, &e);
 *     }
 *     if (st_first_error_failed(&fe)) return st_first_error_raise(&fe, err);
 *
 * An error not tied to an item (a workspace that could not be allocated)
 * is recorded at index 0. */
#ifndef ST_FIRST_ERROR_H
#define ST_FIRST_ERROR_H

#include <stddef.h>

#include "slabtrack.h"

typedef struct {
    size_t index;   /* lowest failing index, SIZE_MAX while none failed */
    st_error err;   /* its error (code ST_OK never: set replaces it) */
} st_first_error;

void st_first_error_init(st_first_error *fe);
/* Whether item i may be skipped: an item below it has failed. */
int st_first_error_skip(const st_first_error *fe, size_t i);
/* Record the failure of item i (keeps the lowest index; thread-safe).  A
 * code of ST_OK in e is recorded as ST_EINVAL. */
void st_first_error_set(st_first_error *fe, size_t i, const st_error *e);
int st_first_error_failed(const st_first_error *fe);
/* The failing index (SIZE_MAX if none). */
size_t st_first_error_index(const st_first_error *fe);
/* Copy the recorded error to *err and return its code (ST_OK if none). */
int st_first_error_raise(const st_first_error *fe, st_error *err);

#endif
