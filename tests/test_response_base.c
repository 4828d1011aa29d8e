/* tests/test_response_base.c — baseplate points of the fixed-point response
 * (src/response/, docs/RESPONSE.md, the [foundation] of docs/TRACK_BED.md):
 *  (a) a rigid slab on the layer on a rigid baseplate on the foundation is a
 *      two-mass system: whatever drives the slab, the baseplate follows it
 *      by H = K̃_g/(K̃_g + K̃_f − ω² m_b) (complex stiffnesses K(1 + iη)),
 *      so at the centre (where pitch and roll vanish) the baseplate/slab
 *      ratio of the bed map is H and of the passage ESDs |H|²;
 *  (b) a very stiff foundation: the baseplate stops moving and the rail
 *      and slab responses are those of the model without a foundation;
 *  (c) energy: with no viscous modal damping, the layer's and the
 *      foundation's dissipation from the slab and baseplate fields equals
 *      the moving track-bed power of `power` (the fastener forces' work);
 *  (d) bad baseplate points refused before computing, library and CLI. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <gsl/gsl_integration.h>

#include "slabtrack.h"
#include "st_test.h"
#include "response_refused.h"
#include "../src/track/bed_point_map.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* The damping mat (25 MPa/m) on a 40 MPa/m foundation, η_f = η_g = 0.1
 * and no viscous modal damping (the modal damping is then exact for rigid
 * bodies: docs/TRACK_BED.md, "Damping"), one wheel, a small plate basis. */
static void mat_on_foundation(st_case *c, int rigid_slab)
{
    st_case_reference(c);
    c->vehicle.model = ST_VEHICLE_WHEEL;
    c->isolating_layer.k = 25e6;
    c->isolating_layer.loss_factor = 0.1;
    c->foundation.stiffness = 40e6;
    c->foundation.loss_factor = 0.1;
    c->foundation.baseplate = ST_BASEPLATE_RIGID;
    c->slab.damping_ratio = 0.0;
    c->slab.basis_order = 8;
    c->slab.f_max = rigid_slab ? 5.0 : 400.0; /* 5 Hz: the rigid modes only */
    c->solver.harmonics = 3;
}

static double mu_of(const st_layer *a, const st_layer *b)
{
    return a->density * a->height + (b ? b->density * b->height : 0.0);
}

static double complex two_mass_ratio(const st_case *c, double f)
{
    double L = c->slab.length, Ws = c->slab.slab.width, Wb = c->slab.baseplate.width;
    double mb = mu_of(&c->slab.baseplate, NULL) * L * Wb, w = 2 * M_PI * f;
    double complex Kg = c->isolating_layer.k * L * Ws * (1 + I * c->isolating_layer.loss_factor);
    double complex Kf = c->foundation.stiffness * L * Wb * (1 + I * c->foundation.loss_factor);
    return Kg / (Kg + Kf - w * w * mb);
}

/* (a) the two-mass ratio: the bed map's rows (complex) and the ESDs */
static void test_two_mass(void)
{
    st_case c;
    mat_on_foundation(&c, 1);
    double L = c.slab.length, xy[2] = {0.5 * L, 0.0};
    st_bed_modes *bed = NULL;
    st_track *t = NULL;
    st_error e;
    if (st_bed_modes_at_baseplate(&c, xy, 1, xy, 1, &bed, &e) != ST_OK ||
        st_track_alloc_with_bed(&c, bed, &t, &e) != ST_OK) {
        st_test_true(0, "rigid slab on a rigid baseplate: %s", e.msg);
        goto done;
    }
    st_test_true(bed->n_modes == 6, "rigid slab and baseplate: %zu coupled "
                 "modes (bounce, pitch, roll of each)", bed->n_modes);
    size_t nm = bed->n_modes;
    double *shape = malloc(2 * nm * sizeof *shape);
    for (size_t i = 0; i < nm; i++) {
        shape[0 + 2 * i] = bed->grid_shape[bed->n_grid - 1 + i * bed->n_grid];
        shape[1 + 2 * i] = bed->base_shape[bed->n_base - 1 + i * bed->n_base];
    }
    /* the coupled bounces are near 22.3 and 60.5 Hz */
    static const double fo[7] = {5, 15, 22.3, 40, 60.5, 90, 300};
    st_rec_ws *ws = st_rec_ws_alloc(t, 8);
    double worst = 0, fw = 0;
    for (int q = 0; q < 7; q++) {
        double complex G[128];
        int ng = 0;
        if (st_track_bed_point_map(t, fo[q], ws, shape, 2, 2, G, &ng, &e) != ST_OK) {
            st_test_true(0, "bed map: %s", e.msg);
            break;
        }
        double complex H = two_mass_ratio(&c, fo[q]);
        for (int j = 0; j < ng; j++) {
            double er = cabs(G[1 + 2 * j] / G[2 * j] - H) / cabs(H);
            if (er > worst)
                worst = er, fw = fo[q];
        }
        st_test_note("two-mass, %.1f Hz: baseplate/slab at the centre %.6e%+.6ei, "
                     "closed form %.6e%+.6ei", fo[q], creal(G[1] / G[0]),
                     cimag(G[1] / G[0]), creal(H), cimag(H));
    }
    st_rec_ws_free(ws);
    st_test_le(worst, 1e-9, "rigid slab on a rigid baseplate: baseplate/slab "
               "displacement at (L/2, 0) per fastener deflection = K_g*/(K_g* + "
               "K_f* - w^2 m_b), 5-300 Hz incl. both bounces (worst at %.1f Hz)", fw);
    free(shape);
    /* the command's result: ESD ratio |H|^2 in every bin (df = 1 Hz gives
     * a ring of 15 units: one lattice row per bin, at the bin's centre) */
    st_at at[2] = {{ST_AT_SLAB, 0.5 * L, 0.0}, {ST_AT_BASEPLATE, 0.5 * L, 0.0}};
    st_response_opts o = {.fmin = 5, .fmax = 120, .df = 1, .roughness_only = 1};
    st_response *r = NULL;
    if (st_response_compute(&c, at, 2, &o, &r, &e) != ST_OK) {
        st_test_true(0, "response: %s", e.msg);
        goto done;
    }
    worst = 0, fw = 0;
    for (size_t i = 0; i < r->nf; i++) {
        double complex H = two_mass_ratio(&c, r->f[i]);
        double ref = creal(H * conj(H)), got = r->esd[2 * i + 1] / r->esd[2 * i];
        double er = fabs(got - ref) / ref;
        if (er > worst)
            worst = er, fw = r->f[i];
    }
    st_test_le(worst, 1e-9, "response, rigid slab and baseplate, 300 km/h: "
               "ESD(baseplate)/ESD(slab) at the centre = |H|^2 of the two-mass "
               "system, %zu bins 5-120 Hz (worst at %.2f Hz)", r->nf, fw);
    st_response_free(r);
done:
    st_bed_modes_free(bed);
    st_track_free(t);
}

/* (b) k_f → ∞: the model without a foundation */
static void test_stiff_foundation(void)
{
    st_case c, c0;
    mat_on_foundation(&c, 0);
    c.foundation.baseplate = ST_BASEPLATE_ELASTIC;
    c.foundation.stiffness = 1e13;
    c0 = c;
    c0.foundation.stiffness = 0.0;
    st_at at[3] = {{ST_AT_RAIL, 3.115, 0}, {ST_AT_SLAB, 2.8, 0.75},
                   {ST_AT_BASEPLATE, 2.8, 0.75}};
    st_response_opts o = {.fmin = 10, .fmax = 200, .df = 2};
    st_response *r = NULL, *r0 = NULL;
    st_error e;
    if (st_response_compute(&c, at, 3, &o, &r, &e) != ST_OK ||
        st_response_compute(&c0, at, 2, &o, &r0, &e) != ST_OK) {
        st_test_true(0, "response: %s", e.msg);
        goto done;
    }
    double worst[2] = {0, 0}, base = 0;
    for (size_t i = 0; i < r->nf; i++) {
        for (int k = 0; k < 2; k++)
            worst[k] = fmax(worst[k], fabs(r->esd[3 * i + k] - r0->esd[2 * i + k]) /
                                          r0->esd[2 * i + k]);
        base = fmax(base, r->esd[3 * i + 2] / r->esd[3 * i + 1]);
    }
    double kr = c.isolating_layer.k / c.foundation.stiffness;
    st_test_le(worst[0], 1e-3, "k_f = 1e13 Pa/m (k_g/k_f = %.1e), elastic "
               "baseplate: rail ESD at 3.115 m vs the model without a "
               "foundation, 10-200 Hz", kr);
    st_test_le(worst[1], 1e-3, "... slab ESD at (2.8, 0.75) m vs the model "
               "without a foundation");
    st_test_le(base, 4 * kr * kr, "... baseplate ESD / slab ESD at (2.8, 0.75) "
               "m, at most 4 (k_g/k_f)^2 (the baseplate follows the slab by "
               "about k_g/k_f)");
done:
    st_response_free(r);
    st_response_free(r0);
}

/* (c) energy: with ζ = 0 the power into the bed is dissipated in the layer
 * (η_g k_g |w_s − w_b|² per area over the slab's plan) and the foundation
 * (η_f k_f |w_b|² over the baseplate's); per passage and rail side
 *     P(f) = (v/2L_u) ω [η_g k_g ∫_As E_{s−b} dA + η_f k_f ∫_Ab E_b dA],
 * the fields' ESDs from st_response_esd with the shape rows of w_s − w_b
 * and w_b (Gauss–Legendre points), against st_moving_bed_psd. */
enum { NX = 12, NY = 4 };

static void gauss_plan(double L, double W, double *xy, double *wq)
{
    gsl_integration_glfixed_table *gx = gsl_integration_glfixed_table_alloc(NX);
    gsl_integration_glfixed_table *gy = gsl_integration_glfixed_table_alloc(NY);
    for (int i = 0; i < NX; i++)
        for (int j = 0; j < NY; j++) {
            double x, y, wx, wy;
            gsl_integration_glfixed_point(0, L, (size_t)i, &x, &wx, gx);
            gsl_integration_glfixed_point(-0.5 * W, 0.5 * W, (size_t)j, &y, &wy, gy);
            xy[2 * (i * NY + j)] = x, xy[2 * (i * NY + j) + 1] = y;
            wq[i * NY + j] = wx * wy;
        }
    gsl_integration_glfixed_table_free(gx);
    gsl_integration_glfixed_table_free(gy);
}

static void test_energy(void)
{
    st_case c;
    mat_on_foundation(&c, 0);
    c.solver.fmax = 900.0;
    enum { NP = NX * NY };
    double L = c.slab.length, Lu = st_case_period(&c), v = c.vehicle.speed;
    double xy[2 * NP], bxy[4 * NP], ws[NP], wb[NP];
    gauss_plan(L, c.slab.slab.width, xy, ws);
    memcpy(bxy, xy, sizeof xy);
    gauss_plan(L, c.slab.baseplate.width, bxy + 2 * NP, wb);
    st_bed_modes *bed = NULL;
    st_track *t = NULL;
    st_moving *m = NULL;
    st_error e;
    if (st_bed_modes_at_baseplate(&c, xy, NP, bxy, 2 * NP, &bed, &e) != ST_OK ||
        st_track_alloc_with_bed(&c, bed, &t, &e) != ST_OK) {
        st_test_true(0, "plate on a rigid baseplate: %s", e.msg);
        goto done;
    }
    int N = 3;
    st_moving_opts mo = {.harmonics = N};
    if (st_moving_solve(t, &mo, 80.0, 1.0, &m, &e) != ST_OK) {
        st_test_true(0, "moving: %s", e.msg);
        goto done;
    }
    size_t nk = st_moving_n_freq(m), S = (size_t)(2 * N + 1), nm = bed->n_modes;
    size_t n2 = 2 * NP, g0 = bed->n_grid - NP, b0 = bed->n_base - 2 * NP;
    st_at at[2 * NP];
    double *shape = malloc(n2 * nm * sizeof *shape);
    double complex *F = malloc(nk * S * sizeof *F);
    double *sr = malloc(nk * sizeof *sr), *pb = malloc(nk * sizeof *pb);
    double *esd = malloc(nk * n2 * sizeof *esd);
    for (size_t k = 0; k < n2; k++)
        at[k] = (st_at){k < NP ? ST_AT_SLAB : ST_AT_BASEPLATE, 0, 0};
    for (size_t i = 0; i < nm; i++)
        for (size_t k = 0; k < NP; k++) {
            /* rows 0..NP-1: w_s − w_b on the slab's plan; NP..: w_b */
            shape[k + i * n2] = bed->grid_shape[g0 + k + i * bed->n_grid] -
                                bed->base_shape[b0 + k + i * bed->n_base];
            shape[NP + k + i * n2] = bed->base_shape[b0 + NP + k + i * bed->n_base];
        }
    for (size_t k = 0; k < nk; k++) {
        sr[k] = 1.0;
        for (int n = -N; n <= N; n++)
            F[k * S + (size_t)(n + N)] = st_moving_force(m, k, n, 0);
    }
    double delta = st_moving_df(m), x0 = c.vehicle.wheel_x;
    st_response_lattice in = {
        .speed = v, .n_wheels = 1, .wheel_x = &x0, .harmonics = N,
        .delta = delta, .ring = (long)floor(st_moving_passing_hz(m) / delta + 0.5),
        .n_comp = nk, .force = F, .sr = sr, .kappa_max = ST_DOPPLER_KAPPA_MAX,
        .at = at, .n_at = n2, .slab_shape = shape, .i0 = 0, .n_out = nk};
    if (st_response_esd(t, &in, esd, &e) != ST_OK ||
        st_moving_bed_psd(t, m, sr, 0.0, pb, &e) != ST_OK) {
        st_test_true(0, "response / bed power: %s", e.msg);
    } else {
        double worst = 0, fw = 0, tot[2] = {0, 0}, share = 0;
        for (size_t k = 0; k < nk; k++) {
            double f = st_moving_freq(m, k), om = 2 * M_PI * f, sl = 0, sf = 0;
            if (f < 10.0)
                continue;
            for (size_t q = 0; q < NP; q++) {
                sl += ws[q] * esd[k * n2 + q];
                sf += wb[q] * esd[k * n2 + NP + q];
            }
            sl *= c.isolating_layer.loss_factor * c.isolating_layer.k;
            sf *= c.foundation.loss_factor * c.foundation.stiffness;
            double p = v / (2 * Lu) * om * (sl + sf), er = fabs(p - pb[k]) / pb[k];
            tot[0] += p, tot[1] += pb[k];
            share = fmax(share, sf / (sl + sf));
            if (er > worst)
                worst = er, fw = f;
        }
        st_test_note("the foundation's share of the bed dissipation: up to %.0f %%",
                     100 * share);
        st_test_rel(tot[0], tot[1], 1e-2, "plate on a rigid baseplate on 40 MPa/m, "
                    "300 km/h, 10-80 Hz: layer + foundation dissipation from the "
                    "slab and baseplate fields (%dx%d Gauss points each) vs the "
                    "moving track-bed power of `power` (band total)", NX, NY);
        st_test_le(worst, 1e-2, "... and in every bin (worst at %.1f Hz)", fw);
    }
    free(shape), free(F), free(sr), free(pb), free(esd);
done:
    st_moving_free(m);
    st_bed_modes_free(bed);
    st_track_free(t);
}

/* (d) bad baseplate points: refused before anything is computed */
static void test_bad_points(void)
{
    st_case c, c0;
    mat_on_foundation(&c, 0);
    c0 = c;
    c0.foundation.stiffness = 0.0;
    double L = c.slab.length, Wb = c.slab.baseplate.width;
    st_expect_response_refused(&c0, (st_at){ST_AT_BASEPLATE, 2.0, 0.0},
                   "baseplate point without a [foundation]", "no [foundation]");
    st_expect_response_refused(&c, (st_at){ST_AT_BASEPLATE, L + 0.5 * c.slab.gap, 0.0},
                   "baseplate point on the gap", "gap between baseplates");
    st_expect_response_refused(&c, (st_at){ST_AT_BASEPLATE, 2.0, 0.5 * Wb + 0.01},
                   "baseplate point beyond its edge", "outside the baseplate");
    st_expect_response_refused(&c, (st_at){ST_AT_BASEPLATE, 2.0, NAN},
                   "baseplate point not finite", "not finite");
    st_error e;
    st_at ok = {ST_AT_BASEPLATE, -3.0 * st_case_period(&c) + 1.0, 0.5 * Wb - 0.01};
    st_test_true(st_response_check(&c, &ok, 1, &e) == ST_OK,
                 "a baseplate point under the slab's edge, three units back, "
                 "is accepted");
}

static void cli_refuses(const char *exe, const char *dir, const char *cas,
                        const char *at, const char *needle)
{
    char cmd[2048], out[512], err[512], msg[1024] = "";
    snprintf(out, sizeof out, "%s/out.csv", dir);
    snprintf(err, sizeof err, "%s/err.txt", dir);
    snprintf(cmd, sizeof cmd, "'%s' response %s --at rail:1 --at '%s' -o '%s' "
             "2> '%s'", exe, cas, at, out, err);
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
                 "slabtrack response %s --at %s: non-zero exit, no output file, "
                 "\"%s\"", cas, at, msg);
    remove(out);
    remove(err);
}

static void test_cli(void)
{
    const char *build = getenv("ST_TEST_BUILD");
    char exe[512], dir[] = "/tmp/st_test_response_base_XXXXXX";
    snprintf(exe, sizeof exe, "%s/slabtrack", build && *build ? build : "build");
    if (access(exe, X_OK) != 0 || !mkdtemp(dir)) {
        st_test_true(0, "CLI binary %s and a temporary folder", exe);
        return;
    }
    const char *fc = "cases/crts3_damping_foundation.ini";
    cli_refuses(exe, dir, "cases/crts3_damping.ini", "baseplate:1.0",
                "no [foundation]");
    cli_refuses(exe, dir, fc, "baseplate:5.64", "gap between baseplates");
    cli_refuses(exe, dir, fc, "baseplate:2,1.6", "outside the baseplate");
    cli_refuses(exe, dir, fc, "baseplate:2,", "needs numbers");
    cli_refuses(exe, dir, fc, "baseplate:x", "needs numbers");
    rmdir(dir);
}

int main(void)
{
    test_two_mass();
    test_stiff_foundation();
    test_energy();
    test_bad_points();
    test_cli();
    return st_test_summary();
}
