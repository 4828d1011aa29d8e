/* tests/test_small_solve.c — st_small_zsolve (src/core/small_solve.c), the
 * unrolled zgesv of the rail segments and the line's boundary blocks,
 * against exact identities: the residual ‖A X − B‖ / (‖A‖ ‖X‖) at the
 * rounding level (backward stability of partial pivoting), LAPACK's zgesv
 * on the same systems, a system that needs a row exchange (zero leading
 * entry), the exact singular case (zgesv's info) and the refused orders. */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lapacke.h>

#include "st_test.h"
#include "../src/core/st_impl.h"

static double complex rnd(unsigned *s)
{
    *s = *s * 1103515245u + 12345u;
    double a = (double)((*s >> 8) & 0xffff) / 65536.0 - 0.5;
    *s = *s * 1103515245u + 12345u;
    double b = (double)((*s >> 8) & 0xffff) / 65536.0 - 0.5;
    return a + I * b;
}

static double norm_max(int m, const double complex *a)
{
    double s = 0.0;
    for (int i = 0; i < m; i++)
        s = fmax(s, cabs(a[i]));
    return s;
}

/* Random systems of every order 1..8 with 1 and 4 right-hand sides. */
static void test_random(void)
{
    unsigned seed = 7;
    double worst_res = 0.0, worst_lap = 0.0;
    for (int n = 1; n <= ST_SMALL_SOLVE_MAX; n++)
        for (int nrhs = 1; nrhs <= 4; nrhs += 3)
            for (int rep = 0; rep < 20; rep++) {
                double complex A[64], LU[64], B[32], X[32], L2[64], X2[32];
                lapack_int piv[8];
                for (int i = 0; i < n * n; i++)
                    A[i] = rnd(&seed) * (rep % 2 ? 1e6 : 1.0);
                for (int i = 0; i < n * nrhs; i++)
                    B[i] = rnd(&seed);
                memcpy(LU, A, sizeof A);
                memcpy(X, B, sizeof B);
                memcpy(L2, A, sizeof A);
                memcpy(X2, B, sizeof B);
                int info = st_small_zsolve(n, LU, nrhs, X);
                LAPACKE_zgesv_work(LAPACK_COL_MAJOR, n, nrhs, L2, n, piv, X2, n);
                if (info != 0) {
                    st_test_true(0, "n = %d: random system reported singular",
                                 n);
                    return;
                }
                double complex R[32];
                for (int c = 0; c < nrhs; c++)
                    for (int i = 0; i < n; i++) {
                        double complex s = -B[i + c * n];
                        for (int j = 0; j < n; j++)
                            s += A[i + j * n] * X[j + c * n];
                        R[i + c * n] = s;
                    }
                double res = norm_max(n * nrhs, R) /
                             (n * norm_max(n * n, A) * norm_max(n * nrhs, X));
                double complex D[32];
                for (int i = 0; i < n * nrhs; i++)
                    D[i] = X[i] - X2[i];
                double lap = norm_max(n * nrhs, D) / norm_max(n * nrhs, X2);
                worst_res = fmax(worst_res, res);
                worst_lap = fmax(worst_lap, lap);
            }
    st_test_le(worst_res, 1e-15, "160 random systems n = 1..8: worst scaled "
               "residual |AX - B| / (n |A| |X|)");
    st_test_le(worst_lap, 1e-11, "the same systems: worst relative "
               "difference from LAPACK zgesv");
}

/* A zero leading entry: only a row exchange solves it. */
static void test_pivot(void)
{
    double complex A[16] = {0, 1, 2, 3, /* column 0 */
                            1, 0, 0, 1, 2, 1, 0, 0, 0, 2, 1, 0};
    double complex x[4] = {1.0, -2.0 * I, 3.0 + I, -0.5}, b[4] = {0};
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            b[i] += A[i + 4 * j] * x[j];
    double complex LU[16];
    memcpy(LU, A, sizeof A);
    int info = st_small_zsolve(4, LU, 1, b);
    double e = 0.0;
    for (int i = 0; i < 4; i++)
        e = fmax(e, cabs(b[i] - x[i]));
    st_test_true(info == 0, "zero leading entry: solved (info %d)", info);
    st_test_le(e, 1e-14, "zero leading entry: |x - x_exact| (integer system)");
}

static void test_singular_and_range(void)
{
    double complex A[9] = {1, 2, 3, 2, 4, 6, 0, 1, 1}, b[3] = {1, 1, 1};
    int info = st_small_zsolve(3, A, 1, b);
    st_test_true(info == 2, "exactly singular 3 x 3 (column 1 = 2 column 0):"
                 " info %d = zgesv's 2", info);
    double complex z[1] = {0};
    st_test_true(st_small_zsolve(0, z, 1, z) == -1 &&
                 st_small_zsolve(ST_SMALL_SOLVE_MAX + 1, z, 1, z) == -1,
                 "orders 0 and %d refused (-1)", ST_SMALL_SOLVE_MAX + 1);
}

int main(void)
{
    test_random();
    test_pivot();
    test_singular_and_range();
    return st_test_summary();
}
