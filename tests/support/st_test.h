/* tests/support/st_test.h — the small test runner of slabtrack.
 *
 * Each check prints one line: PASS/FAIL, what was compared, the value, the
 * reference, the error and the tolerance.  NaN and Inf always fail.  A test
 * program ends with `return st_test_summary();`, which prints
 * "N passed, N failed" and returns the exit status. */
#ifndef ST_TEST_H
#define ST_TEST_H

#include <stddef.h>

#if defined(__GNUC__)
#define ST_TEST_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define ST_TEST_PRINTF(a, b)
#endif

/* |got - ref| <= tol * |ref| */
int st_test_rel(double got, double ref, double tol, const char *fmt, ...)
    ST_TEST_PRINTF(4, 5);
/* |got - ref| <= tol */
int st_test_abs(double got, double ref, double tol, const char *fmt, ...)
    ST_TEST_PRINTF(4, 5);
/* got <= limit */
int st_test_le(double got, double limit, const char *fmt, ...)
    ST_TEST_PRINTF(3, 4);
/* a plain condition, with a description of what it means */
int st_test_true(int cond, const char *fmt, ...) ST_TEST_PRINTF(2, 3);
/* print an informational line (tables of convergence, etc.) */
void st_test_note(const char *fmt, ...) ST_TEST_PRINTF(1, 2);
int st_test_summary(void);
/* The file at path into buf (at most n - 1 bytes, NUL-terminated; empty
 * if it cannot be read): a child's stderr or output, for a check. */
void st_test_slurp(const char *path, char *buf, size_t n);

#endif
