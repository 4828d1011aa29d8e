/* tests/support/smeared_track.h — the smeared track and its closed form,
 * the independent reference of the moving-load checks (tests/test_moving.c,
 * test_parametric_lines.c, test_response.c).
 *
 * The reference case with its fasteners at d/20 (stiffness and damping
 * /20) on a rigid base: its continuous-support limit is the Timoshenko
 * beam on an elastic foundation k_f = k_p/d', c_f = c_p/d', whose
 * receptance in wavenumber κ and frequency ω is N/Δ (st_smeared_symbol).
 * Nothing here uses the periodic solver. */
#ifndef SMEARED_TRACK_H
#define SMEARED_TRACK_H

#include <complex.h>

#include <gsl/gsl_integration.h>

#include "slabtrack.h"

typedef struct {
    double EI, kga;  /* bending and shear stiffness (N m², N) */
    double ra, ri;   /* mass and rotary inertia per length (kg/m, kg m) */
    double eta;      /* rail loss factor */
    double kf, cf;   /* foundation per length (N/m², N s/m²) */
} st_smeared_beam;

/* The reference case smeared: n_fast fasteners a unit at d' = d/20 from
 * 0.5 d', no gap, a rigid base, the wheel model, 300 km/h, solver.fmax
 * 2000 Hz.  Returns d'. */
double st_smeared_case(st_case *c, int n_fast);
/* The continuous beam of a case's rail on its fasteners smeared. */
void st_smeared_beam_of(const st_case *c, st_smeared_beam *b);
/* N/Δ at wavenumber k (rad/m), frequency w (rad/s, signed: hysteretic
 * damping follows the sign of w). */
double complex st_smeared_symbol(const st_smeared_beam *b, double k, double w);
/* The moving-load receptance of the beam, a unit force e^{iΩt} riding at
 * speed v seen from the force: (1/2π) ∫ N/Δ(k, Ω + kv) dk over the whole
 * line by GSL adaptive quadrature, each half line on its own (at Ω = 0
 * the hysteretic damping changes sign at k = 0); v = 0 gives the
 * stationary point receptance. */
double complex st_smeared_moving_receptance(const st_smeared_beam *b,
                                            double Om, double v,
                                            gsl_integration_workspace *w);
/* A beam with a load's Ω (rad/s) and speed v (m/s), as the checks carry
 * them, and st_smeared_moving_receptance of it. */
typedef struct {
    st_smeared_beam b;
    double Om, v;
} st_smeared_load;
double complex st_smeared_load_receptance(const st_smeared_load *s,
                                          gsl_integration_workspace *w);

#endif
