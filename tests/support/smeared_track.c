/* tests/support/smeared_track.c — see smeared_track.h. */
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
