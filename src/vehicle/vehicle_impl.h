/* src/vehicle/vehicle_impl.h — internals of the vehicle and the contact
 * (docs/VEHICLE.md): the constants the public API does not expose, and the
 * Hertz contact patch behind the contact filter. */
#ifndef ST_VEHICLE_IMPL_H
#define ST_VEHICLE_IMPL_H

#include <complex.h>
#include <lapacke.h>

#include "st_impl.h"

/* The vehicle (st_vehicle of slabtrack.h, vehicle.c). */
struct st_vehicle {
    int model;
    size_t n_w, n_dof;
    int bw;               /* half-bandwidth of K, C, M */
    double p0;            /* N, static load per wheel */
    double *offset;       /* n_w, m behind the leading wheel */
    size_t *wdof;         /* n_w, DOF of each wheel */
    double *kb, *cb;      /* (2 bw + 1) × n_dof, band storage */
    double *m;            /* n_dof, diagonal mass */
    double complex *ab;   /* (3 bw + 1) × n_dof, zgbsv band + fill-in */
    double complex *x;    /* n_dof × n_w, right-hand sides / solutions */
    lapack_int *ipiv;     /* n_dof */
};

/* ------------------------------------------- the receptance memo (vehicle_memo.c) */

/* A_W by frequency for one vehicle, kept by a study thread from design to
 * design (the receptance does not depend on the track).  The memo holds a
 * grid of ascending frequencies; st_vehicle_receptance_memo answers a
 * frequency of the grid from the memo (computing it the first time), any
 * other directly.  A memo met with another vehicle (other matrices, other
 * wheels) is emptied and refilled: entries are those st_vehicle_receptance
 * computes for that vehicle, bit for bit.  Not thread safe: one memo per
 * thread. */
typedef struct st_vehicle_memo st_vehicle_memo;

/* A memo over the nf frequencies f (copied); NULL when out of memory. */
st_vehicle_memo *st_vehicle_memo_alloc(const double *f, size_t nf);
void st_vehicle_memo_free(st_vehicle_memo *m);

/* Frequencies of the grid answered from the memo so far (for tests). */
size_t st_vehicle_memo_filled(const st_vehicle_memo *m);

/* st_vehicle_receptance through memo m (NULL: directly). */
int st_vehicle_receptance_memo(st_vehicle *v, st_vehicle_memo *m, double f_hz,
                               double complex *A, st_error *err);

/* Gravity for the static wheel load P_0 = g (M_c/8 + M_b/4 + M_w/2). */
#define ST_GRAVITY 9.81

/* Transverse radius of the rail head crown (m) for the contact patch: the
 * central R300 arc of the CHN60 (and UIC60) head profile.  The wheel tread
 * is taken as conical (no transverse curvature), so the patch is the Hertz
 * ellipse of the rolling radius R against this radius. */
#define ST_RAIL_HEAD_RADIUS 0.3

/* [contact] filter values, in the order of the names table of
 * src/case/case_parse.c ("none", "hertz1d"). */
enum { ST_CONTACT_FILTER_NONE = 0, ST_CONTACT_FILTER_HERTZ1D = 1 };

/* Hertz contact ellipse of a load p0 (N) between a wheel of rolling radius
 * r_wheel and a rail head of transverse radius r_rail (m), both otherwise
 * flat, of combined modulus e_star (Pa; 1/E* = Σ (1 − ν²)/E).  Returns the
 * semi-axes along the rail (*a_x, rolling direction) and across it (*b_y),
 * in m.  ST_EINVAL for non-positive inputs, ST_ENOCONV / ST_ENOMEM from the
 * GSL root solve of the eccentricity. */
int st_contact_patch(double p0, double r_wheel, double r_rail, double e_star,
                     double *a_x, double *b_y, st_error *err);

/* The one-dimensional contact filter on the roughness PSD for a patch of
 * half-length a (m) along the rail with the Hertzian (elliptic) pressure
 * weight: |H|² = (2 J_1(ka) / (ka))², k = 2π/λ.  NaN for λ ≤ 0 or a < 0. */
double st_contact_patch_filter2(double a, double lambda);

#endif /* ST_VEHICLE_IMPL_H */
