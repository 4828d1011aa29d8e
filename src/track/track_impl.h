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
#include "../rail/rail_impl.h" /* st_rail_wave */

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
    double *bed_fold[2]; /* nf × n_modes: the bed's shapes at the left
                          * rail's fasteners ± the right's (symmetric,
                          * antisymmetric line), mirror tracks only */
    size_t n_base;       /* base nodes of a cell, both boundaries included */
    double *base_s;      /* their positions from the cell start, ascending */
    int *base_fastener;  /* fastener index at a base node, or -1 */
    struct st_rail_memo *rail_memo; /* lent point shape functions, or NULL
                                     * (st_track_lend_rail_memo) */
};

/* The travelling-wave solve's kernels (wave_load.c, cell_interior.c's
 * solve_chunk) are built twice, for x86-64-v3 (AVX2 + FMA) and for the
 * baseline, and the loader picks the one the CPU runs (an ifunc): complex
 * products of order 4 are latency-bound in SSE2.  Results differ between
 * the two in the last bits only (FMA contraction). */
#if defined(__x86_64__) && defined(__linux__) && defined(__GNUC__) && \
    !defined(__clang__) /* clang 14 leaves an external clone undefined */
#define ST_HOT_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define ST_HOT_CLONES
#endif

/* cell_interior.c: the interior D_II of the base cell (boundaries clamped)
 * factorised by substructuring: each span's sub-nodes condensed on its two
 * end nodes, then the coarse matrix on the fastener nodes. */
#define ST_INTERIOR_CHUNK 32   /* right-hand sides solved at once */
#define ST_INTERIOR_SPAN_MAX 32 /* sub-node DOFs of a span, at most */
/* A span block (its clamped interior) whose reciprocal condition number is
 * below this, near the span's clamped–clamped resonance on a rail of
 * little damping, sends the frequency to the dense LU: the substructure's
 * rounding grows like 1/rcond. */
#define ST_INTERIOR_RCOND_MIN 1e-4
typedef struct {
    int ni, nd, m;             /* interior DOFs, DOFs a node, coarse f DOFs */
    int n_span, m_nodes;       /* spans; interior fastener nodes */
    int *span_a, *span_b;      /* a span's end nodes */
    int *span_src;             /* the span whose blocks it shares */
    size_t *span_off, *span_koff; /* its blocks in y/dend and in kinv */
    int *coarse;               /* per node: index among the interior
                                * fastener nodes, or −1 */
    double complex *kinv;      /* per span: K_s⁻¹ (s × s) */
    double complex *y;         /* per span: K_s⁻¹ D_se (s × 2nd) */
    double complex *dend;      /* per span: D_es (2nd × s) */
    double complex *kff;       /* LU of the coarse K_ff (m × m), or dense:
                                * of D_II (ni × ni) */
    int *pf;                   /* its pivots */
    int dense;                 /* 1: the dense LU of D_II */
    double complex *work;      /* nt × nt: the coarse matrix, then X_f */
    double complex *scr;       /* nt × ST_INTERIOR_CHUNK: solve scratch */
} cell_interior;

/* Storage for a cell of nt DOFs over n_nodes nodes (ST_OK or ST_ENOMEM). */
int st_interior_alloc(cell_interior *in, int nt, int n_nodes);
void st_interior_free(cell_interior *in);
/* Substructured factors of the interior of the assembled cell D (nt × nt
 * for R rails) and its condensed boundary stiffness S (2nd × 2nd);
 * leaves X_f in in->work for st_interior_x.  ST_ESING: a span block or the
 * coarse matrix is singular (use st_interior_dense). */
int st_interior_factor(cell_interior *in, const struct st_track *t, int R,
                       const double complex *D, double complex *S);
/* The interior operator X (ni × 2nd: u_I = −X u_B) after
 * st_interior_factor. */
void st_interior_x(const cell_interior *in, int n_nodes, double complex *X);
/* The dense LU of D_II instead (D packed in place, destroyed): the path
 * before the substructured one, and its fallback. */
int st_interior_dense(cell_interior *in, double complex *D, int nt, int nd);
/* x (ni × nrhs, leading dimension ld) ← D_II⁻¹ x. */
int st_interior_solve(const cell_interior *in, double complex *x, int ld,
                      int nrhs);

/* Per-frequency data of one line model: everything that does not depend on
 * the load and response points. */
typedef struct {
    int R, nd;                 /* rails, DOFs per node (2R) */
    double complex *kfs;       /* (R nf)², fastener + bed stiffness at rail w */
    double complex *A, *B, *C; /* cell condensed on its boundaries, nd × nd */
    double complex *zl, *zr;   /* semi-infinite chains to the left / right */
    double complex *P, *Q;     /* boundary-to-boundary propagators → / ← */
    int nt;                    /* DOFs of the base cell */
    cell_interior in;          /* the base cell's interior D_II, factorised */
    double complex sz[64];     /* LU of S + blockdiag(Z_L, Z_R), 2nd × 2nd */
    int pz[8];
    double complex *rb;        /* scratch, 2nd × nt */
    double complex *G;         /* its inverse (nt × nt), when have_G */
    int have_G;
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

/* receptance_eval.c: the point shape functions (shape_cache entries, the
 * two exact segments of a point inside a rail segment) kept by frequency
 * from track to track.  They depend on the rail and on where the point
 * lies in its segment (the key d1, d2) only, not on the fasteners or the
 * bed: a study of the isolating layer computes a wheel's split segments
 * once per thread instead of once per design.  An entry is what
 * point_prepare computes, so a track gives the same bits with or without
 * a memo.  A memo of another rail is emptied on first use.  Frequencies
 * not in f (exactly) are not kept.  One thread at a time. */
typedef struct st_rail_memo st_rail_memo;
st_rail_memo *st_rail_memo_alloc(const double *f, size_t nf, size_t per_f);
void st_rail_memo_free(st_rail_memo *m);
/* Entries kept over all frequencies. */
size_t st_rail_memo_entries(const st_rail_memo *m);
/* t's evaluations take and keep shape functions in m (NULL: none) until
 * t is freed; t is then used by one thread at a time. */
void st_track_lend_rail_memo(struct st_track *t, st_rail_memo *m);

struct st_rec_ws {
    double prep_f;           /* frequency the segments/lines are set up for */
    const struct st_track *prep_t; /* ... and the track */
    int prep_lines;          /* lines set up at prep_f (bit 0 sym/full, 1 anti) */
    shape_cache *cache;
    size_t n_cache, cap_cache;
    double *cache_key;       /* (d1, d2) of the entries, ascending in d1 */
    size_t *cache_ord;       /* ... and the entry each key belongs to */
    st_rail_wave wave;       /* the rail's wavenumbers at prep_f */
    shape_cache *memo_e;     /* the lent memo's entries at prep_f, or NULL */
    size_t *memo_n;          /* ... and their count */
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
    /* where the points of the last st_rec_prepare_points lie (their cell,
     * segment, node: pts minus T and G), kept across frequencies: a sweep
     * that asks for the same points at the next frequency only refreshes
     * their shape functions */
    st_point *geo_pt;        /* 2 max_points: the point each pts slot holds */
    int *geo_split;          /* ... its entry of cache (−1: on a node) */
    size_t geo_n[2];         /* slots held: forces, responses */
    const struct st_track *geo_t; /* the track they were located in */
    double geo_x0, geo_period;
    double *geo_base_s;      /* its base node positions (n_base_seg + 1) */
    double complex *u;       /* loaded-cell solutions, cap_dof per force */
    st_point *last_pts;      /* the forces whose solutions u holds */
    size_t n_last;           /* how many (0: none valid) */
    double complex *anti;    /* responses of the antisymmetric line */
    size_t n_anti;
    double *bedw;            /* (2 nf)(2 n_modes + 2 nf) doubles for the
                              * bed compliance (bed_stiffness.c) */
    int dense_cell;          /* 1: dense LU of the cell interior (the path
                              * before cell_interior.c; tests set it) */
};

/* cell.c: node layout, assembly and condensation of one cell. */
int st_cell_assemble(const struct st_track *t, double omega, int R,
                     const double complex *kfs, const double *s,
                     const int *fast, size_t n_nodes,
                     const double complex *kseg_base, double complex *D,
                     st_error *err);

/* bed_stiffness.c: fastener + track bed at the rail nodes of one unit
 * (the scratch is the workspace's mat, ipiv and bedw). */
int st_bed_rail_stiffness(const struct st_track *t, double omega,
                          line_kind kind, double complex *kfs,
                          struct st_rec_ws *ws, st_error *err);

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
/* The n loads L[0..n-1] at once, solutions in buf (n × nt; L[j].u set). */
int st_rec_solve_loads(line_state *ls, sparse_load *L, size_t n,
                       double complex *buf, st_error *err);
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
/* C (n × m) = A (n × k) B (k × m), column-major: for blocks of a few rows,
 * where a loop beats the BLAS call. */
void st_small_mm(int n, int m, int k, const double complex *A,
                 const double complex *B, double complex *C);
int st_cell_condense(const struct st_track *t, struct st_rec_ws *ws,
                     line_state *ls, double complex *S, double omega,
                     st_error *err);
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
