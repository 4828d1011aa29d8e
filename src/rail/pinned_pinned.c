/* src/rail/pinned_pinned.c — the closed-form pinned–pinned frequency of
 * the rail, which the coupled-mode labels refer to (the rail element
 * itself: rail_fe.c). */
#include <math.h>

#include "rail_impl.h"

/* w = W sin(kx), ψ = Ψ cos(kx), k = π/len, satisfies the pinned ends; the
 * Timoshenko equations give the 2 × 2 determinant
 *   (κGA k² − ρA ω²)(EI k² + κGA − ρI ω²) − (κGA k)² = 0,
 * a quadratic in ω² whose smaller root is the bending mode. */
double st_timo_pinned_freq(const st_rail_params *r, double len)
{
    double area = r->mass / r->density;
    double ei = r->youngs_modulus * r->second_moment;
    double kga = r->shear_coefficient * r->youngs_modulus /
                 (2.0 * (1.0 + r->poisson_ratio)) * area;
    double ra = r->mass, ri = r->density * r->second_moment;
    double k = M_PI / len, k2 = k * k;
    double qa = ra * ri;
    double qb = -(ra * (ei * k2 + kga) + ri * kga * k2);
    double qc = kga * k2 * ei * k2;
    double disc = sqrt(qb * qb - 4.0 * qa * qc);
    /* smaller root, in the cancellation-free form 2c / (−b + √disc) */
    double w2 = 2.0 * qc / (-qb + disc);
    return sqrt(w2) / (2.0 * M_PI);
}
