/* tests/support/st_test.c — implementation of the test runner. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>

#include "st_test.h"

static int n_pass, n_fail;

static int report(int ok, const char *detail, const char *fmt, va_list ap)
{
    printf("%s: ", ok ? "PASS" : "FAIL");
    vprintf(fmt, ap);
    printf("%s\n", detail);
    fflush(stdout);
    if (ok)
        n_pass++;
    else
        n_fail++;
    return ok;
}

int st_test_rel(double got, double ref, double tol, const char *fmt, ...)
{
    char d[256];
    double e = fabs(got - ref) / (ref != 0.0 ? fabs(ref) : 1.0);
    int ok = isfinite(got) && isfinite(ref) && e <= tol;
    snprintf(d, sizeof d, ": got %.6g, ref %.6g, rel err %.2e (tol %.1e)",
             got, ref, e, tol);
    va_list ap;
    va_start(ap, fmt);
    ok = report(ok, d, fmt, ap);
    va_end(ap);
    return ok;
}

int st_test_abs(double got, double ref, double tol, const char *fmt, ...)
{
    char d[256];
    double e = fabs(got - ref);
    int ok = isfinite(got) && isfinite(ref) && e <= tol;
    snprintf(d, sizeof d, ": got %.6g, ref %.6g, abs err %.2e (tol %.1e)",
             got, ref, e, tol);
    va_list ap;
    va_start(ap, fmt);
    ok = report(ok, d, fmt, ap);
    va_end(ap);
    return ok;
}

int st_test_le(double got, double limit, const char *fmt, ...)
{
    char d[256];
    int ok = isfinite(got) && got <= limit;
    snprintf(d, sizeof d, ": got %.6g (limit %.3g)", got, limit);
    va_list ap;
    va_start(ap, fmt);
    ok = report(ok, d, fmt, ap);
    va_end(ap);
    return ok;
}

int st_test_true(int cond, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int ok = report(cond != 0, "", fmt, ap);
    va_end(ap);
    return ok;
}

void st_test_note(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    printf("  note: ");
    vprintf(fmt, ap);
    printf("\n");
    va_end(ap);
}

int st_test_summary(void)
{
    printf("%d passed, %d failed\n", n_pass, n_fail);
    return n_fail ? 1 : 0;
}

/* The test programs, like the CLI, run OpenBLAS on one thread under the
 * library's OpenMP loops: a caller's setting (the library never changes
 * it), made here once for every test program before main. */
void openblas_set_num_threads(int num_threads);
__attribute__((constructor)) static void st_test_blas_one_thread(void)
{
    openblas_set_num_threads(1);
}

void st_test_slurp(const char *path, char *buf, size_t n)
{
    FILE *f = fopen(path, "r");
    size_t got = f ? fread(buf, 1, n - 1, f) : 0;
    buf[got] = '\0';
    if (f)
        fclose(f);
}
