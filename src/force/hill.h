/* src/force/hill.h — the Hill systems' linear solve (hill.c): one system
 * of S = nw nh unknowns (nh harmonics of nw wheels, harmonic-major) and
 * one right-hand side per output frequency of the moving formulation
 * (moving.c assembles it).  docs/MOVING.md, "Session 9: the Hill systems
 * by GMRES". */
#ifndef ST_FORCE_HILL_H
#define ST_FORCE_HILL_H

#include <complex.h>
#include <stddef.h>

#include <lapacke.h>

#include "slabtrack.h"

/* Krylov steps before the iteration gives up and the mixed LU solves
 * (docs/MOVING.md: the iteration counts it was chosen from). */
#define ST_HILL_ITER_MAX 30

/* Per-thread buffers of the Hill solves. */
typedef struct {
    size_t nw, nh, S;
    size_t p;                  /* the preconditioner's harmonic period */
    int kmax;                  /* Krylov basis size (≥ the cap used) */
    double complex *H;         /* S × S, column-major, the caller's */
    double complex *rhs, *r;
    /* GMRES: the preconditioner's LU (one per class of harmonics
     * n ≡ r mod p) and its scratch, the basis (S × (kmax+1)), the rotated Hessenberg
     * ((kmax+1) × kmax), rotations, work */
    double complex *dlu, *V, *R, *g, *sn, *w, *w2, *hc;
    double *cs;
    int *dpiv;
    /* the mixed LU */
    float complex *Hs, *rs;
    int *piv;
} st_hill_ws;

/* How one solve went: Krylov steps taken, and the path that answered. */
typedef enum { ST_HILL_GMRES, ST_HILL_MIXED, ST_HILL_ZGESV } st_hill_path;
typedef struct {
    int iterations;
    st_hill_path path;
} st_hill_info;

/* period: the harmonic distance of the strongest coupling, the fastener
 * family's L_u/d (0 or ≥ nh: none, the diagonal blocks alone). */
int st_hill_ws_alloc(st_hill_ws *h, size_t nw, size_t nh, size_t period,
                     st_error *err);
void st_hill_ws_free(st_hill_ws *h);

/* Solve h->H x = h->rhs to the backward error of a double solve,
 *     ‖b − H x‖ ≤ √S ε ‖H‖ ‖x‖   (max norm of |re| + |im|; anrm = ‖H‖),
 * the test of LAPACK's zcgesv: by GMRES (right-preconditioned by the
 * exact solve of the couplings between harmonics p apart: the blocks
 * (n, n') with n ≡ n' mod p) in at most max_iter steps
 * (0: straight to the LU), else by the single-precision LU refined in
 * double (st_hill_mixed) and then zgesv.  H is intact unless zgesv ran.
 * 0 or the LAPACK info of zgesv; info (may be NULL) says how. */
lapack_int st_hill_solve(st_hill_ws *h, double anrm, int max_iter,
                         double complex *x, st_hill_info *info);

/* The path before GMRES: cgetrf/cgetrs refined in double to the same
 * test, zgesv when the refinement stalls (*used_zgesv set then). */
lapack_int st_hill_mixed(st_hill_ws *h, double anrm, double complex *x,
                         int *used_zgesv);

/* moving.c: how st_moving_solve's Hill systems went (the reference path
 * counts none): systems solved, Krylov steps in all, and the systems
 * that fell back to the LU (and of those, to zgesv). */
typedef struct {
    long systems, iterations, fallback, zgesv;
} st_hill_stats;
void st_moving_hill_stats(const st_moving *m, st_hill_stats *s);

/* moving.c: the Hill system of the output frequency k of m into h->H
 * (h allocated for m's wheels and 2N + 1 harmonics), as st_moving_solve
 * solved it. */
int st_moving_hill_matrix(const st_moving *m, size_t k, st_hill_ws *h,
                          st_error *err);

#endif
