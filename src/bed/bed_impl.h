/* src/bed/bed_impl.h — internals of the track-bed module (src/bed).
 *
 * Each model engineer appends a section here; declarations are for the
 * files of src/bed and the tests, not for the public API. */
#ifndef BED_IMPL_H
#define BED_IMPL_H

#include <stddef.h>

#include "st_impl.h"

/* ------------------------------------------------ Mindlin plate (Ritz) */

/* Unknowns of the plate Ritz basis of degree p per direction: three fields
 * (w, θx, θy), each expanded in P_m(ξ) P_n(η), m, n = 0..p, with
 * ξ = 2x/L − 1 and η = 2y/W.  Unknown (f, m, n) has the index
 * f (p+1)² + m (p+1) + n, f = 0 (w), 1 (θx), 2 (θy).  Shear strains are
 * γx = w,x − θx, γy = w,y − θy; curvatures θx,x, θy,y, θx,y + θy,x. */
size_t st_plate_ritz_size(int p);

/* Stiffness K, mass M and translational mass M_w (all n × n, column-major,
 * n = st_plate_ritz_size(c->slab.basis_order)) of the free–free Mindlin
 * plate of case c: the composite section of st_section_eval, x in
 * [0, slab.length], y in [−W/2, W/2], W = slab.slab.width.  k_w (Pa/m) adds
 * a Winkler foundation on w to K (k_w/μ M_w); pass 0 for the free plate.
 * Any of K, M, Mw may be NULL.  Errors: ST_EINVAL (geometry, order),
 * ST_ENOMEM, and those of st_section_eval. */
int st_plate_ritz_matrices(const st_case *c, double k_w, double *K,
                           double *M, double *Mw, st_error *err);

/* Eigen solution of the plate Ritz problem, modes sorted by ω². */
typedef struct {
    int p;            /* Legendre degree per direction */
    double length;    /* m, L */
    double width;     /* m, W */
    size_t n;         /* unknowns, st_plate_ritz_size(p) */
    size_t n_modes;
    double *omega2;   /* rad²/s², tiny negative rounding clamped to 0 */
    double *coef;     /* n × n_modes, column-major, cᵀ M c = 1 */
    int *sym;         /* symmetry class: bit 0 odd about x = L/2,
                       * bit 1 odd about y = 0 (of w) */
} st_plate_ritz;

/* The most free–free modes of one body (slab, or baseplate) a case may ask
 * for with slab.f_max: every receptance and coupled model carries them
 * all, so their number sets the cost (measured, load 12: `slab-modes` of
 * the beam bed 0.2 s for 16 modes (2500 Hz), 3.8 s for 365 (5e4 Hz), 24 s
 * for 728 (1e5 Hz); the plate at 1e5 Hz asked for 1830 of its basis's 1875
 * and took 73 s).  Refused before the modes are sampled (plate) or their
 * roots sought (beam); the defaults ask for 99 (plate) and 16 (beam). */
#define ST_BED_MAX_MODES 500

/* Solve K c = ω² M c (K with the Winkler term k_w, Pa/m), in four decoupled
 * blocks by the symmetries about x = L/2 and y = 0, and keep the modes with
 * ω² <= omega2_max (INFINITY keeps the whole basis).  Free with
 * st_plate_ritz_free.  Errors: as st_plate_ritz_matrices, ST_ESING if the
 * eigensolver fails. */
int st_plate_ritz_solve(const st_case *c, double k_w, double omega2_max,
                        st_plate_ritz **out, st_error *err);
void st_plate_ritz_free(st_plate_ritz *r);

/* st_plate_ritz_solve with a choice of solver: ST_PLATE_SOLVE_FAST (what
 * st_plate_ritz_solve does: with the Legendre basis's diagonal mass, dsyevr
 * of D^{-1/2} K D^{-1/2}; dsygvx otherwise), ST_PLATE_SOLVE_VALUES (the
 * same ω², coef NULL: no shapes), ST_PLATE_SOLVE_GENERAL (dsygvx on the
 * pencil whatever the mass: the reference the tests compare with). */
enum { ST_PLATE_SOLVE_FAST, ST_PLATE_SOLVE_VALUES, ST_PLATE_SOLVE_GENERAL };
int st_plate_ritz_solve_how(const st_case *c, double k_w, double omega2_max,
                            int how, st_plate_ritz **out, st_error *err);

/* plate_memo.c: one parked st_plate_ritz_solve(c, k_w, omega2_max)
 * solution, so that the basis check's solve of basis order p is the bed
 * build's too.  park takes ownership of r (and frees what was parked);
 * take returns the parked solution if it was solved from the same inputs
 * (c->slab, k_w, omega2_max) and empties the memo, else NULL.  Both are
 * thread-safe. */
void st_plate_memo_park(const st_case *c, double k_w, double omega2_max,
                        st_plate_ritz *r);
st_plate_ritz *st_plate_memo_take(const st_case *c, double k_w,
                                  double omega2_max);

/* Legendre values P_0..P_p at ξ (|ξ| <= 1) into P[p+1]; GSL status. */
int st_plate_legendre(int p, double xi, double *P);

/* w (m) of coefficient vector coef (n unknowns) at (x, y). */
double st_plate_ritz_w(const st_plate_ritz *r, const double *coef, double x,
                       double y);

/* Sampling of the free–free plate modes (src/bed/plate_labels.c): shapes
 * at the fastener nodes, the grid, peaks and labels of the modes of r, into
 * m (allocated for r->n_modes modes).  Errors: ST_ENOMEM, ST_EINVAL. */
int st_plate_sample(const st_case *c, const st_plate_ritz *r,
                    st_bed_modes *m, st_error *err);

/* ------------------------------------ Timoshenko beam, exact (beam_modes.c)
 *
 * The unit as a uniform Timoshenko beam: per beam, not per width.  x is
 * measured from the slab start, 0 <= x <= length. */
typedef struct {
    double ei;      /* N m², EI = bending_ei · W */
    double kga;     /* N, κGA = shear_gh · W */
    double rho_a;   /* kg/m, ρA = μ W */
    double rho_i;   /* kg m, ρI = rot_inertia · W */
    double length;  /* m */
    double k_found; /* N/m², Winkler foundation on w per length (k_g W); 0 free */
} st_beam;

/* Families of beam modes: the rigid pair and the flexible modes even
 * (w symmetric about the centre) or odd. */
enum { ST_BEAM_BOUNCE, ST_BEAM_PITCH, ST_BEAM_EVEN, ST_BEAM_ODD };

/* One analytic mode: w, ψ are the combination c of the two basis columns
 * of the roots lam (see beam_modes.c), scaled by e^{-sigma}. */
typedef struct {
    double omega;          /* rad/s */
    int family;            /* ST_BEAM_* */
    double complex lam[2]; /* roots λ of the dispersion relation at omega */
    double complex c[2];   /* coefficients, mass normalisation included */
    double sigma[2];       /* scale exponents of the two columns */
} st_beam_mode;

/* The beam of a case (composite section, width slab.slab.width), free. */
int st_beam_from_case(const st_case *c, st_beam *b, st_error *err);

/* The real frequency function of family ST_BEAM_EVEN or ST_BEAM_ODD at
 * omega (rad/s): zero at the natural frequencies (on the foundation
 * k_found if set; the supported bounce ω² = k_found/ρA is not among its
 * roots).  Continuous in omega, arbitrary scale. */
double st_beam_char(const st_beam *b, int family, double omega);

/* Every root 0 < ω <= omega_max of both families, ascending, into malloc'd
 * arrays *omega and *family (ST_BEAM_EVEN/ODD) of *n entries; the caller
 * frees them.  Errors: ST_EINVAL, ST_ENOMEM, ST_ENAN, ST_ENOCONV. */
int st_beam_roots(const st_beam *b, double omega_max, double **omega,
                  int **family, size_t *n, st_error *err);

/* The number of free–free modes of b up to omega_max estimated from the
 * two Timoshenko branches, k L/π each, plus the rigid pair:
 *     k⁴ − ω²(a + b) k² − c ω² + a b ω⁴ = 0,
 *     a = ρI/EI, b = ρA/κGA, c = ρA/EI (docs/TRACK_BED.md). */
double st_beam_mode_count(const st_beam *b, double omega_max);

/* The free–free modes (b->k_found must be 0) up to omega_max: bounce,
 * pitch, then the flexible modes ascending, mass-normalised
 * (∫ρA w² + ρI ψ² dx = 1), flexible modes with w(0) > 0.  *modes is
 * malloc'd (caller frees).  Errors: as st_beam_roots. */
int st_beam_modes(const st_beam *b, double omega_max, st_beam_mode **modes,
                  size_t *n, st_error *err);

/* w (m) and ψ (rad) of mode m at x (from the slab start). */
void st_beam_mode_eval(const st_beam *b, const st_beam_mode *m, double x,
                       double *w, double *psi);

/* ------------------------------------------ shapes at points (bed_points.c)
 *
 * Extra points (x from the slab start, y across) ride at the end of a
 * set's sampling grid: st_bed_support carries them over exactly like the
 * grid.  The generators below are st_bed_plate_free_modes / st_bed_beam_free_modes
 * with n_pts points xy[2k], xy[2k+1] appended (the beam ignores y). */
int st_bed_grid_extend(st_bed_modes *m, const double *xy, size_t n_pts,
                       st_error *err);
int st_bed_plate_free_modes_at(const st_case *c, const double *xy, size_t n_pts,
                         st_bed_modes **out, st_error *err);
int st_bed_beam_free_at(const st_case *c, const double *xy, size_t n_pts,
                        st_bed_modes **out, st_error *err);
/* A modes file's shapes at the points: bilinear in the node lattice. */
int st_bed_file_points(const st_case *c, const double *xy, size_t n_pts,
                       st_bed_modes *m, st_error *err);

/* ------------------------------- the baseplate on its foundation (foundation.c)
 *
 * What a free–free slab set carries when the case has a [foundation]: the
 * baseplate's free–free modes ψ_j (mass-normalised) and the integrals that
 * couple them to the slab's modes φ_i through the isolating layer, whose
 * area A_s is the slab's plan (x in [0, L], |y| <= W_s/2):
 *     csb = ∫_{A_s} φ_i ψ_j dA  (ns × nb, per unit modal mass of φ_i),
 *     cbb = ∫_{A_s} ψ_i ψ_j dA,   cf = ∫_{A_b} ψ_i ψ_j dA (= Ψᵀ M_w Ψ / μ_b),
 * and the foundation k_f (1 + i η_f) under the whole baseplate A_b. */
struct st_bed_base {
    double k_f, eta_f;  /* Pa/m, - */
    size_t ns, nb;      /* slab modes of the set it belongs to, baseplate modes */
    double *omega2;     /* nb, free–free baseplate ω² */
    double *csb;        /* ns × nb */
    double *cbb;        /* nb × nb */
    double *cf;         /* nb × nb */
    char (*label)[32];  /* nb baseplate labels */
    size_t n_grid;      /* baseplate sampling points: its grid, then extra points */
    double *grid_xy;    /* 2 × n_grid */
    double *grid_shape; /* n_grid × nb */
};
typedef struct st_bed_base st_bed_base;

void st_bed_base_free(st_bed_base *b);
st_bed_base *st_bed_base_copy(const st_bed_base *b);

/* The free–free slab modes of a case with a [foundation] (plate or beam),
 * with n_pts slab points on the grid and the baseplate (with n_bpts
 * baseplate points on its grid) attached as m->base. */
int st_bed_free_on_foundation(const st_case *c, const double *xy,
                              size_t n_pts, const double *bxy, size_t n_bpts,
                              st_bed_modes **out, st_error *err);

/* The case of the baseplate itself: one homogeneous layer of [slab]
 * baseplate_* (as two bonded halves, which st_section_eval takes exactly),
 * width baseplate_width, same length, model, basis and f_max as the slab. */
void st_bed_baseplate_case(const st_case *c, st_case *b);

#endif /* BED_IMPL_H */
