/* tests/test_calib.c — calibration of the track bed (st_calibrate)
 * against synthetic measurements from an independent model.
 *
 * Independent model: the closed-form Euler–Bernoulli free–free beam on a
 * Winkler layer, ω_n² = (EI β_n⁴ + k_g W)/(ρA) with cos β_nL cosh β_nL = 1
 * (roots by GSL here), shapes cosh + cos − σ(sinh + sin), bounce and pitch
 * at ω² = k_g/μ.  The code under test uses the exact Timoshenko beam,
 * re-supported in its free–free modal basis, paired by MAC.  The slab is
 * thin (31 mm, h/L = 0.0055) so the Timoshenko–Euler difference δ is
 * small but not zero; it is measured here and, with the noise, gives the
 * tolerance of the recovered keys by the linearised bound
 *     |Δ ln p_k| <= |e|₂ / σ_min(J),
 * J the closed-form Jacobian ∂ ln f_j / ∂ ln p_k of the Euler model, e the
 * vector of relative frequency perturbations (δ + noise), times 1.5 for
 * the nonlinearity.
 *
 * Also: modes 0.5 % apart are paired by shape (plate, rigid-body shapes);
 * the pairing's tie-break and threshold; a non-identifiable pair (the two
 * layers' moduli, free–free) is reported. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_rng.h>

#include "slabtrack.h"
#include "slabtrack_calib.h"
#include "euler_beam.h"
#include "st_test.h"

#define N_SENS 7

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
#define N_BEND 6

static const double sens_x[N_SENS] = {0.15, 0.9, 1.7, 2.55, 3.6, 4.5, 5.45};

/* The thin beam case (start values). */
static st_case beam_case(void)
{
    st_case c;
    st_case_reference(&c);
    c.slab.model = ST_BED_BEAM;
    c.slab.slab.height = 0.021;
    c.slab.filling.height = 0.010;
    c.slab.f_max = 500.0;
    c.isolating_layer.k = 1.2e6;
    return c;
}

/* The same slab as a Mindlin plate with ν = 0: its modes uniform across
 * the width are then exactly the beam's (cylindrical bending), so the
 * Euler closed form is the thin limit of those; the plate's other modes
 * (roll, torsion, transverse) are not measured. */
static st_case plate_case(void)
{
    st_case c = beam_case();
    c.slab.model = ST_BED_PLATE;
    c.slab.slab.poisson_ratio = 0.0;
    c.slab.filling.poisson_ratio = 0.0;
    c.slab.basis_order = 14;
    c.slab.f_max = 150.0;
    return c;
}

static st_sensors *make_sensors(void)
{
    char text[512];
    int n = snprintf(text, sizeof text, "name,x_m,y_m\n");
    for (int k = 0; k < N_SENS; k++)
        n += snprintf(text + n, sizeof text - (size_t)n, "S%d,%g,%g\n", k + 1,
                      sens_x[k], 0.3 * (k % 3) - 0.3);
    st_sensors *s = NULL;
    st_error err;
    if (st_sensors_parse(text, strlen(text), "sensors.csv", &s, &err))
        st_test_true(0, "sensors: %s", err.msg);
    return s;
}

/* Euler modes of case c: f (Hz) and shapes at the sensors; with layer
 * bounce and pitch first (the same ω), then bending 1..N_BEND.  The
 * Jacobian ∂ ln f / ∂ ln(E_slab, k_g) into J (n × 2, column-major). */
static size_t euler_modes(const st_case *c, int supported, double *f,
                          double *shape, double *J)
{
    st_section s, sp, sm;
    st_error err;
    st_section_eval(&c->slab, &s, &err);
    st_case cp = *c, cm = *c;
    cp.slab.slab.youngs_modulus *= 1.0 + 1e-6;
    cm.slab.slab.youngs_modulus *= 1.0 - 1e-6;
    st_section_eval(&cp.slab, &sp, &err);
    st_section_eval(&cm.slab, &sm, &err);
    double dlnei = (log(sp.bending_ei) - log(sm.bending_ei)) / 2e-6;
    double L = c->slab.length, kmu = supported ? c->isolating_layer.k / s.mu : 0;
    size_t n = 0;
    if (supported)
        for (int r = 0; r < 2; r++, n++) {
            f[n] = sqrt(kmu) / (2 * M_PI);
            for (int k = 0; k < N_SENS; k++)
                shape[k + n * N_SENS] = r ? sens_x[k] - L / 2 : 1.0;
            J[n] = 0.0;
            J[n + 12] = 0.5;
        }
    for (int b = 1; b <= N_BEND; b++, n++) {
        double bl = st_euler_root((b + 0.5) * M_PI);
        double wel = s.bending_ei * pow(bl / L, 4) / s.mu, w2 = wel + kmu;
        f[n] = sqrt(w2) / (2 * M_PI);
        for (int k = 0; k < N_SENS; k++)
            shape[k + n * N_SENS] = st_euler_w(bl, L, sens_x[k]);
        J[n] = 0.5 * wel / w2 * dlnei;
        J[n + 12] = 0.5 * kmu / w2;
    }
    /* J is stored with a column stride of 12 */
    return n;
}

static double sigma_min_2(const double *J, size_t n)
{
    double a = 0, b = 0, d = 0;
    for (size_t j = 0; j < n; j++) {
        a += J[j] * J[j];
        b += J[j] * J[j + 12];
        d += J[j + 12] * J[j + 12];
    }
    double tr = a + d, det = a * d - b * b;
    return sqrt(0.5 * tr - sqrt(0.25 * tr * tr - det));
}

static st_measured *make_measured(const double *f, const double *shape,
                                  size_t n)
{
    st_measured *m = calloc(1, sizeof *m);
    m->n_modes = n;
    m->n_sensors = N_SENS;
    m->freq_hz = malloc(n * sizeof *m->freq_hz);
    m->shape = malloc(n * N_SENS * sizeof *m->shape);
    m->zeta = malloc(n * sizeof *m->zeta);
    m->weight = malloc(n * sizeof *m->weight);
    m->line = malloc(n * sizeof *m->line);
    m->last_line = (int)n + 1;
    snprintf(m->path, sizeof m->path, "modes.csv");
    memcpy(m->freq_hz, f, n * sizeof *f);
    memcpy(m->shape, shape, n * N_SENS * sizeof *shape);
    for (size_t j = 0; j < n; j++) {
        m->zeta[j] = NAN;
        m->weight[j] = 1.0;
        m->line[j] = (int)j + 2;
    }
    return m;
}

/* The code's model at case c against Euler modes: δ_j = f_code/f_euler − 1
 * for the code mode of largest MAC. */
static double model_difference(const st_case *c, const st_sensors *s,
                               const double *f, const double *shape,
                               size_t n, double *delta)
{
    st_bed_modes *b = NULL;
    st_error err;
    double worst = 0.0;
    if (st_bed_modes_at(c, 1, s->xy, s->n, &b, &err))
        return NAN;
    for (size_t j = 0; j < n; j++) {
        double best = -1, fb = 0;
        for (size_t i = 0; i < b->n_modes; i++) {
            const double *phi = b->grid_shape + i * b->n_grid + b->n_grid - s->n;
            double ab = 0, aa = 0, bb = 0;
            for (int k = 0; k < N_SENS; k++) {
                ab += phi[k] * shape[k + j * N_SENS];
                aa += phi[k] * phi[k];
                bb += shape[k + j * N_SENS] * shape[k + j * N_SENS];
            }
            if (ab * ab / (aa * bb) > best) {
                best = ab * ab / (aa * bb);
                fb = sqrt(b->omega2[i]) / (2 * M_PI);
            }
        }
        delta[j] = fb / f[j] - 1.0;
        worst = fmax(worst, fabs(delta[j]));
    }
    st_bed_modes_free(b);
    return worst;
}

static void recovery(double noise, int plate)
{
    st_case c = plate ? plate_case() : beam_case(), t = c;
    const char *what = plate ? "plate" : "beam";
    t.slab.slab.youngs_modulus *= 0.9;
    t.isolating_layer.k *= 0.7;
    st_sensors *s = make_sensors();
    double f[16], shape[16 * N_SENS], J[24], delta[16], e2 = 0.0;
    size_t n = euler_modes(&t, 1, f, shape, J);
    double dmax = model_difference(&t, s, f, shape, n, delta);
    st_test_note("%s, noise %.0f %%: the code's model vs Euler at the true "
                 "values: max |delta| %.2e over %zu modes",
                 plate ? "plate (nu = 0)" : "beam", 100 * noise, dmax, n);
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, 12);
    for (size_t j = 0; j < n; j++) {
        double big = 0.0, u = noise * (2 * gsl_rng_uniform(rng) - 1);
        f[j] *= 1.0 + u;
        e2 += (delta[j] - u) * (delta[j] - u); /* model − measured, relative */
        for (int k = 0; k < N_SENS; k++)
            big = fmax(big, fabs(shape[k + j * N_SENS]));
        for (int k = 0; k < N_SENS; k++)
            shape[k + j * N_SENS] += noise * big * (2 * gsl_rng_uniform(rng) - 1);
    }
    gsl_rng_free(rng);
    double tol = 1.5 * sqrt(e2) / sigma_min_2(J, n) + 1e-6;
    st_measured *m = make_measured(f, shape, n);
    st_calib_key keys[2];
    st_error err;
    int rc = st_calib_key_parse("slab.slab_youngs_modulus", &c, &keys[0], &err);
    if (!rc)
        rc = st_calib_key_parse("isolating_layer.k:0.2MPa/m:5MPa/m", &c,
                                &keys[1], &err);
    st_calib_opts o;
    st_calib_opts_init(&o);
    st_calib_result *r = NULL;
    if (!rc)
        rc = st_calibrate(&c, s, m, keys, 2, &o, &r, &err);
    st_test_true(rc == 0 && r && r->converged, "%s, noise %.0f %%: calibrate "
                 "converged (%s)", what, 100 * noise, rc ? err.msg : "ok");
    if (rc || !r)
        goto done;
    st_test_note("  %d iterations, %d evaluations, %d free-free solves, "
                 "paired %zu/%zu before, %zu after; sigma_min(J) %.3f, "
                 "tolerance on ln p %.2e", r->iterations, r->evaluations,
                 r->full_solves, r->before.n_paired, n, r->after.n_paired,
                 sigma_min_2(J, n), tol);
    st_test_true(r->before.n_paired == n && r->after.n_paired == n,
                 "%s, noise %.0f %%: all %zu measured modes paired before and "
                 "after", what, 100 * noise, n);
    st_test_abs(log(r->value[0] / t.slab.slab.youngs_modulus), 0.0, tol,
                "%s, noise %.0f %%: ln(E_fit / E_true), E moved -10 %%",
                what, 100 * noise);
    st_test_abs(log(r->value[1] / t.isolating_layer.k), 0.0, tol,
                "%s, noise %.0f %%: ln(k_fit / k_true), k moved -30 %%",
                what, 100 * noise);
    st_test_le(r->before.max_abs_err, 1.0, "%s, noise %.0f %%: before, max "
               "|error| (the start is off)", what, 100 * noise);
    st_test_le(r->after.max_abs_err, noise > 0 ? noise + dmax : 0.01,
               "%s, noise %.0f %%: after, max |error| of the paired modes "
               "(limit: %s)", what, 100 * noise,
               noise > 0 ? "noise + model difference" : "1 %");
    st_test_true(r->identifiable && r->cond < 100.0, "%s, noise %.0f %%: E and "
                 "k identifiable, condition %.3g", what, 100 * noise, r->cond);
    if (noise > 0)
        st_test_true(isfinite(r->std_err[0]) && isfinite(r->std_err[1]) &&
                     fabs(r->value[0] - t.slab.slab.youngs_modulus) <
                         4 * r->std_err[0] + tol * r->value[0] &&
                     fabs(r->value[1] - t.isolating_layer.k) <
                         4 * r->std_err[1] + tol * r->value[1],
                     "%s, noise 1 %%: standard errors %.3g %%, %.3g %% consistent "
                     "with the actual errors %.3g %%, %.3g %%", what,
                     100 * r->std_err[0] / r->value[0],
                     100 * r->std_err[1] / r->value[1],
                     100 * (r->value[0] / t.slab.slab.youngs_modulus - 1),
                     100 * (r->value[1] / t.isolating_layer.k - 1));
done:
    st_calib_result_free(r);
    st_measured_free(m);
    st_sensors_free(s);
}

/* Free–free: both layers' moduli enter (nearly) only through EI. */
static void non_identifiable(void)
{
    st_case c = beam_case();
    st_sensors *s = make_sensors();
    double f[16], shape[16 * N_SENS], J[24];
    size_t n = euler_modes(&c, 0, f, shape, J);
    for (size_t j = 0; j < n; j++)
        f[j] *= 0.97;
    st_measured *m = make_measured(f, shape, n);
    st_calib_key keys[2];
    st_error err;
    int rc = st_calib_key_parse("slab.slab_youngs_modulus", &c, &keys[0], &err);
    if (!rc)
        rc = st_calib_key_parse("slab.filling_youngs_modulus", &c, &keys[1],
                                &err);
    st_calib_opts o;
    st_calib_opts_init(&o);
    o.free_free = 1;
    st_calib_result *r = NULL;
    if (!rc)
        rc = st_calibrate(&c, s, m, keys, 2, &o, &r, &err);
    st_test_true(rc == 0 && r, "free-free, the two layers' moduli: calibrate "
                 "runs (%s)", rc ? err.msg : "ok");
    if (!rc && r) {
        st_test_true(!r->identifiable && strstr(r->warning, "slab_youngs") &&
                     strstr(r->warning, "filling_youngs"),
                     "not identifiable, both keys named: %s (condition %.3g)",
                     r->warning, r->cond);
        st_test_le(r->after.max_abs_err, 1e-3, "the combination still fits "
                   "the 3 %% shift (max |error| after)");
    }
    st_calib_result_free(r);
    st_measured_free(m);
    st_sensors_free(s);
}

/* A key that moves no frequency (the layer's loss factor: undamped
 * frequencies) is named as such. */
static void no_effect(void)
{
    st_case c = beam_case();
    st_sensors *s = make_sensors();
    double f[16], shape[16 * N_SENS], J[24];
    size_t n = euler_modes(&c, 1, f, shape, J);
    st_measured *m = make_measured(f, shape, n);
    st_calib_key keys[2];
    st_error err;
    int rc = st_calib_key_parse("slab.slab_youngs_modulus", &c, &keys[0], &err);
    if (!rc)
        rc = st_calib_key_parse("isolating_layer.loss_factor", &c, &keys[1],
                                &err);
    st_calib_opts o;
    st_calib_opts_init(&o);
    st_calib_result *r = NULL;
    if (!rc)
        rc = st_calibrate(&c, s, m, keys, 2, &o, &r, &err);
    st_test_true(rc == 0 && r && !r->identifiable &&
                 strstr(r->warning, "loss_factor does not change") &&
                 isinf(r->std_err[1]),
                 "a key without effect: %s", rc ? err.msg : r->warning);
    st_calib_result_free(r);
    st_measured_free(m);
    st_sensors_free(s);
}

/* The progress callback's record: calls, the last count and bound,
 * passes seen in order, the bound never below the count nor rising, and
 * the first bound (the budget before the fit). */
typedef struct {
    int calls, last, last_most, first_most, pass, ordered, bounded;
} progress_log;

static void on_progress(int evaluations, int at_most, int pass, void *ctx)
{
    progress_log *p = ctx;
    p->ordered &= evaluations == p->last + 1 && pass >= p->pass;
    p->bounded &= at_most >= evaluations &&
                  (p->calls == 0 || at_most <= p->last_most);
    if (p->calls == 0)
        p->first_most = at_most;
    p->calls++;
    p->last = evaluations;
    p->last_most = at_most;
    p->pass = pass;
}

/* Plate on 900 MPa/m: roll < pitch < bounce within 0.8 %; measured
 * rigid-body shapes in the opposite order, pitch 0.5 % above bounce. */
static void close_modes(void)
{
    st_case c;
    st_case_reference(&c);
    c.slab.basis_order = 14;
    const char *sens = "name,x_m,y_m\nA,0.3,0.9\nB,1.4,-0.9\nC,2.8,0\n"
                       "D,2.8,1.1\nE,4.2,-1.1\nF,5.3,0.9\nG,5.3,-0.9\n";
    st_sensors *s = NULL;
    st_error err;
    st_sensors_parse(sens, strlen(sens), "s.csv", &s, &err);
    char text[1024];
    int len = snprintf(text, sizeof text, "freq_hz,A,B,C,D,E,F,G\n");
    /* bounce (1), pitch (x − L/2), roll (y) */
    const double fm[3] = {173.5, 173.5 * 1.005, 175.2};
    for (int j = 0; j < 3; j++) {
        len += snprintf(text + len, sizeof text - (size_t)len, "%g", fm[j]);
        for (size_t k = 0; k < s->n; k++)
            len += snprintf(text + len, sizeof text - (size_t)len, ",%g",
                            j == 0 ? 1.0 : j == 1 ? s->xy[2 * k] - 2.8
                                                  : s->xy[2 * k + 1]);
        len += snprintf(text + len, sizeof text - (size_t)len, "\n");
    }
    st_measured *m = NULL;
    st_measured_parse(text, (size_t)len, "m.csv", s, &m, &err);
    st_calib_key k;
    st_calib_key_parse("isolating_layer.k", &c, &k, &err);
    st_calib_opts o;
    st_calib_opts_init(&o);
    progress_log pl = {0, 0, 0, 0, 0, 1, 1};
    o.progress = on_progress;
    o.progress_ctx = &pl;
    st_calib_result *r = NULL;
    int rc = st_calibrate(&c, s, m, &k, 1, &o, &r, &err);
    st_test_true(rc == 0 && r, "close modes: calibrate runs (%s)",
                 rc ? err.msg : "ok");
    st_test_true(r && pl.calls == r->evaluations && pl.ordered &&
                 pl.pass == r->passes,
                 "progress callback: %d calls counting 1, 2, ... (%s), for "
                 "%d model evaluations; last pass %d of %d",
                 pl.calls, pl.ordered ? "yes" : "no", r ? r->evaluations : -1,
                 pl.pass, r ? r->passes : -1);
    /* the budget from the options alone: 1 + passes (1 + nk + iterations
     * (16 + nk) + 1) + 1 + 2 nk, nk = 1 */
    int budget = 1 + o.max_passes * (1 + 1 + o.max_iter * (16 + 1) + 1) + 3;
    st_test_true(r && pl.bounded && pl.first_most == budget &&
                     pl.last_most == r->evaluations,
                 "progress bound: first %d = the budget %d of %d passes x "
                 "%d iterations, never below the count nor rising (%s), "
                 "last %d = the %d evaluations", pl.first_most, budget,
                 o.max_passes, o.max_iter, pl.bounded ? "yes" : "no",
                 pl.last_most, r ? r->evaluations : -1);
    if (!rc && r) {
        const st_calib_state *b = &r->before;
        static const char *const want[3] = {"bounce", "pitch", "roll"};
        for (int j = 0; j < 3; j++)
            st_test_true(b->pair[j] >= 0 && !strcmp(b->label[b->pair[j]], want[j]),
                         "measured %s at %.2f Hz paired with model %s (%.2f "
                         "Hz), MAC %.4f", want[j], fm[j],
                         b->pair[j] >= 0 ? b->label[b->pair[j]] : "none",
                         b->pair[j] >= 0 ? b->f_model[b->pair[j]] : 0.0,
                         b->pair[j] >= 0 ? b->mac[j + 3 * (size_t)b->pair[j]] : 0.0);
        st_test_true(b->f_model[b->pair[0]] > b->f_model[b->pair[2]],
                     "model order is the reverse (bounce %.2f above roll %.2f "
                     "Hz): paired by shape, not by order",
                     b->f_model[b->pair[0]], b->f_model[b->pair[2]]);
    }
    st_calib_result_free(r);
    st_measured_free(m);
    st_sensors_free(s);
}

static void pairing_rules(void)
{
    /* 3 measured × 3 model; measured 0 sees model 0 and 1 alike (MAC
     * 0.95, 0.96): the nearer frequency (model 1) wins; measured 1 then
     * takes model 0; measured 2 has no partner above 0.8. */
    const double mac[9] = {0.95, 0.90, 0.10,  0.96, 0.20, 0.30,
                           0.05, 0.10, 0.70};
    const double fm[3] = {100.0, 90.0, 300.0}, fmod[3] = {80.0, 101.0, 200.0};
    int pair[3];
    st_calib_pair(mac, fm, NULL, 3, fmod, 3, 0.8, pair);
    st_test_true(pair[0] == 1 && pair[1] == 0 && pair[2] == -1,
                 "tie within 0.02 decided by frequency, greedy, unpaired below "
                 "0.8: pairs %d %d %d (want 1 0 -1)", pair[0], pair[1], pair[2]);
    const double mac2[4] = {0.99, 0.0, 0.85, 0.97};
    const double f2[2] = {100.0, 100.5}, fmod2[2] = {100.4, 100.0};
    st_calib_pair(mac2, f2, NULL, 2, fmod2, 2, 0.8, pair);
    st_test_true(pair[0] == 0 && pair[1] == 1, "shape beats frequency beyond "
                 "the tie window: pairs %d %d (want 0 1)", pair[0], pair[1]);
}

int main(void)
{
    gsl_set_error_handler_off();
    pairing_rules();
    recovery(0.0, 0);
    recovery(0.01, 0);
    recovery(0.0, 1);
    recovery(0.01, 1);
    non_identifiable();
    no_effect();
    close_modes();
    return st_test_summary();
}
