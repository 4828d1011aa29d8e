/* tests/test_plate.c — the free–free Mindlin plate (src/bed/plate_ritz.c).
 *
 * References, all independent of the code under test:
 *  - Leissa's free–free square plate, ν = 0.3 (J. Sound Vib. 31 (1973)
 *    257–293, 36-term beam-function Ritz; the same figures are quoted by the
 *    code_aster benchmark SDLS01 and the LIRA test 2.1 (Barton)):
 *    λ = ω a² √(ρh/D) = 13.49, 19.79, 24.43, 35.02, 35.02 for the first
 *    five elastic modes, in the thin limit h/a = 0.005;
 *  - Rayleigh–Ritz is an upper bound: λ decreases with the basis order;
 *  - ν = 0 makes the cylindrical mode w(x) exact for the plate: thin, it is
 *    the free–free Euler beam (root 4.7300407); thick, the free–free
 *    Timoshenko beam, whose characteristic equation is derived below and
 *    solved with GSL;
 *  - Φᵀ M Φ = I with the full (unblocked) Ritz mass matrix;
 *  - the solver on the Legendre basis's diagonal mass (dsyevr of
 *    D^-1/2 K D^-1/2) against dsygvx on the whole pencil (its reference,
 *    ST_PLATE_SOLVE_GENERAL); the eigenvalues-only solve against both;
 *    Φᵀ M_w Φ (two dgemm in the code) against the triple loop with
 *    st_plate_ritz_matrices' M_w; the sampled shapes (a table by dgemm)
 *    against the Legendre series evaluated point by point;
 *  - the basis check with p's frequencies from a given free-free set
 *    (st_plate_basis_check_given: what an MPI rank receives) equals the
 *    check's own, field by field, the set asked for once, after p ∓ 2;
 *    a supported set refused;
 *  - the basis check's solve of order p is the bed build's (plate_memo.c):
 *    the bed built after the check is byte-identical to one built alone,
 *    and the parked solution is taken only for the same inputs. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <cblas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>

#include "../src/bed/bed_impl.h"
#include "st_test.h"

/* A homogeneous plate a × b × h: two bonded layers of the same material. */
static void plate_case(st_case *c, double a, double b, double h, double nu,
                       int p)
{
    st_case_reference(c);
    st_layer L = {7850.0, 210e9, nu, 0.5 * h, b};
    c->slab.slab = L;
    c->slab.filling = L;
    c->slab.length = a;
    c->slab.basis_order = p;
    c->slab.shear_coefficient = 5.0 / 6.0;
    c->slab.first_fastener = 0.1 * a;
    c->slab.fasteners = 2;
    c->fastener.spacing = 0.8 * a;
    c->rail.centre_distance = 0.5 * b;
}

/* Elastic frequency parameters λ_k = ω a² √(μ/D) of the first n elastic
 * modes (after the three rigid-body ones); rigid[3] gets theirs. */
static int square_lambdas(int p, double *lam, int n, double *rigid)
{
    st_case c;
    st_error e;
    st_section s;
    st_plate_ritz *r;
    plate_case(&c, 1.0, 1.0, 0.005, 0.3, p);
    if (st_section_eval(&c.slab, &s, &e) ||
        st_plate_ritz_solve(&c, 0.0, INFINITY, &r, &e)) {
        printf("error: %s\n", e.msg);
        return 1;
    }
    double sc = sqrt(s.mu / s.bending_d);
    for (int k = 0; k < 3 && rigid; k++)
        rigid[k] = sqrt(r->omega2[k]) * sc;
    for (int k = 0; k < n; k++)
        lam[k] = sqrt(r->omega2[3 + k]) * sc;
    st_plate_ritz_free(r);
    return 0;
}

static void test_leissa(void)
{
    static const double leissa[5] = {13.49, 19.79, 24.43, 35.02, 35.02};
    static const int ps[5] = {6, 8, 10, 12, 14};
    double lam[5][8], rigid[3];
    for (int k = 0; k < 5; k++)
        if (square_lambdas(ps[k], lam[k], 8, k == 4 ? rigid : NULL))
            return;
    st_test_note("free-free square plate, h/a = 0.005, nu = 0.3: "
                 "lambda = omega a^2 sqrt(rho h/D) by basis order p");
    st_test_note("%4s %10s %10s %10s %10s %10s %10s", "p", "mode 1",
                 "mode 2", "mode 3", "mode 4", "mode 5", "mode 6");
    for (int k = 0; k < 5; k++)
        st_test_note("%4d %10.5f %10.5f %10.5f %10.5f %10.5f %10.5f", ps[k],
                     lam[k][0], lam[k][1], lam[k][2], lam[k][3], lam[k][4],
                     lam[k][5]);
    for (int i = 0; i < 5; i++)
        st_test_rel(lam[4][i], leissa[i], 0.01,
                    "square F-F-F-F plate mode %d, p = 14, vs Leissa (1973)",
                    i + 1);
    for (int i = 0; i < 6; i++) {
        int mono = 1;
        for (int k = 1; k < 5; k++)
            mono = mono && lam[k][i] <= lam[k - 1][i] * (1.0 + 1e-10);
        st_test_true(mono, "mode %d: lambda non-increasing with p "
                     "(Ritz upper bound): %.6f -> %.6f", i + 1, lam[0][i],
                     lam[4][i]);
    }
    /* The Ritz values converge to the exact ones from above: the p = 14
     * figures must lie below Leissa's 36-term beam-function Ritz values. */
    for (int i = 0; i < 5; i++)
        st_test_le(lam[4][i], leissa[i] * (1.0 + 5e-4),
                   "mode %d, p = 14, at or below Leissa's upper bound", i + 1);
    for (int k = 0; k < 3; k++)
        st_test_le(rigid[k], 1e-3 * lam[4][0],
                   "rigid-body mode %d: lambda near 0 (vs 1e-3 lambda_1)",
                   k + 1);
}

/* Free–free Timoshenko beam, symmetric modes about the centre, half
 * length l: with e^{sx}, EI κGA s⁴ + ω²(EI ρA + ρI κGA) s² +
 * ρA ω² (ρI ω² − κGA) = 0 gives s = ±a, ±ib below the cut-off; the free
 * conditions (EI ψ' = 0, κGA (w' − ψ) = 0 at x = l) on
 * w = A cosh ax + B cos bx, ψ = A r_a sinh ax + B r_b sin bx give the
 * determinant below (divided by cosh al to stay finite). */
typedef struct {
    double EI, GA, rA, rI, l;
} tbeam;

static double tbeam_det(double w, void *par)
{
    const tbeam *t = par;
    double w2 = w * w, A = t->EI * t->GA;
    double B = w2 * (t->EI * t->rA + t->rI * t->GA);
    double C = t->rA * w2 * (t->rI * w2 - t->GA);
    double disc = sqrt(B * B - 4.0 * A * C);
    double a = sqrt((-B + disc) / (2.0 * A)), b = sqrt((B + disc) / (2.0 * A));
    double ra = (t->GA * a * a + t->rA * w2) / (t->GA * a);
    double rb = (t->rA * w2 - t->GA * b * b) / (t->GA * b);
    double al = a * t->l, bl = b * t->l;
    return ra * a * (-b - rb) * sin(bl) -
           rb * b * cos(bl) * (a - ra) * tanh(al);
}

static double tbeam_root(tbeam *t, double lo, double hi)
{
    gsl_function F = {tbeam_det, t};
    gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    double root = NAN;
    if (s && gsl_root_fsolver_set(s, &F, lo, hi) == GSL_SUCCESS) {
        for (int it = 0; it < 200; it++) {
            if (gsl_root_fsolver_iterate(s) != GSL_SUCCESS)
                break;
            root = gsl_root_fsolver_root(s);
            if (gsl_root_test_interval(gsl_root_fsolver_x_lower(s),
                                       gsl_root_fsolver_x_upper(s), 0.0,
                                       1e-13) == GSL_SUCCESS)
                break;
        }
    }
    gsl_root_fsolver_free(s);
    return root;
}

/* The first cylindrical (y-independent) mode of a ν = 0 plate a × 0.3a. */
static double cylindrical_omega(double h, st_section *s)
{
    st_case c;
    st_error e;
    st_plate_ritz *r;
    plate_case(&c, 1.0, 0.3, h, 0.0, 14);
    if (st_section_eval(&c.slab, s, &e) ||
        st_plate_ritz_solve(&c, 0.0, INFINITY, &r, &e)) {
        printf("error: %s\n", e.msg);
        return NAN;
    }
    double w = NAN;
    for (size_t i = 3; i < r->n_modes && isnan(w); i++) {
        const double *cf = r->coef + i * r->n;
        double w0 = st_plate_ritz_w(r, cf, 0.0, 0.0);
        double w1 = st_plate_ritz_w(r, cf, 0.0, 0.15);
        double wm = st_plate_ritz_w(r, cf, 0.5, 0.15);
        if (r->sym[i] == 0 && fabs(w1 - w0) < 1e-6 * fabs(w0) &&
            fabs(wm) > 0.1 * fabs(w0))
            w = sqrt(r->omega2[i]);
    }
    st_plate_ritz_free(r);
    return w;
}

static void test_cylindrical(void)
{
    st_section s;
    double beta = 4.7300407448627;
    /* h/L = 0.005: the Mindlin (Timoshenko) lowering,
     * ~(β²/24)(1 + E/κG)(h/L)² ≈ 8e-5, sets the tolerance; thinner plates
     * lose digits to the shear penalty's conditioning instead. */
    double w_thin = cylindrical_omega(0.005, &s);
    st_test_rel(w_thin * sqrt(s.mu / s.bending_d), beta * beta, 2e-4,
                "thin nu = 0 plate (h/L = 0.005), cylindrical mode: omega L^2 "
                "sqrt(mu/D) vs Euler free-free beta^2");
    double w_thick = cylindrical_omega(0.1, &s);
    tbeam t = {s.bending_d, s.shear_gh, s.mu, s.rot_inertia, 0.5};
    double w_euler = beta * beta * sqrt(s.bending_d / s.mu);
    double w_tim = tbeam_root(&t, 0.8 * w_euler, 0.99999 * w_euler);
    st_test_rel(w_thick, w_tim, 1e-6,
                "thick nu = 0 plate (h/L = 0.1), cylindrical mode vs "
                "free-free Timoshenko beam closed form");
    st_test_note("thick plate h/L = 0.1: Mindlin / Kirchhoff (Euler) "
                 "frequency ratio %.5f (Timoshenko %.5f)",
                 w_thick / w_euler, w_tim / w_euler);
    st_test_le(w_thick / w_euler, 0.99,
               "shear + rotary inertia lower the thick-plate frequency");
}

static void test_orthonormal(void)
{
    st_case c;
    st_error e;
    st_plate_ritz *r = NULL;
    st_case_reference(&c);
    double wmax = 2.0 * M_PI * c.slab.f_max;
    size_t n = st_plate_ritz_size(c.slab.basis_order);
    double *M = malloc(n * n * sizeof *M), *Mc = malloc(n * sizeof *Mc);
    if (!M || !Mc || st_plate_ritz_matrices(&c, 0.0, NULL, M, NULL, &e) ||
        st_plate_ritz_solve(&c, 0.0, wmax * wmax, &r, &e)) {
        st_test_true(0, "reference plate matrices / solve: %s", e.msg);
        free(M);
        free(Mc);
        return;
    }
    double worst = 0.0;
    for (size_t j = 0; j < r->n_modes; j++) {
        const double *cj = r->coef + j * n;
        for (size_t a = 0; a < n; a++) {
            double v = 0.0;
            for (size_t b = 0; b < n; b++)
                v += M[a + b * n] * cj[b];
            Mc[a] = v;
        }
        for (size_t i = 0; i < r->n_modes; i++) {
            double v = 0.0;
            for (size_t a = 0; a < n; a++)
                v += r->coef[a + i * n] * Mc[a];
            worst = fmax(worst, fabs(v - (i == j ? 1.0 : 0.0)));
        }
    }
    st_test_abs(worst, 0.0, 1e-10, "reference plate: max |Phi^T M Phi - I| "
                "over %zu modes (full mass matrix)", r->n_modes);
    st_plate_ritz_free(r);
    free(M);
    free(Mc);
}

/* The reference slab (p = 24, 2500 Hz) by the three solvers. */
static void test_solvers(void)
{
    st_case c;
    st_error e;
    st_plate_ritz *rf = NULL, *rg = NULL, *rv = NULL;
    st_case_reference(&c);
    double w2max = pow(2.0 * M_PI * c.slab.f_max, 2.0);
    size_t n = st_plate_ritz_size(c.slab.basis_order);
    double *M = malloc(n * n * sizeof *M);
    if (!M || st_plate_ritz_matrices(&c, 0.0, NULL, M, NULL, &e) ||
        st_plate_ritz_solve_how(&c, 0.0, w2max, ST_PLATE_SOLVE_FAST, &rf,
                                &e) ||
        st_plate_ritz_solve_how(&c, 0.0, w2max, ST_PLATE_SOLVE_GENERAL, &rg,
                                &e) ||
        st_plate_ritz_solve_how(&c, 0.0, w2max, ST_PLATE_SOLVE_VALUES, &rv,
                                &e)) {
        st_test_true(0, "reference plate solves: %s", e.msg);
        goto done;
    }
    size_t nm = rf->n_modes;
    if (!st_test_true(rg->n_modes == nm && rv->n_modes == nm &&
                      rv->coef == NULL,
                      "modes <= %g Hz: %zu (diagonal mass), %zu (dsygvx), "
                      "%zu (values only, no shapes)", c.slab.f_max, nm,
                      rg->n_modes, rv->n_modes))
        goto done;
    /* Both solvers are backward stable: |Δω²| <= c ε ω²_top, ω²_top the
     * largest eigenvalue of the basis (the whole spectrum, values only) */
    st_plate_ritz *ra = NULL;
    if (st_plate_ritz_solve_how(&c, 0.0, INFINITY, ST_PLATE_SOLVE_VALUES, &ra,
                                &e)) {
        st_test_true(0, "reference plate, whole spectrum: %s", e.msg);
        goto done;
    }
    double top = ra->omega2[ra->n_modes - 1];
    st_plate_ritz_free(ra);
    double dw = 0.0, dr = 0.0, dv = 0.0, rigid = 0.0, mac = 0.0;
    for (size_t i = 0; i < nm; i++) {
        if (i < 3) {
            rigid = fmax(rigid, fmax(sqrt(rf->omega2[i]), sqrt(rg->omega2[i])));
            continue;
        }
        dw = fmax(dw, fabs(rf->omega2[i] - rg->omega2[i]));
        dr = fmax(dr, fabs(rf->omega2[i] - rg->omega2[i]) / rg->omega2[i]);
        dv = fmax(dv, fabs(rv->omega2[i] - rf->omega2[i]) / rf->omega2[i]);
    }
    st_test_note("largest omega^2 of the basis %.4g rad^2/s^2 (%.0f Hz); "
                 "max relative difference of the elastic omega^2 %.3g",
                 top, sqrt(top) / (2.0 * M_PI), dr);
    st_test_le(dw / (DBL_EPSILON * top), 1.0, "elastic omega^2, "
               "diagonal-mass dsyevr against dsygvx: max |difference| / "
               "(eps omega^2_top)");
    st_test_abs(dv, 0.0, 1e-13, "elastic omega^2, values-only solve against "
                "the one with shapes: max relative difference");
    st_test_le(rigid, 1e-3 * sqrt(rf->omega2[3]), "rigid-body omega (rad/s) "
               "of both solvers against 1e-3 of the first elastic one");
    /* |c_fᵀ M c_g| = 1 for the same M-normalised mode (both symmetric
     * classes' modes of the reference slab are apart by > 1e-4) */
    double *MC = malloc(n * nm * sizeof *MC), *G = malloc(nm * nm * sizeof *G);
    if (!MC || !G) {
        free(MC), free(G);
        st_test_true(0, "out of memory");
        goto done;
    }
    cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, (int)n, (int)nm,
                (int)n, 1.0, M, (int)n, rg->coef, (int)n, 0.0, MC, (int)n);
    cblas_dgemm(CblasColMajor, CblasTrans, CblasNoTrans, (int)nm, (int)nm,
                (int)n, 1.0, rf->coef, (int)n, MC, (int)n, 0.0, G, (int)nm);
    for (size_t i = 3; i < nm; i++)
        mac = fmax(mac, fabs(1.0 - fabs(G[i + i * nm])));
    free(MC), free(G);
    st_test_abs(mac, 0.0, 1e-9, "elastic shapes: max |1 - |c_diag^T M "
                "c_dsygvx|| (full mass matrix)");

    /* the bed set: mw and the sampled shapes from rf's coefficients */
    st_bed_modes *m = NULL;
    double *Mw = malloc(n * n * sizeof *Mw), *T = malloc(n * nm * sizeof *T);
    if (!Mw || !T || st_plate_ritz_matrices(&c, 0.0, NULL, NULL, Mw, &e) ||
        st_bed_plate_free_modes_at(&c, NULL, 0, &m, &e) ||
        m->n_modes != nm) {
        st_test_true(0, "reference bed set: %s", e.msg);
        free(Mw), free(T), st_bed_modes_free(m);
        goto done;
    }
    double dmw = 0.0, dsh = 0.0, peak = 0.0;
    for (size_t j = 0; j < nm; j++)
        for (size_t a = 0; a < n; a++) {
            double v = 0.0;
            for (size_t b = 0; b < n; b++)
                v += Mw[a + b * n] * rf->coef[b + j * n];
            T[a + j * n] = v;
        }
    for (size_t j = 0; j < nm; j++)
        for (size_t i = 0; i < nm; i++) {
            double v = 0.0;
            for (size_t a = 0; a < n; a++)
                v += rf->coef[a + i * n] * T[a + j * n];
            dmw = fmax(dmw, fabs(v - m->mw[i + j * nm]));
        }
    st_test_abs(dmw, 0.0, 1e-13, "Phi^T M_w Phi (dgemm) against the triple "
                "loop over st_plate_ritz_matrices' M_w: max difference");
    for (size_t i = 0; i < nm; i++) {
        peak = fmax(peak, m->peak[i]);
        for (size_t k = 0; k < m->n_grid; k++)
            dsh = fmax(dsh, fabs(m->grid_shape[k + i * m->n_grid] -
                                 st_plate_ritz_w(rf, rf->coef + i * n,
                                                 m->grid_xy[2 * k],
                                                 m->grid_xy[2 * k + 1])));
    }
    st_test_abs(dsh / peak, 0.0, 1e-12, "sampled shapes (%zu points, dgemm "
                "table) against the Legendre series point by point: max "
                "difference / max peak", m->n_grid);
    free(Mw), free(T);
    st_bed_modes_free(m);
done:
    free(M);
    st_plate_ritz_free(rf);
    st_plate_ritz_free(rg);
    st_plate_ritz_free(rv);
}

static void test_reference(void)
{
    st_case c;
    st_error e;
    st_bed_modes *m = NULL;
    st_case_reference(&c);
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    int rc = st_bed_plate_free_modes(&c, &m, &e);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    if (!st_test_true(rc == ST_OK, "reference plate solves (%s)",
                      rc ? e.msg : "ok"))
        return;
    double dt = (double)(t1.tv_sec - t0.tv_sec) +
                1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    st_test_note("reference plate, p = %d: %zu modes <= %g Hz in %.3f s",
                 c.slab.basis_order, m->n_modes, c.slab.f_max, dt);
    for (size_t i = 0; i < m->n_modes && i < 12; i++)
        st_test_note("  mode %2zu %8.2f Hz  %s", i + 1,
                     sqrt(m->omega2[i]) / (2.0 * M_PI), m->label[i]);
    static const char *const first[5] = {"bounce", "pitch", "roll",
                                         "bending-2", "torsion-1"};
    for (int i = 0; i < 5; i++) {
        int found = 0;
        for (int k = 0; k < 5; k++)
            found = found || !strcmp(m->label[k], first[i]);
        st_test_true(found, "a long free plate's five lowest modes include "
                     "'%s'", first[i]);
    }
    int ok = 1;
    for (size_t i = 0; i < m->n_modes; i++)
        ok = ok && m->modal_mass[i] == 1.0 && m->peak[i] > 0.0 &&
             m->mw[i + i * m->n_modes] <= 1.0 + 1e-12 &&
             m->mw[i + i * m->n_modes] > 0.5;
    st_test_true(ok, "modal masses 1, peaks > 0, 0.5 < (Phi^T M_w Phi)_ii "
                 "<= 1 (M_w <= M)");
    st_bed_modes_free(m);
}

static double seconds_since(const struct timespec *t0)
{
    struct timespec t1;
    clock_gettime(CLOCK_MONOTONIC, &t1);
    return (double)(t1.tv_sec - t0->tv_sec) +
           1e-9 * (double)(t1.tv_nsec - t0->tv_nsec);
}

static int same_doubles(const double *a, const double *b, size_t n)
{
    return n == 0 || (a && b && memcmp(a, b, n * sizeof *a) == 0);
}

static void test_check_memo(void)
{
    st_case c;
    st_error e;
    st_case_reference(&c);
    double w = 2.0 * M_PI * c.slab.f_max, w2 = w * w;
    st_test_true(st_plate_memo_take(&c, 0.0, w2) == NULL,
                 "memo: nothing parked before a basis check");
    st_bed_modes *a = NULL, *b = NULL;
    struct timespec t0;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    int rc = st_bed_plate_free_modes(&c, &a, &e);
    double ta = seconds_since(&t0);
    st_plate_check k;
    if (!st_test_true(rc == ST_OK && st_plate_basis_check(
                          &c, ST_PLATE_BASIS_TOL, &k, &e) == ST_OK,
                      "reference plate and its basis check (%s)",
                      rc ? e.msg : "ok")) {
        st_bed_modes_free(a);
        return;
    }
    /* the check parked p's solution: other inputs do not get it */
    st_case d = c;
    d.slab.slab.height *= 1.01;
    st_test_true(st_plate_memo_take(&d, 0.0, w2) == NULL,
                 "memo: a slab 1 %% thicker does not get the parked solution");
    st_test_true(st_plate_memo_take(&c, 0.0, 0.5 * w2) == NULL,
                 "memo: another f_max does not get it");
    st_plate_ritz *r = st_plate_memo_take(&c, 0.0, w2);
    st_test_true(r && r->n_modes == a->n_modes && r->p == c.slab.basis_order,
                 "memo: the check parked its order-%d solution (%zu modes, "
                 "the bed's %zu)", c.slab.basis_order, r ? r->n_modes : 0,
                 a->n_modes);
    if (r)
        st_plate_memo_park(&c, 0.0, w2, r);
    clock_gettime(CLOCK_MONOTONIC, &t0);
    rc = st_bed_plate_free_modes(&c, &b, &e);
    double tb = seconds_since(&t0);
    st_test_true(rc == ST_OK && st_plate_memo_take(&c, 0.0, w2) == NULL,
                 "memo: the bed build after the check took the parked "
                 "solution (%.3f s against %.3f s solved, machine load "
                 "permitting)", tb, ta);
    if (rc == ST_OK) {
        size_t n = a->n_modes, nn = a->n_nodes;
        st_test_true(b->n_modes == n && b->n_grid == a->n_grid &&
                         same_doubles(a->omega2, b->omega2, n) &&
                         same_doubles(a->shape, b->shape, nn * n) &&
                         same_doubles(a->mw, b->mw, n * n) &&
                         same_doubles(a->grid_shape, b->grid_shape,
                                      a->n_grid * n),
                     "the bed built from the parked solution is byte-identical "
                     "to one solved alone (%zu modes: omega2, shapes, M_w, "
                     "grid)", n);
    }
    st_bed_modes_free(a);
    st_bed_modes_free(b);
}

/* st_plate_basis_check_given: the callback's set, asked for once. */
typedef struct {
    const st_bed_modes *m;
    int calls;
} given_ctx;

static const st_bed_modes *given_set(void *ctx)
{
    given_ctx *g = ctx;
    g->calls++;
    return g->m;
}

static void test_check_given(void)
{
    st_case c;
    st_error e;
    st_case_reference(&c);
    c.slab.basis_order = 14; /* a failing check: every field is in play */
    st_bed_modes *m = NULL, *s = NULL;
    st_plate_check a, b;
    if (!st_test_true(st_bed_modes_for_case(&c, 0, &m, &e) == ST_OK &&
                      st_plate_basis_check(&c, ST_PLATE_BASIS_TOL, &a,
                                           &e) == ST_OK,
                      "p = 14: free-free set and basis check (%s)",
                      m ? "ok" : e.msg)) {
        st_bed_modes_free(m);
        return;
    }
    given_ctx g = {m, 0};
    int rc = st_plate_basis_check_given(&c, ST_PLATE_BASIS_TOL, given_set, &g,
                                        &b, &e);
    st_test_true(rc == ST_OK && g.calls == 1 && a.p == b.p && a.q == b.q &&
                 a.n_modes == b.n_modes && a.max_diff == b.max_diff &&
                 a.f_worst == b.f_worst && a.resolved_hz == b.resolved_hz,
                 "check with p's frequencies from the given set (%zu modes, "
                 "set asked %d time) = the check's own, bit for bit: max "
                 "difference %.6g (%.6g) at %.1f Hz, resolved to %.1f Hz",
                 b.n_modes, g.calls, b.max_diff, a.max_diff, b.f_worst,
                 b.resolved_hz);
    g = (given_ctx){NULL, 0};
    rc = st_plate_basis_check_given(&c, ST_PLATE_BASIS_TOL, given_set, &g, &b,
                                    &e);
    st_test_true(rc == ST_OK && g.calls == 1 && a.max_diff == b.max_diff &&
                 a.resolved_hz == b.resolved_hz,
                 "no set given (NULL): p solved, the same check");
    /* what the NULL set's solve parked for a bed build nobody runs */
    st_plate_ritz_free(st_plate_memo_take(&c, 0.0,
                                          pow(2.0 * M_PI * c.slab.f_max, 2.0)));
    if (st_bed_support(m, c.isolating_layer.k, c.isolating_layer.loss_factor,
                       1000.0, 0.0, &s, &e) == ST_OK) {
        g = (given_ctx){s, 0};
        rc = st_plate_basis_check_given(&c, ST_PLATE_BASIS_TOL, given_set, &g,
                                        &b, &e);
        st_test_true(rc == ST_EINVAL, "a supported set refused: %s",
                     rc ? e.msg : "accepted");
    }
    st_bed_modes_free(s);
    st_bed_modes_free(m);
}

static void test_errors(void)
{
    st_case c;
    st_error e;
    st_bed_modes *m = NULL;
    st_case_reference(&c);
    c.slab.basis_order = 1;
    st_test_true(st_bed_plate_free_modes(&c, &m, &e) == ST_EINVAL && !m,
                 "basis order 1 refused: %s", e.msg);
    st_case_reference(&c);
    c.rail.centre_distance = 3.0;
    st_test_true(st_bed_plate_free_modes(&c, &m, &e) == ST_EINVAL && !m,
                 "rails outside the slab refused: %s", e.msg);
}

int main(void)
{
    gsl_set_error_handler_off();
    test_leissa();
    test_cylindrical();
    test_orthonormal();
    test_solvers();
    test_reference();
    test_check_memo();
    test_check_given();
    test_errors();
    return st_test_summary();
}
