/* src/vehicle/vehicle_impl.h — internals of the vehicle and the contact
 * (docs/VEHICLE.md): the constants the public API does not expose, and the
 * Hertz contact patch behind the contact filter. */
#ifndef ST_VEHICLE_IMPL_H
#define ST_VEHICLE_IMPL_H

#include "st_impl.h"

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
