/* src/rail/rail_impl.h — rail internals shared with the finite models. */
#ifndef ST_RAIL_IMPL_H
#define ST_RAIL_IMPL_H

#include "st_impl.h"

/* Timoshenko beam element of length h: stiffness K and consistent mass M
 * (translational + rotary inertia), DOFs (w0, ψ0, w1, ψ1), 4 × 4
 * column-major.  ei (N m²), kga (N), rho_a (kg/m), rho_i (kg m), h (m). */
void st_timo_element(double ei, double kga, double rho_a, double rho_i,
                     double h, double K[16], double M[16]);

/* pinned_pinned.c */
/* Lowest natural frequency (Hz) of a simply supported (pinned–pinned)
 * uniform Timoshenko beam of length len, closed form (the rail's
 * pinned–pinned frequency for len = d).  Real moduli. */
double st_timo_pinned_freq(const st_rail_params *r, double len);

#endif /* ST_RAIL_IMPL_H */
