/* tests/test_moving_wheels.c — the moving formulation beyond 64 wheels
 * (issue 14: the 64-wheel cap is gone, every per-wheel and per-pair buffer
 * is sized from the train):
 *  - a 17-car train (68 wheels) on the rigid base: below the pad resonance
 *    (141 Hz) the rail's waves decay by 10 dB/m, so cars 5 m apart hardly
 *    feel one another and every wheel's force PSD equals that of the same
 *    wheel of a single car;
 *  - the Doppler correction of an irregular 68-wheel train (4 557 distinct
 *    separations, none repeated): the moving-load Green's function of a
 *    pair does not depend on the other wheels, so each pair's coefficients
 *    equal those of the two wheels alone on the same lattice (exact, to
 *    rounding);
 *  - the 68-wheel train on the damping mat through the moving power
 *    (the bed dissipates part of what the wheels put in: 0 < P_s <= P_t)
 *    and the fixed-point response (finite, positive); under ASan all of it
 *    stays within its buffers (a 68-wheel run once ended in heap
 *    corruption). */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "../src/force/force_impl.h"
#include "slabtrack.h"
#include "st_test.h"

#define N_CARS 17 /* the first train of more than 64 wheels */
#define F_TOP 20.0
#define DF 1.0
#define KAPPA 6.0 /* rad/m: a short lattice; the checks are exact for any */

static st_track *track_of(st_case *c)
{
    st_track *t;
    st_error e;
    if (st_case_validate(c, &e) != ST_OK ||
        st_track_alloc(c, &t, &e) != ST_OK) {
        st_test_true(0, "track: %s", e.msg);
        return NULL;
    }
    return t;
}

/* The moving solve of the case's train up to F_TOP, N = 2, kappa KAPPA. */
static st_moving *solve(const st_track *t, const char *what)
{
    st_moving_opts o;
    st_moving_opts_init(&o);
    o.harmonics = 2;
    o.kappa_max = KAPPA;
    st_moving *m = NULL;
    st_error e;
    if (st_moving_solve(t, &o, F_TOP, DF, &m, &e) != ST_OK) {
        st_test_true(0, "%s: %s", what, e.msg);
        return NULL;
    }
    return m;
}

static void base_case(st_case *c, int model, int n_cars)
{
    st_case_reference(c);
    c->slab.model = model;
    c->isolating_layer.k = 25e6; /* the damping mat (beam bed) */
    c->vehicle.n_cars = n_cars;
    c->solver.harmonics = 2;
    c->solver.kappa_max = KAPPA;
    c->solver.fmax = st_moving_track_fmax(c, F_TOP);
}

static double *psd_of(const st_moving *m)
{
    size_t nk = st_moving_n_freq(m), nw = st_moving_n_wheels(m);
    double *sr = malloc(nk * sizeof *sr);
    double *psd = malloc(nk * nw * sizeof *psd);
    if (!sr || !psd) {
        free(sr), free(psd);
        return NULL;
    }
    for (size_t k = 0; k < nk; k++)
        sr[k] = 1e-12 / pow(st_moving_freq(m, k), 2);
    st_moving_psd(m, sr, psd);
    free(sr);
    return psd;
}

static void test_decoupled_cars(void)
{
    st_case c1, cn;
    base_case(&c1, ST_BED_RIGID, 1);
    base_case(&cn, ST_BED_RIGID, N_CARS);
    /* st_moving_solve reads the train from the track's case: one track
     * each */
    st_track *t = track_of(&cn), *t1 = track_of(&c1);
    st_moving *mn = t ? solve(t, "17 cars, rigid base") : NULL;
    st_moving *m1 = t1 ? solve(t1, "one car, rigid base") : NULL;
    if (!m1 || !mn)
        goto done;
    size_t nk = st_moving_n_freq(mn), nw = st_moving_n_wheels(mn);
    st_test_true(nw == 4 * N_CARS && st_moving_n_freq(m1) == nk,
                 "17 cars: %zu wheels (68), %zu frequencies as one car's",
                 nw, nk);
    double *p1 = psd_of(m1), *pn = psd_of(mn), worst = 0.0, fw = 0.0;
    size_t jw = 0;
    for (size_t k = 0; p1 && pn && k < nk; k++)
        for (size_t j = 0; j < nw; j++) {
            double ref = p1[k * 4 + j % 4];
            double d = fabs(pn[k * nw + j] - ref) / ref;
            if (d > worst)
                worst = d, fw = st_moving_freq(mn, k), jw = j;
        }
    /* coupling through 5+ m of rail decaying 10 dB/m (e^{-βx} ≈ 3e-3 at the
     * nearest wheels of two cars) and the two trains' different lattice
     * rings (sized from their spreads): 6e-4 measured */
    st_test_le(worst, 2e-3, "rigid base, 300 km/h, 0-20 Hz: each of 68 wheels' "
               "force PSD vs the same wheel of one car, worst relative "
               "difference (wheel %zu at %.2f Hz)", jw + 1, fw);
    free(p1), free(pn);
done:
    st_moving_free(m1), st_moving_free(mn);
    st_track_free(t1), st_track_free(t);
}

static void test_irregular_pairs(void)
{
    st_case c;
    base_case(&c, ST_BED_RIGID, 1);
    st_track *t = track_of(&c);
    if (!t)
        return;
    enum { NW = 68, N = 1, NM = 4 * N + 1, NI = 12, NXI = 16 };
    /* positions spread over 60 m without a repeated separation:
     * x_j = -0.9 j - 0.013 j² (every difference distinct) */
    double x[NW];
    for (int j = 0; j < NW; j++)
        x[j] = 3.115 - 0.9 * j - 0.013 * j * j;
    double v = c.vehicle.speed, fL = v / st_case_period(&c);
    double delta = fL / 15.0;
    size_t n2 = (size_t)NW * NW;
    double complex *all = calloc((size_t)NI * NM * n2, sizeof *all);
    double complex *two = calloc((size_t)NI * NM * 4, sizeof *two);
    st_error e;
    int rc = all && two ? st_doppler_correct_band(t, v, x, NW, N, NXI, delta,
                                                  0.5, NI, KAPPA, 1, 12, NULL,
                                                  all, &e)
                        : ST_ENOMEM;
    st_test_true(rc == ST_OK, "Doppler correction of 68 irregular wheels "
                 "(4557 separations): %s", rc == ST_OK ? "ok" : e.msg);
    static const int pa[6] = {0, 0, 67, 33, 64, 5};
    static const int pb[6] = {1, 67, 0, 34, 65, 66};
    double worst = 0.0, big = 0.0;
    for (int p = 0; rc == ST_OK && p < 6; p++) {
        double xp[2] = {x[pa[p]], x[pb[p]]};
        for (size_t z = 0; z < (size_t)NI * NM * 4; z++)
            two[z] = 0.0;
        rc = st_doppler_correct_band(t, v, xp, 2, N, NXI, delta, 0.5, NI,
                                     KAPPA, 1, 12, NULL, two, &e);
        for (size_t k = 0; rc == ST_OK && k < NI; k++)
            for (size_t mi = 0; mi < NM; mi++)
                for (int a = 0; a < 2; a++)
                    for (int b = 0; b < 2; b++) {
                        size_t ia = (size_t)(a ? pb[p] : pa[p]);
                        size_t ib = (size_t)(b ? pb[p] : pa[p]);
                        double complex r = two[(k * NM + mi) * 4 + a + 2 * b];
                        double complex g = all[(k * NM + mi) * n2 + ia + ib * NW];
                        worst = fmax(worst, cabs(g - r));
                        big = fmax(big, cabs(r));
                    }
    }
    st_test_true(rc == ST_OK && big > 0.0, "the pairs alone: %s",
                 rc == ST_OK ? "ok" : e.msg);
    st_test_le(worst / big, 1e-10, "6 pairs of the 68 wheels (first, last, "
               "the 65th) against the pair alone, 12 Omega x 5 harmonics x 4 "
               "entries: max |difference| / max |B|");
    free(all), free(two);
    st_track_free(t);
}

/* The grouping of the wheel separations (st_doppler_separations, sorted)
 * against its definition, the greedy one: every pair in turn joins the
 * first separation found so far within 1e-9 L, or opens a new one.  Same
 * count, same representative values, same pair table, on the reference
 * two-car train (8 wheels, regular) and on 200 irregular wheels (every difference
 * distinct but the zero ones); and every pair lies within 1e-9 L of its
 * representative. */
static size_t greedy(const double *x, size_t nw, double L, double *sep,
                     int *pair)
{
    size_t nu = 0;
    for (size_t a = 0; a < nw; a++)
        for (size_t b = 0; b < nw; b++) {
            double s = x[a] - x[b];
            size_t u = 0;
            while (u < nu && fabs(sep[u] - s) > 1e-9 * L)
                u++;
            if (u == nu)
                sep[nu++] = s;
            pair[a + b * nw] = (int)u;
        }
    return nu;
}

static void test_separations(void)
{
    st_case c;
    base_case(&c, ST_BED_RIGID, 2);
    double L = st_case_period(&c);
    enum { NW_MAX = 200 };
    static double x[NW_MAX];
    size_t n2 = (size_t)NW_MAX * NW_MAX;
    double *s1 = malloc(n2 * sizeof *s1), *s2 = malloc(n2 * sizeof *s2);
    int *p1 = malloc(n2 * sizeof *p1), *p2 = malloc(n2 * sizeof *p2);
    if (!s1 || !s2 || !p1 || !p2) {
        st_test_true(0, "separations: out of memory");
        free(s1), free(s2), free(p1), free(p2);
        return;
    }
    for (int train = 0; train < 2; train++) {
        size_t nw = train ? NW_MAX : 8;
        if (train)
            for (size_t j = 0; j < nw; j++)
                x[j] = 3.115 - 0.9 * (double)j - 0.013 * (double)(j * j);
        else /* two cars of two bogies (wheelbase 2.5 m), 45 m in all */
            for (size_t j = 0; j < nw; j++)
                x[j] = 3.115 - (double)(j / 4) * 25.0 -
                       (double)((j % 4) / 2) * 17.5 - (double)(j % 2) * 2.5;
        size_t nu = st_doppler_separations(x, nw, L, s1, p1);
        size_t ng = greedy(x, nw, L, s2, p2);
        int same = nu == ng && memcmp(s1, s2, nu * sizeof *s1) == 0 &&
                   memcmp(p1, p2, nw * nw * sizeof *p1) == 0;
        double off = 0.0;
        for (size_t a = 0; a < nw; a++)
            for (size_t b = 0; b < nw; b++)
                off = fmax(off, fabs(s1[p1[a + b * nw]] - (x[a] - x[b])));
        st_test_true(same && off <= 1e-9 * L, "%zu wheels (%s): %zu distinct "
                     "separations, the greedy grouping %zu; values and pair "
                     "table %s; worst pair off its representative %.1e m",
                     nw, train ? "irregular" : "two cars", nu, ng,
                     same ? "identical" : "DIFFER", off);
    }
    free(s1), free(s2), free(p1), free(p2);
}

static void test_power_response(void)
{
    st_case c;
    base_case(&c, ST_BED_BEAM, N_CARS);
    st_track *t = track_of(&c);
    if (!t)
        return;
    st_moving *m = solve(t, "17 cars, damping mat");
    if (!m) {
        st_track_free(t);
        return;
    }
    size_t nk = st_moving_n_freq(m), nw = st_moving_n_wheels(m);
    double *sr = malloc(nk * sizeof *sr), *ps = malloc(nk * sizeof *ps);
    double *pi = malloc(nk * nw * sizeof *pi);
    st_error e;
    int rc = ST_ENOMEM;
    if (sr && ps && pi) {
        for (size_t k = 0; k < nk; k++)
            sr[k] = 1e-12;
        rc = st_moving_power_psd(t, m, sr, KAPPA, ps, pi, &e);
    }
    double bed = 0.0, in = 0.0;
    int finite = rc == ST_OK;
    for (size_t k = 0; rc == ST_OK && k < nk; k++) {
        finite = finite && isfinite(ps[k]);
        bed += ps[k];
        for (size_t j = 0; j < nw; j++) {
            finite = finite && isfinite(pi[k * nw + j]);
            in += pi[k * nw + j];
        }
    }
    st_test_true(rc == ST_OK && finite && bed > 0.0 && bed <= in,
                 "68 wheels, damping mat, 300 km/h, 0-%g Hz: moving power "
                 "computed (%s), finite, 0 < P_s = %.4g <= P_t = %.4g (sums "
                 "over %zu bins)", F_TOP, rc ? e.msg : "ok", bed, in, nk);
    free(sr), free(ps), free(pi);
    st_moving_free(m);
    st_track_free(t);

    /* the response solves the forces up to v kappa_max/2π above its band:
     * a shorter kappa keeps that solve small (this part checks the
     * buffers, not convergence) */
    c.solver.kappa_max = 3.0;
    st_at at[2] = {{ST_AT_RAIL, 3.115, 0.0}, {ST_AT_SLAB, 2.0, 0.0}};
    st_response_opts o;
    st_response_opts_init(&o);
    o.fmin = 10.0, o.fmax = F_TOP, o.df = DF, o.roughness_only = 1;
    st_response *r = NULL;
    rc = st_response_compute(&c, at, 2, &o, &r, &e);
    int ok = rc == ST_OK && r->n_wheels == nw && r->nf > 0;
    for (size_t z = 0; ok && z < r->nf * 2; z++)
        ok = isfinite(r->esd[z]) && r->esd[z] > 0.0;
    st_test_true(ok, "68 wheels: fixed-point response at the rail and the "
                 "slab, 10-%g Hz: %s, %zu bins, every ESD finite and > 0",
                 F_TOP, rc ? e.msg : "computed", rc ? (size_t)0 : r->nf);
    st_response_free(r);
}

/* A train too long for the lattice ring on a slowly decaying track (17
 * cars 60 m apart, 1.3 km, on the damping mat's beam bed, whose slab
 * bounce decays by 1.08 dB/m) is refused before any lattice is built, and
 * the message names both ways out: the quasi-static Doppler term and the
 * train's keys. */
static void test_ring_refused(void)
{
    st_case c;
    base_case(&c, ST_BED_BEAM, N_CARS);
    c.vehicle.car_gap = 60.0;
    st_track *t = track_of(&c);
    if (!t)
        return;
    st_moving_opts o;
    st_moving_opts_init(&o);
    o.harmonics = 2;
    o.kappa_max = KAPPA;
    st_moving *m = NULL;
    st_error e = {0};
    int rc = st_moving_solve(t, &o, F_TOP, DF, &m, &e);
    st_test_true(rc == ST_EINVAL && strstr(e.msg, "solver.doppler = "
                                                  "quasi-static") &&
                     strstr(e.msg, "vehicle.n_cars") &&
                     strstr(e.msg, "vehicle.car_gap"),
                 "17 cars 60 m apart on the damping mat: refused (rc %d, "
                 "ST_EINVAL %d) naming solver.doppler and the train's keys: "
                 "%s", rc, ST_EINVAL, rc ? e.msg : "computed");
    st_moving_free(m);
    st_track_free(t);
}

int main(void)
{
    gsl_set_error_handler_off();
    test_separations();
    test_irregular_pairs();
    test_decoupled_cars();
    test_power_response();
    test_ring_refused();
    return st_test_summary();
}
