/* tests/test_timedomain_train.c — the time-domain solver carrying the whole
 * train and recording fixed points, against the frequency-domain
 * fixed-point prediction (issue 13, docs/TIMEDOMAIN.md).
 *
 * Two independent methods for the same linear model: src/timedomain
 * integrates the finite window in time (Newmark, rail elements, modal bed,
 * every wheel on its primary suspension) and records what a fixed point of
 * the track does while the train passes; src/response sums the Floquet
 * fields of the moving formulation's contact forces at the point
 * (st_response_compute).  They share only the case data and the supported
 * bed modes.
 *
 *  - the roughness under wheel j is the leading wheel's s_j/v later (an
 *    exact shift when s_j/(vΔt) is a whole number of steps);
 *  - the recorder: Parseval for every passage's history against its ESD,
 *    the time the leading wheel is over the point, bad points refused
 *    (one wheel, W = 1, runs through the same W×W path in every test of
 *    tests/test_timedomain.c);
 *  - the agreement: rail and slab acceleration at a fixed point, the mean
 *    energy spectral density of the passages in the time domain against
 *    the expected ESD of a passage (st_response_compute, roughness only),
 *    one-third octaves 20–1000 Hz, rigid base and the geotextile and
 *    damping-mat layers (beam bed, SLABTRACK_TD_LONG=1), 300 km/h, within
 *    1 dB; the statistical error per band is the standard error of the
 *    mean over the passages.
 * The frequency domain's train is the case's (two cars, 8 wheels) with
 * bogies and car bodies made so heavy that they stand still: the time
 * domain holds the bogies fixed, so that is the same model. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "slabtrack.h"
#include "slabtrack_timedomain.h"
#include "st_test.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* A band-limited roughness, the same for both methods: one-third-octave
 * levels 10 + 20 lg(λ/0.1 m) dB re 1 µm (Sato's λ² slope) over the
 * wavelengths 4 m .. 16 mm (18.6 Hz .. 5.3 kHz at 300 km/h), none outside.
 * Sato's A/Ω³ unbounded at long wavelengths would, with the bogies held
 * still, load the wheels by k_1 r of roughness below a few hertz, whose
 * passing bowls dominate the 20–50 Hz bands and depend on how each method
 * discretises Ω → 0 (FD: components (k + ½)δ; TD: bins k/T), not on the
 * track. */
static char rough_path[256];

static int write_roughness(void)
{
    snprintf(rough_path, sizeof rough_path, "/tmp/slabtrack-tdtrain-%ld.csv",
             (long)getpid());
    FILE *fp = fopen(rough_path, "w");
    if (!fp)
        return 1;
    fprintf(fp, "wavelength_m,level_db\n");
    for (int k = 6; k >= -18; k--) {
        double lam = pow(2.0, k / 3.0);
        fprintf(fp, "%.10g,%.6f\n", lam, 10.0 + 20.0 * log10(lam / 0.1));
    }
    return fclose(fp) != 0;
}

/* The reference train on viscous damping only (the time domain makes
 * hysteretic terms viscous at one frequency), bogies and bodies standing
 * still, the contact stiffness of the real static load; bed 0 rigid, 1
 * geotextile (beam bed, the reference layer), 2 damping mat (beam bed,
 * 25 MPa/m). */
static void make_case(st_case *c, int bed)
{
    st_case_reference(c);
    c->vehicle.model = ST_VEHICLE_TRAIN;
    c->rail.loss_factor = 1e-3;
    c->fastener.loss_factor = 0.0;
    c->isolating_layer.loss_factor = 0.0;
    c->contact.filter = 0;
    snprintf(c->roughness.type, sizeof c->roughness.type, "file");
    snprintf(c->roughness.file, sizeof c->roughness.file, "%s", rough_path);
    c->solver.fmin = 20.0;
    st_vehicle *v = NULL;
    st_error e;
    if (st_vehicle_alloc(c, &v, &e) == ST_OK) {
        c->contact.stiffness = st_contact_stiffness(c, st_vehicle_static_load(v));
        st_vehicle_free(v);
    }
    c->vehicle.bogie_mass = 1e8;
    c->vehicle.bogie_pitch_inertia = 1e8;
    c->vehicle.carbody_mass = 1e8;
    c->vehicle.carbody_pitch_inertia = 1e8;
    if (bed == 0) {
        c->slab.model = ST_BED_RIGID;
    } else {
        c->slab.model = ST_BED_BEAM;
        if (bed == 2)
            c->isolating_layer.k = 25e6;
    }
}

/* Wheel j's roughness is the leading wheel's s_j/v later: at 300 km/h and
 * Δt = 5e-5 s the offsets 2.5, 17.5, 20, 25 ... m are whole numbers of
 * steps (600, 4200, 4800, 6000, ...). */
static void roughness_shift(void)
{
    st_case c;
    make_case(&c, 0);
    st_td_opts o;
    st_td_opts_init(&o);
    o.duration = 0.3;
    o.run_in = 0.0;
    o.dynamic_only = 1;
    st_td_result *r = NULL;
    st_error e;
    if (st_td_run(&c, &o, &r, &e) != ST_OK) {
        st_test_true(0, "train run: %s", e.msg);
        return;
    }
    st_test_true(r->n_wheels == 8, "the reference train has 8 wheels (%zu)",
                 r->n_wheels);
    double step = c.vehicle.speed * o.dt, worst = 0.0, top = 0.0;
    for (size_t j = 1; j < r->n_wheels; j++) {
        double sh = r->wheel_s[j] / step;
        long d = lround(sh);
        if (fabs(sh - (double)d) > 1e-6)
            continue;
        for (size_t i = (size_t)d; i < r->n; i++) {
            double a = r->roughness[j * r->n + i], b = r->roughness[i - (size_t)d];
            worst = fmax(worst, fabs(a - b));
            top = fmax(top, fabs(b));
        }
    }
    st_test_le(worst / top, 1e-12, "roughness of wheels 2-8 = the leading "
               "wheel's s_j/v later (s_j/(v dt) whole), largest difference "
               "over the largest roughness");
    st_td_result_free(r);
}

/* The recorder's passages: Parseval for each history (Σ x² Δt against
 * ∫ ESD df over 0..Nyquist), the leading wheel over the point at the
 * sample where the record says, and bad points refused before anything
 * is computed. */
static void recorder_checks(void)
{
    st_case c;
    make_case(&c, 1);
    st_td_opts o;
    st_td_opts_init(&o);
    o.dynamic_only = 1;
    o.duration = 1.6;
    o.n_el = 4;
    st_at at[2] = {{ST_AT_RAIL, 3.115, 0.0}, {ST_AT_SLAB, 2.8, 0.75}};
    o.at = at;
    o.n_at = 2;
    o.esd_fmax = 0.0; /* up to 0.4/dt */
    o.n_histories = 2;
    st_td_result *r = NULL;
    st_error e;
    if (st_td_run(&c, &o, &r, &e) != ST_OK) {
        st_test_true(0, "recorder run: %s", e.msg);
        return;
    }
    st_test_true(r->n_pass >= 2 && r->n_hist == 2, "1.6 s after the run-in "
                 "gives whole passages (%zu) and keeps 2 histories (%zu)",
                 r->n_pass, r->n_hist);
    double worst = 0.0;
    for (size_t h = 0; h < r->n_hist; h++)
        for (size_t kq = 0; kq < 6; kq++) {
            const double *x = r->hist + (h * 6 + kq) * r->hist_cap;
            const double *es = r->esd + (h * 6 + kq) * r->n_esd;
            double et = 0.0, ef = 0.0;
            for (size_t i = 0; i < r->hist_len[h]; i++)
                et += x[i] * x[i] * r->dt;
            for (size_t i = 0; i < r->n_esd; i++)
                ef += es[i] * r->esd_df;
            /* the ESD stops at 0.4/dt: what lies above is the part of
             * the energy the check cannot see, small for a band-limited
             * input (the roughness ends at 1.5 kHz) */
            worst = fmax(worst, fabs(ef - et) / et);
        }
    st_test_le(worst, 1e-3, "passage energy: integral of the ESD to 0.4/dt "
               "against sum x^2 dt of the history (rail and slab, disp, vel, "
               "accel, 2 passages), relative");
    double t_lead = (double)r->hist_lead[0] * r->dt;
    /* a unit enters as the window's last block, n_units − n_units/2 − 1
     * blocks ahead of the leading wheel's, as the wheel starts a block */
    double lu = st_case_period(&c);
    double t_expect = ((double)(o.n_units - o.n_units / 2 - 1) * lu + 3.115 -
                       st_case_fastener_x(&c, 0)) / c.vehicle.speed;
    st_test_abs(t_lead, t_expect, 2.0 * r->dt, "leading wheel over the rail "
                "point %.4f s after the unit entered the window (s)",
                t_expect);
    st_td_result_free(r);
    make_case(&c, 0);
    st_at bad = {ST_AT_SLAB, 3.115, 0.0};
    o.at = &bad;
    o.n_at = 1;
    int rc = st_td_run(&c, &o, &r, &e);
    st_test_true(rc == ST_EINVAL && r == NULL, "slab point on the rigid base "
                 "refused: %s", rc ? e.msg : "(accepted)");
    o.at = NULL;
    rc = st_td_run(&c, &o, &r, &e);
    st_test_true(rc == ST_EINVAL && r == NULL, "fixed points without a list "
                 "refused: %s", rc ? e.msg : "(accepted)");
}

typedef struct {
    const char *name;
    int bed;
    st_at at[2];
    size_t n_at;
    double duration; /* s recorded after the 0.25 s run-in */
    double df;       /* Hz, the frequency domain's grid */
} agreement_case;

/* One-third-octave band energies of the acceleration ESD, time domain
 * (mean over passages, standard error) against the frequency domain. */
static void agreement(const agreement_case *ac)
{
    st_case c;
    make_case(&c, ac->bed);
    st_td_opts o;
    st_td_opts_init(&o);
    o.dynamic_only = 1;
    o.rough_fmin = 0.5;
    o.duration = ac->duration;
    o.at = ac->at;
    o.n_at = ac->n_at;
    o.esd_fmax = 1200.0;
    o.n_histories = 0;
    st_error e;
    st_td_result *r = NULL;
    double t0 = now();
    if (st_td_run(&c, &o, &r, &e) != ST_OK) {
        st_test_true(0, "%s: time domain: %s", ac->name, e.msg);
        return;
    }
    double t_td = now() - t0;
    size_t steps = (size_t)llround((o.run_in + o.duration) / o.dt);
    st_test_note("%s: time domain %zu wheels, %zu equations, %.1f s "
                 "(%.0f us a step), %zu passages", ac->name, r->n_wheels,
                 r->n_dof, t_td, 1e6 * r->seconds / (double)steps, r->n_pass);
    st_response_opts ro = {.fmin = 16.0, .fmax = 1130.0, .df = ac->df,
                           .roughness_only = 1};
    st_response *fr = NULL;
    t0 = now();
    if (st_response_compute(&c, ac->at, ac->n_at, &ro, &fr, &e) != ST_OK) {
        st_test_true(0, "%s: frequency domain: %s", ac->name, e.msg);
        st_td_result_free(r);
        return;
    }
    st_test_note("%s: frequency domain %zu bins in %.1f s", ac->name, fr->nf,
                 now() - t0);
    size_t ne = r->n_esd, np = r->n_pass, na = ac->n_at;
    double *fe = malloc(ne * sizeof *fe), *fa = malloc(fr->nf * sizeof *fa);
    double *pb = malloc((np ? np : 1) * sizeof *pb);
    for (size_t i = 0; i < ne; i++)
        fe[i] = (double)i * r->esd_df;
    for (size_t k = 0; k < na; k++) {
        for (size_t i = 0; i < fr->nf; i++) {
            double w2 = pow(2.0 * M_PI * fr->f[i], 2);
            fa[i] = w2 * w2 * fr->esd[i * na + k];
        }
        double worst = 0.0;
        int wb = 0;
        for (int b = -17; b <= 0; b++) {
            double lo, hi;
            st_third_octave_edges(b, &lo, &hi);
            double ef = st_band_integral(fr->f, fa, fr->nf, lo, hi);
            double m = 0.0, s2 = 0.0;
            for (size_t p = 0; p < np; p++) {
                const double *ea = r->esd + ((p * na + k) * 3 + 2) * ne;
                pb[p] = st_band_integral(fe, ea, ne, lo, hi);
                m += pb[p];
            }
            m /= (double)np;
            for (size_t p = 0; p < np; p++)
                s2 += (pb[p] - m) * (pb[p] - m);
            double se = sqrt(s2 / ((double)np * (double)(np - 1)));
            double d = 10.0 * log10(m / ef), stat = 10.0 * log10(1.0 + se / m);
            st_test_note("%s, %s:%g: %5g Hz  time %.3e  freq %.3e (m/s^2)^2 s"
                         "  %+.2f dB  stat %.2f dB", ac->name,
                         ac->at[k].kind ? "slab" : "rail", ac->at[k].x,
                         st_third_octave_nominal(b), m, ef, d, stat);
            if (fabs(d) > fabs(worst))
                worst = d, wb = b;
        }
        st_test_abs(worst, 0.0, 1.0, "%s, %s point: acceleration ESD per "
                    "passage, 1/3 octaves 20-1000 Hz, time domain (%zu "
                    "passages) - frequency domain, worst band %g Hz (dB)",
                    ac->name, ac->at[k].kind ? "slab" : "rail", np,
                    st_third_octave_nominal(wb));
    }
    free(fe), free(fa), free(pb);
    st_response_free(fr);
    st_td_result_free(r);
}

/* 8 s recorded: 96 passages, a statistical error of 0.3-0.45 dB in the
 * bands below 200 Hz (5 s, 52 passages: 0.55-0.6 dB, and the 40 Hz band
 * of that realisation 1.05 dB off).  The rigid base runs in make test
 * (40 s of time domain and 17 s of frequency domain at load 12, 199 s
 * and 51 s inside make test at load 20);
 * SLABTRACK_TD_LONG=1 adds the geotextile and the damping mat with rail
 * and slab points (about 4 min more), the frequency domain on df = 0.5 Hz. */
int main(void)
{
    if (write_roughness()) {
        st_test_true(0, "cannot write %s", rough_path);
        return st_test_summary();
    }
    roughness_shift();
    recorder_checks();
    agreement_case rigid = {"rigid base", 0, {{ST_AT_RAIL, 3.115, 0.0}}, 1,
                            8.0, 1.0};
    agreement(&rigid);
    const char *lng = getenv("SLABTRACK_TD_LONG");
    if (lng && *lng) {
        agreement_case geo = {"geotextile", 1,
                              {{ST_AT_RAIL, 3.115, 0.0}, {ST_AT_SLAB, 3.115, 0.0}},
                              2, 8.0, 0.5};
        agreement(&geo);
        agreement_case mat = {"damping mat", 2,
                              {{ST_AT_RAIL, 3.115, 0.0}, {ST_AT_SLAB, 3.115, 0.0}},
                              2, 8.0, 0.5};
        agreement(&mat);
    } else {
        st_test_note("SLABTRACK_TD_LONG unset: the geotextile and the damping "
                     "mat (rail and slab points) are not run");
    }
    remove(rough_path);
    return st_test_summary();
}
