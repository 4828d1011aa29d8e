/* examples/receptance_force.c — slabtrack from C: the rail receptance at a
 * point and the contact force of the leading wheel of a case, over the
 * case's frequency grid.  Build against an installed library with
 *
 *     cc receptance_force.c $(pkg-config --cflags --libs slabtrack) -o rf
 *     ./rf cases/crts3_geotextile.ini 3.115 solver.fmin=10 solver.fmax=1000
 *
 * Arguments: CASE.ini X [section.key=value ...] (the overrides of --set).
 * Output CSV: freq_hz, re, im (receptance at X for a unit force at X on
 * each rail, m/N; as `slabtrack receptance --force-at X`), w1_re, w1_im,
 * w1_psd (force of wheel 1 per unit roughness, N/m, and its PSD under the
 * case's roughness, N²/Hz; as `slabtrack force`). */
#include <stdio.h>
#include <stdlib.h>

#include <slabtrack.h>

static int fail(const st_error *e)
{
    fprintf(stderr, "receptance_force: %s\n", e->msg);
    return 1;
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: %s CASE.ini X [section.key=value ...]\n",
                argv[0]);
        return 2;
    }
    st_error err = {0};
    st_case c;
    if (st_case_load(argv[1], (const char *const *)argv + 3,
                     (size_t)(argc - 3), &c, &err) != ST_OK)
        return fail(&err);
    double *f;
    size_t nf;
    if (st_case_freq_grid(&c, &f, &nf, &err) != ST_OK)
        return fail(&err);

    st_track *t = NULL;
    st_rec_ws *rws = NULL;
    st_force_ws *fws = NULL;
    st_roughness *rough = NULL;
    st_complex *F = NULL;
    int rc = 1;
    if (st_track_alloc(&c, &t, &err) != ST_OK ||
        !(fws = st_force_ws_alloc(t, &err)) ||
        st_roughness_alloc(&c, &rough, &err) != ST_OK)
        goto out;
    st_wheel_input wheel;
    if (st_wheel_input_init(&c, rough, st_force_static_load(fws), &wheel,
                            &err) != ST_OK)
        goto out;
    rws = st_rec_ws_alloc(t, 1);
    F = malloc(st_force_n_wheels(fws) * sizeof *F);
    if (!rws || !F) {
        fprintf(stderr, "receptance_force: out of memory\n");
        goto out;
    }
    const st_point p = {atof(argv[2]), ST_RAIL_LEFT};
    printf("# slabtrack %s (headers %s), case %s\n", st_version(), ST_VERSION,
           c.name);
    printf("freq_hz,re,im,w1_re,w1_im,w1_psd\n");
    for (size_t i = 0; i < nf; i++) {
        st_complex alpha;
        if (st_receptance_eval(t, f[i], ST_LOAD_SYMMETRIC, &p, 1, &p, 1, rws,
                               &alpha, &err) != ST_OK ||
            st_force_stationary(t, fws, f[i], F, NULL, &err) != ST_OK)
            goto out;
        double psd = creal(F[0] * conj(F[0])) * st_wheel_input_psd(&wheel, f[i]);
        printf("%.6g,%.9e,%.9e,%.9e,%.9e,%.9e\n", f[i], creal(alpha),
               cimag(alpha), creal(F[0]), cimag(F[0]), psd);
    }
    rc = 0;
out:
    if (rc && err.msg[0])
        fail(&err);
    free(F);
    st_rec_ws_free(rws);
    st_roughness_free(rough);
    st_force_ws_free(fws);
    st_track_free(t);
    free(f);
    return rc;
}
