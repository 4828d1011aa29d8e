/* tests/support/euler_beam.h — the closed-form free–free Euler–Bernoulli
 * beam, an independent reference for the track-bed tests. */
#ifndef EULER_BEAM_H
#define EULER_BEAM_H

/* The root β L of cos βL cosh βL = 1 within ±0.1 of guess (GSL Brent,
 * to 1e-15); the n-th flexible mode is near (n + ½) π. */
double st_euler_root(double guess);

/* w of the free–free mode with root bl = β L at x on a beam of length L
 * (cosh βx + cos βx − σ (sinh βx + sin βx), unnormalised). */
double st_euler_w(double bl, double L, double x);

#endif
