/* src/rail/timoshenko.c — exact dynamic stiffness of a Timoshenko rail
 * segment (MODEL.md §1).
 *
 * Free harmonic motion w = W e^{σx}, ψ = Ψ e^{σx} of
 *     κGA (w'' − ψ') + ρA ω² w = 0,   EI ψ'' + κGA (w' − ψ) + ρI ω² ψ = 0
 * needs  EI κGA σ⁴ + ω²(κGA ρI + ρA EI) σ² + ρA ω² (ρI ω² − κGA) = 0,
 * four roots ±s1, ±s2.  Instead of the textbook sin/cos/sinh/cosh basis,
 * whose hyperbolic terms grow like e^{sL} and cancel catastrophically, each
 * root pair contributes the two *decaying* functions e^{−s x} (anchored at
 * the left end) and e^{s (x − L)} (anchored at the right end), Re s ≥ 0.
 * All entries of the end-value matrix D and end-force matrix F are then
 * bounded by one, and K = F D⁻¹ is computed by one 4×4 LU solve
 * (st_small_zsolve: partial pivoting, as LAPACK).
 *
 * With W = κGA σ the amplitudes are polynomial in σ, no division:
 *     Ψ = κGA σ² + ρA ω²,  Q = κGA (w' − ψ) = −κGA ρA ω²,  M = EI ψ' = EI σ Ψ.
 * Nodal forces: (−Q, −M) at x = 0 and (Q, M) at x = L.
 *
 * The amplitudes depend on the frequency only, the end values on the
 * length: st_rail_wave_at computes the first once for the many lengths
 * of a frequency (st_rail_wave_segment), st_timoshenko_segment both.
 *
 * D is singular at the clamped–clamped resonances of the segment (a free
 * motion with zero end displacements): the stiffness has poles there.  The
 * solvers keep every segment shorter than st_rail_max_segment(), so that its
 * first clamped–clamped resonance lies well above the band. */
#include <math.h>

#include "rail_impl.h"

#define ST_SEG_KL_FACTOR 1.4 /* segment rule: k ℓ ≤ π / factor */

typedef struct {
    double complex ei, kga; /* complex EI(1+iη), κGA(1+iη) */
    double ra, ri;          /* ρA, ρI */
} rail_props;

static rail_props props(const st_rail_params *r)
{
    double area = r->mass / r->density;
    double g = r->youngs_modulus / (2.0 * (1.0 + r->poisson_ratio));
    double complex loss = 1.0 + I * r->loss_factor;
    rail_props p = {r->youngs_modulus * r->second_moment * loss,
                    r->shear_coefficient * g * area * loss, r->mass,
                    r->density * r->second_moment};
    return p;
}

/* Roots S = σ² of a S² + b S + c = 0, in the cancellation-free form. */
static void roots_s2(const rail_props *p, double omega, double complex S[2])
{
    double w2 = omega * omega;
    double complex a = p->ei * p->kga;
    double complex b = w2 * (p->kga * p->ri + p->ra * p->ei);
    double complex c = p->ra * w2 * (p->ri * w2 - p->kga);
    double complex sq = csqrt(b * b - 4.0 * a * c);
    if (creal(conj(b) * sq) < 0.0)
        sq = -sq;
    double complex q = -0.5 * (b + sq);
    S[0] = q / a;
    S[1] = c / q;
}

void st_rail_wavenumbers(const st_rail_params *r, double omega,
                         double complex s[2])
{
    rail_props p = props(r);
    double complex S[2];
    roots_s2(&p, omega, S);
    for (int j = 0; j < 2; j++)
        s[j] = csqrt(S[j]); /* principal root: Re s >= 0 */
}

void st_rail_wave_at(const st_rail_params *r, double omega, st_rail_wave *w)
{
    rail_props p = props(r);
    w->omega = omega;
    st_rail_wavenumbers(r, omega, w->s);
    /* Basis k = 0..3: σ = −s1 (left), +s1 (right), −s2, +s2. */
    for (int k = 0; k < 4; k++) {
        double complex sig = (k % 2 == 0) ? -w->s[k / 2] : w->s[k / 2];
        w->W[k] = p.kga * sig;
        w->Psi[k] = p.kga * sig * sig + p.ra * omega * omega;
        w->M[k] = p.ei * sig * w->Psi[k];
    }
    w->Q = -p.kga * p.ra * omega * omega;
}

int st_rail_wave_segment(const st_rail_wave *w, double len,
                         double complex K[16], st_error *err)
{
    double omega = w->omega;
    if (!(len > 0.0) || !(omega > 0.0))
        ST_ERROR(err, ST_EINVAL, "timoshenko segment: length %g m and "
                 "omega %g rad/s must be positive", len, omega);
    /* Columns k = 0..3: σ = −s1 (left), +s1 (right), −s2, +s2. */
    double complex Dt[16], Ft[16]; /* transposed: row k = basis function k */
    double complex far[2] = {cexp(-w->s[0] * len), cexp(-w->s[1] * len)};
    double complex Q = w->Q;
    for (int k = 0; k < 4; k++) {
        double complex e = far[k / 2]; /* value at the far end */
        double complex f0 = (k % 2 == 0) ? 1.0 : e; /* f_k(0) */
        double complex fl = (k % 2 == 0) ? e : 1.0; /* f_k(L) */
        double complex W = w->W[k], Psi = w->Psi[k], M = w->M[k];
        /* Dᵀ(k, :) = (w0, ψ0, wL, ψL) of function k; same for Fᵀ. */
        Dt[k + 0 * 4] = W * f0;
        Dt[k + 1 * 4] = Psi * f0;
        Dt[k + 2 * 4] = W * fl;
        Dt[k + 3 * 4] = Psi * fl;
        Ft[k + 0 * 4] = -Q * f0;
        Ft[k + 1 * 4] = -M * f0;
        Ft[k + 2 * 4] = Q * fl;
        Ft[k + 3 * 4] = M * fl;
    }
    /* K = F D⁻¹  <=>  Dᵀ Kᵀ = Fᵀ (zgesv's elimination without its call
     * overhead, which was two thirds of a segment's cost). */
    if (st_small_zsolve(4, Dt, 4, Ft) != 0)
        ST_ERROR(err, ST_ESING, "timoshenko segment of %.4g m at %.6g Hz: "
                 "singular end-value matrix (clamped-clamped resonance)",
                 len, omega / (2.0 * M_PI));
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            K[i + 4 * j] = Ft[j + 4 * i];
    /* Symmetrise: the exact matrix is symmetric, rounding is not. */
    for (int i = 0; i < 4; i++)
        for (int j = i + 1; j < 4; j++) {
            double complex m = 0.5 * (K[i + 4 * j] + K[j + 4 * i]);
            K[i + 4 * j] = K[j + 4 * i] = m;
        }
    for (int i = 0; i < 16; i++)
        if (!isfinite(creal(K[i])) || !isfinite(cimag(K[i])))
            ST_ERROR(err, ST_ENAN, "timoshenko segment of %.4g m at %.6g Hz:"
                     " non-finite stiffness", len, omega / (2.0 * M_PI));
    return ST_OK;
}

int st_timoshenko_segment(const st_rail_params *r, double omega, double len,
                          double complex K[16], st_error *err)
{
    if (!(len > 0.0) || !(omega > 0.0))
        ST_ERROR(err, ST_EINVAL, "timoshenko segment: length %g m and "
                 "omega %g rad/s must be positive", len, omega);
    st_rail_wave w;
    st_rail_wave_at(r, omega, &w);
    return st_rail_wave_segment(&w, len, K, err);
}

/* The first clamped–clamped resonance of a segment comes near k·ℓ ≈ 4.7
 * for an Euler beam (k the propagating wavenumber), and earlier relative to
 * k with shear.  Keeping k(f)·ℓ ≤ π/1.4 at the top of the band puts it
 * above 1.49 f up to 5 kHz for the reference rail (tests/test_rail.c checks
 * the margin > 1.3 at 1, 2.5 and 5 kHz). */
double st_rail_max_segment(const st_rail_params *r, double f_hz)
{
    double complex s[2];
    st_rail_wavenumbers(r, 2.0 * M_PI * (f_hz > 1.0 ? f_hz : 1.0), s);
    double k = fmax(fabs(cimag(s[0])), fabs(cimag(s[1])));
    if (k < fabs(creal(s[0])))
        k = fabs(creal(s[0]));
    return M_PI / (ST_SEG_KL_FACTOR * k);
}
