/* tests/support/response_refused.c — see response_refused.h. */
#include <string.h>

#include "response_refused.h"
#include "st_test.h"

void st_expect_response_refused(const st_case *c, st_at p, const char *what,
                                const char *needle)
{
    st_response_opts o = {.fmin = 20, .fmax = 200, .df = 1};
    st_response *r = (st_response *)&o; /* must come back NULL */
    st_error e;
    int rc = st_response_compute(c, &p, 1, &o, &r, &e);
    st_test_true(rc == ST_EINVAL && r == NULL && strstr(e.msg, needle),
                 "%s refused (EINVAL, no result): \"%s\"", what,
                 rc ? e.msg : "(accepted)");
}
