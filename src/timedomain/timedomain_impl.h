/* src/timedomain/timedomain_impl.h — internals of the time-domain solver:
 * the finite model of the sliding window (td_model.c) and its stepping
 * (td_run.c). */
#ifndef ST_TIMEDOMAIN_IMPL_H
#define ST_TIMEDOMAIN_IMPL_H

#include "slabtrack_timedomain.h"
#include "st_impl.h"

/* The window: n_units identical blocks of B equations, then the rail end
 * node (2 equations).  Block u holds the rail nodes from fastener 0 of unit
 * u up to (not including) fastener 0 of unit u+1, with the unit's bed
 * modes inserted after the node of fastener nf/2, so that the band is about
 * half a unit wide.  Symmetric band matrices are stored full-band:
 * (i,j) at b[(kl + i − j) + j (2kl + 1)]. */
typedef struct {
    int nf, n_units, n_el;
    size_t nodes;        /* rail nodes per block */
    size_t n_modes;      /* symmetric bed modes kept */
    size_t block;        /* B = 2 nodes + n_modes */
    size_t n;            /* equations: n_units B + 2 */
    size_t kl;           /* band half-width */
    double lu;           /* m, period */
    double *xn;          /* nodes + 1 positions from fastener 0 of a block */
    size_t *dof;         /* nodes + 1: first equation of the node in a block */
    size_t q0;           /* offset of the modal equations in a block */
    int *fnode;          /* nf: node index of fastener j */
    double *phi;         /* nf × n_modes: left-rail shape at fastener j */
    double *mm, *mk, *mc;/* per mode: mass, stiffness, damping (symmetric half) */
    double ei, kga, ra, ri, beta; /* rail section, stiffness-prop. damping */
    double kp, cp;       /* fastener, hysteretic part made viscous */
    double *K, *M, *C;   /* full-band symmetric matrices, (2kl+1) × n */
    double *Cr;          /* C without the pads' c_p (rail, bed, ends) */
} td_model;

/* Build the window model of case c with the supported bed (NULL: rigid). */
int td_model_build(const st_case *c, const st_bed_modes *bed,
                   const st_td_opts *o, td_model *m, st_error *err);
void td_model_free(td_model *m);

/* y += C_p x, the pads' damping c_p Σ (u_r − Σ φ q)² of every unit
 * (C = Cr + C_p): rank one a fastener, instead of its dense block on the
 * bed modes. */
void td_fastener_mv(const td_model *m, const double *x, double *y);

/* y = A x for a full-band matrix of the model's size. */
void td_band_mv(const td_model *m, const double *A, const double *x,
                double *y);

/* td_solve.c: s_k K + s_c C + s_m M factored once (the interior rail DOFs
 * condensed, both parts Cholesky band), solved in place every step. */
typedef struct {
    size_t n, ni, nr;     /* equations, interior rail DOFs (I), retained (R) */
    size_t *ii, *ir;      /* their equations, ascending */
    size_t kdi, kdr;      /* band half-widths of A_II and of S */
    double *lii, *ls;     /* Cholesky factors, LAPACK lower band storage */
    size_t nblk, *bs, *bo;/* A_II's diagonal blocks: starts (nblk + 1), */
    double *binv;         /*   offsets of their dense inverses in binv */
    size_t *rp, *rc;      /* A_RI: sparse rows of R, columns indexed in I */
    double *rv;
    size_t *ip, *ic;      /* A_IR: sparse rows of I, columns indexed in R */
    double *iv;
    double *xi, *xr;      /* scratch */
} td_solver;

int td_solver_build(const td_model *m, double sk, double sc, double sm,
                    td_solver *s, st_error *err);
void td_solver_solve(const td_solver *s, double *x);
void td_solver_free(td_solver *s);

/* Sparse rows of two full-band matrices of the model (union of nonzeros). */
typedef struct {
    size_t n, *p, *c;
    double *v1, *v2;
} td_csr;

int td_csr_build(const td_model *m, const double *A1, const double *A2,
                 td_csr *a);
/* y = A1 x1 + A2 x2 */
void td_csr_mv2(const td_csr *a, const double *x1, const double *x2,
                double *y);
void td_csr_free(td_csr *a);

/* Interpolation of the rail deflection at xi in [0, len] of an element:
 * w = Σ N_k u_k over (w0, ψ0, w1, ψ1), the element's own static shape
 * functions, so that load and contact displacement are work-consistent. */
void td_shape(double len, double phi_s, double xi, double N[4]);

#endif /* ST_TIMEDOMAIN_IMPL_H */
