/* src/core/small_solve.c — A X = B for tiny complex systems (n <= 8).
 *
 * The rail's exact segments (src/rail/timoshenko.c) and the line's 4 × 4
 * boundary blocks solve systems of order 4, up to 16 times per frequency
 * and wheel set.  LAPACKE_zgesv_work spends about 6 600 instructions on a
 * 4 × 4 with 4 right-hand sides, of which the arithmetic is under 1 000:
 * the rest is call overhead (the work buffer cleared by zgetrf, ilaenv,
 * the blocked drivers).  This is zgetf2 + zgetrs unrolled for small n: the
 * same Gaussian elimination with partial pivoting, the pivot chosen by
 * |Re| + |Im| as izamax does, so it is as stable as LAPACK's; results
 * differ from it in the last bits only (tests/test_small_solve.c).  Each
 * order is its own inlined copy (loops unrolled), and the file is compiled
 * with -fcx-limited-range (plain complex products; the callers check their
 * results finite): 4.3k -> 2.4k instructions for the 4 x 4 of a segment. */
#include <math.h>

#include "st_impl.h"

static double abs1(double complex z)
{
    return fabs(creal(z)) + fabs(cimag(z));
}

/* re + i im (glibc's CMPLX is GCC's only: clang builds the fuzzers) */
static double complex make(double re, double im)
{
    double complex z;
    double *p = (double *)&z; /* C11 6.2.5: an array of its two parts */
    p[0] = re;
    p[1] = im;
    return z;
}

/* 1 / z by Smith's scaling (no overflow for |z| up to the double range),
 * without the C library's Annex G division (__divdc3: its inf/NaN
 * recovery was a fifth of the solve's time); z is a non-zero pivot. */
static double complex recip(double complex z)
{
    double a = creal(z), b = cimag(z);
    if (fabs(a) >= fabs(b)) {
        double t = b / a, d = a + b * t;
        return make(1.0 / d, -t / d);
    }
    double t = a / b, d = a * t + b;
    return make(t / d, -1.0 / d);
}

/* The elimination for order n; inlined with n a constant per order, so
 * that the compiler unrolls its loops. */
static inline __attribute__((always_inline)) int
solve_n(const int n, double complex *A, int nrhs, double complex *B)
{
    int piv[ST_SMALL_SOLVE_MAX];
    double complex rdiag[ST_SMALL_SOLVE_MAX]; /* 1 / U(k, k) */
    for (int k = 0; k < n; k++) {
        int p = k;
        double best = abs1(A[k + k * n]);
        for (int i = k + 1; i < n; i++) {
            double a = abs1(A[i + k * n]);
            if (a > best) {
                best = a;
                p = i;
            }
        }
        piv[k] = p;
        if (!(best > 0.0))
            return k + 1; /* an exactly singular pivot, as zgetrf's info */
        if (p != k)
            for (int j = 0; j < n; j++) {
                double complex t = A[k + j * n];
                A[k + j * n] = A[p + j * n];
                A[p + j * n] = t;
            }
        double complex r = rdiag[k] = recip(A[k + k * n]);
        for (int i = k + 1; i < n; i++)
            A[i + k * n] *= r;
        for (int j = k + 1; j < n; j++) {
            double complex a = A[k + j * n];
            if (a == 0.0)
                continue;
            for (int i = k + 1; i < n; i++)
                A[i + j * n] -= A[i + k * n] * a;
        }
    }
    for (int c = 0; c < nrhs; c++) {
        double complex *b = B + (size_t)c * (size_t)n;
        for (int k = 0; k < n; k++)
            if (piv[k] != k) {
                double complex t = b[k];
                b[k] = b[piv[k]];
                b[piv[k]] = t;
            }
        for (int k = 0; k < n; k++) /* L y = b, unit diagonal */
            for (int i = k + 1; i < n; i++)
                b[i] -= A[i + k * n] * b[k];
        for (int k = n - 1; k >= 0; k--) { /* U x = y */
            b[k] *= rdiag[k];
            for (int i = 0; i < k; i++)
                b[i] -= A[i + k * n] * b[k];
        }
    }
    return 0;
}

int st_small_zsolve(int n, double complex *A, int nrhs, double complex *B)
{
    if (nrhs < 0)
        return -1;
    switch (n) {
    case 1: return solve_n(1, A, nrhs, B);
    case 2: return solve_n(2, A, nrhs, B);
    case 3: return solve_n(3, A, nrhs, B);
    case 4: return solve_n(4, A, nrhs, B);
    case 5: return solve_n(5, A, nrhs, B);
    case 6: return solve_n(6, A, nrhs, B);
    case 7: return solve_n(7, A, nrhs, B);
    case 8: return solve_n(8, A, nrhs, B);
    default: return -1; /* outside 1..ST_SMALL_SOLVE_MAX */
    }
}
