/* src/spectral/bands.c — integrals of sampled spectra over bands
 * (one-third octaves, user bands) and the one-third-octave bands of
 * IEC 61260-1 (base ten: exact centres 1000·10^{k/10} Hz, edges at
 * centre·10^{±1/20}, labelled with their nominal centres).  The trapezoidal rule with linear
 * interpolation at the edges makes band totals add up exactly to the
 * total over the whole grid (tested). */
#include <math.h>

#include "st_impl.h"

static double lerp(double x0, double y0, double x1, double y1, double x)
{
    return x1 > x0 ? y0 + (y1 - y0) * (x - x0) / (x1 - x0) : y0;
}

double st_band_integral(const double *f, const double *S, size_t n,
                        double f_lo, double f_hi)
{
    double sum = 0.0;
    for (size_t i = 0; i + 1 < n; i++) {
        double a = fmax(f[i], f_lo), b = fmin(f[i + 1], f_hi);
        if (b <= a)
            continue;
        double sa = lerp(f[i], S[i], f[i + 1], S[i + 1], a);
        double sb = lerp(f[i], S[i], f[i + 1], S[i + 1], b);
        sum += 0.5 * (sa + sb) * (b - a);
    }
    return sum;
}

double st_spectrum_at(const double *f, const double *S, size_t stride,
                      size_t n, double v)
{
    if (n == 0 || !(v >= f[0] && v <= f[n - 1]))
        return 0.0;
    size_t lo = 0, hi = n - 1;
    while (hi - lo > 1) {
        size_t mid = (lo + hi) / 2;
        if (f[mid] <= v)
            lo = mid;
        else
            hi = mid;
    }
    return lerp(f[lo], S[lo * stride], f[hi], S[hi * stride], v);
}

/* IEC 61260-1 base-ten bands: ten a decade, so band k + 10 is band k times
 * ten and a nominal label is the mantissa of its decade. */
double st_third_octave_centre(int k)
{
    return 1000.0 * pow(10.0, k / 10.0);
}

void st_third_octave_edges(int k, double *lo, double *hi)
{
    /* from the edge index, so that band k's top is band k + 1's bottom bit
     * for bit */
    *lo = 1000.0 * pow(10.0, (2 * k - 1) / 20.0);
    *hi = 1000.0 * pow(10.0, (2 * k + 1) / 20.0);
}

double st_third_octave_nominal(int k)
{
    /* IEC 61260-1 Annex E nominal mid-band frequencies of one decade */
    static const double mantissa[10] = {1.0, 1.25, 1.6, 2.0, 2.5,
                                        3.15, 4.0, 5.0, 6.3, 8.0};
    int q = k >= 0 ? k / 10 : -((-k + 9) / 10), m = k - 10 * q;
    /* multiply by a power of ten exactly representable when possible, so
     * that 31.5 and 1250 print as such */
    double scale = 1000.0;
    for (int i = 0; i < q; i++)
        scale *= 10.0;
    for (int i = 0; i > q; i--)
        scale /= 10.0;
    return mantissa[m] * scale;
}

int st_third_octave_index(double f_hz)
{
    return (int)lround(10.0 * log10(f_hz / 1000.0));
}
