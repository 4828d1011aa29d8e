/* tests/test_modes.c — the coupled-mode eigen analysis (src/modes,
 * MODEL.md §8, docs/MODES.md) against independent references:
 *  - the eigen machinery on 1-, 2- and 3-DOF systems with closed-form
 *    undamped and (proportionally) damped roots;
 *  - the Timoshenko element: a pinned–pinned span against the closed-form
 *    Timoshenko frequency, and the Euler–Bernoulli formula in the
 *    shear-rigid limit;
 *  - rigid base, one wheel: the P2 eigenfrequency against the peak of the
 *    frequency-domain force per unit roughness |1/(α_W + α_C + α_R)|, α_R
 *    the exact periodic receptance (st_receptance_eval);
 *  - convergence of the eigenfrequencies in n_units and element length;
 *  - rigid-rail limit: with the rail held fixed, each unit's modes are the
 *    eigenvalues of Λ + k_p Φᵀ Φ in the track-bed modal basis (a small
 *    dense solve here);
 *  - the P2 split on the vibration-damping layer and no split on the
 *    geotextile, by energy fractions;
 *  - the run time of one reference `modes` solve. */
#include <complex.h>
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <gsl/gsl_errno.h>

#include "../src/modes/modes_impl.h"
#include "st_test.h"

/* ------------------------------------------------ small closed-form systems */

/* Solve (M, C, K) of size n with every mode in the basis. */
static int small_solve(size_t n, const double *M, const double *C,
                       const double *K, double *w2, double complex *lam)
{
    st_error e;
    double X[9];
    double complex Y[9];
    size_t m, k, nr;
    if (st_eig_undamped(n, M, K, 1e12, w2, X, &m, &e) != ST_OK || m != n)
        return 1;
    if (!C)
        return 0;
    return st_eig_damped(n, m, X, w2, C, NULL, lam, Y, &k, &nr, &e) != ST_OK ||
           k != n;
}

static void check_root(double complex lam, double w, double zeta,
                       const char *what)
{
    double complex ref = -zeta * w + I * w * sqrt(1.0 - zeta * zeta);
    st_test_rel(creal(lam), creal(ref), 1e-9, "%s: Re λ", what);
    st_test_rel(cimag(lam), cimag(ref), 1e-9, "%s: Im λ", what);
}

static void test_small(void)
{
    /* 1 DOF: m, k, c. */
    double m1 = 2.385, k1 = 7.31e4, c1 = 41.7, w2[3];
    double complex lam[3];
    small_solve(1, &m1, &c1, &k1, w2, lam);
    double w = sqrt(k1 / m1);
    st_test_rel(w2[0], k1 / m1, 1e-12, "1-DOF undamped ω²");
    check_root(lam[0], w, c1 / (2.0 * sqrt(k1 * m1)), "1-DOF damped");

    /* 2 DOF: masses m_a, m_b, springs ground–a, a–b, b–ground. */
    double ma = 2.385, mb = 1.17, ka = 3.3e4, kb = 1.9e4, kc = 5.2e4;
    double M[4] = {ma, 0, 0, mb}, K[4] = {ka + kb, -kb, -kb, kb + kc};
    double qa = ma * mb, qb = -(ma * (kb + kc) + mb * (ka + kb));
    double qc = (ka + kb) * (kb + kc) - kb * kb;
    double r1 = (-qb - sqrt(qb * qb - 4 * qa * qc)) / (2 * qa);
    double r2 = (-qb + sqrt(qb * qb - 4 * qa * qc)) / (2 * qa);
    double al = 3.7, be = 4.1e-4, C[9];
    for (int i = 0; i < 4; i++)
        C[i] = al * M[i] + be * K[i];
    small_solve(2, M, C, K, w2, lam);
    st_test_rel(w2[0], r1, 1e-12, "2-DOF undamped ω1² (quadratic formula)");
    st_test_rel(w2[1], r2, 1e-12, "2-DOF undamped ω2²");
    for (int i = 0; i < 2; i++) {
        double wi = sqrt(i ? r2 : r1);
        char what[64];
        snprintf(what, sizeof what, "2-DOF proportional damping, mode %d", i + 1);
        check_root(lam[i], wi, al / (2 * wi) + be * wi / 2, what);
    }

    /* 3 DOF: equal masses, four equal springs fixed–fixed:
     * ω² = (2 − √2, 2, 2 + √2) k/m. */
    double m3 = 1.37, k3 = 2.385e4;
    double M3[9] = {0}, K3[9] = {0}, C3[9];
    for (int i = 0; i < 3; i++) {
        M3[i * 4] = m3;
        K3[i * 4] = 2 * k3;
        if (i < 2)
            K3[i + 1 + 3 * i] = K3[i + 3 * (i + 1)] = -k3;
    }
    for (int i = 0; i < 9; i++)
        C3[i] = 1.3 * M3[i] + 2.2e-4 * K3[i];
    small_solve(3, M3, C3, K3, w2, lam);
    const double ref3[3] = {2 - sqrt(2.0), 2, 2 + sqrt(2.0)};
    for (int i = 0; i < 3; i++) {
        double wi = sqrt(ref3[i] * k3 / m3);
        char what[64];
        st_test_rel(w2[i], ref3[i] * k3 / m3, 1e-12, "3-DOF undamped ω%d²", i + 1);
        snprintf(what, sizeof what, "3-DOF proportional damping, mode %d", i + 1);
        check_root(lam[i], wi, 1.3 / (2 * wi) + 2.2e-4 * wi / 2, what);
    }
}

/* --------------------------------------------------- the Timoshenko element */

/* Lowest frequency (Hz) of a pinned–pinned beam of ne elements. */
static double fe_pinned(const st_rail_params *r, double len, int ne)
{
    size_t nd = 2 * (size_t)ne; /* 2 (ne + 1) DOFs less w at both ends */
    double *K = calloc(nd * nd, sizeof *K), *M = calloc(nd * nd, sizeof *M);
    double w2[64];
    double area = r->mass / r->density, ei = r->youngs_modulus * r->second_moment;
    double kga = r->shear_coefficient * r->youngs_modulus /
                 (2 * (1 + r->poisson_ratio)) * area;
    /* DOF map: w0 removed, wN removed. */
    for (int e = 0; e < ne; e++) {
        double Ke[16], Me[16];
        st_timo_element(ei, kga, r->mass, r->density * r->second_moment,
                        len / ne, Ke, Me);
        long dof[4];
        for (int a = 0; a < 4; a++) { /* global 2 node + (w 0 | ψ 1) */
            long g = 2 * e + a, gend = 2 * ne;
            dof[a] = g == 0 || g == gend ? -1 : g - (g > 0) - (g > gend);
        }
        for (int a = 0; a < 4; a++)
            for (int b = 0; b < 4; b++)
                if (dof[a] >= 0 && dof[b] >= 0) {
                    K[dof[a] + dof[b] * (long)nd] += Ke[a + 4 * b];
                    M[dof[a] + dof[b] * (long)nd] += Me[a + 4 * b];
                }
    }
    st_error err;
    size_t m;
    int rc = st_eig_undamped(nd, M, K, 1e14, w2, NULL, &m, &err);
    free(K);
    free(M);
    return rc || m == 0 ? NAN : sqrt(w2[0]) / (2 * M_PI);
}

static void test_element(void)
{
    st_case c;
    st_case_reference(&c);
    double d = c.fastener.spacing;
    double fpp = st_timo_pinned_freq(&c.rail, d);
    st_test_note("pinned–pinned span d = %.3f m: closed form %.2f Hz", d, fpp);
    for (int ne = 6; ne <= 24; ne *= 2) {
        double f = fe_pinned(&c.rail, d, ne);
        st_test_rel(f, fpp, ne == 6 ? 6e-3 : ne == 12 ? 1.6e-3 : 4e-4,
                    "FE pinned–pinned, %d elements vs closed form", ne);
    }
    st_rail_params r = c.rail;
    r.density = 1e-6; /* ρI → 0 and A = m/ρ → ∞: shear-rigid, no rotary
                       * inertia, the mass per length kept */
    double feu = pow(M_PI / d, 2) *
                 sqrt(r.youngs_modulus * r.second_moment / r.mass) / (2 * M_PI);
    st_test_rel(st_timo_pinned_freq(&r, d), feu, 1e-6,
                "closed form, Euler limit vs (π/d)² √(EI/m) / 2π");
    st_test_rel(fe_pinned(&r, d, 12), feu, 1e-4, "FE (12 el.), Euler limit");
}

/* ------------------------------------------------------ coupled-model runs */

/* The steps a mode solve reported: 1..n in order, and its last n. */
typedef struct {
    int next, n_steps, in_order;
} step_log;

static void log_step(int step, int n_steps, const char *what, void *ctx)
{
    step_log *l = ctx;
    l->in_order = l->in_order && step == l->next && what && what[0] &&
                  (l->n_steps == 0 || n_steps == l->n_steps);
    l->next = step + 1;
    l->n_steps = n_steps;
}

static step_log last_steps;

static st_modes *run(const st_case *c, const st_cm_opts *o, double fmax,
                     int damped, st_bed_modes **bed_out, st_cmodel **cm_out)
{
    st_error e;
    st_bed_modes *bed = NULL;
    st_cmodel *cm = NULL;
    st_modes *s = NULL;
    st_modes_opts mo;
    st_modes_opts_init(&mo);
    mo.f_max = fmax;
    mo.damped = damped;
    last_steps = (step_log){1, 0, 1};
    mo.progress = log_step;
    mo.progress_ctx = &last_steps;
    if (st_bed_modes_for_case(c, 1, &bed, &e) != ST_OK ||
        st_cmodel_alloc(c, bed, o, &cm, &e) != ST_OK ||
        st_modes_solve(cm, &mo, &s, &e) != ST_OK) {
        st_test_true(0, "coupled model of %s: %s", c->name, e.msg);
        st_cmodel_free(cm);
        st_bed_modes_free(bed);
        return NULL;
    }
    *bed_out = bed;
    *cm_out = cm;
    return s;
}

static void done(st_modes *s, st_cmodel *cm, st_bed_modes *b)
{
    st_modes_free(s);
    st_cmodel_free(cm);
    st_bed_modes_free(b);
}

static int load(const char *name, st_case *c)
{
    char path[256];
    st_error e;
    snprintf(path, sizeof path, "cases/%s.ini", name);
    if (st_case_load(path, NULL, 0, c, &e) != ST_OK) {
        st_test_true(0, "load %s: %s", path, e.msg);
        return 1;
    }
    return 0;
}

/* |F/r| = |1/(α_W + α_C + α_R)| at f, rigid base. */
static double force_per_roughness(st_track *t, st_rec_ws *ws, const st_case *c,
                                  double kh, double f)
{
    st_point p = {c->vehicle.wheel_x, ST_RAIL_LEFT};
    double complex ar;
    st_error e;
    if (st_receptance_eval(t, f, ST_LOAD_SYMMETRIC, &p, 1, &p, 1, ws, &ar, &e))
        return NAN;
    double w = 2 * M_PI * f;
    double complex aw = 1.0 / (c->vehicle.primary_stiffness +
                               I * w * c->vehicle.primary_damping -
                               w * w * 0.5 * c->vehicle.wheelset_mass);
    return cabs(1.0 / (aw + 1.0 / kh + ar));
}

static double p2_freq(const st_modes *s)
{
    for (size_t r = 0; r < s->n_modes; r++)
        if (strcmp(s->label[r], "P2") == 0)
            return s->freq_hz[r];
    return NAN;
}

static double test_rigid_p2(void)
{
    st_case c;
    if (load("rigid_support", &c))
        return NAN;
    st_cm_opts o;
    st_cm_opts_init(&o);
    st_bed_modes *b;
    st_cmodel *cm;
    st_modes *s = run(&c, &o, 300.0, 1, &b, &cm);
    if (!s)
        return NAN;
    double fp2 = p2_freq(s);
    double esum = s->e_wheel[0] + s->e_rail[0] + s->e_bed[0];
    st_test_rel(esum, 1.0, 1e-12, "energy fractions of mode 1 sum to 1");
    double kh = cm->k_contact;
    done(s, cm, b);
    st_track *t;
    st_error e;
    if (st_track_alloc(&c, &t, &e) != ST_OK) {
        st_test_true(0, "track: %s", e.msg);
        return fp2;
    }
    st_rec_ws *ws = st_rec_ws_alloc(t, 1);
    double fbest = 0, best = -1;
    for (double f = 10; f <= 150; f += 1.0) {
        double v = force_per_roughness(t, ws, &c, kh, f);
        if (v > best) {
            best = v;
            fbest = f;
        }
    }
    double lo = fbest - 1.0;
    for (int i = 0; i <= 400; i++) { /* 0.005 Hz grid around the peak */
        double f = lo + 0.005 * i, v = force_per_roughness(t, ws, &c, kh, f);
        if (v > best) {
            best = v;
            fbest = f;
        }
    }
    st_rec_ws_free(ws);
    st_track_free(t);
    st_test_note("rigid base: P2 mode %.3f Hz, peak of |F/r| %.3f Hz (%.4g N/m)",
                 fp2, fbest, best);
    st_test_rel(fp2, fbest, 0.03, "rigid base P2 eigenfrequency vs force peak");
    return fp2;
}

/* The lowest undamped frequencies (Hz) of the model, eigenvalues only. */
static int first_freqs(const st_case *c, const st_bed_modes *b, int nu, int eps,
                       double *f, int nf)
{
    st_cm_opts o;
    st_cm_opts_init(&o);
    o.n_units = nu;
    o.elems_per_span = eps;
    st_cmodel *cm;
    st_error e;
    if (st_cmodel_alloc(c, b, &o, &cm, &e) != ST_OK)
        return 1;
    double *w2 = malloc(cm->n * sizeof *w2);
    size_t m = 0;
    int rc = !w2 || st_eig_undamped(cm->n, cm->M, cm->K, pow(2 * M_PI * 200, 2),
                                    w2, NULL, &m, &e) != ST_OK ||
             m < (size_t)nf;
    for (int i = 0; i < nf && !rc; i++)
        f[i] = sqrt(w2[i]) / (2 * M_PI);
    free(w2);
    st_cmodel_free(cm);
    return rc;
}

static void test_convergence(void)
{
    st_case c;
    if (load("crts3_cushion", &c))
        return;
    st_bed_modes *b;
    st_error e;
    if (st_bed_modes_for_case(&c, 1, &b, &e) != ST_OK) {
        st_test_true(0, "bed: %s", e.msg);
        return;
    }
    enum { NF = 4 };
    double f[7][NF];
    const int nus[4] = {3, 5, 7, 9}, eps[3] = {6, 12, 24};
    st_test_note("convergence, crts3_cushion, undamped, first %d frequencies (Hz):", NF);
    int bad = 0;
    for (int i = 0; i < 4; i++) {
        bad |= first_freqs(&c, b, nus[i], 6, f[i], NF);
        st_test_note("  n_units %d, d/6 : %9.4f %9.4f %9.4f %9.4f", nus[i],
                     f[i][0], f[i][1], f[i][2], f[i][3]);
    }
    for (int i = 0; i < 3; i++) {
        bad |= first_freqs(&c, b, 3, eps[i], f[4 + i], NF);
        st_test_note("  n_units 3, d/%-2d: %9.4f %9.4f %9.4f %9.4f", eps[i],
                     f[4 + i][0], f[4 + i][1], f[4 + i][2], f[4 + i][3]);
    }
    st_test_true(!bad, "convergence runs completed");
    /* The lowest mode (P2 family) settles: n_units 7 → 9 and d/12 → d/24. */
    st_test_rel(f[2][0], f[3][0], 2e-3, "f1: n_units 7 vs 9");
    st_test_le(fabs(f[3][0] - f[2][0]), fabs(f[1][0] - f[0][0]) + 1e-9,
               "f1: |Δf| 7→9 <= |Δf| 3→5 (Hz)");
    st_test_rel(f[5][0], f[6][0], 1e-3, "f1: d/12 vs d/24");
    st_test_rel(f[4][0], f[6][0], 3e-3, "f1: d/6 vs d/24");
    st_bed_modes_free(b);
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Rigid-rail limit: dense Λ + k_p Φᵀ Φ over the symmetric bed modes, both
 * rails' fasteners, full modal masses. */
static void test_rigid_rail(void)
{
    st_case c;
    if (load("crts3_damping", &c))
        return;
    st_bed_modes *b;
    st_error e;
    if (st_bed_modes_for_case(&c, 1, &b, &e) != ST_OK) {
        st_test_true(0, "bed: %s", e.msg);
        return;
    }
    size_t nn = b->n_nodes, nf = nn / 2, ns = 0;
    size_t *sym = malloc(b->n_modes * sizeof *sym);
    for (size_t i = 0; i < b->n_modes; i++) {
        const double *p = b->shape + i * nn;
        double big = 0, ds = 0;
        for (size_t j = 0; j < nf; j++) {
            big = fmax(big, fabs(p[j]));
            ds = fmax(ds, fabs(p[j] - p[nf + j]));
        }
        if (ds <= 1e-6 * big)
            sym[ns++] = i;
    }
    double *K = calloc(ns * ns, sizeof *K), *M = calloc(ns * ns, sizeof *M);
    double *ref = malloc(ns * sizeof *ref);
    for (size_t a = 0; a < ns; a++) {
        M[a + a * ns] = b->modal_mass[sym[a]];
        K[a + a * ns] = b->modal_mass[sym[a]] * b->omega2[sym[a]];
        for (size_t q = 0; q < ns; q++) {
            double s = 0;
            for (size_t j = 0; j < nn; j++)
                s += b->shape[sym[a] * nn + j] * b->shape[sym[q] * nn + j];
            K[a + q * ns] += c.fastener.stiffness * s;
        }
    }
    int rc = LAPACKE_dsygvd(LAPACK_COL_MAJOR, 1, 'N', 'U', (lapack_int)ns, K,
                            (lapack_int)ns, M, (lapack_int)ns, ref);
    st_cm_opts o;
    st_cm_opts_init(&o);
    o.n_units = 3;
    o.rail_clamped = 1;
    st_cmodel *cm = NULL;
    double *w2 = NULL;
    size_t m = 0;
    if (!rc && st_cmodel_alloc(&c, b, &o, &cm, &e) == ST_OK) {
        w2 = malloc(cm->n * sizeof *w2);
        rc = st_eig_undamped(cm->n, cm->M, cm->K, 1e300, w2, NULL, &m, &e);
    } else {
        rc = 1;
    }
    st_test_true(!rc && m == 3 * ns, "rigid rail: %zu modes = 3 units × %zu "
                 "symmetric bed modes", m, ns);
    double emax = 0;
    for (size_t i = 0; !rc && i < m && i / 3 < ns; i++)
        emax = fmax(emax, fabs(w2[i] - ref[i / 3]) / ref[i / 3]);
    st_test_le(emax, 1e-9, "rigid rail: max rel. error of ω² vs Λ + k_p ΦᵀΦ "
               "(%zu modes, lowest %.3f Hz)", m, rc ? 0.0 : sqrt(ref[0]) / (2 * M_PI));
    qsort(ref, ns, sizeof *ref, cmp_d);
    free(w2);
    free(K);
    free(M);
    free(ref);
    free(sym);
    st_cmodel_free(cm);
    st_bed_modes_free(b);
}

/* P2 family: e_wheel >= 0.1, below 2 f_rigid. */
static void test_split(double f0)
{
    static const char *const names[2] = {"crts3_damping", "crts3_geotextile"};
    for (int k = 0; k < 2; k++) {
        st_case c;
        if (load(names[k], &c))
            return;
        st_cm_opts o;
        st_cm_opts_init(&o);
        st_bed_modes *b;
        st_cmodel *cm;
        st_modes *s = run(&c, &o, 2.0 * f0, 1, &b, &cm);
        if (!s)
            return;
        int below = 0, above = 0, n_wheel = 0;
        double eb_max = 0;
        for (size_t r = 0; r < s->n_modes; r++) {
            if (s->e_wheel[r] < 0.1)
                continue;
            n_wheel++;
            eb_max = fmax(eb_max, s->e_bed[r]);
            st_test_note("%s: mode %zu %.2f Hz e_wheel %.3f e_bed %.3f %s",
                         c.name, r + 1, s->freq_hz[r], s->e_wheel[r],
                         s->e_bed[r], s->label[r]);
            if (s->e_bed[r] >= 0.1) {
                below += s->freq_hz[r] < f0;
                above += s->freq_hz[r] > f0;
            }
        }
        if (k == 0) {
            st_test_true(below >= 1 && above >= 1,
                         "%s: P2 split, modes with e_wheel, e_bed >= 0.1 below "
                         "(%d) and above (%d) the rigid-base %.2f Hz",
                         c.name, below, above, f0);
        } else {
            st_test_true(n_wheel == 1, "%s: one mode with e_wheel >= 0.1 (%d)",
                         c.name, n_wheel);
            st_test_le(eb_max, 0.02, "%s: its e_bed (no split)", c.name);
        }
        done(s, cm, b);
    }
}

static void test_time(void)
{
    st_case c;
    if (load("crts3_geotextile", &c))
        return;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    st_cm_opts o;
    st_cm_opts_init(&o);
    st_bed_modes *b;
    st_cmodel *cm;
    st_modes *s = run(&c, &o, c.solver.fmax, 1, &b, &cm);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double dt = (t1.tv_sec - t0.tv_sec) + 1e-9 * (t1.tv_nsec - t0.tv_nsec);
    st_test_note("reference `modes` solve (bed modes + model + damped modes up "
                 "to %g Hz, %zu modes, %zu DOFs): %.3f s", c.solver.fmax,
                 s ? s->n_modes : 0, cm && s ? cm->n : 0, dt);
    st_test_true(s && last_steps.in_order && last_steps.n_steps == 3 &&
                     last_steps.next == 4,
                 "damped solve's progress: steps 1, 2, 3 of 3 in order (last "
                 "step %d of %d)", last_steps.next - 1, last_steps.n_steps);
    if (s)
        done(s, cm, b);
}

int main(void)
{
    gsl_set_error_handler_off();
    test_small();
    test_element();
    double f0 = test_rigid_p2();
    test_convergence();
    test_rigid_rail();
    if (isfinite(f0))
        test_split(f0);
    test_time();
    return st_test_summary();
}
