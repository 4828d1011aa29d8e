/* bench/bench_timedomain.c — cost of the time-domain reference solution
 * (issue 6): 1 s of travel of one wheel at 300 km/h over the reference case
 * geometry (plate track bed on 900 MPa/m, Newmark at dt = 5e-5 s, 6 rail
 * elements per span, 13-unit window), against the frequency-domain answer
 * for the same spectra: track set-up + moving formulation (±10 harmonics)
 * up to the same 1500 Hz at 1 Hz, one wheel, on one core.  The ratio is
 * the time domain's cost over the frequency domain's: it grows when the
 * frequency domain gets cheaper and shrinks when the time domain does
 * (the condensed Cholesky solver of issue 10, docs/TIMEDOMAIN.md). */
#include <math.h>
#include <stdio.h>
#include <time.h>

#include "slabtrack.h"
#include "slabtrack_timedomain.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(void)
{
    st_case c;
    st_case_reference(&c);
    c.vehicle.model = ST_VEHICLE_WHEEL;
    st_td_opts o;
    st_td_opts_init(&o);
    o.run_in = 0.0;
    o.duration = 1.0;
    st_error e;
    st_td_result *r = NULL;
    double t0 = now();
    if (st_td_run(&c, &o, &r, &e) != ST_OK) {
        fprintf(stderr, "bench: time domain: %s\n", e.msg);
        return 1;
    }
    double t_td = now() - t0;
    size_t steps = r->n;
    printf("reference case geometry, one wheel, plate bed, 300 km/h\n");
    printf("  time domain, 1 s of travel (%zu steps of %g s, %zu equations, "
           "band %zu): %8.3f s  (%.1f us/step, set-up included)\n",
           steps, o.dt, r->n_dof, r->kl, t_td, 1e6 * r->seconds / (double)steps);
    st_td_result_free(r);

    double fL = c.vehicle.speed / st_case_period(&c);
    c.solver.fmax = o.rough_fmax + 11 * fL;
    st_track *t = NULL;
    st_moving *m = NULL;
    st_moving_opts mo = {.harmonics = 10};
    t0 = now();
    if (st_track_alloc(&c, &t, &e) != ST_OK ||
        st_moving_solve(t, &mo, o.rough_fmax, 1.0, &m, &e) != ST_OK) {
        fprintf(stderr, "bench: frequency domain: %s\n", e.msg);
        st_track_free(t);
        return 1;
    }
    double t_fd = now() - t0;
    printf("  frequency domain, same spectra (set-up + moving formulation, "
           "%zu frequencies to %g Hz, 10 harmonics): %8.3f s\n",
           st_moving_n_freq(m), o.rough_fmax, t_fd);
    printf("  ratio time domain (1 s of travel) / frequency domain: %.1f; "
           "for the 4.25 s of travel of the agreement tests (20 Hz band to "
           "about 0.7 dB statistical error): %.0f (cost of the time domain "
           "over that of the frequency domain)\n", t_td / t_fd,
           4.25 * t_td / t_fd);
    st_moving_free(m);
    st_track_free(t);
    return 0;
}
