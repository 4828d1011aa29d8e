/* km.c -- strand 1 of session 10 (issue 10): the force PSD and the
 * receptance harmonics B_m(Omega) of st_moving_solve against kappa_max,
 * reference plate track and damping mat (25 MPa/m), 300 km/h, 8 wheels,
 * N = 10, 1-2000 Hz at 1 Hz.  Writes km_<case>_<kappa>.txt:
 *   f  psd[wheel 0..nw-1]  coef_err
 * coef_err(Omega_k) = max over m, a, b of |B(kappa) - B(kappa_ref)| / |B_0^{00}(kappa_ref)|
 * (the first kappa of the list is the reference).
 * usage: km CASE(ref|mat) kappa_ref kappa1 kappa2 ... */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "slabtrack.h"
#include "../../../src/force/force_impl.h"

static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(int argc, char **argv)
{
    if (argc < 3)
        return 2;
    const char *name = argv[1];
    st_case c;
    st_case_reference(&c);
    if (!strcmp(name, "mat"))
        c.isolating_layer.k = 25e6;
    double fmax = 2000.0, df = 1.0;
    int N = 10;
    double kref = atof(argv[2]);
    double fL = c.vehicle.speed / st_case_period(&c);
    c.solver.fmax = fmax + 11 * fL + c.vehicle.speed * kref / (2 * M_PI) + 5;
    st_error e;
    st_track *t;
    if (st_track_alloc(&c, &t, &e) != ST_OK) {
        fprintf(stderr, "%s\n", e.msg);
        return 1;
    }
    printf("case %s v %.4f L %.4f fL %.5f track fmax %.1f\n", name,
           c.vehicle.speed, st_case_period(&c), fL, c.solver.fmax);
    st_moving *ref = NULL;
    for (int a = 2; a < argc; a++) {
        double kap = atof(argv[a]);
        st_moving_opts o;
        st_moving_opts_init(&o);
        o.harmonics = N;
        o.kappa_max = kap;
        st_moving *m;
        double c0 = cpu_now();
        if (st_moving_solve(t, &o, fmax, df, &m, &e) != ST_OK) {
            fprintf(stderr, "%s\n", e.msg);
            return 1;
        }
        size_t nk = st_moving_n_freq(m), nw = st_moving_n_wheels(m);
        if (a == 2) {
            double x0[64];
            (void)x0;
        }
        double *sr = malloc(nk * sizeof *sr), *psd = malloc(nk * nw * sizeof *psd);
        for (size_t k = 0; k < nk; k++)
            sr[k] = 1.0;
        st_moving_psd(m, sr, psd);
        char fn[256];
        snprintf(fn, sizeof fn, "out/km_%s_%g.txt", name, kap);
        FILE *fp = fopen(fn, "w");
        for (size_t k = 0; k < nk; k++) {
            fprintf(fp, "%.6f", st_moving_freq(m, k));
            for (size_t j = 0; j < nw; j++)
                fprintf(fp, " %.12e", psd[k * nw + j]);
            double err = 0.0;
            if (ref) {
                double b0 = cabs(st_moving_receptance(ref, k, 0, 0, 0));
                for (int mm = -2 * N; mm <= 2 * N; mm++)
                    for (size_t p = 0; p < nw; p++)
                        for (size_t q = 0; q < nw; q++) {
                            double d = cabs(st_moving_receptance(m, k, mm, p, q) -
                                            st_moving_receptance(ref, k, mm, p, q)) / b0;
                            if (d > err)
                                err = d;
                        }
            }
            fprintf(fp, " %.6e\n", err);
        }
        fclose(fp);
        printf("kappa_max %g: %zu freq, %.2f s CPU (all threads)\n", kap, nk,
               cpu_now() - c0);
        fflush(stdout);
        free(sr), free(psd);
        if (!ref)
            ref = m;
        else
            st_moving_free(m);
    }
    st_moving_free(ref);
    st_track_free(t);
    return 0;
}
