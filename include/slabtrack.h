/* include/slabtrack.h — the public C API of slabtrack.
 *
 * slabtrack computes, in the frequency domain, the dynamics of a ballastless
 * (slab) railway track: a Timoshenko rail on discrete fasteners over a chain
 * of identical slab units on an isolating layer, exactly for the infinite
 * periodic track.  The physics and its conventions are in docs/MODEL.md:
 * SI units, time dependence e^{+iωt}, displacement positive downwards,
 * receptance α = u/F in m/N with Im α ≤ 0 at a driving point.
 *
 * Conventions of this header:
 *  - every function that can fail returns an int status (ST_OK = 0, or one of
 *    the codes of ST_STATUS_LIST) and fills the caller's st_error;
 *  - the library never prints and never aborts, whatever GSL error handler
 *    the program has (GSL's default aborts): it checks GSL's preconditions
 *    and, around the GSL calls that can still fail (allocations, solvers),
 *    swaps in a silent handler and back.  GSL's handler is process-wide,
 *    so meanwhile the program's other threads' GSL errors are silent too
 *    (docs/LIBRARY.md);
 *  - X_alloc is paired with X_free, X_free(NULL) is a no-op;
 *  - matrices are flat, column-major (LAPACK layout), element (i,j) of an
 *    m-row matrix is a[i + j*m];
 *  - const objects may be shared between threads; a workspace may not;
 *  - complex values are C99 double complex (st_complex below).
 *
 * This is the umbrella header: it includes the other public headers
 * (slabtrack_modal.h, slabtrack_power.h, slabtrack_timedomain.h), so
 * `#include <slabtrack.h>` and `pkg-config --cflags --libs slabtrack` are
 * all a C or C++ program needs.  Every function declared in include/ is
 * exported from libslabtrack.so, nothing else (slabtrack_begin.h).
 */
#ifndef SLABTRACK_H
#define SLABTRACK_H

#include <stddef.h>
#ifndef __cplusplus
#include <complex.h>
#endif

#include "slabtrack_begin.h"

/* ---------------------------------------------------------------- version */

/* The version of these headers; st_version() is that of the library linked
 * (they differ if a program runs against another build).  The rule
 * (docs/LIBRARY.md): before 1.0 every incompatible change of the API or
 * ABI bumps MINOR and the soname is libslabtrack.so.0.MINOR; from 1.0 on
 * it bumps MAJOR and the soname is libslabtrack.so.MAJOR.  PATCH: changes
 * that keep every program built against the headers working. */
#define ST_VERSION_MAJOR 0
#define ST_VERSION_MINOR 4
#define ST_VERSION_PATCH 0
#define ST_VERSION "0.4.0"
/* One comparable number: major·10000 + minor·100 + patch. */
#define ST_VERSION_NUMBER                                                     \
    (ST_VERSION_MAJOR * 10000 + ST_VERSION_MINOR * 100 + ST_VERSION_PATCH)

/* "major.minor.patch" of the library (static storage). */
const char *st_version(void);
/* ST_VERSION_NUMBER of the library. */
int st_version_number(void);

/* ---------------------------------------------------------------- complex */

/* The API's complex type: C99 double complex.  Its layout is two doubles
 * (real, imaginary), that of FFTW's fftw_complex, C++'s std::complex<double>
 * and numpy's complex128, so C++ passes std::complex<double> arrays with
 * reinterpret_cast<st_complex *> and an FFI passes a buffer of interleaved
 * (re, im) doubles.  Declarations in include/ may write either spelling. */
typedef double complex st_complex;

/* Accessors for callers without C99 complex arithmetic (C++, FFI): the
 * parts of a value and a value from its parts. */
double st_complex_real(st_complex z);
double st_complex_imag(st_complex z);
st_complex st_complex_make(double re, double im);

/* sizeof of the public struct named (e.g. "st_case"), 0 for an unknown
 * name: for FFI layers that mirror or allocate the structs
 * (src/api/struct_sizes.c). */
size_t st_struct_size(const char *name);

/* ---------------------------------------------------------------- errors */

/* The one list of status codes: it generates the enum and st_strerror(). */
#define ST_STATUS_LIST(X)                                                     \
    X(ST_OK, "success")                                                       \
    X(ST_EINVAL, "invalid argument or input value")                           \
    X(ST_ENOMEM, "out of memory")                                             \
    X(ST_ESING, "singular system")                                            \
    X(ST_ENAN, "numerical result is not finite")                              \
    X(ST_EPARSE, "input could not be parsed")                                 \
    X(ST_EIO, "input/output error")                                           \
    X(ST_ENOCONV, "iteration did not converge")

#define ST_STATUS_ENUM_(name, text) name,
typedef enum { ST_STATUS_LIST(ST_STATUS_ENUM_) ST_STATUS_COUNT } st_status;
#undef ST_STATUS_ENUM_

/* An error report.  msg is complete and ready to print; for input errors it
 * begins with the place at fault: "file:line: ", or "--set key=value: ".
 * src_file/src_line name the library source line that raised it. */
typedef struct {
    int code;
    char msg[1024];
    const char *src_file;
    int src_line;
} st_error;

const char *st_strerror(int code);

/* ------------------------------------------------------------ case input */

typedef struct {
    double mass;              /* kg/m, mass per length */
    double youngs_modulus;    /* Pa */
    double poisson_ratio;     /* - */
    double density;           /* kg/m^3 (cross-section A = mass/density) */
    double second_moment;     /* m^4, vertical bending */
    double shear_coefficient; /* κ, - */
    double loss_factor;       /* η_r, hysteretic, > 0 */
    double centre_distance;   /* m, distance g between the rail centres */
} st_rail_params;

typedef struct {
    double stiffness;         /* N/m, k_p of the (upper) pad */
    double damping;           /* N s/m, c_p */
    double loss_factor;       /* η_p */
    double spacing;           /* m, d */
    double baseplate_mass;    /* kg, m_f; 0 = no baseplate mass */
    double lower_stiffness;   /* N/m, k_b (used only with a baseplate mass) */
    double lower_damping;     /* N s/m, c_b */
    double lower_loss_factor; /* η_b */
} st_fastener_params;

typedef enum { ST_BED_RIGID, ST_BED_BEAM, ST_BED_PLATE, ST_BED_FILE } st_bed_model;

/* One concrete layer of the track bed. */
typedef struct {
    double density;        /* kg/m^3 */
    double youngs_modulus; /* Pa */
    double poisson_ratio;  /* - */
    double height;         /* m */
    double width;          /* m */
} st_layer;

typedef struct {
    int model;              /* st_bed_model */
    double f_max;           /* Hz, free–free modes kept up to this */
    double length;          /* m, slab length L_slab */
    double gap;             /* m, joint gap; period L_u = length + gap */
    int fasteners;          /* N_f, fastener pairs per unit */
    double first_fastener;  /* m, x_0 from the slab start; x_j = x_0 + j d */
    double damping_ratio;   /* ζ of every track-bed mode */
    double shear_coefficient; /* κ of the slab section (Mindlin / Timoshenko) */
    int basis_order;        /* plate: Legendre degree per direction (Ritz) */
    int beam_elements;      /* reserved for finite-element checks */
    st_layer slab, filling, baseplate;
    char modes_file[512];   /* model = file: CSV of modes (docs/INTERFACE.md) */
} st_slab_params;

typedef struct {
    double k;           /* Pa/m, k_g, stiffness per unit area */
    double loss_factor; /* η_g */
} st_isolating_params;

/* The baseplate on an elastic foundation (docs/TRACK_BED.md): absent
 * (stiffness = 0) the baseplate is the rigid ground.  The baseplate's
 * material and size are [slab] baseplate_*. */
typedef enum { ST_BASEPLATE_ELASTIC, ST_BASEPLATE_RIGID } st_baseplate_model;

typedef struct {
    double stiffness;   /* Pa/m, k_f per unit area under the baseplate; 0 = none */
    double loss_factor; /* η_f */
    int baseplate;      /* st_baseplate_model: its free–free modes, or rigid */
} st_foundation_params;

typedef enum { ST_VEHICLE_TRAIN, ST_VEHICLE_WHEEL } st_vehicle_model;

typedef struct {
    int model;                    /* st_vehicle_model */
    int n_cars;
    double wheel_x;               /* m from a slab start (model = wheel) */
    double speed;                 /* m/s */
    double carbody_mass;          /* kg */
    double carbody_pitch_inertia; /* kg m^2 */
    double bogie_mass;            /* kg */
    double bogie_pitch_inertia;   /* kg m^2 */
    double wheelset_mass;         /* kg */
    double primary_stiffness;     /* N/m per wheel */
    double primary_damping;       /* N s/m per wheel */
    double secondary_stiffness;   /* N/m per bogie side */
    double secondary_damping;     /* N s/m per bogie side */
    double wheelbase;             /* m, a */
    double bogie_distance;        /* m, L_b */
    double car_gap;               /* m, d_c */
    double wheel_radius;          /* m, R */
} st_vehicle_params;

typedef struct {
    int filter;       /* 0 = none */
    double stiffness; /* N/m; 0 = linearised Hertz from the static load */
} st_contact_params;

typedef struct {
    char type[256];   /* e.g. "sato" or "sato+china_hsr" */
    double sato_a;    /* A of Sato's S_Ω = A/Ω³ (rad², i.e. m²(rad/m)² ) */
    char file[512];
} st_roughness_params;

typedef struct {
    double fmin, fmax, df; /* Hz */
    int points;            /* > 0: use this many points instead of df */
    int log_spacing;       /* 1: log-spaced points */
    int harmonics;         /* moving formulation: N */
    int n_units;           /* finite models: number of slab units */
    int doppler;           /* moving formulation: 1 exact moving-load
                            * Green's function, 0 quasi-stationary */
    double kappa_max;      /* its wavenumber range |κ| ≤ kappa_max, rad/m */
    /* 1: the key was not set (absent, or "auto"): the moving formulation
     * chooses it from the band and the passing frequencies
     * (st_moving_choose); harmonics and kappa_max then hold the fallback
     * 10 and 12 rad/m, used as they are by a caller that does not choose.
     * 0 (a hand-built case, st_case_reference): the values as given. */
    int harmonics_auto, kappa_max_auto;
} st_solver_params;

/* A whole case, plain data.  Filled by st_case_load(). */
typedef struct {
    char name[128]; /* file name without directory and .ini */
    char path[512];
    st_rail_params rail;
    st_fastener_params fastener;
    st_slab_params slab;
    st_isolating_params isolating_layer;
    st_foundation_params foundation;
    st_vehicle_params vehicle;
    st_contact_params contact;
    st_roughness_params roughness;
    st_solver_params solver;
} st_case;

/* Read an INI case file, apply the overrides sets[0..n_sets-1] (each
 * "section.key=value", value with an optional unit suffix) and validate it.
 * Every bad input (unknown section/key/unit, missing key, non-numeric or
 * out-of-range value, inconsistent geometry) gives ST_EPARSE or ST_EINVAL
 * with a message "file:line: what is wrong" (or "--set ...: ..."). */
int st_case_load(const char *path, const char *const *sets, size_t n_sets,
                 st_case *out, st_error *err);

/* Cross-key checks (geometry, ranges) of a filled case; st_case_load calls
 * it.  Programs that build an st_case by hand call it themselves. */
int st_case_validate(const st_case *c, st_error *err);

/* Fill c with the reference case of docs/MODEL.md §9 (CRTS-III, plate bed,
 * k_g = 900 MPa/m).  For tests and programs that build cases by hand. */
void st_case_reference(st_case *c);

/* One key of a loaded case by its case-file name "section.key"
 * (src/api/case_get.c): a number in SI units (int, bool and enum keys as
 * their stored integer), or the text of any key (enum keys by name,
 * numbers with %.17g).  ST_EINVAL for an unknown key, a text key asked as
 * a number, or a buffer too small. */
/* A key left automatic (solver.harmonics, solver.kappa_max absent or
 * "auto") reads as the text "auto" and is ST_EINVAL as a number. */
int st_case_get_number(const st_case *c, const char *key, double *value,
                       st_error *err);
int st_case_get_text(const st_case *c, const char *key, char *buf,
                     size_t size, st_error *err);

/* Period of the track L_u = slab.length + slab.gap (m). */
double st_case_period(const st_case *c);
/* The frequency grid of the case's [solver] section: solver.points > 0
 * points from fmin to fmax (log-spaced with solver.log), else fmin, fmin +
 * df, ... up to fmax.  *f is malloc'ed (the caller frees it), *n its
 * length; ST_EINVAL for an empty grid or more than 1e7 points. */
int st_case_freq_grid(const st_case *c, double **f, size_t *n, st_error *err);
/* Position of fastener j of a unit, from the slab start (m). */
double st_case_fastener_x(const st_case *c, int j);

/* ----------------------------------------------------------------- rail */

/* Exact dynamic stiffness of a Timoshenko rail segment of length len at
 * angular frequency omega (rad/s), complex moduli E(1+iη), G(1+iη).
 * DOFs (w0, ψ0, w1, ψ1): deflection (m, down) and section rotation (rad)
 * at both ends; K is 4×4 column-major with K·u = nodal forces/moments.
 * Poles at the clamped–clamped resonances of the segment: callers keep the
 * segment short enough (st_rail_max_segment). */
int st_timoshenko_segment(const st_rail_params *r, double omega, double len,
                          double complex K[16], st_error *err);

/* Longest segment whose first clamped–clamped resonance lies safely above
 * f_hz (see docs/NUMERICS.md). */
double st_rail_max_segment(const st_rail_params *r, double f_hz);

/* Free-wave wavenumbers of the Timoshenko rail: the two roots s of
 * s^4 + ... = 0 in e^{s x} with Re s >= 0 (rad/m). */
void st_rail_wavenumbers(const st_rail_params *r, double omega,
                         double complex s[2]);

/* ------------------------------------------------------------ track bed */

/* Composite section of slab + filling layer (bonded, transformed section
 * about the common neutral axis).  Per unit width unless stated. */
typedef struct {
    double mu;          /* kg/m^2, Σ ρ_i h_i */
    double length;      /* m */
    double width;       /* m */
    double thickness;   /* m, Σ h_i */
    double bending_d;   /* N m, plate bending stiffness Σ E_i/(1-ν_i²) I_i */
    double bending_ei;  /* N m, beam bending stiffness per width Σ E_i I_i */
    double shear_gh;    /* N/m, κ Σ G_i h_i */
    double rot_inertia; /* kg, Σ ρ_i (h_i³/12 + h_i e_i²) */
    double poisson;     /* effective ν (stiffness-weighted) */
    double neutral_axis;/* m above the bottom of the filling layer */
} st_section;

int st_section_eval(const st_slab_params *s, st_section *out, st_error *err);

/* Modes of one slab unit at its 2 N_f fastener nodes (order L1..LNf,
 * R1..RNf, left rail at y = +g/2).  Frequencies in rad/s squared.
 *
 * A free–free set (from the plate, beam or file model) is mass-normalised
 * over the whole unit (modal_mass = 1) and carries mw = Φᵀ M_w Φ, the
 * projection of the translational mass matrix, so that st_bed_support()
 * can put it on the isolating layer exactly in its modal basis.  Thin
 * models and files have mw = NULL (identity: the layer just shifts). */
typedef struct {
    size_t n_modes;
    size_t n_nodes;      /* 2 N_f */
    double *omega2;      /* ω_i² (rad²/s²), undamped */
    double *eta_omega2;  /* hysteretic part of the modal stiffness, η_g,i ω_i² */
    double *modal_mass;  /* kg (for the stored shapes) */
    double *zeta;        /* viscous modal damping ratio */
    double *shape;       /* n_nodes × n_modes, column-major, m per unit q */
    double *peak;        /* max |w| of each stored shape over the whole unit */
    double *mw;          /* n_modes × n_modes or NULL */
    size_t n_grid;       /* points of a sampling grid over the unit (may be 0) */
    double *grid_xy;     /* 2 × n_grid: (x from slab start, y) of each point */
    double *grid_shape;  /* n_grid × n_modes: w of each stored shape there */
    char (*label)[32];   /* "bounce", "pitch", "roll", "bending-2", ... */
    int supported;       /* 1 if the isolating layer is included */
    /* The baseplate on a [foundation] (docs/TRACK_BED.md), NULL/0 without
     * one.  A free–free set carries the baseplate and its foundation (what
     * lies under the isolating layer; opaque, owned by the set), so that
     * st_bed_support couples slab and baseplate through the layer; a
     * supported set's modes are then the coupled modes, shape/grid_shape
     * their slab part and base_shape their baseplate part. */
    struct st_bed_base *base; /* free–free set: baseplate + foundation */
    size_t n_base;       /* supported set: baseplate sampling points */
    double *base_xy;     /* 2 × n_base: (x from slab start, y) on the baseplate */
    double *base_shape;  /* n_base × n_modes: baseplate w of each mode there */
} st_bed_modes;

st_bed_modes *st_bed_modes_alloc(size_t n_modes, size_t n_nodes, int with_mw);
/* Parity of mode i across the track centre line: +1 symmetric
 * (φ_R = φ_L), −1 antisymmetric (φ_R = −φ_L), 0 neither, to 1e-8 of the
 * mode's largest node value.  The one test every solver uses to fold the
 * two rails into symmetric and antisymmetric problems. */
int st_bed_mode_parity(const st_bed_modes *m, size_t i);
/* A deep copy (NULL on failure or for NULL). */
st_bed_modes *st_bed_modes_copy(const st_bed_modes *m);
void st_bed_modes_free(st_bed_modes *m);

/* Free–free modes of the unit as a Mindlin plate (Rayleigh–Ritz, Legendre
 * basis of degree slab.basis_order per direction), up to slab.f_max. */
int st_bed_plate_free_modes(const st_case *c, st_bed_modes **out, st_error *err);
/* Whether the plate basis resolves the modes up to slab.f_max
 * (docs/TRACK_BED.md, "Resolution"): the free–free frequencies with basis
 * orders p = slab.basis_order and q = p − 2 (p + 2 when p < 4; the bases
 * are nested, so q's i-th frequency is at or above p's), matched by index.
 * Measured on the reference slab, the difference overstates p's own error
 * 2.6-10× (p = 24: 2.3 % against 0.87 % from p = 30), so a tolerance of
 * ST_PLATE_BASIS_TOL keeps frequencies to about 1 %.  ST_EINVAL when the
 * bed is not a plate; the errors of the Ritz solve. */
#define ST_PLATE_BASIS_TOL 0.03
typedef struct {
    int p, q;           /* the basis orders compared */
    size_t n_modes;     /* modes up to slab.f_max with p */
    double max_diff;    /* max |f_i(q) − f_i(p)|/f_i(p) over the elastic
                         * modes (INFINITY if q has fewer up to 1.5 f_max) */
    double f_worst;     /* Hz: f_i(p) of that mode */
    double resolved_hz; /* the highest f_i(p) below which every mode's
                         * difference is <= tol (0: none) */
} st_plate_check;
int st_plate_basis_check(const st_case *c, double tol, st_plate_check *out,
                         st_error *err);
/* The same check, with order p's frequencies taken from the free–free set
 * of c that free_set(ctx) returns (the caller's; NULL: solved here), asked
 * for after the p ∓ 2 solve: an MPI rank that receives the set from
 * another rank solves only p ∓ 2 meanwhile (docs/STUDY.md).  The set must
 * be the one st_bed_modes_for_case builds for c (unsupported, no
 * baseplate; ST_EINVAL otherwise): the result is then that of
 * st_plate_basis_check, bit for bit. */
int st_plate_basis_check_given(const st_case *c, double tol,
                               const st_bed_modes *(*free_set)(void *ctx),
                               void *ctx, st_plate_check *out, st_error *err);
/* Free–free modes of the unit as a Timoshenko beam (exact roots). */
int st_bed_beam_free_modes(const st_case *c, st_bed_modes **out, st_error *err);
/* Modes read from slab.modes_file.  *support_included tells whether the
 * file's frequencies already include the isolating layer. */
int st_bed_file_read(const st_case *c, st_bed_modes **out,
                     int *support_included, st_error *err);
/* Put a free–free set on the isolating layer (k_g Pa/m, loss factor eta_g,
 * mass per area mu) exactly within its modal basis; every supported mode
 * gets the viscous damping ratio zeta. */
int st_bed_support(const st_bed_modes *free_modes, double k_g, double eta_g,
                   double mu, double zeta, st_bed_modes **out, st_error *err);

/* The track-bed modes of a case: free–free (supported = 0) or on the
 * isolating layer (supported = 1).  *out = NULL for the rigid model. */
int st_bed_modes_for_case(const st_case *c, int supported, st_bed_modes **out,
                          st_error *err);

/* 0 if (x, y) (m; x from the slab start, y across, left rail at +g/2) is a
 * point of the unit where its track-bed model knows the shapes: on the
 * slab for the plate and the beam, within the fastener lattice
 * x_0..x_{N_f-1}, |y| <= g/2 for a modes file; else ST_EINVAL and the
 * reason (without place) in why[0..n-1]. */
int st_bed_point_check(const st_case *c, double x, double y, char *why,
                       size_t n);
/* st_bed_modes_for_case with the shapes at n_pts extra points
 * (xy[2k], xy[2k+1]) appended to the sampling grid: grid rows
 * n_grid − n_pts .. n_grid − 1 of grid_shape are the points, in order.
 * Plate: its Ritz series; beam: w(x), y ignored (the beam has no torsion);
 * file: bilinear between the fastener nodes.  Everything else (modes,
 * nodes, peaks, labels) is as st_bed_modes_for_case gives it.  A free–free
 * set from here keeps its points through st_bed_support. */
int st_bed_modes_at(const st_case *c, int supported, const double *xy,
                    size_t n_pts, st_bed_modes **out, st_error *err);

/* 0 if (x, y) is a point of the baseplate of a case with a [foundation]
 * (0 <= x <= slab.length, |y| <= baseplate_width/2; the beam ignores y),
 * else ST_EINVAL and the reason in why[0..n-1] (also: no [foundation], so
 * the baseplate is the rigid ground and does not move). */
int st_bed_baseplate_point_check(const st_case *c, double x, double y,
                                 char *why, size_t n);
/* The supported track-bed modes of a case with a [foundation], with the
 * slab's shapes at n_pts slab points appended to the grid (as
 * st_bed_modes_at) and the baseplate's at n_base baseplate points
 * base_xy[2k], base_xy[2k+1] appended to base_xy/base_shape: rows
 * n_base_total − n_base .. n_base_total − 1 of base_shape, in order.  The
 * baseplate's w at a point is then Σ_i base_shape[k + i n_base] q_i with
 * the same modal coordinates q_i as the slab's.  Without a [foundation],
 * n_base > 0 is ST_EINVAL (the baseplate is the ground). */
int st_bed_modes_at_baseplate(const st_case *c, const double *xy,
                              size_t n_pts, const double *base_xy,
                              size_t n_base, st_bed_modes **out,
                              st_error *err);

/* --------------------------------------------------------------- track */

typedef struct st_track st_track;

/* Build the periodic track of a case: rail, fasteners and the supported
 * track-bed modes (computed here once).  The case must be valid. */
int st_track_alloc(const st_case *c, st_track **out, st_error *err);
/* The same with the supported track-bed modes given (copied), e.g. free–free
 * modes solved once and re-supported with st_bed_support for each
 * isolating layer of a sweep.  bed must match the case's fasteners. */
int st_track_alloc_with_bed(const st_case *c, const st_bed_modes *bed,
                            st_track **out, st_error *err);
void st_track_free(st_track *t);
/* Supported track-bed modes of the track (NULL for the rigid model). */
const st_bed_modes *st_track_bed(const st_track *t);
const st_case *st_track_case(const st_track *t);
/* Rail segments per period of the exact model (positions that repeat
 * within equal segments share their shape functions). */
size_t st_track_n_segments(const st_track *t);

typedef enum { ST_LOAD_SYMMETRIC, ST_LOAD_SINGLE } st_loading;
typedef enum { ST_RAIL_LEFT = 0, ST_RAIL_RIGHT = 1 } st_rail_side;

/* A point on a rail: x in m from the start of a slab unit (any real x: the
 * track is infinite), rail = st_rail_side (ignored for symmetric loading). */
typedef struct {
    double x;
    int rail;
} st_point;

typedef struct st_rec_ws st_rec_ws;

/* Workspace for receptance evaluations of up to max_points force and
 * max_points response points per call.  One per thread. */
st_rec_ws *st_rec_ws_alloc(const st_track *t, size_t max_points);
/* Workspace for st_receptance_eval_groups with n_groups groups of n. */
st_rec_ws *st_rec_ws_alloc_groups(const st_track *t, size_t n, size_t n_groups);
void st_rec_ws_free(st_rec_ws *ws);

/* Receptances of the infinite periodic track at frequency f_hz (> 0):
 * alpha[i + j*n_resp] = rail deflection at resp[i] per unit force at
 * force[j] (m/N).  Symmetric loading: a unit force on each rail at the same
 * x, deflection of one rail.  Single: a unit force on rail force[j].rail.
 * Exact (no truncation of the track): semi-infinite chains of cells by
 * cyclic reduction, see docs/NUMERICS.md.  Does not allocate. */
int st_receptance_eval(const st_track *t, double f_hz, st_loading loading,
                       const st_point *force, size_t n_force,
                       const st_point *resp, size_t n_resp, st_rec_ws *ws,
                       double complex *alpha, st_error *err);

/* Receptances of n_groups independent groups of n points at one frequency,
 * sharing the per-frequency set-up: group g holds pts[g n .. g n + n − 1]
 * and alpha[g n² + i + j n] is the deflection at point i per unit force at
 * point j of that group (loading as st_receptance_eval).  The workspace
 * comes from st_rec_ws_alloc_groups(t, n, n_groups) (or larger). */
int st_receptance_eval_groups(const st_track *t, double f_hz,
                              st_loading loading, const st_point *pts,
                              size_t n, size_t n_groups, st_rec_ws *ws,
                              double complex *alpha, st_error *err);

/* Response of the infinite periodic track at f_hz to the travelling-wave
 * loads e^{−iκx} (N/m, on each rail: symmetric loading), κ_q = k0 + q dk
 * for q < n_kappa: u[i + q n_resp] = deflection at resp[i] (m).  The
 * building block of the moving-load Green's function (docs/MOVING.md),
 * the same code the moving formulation runs; exact like st_receptance_eval.
 * Workspace: st_rec_ws_alloc(t, ≥ n_resp). */
int st_wave_load_response(const st_track *t, double f_hz, double k0,
                          double dk, size_t n_kappa, const st_point *resp,
                          size_t n_resp, st_rec_ws *ws, double complex *u,
                          st_error *err);

/* ------------------------------------------------------------- vehicle */

/* The vertical multibody train of MODEL.md §4 (or the single `wheel`),
 * one rail side: half of every body.  Wheels are numbered from the leading
 * wheel; wheel j runs a distance s_j ≥ 0 behind it (s_0 = 0; one car:
 * 0, a, L_b, L_b + a; the next car's first wheel d_c behind the last). */
typedef struct st_vehicle st_vehicle;

int st_vehicle_alloc(const st_case *c, st_vehicle **out, st_error *err);
void st_vehicle_free(st_vehicle *v);
size_t st_vehicle_n_wheels(const st_vehicle *v);
/* s_j, m, n_wheels values (owned by v). */
const double *st_vehicle_wheel_offsets(const st_vehicle *v);
/* Static load per wheel P_0 = g (M_c/8 + M_b/4 + M_w/2) (N). */
double st_vehicle_static_load(const st_vehicle *v);
/* Wheel receptance matrix A_W (n_w × n_w, column-major, m/N): upward
 * displacement of wheel i per unit upward force on wheel j, from the
 * multibody dynamic stiffness (one LAPACKE solve).  f_hz > 0.  Not
 * thread-safe for one v (uses v's scratch); use one v per thread. */
int st_vehicle_receptance(st_vehicle *v, double f_hz, double complex *A,
                          st_error *err);

/* ------------------------------------------------------------- contact */

/* Linearised Hertz stiffness k_H = (3/2) P0^{1/3} / G_H,
 * G_H = 4.57 R^{-0.149} 1e-8 m/N^{2/3} (MODEL.md §5), N/m. */
double st_contact_hertz_stiffness(double p0, double wheel_radius);
/* The case's contact stiffness: contact.stiffness if > 0, else Hertz. */
double st_contact_stiffness(const st_case *c, double p0);
/* Contact filter |H(λ)|² on the roughness PSD at wavelength lambda (m) for
 * the case's [contact] filter (1 when filter = none).  Solves the Hertz
 * patch on every call: in a loop over frequencies use st_wheel_input. */
double st_contact_filter2(const st_case *c, double p0, double lambda);

/* ----------------------------------------------------------- roughness */

/* The case's roughness: the sum of the '+'-separated sources of
 * roughness.type (docs/ROUGHNESS.md). */
typedef struct st_roughness st_roughness;

int st_roughness_alloc(const st_case *c, st_roughness **out, st_error *err);
void st_roughness_free(st_roughness *r);
/* One-sided spatial PSD S_n (m²/(1/m)) at n = 1/λ (1/m), summed over the
 * sources (a source outside its defined wavelength range adds 0; see
 * docs/ROUGHNESS.md). */
double st_roughness_psd_n(const st_roughness *r, double n);
/* Temporal PSD at speed v (m/s): S_f(f) = S_n(f/v)/v, m²/Hz. */
double st_roughness_psd_f(const st_roughness *r, double f_hz, double v);
/* Roughness level L = 10 lg(∫_band S_n dn / r0²), r0 = 1 µm, in the
 * one-third-octave band of centre wavelength lambda_c (m). */
double st_roughness_band_level(const st_roughness *r, double lambda_c);

/* The roughness a wheel feels: the temporal PSD of the case's roughness
 * at vehicle.speed times the contact filter, the Hertz patch solved once
 * (init).  psd(f) = S_n(f/v)/v |H(λ = v/f)|², m²/Hz. */
typedef struct {
    const st_roughness *rough; /* not owned */
    double speed;              /* m/s */
    int filtered;              /* 0: filter = none */
    double half_length;        /* m, contact patch along the rail */
} st_wheel_input;

int st_wheel_input_init(const st_case *c, const st_roughness *r, double p0,
                        st_wheel_input *w, st_error *err);
double st_wheel_input_psd(const st_wheel_input *w, double f_hz);

/* Welch estimate of the one-sided PSD of a uniformly sampled record
 * x[0..n-1] with step dx: Hann-windowed segments of seg points (a power of
 * two is fastest), 50 % overlap, FFTW.  psd[k] at frequency k/(seg dx),
 * k = 0..seg/2; n_out = seg/2 + 1.  Units: [x]²/[1/dx].  ST_EINVAL if
 * n < seg or seg < 8. */
int st_welch_psd(const double *x, size_t n, double dx, size_t seg,
                 double *psd, size_t *n_out, st_error *err);

/* ------------------------------------------------- wheel–rail force */

/* Workspace of the wheel–rail interaction of a track and its case's
 * vehicle: its own st_vehicle and receptance workspace, one per thread. */
typedef struct st_force_ws st_force_ws;

st_force_ws *st_force_ws_alloc(const st_track *t, st_error *err);
void st_force_ws_free(st_force_ws *ws);
size_t st_force_n_wheels(const st_force_ws *ws);
/* Track positions x_j = vehicle.wheel_x − s_j of the wheels (m). */
const double *st_force_wheel_x(const st_force_ws *ws);
/* The receptance workspace inside (n_w points): after st_force_stationary
 * at f it holds that frequency's set-up, so st_track_power(t, f, ...) with
 * it does not repeat it. */
st_rec_ws *st_force_rec_ws(st_force_ws *ws);
/* Static wheel load P_0 of the case's vehicle (N). */
double st_force_static_load(const st_force_ws *ws);

/* Stationary formulation (MODEL.md §6) at f_hz: the contact forces per
 * unit roughness F[j] (N/m) of every wheel from
 *     (A_W + A_C + A_R) F = e,   e_j = e^{−iω s_j/v},
 * with A_R the exact symmetric-loading receptances of the periodic track
 * between the contact points.  If A_R_out is not NULL it receives A_R
 * (n_w × n_w) and u_out the rail deflections at the contacts (A_R F). */
int st_force_stationary(const st_track *t, st_force_ws *ws, double f_hz,
                        double complex *F, double complex *A_R_out,
                        st_error *err);

/* The stationary contact force (src/force/force_spectrum.c) of every wheel at f[0..nf-1] (Hz):
 * F[i nw + j] per unit roughness (N/m), and if not NULL the temporal
 * roughness PSD after the contact filter sr[i] (m²/Hz) and the force PSD
 * psd[i nw + j] = |F|² S_r (N²/Hz); nw = the train's wheels.  OpenMP over
 * the frequencies (n_threads, 0 = default); the numbers do not depend on
 * it.  Errors: those of st_force_stationary at the lowest failing
 * frequency ("force at F Hz: ..."). */
int st_force_spectrum(const st_track *t, const st_roughness *rough,
                      const double *f, size_t nf, int n_threads,
                      double complex *F, double *sr, double *psd,
                      st_error *err);

/* ------------------------------------------------- moving formulation */

typedef struct {
    int harmonics; /* N: harmonics Ω + n v/L_u, n = −N..N */
    int n_xi;      /* positions per period for the Fourier coefficients of
                    * the receptance, ≥ 4N + 1; 0: a multiple of the rail
                    * segments per period, ≥ 192 (docs/MOVING.md) */
    int quasi_static;  /* 1: receptance at the force's own frequency (no
                        * Doppler shift; the formulation before the
                        * moving-load Green's function); 0: exact */
    double kappa_max;  /* Doppler integral over |κ| ≤ kappa_max (rad/m);
                        * 0: ST_DOPPLER_KAPPA_MAX */
    int reference;     /* 1: the slower path of before issue 10 (square
                        * groups of point receptances, the full κ lattice;
                        * for st_moving_parametric every κ of every row of
                        * its lattice), kept as the regression guards'
                        * reference */
    double fmin;       /* Hz, > 0: a band-limited solve — only the Ω_k whose
                        * sidebands reach [fmin, fmax], their receptance
                        * harmonics and the κ lattice rows those need are
                        * computed (the others' forces are 0, and the PSD
                        * rows below fmin are incomplete: read rows ≥ fmin);
                        * 0: every Ω_k from 0 */
    int kappa_auto;    /* 1: each Ω_k takes its own κ range, the one that
                        * converges its rows (solver.kappa_max automatic,
                        * docs/MOVING.md "Session 10: a κ range per Ω");
                        * kappa_max is then not used; 0: kappa_max */
    int power;         /* with fmin > 0: also the Ω_k the moving bed power
                        * of the band needs (st_moving_power_psd, within
                        * N f_L + v kappa_max / 2π of the band) */
} st_moving_opts;

#define ST_DOPPLER_KAPPA_MAX 12.0

/* Defaults: harmonics 0 (the caller sets N, usually st_moving_choose's),
 * n_xi 0 (automatic), the exact moving-load receptance (quasi_static 0),
 * kappa_max ST_DOPPLER_KAPPA_MAX, reference 0. */
void st_moving_opts_init(st_moving_opts *o);

/* The moving formulation of the case's train (src/force/moving.c):
 * Ω_k = (k + ½) δ, δ = f_L/round(f_L/df), f_L = v/L_u, for Ω_k ≤ fmax.
 * The track must have been built for fmax + N f_L (solver.fmax). */
typedef struct st_moving st_moving;

int st_moving_solve(const st_track *t, const st_moving_opts *o, double fmax,
                    double df, st_moving **out, st_error *err);
/* The solver.fmax a track needs for the case's moving formulation up to
 * fmax (its solver.harmonics, .doppler, .kappa_max): the highest sideband
 * fmax + N f_L (one f_L spare), the parametric excitation's 2N f_L, and,
 * with the moving-load Green's function, its lattice rows v κ_max / 2π
 * above them.  st_moving_solve and st_moving_parametric refuse, before
 * computing, a track built for less. */
double st_moving_track_fmax(const st_case *c, double fmax);
void st_moving_free(st_moving *m);
size_t st_moving_n_freq(const st_moving *m);
size_t st_moving_n_wheels(const st_moving *m);
double st_moving_df(const st_moving *m);
double st_moving_passing_hz(const st_moving *m);
double st_moving_freq(const st_moving *m, size_t k);
/* The receptance harmonic B^{ab}_m(Ω_k) (m/N): rail deflection under wheel
 * a at Ω_k + m f_L per unit force of wheel b at Ω_k, |m| ≤ 2N (with the
 * Doppler correction unless quasi_static). */
double complex st_moving_receptance(const st_moving *m, size_t k, int mm,
                                    size_t a, size_t b);
/* Force of wheel j at Ω_k + n f_L per unit roughness at Ω_k (N/m). */
double complex st_moving_force(const st_moving *m, size_t k, int n, size_t j);
/* Force PSD per wheel at the Ω_k (nk × nw), every sideband of every
 * roughness component summed, from the roughness PSD sr[k] at Ω_k. */
void st_moving_psd(const st_moving *m, const double *sr, double *psd);
/* PSD of the rail deflection under each moving wheel (m²/Hz, nk × nw, the
 * same grid and sideband sum as st_moving_psd).  The interaction equations
 * (A_W + A_C + A_R) F = r e give the deflection A_R F at the contact
 * without another track solve: at harmonic n of a roughness component Ω_k
 *     u_n,j = e_j δ_n0 − (A_W(Ω_k + n f_L) F_n)_j − F_n,j / k_H
 * per unit roughness, e_j = exp(−iΩ_k s_j / v) (docs/MOVING.md). */
void st_moving_deflection_psd(const st_moving *m, const double *sr,
                              double *psd);
/* Track-bed power under the moving formulation: one-sided PSD (W/Hz, one
 * rail side, like st_track_power) at the Ω_k of the power flowing into
 * the track bed + isolating layer over the whole infinite track, from the
 * roughness PSD sr[k] at Ω_k; the moving-load Green's function over
 * |κ| ≤ kappa_max (0: ST_DOPPLER_KAPPA_MAX).  docs/POWER.md. */
int st_moving_bed_psd(const st_track *t, const st_moving *m,
                      const double *sr, double kappa_max, double *psd,
                      st_error *err);
/* The same and, into impact (nk × nw, may be NULL), the PSD of the power
 * each wheel puts into the track, F ∂u/∂t at its moving contact (the
 * impact power P_t of MODEL.md §7 under the moving formulation). */
int st_moving_power_psd(const st_track *t, const st_moving *m,
                        const double *sr, double kappa_max, double *bed,
                        double *impact, st_error *err);
/* Parametric excitation on a smooth rail: the contact force of every wheel
 * is P_0 + Σ_{n≠0} F_n e^{i n 2π f_L t}; Fn[(n + N) n_w + j] for
 * n = −N..N (Fn at n = 0 is P_0).  The line at n f_L has the amplitude
 * 2|F_n|; the fastener-passing family is n = L_u/d, 2L_u/d, … */
int st_moving_parametric(const st_track *t, const st_moving_opts *o,
                         double complex *Fn, st_error *err);
/* The memory the moving formulation of case c up to fmax on a grid of
 * step df will take at its peak (src/force/moving_memory.c), with the N
 * of st_moving_choose, on n_threads threads (the OpenMP threads the run
 * will have; each holds its own Doppler row buffers and Hill matrices),
 * with the parametric lines if parametric: a caller refuses a run that
 * would exhaust the machine before its lattice is allocated.  bytes =
 * ST_MOVING_BASE_BYTES (the fixed part) + lattice (the Hill coefficients
 * at `frequencies` lattice frequencies, held to the end) + the largest of
 * the steps that follow: doppler (the rough-rail Doppler correction on a
 * ring of `ring` units), hill (the Hill matrices of every thread),
 * parametric (the parametric lines with their correction on a ring of
 * par_ring units).  The rings are sized from the track's wave decay, so
 * the track is built (and freed) here.  Within 0.8-1.25x of the measured
 * peak RSS on the runs of docs/MOVING.md, "Memory".  key: the case key
 * whose change shrinks the largest part.  ST_EINVAL for fmax or df <= 0,
 * speed <= 0; the errors of st_vehicle_alloc, st_track_alloc and
 * st_moving_parametric_ring. */
#define ST_MOVING_BASE_BYTES 18e6
typedef struct {
    double bytes, lattice, doppler, hill, parametric;
    size_t frequencies;
    int harmonics, par_harmonics;
    int ring, par_ring; /* the Doppler lattices' rings, units (0: none) */
    int threads;        /* the n_threads counted */
    const char *key;
} st_moving_memory;
int st_moving_memory_estimate(const st_case *c, double fmax, double df,
                              int parametric, int n_threads,
                              st_moving_memory *out, st_error *err);

/* How many fastener-passing lines v/d, 2v/d, … of st_moving_parametric N
 * harmonics and kappa_max (0: ST_DOPPLER_KAPPA_MAX) converge to 1 %
 * (docs/MOVING.md, "Convergence of the parametric lines"); *f_hz the
 * highest of them (0 if none), *kappa_next and *n_next the kappa_max and
 * N the next line needs, both 0 when the next line lies above the first
 * four, the lines the rule is measured on (no claim is made above). */
int st_moving_lines_converged(const st_case *c, int N, double kappa_max,
                              double *f_hz, double *kappa_next, int *n_next);

/* The moving formulation's N and κ_max for a run up to fmax (Hz)
 * (src/force/moving_auto.c, docs/MOVING.md "Automatic N and
 * κ_max"): where the case sets solver.harmonics / solver.kappa_max, those
 * values for both uses; where it leaves them automatic
 * (harmonics_auto, kappa_max_auto), for the rough-rail Hill system
 * N = L_u/d + 1 and κ_max = ST_DOPPLER_KAPPA_MAX, and for the parametric
 * lines the N and κ_max that converge every fastener line below fmax to
 * 1 % by the rule of st_moving_lines_converged, at most the first three
 * (lines_capped: lines below fmax above them are not computed). */
typedef struct {
    int harmonics;        /* N of the rough-rail Hill system */
    double kappa_max;     /* its Doppler range, rad/m (the bed power's) */
    double kappa_lo, kappa_hi; /* kappa_max_auto: the range per Ω of the
                                * rough-rail correction (st_moving_opts.
                                * kappa_auto) spans these, rad/m; else
                                * kappa_max */
    int par_harmonics;    /* N of the parametric lines */
    double par_kappa_max; /* their Doppler range, rad/m */
    int harmonics_auto, kappa_max_auto; /* 1: chosen here, 0: the case's */
    double lines_hz;      /* the fastener lines up to here converge to 1 % */
    int lines_capped;     /* 1: fastener lines below fmax left out (cost) */
    double track_fmax;    /* the solver.fmax the track needs for both */
    int par_n_xi_min;     /* positions per period the parametric lines'
                           * receptance harmonics need (0: the default) */
} st_moving_choice;

int st_moving_choose(const st_case *c, double fmax, st_moving_choice *ch);
/* st_moving_opts.n_xi for the parametric lines of ch on track t: 0 (the
 * default) or par_n_xi_min rounded up to a multiple of the rail segments
 * per period. */
int st_moving_choice_n_xi(const st_moving_choice *ch, const st_track *t);

/* Time histories consistent with spectra (src/force/time_history.c):
 * bins f_k = (k0 + k)/T, k = 0..nk−1, roughness PSD sr[k] (m²/Hz), force
 * transfer functions H[k nw + j] (N/m); nt samples at dt = T/nt (nt ≥
 * 2(k0 + nk) + 2).  Writes r[nt] (m) and F[j nt + n] (N), the dynamic force
 * of wheel j.  Random phases from seed (GSL mt19937): one seed, one record. */
int st_time_history(double T, size_t k0, size_t nk, const double *sr,
                    const double complex *H, size_t nw, unsigned long seed,
                    size_t nt, double *r, double *F, st_error *err);

/* --------------------------------------------------------- power flow */

/* Time-averaged powers of harmonic point forces on the infinite periodic
 * track (MODEL.md §7), per rail side (per wheel of a wheelset under
 * symmetric loading), in W for the complex amplitudes given:
 *   input    = ½ Re Σ_j F_j* iω u(x_j)       power the forces put in;
 *   rail     = ½ ω Σ_segments Im(uᴴ K u)     dissipated in the rail;
 *   fastener = Σ ½ ω Im(K_p) |u_r − u_s|²    dissipated in the pads;
 *   bed      = Σ ½ Re f_s* iω u_s            into the track bed + layer,
 *              over every fastener of the infinite track (the cells are
 *              summed outwards until they add < 1e-12 of the total);
 *   bed_near = the same over the fasteners within near_dist of a force.
 * Energy balance: input = rail + fastener + bed (to rounding). */
typedef struct {
    double input, rail, fastener, bed, bed_near;
    long cells;  /* cells summed */
} st_power_parts;

int st_track_power(const st_track *t, double f_hz, const st_point *pts,
                   const double complex *F, size_t n, double near_dist,
                   st_rec_ws *ws, st_power_parts *out, st_error *err);

/* The same without allocating: the scratch of up to max_forces forces on
 * track t sized once (st_track_power allocates and frees one per call).
 * One per thread; more forces than max_forces are refused (ST_EINVAL). */
typedef struct st_power_flow_ws st_power_flow_ws;

st_power_flow_ws *st_power_flow_ws_alloc(const st_track *t, size_t max_forces,
                                         st_error *err);
void st_power_flow_ws_free(st_power_flow_ws *pw);
size_t st_power_flow_ws_max_forces(const st_power_flow_ws *pw);
int st_track_power_flow(const st_track *t, double f_hz, const st_point *pts,
                        const double complex *F, size_t n, double near_dist,
                        st_rec_ws *ws, st_power_flow_ws *pw,
                        st_power_parts *out, st_error *err);

/* ------------------------------------------------------------- spectra */

/* ∫_{f_lo}^{f_hi} S df of a spectrum sampled at ascending f[0..n-1], by
 * the trapezoidal rule with linear interpolation at the band edges (the
 * part of the band outside the samples counts as zero). */
double st_band_integral(const double *f, const double *S, size_t n,
                        double f_lo, double f_hi);
/* S at v by linear interpolation between the samples at ascending
 * f[0..n-1] (S[i stride] the sample at f[i]), 0 outside [f[0], f[n-1]]. */
double st_spectrum_at(const double *f, const double *S, size_t stride,
                      size_t n, double v);
/* One-third-octave band k of IEC 61260-1 (base ten): exact centre
 * 1000·10^{k/10} Hz, edges centre·10^{±1/20} (adjacent bands share their
 * edges); st_third_octave_nominal gives the label to print (IEC 61260-1
 * nominal mid-band frequency: ..., 20, 25, 31.5, 40, 50, 63, 80, 100,
 * 125, ...); st_third_octave_index the band whose exact centre is nearest
 * to f_hz > 0. */
double st_third_octave_centre(int k);
void st_third_octave_edges(int k, double *lo, double *hi);
double st_third_octave_nominal(int k);
int st_third_octave_index(double f_hz);

/* ------------------------------------------ response at fixed points */

/* What an accelerometer on the track measures as the train passes
 * (src/response/, docs/RESPONSE.md): the vertical response at a fixed
 * point of the rail or the slab, from the moving formulation's contact
 * forces of every roughness component, each the Floquet field of the
 * moving loads at the point.  x from a slab start (m); y across the slab
 * or the baseplate (m, left rail at +g/2; slab and baseplate points).  A
 * baseplate point needs a [foundation] (without one the baseplate is the
 * rigid ground); it reads the same bed modal coordinates as the slab's,
 * through the baseplate part of the coupled modes
 * (st_bed_modes_at_baseplate). */
typedef enum { ST_AT_RAIL = 0, ST_AT_SLAB = 1, ST_AT_BASEPLATE = 2 } st_at_kind;
typedef struct {
    int kind;    /* st_at_kind */
    double x, y; /* m */
} st_at;

/* 0, or ST_EINVAL naming the first bad point ("point k (slab:x,y): ..."):
 * a slab point off the slab, on the gap between slabs (x taken modulo the
 * period L_u) or on a rigid bed; a baseplate point off the baseplate, on
 * the gap, or in a case without a [foundation]; a point not finite. */
int st_response_check(const st_case *c, const st_at *at, size_t n_at,
                      st_error *err);

/* The lattice sum behind st_response_compute, for given Hill forces:
 * the one-sided energy spectral density (m² s/Hz, i.e. m²/Hz per passage)
 * of the displacement at each point,
 *     E(f) = Σ_k S_r(Ω_k) δ (|û_k(f)|² + |û_k(−f)|²),
 *     û_k(ω) = (1/v) Σ_{n,j} F_{n,j}(Ω_k) e^{iκ_n X_j} U(x; κ_n, ω),
 *     κ_n = (ω − Ω_k − n ω_L)/v,  |κ_n| ≤ kappa_max,
 * U the response to the travelling load e^{−iκx} (st_wave_load_response);
 * averaged over each output bin (the lattice is refined when the ring
 * v/δ is shorter than 12 units or 78 m, as for the Doppler correction). */
typedef struct {
    double speed;             /* m/s */
    size_t n_wheels;
    const double *wheel_x;    /* X_j at t = 0 (m) */
    int harmonics;            /* N */
    double delta;             /* Ω_k = (k + ½) δ (Hz) */
    long ring;                /* f_L = ring δ */
    size_t n_comp;            /* k < n_comp */
    const st_complex *force;  /* n_comp × (2N+1) × n_wheels, N/m */
    const double *sr;         /* n_comp: roughness PSD at Ω_k (m²/Hz) */
    double kappa_max;         /* rad/m */
    const st_at *at;
    size_t n_at;
    const double *slab_shape; /* slab and baseplate points: supported
                               * shapes of the track's bed, shape[k + i n_at]
                               * (mode i at point k; the baseplate part of
                               * the coupled modes at a baseplate point);
                               * NULL if every point is a rail's */
    size_t i0, n_out;         /* output bins (i + ½) δ, i0 ≤ i < i0 + n_out */
    const st_complex *par;    /* NULL, or the parametric excitation
                               * (2N+1) × n_wheels of st_moving_parametric
                               * (P_0 at n = 0: the moving static loads),
                               * added as the deterministic transient's
                               * ESD 2|û_par(f)|² */
    /* A synthesised passage (st_response_rows, docs/RESPONSE.md "Time
     * history"): NULL, or the roughness components' complex amplitudes
     * c_k = sqrt(2 S_r δ) e^{iφ_k} (m), n_comp of them; then spec (rows ×
     * n_at, rows = (i0 + n_out) r of st_response_rows) receives the
     * passage's Fourier transform X(f_i) at every lattice row f_i =
     * (i + ½) δ/r, i < rows: ½ Σ_k [c_k û_k(f_i) + conj(c_k û_k(−f_i))] +
     * û_par(f_i) (m s).  The lattice is refined until its ring holds
     * span_m + the field's decay length (the record does not wrap). */
    const st_complex *amp;
    double span_m;            /* the train and the points' spread (m) */
    st_complex *spec;
} st_response_lattice;

/* esd[i n_at + k] for output bin i0 + i and point k. */
int st_response_esd(const st_track *t, const st_response_lattice *in,
                    double *esd, st_error *err);
/* Lattice rows per output bin (r, odd) st_response_esd uses for in. */
long st_response_rows(const st_track *t, const st_response_lattice *in);

typedef struct {
    double fmin, fmax, df; /* output band and the moving grid's step (Hz) */
    double window_s;       /* passage window T_p (s); 0: the default,
                            * (s_last + 2 L_u)/v, s_last the train's length
                            * from its first to its last wheel */
    int roughness_only;    /* 1: without the parametric excitation (the
                            * moving static loads and their slab- and
                            * fastener-passing harmonics) */
    int time_history;      /* 1: also synthesise a passage (below) */
    unsigned long seed;    /* its roughness phases (GSL mt19937) */
} st_response_opts;

/* Defaults: fmin = fmax = df = 0 (the band has no default: the caller
 * sets it, e.g. from st_case_freq_grid), window_s 0 (the default window),
 * with the parametric excitation, no time history, seed 1. */
void st_response_opts_init(st_response_opts *o);

typedef struct {
    size_t nf, n_at;
    double *f;           /* nf bins (k + ½) δ in [fmin, fmax] */
    double *esd;         /* nf × n_at: displacement ESD per passage, m² s/Hz */
    double *disp, *vel, *accel; /* nf × n_at: PSD over the window = ESD/T_p
                                 * (m²/Hz, (m/s)²/Hz, (m/s²)²/Hz) */
    double window_s;     /* T_p */
    double delta, fL, kappa_max;
    int harmonics;
    int parametric;      /* 1 if the parametric excitation is included */
    size_t n_wheels;
    /* The synthesised passage (time_history; nt = 0 without): one
     * realisation of the roughness (random phases from the seed, the exact
     * ESD amplitudes) plus the deterministic static loads passing, at
     * t = t0 + n dt, n < nt, band-limited to 0..fmax; the first wheel is
     * lead_m before the first point at n = 0 and the last lead_m past the
     * last point at the end (docs/RESPONSE.md "Time history"). */
    size_t nt;
    double dt, t0, lead_m;
    double *th_disp, *th_vel, *th_accel; /* nt × n_at: [n n_at + k], SI */
    double rms_window_s;                 /* 1 s, linear (ISO 2631-1 MTVV) */
    double *rms_accel_max, *rms_vel_max; /* n_at: running-RMS maxima */
    double *peak_disp, *peak_vel, *peak_accel; /* n_at: max |.| */
} st_response;

/* The fixed-point response of the case's train under its roughness and,
 * unless roughness_only, the parametric excitation (st_moving_parametric:
 * the static loads passing, with their harmonics), uncorrelated, so their
 * ESDs add; the moving formulation's solver.harmonics, .doppler,
 * .kappa_max.
 * Points are checked (st_response_check) before anything is computed. */
int st_response_compute(const st_case *c, const st_at *at, size_t n_at,
                        const st_response_opts *o, st_response **out,
                        st_error *err);
void st_response_free(st_response *r);
/* One-third-octave levels of point k over the bands whose edges lie in
 * [f[0], f[nf-1]] (and that receive energy): band index b (st_third_octave_nominal(b) the label),
 * acceleration in dB re 1e-6 m/s² (ISO 1683), velocity in dB re 1e-9 m/s,
 * from the PSD over the window; returns the number of bands (≤ max). */
size_t st_response_bands(const st_response *r, size_t k, int *band,
                         double *accel_db, double *vel_db, size_t max);

#include "slabtrack_end.h"

/* The rest of the API (umbrella): coupled-mode eigen analysis
 * (src/modes), power flow and sweeps (src/power), the time-domain
 * reference solution (src/timedomain). */
#include "slabtrack_modal.h"
#include "slabtrack_power.h"
#include "slabtrack_timedomain.h"

#endif /* SLABTRACK_H */
