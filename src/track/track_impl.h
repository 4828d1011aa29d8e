/* src/track/track_impl.h — internals of the periodic-track solver, and the
 * functions beyond the public API that force/, power/ and response/ use.
 *
 * Glossary: R = rails in a line model (1 after the symmetric/antisymmetric
 * split of a mirror-symmetric track bed, 2 otherwise); nf = fasteners per
 * unit; a "node" is a rail cross-section carrying (w, ψ) per rail, so
 * 2R DOFs, ordered (w_L, ψ_L, w_R, ψ_R).  The cell runs from fastener 0 of a
 * unit (its left boundary node) to fastener 0 of the next unit (right
 * boundary), length L_u; it owns the fasteners and track bed of its unit. */
#ifndef ST_TRACK_IMPL_H
#define ST_TRACK_IMPL_H

#include "st_impl.h"

/* How the track bed couples the rails in one line model. */
typedef enum {
    LINE_SYM,  /* R = 1, H_LL + H_LR: both rails loaded alike */
    LINE_ANTI, /* R = 1, H_LL − H_LR: rails loaded in opposition */
    LINE_FULL  /* R = 2, the whole 2nf × 2nf compliance */
} line_kind;


struct st_track {
    st_case c;
    st_bed_modes *bed;   /* supported modes, NULL for the rigid model */
    int mirror;          /* 1: every mode is symmetric or antisymmetric */
    int nf;              /* fasteners per unit */
    double period;       /* L_u */
    double x0;           /* cell start = position of fastener 0 in a unit */
    double seg_max;      /* longest rail segment (m) */
    size_t n_base;       /* base nodes of a cell, both boundaries included */
    double *base_s;      /* their positions from the cell start, ascending */
    int *base_fastener;  /* fastener index at a base node, or -1 */
};

/* Per-frequency data of one line model: everything that does not depend on
 * the load and response points. */
typedef struct {
    int R, nd;                 /* rails, DOFs per node (2R) */
    double complex *kfs;       /* (R nf)², fastener + bed stiffness at rail w */
    double complex *A, *B, *C; /* cell condensed on its boundaries, nd × nd */
    double complex *zl, *zr;   /* semi-infinite chains to the left / right */
    double complex *P, *Q;     /* boundary-to-boundary propagators → / ← */
    int nt;                    /* DOFs of the base cell */
    double complex *lu;        /* LU of the base cell's interior D_II (ni × ni) */
    double complex sz[64];     /* LU of S + blockdiag(Z_L, Z_R), 2nd × 2nd */
    int pz[8];
    double complex *rb;        /* scratch, 2nd × nt */
    double complex *G;         /* its inverse (nt × nt), when have_G */
    int have_G;
    int *piv;
    double complex *X;         /* interior operator: u_I = −X u_B, ni × 2nd */
} line_state;

/* A load or response point inside the base segment [a, b] = nodes
 * (seg, seg+1) of its cell, or on base node `node`. */
typedef struct {
    long cell;
    double s;
    int seg, node;
    int rail;            /* 1 for the right rail */
    double complex T[8]; /* 2×4: point (w, ψ) per end (w_a, ψ_a, w_b, ψ_b) */
    double complex G[4]; /* 2×2: point displacement per point load, ends clamped */
} point_op;

/* Shape functions of a point at d1 from its segment's start, d2 from its
 * end, at the current frequency. */
typedef struct {
    double d1, d2;
    double complex T[8], G[4];
    double complex K1[16], K2[16]; /* the two parts' exact stiffnesses */
} shape_cache;

struct st_rec_ws {
    double prep_f;           /* frequency the segments/lines are set up for */
    const struct st_track *prep_t; /* ... and the track */
    int prep_lines;          /* lines set up at prep_f (bit 0 sym/full, 1 anti) */
    shape_cache *cache;
    size_t n_cache, cap_cache;
    size_t max_points;
    int nf;
    line_state line[2];      /* [0]: sym or full, [1]: anti */
    size_t n_base_seg;
    double complex *kseg;    /* 16 × segments of the base cell */
    /* scratch for cell assembly and dense solves */
    size_t cap_dof;
    double complex *mat, *rhs, *tmp, *sm1, *sm2, *sm3;
    int *ipiv;
    double *node_s;
    int *node_f;
    point_op *pts;           /* operators of the force and response points */
    double complex *u;       /* loaded-cell solutions, cap_dof per force */
    st_point *last_pts;      /* the forces whose solutions u holds */
    size_t n_last;           /* how many (0: none valid) */
    double complex *anti;    /* responses of the antisymmetric line */
    size_t n_anti;
};

/* cell.c: node layout, assembly and condensation of one cell. */
int st_cell_assemble(const struct st_track *t, double omega, int R,
                     const double complex *kfs, const double *s,
                     const int *fast, size_t n_nodes,
                     const double complex *kseg_base, double complex *D,
                     st_error *err);

/* bed_stiffness.c: fastener + track bed at the rail nodes of one unit. */
int st_bed_rail_stiffness(const struct st_track *t, double omega,
                          line_kind kind, double complex *kfs,
                          double complex *scratch, int *ipiv, st_error *err);

/* receptance_eval.c: the per-frequency steps, shared with power_flow.c */
typedef struct {
    int n;
    int dof[8];
    double complex c[8];
    const double complex *u; /* its dense solution, or NULL: use G */
} sparse_load;

int st_rec_begin(const struct st_track *t, double f_hz, size_t n_force,
                 size_t n_resp, struct st_rec_ws *ws, st_error *err);
int st_rec_prepare_points(const struct st_track *t, double omega,
                          const st_point *force, size_t n_force,
                          const st_point *resp, size_t n_resp,
                          struct st_rec_ws *ws, st_error *err);
int st_rec_prepare_lines(const struct st_track *t, double omega,
                         st_loading loading, struct st_rec_ws *ws,
                         st_error *err);
void st_rec_force_load(const line_state *ls, st_loading loading,
                       const point_op *p, sparse_load *L);
double complex st_rec_u_dof(const line_state *ls, const sparse_load *L,
                            int dof);
int st_rec_ensure_G(line_state *ls, st_error *err);
int st_rec_solve_load(line_state *ls, sparse_load *L, double complex *buf,
                      st_error *err);
void st_rec_far_boundary(const line_state *ls, const double complex *ub0,
                         long hops, int rightwards, double complex *ub);
/* The exact stiffnesses of the parts [a, s] (K1) and [s, b] (K2) of the
 * base segment that point p (not on a node) splits, at the frequency ws is
 * set up for: the ones st_rec_prepare_points computed, or computed here. */
int st_rec_split_segment(const struct st_track *t, double omega,
                         const point_op *p, const struct st_rec_ws *ws,
                         double complex *K1, double complex *K2,
                         st_error *err);

/* bed_stiffness.c */
void st_fastener_port(const st_fastener_params *f, double omega,
                      double complex *a, double complex *b, double complex *c);

/* periodic.c */
int st_cell_condense(struct st_rec_ws *ws, int nt, int nd, double complex *S,
                     double omega, st_error *err);
int st_line_prepare(const struct st_track *t, double omega, line_kind kind,
                    struct st_rec_ws *ws, line_state *ls, st_error *err);

/* ------------------------------ used by force/, power/ and response/ */

/* track/wave_load.c: p(x) = e^{iκx} u(x) of st_wave_load_response
 * for uniform κ_q = k0 + q dk (p[i + q n_resp]); scratch: at least
 * st_wave_load_scratch(t, n_resp, n_kappa) complex values. */
size_t st_wave_load_scratch(const st_track *t, size_t n_resp, size_t n_kappa);
int st_wave_load_periodic(const st_track *t, double f_hz, double k0,
                          double dk, size_t n_kappa, const st_point *resp,
                          size_t n_resp, st_rec_ws *ws, double complex *p,
                          double complex *scratch, st_error *err);

/* track/receptance_eval.c: n_fans fans, each one force force[g]
 * and its n_resp responses resp[g n_resp + i]: alpha[g n_resp + i] is the
 * deflection at resp[g n_resp + i] per unit force at force[g] (loading as
 * st_receptance_eval).  Workspace: st_rec_ws_alloc_groups(t, n_resp,
 * n_fans) or larger.  The moving formulation's receptance harmonics need
 * one fan per position over the period (one force, the wheel
 * separations), where square groups would repeat every pair. */
int st_receptance_eval_fans(const st_track *t, double f_hz,
                            st_loading loading, const st_point *force,
                            const st_point *resp, size_t n_resp,
                            size_t n_fans, st_rec_ws *ws,
                            double complex *alpha, st_error *err);

/* track/bed_form.c: Re Σ f_s* iω u_s of a cell = Re(u_rᴴ M u_r)
 * for the rail deflections u_r at its fasteners (rail-major, *n values;
 * M is *n × *n with *n = R nf ≤ 2 nf: the caller gives (2 nf)² entries,
 * nf = t->nf), symmetric loading, one rail side.  No
 * cap of its own: its scratch is the workspace's (sm1, sm2). */
int st_track_bed_form(const st_track *t, double f_hz, st_rec_ws *ws,
                      double complex *M, int *n, st_error *err);

#endif /* ST_TRACK_IMPL_H */
