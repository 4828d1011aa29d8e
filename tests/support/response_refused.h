/* tests/support/response_refused.h — the check that a bad fixed point is
 * refused by st_response_compute before anything is computed (shared by
 * tests/test_response.c and tests/test_response_base.c). */
#ifndef RESPONSE_REFUSED_H
#define RESPONSE_REFUSED_H

#include "slabtrack.h"

/* One check: st_response_compute of case c at point p returns ST_EINVAL,
 * no result, and a message containing needle. */
void st_expect_response_refused(const st_case *c, st_at p, const char *what,
                                const char *needle);

#endif
