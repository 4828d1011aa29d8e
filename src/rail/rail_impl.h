/* src/rail/rail_impl.h — rail internals shared with the finite models. */
#ifndef ST_RAIL_IMPL_H
#define ST_RAIL_IMPL_H

#include "st_impl.h"

/* Timoshenko beam element of length h: stiffness K and consistent mass M
 * (translational + rotary inertia), DOFs (w0, ψ0, w1, ψ1), 4 × 4
 * column-major.  ei (N m²), kga (N), rho_a (kg/m), rho_i (kg m), h (m). */
void st_timo_element(double ei, double kga, double rho_a, double rho_i,
                     double h, double K[16], double M[16]);

/* timoshenko.c: the exact segment stiffness (st_timoshenko_segment) in
 * its frequency part — the wavenumbers and the amplitudes of the four
 * decaying basis functions, which do not depend on the length — and its
 * length part, for callers that need many lengths at one frequency (the
 * split segments of a receptance sweep's points).  The two in a row give
 * st_timoshenko_segment's bits. */
typedef struct {
    double omega;
    double complex s[2];              /* wavenumbers, Re s ≥ 0 */
    double complex W[4], Psi[4], M[4]; /* basis k: σ = −s1, +s1, −s2, +s2 */
    double complex Q;                 /* shear force, the same for all k */
} st_rail_wave;
void st_rail_wave_at(const st_rail_params *r, double omega, st_rail_wave *w);
int st_rail_wave_segment(const st_rail_wave *w, double len,
                         double complex K[16], st_error *err);

/* pinned_pinned.c */
/* Lowest natural frequency (Hz) of a simply supported (pinned–pinned)
 * uniform Timoshenko beam of length len, closed form (the rail's
 * pinned–pinned frequency for len = d).  Real moduli. */
double st_timo_pinned_freq(const st_rail_params *r, double len);

#endif /* ST_RAIL_IMPL_H */
