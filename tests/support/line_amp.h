/* tests/support/line_amp.h — the amplitude of one spectral line of a
 * sampled record, for the smooth-rail parametric lines of the time domain
 * (tests/test_timedomain.c, tests/test_moving_defaults.c). */
#ifndef LINE_AMP_H
#define LINE_AMP_H

#include <stddef.h>

/* Hann-windowed DFT amplitude of x[0..n-1] (step dt) at f, its mean
 * removed: exact for a line far from the others, whatever the record
 * length. */
double st_line_amp(const double *x, size_t n, double dt, double f);

#endif
