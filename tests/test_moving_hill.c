/* tests/test_moving_hill.c — the Hill systems' solve (src/force/hill.c,
 * issue 10, docs/MOVING.md "Session 9: the Hill systems by GMRES"):
 *
 * - GMRES against LAPACK's zgesv on the same systems of the reference
 *   case (8 wheels, N = 10: S = 168; plate bed, 300 km/h, the moving-load
 *   Green's function) and of the damping mat, at frequencies across the
 *   band (the slab couplings at 100 Hz, the pinned-pinned range near
 *   1 kHz): the backward error ‖b − Hx‖/(‖H‖‖x‖), computed here, within
 *   √S ε, and the forward error against zgesv within cond(H) times the
 *   sum of both solves' backward errors (LAPACK's zgecon estimate);
 * - the fallbacks: a tiny iteration cap on a real system (the mixed LU
 *   answers), a system GMRES(30) cannot settle (random couplings as
 *   strong as the diagonal), a singular diagonal block (no
 *   preconditioner), an ill-conditioned matrix the single-precision LU
 *   cannot refine (zgesv answers); each answer checked against the
 *   exact solution or zgesv in the same way;
 * - st_moving_solve's forces with 1 and 2 threads bit-identical, and its
 *   count of steps and fallbacks. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lapacke.h>
#include <omp.h>

#include "moving_compare.h"
#include "slabtrack.h"
#include "st_test.h"
#include "../src/force/hill.h"

static double norm1_max(const double complex *v, size_t n)
{
    double s = 0.0;
    for (size_t i = 0; i < n; i++)
        s = fmax(s, fabs(creal(v[i])) + fabs(cimag(v[i])));
    return s;
}

/* ‖H‖∞ in |re| + |im|, written out here (the assembly in moving.c sums
 * it while copying the blocks). */
static double matrix_norm(const double complex *H, size_t S)
{
    double a = 0.0;
    for (size_t i = 0; i < S; i++) {
        double r = 0.0;
        for (size_t j = 0; j < S; j++)
            r += fabs(creal(H[i + j * S])) + fabs(cimag(H[i + j * S]));
        a = fmax(a, r);
    }
    return a;
}

/* ‖b − H x‖ / (‖H‖ ‖x‖), the residual summed in long double. */
static double backward_error(const double complex *H, const double complex *b,
                             const double complex *x, size_t S)
{
    double rn = 0.0;
    for (size_t i = 0; i < S; i++) {
        long double re = creal(b[i]), im = cimag(b[i]);
        for (size_t j = 0; j < S; j++) {
            long double hr = creal(H[i + j * S]), hi = cimag(H[i + j * S]);
            long double xr = creal(x[j]), xi = cimag(x[j]);
            re -= hr * xr - hi * xi;
            im -= hr * xi + hi * xr;
        }
        rn = fmax(rn, (double)(fabsl(re) + fabsl(im)));
    }
    return rn / (matrix_norm(H, S) * norm1_max(x, S));
}

typedef struct {
    double complex *H0, *A, *xz, *x;
    int *piv;
} scratch;

/* Solve h (H, rhs set) by st_hill_solve at cap max_iter, and by zgesv;
 * check the backward error and the forward error bound; return the path. */
static st_hill_path check_solve(st_hill_ws *h, int max_iter, scratch *s,
                                const char *what)
{
    size_t S = h->S;
    lapack_int n = (lapack_int)S;
    memcpy(s->H0, h->H, S * S * sizeof *s->H0);
    double anrm = matrix_norm(h->H, S);
    st_hill_info info;
    lapack_int rc = st_hill_solve(h, anrm, max_iter, s->x, &info);
    memcpy(s->A, s->H0, S * S * sizeof *s->A);
    memcpy(s->xz, h->rhs, S * sizeof *s->xz);
    lapack_int rz = LAPACKE_zgesv(LAPACK_COL_MAJOR, n, 1, s->A, n, s->piv,
                                  s->xz, n);
    double rcond = 0.0;
    LAPACKE_zgecon(LAPACK_COL_MAJOR, 'I', n, s->A, n, matrix_norm(s->H0, S),
                   &rcond);
    if (!st_test_true(rc == 0 && rz == 0, "%s: solved (info %d, zgesv %d)",
                      what, (int)rc, (int)rz))
        return info.path;
    double be = backward_error(s->H0, h->rhs, s->x, S);
    double bz = backward_error(s->H0, h->rhs, s->xz, S);
    double d = 0.0, xm = 0.0;
    for (size_t i = 0; i < S; i++)
        d = fmax(d, cabs(s->x[i] - s->xz[i])), xm = fmax(xm, cabs(s->xz[i]));
    static const char *names[] = {"GMRES", "mixed LU", "zgesv"};
    st_test_note("%s: %s, %d steps; backward error %.2e (zgesv %.2e), "
                 "cond %.2e, forward error vs zgesv %.2e", what,
                 names[info.path], info.iterations, be, bz, 1.0 / rcond,
                 d / xm);
    st_test_le(be, sqrt((double)S) * DBL_EPSILON, "%s: backward error "
               "|b - Hx|/(|H||x|) (max norm of |re|+|im|) within sqrt(S) eps",
               what);
    st_test_le(d / xm, 4.0 * (be + bz) / rcond + 4.0 * DBL_EPSILON,
               "%s: forward error against zgesv within cond(H) times both "
               "backward errors (x4)", what);
    return info.path;
}

/* A deterministic uniform number in [-1, 1). */
static double lcg(unsigned long *s)
{
    *s = *s * 6364136223846793005UL + 1442695040888963407UL;
    return (double)(*s >> 11) / 4503599627370496.0 - 1.0;
}

static void real_systems(const char *name, double layer_k, scratch *s)
{
    st_case c;
    st_test_moving_case(&c, ST_BED_PLATE, 300.0, 1200.0);
    if (layer_k > 0.0)
        c.isolating_layer.k = layer_k;
    st_track *t;
    st_error e;
    if (st_track_alloc(&c, &t, &e) != ST_OK) {
        st_test_true(0, "%s track: %s", name, e.msg);
        return;
    }
    /* every output frequency is solved; those checked here span the band */
    st_moving_opts o;
    st_moving_opts_init(&o);
    o.harmonics = 10;
    st_moving *m = NULL;
    if (st_moving_solve(t, &o, 1200.0, 1.0, &m, &e) != ST_OK) {
        st_test_true(0, "%s: %s", name, e.msg);
        st_track_free(t);
        return;
    }
    st_hill_stats hs;
    st_moving_hill_stats(m, &hs);
    st_test_note("%s, 300 km/h, 0-1200 Hz at 1 Hz: %ld systems, %.2f GMRES "
                 "steps a system, %ld fell back to the LU (%ld to zgesv)",
                 name, hs.systems, (double)hs.iterations / (double)hs.systems,
                 hs.fallback, hs.zgesv);
    st_test_true(hs.systems == (long)st_moving_n_freq(m) &&
                 hs.iterations <= hs.systems * ST_HILL_ITER_MAX,
                 "%s: every system counted once, at most %d steps each", name,
                 ST_HILL_ITER_MAX);
    size_t nw = st_moving_n_wheels(m), nh = 21;
    st_hill_ws h;
    if (st_hill_ws_alloc(&h, nw, nh, 9, &e) != ST_OK) {
        st_test_true(0, "%s: %s", name, e.msg);
        st_moving_free(m);
        st_track_free(t);
        return;
    }
    static const double at[] = {20.0, 100.0, 500.0, 1000.0, 1150.0};
    unsigned long seed = 7;
    for (size_t q = 0; q < sizeof at / sizeof at[0]; q++) {
        size_t k = (size_t)floor(at[q] / st_moving_df(m));
        st_moving_hill_matrix(m, k, &h, &e);
        for (size_t i = 0; i < h.S; i++)
            h.rhs[i] = lcg(&seed) + I * lcg(&seed);
        char what[128];
        snprintf(what, sizeof what, "%s, Hill system at %.1f Hz (S = %zu)",
                 name, st_moving_freq(m, k), h.S);
        st_hill_path p = check_solve(&h, ST_HILL_ITER_MAX, s, what);
        if (q == 1) {
            st_moving_hill_matrix(m, k, &h, &e);
            snprintf(what, sizeof what, "%s, %.1f Hz, iteration cap 2",
                     name, st_moving_freq(m, k));
            p = check_solve(&h, 2, s, what);
            st_test_true(p == ST_HILL_MIXED, "%s: answered by the mixed LU",
                         what);
        }
    }
    st_hill_ws_free(&h);
    st_moving_free(m);
    st_track_free(t);
}

/* Systems made to defeat the iteration or the single-precision LU. */
static void built_systems(scratch *s)
{
    st_error e;
    st_hill_ws h;
    size_t nw = 8, nh = 21;
    if (st_hill_ws_alloc(&h, nw, nh, 9, &e) != ST_OK) {
        st_test_true(0, "%s", e.msg);
        return;
    }
    size_t S = h.S;
    unsigned long seed = 11;
    /* random couplings as strong as the diagonal: the preconditioned
     * matrix is far from the identity, GMRES(30) cannot settle */
    for (size_t q = 0; q < S * S; q++)
        h.H[q] = lcg(&seed) + I * lcg(&seed);
    for (size_t i = 0; i < S; i++)
        h.H[i + i * S] += 4.0;
    for (size_t i = 0; i < S; i++)
        h.rhs[i] = lcg(&seed) + I * lcg(&seed);
    st_hill_path p = check_solve(&h, ST_HILL_ITER_MAX, s,
                                 "random couplings as strong as the diagonal");
    st_test_true(p == ST_HILL_MIXED, "... GMRES gave up after %d steps, the "
                 "mixed LU answered", ST_HILL_ITER_MAX);
    /* harmonic 0's rows without its own class (harmonics 0, 9, 18): that
     * class's restriction is singular, H is not (harmonics 0 and 1 are
     * exchanged): no preconditioner, straight to the LU */
    for (size_t q = 0; q < S * S; q++)
        h.H[q] = 0.01 * (lcg(&seed) + I * lcg(&seed));
    for (size_t i = 0; i < S; i++)
        h.H[i + i * S] += 1.0;
    for (size_t b = 0; b < nh; b += 9)
        for (size_t j = 0; j < nw; j++)
            for (size_t i = 0; i < nw; i++)
                h.H[i + (b * nw + j) * S] = 0.0;
    for (size_t i = 0; i < nw; i++)
        h.H[i + (nw + i) * S] = 1.0, h.H[nw + i + i * S] = 1.0;
    p = check_solve(&h, ST_HILL_ITER_MAX, s, "harmonic -N without its own class (the "
                    "preconditioner singular)");
    st_test_true(p != ST_HILL_GMRES, "... answered by the LU");
    st_hill_ws_free(&h);
    /* a Hilbert matrix (cond ~ 1e10): single precision cannot refine it,
     * zgesv answers (cap 0: no GMRES) */
    if (st_hill_ws_alloc(&h, 2, 4, 0, &e) != ST_OK) {
        st_test_true(0, "%s", e.msg);
        return;
    }
    S = h.S;
    for (size_t j = 0; j < S; j++)
        for (size_t i = 0; i < S; i++)
            h.H[i + j * S] = 1.0 / (double)(i + j + 1);
    for (size_t i = 0; i < S; i++) {
        h.rhs[i] = 0.0;
        for (size_t j = 0; j < S; j++)
            h.rhs[i] += h.H[i + j * S];
    }
    p = check_solve(&h, 0, s, "Hilbert matrix of order 8, no GMRES");
    st_test_true(p == ST_HILL_ZGESV, "... the single-precision LU stalled, "
                 "zgesv answered");
    p = check_solve(&h, ST_HILL_ITER_MAX, s, "Hilbert matrix of order 8, "
                    "GMRES");
    st_hill_ws_free(&h);
}

/* st_moving_solve's forces do not depend on the threads. */
static void threads(void)
{
    st_case c;
    st_test_moving_case(&c, ST_BED_PLATE, 300.0, 300.0);
    st_track *t;
    st_error e;
    if (st_track_alloc(&c, &t, &e) != ST_OK) {
        st_test_true(0, "track: %s", e.msg);
        return;
    }
    st_moving *m[2] = {NULL, NULL};
    for (int r = 0; r < 2; r++) {
        omp_set_num_threads(r + 1);
        st_moving_opts o;
        st_moving_opts_init(&o);
        o.harmonics = 10;
        o.quasi_static = 1;
        if (st_moving_solve(t, &o, 300.0, 1.0, &m[r], &e) != ST_OK)
            st_test_true(0, "%d threads: %s", r + 1, e.msg);
    }
    omp_set_num_threads(2);
    if (m[0] && m[1]) {
        size_t nw = st_moving_n_wheels(m[0]), diff = 0;
        for (size_t k = 0; k < st_moving_n_freq(m[0]); k++)
            for (int n = -10; n <= 10; n++)
                for (size_t j = 0; j < nw; j++)
                    diff += st_moving_force(m[0], k, n, j) !=
                            st_moving_force(m[1], k, n, j);
        st_test_true(diff == 0, "plate bed, quasi-stationary, 0-300 Hz: the "
                     "forces of 1 and 2 threads bit-identical (%zu differ)",
                     diff);
    }
    st_moving_free(m[0]);
    st_moving_free(m[1]);
    st_track_free(t);
}

int main(void)
{
    size_t S = 168;
    scratch s = {malloc(S * S * sizeof *s.H0), malloc(S * S * sizeof *s.A),
                 malloc(S * sizeof *s.xz), malloc(S * sizeof *s.x),
                 malloc(S * sizeof *s.piv)};
    if (!s.H0 || !s.A || !s.xz || !s.x || !s.piv) {
        st_test_true(0, "out of memory");
        return st_test_summary();
    }
    built_systems(&s);
    real_systems("reference case (plate)", 0.0, &s);
    real_systems("damping mat (25 MPa/m)", 25e6, &s);
    threads();
    free(s.H0), free(s.A), free(s.xz), free(s.x), free(s.piv);
    return st_test_summary();
}
