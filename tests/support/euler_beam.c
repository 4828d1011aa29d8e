/* tests/support/euler_beam.c — see euler_beam.h. */
#include <math.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>

#include "euler_beam.h"

static double euler_fn(double x, void *p)
{
    (void)p;
    return cos(x) - 1.0 / cosh(x); /* cos x cosh x = 1, stable */
}

double st_euler_root(double guess)
{
    gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    gsl_function F = {euler_fn, NULL};
    gsl_root_fsolver_set(s, &F, guess - 0.1, guess + 0.1);
    for (int i = 0; i < 200; i++) {
        gsl_root_fsolver_iterate(s);
        if (gsl_root_test_interval(gsl_root_fsolver_x_lower(s),
                                   gsl_root_fsolver_x_upper(s), 0.0,
                                   1e-15) == GSL_SUCCESS)
            break;
    }
    double r = gsl_root_fsolver_root(s);
    gsl_root_fsolver_free(s);
    return r;
}

double st_euler_w(double bl, double L, double x)
{
    double b = bl / L, s = (cosh(bl) - cos(bl)) / (sinh(bl) - sin(bl));
    return cosh(b * x) + cos(b * x) - s * (sinh(b * x) + sin(b * x));
}
