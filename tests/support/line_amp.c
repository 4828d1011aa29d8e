/* tests/support/line_amp.c — see line_amp.h. */
#include <complex.h>
#include <math.h>

#include "line_amp.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

double st_line_amp(const double *x, size_t n, double dt, double f)
{
    double complex s = 0;
    double ws = 0, mean = 0;
    for (size_t i = 0; i < n; i++)
        mean += x[i] / (double)n;
    for (size_t i = 0; i < n; i++) {
        double w = 0.5 * (1 - cos(2 * M_PI * (double)i / (double)n));
        s += w * (x[i] - mean) * cexp(-2 * M_PI * I * f * dt * (double)i);
        ws += w;
    }
    return 2 * cabs(s) / ws;
}
