/* src/core/st_impl.h — internals shared between the modules of slabtrack.
 *
 * One raise macro: ST_ERROR fills the caller's st_error (message, library
 * source line) and returns the code from the current function.  Set a
 * breakpoint on st_error_set to catch every error at its origin. */
#ifndef ST_IMPL_H
#define ST_IMPL_H

#include "slabtrack.h"

#if defined(__GNUC__)
#define ST_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define ST_PRINTF(a, b)
#endif

int st_error_set(st_error *err, int code, const char *src_file, int src_line,
                 const char *fmt, ...) ST_PRINTF(5, 6);

#define ST_ERROR(err, code, ...)                                              \
    do {                                                                      \
        return st_error_set((err), (code), __FILE__, __LINE__, __VA_ARGS__);  \
    } while (0)

/* Record an error without returning (for cleanup paths with goto). */
#define ST_ERROR_SET(err, code, ...)                                          \
    st_error_set((err), (code), __FILE__, __LINE__, __VA_ARGS__)

/* A X = B for a small complex system, in place (src/core/small_solve.c):
 * A is n × n column-major (ld n), overwritten by its LU factors; B is
 * n × nrhs (ld n), overwritten by X.  Partial pivoting as LAPACK's zgesv,
 * without its call overhead (which dominates at n = 4).  0, or k + 1 when
 * the k-th pivot is exactly zero (zgesv's info), or −1 for n outside
 * 1..ST_SMALL_SOLVE_MAX. */
#define ST_SMALL_SOLVE_MAX 8
int st_small_zsolve(int n, double complex *A, int nrhs, double complex *B);

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#endif /* ST_IMPL_H */
