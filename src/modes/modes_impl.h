/* src/modes/modes_impl.h — the coupled-mode eigen
 * analysis of MODEL.md §8 (docs/MODES.md): a finite wheel–rail–track-bed
 * model, its undamped and damped modes, energy fractions and labels.
 *
 * Glossary: "unit" = slab unit; "node" = rail FE node (w, ψ); a bed DOF is
 * the modal coordinate q of one supported track-bed mode of one unit; R =
 * rails in the model (1: both rails folded into one under symmetric
 * loading, 2: both rails, one wheel each).  Matrices are n × n, dense,
 * column-major; DOF k belongs to part[k] (wheel, rail + baseplate, bed). */
#ifndef ST_MODES_IMPL_H
#define ST_MODES_IMPL_H

#include <complex.h>
#include <stddef.h>

#include "st_impl.h"
#include "slabtrack_modal.h"

#include "../rail/rail_impl.h" /* st_timo_element, st_timo_pinned_freq */

/* --------------------------------------- the finite model (coupled_model.c) */

typedef enum { ST_CM_WHEEL = 0, ST_CM_RAIL = 1, ST_CM_BED = 2 } st_cm_part;

/* The model (st_cmodel of slabtrack_modal.h). */
struct st_cmodel {
    size_t n;          /* DOFs */
    int R;             /* rails modelled (1 folded symmetric, 2 both) */
    double *M, *K;     /* mass, elastic stiffness */
    double *C;         /* viscous damping */
    double *Kh;        /* hysteretic stiffness (imaginary part of K*) */
    unsigned char *part; /* st_cm_part of each DOF */
    /* rail */
    size_t n_nodes;    /* FE nodes per rail */
    double *node_x;    /* m, global x of each node (unit u starts at u L_u) */
    int has_rail;      /* 0 if the rail is clamped (no rail DOFs) */
    long *rail_dof;    /* w DOF of node k on rail r at [r n_nodes + k] */
    long *psi_dof;     /* ψ DOF of the same node, -1 at a sliding end */
    /* fasteners: node of fastener j of unit u at fast_node[u nf + j] */
    int nf, n_units;
    size_t *fast_node;
    /* wheels (0 or R): DOF and contact node */
    size_t n_wheels;
    size_t wheel_dof[2];
    size_t contact_node;
    double wheel_x;    /* m, global x of the contact */
    double k_contact;  /* N/m, linear contact spring */
    double p0;         /* N, static wheel load */
    /* track bed: n_bed kept modes per unit, DOF of kept mode i of unit u at
     * bed_dof0 + u n_bed + i, bed_mode[i] = index in bed */
    const st_bed_modes *bed; /* supported modes (caller's, not owned) */
    size_t n_bed, bed_dof0;
    size_t *bed_mode;
    double bed_scale;  /* 1/2 when folded (half the bed per rail), else 1 */
    double f_pp;       /* Hz, pinned–pinned frequency of the rail (span d) */
    double d;          /* m, fastener spacing */
    long *idx;         /* assembly scratch, n_bed + 2 entries */
    double *coef;
    struct st_eig_cache *eig; /* the reduction kept across solves, or NULL
                               * (st_cmodel_keep_reduction) */
    struct st_lanczos *lz;    /* undamped solves by block Lanczos, or NULL
                               * (st_cmodel_use_lanczos) */
};

/* Keep the eigen solver's reduction of the model's leading block (rail,
 * baseplates, fasteners: what a new isolating layer leaves alone) from
 * one st_modes_solve to the next, for a model re-bedded per design
 * (st_cmodel_set_bed).  The results are those without it, bit for bit.
 * A model that keeps it must not be solved by two threads at once. */
int st_cmodel_keep_reduction(st_cmodel *m, st_error *err);

/* Solve the undamped modes of st_modes_solve by shift-invert block
 * Lanczos (lanczos.c; the dense solver whenever it is not verified), its
 * rail-block factors kept from one solve to the next, for a model
 * re-bedded per design.  Agrees with the dense solver to rounding, not bit
 * for bit.  One thread at a time. */
int st_cmodel_use_lanczos(st_cmodel *m, st_error *err);

/* Bed deflection (complex, m) under fastener j of unit u on rail r for the
 * DOF vector x of model m. */
double complex st_cmodel_bed_w(const st_cmodel *m, const double complex *x,
                               int u, int j, int r);

/* -------------------------------------------------- eigen solvers (eigen.c) */

/* Undamped modes of K x = ω² M x (n × n symmetric, M positive definite):
 * the modes with ω² <= omega2_max, ascending, M-orthonormal.  w2 and X
 * (n × n_max, may be NULL for eigenvalues only) are the caller's, of n
 * entries / columns; *m_out = modes found.  M and K are not modified.
 * dpotrf + dsygst + dsyevr + dtrtrs (eigen.c).  Errors: ST_ENOMEM, ST_ESING (not positive definite or
 * no convergence). */
int st_eig_undamped(size_t n, const double *M, const double *K,
                    double omega2_max, double *w2, double *X, size_t *m_out,
                    st_error *err);

/* The first DOF nc of the diagonal-mass tail [nc, n) of M (n × n): rows
 * there hold their diagonal entry (> 0) only.  The model puts the bed's
 * modal coordinates and the wheel last. */
size_t st_eig_lumped_tail(size_t n, const double *M);

/* st_eig_undamped with a cache of the reduction's leading block (NULL:
 * none): when M's and K's leading blocks [0, nc) (nc: DOFs before the
 * diagonal-mass tail) equal those of the cache's last fill, their Cholesky
 * factor and reduced block are the cache's (no dpotrf, no dsygst); else
 * they are computed and kept.  The same results as without, bit for bit. */
typedef struct st_eig_cache st_eig_cache;
st_eig_cache *st_eig_cache_alloc(void);
void st_eig_cache_free(st_eig_cache *c);
size_t st_eig_cache_hits(const st_eig_cache *c); /* solves that reused it */
int st_eig_undamped_cached(size_t n, const double *M, const double *K,
                           double omega2_max, st_eig_cache *cache, double *w2,
                           double *X, size_t *m_out, st_error *err);

/* ----------------------- shift-invert block Lanczos (lanczos.c) */

/* The modes with ω² <= ω²_max of a model whose mass has a diagonal tail
 * (st_eig_lumped_tail) by shift-invert block Lanczos on the leading
 * block's kept factors and a Schur complement on the tail, proved
 * complete by Sylvester's inertia of K − ω²_max M and checked (residuals,
 * M-orthonormality); see lanczos.c.  Results agree with the dense solver
 * to rounding (docs/MODES.md), not bit for bit. */
#define ST_LANCZOS_MAX_BLOCK 16
#define ST_LANCZOS_SHIFT_RATIO 0.16 /* σ / ω²_max: (80 Hz / 200 Hz)² */
#define ST_LANCZOS_TOL 1e-12        /* Ritz residual / |θ| to converge */
#define ST_LANCZOS_BACKWARD 1e-12   /* backward error accepted */
#define ST_LANCZOS_RELATIVE 1e-8    /* |K x − λ M x| / (λ |M x|) accepted */
#define ST_LANCZOS_ORTH 1e-12       /* |XᵀMX − I| accepted */

typedef struct {
    size_t block;       /* p, vectors a block (> the slab units' count) */
    double shift_ratio; /* σ = shift_ratio ω²_max */
    size_t max_basis;   /* 0: 4 m + 6 p for the m modes the inertia counts */
    double tol;         /* convergence: ‖R y_last‖ <= tol |θ| */
    double check_backward, check_relative, check_orth; /* the checks */
} st_lanczos_opts;

typedef struct {
    size_t solves, fallbacks; /* calls, and calls not verified */
    size_t reused;      /* calls that reused the kept rail-block factors */
    size_t band;        /* half-bandwidth of the operator's band factor of
                         * the rail block, 0: its dense inverse is used */
    size_t m_inertia;   /* last call: modes below ω²_max by the inertia */
    size_t blocks, basis; /* last call: blocks run, basis size */
    double backward, relative, orth; /* last call's checks (when reached) */
    const char *why;    /* last call: why not verified, NULL if it was */
} st_lanczos_stats;

typedef struct st_lanczos st_lanczos;
void st_lanczos_opts_init(st_lanczos_opts *o);
st_lanczos *st_lanczos_alloc(const st_lanczos_opts *o); /* NULL: no memory */
void st_lanczos_free(st_lanczos *L);
const st_lanczos_stats *st_lanczos_get_stats(const st_lanczos *L);

/* 1 with the modes in w2 (ascending), X (n × m, M-orthonormal; both with
 * room for n) and *m_out when found and verified; 0 when not (why in the
 * stats): the caller solves densely.  L keeps the rail block's factors
 * for the next call (one thread at a time). */
int st_eig_lanczos(st_lanczos *L, size_t n, const double *M, const double *K,
                   double omega2_max, double *w2, double *X, size_t *m_out);

/* Damped modes in the basis of m undamped M-orthonormal modes (w2, X):
 * the first-order form of  ÿ + C̃ ẏ + Λ y = 0  with
 * C̃ = Xᵀ C X + (Xᵀ Kh X)_ij / √(ω_i ω_j) (hysteretic stiffness as the
 * equivalent viscous damping at the modes' frequencies), solved by
 * LAPACKE_dgeev on [0 I; −Λ −C̃].  Out: the n_out roots with Im λ > 0
 * (one of each conjugate pair), sorted by |λ|, in lambda; their modal
 * vectors y (m × n_out) in Y.  lambda and Y have room for m roots;
 * *n_real = overdamped (real) roots left out.  C or Kh may be NULL. */
int st_eig_damped(size_t n, size_t m, const double *X, const double *w2,
                  const double *C, const double *Kh, double complex *lambda,
                  double complex *Y, size_t *n_out, size_t *n_real,
                  st_error *err);

/* --------------------------------------------- the mode table (modes.c) */

/* Label thresholds (docs/MODES.md). */
#define ST_LABEL_E_WHEEL 0.05   /* wheel energy share of a P2/P1 mode */
#define ST_LABEL_E_BED_SPLIT 0.05 /* bed share that makes P2 split */
#define ST_LABEL_DOMINANT 0.5   /* share that names a bed or rail mode */
#define ST_LABEL_PP_NODES 0.5   /* rail rms at fasteners / rms overall */
#define ST_LABEL_PP_BAND 0.1    /* |f − f_pp| / f_pp for pinned–pinned */

/* ------------------------------- tracking and the band (mac_track.c) */

/* Weighted modal assurance criterion of two real vectors of n entries,
 *     MAC = (Σ w_k a_k b_k)² / (Σ w_k a_k²)(Σ w_k b_k²)   in [0, 1],
 * w = NULL for unit weights; 0 if either vector is zero. */
double st_mac(size_t n, const double *w, const double *a, const double *b);

/* Greedy best-match assignment of the na modes A (n × na) at one value to
 * the nb modes B (n × nb) at the next: all pairs with MAC >= mac_min are
 * taken in order of decreasing MAC (ties by index), each mode at most once.
 * match[j] = index into A of the mode B_j continues, or -1 (a new branch);
 * mac[j] = that MAC (NAN for -1).  scratch: na nb doubles and na nb
 * size_t pairs, the caller's (see st_mac_match_scratch).  Deterministic. */
size_t st_mac_match_scratch(size_t na, size_t nb);
void st_mac_match(size_t n, const double *w, const double *A, size_t na,
                  const double *B, size_t nb, double mac_min, long *match,
                  double *mac, void *scratch);

/* The ranges of values where index > threshold: runs of consecutive
 * points, each edge placed at the linear interpolation of the threshold
 * crossing between the two points either side (in log(value) when
 * log_spacing), or at the sweep end (open[.][0|1] = 1).  band and open
 * have room for (n + 1) / 2 ranges; returns their number. */
size_t st_cmap_bands(size_t n, const double *values, const double *index,
                     double threshold, int log_spacing, double (*band)[2],
                     int (*open)[2]);

#define ST_CMAP_F_MAX 200.0    /* Hz, default top of the tracked modes */
#define ST_CMAP_MAC_MIN 0.3    /* default MAC for a branch to continue */
#define ST_CMAP_THRESHOLD 0.5  /* default index threshold of the band */
#define ST_CMAP_CHUNK 16       /* values solved per parallel block */

#endif /* ST_MODES_IMPL_H */
