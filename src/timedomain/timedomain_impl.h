/* src/timedomain/timedomain_impl.h — internals of the time-domain solver:
 * the finite model of the sliding window (td_model.c) and its stepping
 * (td_run.c). */
#ifndef ST_TIMEDOMAIN_IMPL_H
#define ST_TIMEDOMAIN_IMPL_H

#include "slabtrack_timedomain.h"
#include "st_impl.h"

#include <fftw3.h>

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
    size_t *kept;        /* n_modes: their indices in the bed's mode set */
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

/* td_fixed.c: the fixed-point recorder.  Every window block is a slot
 * holding the record of its unit since it entered the window at the
 * front; when the unit leaves at the back, a whole record (the unit entered
 * after the run-in) becomes one passage: its ESDs, and its time histories
 * for the first n_histories passages. */
typedef struct {
    size_t n_at, cap, nfft, max_pass, max_hist;
    int *slab;        /* n_at: 1 slab point, 0 rail point */
    size_t *elem;     /* rail points: element in the block */
    double *shp;      /* rail points: 4 shape functions; */
    double *psi;      /* slab points: n_at × n_modes, kept modes' shapes */
    double *xp;       /* n_at: position in the block (m) */
    double *buf;      /* n_units slots × n_at × 3 × cap */
    size_t *len, *lead; /* samples in each slot, lead wheel's sample */
    int *whole;
    double *x;
    fftw_complex *X;
    fftw_plan plan;
} td_fixed;

/* Points of o (checked by the caller), the shapes of the bed's modes at
 * the slab points (bed_shape[k + i n_slab] for the k-th slab point, mode i
 * of the bed, NULL without slab points), room for the passages of ns
 * steps in res. */
int td_fixed_alloc(const td_model *m, const st_case *c, const st_td_opts *o,
                   const double *bed_shape, size_t ns, double speed,
                   st_td_result *res, td_fixed *f, st_error *err);
void td_fixed_free(td_fixed *f);
/* Append the current state to every slot; lead_block and x_lead say
 * where the leading wheel is (for the passage's time origin). */
void td_fixed_step(const td_model *m, const double *u, const double *v,
                   const double *a, size_t lead_block, double x_lead,
                   td_fixed *f);
/* The unit in block 0 leaves (a passage if whole), slots move back, the
 * entering unit is whole if entered_after_run_in. */
void td_fixed_shift(const td_model *m, double dt, int entered_after_run_in,
                    td_fixed *f, st_td_result *res);

#endif /* ST_TIMEDOMAIN_IMPL_H */
