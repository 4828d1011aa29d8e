/* tests/support/smeared_track.c — see smeared_track.h. */
#include <math.h>

#include "smeared_track.h"

double st_smeared_case(st_case *c, int n_fast)
{
    st_case_reference(c);
    c->slab.model = ST_BED_RIGID;
    c->vehicle.model = ST_VEHICLE_WHEEL;
    double d = c->fastener.spacing / 20;
    c->fastener.spacing = d;
    c->fastener.stiffness /= 20;
    c->fastener.damping /= 20;
    c->slab.first_fastener = 0.5 * d;
    c->slab.fasteners = n_fast;
    c->slab.length = n_fast * d;
    c->slab.gap = 0.0;
    c->vehicle.speed = 300 / 3.6;
    c->solver.fmax = 2000.0;
    return d;
}

void st_smeared_beam_of(const st_case *c, st_smeared_beam *b)
{
    double A = c->rail.mass / c->rail.density;
    b->EI = c->rail.youngs_modulus * c->rail.second_moment;
    b->kga = c->rail.shear_coefficient * c->rail.youngs_modulus /
             (2 * (1 + c->rail.poisson_ratio)) * A;
    b->ra = c->rail.mass;
    b->ri = c->rail.density * c->rail.second_moment;
    b->eta = c->rail.loss_factor;
    b->kf = c->fastener.stiffness / c->fastener.spacing;
    b->cf = c->fastener.damping / c->fastener.spacing;
}

double complex st_smeared_symbol(const st_smeared_beam *b, double k, double w)
{
    double sg = w >= 0 ? 1.0 : -1.0;
    double complex EI = b->EI * (1 + I * b->eta * sg);
    double complex kga = b->kga * (1 + I * b->eta * sg);
    double complex kf = b->kf + I * w * b->cf;
    double complex Nn = EI * k * k + kga - b->ri * w * w;
    double complex D = (kga * k * k + kf - b->ra * w * w) * Nn - kga * kga * k * k;
    return Nn / D;
}

typedef struct {
    const st_smeared_beam *b;
    double Om, v;
    int part;
} moving_arg;

static double moving_integrand(double k, void *p)
{
    const moving_arg *a = p;
    double complex z = st_smeared_symbol(a->b, k, a->Om + k * a->v);
    return a->part ? cimag(z) : creal(z);
}

double complex st_smeared_moving_receptance(const st_smeared_beam *b,
                                            double Om, double v,
                                            gsl_integration_workspace *w)
{
    moving_arg a = {b, Om, v, 0};
    gsl_function F = {moving_integrand, &a};
    double res[2] = {0, 0};
    for (a.part = 0; a.part < 2; a.part++) {
        double lo, hi, err;
        gsl_integration_qagiu(&F, 0.0, 0, 1e-11, w->limit, w, &hi, &err);
        gsl_integration_qagil(&F, 0.0, 0, 1e-11, w->limit, w, &lo, &err);
        res[a.part] = lo + hi;
    }
    return (res[0] + I * res[1]) / (2 * M_PI);
}

double complex st_smeared_load_receptance(const st_smeared_load *s,
                                          gsl_integration_workspace *w)
{
    return st_smeared_moving_receptance(&s->b, s->Om, s->v, w);
}
