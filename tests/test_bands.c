/* tests/test_bands.c — the one-third-octave bands of IEC 61260-1 (base
 * ten): nominal labels against the standard's table, exact centres and
 * edges against their definition. */
#include <math.h>
#include <stdio.h>

#include "slabtrack.h"
#include "st_test.h"

/* IEC 61260-1:2014 Table E.1, nominal mid-band frequencies 10 Hz-20 kHz
 * (bands k = -20 .. 13) */
static const double iec_nominal[] = {
    10, 12.5, 16, 20, 25, 31.5, 40, 50, 63, 80, 100, 125, 160, 200, 250, 315,
    400, 500, 630, 800, 1000, 1250, 1600, 2000, 2500, 3150, 4000, 5000, 6300,
    8000, 10000, 12500, 16000, 20000};

static void test_nominal(void)
{
    int n = (int)(sizeof iec_nominal / sizeof iec_nominal[0]), bad = 0;
    double worst = 0.0;
    for (int i = 0; i < n; i++) {
        int k = i - 20;
        char got[32], want[32];
        snprintf(got, sizeof got, "%g", st_third_octave_nominal(k));
        snprintf(want, sizeof want, "%g", iec_nominal[i]);
        for (int j = 0; got[j] || want[j]; j++)
            if (got[j] != want[j]) {
                bad++;
                st_test_note("band %d: label %s, IEC 61260-1 %s", k, got, want);
                break;
            }
        worst = fmax(worst, fabs(st_third_octave_centre(k) / iec_nominal[i] - 1));
        if (st_third_octave_index(iec_nominal[i]) != k)
            bad++;
    }
    st_test_true(bad == 0, "%d IEC 61260-1 nominal centres 10 Hz-20 kHz "
                 "printed with %%g as in the standard, and each maps back "
                 "to its band (%d mismatches)", n, bad);
    st_test_le(worst, 0.013, "nominal vs exact base-ten centre, worst "
               "relative difference over 10 Hz-20 kHz");
    /* decades below and above the table */
    st_test_abs(st_third_octave_nominal(-25), 3.15, 1e-15,
                "nominal centre of band -25 (Hz)");
    st_test_abs(st_third_octave_nominal(-40), 0.1, 1e-17,
                "nominal centre of band -40 (Hz)");
}

static void test_edges(void)
{
    double worst = 0.0, worst_c = 0.0;
    for (int k = -40; k < 20; k++) {
        double lo, hi, lo1, hi1;
        st_third_octave_edges(k, &lo, &hi);
        st_third_octave_edges(k + 1, &lo1, &hi1);
        worst = fmax(worst, fabs(lo1 / hi - 1));
        /* hi/lo = 10^{1/10}, the geometric mean is the centre */
        worst_c = fmax(worst_c, fabs(sqrt(lo * hi) / st_third_octave_centre(k) - 1));
        worst_c = fmax(worst_c, fabs(hi / lo / pow(10.0, 0.1) - 1));
    }
    st_test_true(worst == 0.0, "adjacent band edges coincide, 0.1 Hz-100 kHz "
                 "(worst relative gap %.3g)", worst);
    st_test_le(worst_c, 4e-15, "edges: geometric mean = exact centre, ratio "
               "10^(1/10) (worst relative error)");
    st_test_rel(st_third_octave_centre(0), 1000.0, 0.0, "exact centre of band 0 (Hz)");
    st_test_rel(st_third_octave_centre(10), 10000.0, 1e-15,
                "exact centre of band 10 (Hz): a decade above band 0");
}

int main(void)
{
    test_nominal();
    test_edges();
    return st_test_summary();
}
