/* tests/test_first_error.c — the first error of a parallel loop
 * (src/core/first_error.h): the lowest failing index is reported whatever
 * the thread count and the timing, and items above a recorded failure are
 * skipped. */
#include <omp.h>
#include <stdio.h>
#include <time.h>

#include "first_error.h"
#include "st_impl.h"
#include "st_test.h"

/* Items `late` and `early` fail; `late` fails at once, `early` after a
 * pause, so the higher index is recorded first. */
static size_t run(int threads, size_t n, size_t early, size_t late,
                  size_t *ran, char *msg, size_t cap)
{
    st_first_error fe;
    st_first_error_init(&fe);
    size_t count = 0;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) reduction(+ : count)
    for (size_t i = 0; i < n; i++) {
        if (st_first_error_skip(&fe, i))
            continue;
        count++;
        st_error e;
        if (i == early) {
            struct timespec nap = {0, 20000000};
            nanosleep(&nap, NULL);
            ST_ERROR_SET(&e, ST_EINVAL, "item %zu failed", i);
            st_first_error_set(&fe, i, &e);
        } else if (i == late) {
            ST_ERROR_SET(&e, ST_ENOMEM, "item %zu failed", i);
            st_first_error_set(&fe, i, &e);
        }
    }
    st_error out = {0};
    int code = st_first_error_raise(&fe, &out);
    snprintf(msg, cap, "%s (code %d)", out.msg, code);
    *ran = count;
    return st_first_error_index(&fe);
}

int main(void)
{
    char msg[1200];
    size_t ran;
    int bad = 0;
    for (int rep = 0; rep < 10; rep++)
        for (int th = 1; th <= 4; th *= 2)
            if (run(th, 400, 3, 200, &ran, msg, sizeof msg) != 3)
                bad++;
    st_test_true(bad == 0, "lowest failing index (3, failing after 200) "
                 "reported in 30 runs on 1, 2 and 4 threads (%d wrong)", bad);
    size_t at = run(2, 400, 3, 200, &ran, msg, sizeof msg);
    st_test_true(at == 3 && msg[0] == 'i', "its message: \"%s\"", msg);
    run(1, 1000, 10, 999999, &ran, msg, sizeof msg);
    st_test_true(ran == 11, "one thread, item 10 fails: items 11-999 skipped "
                 "(%zu of 1000 ran)", ran);
    st_first_error fe;
    st_first_error_init(&fe);
    st_error e = {0};
    st_test_true(!st_first_error_failed(&fe) &&
                 st_first_error_raise(&fe, &e) == ST_OK,
                 "no failure: raise returns ST_OK");
    return st_test_summary();
}
