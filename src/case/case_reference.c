/* src/case/case_reference.c — the reference case of docs/MODEL.md §9 as
 * data, and small geometric helpers every module uses. */
#include <string.h>

#include "st_impl.h"

static const st_layer slab_layer = {2450.0, 42.5e9, 0.2, 0.21, 2.5};
static const st_layer filling_layer = {2350.0, 40.0e9, 0.2, 0.10, 2.5};
static const st_layer base_layer = {2350.0, 38.0e9, 0.2, 0.20, 2.9};

void st_case_reference(st_case *c)
{
    memset(c, 0, sizeof *c);
    strcpy(c->name, "reference");
    c->rail = (st_rail_params){.mass = 60.64,
                               .youngs_modulus = 206e9,
                               .poisson_ratio = 0.3,
                               .density = 7850.0,
                               .second_moment = 3.217e-5,
                               .shear_coefficient = 0.4,
                               .loss_factor = 0.01,
                               .centre_distance = 1.505};
    c->fastener = (st_fastener_params){.stiffness = 30e6,
                                       .damping = 30e3,
                                       .loss_factor = 0.0,
                                       .spacing = 0.63};
    c->slab = (st_slab_params){.model = ST_BED_PLATE,
                               .f_max = 2500.0,
                               .length = 5.6,
                               .gap = 0.07,
                               .fasteners = 9,
                               .first_fastener = 0.28,
                               .damping_ratio = 0.02,
                               .shear_coefficient = 5.0 / 6.0,
                               .basis_order = 24,
                               .slab = slab_layer,
                               .filling = filling_layer,
                               .baseplate = base_layer};
    c->isolating_layer = (st_isolating_params){.k = 900e6, .loss_factor = 0.1};
    c->foundation = (st_foundation_params){.stiffness = 0.0, /* rigid ground */
                                           .loss_factor = 0.1,
                                           .baseplate = ST_BASEPLATE_ELASTIC};
    c->vehicle = (st_vehicle_params){.model = ST_VEHICLE_TRAIN,
                                     .n_cars = 2,
                                     .wheel_x = 3.115,
                                     .speed = 300.0 / 3.6,
                                     .carbody_mass = 40000.0,
                                     .carbody_pitch_inertia = 2.0e6,
                                     .bogie_mass = 3300.0,
                                     .bogie_pitch_inertia = 3000.0,
                                     .wheelset_mass = 1750.0,
                                     .primary_stiffness = 1.1e6,
                                     .primary_damping = 10e3,
                                     .secondary_stiffness = 0.24e6,
                                     .secondary_damping = 20e3,
                                     .wheelbase = 2.5,
                                     .bogie_distance = 17.5,
                                     .car_gap = 5.0,
                                     .wheel_radius = 0.43};
    c->contact = (st_contact_params){.filter = 0, .stiffness = 0.0};
    strcpy(c->roughness.type, "sato");
    c->roughness.sato_a = 4.15e-8;
    c->solver = (st_solver_params){.fmin = 1.0,
                                   .fmax = 2000.0,
                                   .df = 1.0,
                                   .points = 0,
                                   .log_spacing = 0,
                                   .harmonics = 10,
                                   .doppler = 1,
                                   .kappa_max = ST_DOPPLER_KAPPA_MAX,
                                   .n_units = 5};
}

double st_case_period(const st_case *c)
{
    return c->slab.length + c->slab.gap;
}

double st_case_fastener_x(const st_case *c, int j)
{
    return c->slab.first_fastener + j * c->fastener.spacing;
}
