/* tests/test_study.c — design studies (st_study_*, src/study/;
 * docs/STUDY.md):
 *  - a two-key grid (isolating_layer.k × loss_factor): every row equals the
 *    single-design result of `power` (the case loaded with --set, its
 *    spectra on 2 threads, the band totals) — a refactoring guard — and
 *    the energy bookkeeping P_t = P_rail + P_fastener + P_s holds per row;
 *  - the study finds the bed-energy maximum and the band to avoid where the
 *    one-key sweep (st_power_sweep with its coupling map) does;
 *  - band totals add up to the total (user bands tiling the grid; the
 *    one-third octaves against the integral over their span);
 *  - the moving formulation's row equals st_moving_spectra_compute of the
 *    loaded case;
 *  - 1 thread = 2 threads to the last digit;
 *  - samples: the same seed gives the same designs, inside their ranges;
 *    Latin hypercube one design per bin of every key; Sobol's first 2^m
 *    points one per 1/2^m-bin, with and without the digital shift; the grid
 *    has its ends exactly;
 *  - bad designs (unknown key, a grid key, out of range) are refused before
 *    anything is computed. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "slabtrack_study.h"
#include "st_test.h"

void openblas_set_num_threads(int num_threads);

#define PATH "cases/crts3_cushion.ini"
static const char *const base_sets[] = {"slab.model=beam", "vehicle.n_cars=1",
                                        "solver.points=40", "solver.log=1",
                                        "solver.fmin=2", "solver.fmax=1500"};
#define N_BASE (sizeof base_sets / sizeof base_sets[0])

static int load(const char *const *extra, size_t n_extra, st_case *c)
{
    const char *sets[N_BASE + 8];
    memcpy(sets, base_sets, sizeof base_sets);
    for (size_t i = 0; i < n_extra; i++)
        sets[N_BASE + i] = extra[i];
    st_error e;
    if (st_case_load(PATH, sets, N_BASE + n_extra, c, &e) != ST_OK) {
        st_test_true(0, "load %s: %s", PATH, e.msg);
        return 1;
    }
    return 0;
}

typedef struct {
    size_t n, calls;
    st_design_metrics *m;
} collected;

static int keep(size_t i, const st_design_metrics *m, void *ctx)
{
    collected *c = ctx;
    c->m[i] = *m;
    c->calls++;
    return 0;
}

static st_study *study(const st_case *c, const char *const *keys, size_t nk,
                       int formulation, int modes, int nt,
                       const double (*bands)[2], size_t nb)
{
    st_study_opts o = {0};
    o.formulation = formulation;
    o.near_dist = 5.67;
    o.modes = modes;
    o.n_threads = nt;
    o.bands = bands;
    o.n_bands = nb;
    st_study *s = NULL;
    st_error e;
    if (st_study_alloc(c, keys, nk, &o, &s, &e) != ST_OK)
        st_test_true(0, "st_study_alloc: %s", e.msg);
    return s;
}

static int run(const st_study *s, const double *v, size_t n, collected *out)
{
    out->n = n;
    out->calls = 0;
    out->m = calloc(n, sizeof *out->m);
    st_error e;
    if (st_study_run(s, v, n, NULL, keep, out, &e) != ST_OK) {
        st_test_true(0, "st_study_run: %s", e.msg);
        return 1;
    }
    return 0;
}

/* The single run of `slabtrack power --set k=.. --set eta=..`. */
static void single(double k, double eta, const st_design_metrics *m)
{
    char a[64], b[64];
    snprintf(a, sizeof a, "isolating_layer.k=%.17g", k);
    snprintf(b, sizeof b, "isolating_layer.loss_factor=%.17g", eta);
    const char *extra[2] = {a, b};
    st_case c;
    if (load(extra, 2, &c))
        return;
    st_error e;
    st_track *t = NULL;
    st_roughness *r = NULL;
    st_power_spectra *s = NULL;
    double *f = NULL;
    size_t nf;
    st_power_opts o = {5.67, 2};
    if (st_case_freq_grid(&c, &f, &nf, &e) || st_track_alloc(&c, &t, &e) ||
        st_roughness_alloc(&c, &r, &e) ||
        st_power_spectra_compute(t, r, f, nf, &o, &s, &e)) {
        st_test_true(0, "single run %s %s: %s", a, b, e.msg);
    } else {
        st_power_band w;
        st_power_band_total(s, f[0], f[nf - 1], &w, NULL);
        double rms = st_power_force_rms(s, 0, f[0], f[nf - 1]);
        int same = w.pt == m->pt && w.bed == m->bed &&
                   w.bed_near == m->bed_near && w.rail == m->rail &&
                   w.fastener == m->fastener && rms == m->force_rms;
        st_test_true(same, "study row k = %.4g, eta = %.3g: P_t %.9e / %.9e, "
                     "P_s %.9e / %.9e W, rms F %.9e / %.9e N (study / single "
                     "power run, must be equal)", k, eta, m->pt, w.pt, m->bed,
                     w.bed, m->force_rms, rms);
    }
    st_power_spectra_free(s);
    st_roughness_free(r);
    st_track_free(t);
    free(f);
}

static void test_grid_rows(void)
{
    st_case c;
    if (load(NULL, 0, &c))
        return;
    const char *keys[2] = {"isolating_layer.k", "isolating_layer.loss_factor"};
    st_design_axis ax[2] = {{25e6, 900e6, 1, 3}, {0.1, 0.3, 0, 2}};
    double *v;
    size_t n;
    st_error e;
    if (st_design_grid(ax, 2, &v, &n, &e) != ST_OK) {
        st_test_true(0, "grid: %s", e.msg);
        return;
    }
    st_test_true(n == 6 && v[0] == 25e6 && v[1] == 0.1 && v[10] == 900e6 &&
                 v[11] == 0.3 && v[2] == 25e6 && v[3] == 0.3,
                 "grid 3 x 2: %zu designs, first key slowest, ends exact "
                 "(%.17g .. %.17g, %.17g .. %.17g)", n, v[0], v[10], v[1],
                 v[11]);
    double bands[3][2] = {{2, 40}, {40, 300}, {300, 1500}};
    st_study *s = study(&c, keys, 2, ST_STUDY_STATIONARY, 0, 2,
                        (const double (*)[2])bands, 3);
    collected out = {0};
    if (s && !run(s, v, n, &out)) {
        st_test_true(out.calls == n, "callback called once per design (%zu "
                     "of %zu)", out.calls, n);
        double worst_b = 0.0, worst_u = 0.0;
        for (size_t i = 0; i < n; i++) {
            const st_design_metrics *m = &out.m[i];
            single(v[2 * i], v[2 * i + 1], m);
            worst_b = fmax(worst_b, fabs(m->pt - m->rail - m->fastener - m->bed)
                                        / m->pt);
            double su = 0.0, sb = 0.0;
            for (int b = 0; b < 3; b++)
                su += m->user_pt[b], sb += m->user_bed[b];
            worst_u = fmax(worst_u, fmax(fabs(su - m->pt) / m->pt,
                                         fabs(sb - m->bed) / m->bed));
        }
        st_test_le(worst_b, 1e-9, "bookkeeping P_t = P_rail + P_fastener + "
                   "P_s over the grid's band, worst over the 6 designs "
                   "(relative)");
        st_test_le(worst_u, 1e-12, "user bands 2-40, 40-300, 300-1500 Hz add "
                   "up to the totals P_t and P_s (worst relative error)");
    }
    free(out.m);
    st_study_free(s);
    free(v);
}

/* The one-third octaves add up to the integral over their span: the span
 * given as one user band. */
static void test_thirds_add_up(void)
{
    st_case c;
    if (load(NULL, 0, &c))
        return;
    const char *keys[1] = {"isolating_layer.k"};
    st_study *s0 = study(&c, keys, 1, ST_STUDY_STATIONARY, 0, 1, NULL, 0);
    if (!s0)
        return;
    size_t nt = st_study_n_thirds(s0);
    int k0, k1;
    double span[1][2], dummy;
    st_study_third_centre(s0, 0, &k0);
    st_study_third_centre(s0, nt - 1, &k1);
    st_third_octave_edges(k0, &span[0][0], &dummy);
    st_third_octave_edges(k1, &dummy, &span[0][1]);
    st_study_free(s0);
    st_study *s = study(&c, keys, 1, ST_STUDY_STATIONARY, 0, 1,
                        (const double (*)[2])span, 1);
    double v = 60e6;
    collected out = {0};
    if (s && !run(s, &v, 1, &out)) {
        const st_design_metrics *m = &out.m[0];
        double pt = 0.0, bed = 0.0;
        for (size_t b = 0; b < nt; b++)
            pt += m->third_pt[b], bed += m->third_bed[b];
        st_test_rel(pt, m->user_pt[0], 1e-12, "sum of %zu one-third-octave "
                    "P_t totals = P_t over %.4g-%.4g Hz", nt, span[0][0],
                    span[0][1]);
        st_test_rel(bed, m->user_bed[0], 1e-12, "the same for P_s");
    }
    free(out.m);
    st_study_free(s);
}

/* The one-key sweep and the study over the same values: the bed-energy
 * maximum at the same value, the intermodulation index of each value and
 * the band to avoid. */
static void test_against_sweep(void)
{
    st_case c;
    if (load(NULL, 0, &c))
        return;
    enum { N = 7 };
    double kg[N];
    for (int i = 0; i < N; i++)
        kg[i] = 10e6 * pow(100.0, i / (double)(N - 1));
    st_sweep_opts so = {0};
    so.key = "isolating_layer.k";
    so.values = kg;
    so.n_values = N;
    so.near_dist = 5.67;
    so.n_threads = 2;
    so.modes = 1;
    so.log_spacing = 1;
    st_sweep *sw = NULL;
    st_error e;
    if (st_power_sweep(&c, &so, &sw, &e) != ST_OK) {
        st_test_true(0, "sweep: %s", e.msg);
        return;
    }
    /* two keys: k × the case's own loss factor and one more */
    const char *keys[2] = {"isolating_layer.k", "isolating_layer.loss_factor"};
    double eta[2] = {c.isolating_layer.loss_factor, 0.4};
    double v[2 * N * 2];
    for (int i = 0; i < N; i++)
        for (int j = 0; j < 2; j++) {
            v[(2 * i + j) * 2] = kg[i];
            v[(2 * i + j) * 2 + 1] = eta[j];
        }
    st_study *s = study(&c, keys, 2, ST_STUDY_STATIONARY, 1, 2, NULL, 0);
    collected out = {0};
    if (s && !run(s, v, 2 * N, &out)) {
        size_t is = 0, it = 0;
        double worst = 0.0;
        int same_p2 = 1;
        for (int i = 0; i < N; i++) {
            const st_design_metrics *m = &out.m[2 * i];
            if (sw->row[i].bed > sw->row[is].bed)
                is = (size_t)i;
            if (m->bed > out.m[2 * it].bed)
                it = (size_t)i;
            worst = fmax(worst, fabs(m->bed - sw->row[i].bed) / sw->row[i].bed);
            same_p2 &= m->n_p2 == sw->row[i].n_p2;
            for (size_t k = 0; same_p2 && k < m->n_p2; k++)
                same_p2 &= fabs(m->p2_hz[k] - sw->row[i].p2_hz[k]) < 1e-9;
        }
        st_test_true(is == it, "bed-energy maximum at k_g = %.4g Pa/m in the "
                     "sweep and %.4g Pa/m in the study", kg[is], kg[it]);
        st_test_le(worst, 0.0, "P_s of the study's slice eta = %.3g against "
                   "the sweep's rows (relative, must be identical)", eta[0]);
        st_test_true(same_p2, "P2 family of every value: study = sweep's "
                     "coupling map (to 1e-9 Hz)");
        /* the band to avoid: index > 0.5, edges interpolated in log k */
        double lo = NAN, hi = NAN;
        for (int i = 0; i + 1 < N; i++) {
            double a = out.m[2 * i].p2_index - 0.5;
            double b = out.m[2 * (i + 1)].p2_index - 0.5;
            if (i == 0 && a > 0)
                lo = kg[0];
            if ((a > 0) != (b > 0)) {
                double t = a / (a - b);
                double x = kg[i] * pow(kg[i + 1] / kg[i], t);
                if (a < 0)
                    lo = x;
                else
                    hi = x;
            }
        }
        st_test_true(sw->n_bands == 1, "the sweep's coupling map gives one "
                     "band to avoid (%zu)", sw->n_bands);
        if (sw->n_bands == 1) {
            st_test_rel(lo, sw->band[0][0], 1e-9, "band to avoid, lower edge "
                        "(study / sweep, Pa/m)");
            st_test_rel(hi, sw->band[0][1], 1e-9, "band to avoid, upper edge "
                        "(study / sweep, Pa/m)");
        }
    }
    free(out.m);
    st_study_free(s);
    st_sweep_free(sw);
}

static void test_threads(void)
{
    st_case c;
    if (load(NULL, 0, &c))
        return;
    const char *keys[2] = {"fastener.stiffness", "isolating_layer.k"};
    double v[6] = {30e6, 60e6, 60e6, 200e6, 45e6, 900e6};
    st_study *s1 = study(&c, keys, 2, ST_STUDY_STATIONARY, 1, 1, NULL, 0);
    st_study *s2 = study(&c, keys, 2, ST_STUDY_STATIONARY, 1, 2, NULL, 0);
    collected a = {0}, b = {0};
    if (s1 && s2 && !run(s1, v, 3, &a) && !run(s2, v, 3, &b))
        st_test_true(memcmp(a.m, b.m, 3 * sizeof *a.m) == 0, "3 designs on 1 "
                     "and 2 threads: the metrics are identical bit for bit");
    free(a.m), free(b.m);
    st_study_free(s1), st_study_free(s2);
}

/* Only [isolating_layer] keys: each thread re-beds one coupled model from
 * design to design; its modes equal a model built afresh (st_study_design,
 * one design alone) bit for bit, on 1 and 2 threads. */
static void test_model_reuse(void)
{
    st_case c;
    if (load(NULL, 0, &c))
        return;
    const char *keys[2] = {"isolating_layer.k", "isolating_layer.loss_factor"};
    double v[8] = {900e6, 0.1, 25e6, 0.3, 200e6, 0.2, 60e6, 0.1};
    st_study *s[2] = {study(&c, keys, 2, ST_STUDY_STATIONARY, 1, 1, NULL, 0),
                      study(&c, keys, 2, ST_STUDY_STATIONARY, 1, 2, NULL, 0)};
    collected a[2] = {{0}, {0}};
    for (int k = 0; k < 2; k++) {
        if (!s[k] || run(s[k], v, 4, &a[k]))
            goto done;
        int same = 1, p2 = 1;
        for (size_t i = 0; i < 4; i++) {
            st_design_metrics m;
            st_error e;
            if (st_study_design(s[k], v + 2 * i, &m, &e) != ST_OK) {
                st_test_true(0, "st_study_design: %s", e.msg);
                goto done;
            }
            same = same && memcmp(&m, &a[k].m[i], sizeof m) == 0;
            p2 = p2 && m.n_p2 > 0;
        }
        st_test_true(same && p2, "4 designs over isolating_layer.k x "
                     "loss_factor on %d thread(s), the coupled model re-bedded "
                     "from design to design: metrics (P2 family %s, p2_index "
                     "%.6f ...) identical bit for bit to each design alone",
                     k + 1, p2 ? "found" : "missing", a[k].m[0].p2_index);
    }
done:
    free(a[0].m), free(a[1].m);
    st_study_free(s[0]), st_study_free(s[1]);
}

/* A study run in pieces through one workspace (as an MPI rank runs the
 * designs it is dealt): its caches (the re-bedded coupled model, the rail
 * memo) carry over from piece to piece, the metrics do not change: one
 * design a call through a workspace equals one call over all designs, bit
 * for bit, on 1 and 2 threads; a workspace of another study is refused. */
static int run_pieces(const st_study *s, st_study_ws *w, const double *v,
                      size_t n, size_t nk, collected *out)
{
    out->n = n;
    out->calls = 0;
    out->m = calloc(n, sizeof *out->m);
    for (size_t i = 0; i < n; i++) {
        collected one = {1, 0, out->m + i};
        st_error e;
        if (st_study_run_ws(s, w, v + i * nk, 1, NULL, keep, &one, &e) !=
            ST_OK) {
            st_test_true(0, "st_study_run_ws: %s", e.msg);
            return 1;
        }
        out->calls += one.calls;
    }
    return 0;
}

static void test_workspace(void)
{
    st_case c;
    if (load(NULL, 0, &c))
        return;
    const char *keys[2] = {"isolating_layer.k", "isolating_layer.loss_factor"};
    double v[8] = {900e6, 0.1, 25e6, 0.3, 200e6, 0.2, 60e6, 0.1};
    for (int nt = 1; nt <= 2; nt++) {
        st_study *s = study(&c, keys, 2, ST_STUDY_STATIONARY, 1, nt, NULL, 0);
        st_study *other = study(&c, keys, 2, ST_STUDY_STATIONARY, 1, nt, NULL, 0);
        st_study_ws *w = NULL;
        st_error e;
        collected a = {0}, b = {0};
        if (!s || !other || st_study_ws_alloc(s, &w, &e) != ST_OK) {
            st_test_true(0, "st_study_ws_alloc: %s", s ? e.msg : "no study");
            goto next;
        }
        if (run(s, v, 4, &a) || run_pieces(s, w, v, 4, 2, &b))
            goto next;
        st_test_true(b.calls == 4 && memcmp(a.m, b.m, 4 * sizeof *a.m) == 0,
                     "4 designs on %d thread(s), one st_study_run_ws call a "
                     "design through one workspace (%zu callbacks) against "
                     "one st_study_run: metrics identical bit for bit "
                     "(p_bed %.6g W, p2_index %.6f ...)", nt, b.calls,
                     b.m[3].bed, b.m[3].p2_index);
        int rc = st_study_run_ws(other, w, v, 1, NULL, keep, &a, &e);
        st_test_true(rc == ST_EINVAL && strstr(e.msg, "another study"),
                     "a workspace run on another study: refused (%d, \"%s\")",
                     rc, rc ? e.msg : "");
    next:
        free(a.m), free(b.m);
        st_study_ws_free(w);
        st_study_free(s), st_study_free(other);
    }
}

/* A study given its free–free bed set (st_study_alloc_with_bed, what
 * rank 0 of an MPI study gets from rank 1) computes the designs of one
 * that built the set itself, bit for bit; the set is copied (freed by the
 * caller before the run); a supported set is refused. */
static void test_given_bed(void)
{
    st_case c;
    if (load(NULL, 0, &c))
        return;
    const char *keys[1] = {"isolating_layer.k"};
    double v[3] = {25e6, 200e6, 900e6};
    st_study_opts o;
    st_study_opts_init(&o);
    o.near_dist = 5.67;
    o.n_threads = 1;
    st_bed_modes *free_set = NULL, *supported = NULL;
    st_study *own = NULL, *given = NULL, *bad = NULL;
    collected a = {0}, b = {0};
    st_error e;
    if (st_bed_modes_for_case(&c, 0, &free_set, &e) != ST_OK ||
        st_bed_modes_for_case(&c, 1, &supported, &e) != ST_OK ||
        st_study_alloc(&c, keys, 1, &o, &own, &e) != ST_OK ||
        st_study_alloc_with_bed(&c, keys, 1, &o, free_set, &given, &e) !=
            ST_OK) {
        st_test_true(0, "given bed set-up: %s", e.msg);
        goto done;
    }
    st_bed_modes_free(free_set);
    free_set = NULL;
    if (run(own, v, 3, &a) || run(given, v, 3, &b))
        goto done;
    st_test_true(memcmp(a.m, b.m, 3 * sizeof *a.m) == 0 &&
                 st_study_free_modes(given) != NULL,
                 "3 designs with the free-free bed set given (then freed) and "
                 "built by the study: metrics identical bit for bit (P_s %.9e"
                 " W)", b.m[1].bed);
    int rc = st_study_alloc_with_bed(&c, keys, 1, &o, supported, &bad, &e);
    st_test_true(rc == ST_EINVAL && !bad, "a supported set given as the "
                 "free-free one refused: %s", rc ? e.msg : "accepted");
done:
    free(a.m), free(b.m);
    st_bed_modes_free(free_set), st_bed_modes_free(supported);
    st_study_free(own), st_study_free(given), st_study_free(bad);
}

static void test_moving(void)
{
    const char *extra[5] = {"solver.points=0", "solver.log=0", "solver.fmin=5",
                            "solver.fmax=60", "solver.df=2"};
    st_case c;
    if (load(extra, 5, &c))
        return;
    const char *keys[1] = {"isolating_layer.k"};
    double v = 40e6;
    st_study *s = study(&c, keys, 1, ST_STUDY_MOVING, 0, 1, NULL, 0);
    collected out = {0};
    if (!s || run(s, &v, 1, &out)) {
        st_study_free(s);
        return;
    }
    const char *extra2[6] = {extra[0], extra[1], extra[2], extra[3], extra[4],
                             "isolating_layer.k=4e7"};
    st_case c2;
    double *f = NULL;
    size_t nf;
    st_moving_spectra *p = NULL;
    st_error e;
    if (load(extra2, 6, &c2) || st_case_freq_grid(&c2, &f, &nf, &e) ||
        st_moving_spectra_compute(&c2, f, nf, &(st_moving_spectra_opts){.power
                                  = 1}, &p, &e)) {
        st_test_true(0, "moving single run: %s", e.msg);
    } else {
        double pt = st_band_integral(p->f, p->pt, p->nf, p->f[0],
                                     p->f[p->nf - 1]);
        double bed = st_band_integral(p->f, p->bed, p->nf, p->f[0],
                                      p->f[p->nf - 1]);
        st_test_true(pt == out.m[0].pt && bed == out.m[0].bed, "moving: study "
                     "P_t %.9e / %.9e, P_s %.9e / %.9e W (study / `power "
                     "--formulation moving` of the loaded case, must be equal)",
                     out.m[0].pt, pt, out.m[0].bed, bed);
        st_test_true(isnan(out.m[0].rail) && isnan(out.m[0].balance),
                     "moving: rail share and energy balance not given (NaN)");
    }
    st_moving_spectra_free(p);
    free(f);
    free(out.m);
    st_study_free(s);
}

/* The rail deflection under the moving wheels comes from the interaction
 * equations, u = r e − (A_W + A_C) F (st_moving_deflection_psd); the
 * stationary one from the track's receptances, u = A_R F.  On the
 * geotextile at 300 km/h, 5–500 Hz, where the moving formulation differs
 * from the stationary by under 2 % (docs/MOVING.md: 1.7 % on the smeared
 * track), the largest RMS deflection over the wheels must agree within 2 %;
 * the time-domain tests check the same identity band by band (rail
 * acceleration under the contact, tests/test_timedomain.c). */
static void test_moving_deflection(void)
{
    const char *extra[6] = {"solver.points=0", "solver.log=0", "solver.fmin=5",
                            "solver.fmax=500", "solver.df=2",
                            "isolating_layer.k=600MPa/m"};
    st_case c;
    if (load(extra, 6, &c))
        return;
    const char *keys[1] = {"isolating_layer.loss_factor"};
    double v = c.isolating_layer.loss_factor, d[2] = {0, 0};
    for (int form = 0; form < 2; form++) {
        st_study *s = study(&c, keys, 1, form ? ST_STUDY_MOVING
                                              : ST_STUDY_STATIONARY, 0, 1,
                            NULL, 0);
        collected out = {0};
        if (!s || run(s, &v, 1, &out)) {
            st_study_free(s);
            return;
        }
        d[form] = out.m[0].defl_rms_max;
        free(out.m);
        st_study_free(s);
    }
    st_test_true(isfinite(d[1]) && d[1] > 0, "moving: defl_rms_max_m is "
                 "given (%.6e m; was NaN)", d[1]);
    st_test_le(fabs(d[1] / d[0] - 1), 0.02, "moving vs stationary RMS rail "
               "deflection under the wheels, geotextile 600 MPa/m, 300 km/h, "
               "5-500 Hz: %.6e vs %.6e m", d[1], d[0]);
}

/* Every key's values in their range, and the bin counts of key k. */
static int bins_one_each(const double *v, size_t n, size_t nk, size_t k,
                         const st_design_axis *a, size_t nbins)
{
    int *cnt = calloc(nbins, sizeof *cnt), ok = 1;
    for (size_t i = 0; i < n; i++) {
        double x = v[i * nk + k];
        double u = a->log_spacing ? log(x / a->lo) / log(a->hi / a->lo)
                                  : (x - a->lo) / (a->hi - a->lo);
        if (!(u > 0.0 && u < 1.0)) {
            ok = 0;
            continue;
        }
        size_t b = (size_t)(u * (double)nbins);
        cnt[b < nbins ? b : nbins - 1]++;
    }
    for (size_t b = 0; b < nbins; b++)
        ok &= cnt[b] == 1;
    free(cnt);
    return ok;
}

static void test_samples(void)
{
    st_design_axis ax[3] = {{10e6, 1e9, 1, 0}, {0.05, 0.5, 0, 0},
                            {20e6, 80e6, 0, 0}};
    st_error e;
    for (int method = 0; method < 2; method++) {
        const char *name = method == ST_SAMPLE_LHS ? "Latin hypercube" : "Sobol";
        for (unsigned long seed = 0; seed < 3; seed++) {
            if (method == ST_SAMPLE_LHS && seed == 0)
                continue;
            size_t n = method == ST_SAMPLE_LHS ? 37 : 64;
            double *a = NULL, *b = NULL, *c = NULL;
            if (st_design_sample(method, ax, 3, n, seed, &a, &e) ||
                st_design_sample(method, ax, 3, n, seed, &b, &e) ||
                st_design_sample(method, ax, 3, n, seed + 7, &c, &e)) {
                st_test_true(0, "%s: %s", name, e.msg);
                free(a), free(b);
                continue;
            }
            st_test_true(memcmp(a, b, n * 3 * sizeof *a) == 0 &&
                         memcmp(a, c, n * 3 * sizeof *a) != 0,
                         "%s, seed %lu: the same seed gives the same %zu "
                         "designs, another seed others", name, seed, n);
            int ok = 1;
            if (method == ST_SAMPLE_LHS) {
                for (size_t k = 0; k < 3; k++)
                    ok &= bins_one_each(a, n, 3, k, &ax[k], n);
                st_test_true(ok, "Latin hypercube, seed %lu: each of the %zu "
                             "equal bins of every key (log bins for k_g) holds "
                             "exactly one design, all inside the ranges", seed,
                             n);
            } else {
                for (size_t m = 1; (1u << m) <= n; m++)
                    for (size_t k = 0; k < 3; k++)
                        ok &= bins_one_each(a, (size_t)1 << m, 3, k, &ax[k],
                                            (size_t)1 << m);
                st_test_true(ok, "Sobol, seed %lu (%s): the first 2^m points, "
                             "m = 1..6, fall one per 1/2^m-bin of every key, "
                             "all inside the ranges", seed,
                             seed ? "digitally shifted" : "plain");
            }
            free(a), free(b), free(c);
        }
    }
    double *v = NULL;
    st_design_axis empty = {5.0, 5.0, 0, 0};
    st_test_true(st_design_sample(ST_SAMPLE_SOBOL, &empty, 1, 4, 1, &v, &e) ==
                 ST_EINVAL && !v, "an empty range is refused: %s", e.msg);
}

static void test_refused(void)
{
    st_case c;
    if (load(NULL, 0, &c))
        return;
    st_study *s = NULL;
    st_error e;
    const char *bad1[1] = {"isolating_layer.stiffness"};
    st_test_true(st_study_alloc(&c, bad1, 1, NULL, &s, &e) == ST_EINVAL && !s,
                 "unknown key refused: %s", e.msg);
    const char *bad2[1] = {"solver.fmax"};
    st_test_true(st_study_alloc(&c, bad2, 1, NULL, &s, &e) == ST_EINVAL && !s,
                 "a frequency-grid key refused: %s", e.msg);
    const char *bad3[1] = {"slab.model"};
    st_test_true(st_study_alloc(&c, bad3, 1, NULL, &s, &e) == ST_EINVAL && !s,
                 "a non-numeric key refused: %s", e.msg);
    const char *keys[1] = {"isolating_layer.k"};
    s = study(&c, keys, 1, ST_STUDY_STATIONARY, 0, 1, NULL, 0);
    double v[3] = {60e6, -5.0, 90e6};
    collected out = {0};
    out.m = calloc(3, sizeof *out.m);
    int rc = s ? st_study_run(s, v, 3, NULL, keep, &out, &e) : ST_OK;
    st_test_true(rc == ST_EINVAL && out.calls == 0, "a design out of range "
                 "(k_g = -5) refused before any design is computed (%zu "
                 "computed): %s", out.calls, e.msg);
    free(out.m);
    st_study_free(s);
}

int main(void)
{
    gsl_set_error_handler_off();
    openblas_set_num_threads(1);
    test_samples();
    test_refused();
    test_grid_rows();
    test_thirds_add_up();
    test_threads();
    test_model_reuse();
    test_workspace();
    test_given_bed();
    test_against_sweep();
    test_moving();
    test_moving_deflection();
    return st_test_summary();
}
