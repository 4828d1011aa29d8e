/* src/vehicle/contact.c — the wheel–rail contact (MODEL.md §5,
 * docs/VEHICLE.md): the linearised Hertz spring and the contact filter.
 *
 * Stiffness: k_H = (3/2) P_0^{1/3} / G_H with G_H = 4.57 R^{−0.149} 1e-8
 * m/N^{2/3} (the empirical wheel–rail constant of MODEL.md §5).
 *
 * Filter `hertz1d`: the roughness is averaged along the rail over the Hertz
 * patch with the elliptic pressure weight √(1 − x²/a²), whose normalised
 * Fourier transform is H(k) = 2 J_1(ka)/(ka); the PSD is weighted by |H|².
 * The half-length a comes from the Hertz ellipse of the wheel (rolling
 * radius R, conical tread) on the rail head (transverse radius
 * ST_RAIL_HEAD_RADIUS), both of the rail's steel, under P_0.
 *
 * Hertz ellipse (Johnson, Contact Mechanics, §4.2): with relative
 * curvatures A ≤ B (A = 1/2R_1, B = 1/2R_2, the major semi-axis a along the
 * direction of A), eccentricity e = √(1 − b²/a²) solves
 *     B/A = ((a/b)² E(e) − K(e)) / (K(e) − E(e)),
 * and then a³ = 3 P (K(e) − E(e)) / (2π E* e² A).  The ratio grows
 * monotonically from 1 (e = 0) to ∞ (e → 1): a bracketed Brent solve. */
#include <math.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>
#include <gsl/gsl_sf_bessel.h>
#include <gsl/gsl_sf_ellint.h>

#include "gsl_scope.h"
#include "vehicle_impl.h"

/* Below this excess of B/A over 1 the patch is taken as circular: the
 * ellipse formula loses digits to K − E ~ e², and a circle is then exact to
 * O(B/A − 1) ≤ 1e-6 relative. */
#define CIRCULAR_RATIO_EXCESS 1e-6
/* Eccentricity bracket of the solve: the ratio at E_LO exceeds 1 by
 * 0.75 e² < CIRCULAR_RATIO_EXCESS, at E_HI by ~3e10. */
#define E_LO 1e-3
#define E_HI (1.0 - 1e-12)
#define E_TOL 1e-14
#define E_MAX_ITER 200

double st_contact_hertz_stiffness(double p0, double wheel_radius)
{
    if (!(p0 > 0.0) || !(wheel_radius > 0.0))
        return NAN;
    double g_h = 4.57e-8 * pow(wheel_radius, -0.149);
    return 1.5 * cbrt(p0) / g_h;
}

double st_contact_stiffness(const st_case *c, double p0)
{
    if (c->contact.stiffness > 0.0)
        return c->contact.stiffness;
    return st_contact_hertz_stiffness(p0, c->vehicle.wheel_radius);
}

/* K(e) and E(e), modulus e; GSL_SUCCESS or a GSL status. */
static int ellint_ke(double e, double *k, double *ee)
{
    gsl_sf_result rk, re;
    int s = gsl_sf_ellint_Kcomp_e(e, GSL_PREC_DOUBLE, &rk);
    if (s == GSL_SUCCESS)
        s = gsl_sf_ellint_Ecomp_e(e, GSL_PREC_DOUBLE, &re);
    *k = rk.val;
    *ee = re.val;
    return s;
}

/* B/A − target as a function of e (params: the target ratio). */
static double ratio_residual(double e, void *params)
{
    double k, ee;
    if (ellint_ke(e, &k, &ee) != GSL_SUCCESS)
        return NAN;
    return (ee / (1.0 - e * e) - k) / (k - ee) - *(const double *)params;
}

static int solve_eccentricity(double ratio, double *e, st_error *err)
{
    gsl_function f = {ratio_residual, &ratio};
    /* Check the bracket here: GSL would call its error handler, which
     * aborts unless the program turned it off. */
    if (!(ratio_residual(E_LO, &ratio) < 0.0 && ratio_residual(E_HI, &ratio) > 0.0))
        ST_ERROR(err, ST_EINVAL, "contact patch: curvature ratio %g outside "
                 "the solvable range", ratio);
    gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    if (!s)
        ST_ERROR(err, ST_ENOMEM, "contact patch: out of memory");
    int st = gsl_root_fsolver_set(s, &f, E_LO, E_HI);
    for (int it = 0; st == GSL_SUCCESS && it < E_MAX_ITER; it++) {
        st = gsl_root_fsolver_iterate(s);
        double lo = gsl_root_fsolver_x_lower(s);
        double hi = gsl_root_fsolver_x_upper(s);
        if (st == GSL_SUCCESS &&
            gsl_root_test_interval(lo, hi, E_TOL, 0.0) == GSL_SUCCESS)
            break;
        if (it == E_MAX_ITER - 1)
            st = GSL_EMAXITER;
    }
    *e = gsl_root_fsolver_root(s);
    gsl_root_fsolver_free(s);
    if (st != GSL_SUCCESS)
        ST_ERROR(err, ST_ENOCONV, "contact patch: Hertz eccentricity for a "
                 "curvature ratio %g not found (%s)", ratio, gsl_strerror(st));
    return ST_OK;
}

int st_contact_patch(double p0, double r_wheel, double r_rail, double e_star,
                     double *a_x, double *b_y, st_error *err)
{
    if (!(p0 > 0.0) || !(r_wheel > 0.0) || !(r_rail > 0.0) || !(e_star > 0.0))
        ST_ERROR(err, ST_EINVAL, "contact patch: load %g N, radii %g m and "
                 "%g m, modulus %g Pa must be > 0", p0, r_wheel, r_rail,
                 e_star);
    /* Curvature along the rail A_x (the wheel's rolling radius), across it
     * A_y (the rail crown); the major axis lies along the smaller one. */
    double ax = 0.5 / r_wheel, ay = 0.5 / r_rail;
    double amin = fmin(ax, ay), ratio = fmax(ax, ay) / amin;
    double major, minor;
    if (ratio - 1.0 < CIRCULAR_RATIO_EXCESS) {
        /* Circle of radius (3 P R / 4E*)^{1/3}, R = 1/(2 A). */
        major = minor = cbrt(3.0 * p0 / (8.0 * e_star * amin));
    } else {
        double e = 0.0, k, ee;
        st_gsl_scope_enter(); /* the root solver's allocation */
        int st = solve_eccentricity(ratio, &e, err);
        if (st == ST_OK && ellint_ke(e, &k, &ee) != GSL_SUCCESS)
            st = ST_ERROR_SET(err, ST_ENAN, "contact patch: elliptic "
                              "integrals failed at e = %g", e);
        st_gsl_scope_leave();
        if (st != ST_OK)
            return st;
        major = cbrt(3.0 * p0 * (k - ee) / (2.0 * M_PI * e_star * e * e * amin));
        minor = major * sqrt(1.0 - e * e);
    }
    *a_x = ax <= ay ? major : minor;
    *b_y = ax <= ay ? minor : major;
    return ST_OK;
}

double st_contact_patch_filter2(double a, double lambda)
{
    if (!(lambda > 0.0) || !(a >= 0.0))
        return NAN;
    double x = 2.0 * M_PI * a / lambda;
    double h;
    if (x < 1e-4) {
        h = 1.0 - x * x / 8.0; /* series of 2 J_1(x)/x; next term x⁴/192 */
    } else {
        gsl_sf_result j1;
        if (gsl_sf_bessel_J1_e(x, &j1) != GSL_SUCCESS)
            return NAN;
        h = 2.0 * j1.val / x;
    }
    return h * h;
}

/* Wheel and rail of the same steel: 1/E* = 2 (1 − ν²)/E. */
static int case_patch(const st_case *c, double p0, double *a, st_error *err)
{
    double nu = c->rail.poisson_ratio;
    double e_star = c->rail.youngs_modulus / (2.0 * (1.0 - nu * nu));
    double b;
    return st_contact_patch(p0, c->vehicle.wheel_radius, ST_RAIL_HEAD_RADIUS,
                            e_star, a, &b, err);
}

double st_contact_filter2(const st_case *c, double p0, double lambda)
{
    if (c->contact.filter == ST_CONTACT_FILTER_NONE)
        return 1.0;
    if (c->contact.filter != ST_CONTACT_FILTER_HERTZ1D)
        return NAN;
    double a;
    st_error err;
    if (case_patch(c, p0, &a, &err) != ST_OK)
        return NAN;
    return st_contact_patch_filter2(a, lambda);
}

int st_wheel_input_init(const st_case *c, const st_roughness *r, double p0,
                        st_wheel_input *w, st_error *err)
{
    w->rough = r;
    w->speed = c->vehicle.speed;
    w->filtered = c->contact.filter != ST_CONTACT_FILTER_NONE;
    w->half_length = 0.0;
    if (!w->filtered)
        return ST_OK;
    if (c->contact.filter != ST_CONTACT_FILTER_HERTZ1D)
        ST_ERROR(err, ST_EINVAL, "contact filter %d unknown", c->contact.filter);
    return case_patch(c, p0, &w->half_length, err);
}

double st_wheel_input_psd(const st_wheel_input *w, double f_hz)
{
    double s = st_roughness_psd_f(w->rough, f_hz, w->speed);
    if (w->filtered)
        s *= st_contact_patch_filter2(w->half_length, w->speed / f_hz);
    return s;
}
