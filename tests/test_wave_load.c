/* tests/test_wave_load.c — the travelling-wave load e^{−iκx} on the infinite
 * periodic track (st_wave_load_response), the building block of the
 * moving-load Green's function, against the point receptances it must add
 * up to: a Gaussian load g(x) = e^{−(x−x_j)²/2s²}/(√(2π)s) is the wavenumber
 * integral (1/2π)∫ e^{iκx_j} e^{−κ²s²/2} e^{−iκx} dκ, so
 *     (1/2π)∫ e^{iκx_j} e^{−κ²s²/2} u_κ(x_k) dκ  =  ∫ α(x_k, x') g(x') dx',
 * left side by the trapezoidal rule in κ (its error: images of the load
 * 2π/Δκ away), right side by GSL adaptive quadrature of st_receptance_eval.
 * Rigid, beam and plate beds; response points in the loaded span, on a
 * fastener and 7 m away; 30-1900 Hz.  st_wave_load_response runs the
 * batched solver of the moving formulation's lattice (3 201 κ in one
 * batch, phases advanced by recurrence), so this checks that code. */
#include <math.h>
#include <stdlib.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>

#include "slabtrack.h"
#include "st_test.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

typedef struct {
    st_track *t;
    st_rec_ws *ws;
    double f, xk, xj, s;
    int part;
} gauss_ref;

static double integrand(double x, void *p)
{
    gauss_ref *g = p;
    st_point f = {x, ST_RAIL_LEFT}, r = {g->xk, ST_RAIL_LEFT};
    double complex a = 0.0;
    st_error e;
    if (st_receptance_eval(g->t, g->f, ST_LOAD_SYMMETRIC, &f, 1, &r, 1, g->ws,
                           &a, &e) != ST_OK)
        return NAN;
    double w = exp(-(x - g->xj) * (x - g->xj) / (2 * g->s * g->s)) /
               (sqrt(2 * M_PI) * g->s);
    return w * (g->part ? cimag(a) : creal(a));
}

static const char *const bed_name[] = {"rigid", "beam", "plate"};

/* The reference track on bed model at isolating-layer stiffness kg, or
 * NULL (a failed check). */
static st_track *bed_track(int model, double kg)
{
    st_case c;
    st_case_reference(&c);
    c.slab.model = model;
    c.isolating_layer.k = kg;
    st_track *t;
    st_error e;
    if (st_track_alloc(&c, &t, &e) != ST_OK) {
        st_test_true(0, "track: %s", e.msg);
        return NULL;
    }
    return t;
}

static void test_gaussian(int model, double kg)
{
    const char *const *name = bed_name;
    st_track *t = bed_track(model, kg);
    st_error e;
    if (!t)
        return;
    gauss_ref g = {t, st_rec_ws_alloc(t, 1), 0, 0, 3.115, 0.12, 0};
    st_rec_ws *ws = st_rec_ws_alloc(t, 4);
    gsl_integration_workspace *gw = gsl_integration_workspace_alloc(2000);
    const double dk = 0.01, kmax = 8.0 / g.s; /* e^{-32}: the Gaussian's tail */
    int nq = (int)(kmax / dk);
    size_t nk = (size_t)(2 * nq + 1);
    double *kap = malloc(nk * sizeof *kap);
    double complex *u = malloc(4 * nk * sizeof *u);
    for (int q = -nq; q <= nq; q++)
        kap[q + nq] = q * dk;
    static const double fs[] = {30, 120, 300, 1000, 1900};
    const double xk[4] = {3.115, 4.1, 0.28 + 0.63 * 6, 10.0};
    st_point r[4];
    for (int i = 0; i < 4; i++)
        r[i] = (st_point){xk[i], ST_RAIL_LEFT};
    double worst = 0.0;
    for (int fi = 0; fi < 5; fi++) {
        g.f = fs[fi];
        if (st_wave_load_response(t, g.f, kap[0], dk, nk, r, 4, ws, u, &e) !=
            ST_OK) {
            st_test_true(0, "wave load at %g Hz: %s", g.f, e.msg);
            break;
        }
        for (int i = 0; i < 4; i++) {
            double complex sum = 0.0;
            for (size_t q = 0; q < nk; q++)
                sum += cexp(I * kap[q] * g.xj) *
                       exp(-kap[q] * kap[q] * g.s * g.s / 2) * u[i + 4 * q];
            sum *= dk / (2 * M_PI);
            g.xk = xk[i];
            double res[2], er;
            gsl_function F = {integrand, &g};
            for (g.part = 0; g.part < 2; g.part++)
                gsl_integration_qag(&F, g.xj - 8 * g.s, g.xj + 8 * g.s, 0, 1e-11,
                                    2000, GSL_INTEG_GAUSS61, gw, &res[g.part], &er);
            double complex ref = res[0] + I * res[1];
            worst = fmax(worst, cabs(sum - ref) / cabs(ref));
        }
    }
    st_test_le(worst, 1e-6, "%s bed (k_g %g MPa/m): Gaussian load (s = 0.12 m) "
               "from travelling waves vs quadrature of point receptances, "
               "4 points x 5 frequencies 30-1900 Hz: worst relative error",
               name[model], kg / 1e6);
    gsl_integration_workspace_free(gw);
    free(kap), free(u);
    st_rec_ws_free(ws), st_rec_ws_free(g.ws);
    st_track_free(t);
}

/* Bad input: a non-finite wavenumber is an error, not a number. */
static void test_bad_kappa(void)
{
    st_case c;
    st_case_reference(&c);
    c.slab.model = ST_BED_RIGID;
    st_track *t;
    st_error e;
    if (st_track_alloc(&c, &t, &e) != ST_OK)
        return;
    st_rec_ws *ws = st_rec_ws_alloc(t, 1);
    st_point p = {1.0, ST_RAIL_LEFT};
    double complex u;
    int rc = st_wave_load_response(t, 100.0, NAN, 0.1, 1, &p, 1, ws, &u, &e);
    st_test_true(rc == ST_EINVAL, "kappa = NaN is rejected (%s)", e.msg);
    st_rec_ws_free(ws);
    st_track_free(t);
}

int main(void)
{
    gsl_set_error_handler_off();
    test_gaussian(ST_BED_RIGID, 900e6);
    test_gaussian(ST_BED_BEAM, 25e6);
    test_gaussian(ST_BED_PLATE, 25e6);
    test_gaussian(ST_BED_PLATE, 900e6);
    test_bad_kappa();
    return st_test_summary();
}
