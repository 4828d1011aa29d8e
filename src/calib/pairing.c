/* src/calib/pairing.c — measured against model modes: the greedy pairing
 * by MAC at the sensors with a frequency tie-break
 * (docs/CALIBRATION.md "Pairing").
 *
 * Why greedy: each measured mode normally has one clear partner (MAC near
 * 1, the next below 0.5); then greedy is the maximum-total-MAC assignment.
 * Where the sensors cannot tell two shapes apart (MACs within
 * ST_CALIB_TIE_MAC) the nearer frequency decides, so a sparse sensor set
 * still pairs sensibly; where they can, shape wins over frequency order,
 * and modes 0.5 % apart pair correctly. */
#include <math.h>
#include <stdlib.h>

#include "calib_impl.h"

void st_calib_pair(const double *mac, const double *f_meas,
                   const int *active, size_t n_meas, const double *f_model,
                   size_t n_model, double mac_min, int *pair)
{
    char *used = calloc(n_model ? n_model : 1, 1);
    for (size_t j = 0; j < n_meas; j++)
        pair[j] = -1;
    if (!used)
        return; /* nothing paired: the caller reports too few pairs */
    for (;;) {
        double best = -1.0;
        for (size_t j = 0; j < n_meas; j++) {
            if (pair[j] >= 0 || (active && !active[j]))
                continue;
            for (size_t i = 0; i < n_model; i++)
                if (!used[i] && mac[j + i * n_meas] >= mac_min)
                    best = fmax(best, mac[j + i * n_meas]);
        }
        if (best < 0.0)
            break;
        double lim = fmax(best - ST_CALIB_TIE_MAC, mac_min), dbest = INFINITY;
        size_t bj = 0, bi = 0;
        for (size_t j = 0; j < n_meas; j++) {
            if (pair[j] >= 0 || (active && !active[j]))
                continue;
            for (size_t i = 0; i < n_model; i++) {
                double v = mac[j + i * n_meas];
                if (used[i] || v < lim)
                    continue;
                double d = fabs(f_model[i] - f_meas[j]) / f_meas[j];
                if (d < dbest) {
                    dbest = d;
                    bj = j;
                    bi = i;
                }
            }
        }
        pair[bj] = (int)bi;
        used[bi] = 1;
    }
    free(used);
}
