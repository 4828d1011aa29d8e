/* tests/test_vehicle.c — the vehicle receptance and the contact against
 * hand values, closed forms and exact identities:
 *  - P_0 and k_H of the reference case (MODEL.md §9 hand values);
 *  - `wheel` model vs the closed form 1/(k_1 + iωc_1 − ω²M_w/2);
 *  - train: wheel offsets, reciprocity, passivity (−Im A_W ≥ 0 as a
 *    matrix), the low-frequency limit of a free car (its four zero modes:
 *    bounce, pitch, each bogie's pitch with its wheels; exact as ω → 0),
 *    the natural frequencies of a car with its wheels fixed (2-DOF hand
 *    formulas: A_W is singular there), the
 *    high-frequency unsprung-mass limit, and uncoupled cars;
 *  - the receptance memo of a study thread (vehicle_memo.c): the wheel
 *    model's closed form through it, entries equal to the direct solve bit
 *    for bit, frequencies off its grid solved directly, and a memo met by
 *    another vehicle emptied (its entries that vehicle's);
 *  - contact patch: circular closed form, the ellipse against Hertz's
 *    integral relations (GSL quadrature), the filter's long-wave limit,
 *    first zero and first side lobe. */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <lapacke.h>

#include "slabtrack.h"
#include "st_test.h"
#include "../src/vehicle/vehicle_impl.h"

#define NW_MAX 16
#define G_ACC 9.81

static st_vehicle *make(const st_case *c)
{
    st_vehicle *v = NULL;
    st_error err;
    if (st_vehicle_alloc(c, &v, &err) != ST_OK) {
        st_test_true(0, "st_vehicle_alloc: %s", err.msg);
        return NULL;
    }
    return v;
}

static int recept(st_vehicle *v, double f, double complex *A)
{
    st_error err;
    int st = st_vehicle_receptance(v, f, A, &err);
    if (st != ST_OK)
        st_test_true(0, "st_vehicle_receptance(%g Hz): %s", f, err.msg);
    return st;
}

static double max_abs(const double complex *A, size_t n)
{
    double m = 0;
    for (size_t i = 0; i < n * n; i++)
        m = fmax(m, cabs(A[i]));
    return m;
}

static void test_static_load_and_hertz(void)
{
    st_case c;
    st_case_reference(&c);
    st_vehicle *v = make(&c);
    if (!v)
        return;
    double p0 = st_vehicle_static_load(v);
    st_test_rel(p0, 65.7e3, 1e-3, "P_0 of the reference vs MODEL.md 65.7 kN");
    /* 9.81 (40000/8 + 3300/4 + 1750/2) = 9.81 * 6700 by hand. */
    st_test_rel(p0, 65727.0, 1e-12, "P_0 vs hand 9.81 * 6700 N");
    double kh = st_contact_hertz_stiffness(p0, c.vehicle.wheel_radius);
    st_test_rel(kh, 1.17e9, 5e-3, "k_H of the reference vs MODEL.md 1.17 GN/m");
    st_test_rel(st_contact_stiffness(&c, p0), kh, 1e-15,
                "st_contact_stiffness with contact.stiffness = 0 is Hertz");
    c.contact.stiffness = 2.385e9;
    st_test_rel(st_contact_stiffness(&c, p0), 2.385e9, 1e-15,
                "st_contact_stiffness uses contact.stiffness > 0");
    st_test_true(isnan(st_contact_hertz_stiffness(-1.0, 0.43)),
                 "k_H of a negative load is NaN");
    st_vehicle_free(v);

    c.vehicle.model = ST_VEHICLE_WHEEL;
    v = make(&c);
    if (!v)
        return;
    st_test_rel(st_vehicle_static_load(v), 65727.0, 1e-12,
                "P_0 of the wheel model (same vehicle)");
    st_vehicle_free(v);
}

static void test_wheel_model(void)
{
    st_case c;
    st_case_reference(&c);
    c.vehicle.model = ST_VEHICLE_WHEEL;
    st_vehicle *v = make(&c);
    if (!v)
        return;
    st_test_true(st_vehicle_n_wheels(v) == 1 &&
                     st_vehicle_wheel_offsets(v)[0] == 0.0,
                 "wheel model: one wheel at offset 0");
    const double f[] = {0.7, 7.3, 25.6, 118.4, 1234.5, 2000.0};
    const st_vehicle_params *p = &c.vehicle;
    for (size_t i = 0; i < sizeof f / sizeof f[0]; i++) {
        double w = 2 * M_PI * f[i];
        double complex ref = 1.0 / (p->primary_stiffness +
                                    I * w * p->primary_damping -
                                    w * w * 0.5 * p->wheelset_mass);
        double complex a;
        if (recept(v, f[i], &a) != ST_OK)
            break;
        st_test_le(cabs(a - ref) / cabs(ref), 1e-12,
                   "wheel model |alpha - 1/(k1 + i w c1 - w^2 Mw/2)|/|ref| at "
                   "%g Hz (ref %.6e%+.6ei m/N)", f[i], creal(ref), cimag(ref));
    }
    st_vehicle_free(v);
}


/* ------------------------------------------------------------- train */

static void test_train_offsets(void)
{
    st_case c;
    st_case_reference(&c);
    st_vehicle *v = make(&c);
    if (!v)
        return;
    /* Hand: a = 2.5, L_b = 17.5, d_c = 5; car 2 starts at 20 + 5. */
    const double ref[8] = {0, 2.5, 17.5, 20, 25, 27.5, 42.5, 45};
    const double *s = st_vehicle_wheel_offsets(v);
    double e = 0;
    for (int j = 0; j < 8; j++)
        e = fmax(e, fabs(s[j] - ref[j]));
    st_test_true(st_vehicle_n_wheels(v) == 8, "2 cars: 8 wheels (got %zu)",
                 st_vehicle_n_wheels(v));
    st_test_abs(e, 0.0, 1e-12, "2 cars: max |s_j - hand offset| (m)");
    st_vehicle_free(v);
}

/* Reciprocity A = Aᵀ and passivity: Im A ≤ 0 as a matrix (the power
 * ½ Re(F^H iω A F) = −½ ω F^H (Im A) F fed in by any complex forces F is
 * ≥ 0), so the largest eigenvalue of Im A (LAPACKE_dsyev) is ≤ 0. */
static void test_reciprocity_passivity(void)
{
    st_case c;
    st_case_reference(&c);
    st_vehicle *v = make(&c);
    if (!v)
        return;
    size_t n = st_vehicle_n_wheels(v);
    double complex A[NW_MAX * NW_MAX];
    double im[NW_MAX * NW_MAX], ev[NW_MAX];
    double recip = 0, eig = -INFINITY, diag = -INFINITY;
    for (int k = 0; k < 41; k++) {
        double f = 0.1 * pow(2e4, k / 40.0); /* 0.1 .. 2000 Hz */
        if (recept(v, f, A) != ST_OK)
            break;
        double m = max_abs(A, n);
        for (size_t i = 0; i < n; i++) {
            diag = fmax(diag, cimag(A[i + i * n]) / cabs(A[i + i * n]));
            for (size_t j = 0; j < n; j++) {
                recip = fmax(recip, cabs(A[i + j * n] - A[j + i * n]) / m);
                im[i + j * n] = 0.5 * (cimag(A[i + j * n]) + cimag(A[j + i * n]));
            }
        }
        if (LAPACKE_dsyev(LAPACK_COL_MAJOR, 'N', 'U', (lapack_int)n, im,
                          (lapack_int)n, ev) != 0) {
            st_test_true(0, "LAPACKE_dsyev failed");
            break;
        }
        eig = fmax(eig, ev[n - 1] / m);
    }
    st_test_le(recip, 1e-12, "2 cars, 0.1-2000 Hz: max |A_ij - A_ji| / max|A|");
    st_test_le(diag, 0.0, "2 cars: max Im A_ii / |A_ii| (passive: <= 0)");
    st_test_le(eig, 1e-14, "2 cars: max eigenvalue of Im A / max|A| "
               "(passive: <= 0 up to rounding)");
    st_vehicle_free(v);
}

/* A free car has four zero-frequency modes: bounce, pitch, and the pitch
 * of each bogie carrying its two wheels (a half-wheelset hangs on one
 * primary spring, so nothing resists that motion until the wheels stand on
 * the rail).  With Φ these modes (built here by hand from the bodies), the
 * wheel receptance of the free car tends to
 *     −ω² A_W → Φ_w G⁻¹ Φ_wᵀ,   G = Φᵀ M Φ  (4 × 4 generalised mass),
 * Φ_w the wheel rows, with a relative error O(ω²/ω_1²), ω_1 the lowest
 * elastic mode (0.7 Hz).  A special case by hand: unit forces on the four
 * wheels excite the bounce only, every wheel moves −4/(ω² M),
 * M = M_c/2 + M_b + 2 M_w. */
typedef struct {
    double m, j, s; /* mass, pitch inertia (half body), centre offset */
    int bogie;      /* 0/1 for a bogie or its wheels, −1 for the carbody */
    int wheel;
} body;

static void zero_mode(const body *b, int k, double sbar, const double sb[2],
                      double *z, double *th)
{
    *z = *th = 0;
    if (k == 0) {
        *z = 1;
    } else if (k == 1) {
        *z = b->s - sbar;
        *th = 1;
    } else if (b->bogie == k - 2) {
        *z = b->wheel ? b->s - sb[k - 2] : 0.0;
        *th = b->wheel ? 0.0 : 1.0;
    }
}

/* The limit matrix L = Φ_w G⁻¹ Φ_wᵀ (4 × 4) of one car. */
static int zero_mode_limit(const st_vehicle_params *p, double L[16])
{
    const double a = p->wheelbase, lb = p->bogie_distance, sbar = 0.5 * (lb + a);
    const double sb[2] = {0.5 * a, lb + 0.5 * a}, sw[4] = {0, a, lb, lb + a};
    body bd[7] = {{0.5 * p->carbody_mass, 0.5 * p->carbody_pitch_inertia, sbar, -1, 0},
                  {0.5 * p->bogie_mass, 0.5 * p->bogie_pitch_inertia, sb[0], 0, 0},
                  {0.5 * p->bogie_mass, 0.5 * p->bogie_pitch_inertia, sb[1], 1, 0}};
    for (int w = 0; w < 4; w++)
        bd[3 + w] = (body){0.5 * p->wheelset_mass, 0.0, sw[w], w / 2, 1};
    double G[16] = {0}, phiw[16], x[16];
    for (int k = 0; k < 4; k++)
        for (int l = 0; l < 4; l++)
            for (int n = 0; n < 7; n++) {
                double zk, tk, zl, tl;
                zero_mode(&bd[n], k, sbar, sb, &zk, &tk);
                zero_mode(&bd[n], l, sbar, sb, &zl, &tl);
                G[k + 4 * l] += bd[n].m * zk * zl + bd[n].j * tk * tl;
            }
    for (int i = 0; i < 4; i++)
        for (int k = 0; k < 4; k++) {
            double z, th;
            zero_mode(&bd[3 + i], k, sbar, sb, &z, &th);
            phiw[i + 4 * k] = z;
            x[k + 4 * i] = z; /* Φ_wᵀ */
        }
    lapack_int ipiv[4];
    if (LAPACKE_dgesv(LAPACK_COL_MAJOR, 4, 4, G, 4, ipiv, x, 4) != 0)
        return -1;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            L[i + 4 * j] = 0;
            for (int k = 0; k < 4; k++)
                L[i + 4 * j] += phiw[i + 4 * k] * x[k + 4 * j];
        }
    return 0;
}

/* Max errors over the cars of v at f: the bounce special case (relative)
 * and −ω² A_W against L (relative to max |L|). */
static void low_frequency_errors(st_vehicle *v, const st_vehicle_params *p,
                                 double f, double *e_b, double *e_l)
{
    size_t n = st_vehicle_n_wheels(v);
    double complex A[NW_MAX * NW_MAX];
    double L[16];
    *e_b = *e_l = INFINITY;
    if (recept(v, f, A) != ST_OK || zero_mode_limit(p, L) != 0)
        return;
    const double w2 = pow(2 * M_PI * f, 2);
    const double mass = 0.5 * p->carbody_mass + p->bogie_mass + 2 * p->wheelset_mass;
    double lmax = 0;
    for (int i = 0; i < 16; i++)
        lmax = fmax(lmax, fabs(L[i]));
    *e_b = *e_l = 0;
    for (size_t j0 = 0; j0 < n; j0 += 4)
        for (size_t i = 0; i < 4; i++) {
            double complex ub = 0;
            for (size_t j = 0; j < 4; j++) {
                double complex aij = A[j0 + i + (j0 + j) * n];
                ub += aij;
                *e_l = fmax(*e_l, cabs(-w2 * aij - L[i + 4 * j]) / lmax);
            }
            double rb = -4.0 / (w2 * mass);
            *e_b = fmax(*e_b, cabs(ub - rb) / fabs(rb));
        }
}

static void test_low_frequency(void)
{
    for (int cars = 1; cars <= 2; cars++) {
        st_case c;
        st_case_reference(&c);
        c.vehicle.n_cars = cars;
        st_vehicle *v = make(&c);
        if (!v)
            return;
        double eb1, el1, eb2, el2;
        low_frequency_errors(v, &c.vehicle, 1e-2, &eb1, &el1);
        low_frequency_errors(v, &c.vehicle, 1e-3, &eb2, &el2);
        st_test_note("%d car(s): zero-mode limit error at 0.01 Hz: bounce "
                     "%.2e, full %.2e; at 0.001 Hz: %.2e, %.2e (expected "
                     "~f^2)", cars, eb1, el1, eb2, el2);
        st_test_le(eb2, 1e-4, "%d car(s), 0.001 Hz: bounce sum_j A_ij vs "
                   "-4/(w^2 M_half), max rel err", cars);
        st_test_le(el2, 1e-4, "%d car(s), 0.001 Hz: -w^2 A_W vs Phi_w G^-1 "
                   "Phi_w^T (4 zero modes per car), max err / max|L|", cars);
        st_test_le(el2 / el1, 0.03, "%d car(s): the error falls ~f^2 (ratio "
                   "0.001/0.01 Hz; f^2 gives 0.01)", cars);
        st_vehicle_free(v);
    }
}

/* Roots ω² of the 2-DOF system: body m_1 on two springs k_2 to a pair of
 * frames m_2 (each on 2 k_1 to ground), the pair moving together:
 * det([2k2, −2k2; −2k2, 2k2 + 4k1] − λ diag(m1, 2 m2)) = 0. */
static void two_mass_roots(double m1, double m2, double k1, double k2,
                           double lam[2])
{
    double qa = 2 * m1 * m2, qb = -(m1 * (2 * k2 + 4 * k1) + 4 * m2 * k2);
    double qc = 8 * k1 * k2, sq = sqrt(qb * qb - 4 * qa * qc);
    lam[0] = 2 * qc / (-qb + sq); /* the small root without cancellation */
    lam[1] = (-qb + sq) / (2 * qa);
}

/* min |eig| / max |eig| of the real symmetric (undamped) A_W. */
static double singularity(st_vehicle *v, double f)
{
    double complex A[NW_MAX * NW_MAX];
    double r[NW_MAX * NW_MAX], ev[NW_MAX];
    size_t n = st_vehicle_n_wheels(v);
    if (recept(v, f, A) != ST_OK)
        return INFINITY;
    for (size_t i = 0; i < n * n; i++)
        r[i] = creal(A[i]);
    if (LAPACKE_dsyev(LAPACK_COL_MAJOR, 'N', 'U', (lapack_int)n, r,
                      (lapack_int)n, ev) != 0)
        return INFINITY;
    double lo = INFINITY, hi = 0;
    for (size_t i = 0; i < n; i++) {
        lo = fmin(lo, fabs(ev[i]));
        hi = fmax(hi, fabs(ev[i]));
    }
    return lo / hi;
}

/* With its wheels held, an undamped car has the modes of MODEL.md's bodies
 * on their springs, by hand: bogie pitch ω² = 2 k1 (a/2)² / (J_b/2) (bogie
 * pitch is not coupled: the secondary acts at the bogie centre); carbody
 * bounce with the bogies in phase and carbody pitch with the bogies in
 * anti-phase are the 2-DOF systems of two_mass_roots with m_1 = M_c/2, and
 * m_1 = (J_c/2)/(L_b/2)².  There the condensed wheel stiffness has a pole,
 * so A_W = (wheel block of D⁻¹) is singular: min|eig|/max|eig| = 0. */
static void test_wheels_fixed_modes(void)
{
    st_case c;
    st_case_reference(&c);
    c.vehicle.n_cars = 1;
    c.vehicle.primary_damping = 0;
    c.vehicle.secondary_damping = 0;
    st_vehicle *v = make(&c);
    if (!v)
        return;
    const st_vehicle_params *p = &c.vehicle;
    double lam[5], mb = 0.5 * p->bogie_mass;
    two_mass_roots(0.5 * p->carbody_mass, mb, p->primary_stiffness,
                   p->secondary_stiffness, lam);
    two_mass_roots(0.5 * p->carbody_pitch_inertia / pow(0.5 * p->bogie_distance, 2),
                   mb, p->primary_stiffness, p->secondary_stiffness, lam + 2);
    lam[4] = p->primary_stiffness * p->wheelbase * p->wheelbase /
             p->bogie_pitch_inertia;
    const char *what[5] = {"carbody bounce", "bogie bounce (in phase)",
                           "carbody pitch", "bogie bounce (anti-phase)",
                           "bogie pitch"};
    for (int k = 0; k < 5; k++) {
        double f = sqrt(lam[k]) / (2 * M_PI);
        double s0 = singularity(v, f), s1 = singularity(v, 1.01 * f);
        st_test_le(s0, 1e-9, "wheels fixed, %s at %.6g Hz (hand): "
                   "min|eig A_W|/max|eig A_W| (vs %.2e at 1.01 f)",
                   what[k], f, s1);
        st_test_true(s1 > 1e-4, "  ... and A_W is regular 1 %% off it "
                     "(ratio %.2e > 1e-4)", s1);
    }
    st_vehicle_free(v);
}

/* Far above the suspension, the wheel is its mass: A_ii → −1/(ω² M_w/2);
 * with the bogie at rest, 1/(k_1 + iωc_1 − ω² M_w/2). */
static void test_high_frequency(void)
{
    st_case c;
    st_case_reference(&c);
    st_vehicle *v = make(&c);
    if (!v)
        return;
    size_t n = st_vehicle_n_wheels(v);
    double complex A[NW_MAX * NW_MAX];
    const st_vehicle_params *p = &c.vehicle;
    double f = 2000, w = 2 * M_PI * f, m = 0.5 * p->wheelset_mass;
    if (recept(v, f, A) == ST_OK) {
        double e1 = 0, e2 = 0;
        double complex r2 = 1.0 / (p->primary_stiffness +
                                   I * w * p->primary_damping - w * w * m);
        for (size_t i = 0; i < n; i++) {
            e1 = fmax(e1, cabs(A[i + i * n] + 1.0 / (w * w * m)) * w * w * m);
            e2 = fmax(e2, cabs(A[i + i * n] - r2) / cabs(r2));
        }
        st_test_le(e1, 1e-2, "2000 Hz: max_i |A_ii + 1/(w^2 Mw/2)| rel");
        st_test_le(e2, 1e-5, "2000 Hz: max_i |A_ii - 1/(k1 + i w c1 - w^2 "
                   "Mw/2)| rel (bogie at rest)");
    }
    st_vehicle_free(v);
}

/* Uncoupled cars: the two-car A_W is block diagonal, each block the
 * one-car A_W (identical cars). */
static void test_uncoupled_cars(void)
{
    st_case c1, c2;
    st_case_reference(&c1);
    c1.vehicle.n_cars = 1;
    st_case_reference(&c2);
    c2.vehicle.n_cars = 2;
    st_vehicle *v1 = make(&c1), *v2 = make(&c2);
    double complex A1[16], A2[64];
    const double f[] = {0.37, 3.1, 57.0, 880.0};
    double eb = 0, ec = 0;
    for (size_t k = 0; v1 && v2 && k < sizeof f / sizeof f[0]; k++) {
        if (recept(v1, f[k], A1) != ST_OK || recept(v2, f[k], A2) != ST_OK)
            break;
        double m = max_abs(A1, 4);
        for (int i = 0; i < 8; i++)
            for (int j = 0; j < 8; j++) {
                double complex a = A2[i + 8 * j];
                if (i / 4 == j / 4)
                    eb = fmax(eb, cabs(a - A1[i % 4 + 4 * (j % 4)]) / m);
                else
                    ec = fmax(ec, cabs(a) / m);
            }
    }
    st_test_le(eb, 1e-14, "2 cars vs 1 car: max |block - one-car A_W| / max|A|");
    st_test_le(ec, 0.0, "2 cars: max |cross-car A_ij| / max|A| (uncoupled)");
    st_vehicle_free(v1);
    st_vehicle_free(v2);
}

static void expect_alloc_error(st_case *c, const char *what)
{
    st_vehicle *v = (st_vehicle *)&v;
    st_error err;
    int st = st_vehicle_alloc(c, &v, &err);
    st_test_true(st == ST_EINVAL && v == NULL, "%s: ST_EINVAL, *out = NULL "
                 "(\"%s\")", what, st == ST_OK ? "" : err.msg);
    st_vehicle_free(st == ST_OK ? v : NULL);
}

static void test_errors(void)
{
    st_case c;
    st_case_reference(&c);
    c.vehicle.n_cars = 0;
    expect_alloc_error(&c, "n_cars = 0");
    st_case_reference(&c);
    c.vehicle.bogie_mass = -3300;
    expect_alloc_error(&c, "negative bogie mass");
    st_case_reference(&c);
    c.vehicle.bogie_distance = 2.0;
    expect_alloc_error(&c, "bogie distance < wheelbase");
    st_case_reference(&c);
    c.vehicle.model = 7;
    expect_alloc_error(&c, "unknown model");
    st_vehicle_free(NULL);

    st_case_reference(&c);
    st_vehicle *v = make(&c);
    if (!v)
        return;
    double complex A[64];
    st_error err;
    const double bad[] = {0.0, -5.0, NAN};
    for (int k = 0; k < 3; k++)
        st_test_true(st_vehicle_receptance(v, bad[k], A, &err) == ST_EINVAL,
                     "receptance at f = %g Hz: ST_EINVAL", bad[k]);
    st_vehicle_free(v);
}

/* ----------------------------------------------------------- contact */

static double e_star_of(const st_case *c)
{
    double nu = c->rail.poisson_ratio;
    return c->rail.youngs_modulus / (2 * (1 - nu * nu));
}

typedef struct {
    double a2, b2;
    int along_x;
} hertz_integrand;

/* Hertz's integral form of the relative curvatures of the ellipse (a, b)
 * under P (w = u²):  A = (3P/4πE*) ∫ 2 du / ((a²+u²)^{3/2} (b²+u²)^{1/2}),
 * B likewise with the powers swapped. */
static double hertz_f(double u, void *par)
{
    const hertz_integrand *h = par;
    double pa = h->a2 + u * u, pb = h->b2 + u * u;
    return 2.0 / (sqrt(pa * pb) * (h->along_x ? pa : pb));
}

static double hertz_curvature(double p, double e_star, double a, double b,
                              int along_x)
{
    hertz_integrand h = {a * a, b * b, along_x};
    gsl_function f = {hertz_f, &h};
    gsl_integration_workspace *w = gsl_integration_workspace_alloc(200);
    double r = NAN, abserr;
    if (w && gsl_integration_qagiu(&f, 0.0, 0.0, 1e-12, 200, w, &r, &abserr))
        r = NAN;
    gsl_integration_workspace_free(w);
    return 3 * p / (4 * M_PI * e_star) * r;
}

static void test_contact_patch(void)
{
    st_case c;
    st_case_reference(&c);
    double p = 65727.0, es = e_star_of(&c), a, b;
    st_error err;
    if (st_contact_patch(p, 0.43, 0.43, es, &a, &b, &err) == ST_OK) {
        double ref = cbrt(3 * p * 0.43 / (4 * es));
        st_test_rel(a, ref, 1e-12, "circular patch (R = R' = 0.43 m): a vs "
                    "(3PR/4E*)^(1/3)");
        st_test_rel(b, ref, 1e-12, "circular patch: b vs (3PR/4E*)^(1/3)");
    }
    if (st_contact_patch(p, 0.43, ST_RAIL_HEAD_RADIUS, es, &a, &b, &err) !=
        ST_OK) {
        st_test_true(0, "st_contact_patch: %s", err.msg);
        return;
    }
    st_test_note("reference patch: a = %.4f mm along the rail, b = %.4f mm "
                 "across (2a = %.2f mm)", 1e3 * a, 1e3 * b, 2e3 * a);
    st_test_rel(hertz_curvature(p, es, a, b, 1), 0.5 / 0.43, 1e-9,
                "ellipse: Hertz integral for A vs 1/(2 R_wheel)");
    st_test_rel(hertz_curvature(p, es, a, b, 0), 0.5 / ST_RAIL_HEAD_RADIUS,
                1e-9, "ellipse: Hertz integral for B vs 1/(2 R_rail)");
    st_test_le(fabs(2 * a - 12.5e-3), 2.5e-3, "reference 2a within "
               "ROUGHNESS.md's 10-15 mm: |2a - 12.5 mm| (m)");
    double a2, b2;
    if (st_contact_patch(p, ST_RAIL_HEAD_RADIUS, 0.43, es, &a2, &b2, &err) ==
        ST_OK)
        st_test_true(fabs(a2 - b) < 1e-15 && fabs(b2 - a) < 1e-15,
                     "swapped radii swap the semi-axes");
    st_test_true(st_contact_patch(-p, 0.43, 0.3, es, &a, &b, &err) == ST_EINVAL,
                 "patch of a negative load: ST_EINVAL");
}

static void test_contact_filter(void)
{
    st_case c;
    st_case_reference(&c);
    double p = 65727.0, a, b;
    st_error err;
    st_test_true(st_contact_filter2(&c, p, 0.004) == 1.0,
                 "filter = none: |H|^2 = 1 at 4 mm");
    c.contact.filter = ST_CONTACT_FILTER_HERTZ1D;
    if (st_contact_patch(p, c.vehicle.wheel_radius, ST_RAIL_HEAD_RADIUS,
                         e_star_of(&c), &a, &b, &err) != ST_OK)
        return;
    /* Long waves: 2J1(x)/x = 1 − x²/8 + x⁴/192 − x⁶/9216 + … (A&S 9.1.10). */
    const double lam[] = {2.0, 1.0, 0.5};
    for (int k = 0; k < 3; k++) {
        double x = 2 * M_PI * a / lam[k];
        double h = 1 - x * x / 8 + pow(x, 4) / 192 - pow(x, 6) / 9216;
        double got = st_contact_filter2(&c, p, lam[k]);
        if (lam[k] >= 1.0)
            st_test_rel(got, 1.0, 1e-3, "|H|^2 at lambda = %g m vs 1", lam[k]);
        st_test_rel(got, h * h, 1e-12, "|H|^2 at lambda = %g m vs series "
                    "(2J1(x)/x)^2 to x^6", lam[k]);
    }
    /* First zero of J_1, j_1,1 = 3.8317059702075123 (A&S table 9.5). */
    double l0 = 2 * M_PI * a / 3.8317059702075123;
    st_test_le(st_contact_filter2(&c, p, l0), 1e-24, "|H|^2 at the first zero "
               "of J_1, lambda = 2 pi a / j_11 = %.4f mm", 1e3 * l0);
    /* First side lobe, at the first zero of J_2 (5.1356223018406826): the
     * Airy pattern's 1.75 % ring. */
    double l1 = 2 * M_PI * a / 5.1356223018406826;
    st_test_rel(st_contact_filter2(&c, p, l1), 0.0175, 1e-2,
                "|H|^2 first side lobe (lambda = %.4f mm) vs 0.0175", 1e3 * l1);
    st_test_true(isnan(st_contact_filter2(&c, p, -1.0)),
                 "|H|^2 at a negative wavelength is NaN");

    /* The case key. */
    const char *sets[] = {"contact.filter=hertz1d"};
    st_case cl;
    int st = st_case_load("cases/crts3_geotextile.ini", sets, 1, &cl, &err);
    st_test_true(st == ST_OK && cl.contact.filter == ST_CONTACT_FILTER_HERTZ1D,
                 "--set contact.filter=hertz1d parses to %d (%s)",
                 ST_CONTACT_FILTER_HERTZ1D, st == ST_OK ? "ok" : err.msg);
    sets[0] = "contact.filter=hertz2d";
    st = st_case_load("cases/crts3_geotextile.ini", sets, 1, &cl, &err);
    st_test_true(st == ST_EPARSE, "--set contact.filter=hertz2d refused "
                 "(\"%s\")", st == ST_OK ? "" : err.msg);
}

static void test_memo(void)
{
    st_case c;
    st_case_reference(&c);
    c.vehicle.model = ST_VEHICLE_WHEEL;
    const double f[] = {0.7, 7.3, 25.6, 118.4, 1234.5, 2000.0};
    const size_t nf = sizeof f / sizeof f[0];
    st_vehicle_memo *m = st_vehicle_memo_alloc(f, nf);
    st_vehicle *v = make(&c);
    st_error err;
    if (!m || !v) {
        st_test_true(0, "vehicle memo: allocation");
        st_vehicle_memo_free(m);
        st_vehicle_free(v);
        return;
    }
    const st_vehicle_params *p = &c.vehicle;
    double worst = 0.0;
    for (int pass = 0; pass < 2; pass++)
        for (size_t i = 0; i < nf; i++) {
            double w = 2 * M_PI * f[i];
            double complex ref = 1.0 / (p->primary_stiffness +
                                        I * w * p->primary_damping -
                                        w * w * 0.5 * p->wheelset_mass);
            double complex a = NAN;
            if (st_vehicle_receptance_memo(v, m, f[i], &a, &err) != ST_OK)
                st_test_true(0, "memo at %g Hz: %s", f[i], err.msg);
            worst = fmax(worst, cabs(a - ref) / cabs(ref));
        }
    st_test_le(worst, 1e-12, "wheel model through the memo (computed, then "
               "looked up) vs 1/(k1 + i w c1 - w^2 Mw/2), %zu frequencies", nf);
    st_test_true(st_vehicle_memo_filled(m) == nf, "memo holds the %zu grid "
                 "frequencies (%zu)", nf, st_vehicle_memo_filled(m));
    st_vehicle_free(v);

    /* the train: entries equal the direct solve; then another train */
    st_case_reference(&c);
    double complex A[NW_MAX * NW_MAX], B[NW_MAX * NW_MAX];
    for (int variant = 0; variant < 2; variant++) {
        if (variant)
            c.vehicle.primary_stiffness *= 1.5;
        v = make(&c);
        if (!v)
            break;
        size_t nw = st_vehicle_n_wheels(v), diff = 0;
        for (int pass = 0; pass < 2; pass++)
            for (size_t i = 0; i < nf; i++) {
                if (st_vehicle_receptance_memo(v, m, f[i], A, &err) != ST_OK ||
                    recept(v, f[i], B) != ST_OK) {
                    st_test_true(0, "memo at %g Hz: %s", f[i], err.msg);
                    continue;
                }
                diff += memcmp(A, B, nw * nw * sizeof *A) != 0;
            }
        st_test_true(diff == 0 && st_vehicle_memo_filled(m) == nf,
                     "train %d (k1 = %g N/m): memo = direct solve bit for bit "
                     "at %zu frequencies twice (%zu differ), %zu entries",
                     variant, c.vehicle.primary_stiffness, nf, diff,
                     st_vehicle_memo_filled(m));
        double off = 55.5; /* not on the grid: solved directly */
        int ok = st_vehicle_receptance_memo(v, m, off, A, &err) == ST_OK &&
                 recept(v, off, B) == ST_OK &&
                 memcmp(A, B, nw * nw * sizeof *A) == 0;
        st_test_true(ok && st_vehicle_memo_filled(m) == nf, "train %d: %g Hz "
                     "off the grid = direct solve, not kept", variant, off);
        st_vehicle_free(v);
    }
    st_vehicle_memo_free(m);
}

int main(void)
{
    gsl_set_error_handler_off();
    test_static_load_and_hertz();
    test_wheel_model();
    test_train_offsets();
    test_reciprocity_passivity();
    test_low_frequency();
    test_wheels_fixed_modes();
    test_high_frequency();
    test_uncoupled_cars();
    test_errors();
    test_memo();
    test_contact_patch();
    test_contact_filter();
    return st_test_summary();
}
