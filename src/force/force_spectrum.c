/* src/force/force_spectrum.c — the stationary contact-force spectrum of
 * every wheel under the case's roughness (MODEL.md §6): the force per unit
 * roughness st_force_stationary at each frequency and its PSD |F|² S_r.
 * Frequencies are independent, one force workspace per OpenMP thread, so
 * the numbers do not depend on the thread count.  `slabtrack force` and
 * the time history call it. */
#include <math.h>
#include <string.h>

#include <omp.h>

#include "st_impl.h"

int st_force_spectrum(const st_track *t, const st_roughness *rough,
                      const double *f, size_t nf, int n_threads,
                      double complex *F, double *sr, double *psd,
                      st_error *err)
{
    const st_case *c = st_track_case(t);
    int nt = n_threads > 0 ? n_threads : omp_get_max_threads();
    int bad = 0;
    size_t bad_i = 0;
    st_error first = {0};
#pragma omp parallel num_threads(nt) if (nt > 1)
    {
        st_error e;
        st_force_ws *ws = st_force_ws_alloc(t, &e);
        st_wheel_input wi;
        if (ws && st_wheel_input_init(c, rough, st_force_static_load(ws), &wi,
                                      &e) != ST_OK) {
            st_force_ws_free(ws);
            ws = NULL;
        }
        if (!ws) {
#pragma omp critical(st_force_spectrum_err)
            {
                bad = 1;
                first = e;
            }
        }
        size_t nw = ws ? st_force_n_wheels(ws) : 0;
#pragma omp for schedule(static)
        for (size_t i = 0; i < nf; i++) {
            if (!ws)
                continue;
            double complex *Fi = F + i * nw;
            if (st_force_stationary(t, ws, f[i], Fi, NULL, &e) != ST_OK) {
#pragma omp critical(st_force_spectrum_err)
                if (!bad || i < bad_i) {
                    bad = 1;
                    bad_i = i;
                    first = e;
                }
                continue;
            }
            double s = st_wheel_input_psd(&wi, f[i]);
            if (sr)
                sr[i] = s;
            for (size_t j = 0; psd && j < nw; j++)
                psd[i * nw + j] = creal(Fi[j] * conj(Fi[j])) * s;
        }
        st_force_ws_free(ws);
    }
    if (bad)
        ST_ERROR(err, first.code ? first.code : ST_ENOMEM, "force at %g Hz: %s",
                 f[bad_i], first.msg);
    return ST_OK;
}
