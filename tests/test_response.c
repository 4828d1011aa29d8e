/* tests/test_response.c — the fixed-point response (src/response/):
 *  - a single wheel of constant force on the smeared track (fasteners at
 *    d/20, the continuous-support limit of tests/test_moving.c) against the
 *    closed form of a moving harmonic load on a Timoshenko beam on an
 *    elastic foundation: û(x, ω) = (1/v) G(κ, ω) e^{−iκx}, κ = (ω − Ω)/v,
 *    so under a flat roughness the ESD is (1/v) ∫ dκ/2π |G(κ, ω)|²,
 *    by GSL quadrature;
 *  - v → 0: ESD·v equals the stationary response integrated over the
 *    wheel's position, S_r ∫ dξ |α(x, ξ) F(ξ)|², F(ξ) the stationary
 *    contact force with the wheel at ξ, α the stationary receptance
 *    between the contact and the fixed point (rail and slab points);
 *  - bad points refused before computing, with a message. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <gsl/gsl_integration.h>

#include "slabtrack.h"
#include "smeared_track.h"
#include "st_test.h"
#include "response_refused.h"
#include "../src/track/bed_point_map.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* ---- the smeared track against the closed form ---- */

typedef struct {
    st_smeared_beam sb; /* tests/support/smeared_track.h */
    double w;
    double complex f2; /* a second wheel's force, sep behind the first */
    double sep, v, w_ref;
} beam;

static double g2(double k, void *p)
{
    const beam *b = p;
    /* the second force grows with its frequency Ω = f − vκ/2π, so that the
     * integrand is not even in κ (the phase's sign shows) */
    double om = b->w - b->v * k;
    double complex z = st_smeared_symbol(&b->sb, k, b->w) *
                       (1.0 + b->f2 * om / b->w_ref * cexp(-I * k * b->sep));
    return creal(z * conj(z));
}

static void test_closed_form(void)
{
    st_case c;
    double d = st_smeared_case(&c, 9);
    st_track *t;
    st_error e;
    if (st_track_alloc(&c, &t, &e) != ST_OK) {
        st_test_true(0, "smeared track: %s", e.msg);
        return;
    }
    beam b;
    st_smeared_beam_of(&c, &b.sb);
    double v = c.vehicle.speed, L = st_case_period(&c), fL = v / L;
    long ring = (long)floor(fL / 2.0 + 0.5);
    double delta = fL / (double)ring, kmax = ST_DOPPLER_KAPPA_MAX;
    /* components Ω_k up to the highest output + v κ_max/2π, unit force,
     * flat roughness */
    size_t nk = (size_t)((1200.0 + v * kmax / (2 * M_PI)) / delta) + 2;
    double complex *F = malloc(2 * nk * sizeof *F);
    double *sr = malloc(nk * sizeof *sr);
    gsl_integration_workspace *w = gsl_integration_workspace_alloc(2000);
    /* one wheel, then two: the second 2.5 m behind with force 0.5i Ω/500 Hz */
    for (size_t nw = 1; nw <= 2; nw++) {
        for (size_t k = 0; k < nk; k++) {
            F[k * nw] = 1.0, sr[k] = 1.0;
            if (nw == 2)
                F[k * nw + 1] = 0.5 * I * (k + 0.5) * delta / 500.0;
        }
        b.f2 = nw == 2 ? 0.5 * I : 0.0;
        b.sep = 2.5;
        b.v = v;
        b.w_ref = 2 * M_PI * 500.0;
        double x0[2] = {0.3 * d, 0.3 * d - b.sep};
        st_at at[2] = {{ST_AT_RAIL, 0.5 * d, 0}, {ST_AT_RAIL, 7.3, 0}};
        static const double fo[4] = {200, 400, 800, 1200};
        double worst = 0, fw = 0;
        for (int q = 0; q < 4; q++) {
            size_t i = (size_t)floor(fo[q] / delta);
            st_response_lattice in = {
                .speed = v, .n_wheels = nw, .wheel_x = x0, .harmonics = 0,
                .delta = delta, .ring = ring, .n_comp = nk, .force = F,
                .sr = sr, .kappa_max = kmax, .at = at, .n_at = 2, .i0 = i,
                .n_out = 1};
            double esd[2];
            if (st_response_esd(t, &in, esd, &e) != ST_OK) {
                st_test_true(0, "response lattice: %s", e.msg);
                break;
            }
            /* (1/v) ∫ dκ/2π |G|² |Σ_j F_j e^{iκX_j}|² over |κ| ≤ κ_max:
             * every κ there has its Ω = f − vκ/2π > 0 in the components */
            b.w = 2 * M_PI * (i + 0.5) * delta;
            gsl_function G = {g2, &b};
            double res, err;
            gsl_integration_qag(&G, -kmax, kmax, 0, 1e-10, w->limit,
                                GSL_INTEG_GAUSS31, w, &res, &err);
            double ref = res / (2 * M_PI * v);
            for (int p = 0; p < 2; p++) {
                double er = fabs(esd[p] - ref) / ref;
                st_test_note("smeared track, %zu wheel(s), %.1f Hz, rail at x "
                             "= %g m: ESD %.6e, closed form %.6e m^2 s/Hz, "
                             "rel. error %.2e", nw, (i + 0.5) * delta, at[p].x,
                             esd[p], ref, er);
                if (er > worst)
                    worst = er, fw = (i + 0.5) * delta;
            }
        }
        st_test_le(worst, 1e-3, "%zu wheel(s) on the smeared track, 300 km/h: "
                   "fixed-point ESD vs (1/v) int dk/2pi |G(k, w) sum_j F_j "
                   "e^{ikX_j}|^2 of the Timoshenko beam on the pads, "
                   "200-1200 Hz (worst at %.0f Hz)", nw, fw);
    }
    gsl_integration_workspace_free(w);
    free(F), free(sr);
    st_track_free(t);
}

/* The parametric excitation's field: deterministic forces P_n e^{inω_L t}
 * of one wheel (P_0 the static load) on a smeared track of 90 fine
 * fasteners a unit (f_L = v/L_u = 28.5 Hz, so the lines' wavenumbers
 * κ_n = (ω − nω_L)/v fall within κ_max), against the closed form
 *     E = 2 |(1/v) Σ_n P_n e^{iκ_n X} G(κ_n, ω)|²,  |κ_n| ≤ κ_max. */
static void test_parametric_closed_form(void)
{
    st_case c;
    double d = st_smeared_case(&c, 90);
    st_track *t;
    st_error e;
    if (st_track_alloc(&c, &t, &e) != ST_OK) {
        st_test_true(0, "smeared track: %s", e.msg);
        return;
    }
    beam b;
    st_smeared_beam_of(&c, &b.sb);
    double v = c.vehicle.speed, fL = v / st_case_period(&c);
    long ring = (long)floor(fL / 1.0 + 0.5);
    double delta = fL / (double)ring, kmax = ST_DOPPLER_KAPPA_MAX;
    enum { NP = 2 };
    double complex P[2 * NP + 1] = {0, 0, 1e5, 3e4 + 2e4 * I, 1e4 * I};
    P[0] = conj(P[4]), P[1] = conj(P[3]);
    size_t nk = 4;
    double complex F[4 * (2 * NP + 1)] = {0};
    double sr[4] = {0, 0, 0, 0}, x0 = 0.3 * d;
    st_at at[1] = {{ST_AT_RAIL, 1.3, 0}};
    static const double fo[4] = {20, 47, 100, 150};
    double worst = 0, fw = 0;
    for (int q = 0; q < 4; q++) {
        size_t i = (size_t)floor(fo[q] / delta);
        st_response_lattice in = {
            .speed = v, .n_wheels = 1, .wheel_x = &x0, .harmonics = NP,
            .delta = delta, .ring = ring, .n_comp = nk, .force = F, .sr = sr,
            .kappa_max = kmax, .at = at, .n_at = 1, .i0 = i, .n_out = 1,
            .par = P};
        double esd;
        if (st_response_esd(t, &in, &esd, &e) != ST_OK) {
            st_test_true(0, "response lattice: %s", e.msg);
            break;
        }
        double f = (i + 0.5) * delta, w = 2 * M_PI * f;
        double complex u = 0;
        for (int n = -NP; n <= NP; n++) {
            double k = (w - 2 * M_PI * n * fL) / v;
            if (fabs(k) <= kmax)
                u += P[n + NP] * cexp(I * k * x0) * st_smeared_symbol(&b.sb, k, w) *
                     cexp(-I * k * at[0].x) / v;
        }
        double ref = 2 * creal(u * conj(u)), er = fabs(esd - ref) / ref;
        st_test_note("parametric, smeared track, %.2f Hz: ESD %.6e, closed "
                     "form %.6e m^2 s/Hz, rel. error %.2e", f, esd, ref, er);
        if (er > worst)
            worst = er, fw = f;
    }
    st_test_le(worst, 1e-3, "parametric forces of one wheel (static load and "
               "two harmonics) on the smeared track: fixed-point ESD vs "
               "2|(1/v) sum_n P_n e^{ik_nX} G(k_n, w)|^2, 20-150 Hz (worst at "
               "%.1f Hz)", fw);
    st_track_free(t);
}

/* ---- v → 0: the stationary response over the wheel's positions ----
 *
 * One wheel on the beam bed at v: ESD·v against
 *     S_r ∫ dξ |α(x, ξ; f) F(ξ; f)|²,
 * F(ξ) the stationary contact force with the wheel at ξ (a track per
 * position over one period, as tests/test_moving.c), α the stationary
 * receptance from the contact to the rail point (st_receptance_eval); a
 * slab point reads the rail deflections at its unit's fasteners through
 * the same bed map as the library (st_track_bed_point_map), so for it
 * the check covers the Floquet sum, not the map. */
#define VQ 54    /* positions per period */
#define VUNITS 6 /* ξ within ± this many units of the point */

static void stationary_reference(const st_case *c, const st_track *t,
                                 const double *shape, double f,
                                 const st_at *at, double *ref)
{
    double L = st_case_period(c);
    double complex Fq[VQ];
    st_error e;
    for (int q = 0; q < VQ; q++) {
        st_case cq = *c;
        cq.vehicle.wheel_x = L * q / VQ;
        st_track *tq;
        if (st_track_alloc(&cq, &tq, &e) != ST_OK) {
            st_test_true(0, "track: %s", e.msg);
            return;
        }
        st_force_ws *ws = st_force_ws_alloc(tq, &e);
        if (!ws || st_force_stationary(tq, ws, f, &Fq[q], NULL, &e) != ST_OK)
            st_test_true(0, "stationary force: %s", e.msg);
        st_force_ws_free(ws);
        st_track_free(tq);
    }
    int nf = c->slab.fasteners;
    size_t nx = (size_t)(2 * VUNITS * VQ);
    st_point *fp = malloc(nx * sizeof *fp);
    st_point resp[1 + 64];
    double complex *a = malloc(nx * (1 + (size_t)nf) * sizeof *a);
    st_rec_ws *ws = st_rec_ws_alloc(t, nx);
    double complex G[128];
    int ng = 0;
    resp[0] = (st_point){at[0].x, ST_RAIL_LEFT};
    for (int j = 0; j < nf; j++)
        resp[1 + j] = (st_point){st_case_fastener_x(c, j), ST_RAIL_LEFT};
    for (size_t m = 0; m < nx; m++)
        fp[m] = (st_point){L * ((double)m / VQ - VUNITS), ST_RAIL_LEFT};
    if (st_receptance_eval(t, f, ST_LOAD_SYMMETRIC, fp, nx, resp, 1 + (size_t)nf,
                           ws, a, &e) != ST_OK ||
        st_track_bed_point_map(t, f, ws, shape + 1, 2, 1, G, &ng, &e) != ST_OK)
        st_test_true(0, "stationary receptance: %s", e.msg);
    ref[0] = ref[1] = 0.0;
    for (size_t m = 0; m < nx; m++) {
        double complex F = Fq[m % VQ], ur = a[0 + m * (1 + nf)] * F, us = 0.0;
        for (int j = 0; j < ng; j++)
            us += G[j] * a[1 + j + m * (1 + nf)] * F;
        ref[0] += creal(ur * conj(ur)) * L / VQ;
        ref[1] += creal(us * conj(us)) * L / VQ;
    }
    st_rec_ws_free(ws);
    free(fp), free(a);
}

static void test_low_speed(void)
{
    st_case c;
    st_case_reference(&c);
    c.slab.model = ST_BED_BEAM;
    c.vehicle.model = ST_VEHICLE_WHEEL;
    c.vehicle.speed = 1.0;
    c.solver.fmax = 400.0;
    double L = st_case_period(&c), fL = c.vehicle.speed / L;
    st_at at[2] = {{ST_AT_RAIL, 3.115, 0}, {ST_AT_SLAB, 2.0, 0.3}};
    double xy[2] = {at[1].x, at[1].y};
    st_bed_modes *bed = NULL;
    st_track *t = NULL;
    st_error e;
    if (st_bed_modes_at(&c, 1, xy, 1, &bed, &e) != ST_OK ||
        st_track_alloc_with_bed(&c, bed, &t, &e) != ST_OK) {
        st_test_true(0, "beam bed: %s", e.msg);
        st_bed_modes_free(bed);
        return;
    }
    size_t nm = bed->n_modes;
    double *shape = calloc(2 * nm, sizeof *shape);
    for (size_t i = 0; i < nm; i++)
        shape[1 + 2 * i] = bed->grid_shape[bed->n_grid - 1 + i * bed->n_grid];
    static const double fo[2] = {40.0, 150.0};
    int N = 12;
    st_moving_opts o = {.harmonics = N, .quasi_static = 1};
    st_moving *m = NULL;
    if (st_moving_solve(t, &o, fo[1] + 3.0, fL, &m, &e) != ST_OK) {
        st_test_true(0, "moving at 1 m/s: %s", e.msg);
        goto done;
    }
    size_t nk = st_moving_n_freq(m), S = (size_t)(2 * N + 1);
    double complex *F = malloc(nk * S * sizeof *F);
    double *sr = malloc(nk * sizeof *sr);
    for (size_t k = 0; k < nk; k++) {
        sr[k] = 1.0;
        for (int n = -N; n <= N; n++)
            F[k * S + (size_t)(n + N)] = st_moving_force(m, k, n, 0);
    }
    double delta = st_moving_df(m), x0 = c.vehicle.wheel_x;
    for (int q = 0; q < 2; q++) {
        size_t i = (size_t)floor(fo[q] / delta);
        st_response_lattice in = {
            .speed = c.vehicle.speed, .n_wheels = 1, .wheel_x = &x0,
            .harmonics = N, .delta = delta,
            .ring = (long)floor(st_moving_passing_hz(m) / delta + 0.5),
            .n_comp = nk, .force = F, .sr = sr,
            .kappa_max = ST_DOPPLER_KAPPA_MAX, .at = at, .n_at = 2,
            .slab_shape = shape, .i0 = i, .n_out = 1};
        double esd[2], ref[2] = {0, 0};
        if (st_response_esd(t, &in, esd, &e) != ST_OK) {
            st_test_true(0, "response lattice: %s", e.msg);
            break;
        }
        double f = (i + 0.5) * delta;
        stationary_reference(&c, t, shape, f, at, ref);
        for (int p = 0; p < 2; p++)
            st_test_rel(esd[p] * c.vehicle.speed, ref[p], 2e-3,
                        "v = 1 m/s, %.2f Hz, %s point: ESD*v vs the stationary "
                        "response integrated over the wheel's position "
                        "(m^2 s/Hz * m/s)", f, p ? "slab" : "rail");
    }
    free(F), free(sr);
done:
    st_moving_free(m);
    free(shape);
    st_bed_modes_free(bed);
    st_track_free(t);
}

/* ---- bad points: refused before anything is computed ---- */

static void test_bad_points(void)
{
    st_case c;
    st_case_reference(&c);
    double L = c.slab.length, W = c.slab.slab.width;
    st_expect_response_refused(&c, (st_at){ST_AT_SLAB, 2.0, 0.5 * W + 0.01},
                   "slab point off the slab (y beyond the edge)", "outside the slab");
    st_expect_response_refused(&c, (st_at){ST_AT_SLAB, L + 0.5 * c.slab.gap, 0.0},
                   "slab point on the gap between slabs", "gap between slabs");
    st_expect_response_refused(&c, (st_at){ST_AT_SLAB, 2.0 * L + c.slab.gap + 0.5 * c.slab.gap, 0.0},
                   "slab point on the next gap (x modulo L_u)", "gap between slabs");
    st_expect_response_refused(&c, (st_at){ST_AT_RAIL, NAN, 0.0}, "rail point not finite",
                   "not finite");
    st_case cr = c;
    cr.slab.model = ST_BED_RIGID;
    st_expect_response_refused(&cr, (st_at){ST_AT_SLAB, 2.0, 0.0}, "slab point on a rigid bed",
                   "rigid");
    st_error e;
    st_at ok[2] = {{ST_AT_RAIL, -17.3, 0}, {ST_AT_SLAB, L + c.slab.gap + 1.0, 0.2}};
    st_test_true(st_response_check(&c, ok, 2, &e) == ST_OK,
                 "a rail point anywhere and a slab point on the next slab are "
                 "accepted");
}

/* ---- the command line: bad points stop before computing, no output ---- */

static void cli_refuses(const char *exe, const char *dir, const char *at,
                        const char *needle)
{
    char cmd[2048], out[512], err[512], msg[1024] = "";
    snprintf(out, sizeof out, "%s/out.csv", dir);
    snprintf(err, sizeof err, "%s/err.txt", dir);
    snprintf(cmd, sizeof cmd, "'%s' response cases/crts3_damping.ini --at "
             "rail:1 --at '%s' -o '%s' --bands-out '%s/b.csv' 2> '%s'", exe,
             at, out, dir, err);
    int rc = system(cmd);
    FILE *f = fopen(err, "r");
    size_t n = f ? fread(msg, 1, sizeof msg - 1, f) : 0;
    msg[n] = '\0';
    if (f)
        fclose(f);
    char *nl = strchr(msg, '\n');
    if (nl)
        *nl = '\0';
    int wrote = access(out, F_OK) == 0;
    st_test_true(rc != 0 && strstr(msg, needle) && !wrote,
                 "slabtrack response --at %s: non-zero exit, no output file, "
                 "\"%s\"", at, msg);
    remove(out);
}

static void test_cli(void)
{
    const char *build = getenv("ST_TEST_BUILD");
    char exe[512], dir[] = "/tmp/st_test_response_XXXXXX";
    snprintf(exe, sizeof exe, "%s/slabtrack", build && *build ? build : "build");
    if (access(exe, X_OK) != 0 || !mkdtemp(dir)) {
        st_test_true(0, "CLI binary %s and a temporary folder", exe);
        return;
    }
    cli_refuses(exe, dir, "baseplate:1.0", "no [foundation]");
    cli_refuses(exe, dir, "slab:5.64,0", "gap between slabs");
    cli_refuses(exe, dir, "slab:2,3", "outside the slab");
    cli_refuses(exe, dir, "slab:2", "slab:X,Y needs two numbers");
    cli_refuses(exe, dir, "track:2", "must be rail:X, slab:X,Y or baseplate");
    char b[600];
    snprintf(b, sizeof b, "%s/b.csv", dir);
    remove(b);
    snprintf(b, sizeof b, "%s/err.txt", dir);
    remove(b);
    rmdir(dir);
}

/* ---- energy: the layer's dissipation from the slab field = `power` ----
 *
 * With no modal damping (ζ = 0) the power flowing into the track bed is
 * what the isolating layer dissipates, ω η_g k_g w² per area; one passage
 * over a unit dissipates ∫_unit dA ω η_g k_g E_w(f) df (E_w the slab
 * point's ESD), and v/L_u units pass per second, so per rail side
 *     P_bed(f) = (v / 2L_u) ω η_g k_g ∫_unit E_w(x, y, f) dA,
 * integrated here by Gauss–Legendre over the slab, against the moving
 * track-bed power of `power` (st_moving_bed_psd: the fastener forces'
 * work, from the rail deflections, another path). */
static void test_energy(void)
{
    st_case c;
    st_case_reference(&c);
    c.vehicle.model = ST_VEHICLE_WHEEL;
    c.slab.damping_ratio = 0.0;
    c.slab.f_max = 400.0;
    c.solver.fmax = 900.0;
    double L = c.slab.length, W = c.slab.slab.width, Lu = st_case_period(&c);
    enum { NX = 16, NY = 6 };
    gsl_integration_glfixed_table *gx = gsl_integration_glfixed_table_alloc(NX);
    gsl_integration_glfixed_table *gy = gsl_integration_glfixed_table_alloc(NY);
    double xy[2 * NX * NY], wq[NX * NY];
    st_at at[NX * NY];
    for (int i = 0; i < NX; i++)
        for (int j = 0; j < NY; j++) {
            double x, y, wx, wy;
            gsl_integration_glfixed_point(0, L, (size_t)i, &x, &wx, gx);
            gsl_integration_glfixed_point(-0.5 * W, 0.5 * W, (size_t)j, &y, &wy, gy);
            int k = i * NY + j;
            xy[2 * k] = x, xy[2 * k + 1] = y, wq[k] = wx * wy;
            at[k] = (st_at){ST_AT_SLAB, x, y};
        }
    gsl_integration_glfixed_table_free(gx);
    gsl_integration_glfixed_table_free(gy);
    st_bed_modes *bed = NULL;
    st_track *t = NULL;
    st_moving *m = NULL;
    st_error e;
    size_t np = NX * NY;
    if (st_bed_modes_at(&c, 1, xy, np, &bed, &e) != ST_OK ||
        st_track_alloc_with_bed(&c, bed, &t, &e) != ST_OK) {
        st_test_true(0, "plate bed: %s", e.msg);
        goto done;
    }
    int N = 3;
    st_moving_opts o = {.harmonics = N};
    if (st_moving_solve(t, &o, 80.0, 2.0, &m, &e) != ST_OK) {
        st_test_true(0, "moving: %s", e.msg);
        goto done;
    }
    size_t nk = st_moving_n_freq(m), S = (size_t)(2 * N + 1), nm = bed->n_modes;
    double *shape = malloc(np * nm * sizeof *shape);
    double complex *F = malloc(nk * S * sizeof *F);
    double *sr = malloc(nk * sizeof *sr), *pb = malloc(nk * sizeof *pb);
    double *esd = malloc(nk * np * sizeof *esd);
    for (size_t i = 0; i < nm; i++)
        for (size_t k = 0; k < np; k++)
            shape[k + i * np] = bed->grid_shape[bed->n_grid - np + k + i * bed->n_grid];
    for (size_t k = 0; k < nk; k++) {
        sr[k] = 1.0;
        for (int n = -N; n <= N; n++)
            F[k * S + (size_t)(n + N)] = st_moving_force(m, k, n, 0);
    }
    double delta = st_moving_df(m), x0 = c.vehicle.wheel_x, v = c.vehicle.speed;
    st_response_lattice in = {
        .speed = v, .n_wheels = 1, .wheel_x = &x0, .harmonics = N,
        .delta = delta, .ring = (long)floor(st_moving_passing_hz(m) / delta + 0.5),
        .n_comp = nk, .force = F, .sr = sr, .kappa_max = ST_DOPPLER_KAPPA_MAX,
        .at = at, .n_at = np, .slab_shape = shape, .i0 = 0, .n_out = nk};
    if (st_response_esd(t, &in, esd, &e) != ST_OK ||
        st_moving_bed_psd(t, m, sr, 0.0, pb, &e) != ST_OK) {
        st_test_true(0, "response / bed power: %s", e.msg);
    } else {
        double worst = 0, fw = 0, tot[2] = {0, 0};
        for (size_t k = 0; k < nk; k++) {
            double f = st_moving_freq(m, k), om = 2 * M_PI * f, sum = 0;
            if (f < 10.0)
                continue;
            for (size_t q = 0; q < np; q++)
                sum += wq[q] * esd[k * np + q];
            double p = v / (2 * Lu) * om * c.isolating_layer.loss_factor *
                       c.isolating_layer.k * sum;
            double er = fabs(p - pb[k]) / pb[k];
            tot[0] += p, tot[1] += pb[k];
            if (er > worst)
                worst = er, fw = f;
        }
        st_test_rel(tot[0], tot[1], 1e-2, "plate bed, 300 km/h, 10-80 Hz: the "
                    "layer's dissipation from the slab field (%dx%d Gauss "
                    "points) vs the moving track-bed power of `power` (W per "
                    "unit roughness PSD, band total)", NX, NY);
        st_test_le(worst, 1e-2, "... and in every bin (worst at %.1f Hz)", fw);
    }
    free(shape), free(F), free(sr), free(pb), free(esd);
done:
    st_moving_free(m);
    st_bed_modes_free(bed);
    st_track_free(t);
}

/* ---- the command's result: PSD = ESD/T_p, its derivatives, bands ---- */
static void test_compute(void)
{
    st_case c;
    st_case_reference(&c);
    c.slab.model = ST_BED_BEAM;
    c.vehicle.model = ST_VEHICLE_WHEEL;
    c.solver.harmonics = 3;
    st_at at[2] = {{ST_AT_RAIL, 3.115, 0}, {ST_AT_SLAB, 2.0, 0.0}};
    st_response_opts o = {.fmin = 20, .fmax = 60, .df = 1};
    st_response *r = NULL;
    st_error e;
    if (st_response_compute(&c, at, 2, &o, &r, &e) != ST_OK) {
        st_test_true(0, "response: %s", e.msg);
        return;
    }
    double Tp = 2 * st_case_period(&c) / c.vehicle.speed, worst = 0;
    st_test_rel(r->window_s, Tp, 1e-12, "default passage window of one wheel: "
                "(0 + 2 L_u)/v (s)");
    for (size_t i = 0; i < r->nf; i++)
        for (size_t k = 0; k < 2; k++) {
            size_t z = i * 2 + k;
            double w2 = pow(2 * M_PI * r->f[i], 2);
            worst = fmax(worst, fabs(r->disp[z] * Tp - r->esd[z]) / r->esd[z]);
            worst = fmax(worst, fabs(r->vel[z] - w2 * r->disp[z]) / r->vel[z]);
            worst = fmax(worst, fabs(r->accel[z] - w2 * w2 * r->disp[z]) / r->accel[z]);
        }
    st_test_le(worst, 1e-12, "PSD = ESD/T_p, velocity w^2, acceleration w^4 "
               "times the displacement PSD (%zu bins, 2 points)", r->nf);
    int band[16];
    double adb[16], vdb[16];
    size_t nb = st_response_bands(r, 0, band, adb, vdb, 16);
    /* 25, 31.5, 40 and 50 Hz lie inside 20-60 Hz (the 20 Hz band's lower
     * edge, 17.8 Hz, does not) */
    int finite = 1;
    for (size_t q = 0; q < nb; q++)
        finite = finite && isfinite(adb[q]) && isfinite(vdb[q]);
    st_test_true(finite, "every band level is a number");
    st_test_true(nb == 4 && st_third_octave_nominal(band[0]) == 25.0,
                 "bands inside 20-60 Hz: %zu, first %g Hz", nb,
                 nb ? st_third_octave_nominal(band[0]) : 0.0);
    if (nb == 4) {
        /* the 40 Hz band by hand: edges 35.5..44.7 Hz, trapezoidal */
        double lo, hi, sa = 0;
        st_third_octave_edges(band[2], &lo, &hi);
        for (size_t i = 0; i + 1 < r->nf; i++) {
            double a = fmax(r->f[i], lo), b = fmin(r->f[i + 1], hi);
            if (b <= a)
                continue;
            double h = r->f[i + 1] - r->f[i];
            double ya = r->accel[i * 2] + (r->accel[(i + 1) * 2] - r->accel[i * 2]) * (a - r->f[i]) / h;
            double yb = r->accel[i * 2] + (r->accel[(i + 1) * 2] - r->accel[i * 2]) * (b - r->f[i]) / h;
            sa += 0.5 * (ya + yb) * (b - a);
        }
        st_test_abs(adb[2], 10 * log10(sa / 1e-12), 1e-9, "40 Hz band "
                    "acceleration level dB re 1e-6 m/s^2 vs the band "
                    "integral by hand");
    }
    st_response_free(r);
}

int main(void)
{
    test_closed_form();
    test_parametric_closed_form();
    test_low_speed();
    test_energy();
    test_compute();
    test_bad_points();
    test_cli();
    return st_test_summary();
}
