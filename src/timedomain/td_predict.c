/* src/timedomain/td_predict.c — the frequency-domain prediction that a
 * time-domain record is set beside (slabtrack compare).
 *
 * The force PSD is the moving formulation's (st_moving_psd: every sideband
 * of every roughness component), the rail deflection under the moving
 * contact st_moving_deflection_psd's (from the same harmonics, without
 * another track solve).  The
 * acceleration is (2πf)² times the deflection: d²/dt² of the rail
 * deflection under the wheel, which is what a time-domain code that
 * records the rail under the contact gives. */
#include <complex.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "timedomain_impl.h"

void st_td_prediction_free(st_td_prediction *p)
{
    if (!p)
        return;
    free(p->f), free(p->force_psd), free(p->accel_psd), free(p->bed_psd);
    free(p->impact_psd);
    free(p->line_f), free(p->line_force), free(p->line_accel);
    free(p);
}

/* A_W (nw × nw) at the signed frequency f (α(−ω) = conj α(ω)). */
static int wheel_rec(st_vehicle *v, double f, size_t nw, double complex *A,
                     st_error *err)
{
    int st = st_vehicle_receptance(v, fabs(f), A, err);
    if (st == ST_OK && f < 0)
        for (size_t i = 0; i < nw * nw; i++)
            A[i] = conj(A[i]);
    return st;
}

/* The rail acceleration PSD under wheel j: (2πf)^4 times the deflection
 * PSD of st_moving_deflection_psd. */
static int accel_psd(const st_moving *m, const double *sr, size_t j,
                     double *out, st_error *err)
{
    size_t nk = st_moving_n_freq(m), nw = st_moving_n_wheels(m);
    double *all = malloc(nk * nw * sizeof *all);
    if (!all)
        ST_ERROR(err, ST_ENOMEM, "prediction: out of memory");
    st_moving_deflection_psd(m, sr, all);
    for (size_t o = 0; o < nk; o++) {
        double w2 = pow(2.0 * M_PI * st_moving_freq(m, o), 2);
        out[o] = all[o * nw + j] * w2 * w2;
    }
    free(all);
    return ST_OK;
}

static int lines(const st_track *t, st_vehicle *veh, int N, size_t j,
                 double kh, double fL, st_td_prediction *p, double complex *A,
                 st_error *err)
{
    size_t nw = st_vehicle_n_wheels(veh);
    const st_case *c = st_track_case(t);
    st_moving_opts o;
    st_moving_opts_init(&o);
    o.harmonics = N;
    o.quasi_static = !c->solver.doppler;
    o.kappa_max = c->solver.kappa_max;
    double complex *Fn = malloc((size_t)(2 * N + 1) * nw * sizeof *Fn);
    if (!Fn)
        ST_ERROR(err, ST_ENOMEM, "prediction: out of memory");
    int st = st_moving_parametric(t, &o, Fn, err);
    for (int n = 1; st == ST_OK && n <= N; n++) {
        const double complex *F = Fn + (size_t)(n + N) * nw;
        double f = n * fL, w2 = pow(2.0 * M_PI * f, 2);
        st = wheel_rec(veh, f, nw, A, err);
        double complex u = -F[j] / kh;
        for (size_t l = 0; l < nw; l++)
            u -= A[j + l * nw] * F[l];
        p->line_f[n - 1] = f;
        p->line_force[n - 1] = 2.0 * cabs(F[j]);
        p->line_accel[n - 1] = 2.0 * cabs(u) * w2;
    }
    free(Fn);
    return st;
}

int st_td_predict(const st_track *t, int N, double fmax, double df,
                  double rough_fmin, size_t wheel, st_td_prediction **out,
                  st_error *err)
{
    *out = NULL;
    const st_case *c = st_track_case(t);
    if (N < 1)
        ST_ERROR(err, ST_EINVAL, "prediction: solver.harmonics = %d: need "
                 ">= 1 for the moving formulation", N);
    st_vehicle *veh = NULL;
    st_roughness *rg = NULL;
    st_moving *m = NULL;
    st_moving_opts o;
    st_moving_opts_init(&o);
    o.harmonics = N;
    o.quasi_static = !c->solver.doppler;
    o.kappa_max = c->solver.kappa_max;
    o.kappa_auto = c->solver.kappa_max_auto; /* its range per Ω */
    int st = st_vehicle_alloc(c, &veh, err);
    if (st == ST_OK && wheel >= st_vehicle_n_wheels(veh)) {
        ST_ERROR_SET(err, ST_EINVAL, "prediction: wheel %zu of %zu", wheel + 1,
                     st_vehicle_n_wheels(veh));
        st = ST_EINVAL;
    }
    if (st == ST_OK)
        st = st_roughness_alloc(c, &rg, err);
    if (st == ST_OK)
        st = st_moving_solve(t, &o, fmax, df, &m, err);
    st_td_prediction *p = st == ST_OK ? calloc(1, sizeof *p) : NULL;
    if (st == ST_OK && !p) {
        ST_ERROR_SET(err, ST_ENOMEM, "prediction: out of memory");
        st = ST_ENOMEM;
    }
    size_t nk = m ? st_moving_n_freq(m) : 0, nw = veh ? st_vehicle_n_wheels(veh) : 0;
    double *sr = NULL, *all = NULL;
    double complex *A = NULL;
    if (st == ST_OK) {
        p->n = nk;
        p->n_lines = (size_t)N;
        p->p0 = st_vehicle_static_load(veh);
        p->k_h = st_contact_stiffness(c, p->p0);
        p->f_pass = st_moving_passing_hz(m);
        p->f = malloc(nk * sizeof *p->f);
        p->force_psd = malloc(nk * sizeof *p->force_psd);
        p->accel_psd = malloc(nk * sizeof *p->accel_psd);
        p->line_f = malloc((size_t)N * sizeof(double));
        p->line_force = malloc((size_t)N * sizeof(double));
        p->line_accel = malloc((size_t)N * sizeof(double));
        sr = malloc(nk * sizeof *sr);
        all = malloc(nk * nw * sizeof *all);
        A = malloc(nw * nw * sizeof *A);
        if (!p->f || !p->force_psd || !p->accel_psd || !p->line_f ||
            !p->line_force || !p->line_accel || !sr || !all || !A) {
            ST_ERROR_SET(err, ST_ENOMEM, "prediction: out of memory");
            st = ST_ENOMEM;
        }
    }
    st_wheel_input wi;
    if (st == ST_OK)
        st = st_wheel_input_init(c, rg, p->p0, &wi, err);
    if (st == ST_OK) {
        for (size_t k = 0; k < nk; k++) {
            double f = st_moving_freq(m, k);
            p->f[k] = f;
            sr[k] = f >= rough_fmin ? st_wheel_input_psd(&wi, f) : 0.0;
        }
        st_moving_psd(m, sr, all);
        for (size_t k = 0; k < nk; k++)
            p->force_psd[k] = all[k * nw + wheel];
        st = accel_psd(m, sr, wheel, p->accel_psd, err);
    }
    if (st == ST_OK && c->solver.doppler) {
        double *bed = malloc(nk * sizeof *bed), *imp = malloc(nk * nw * sizeof *imp);
        p->impact_psd = malloc(nk * sizeof *p->impact_psd);
        st = bed && imp && p->impact_psd
                 ? st_moving_power_psd(t, m, sr, c->solver.kappa_max, bed, imp,
                                       err)
                 : ST_ERROR_SET(err, ST_ENOMEM, "prediction: out of memory");
        if (st == ST_OK) {
            for (size_t k = 0; k < nk; k++)
                p->impact_psd[k] = imp[k * nw + wheel];
            if (st_track_bed(t)) {
                p->bed_psd = bed;
                bed = NULL;
            }
        }
        free(bed), free(imp);
    }
    if (st == ST_OK)
        st = lines(t, veh, N, wheel, p->k_h, p->f_pass, p, A, err);
    free(sr), free(all), free(A);
    st_moving_free(m);
    st_roughness_free(rg);
    st_vehicle_free(veh);
    if (st != ST_OK) {
        st_td_prediction_free(p);
        return st;
    }
    *out = p;
    return ST_OK;
}
