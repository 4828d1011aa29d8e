/* tests/test_foundation.c — the baseplate on its foundation under the
 * isolating layer (src/bed/foundation.c, bed_support.c; docs/TRACK_BED.md).
 *
 * References, independent of the code under test:
 *  (a) the limit k_f → ∞ is the model without a foundation (the baseplate
 *      is then the rigid ground): bed modes and the rail receptance of the
 *      periodic track, with the error shrinking as k_g/k_f;
 *  (b) the bounce of a rigid slab on the layer on a rigid baseplate on the
 *      foundation is a two-mass system: slab m_s = μ_s L W_s, layer
 *      K_g = k_g L W_s, baseplate m_b = μ_b L W_b, foundation K_f = k_f L W_b,
 *          (K_g − ω² m_s)(K_g + K_f − ω² m_b) − K_g² = 0,
 *      whose two roots are exact model frequencies (bounce is orthogonal to
 *      every other mode of either body through mass orthogonality), for the
 *      plate and the beam, rigid baseplate and elastic baseplate of the
 *      slab's width; the baseplate's share of the modes (base_shape) is the
 *      two-mass eigenvector;
 *  (c) bad [foundation] input: file:line errors. */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_sf_legendre.h>
#include <lapacke.h>

#include "../src/bed/bed_impl.h"
#include "st_test.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* The damping-mat case (25 MPa/m) with a smaller plate basis: the
 * identities here hold for any basis. */
static void mat_case(st_case *c, int model)
{
    st_case_reference(c);
    c->isolating_layer.k = 25e6;
    c->slab.model = model;
    c->slab.basis_order = 14;
}

static double mu_of(const st_layer *a, const st_layer *b)
{
    return a->density * a->height + (b ? b->density * b->height : 0.0);
}

/* The two roots (Hz) of the two-mass bounce system. */
static void two_mass(const st_case *c, double *f1, double *f2)
{
    double L = c->slab.length, Ws = c->slab.slab.width;
    double Wb = c->slab.baseplate.width;
    double ms = mu_of(&c->slab.slab, &c->slab.filling) * L * Ws;
    double mb = mu_of(&c->slab.baseplate, NULL) * L * Wb;
    double Kg = c->isolating_layer.k * L * Ws, Kf = c->foundation.stiffness * L * Wb;
    /* ms mb λ² − (ms (Kg + Kf) + mb Kg) λ + Kg Kf = 0, λ = ω² */
    double a = ms * mb, b = -(ms * (Kg + Kf) + mb * Kg), cc = Kg * Kf;
    double disc = sqrt(b * b - 4.0 * a * cc);
    double l2 = (-b + disc) / (2.0 * a), l1 = cc / (a * l2);
    *f1 = sqrt(l1) / (2.0 * M_PI);
    *f2 = sqrt(l2) / (2.0 * M_PI);
}

static int find_label(const st_bed_modes *m, const char *label)
{
    for (size_t i = 0; i < m->n_modes; i++)
        if (!strcmp(m->label[i], label))
            return (int)i;
    return -1;
}

static double hz(const st_bed_modes *m, int i)
{
    return i < 0 ? NAN : sqrt(m->omega2[i]) / (2.0 * M_PI);
}

/* (b) the two-mass bounce; also the baseplate's share of the mode. */
static void test_two_mass(int model, int baseplate, double Wb)
{
    st_case c;
    mat_case(&c, model);
    c.foundation.stiffness = 100e6;
    c.foundation.baseplate = baseplate;
    c.slab.baseplate.width = Wb;
    const char *what = model == ST_BED_PLATE ? "plate" : "beam";
    const char *bp = baseplate == ST_BASEPLATE_RIGID ? "rigid" : "elastic";
    st_error e;
    st_bed_modes *m = NULL;
    double bxy[2] = {1.3, 0.4};
    if (st_case_validate(&c, &e) ||
        st_bed_modes_at_baseplate(&c, NULL, 0, bxy, 1, &m, &e)) {
        st_test_true(0, "%s, %s baseplate: modes (%s)", what, bp, e.msg);
        return;
    }
    double f1, f2;
    two_mass(&c, &f1, &f2);
    int i1 = find_label(m, "bounce"), i2 = find_label(m, "baseplate-bounce");
    st_test_rel(hz(m, i1), f1, 1e-9, "%s, %s baseplate %.2f m wide, 100 MPa/m: "
                "slab bounce (Hz) = lower two-mass root", what, bp, Wb);
    st_test_rel(hz(m, i2), f2, 1e-9, "%s, %s baseplate %.2f m wide: baseplate "
                "bounce (Hz) = upper two-mass root", what, bp, Wb);
    /* eigenvector: baseplate / slab amplitude = K_g / (K_g + K_f − ω² m_b) */
    double L = c.slab.length, Ws = c.slab.slab.width;
    double mb = mu_of(&c.slab.baseplate, NULL) * L * Wb;
    double Kg = c.isolating_layer.k * L * Ws, Kf = c.foundation.stiffness * L * Wb;
    for (int r = 0; r < 2 && i1 >= 0 && i2 >= 0; r++) {
        int i = r ? i2 : i1;
        double w2 = m->omega2[i];
        double ratio = Kg / (Kg + Kf - w2 * mb);
        size_t k = m->n_base - 1; /* the point asked for */
        double wb = m->base_shape[k + (size_t)i * m->n_base];
        double ws = m->shape[(size_t)i * m->n_nodes];
        st_test_rel(wb / ws, ratio, 1e-7, "%s, %s: %s mode, baseplate w at "
                    "(1.3, 0.4) / slab w at a fastener = two-mass "
                    "eigenvector K_g/(K_g + K_f − ω² m_b)", what, bp,
                    r ? "baseplate-bounce" : "bounce");
    }
    /* the loss: η_g × layer energy + η_f × foundation energy of the
     * two-mass eigenvector (unit modal mass) */
    for (int r = 0; r < 2 && i1 >= 0 && i2 >= 0; r++) {
        int i = r ? i2 : i1;
        double w2 = m->omega2[i], ms = mu_of(&c.slab.slab, &c.slab.filling) * L * Ws;
        double ratio = Kg / (Kg + Kf - w2 * mb);
        double us = 1.0 / sqrt(ms + mb * ratio * ratio), ub = ratio * us;
        double loss = c.isolating_layer.loss_factor * Kg * (us - ub) * (us - ub) +
                      c.foundation.loss_factor * Kf * ub * ub;
        st_test_rel(m->eta_omega2[i], loss, 1e-7, "%s, %s: %s mode, hysteretic "
                    "share η ω² = η_g K_g (u_s − u_b)² + η_f K_f u_b² of the "
                    "two-mass mode", what, bp, r ? "baseplate-bounce" : "bounce");
    }
    st_bed_modes_free(m);
}

/* The two-mass bounce with complex stiffnesses solved directly, against
 * the modal sum with the diagonal hysteretic shares that the bed modes
 * carry (the model's approximation, exact for η_f = η_g): the largest
 * relative error of the slab's driving-point receptance over 5-200 Hz. */
static double two_mass_modal_error(double kg, double kf, double eg, double ef,
                                   double *of_peak)
{
    double L = 5.6, Ws = 2.5, Wb = 2.9;
    double ms = 749.5 * L * Ws, mb = 470.0 * L * Wb;
    double Kg = kg * L * Ws, Kf = kf * L * Wb;
    double a = ms * mb, b = -(ms * (Kg + Kf) + mb * Kg), cc = Kg * Kf;
    double lam[2];
    lam[1] = (-b + sqrt(b * b - 4.0 * a * cc)) / (2.0 * a);
    lam[0] = cc / (a * lam[1]);
    double us[2], eta[2];
    for (int r = 0; r < 2; r++) {
        double ratio = Kg / (Kg + Kf - lam[r] * mb);
        us[r] = 1.0 / sqrt(ms + mb * ratio * ratio);
        double ub = ratio * us[r];
        eta[r] = eg * Kg * (us[r] - ub) * (us[r] - ub) + ef * Kf * ub * ub;
    }
    double worst = 0.0, dmax = 0.0, hmax = 0.0;
    for (double f = 5.0; f <= 200.0; f += 0.05) {
        double w2 = pow(2.0 * M_PI * f, 2);
        double complex kgc = Kg * (1.0 + I * eg), kfc = Kf * (1.0 + I * ef);
        double complex d11 = kgc - w2 * ms, d22 = kgc + kfc - w2 * mb;
        double complex h = d22 / (d11 * d22 - kgc * kgc);
        double complex hm = 0.0;
        for (int r = 0; r < 2; r++)
            hm += us[r] * us[r] / (lam[r] + I * eta[r] - w2);
        worst = fmax(worst, cabs(hm - h) / cabs(h));
        dmax = fmax(dmax, cabs(hm - h));
        hmax = fmax(hmax, cabs(h));
    }
    *of_peak = dmax / hmax;
    return worst;
}

static void test_damping_note(void)
{
    double pk;
    double e1 = two_mass_modal_error(25e6, 40e6, 0.1, 0.1, &pk);
    st_test_le(e1, 1e-12, "two-mass, η_f = η_g = 0.1: the modal sum with "
               "diagonal hysteretic shares is exact (max relative error)");
    const double ef[3] = {0.02, 0.05, 0.3};
    for (int i = 0; i < 3; i++) {
        double e = two_mass_modal_error(25e6, 40e6, 0.1, ef[i], &pk);
        st_test_note("two-mass, k_g 25, k_f 40 MPa/m, η_g 0.1, η_f %.2f: "
                     "diagonal hysteretic shares, slab receptance 5-200 Hz: "
                     "max relative error %.3g, max error / peak %.3g", ef[i],
                     e, pk);
    }
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Thin (Euler: h/L = 5e-6, shear and rotary inertia below 1e-7) beams of one width: slab and baseplate share their
 * free–free shapes X_n, so each shape gives a two-mass system per area,
 *     (μ_s ω_s,n² + k_g − μ_s ω²)(μ_b ω_b,n² + k_g + k_f − μ_b ω²) = k_g²,
 * with ω_n = (β_n L)² √(EI/ρA) / L², β_n L the roots of cos βL cosh βL = 1
 * (0 for bounce and pitch).  The flexible modes test the cross integrals
 * C_sb of the elastic baseplate. */
static void test_euler_pairs(void)
{
    /* bounce, pitch, then the flexible roots; from the 6th on
     * (2n + 1)π/2 to 1e-9 */
    enum { NB = 24, NCMP = 36 };
    double beta_l[NB] = {0.0, 0.0, 4.7300407449, 7.8532046241,
                         10.9956078380, 14.1371654913, 17.2787596574};
    for (int n = 7; n < NB; n++)
        beta_l[n] = (2.0 * (n - 1) + 1.0) * M_PI / 2.0;
    st_case c;
    mat_case(&c, ST_BED_BEAM);
    double h = 3e-5, rho = 2400.0, E = 40e9, L = c.slab.length;
    st_layer thin = {rho, E, 0.2, 0.5 * h, 2.5};
    c.slab.slab = thin;
    c.slab.filling = thin;
    c.slab.baseplate = (st_layer){rho, E, 0.2, 2.0 * h, 2.5};
    c.slab.f_max = 20.0;
    c.isolating_layer.k = 0.05; /* layer and bending frequencies alike */
    c.foundation.stiffness = 0.1;
    double ms = rho * h, mb = 2.0 * ms, kg = c.isolating_layer.k,
           kf = c.foundation.stiffness;
    double roots[2 * NB];
    for (int n = 0; n < NB; n++) {
        double ws2 = pow(beta_l[n] / L, 4) * E * h * h / (12.0 * rho);
        double wb2 = 4.0 * ws2; /* twice as thick */
        double a = ms * mb, b = -(ms * (wb2 * mb + kg + kf) + mb * (ws2 * ms + kg));
        double cc = (ms * ws2 + kg) * (mb * wb2 + kg + kf) - kg * kg;
        double d = sqrt(b * b - 4.0 * a * cc), l2 = (-b + d) / (2.0 * a);
        roots[2 * n] = sqrt(cc / (a * l2)) / (2.0 * M_PI);
        roots[2 * n + 1] = sqrt(l2) / (2.0 * M_PI);
    }
    qsort(roots, 2 * NB, sizeof roots[0], cmp_double);
    st_error e;
    st_bed_modes *m = NULL;
    if (st_bed_modes_for_case(&c, 1, &m, &e)) {
        st_test_true(0, "Euler pairs: modes (%s)", e.msg);
        return;
    }
    double worst = 0.0;
    int n_base = 0;
    for (int i = 0; i < NCMP && (size_t)i < m->n_modes; i++) {
        worst = fmax(worst, fabs(hz(m, i) / roots[i] - 1.0));
        n_base += !strncmp(m->label[i], "baseplate-", 10);
    }
    st_test_true(m->n_modes >= NCMP, "Euler pairs: %zu coupled modes", m->n_modes);
    st_test_le(worst, 1e-7, "thin beams, elastic baseplate twice as thick: the "
               "%d lowest coupled frequencies (%.4g-%.4g Hz, %d of them "
               "baseplate modes) = the per-shape two-mass roots, max relative "
               "error", NCMP, roots[0], roots[NCMP - 1], n_base);
    st_bed_modes_free(m);
}

/* ∫ P_a(2y/Wa) P_b(2y/Wb) dy over |y| <= Ws/2, by adaptive quadrature. */
typedef struct {
    int a, b;
    double wa, wb;
} yprod;

static double yprod_f(double y, void *p)
{
    const yprod *q = p;
    return gsl_sf_legendre_Pl(q->a, 2.0 * y / q->wa) *
           gsl_sf_legendre_Pl(q->b, 2.0 * y / q->wb);
}

static double y_integral(int a, int b, double wa, double wb, double ws,
                         gsl_integration_workspace *w)
{
    yprod q = {a, b, wa, wb};
    gsl_function fn = {yprod_f, &q};
    double r = 0.0, e;
    int st = gsl_integration_qag(&fn, -0.5 * ws, 0.5 * ws, 1e-12, 0.0, 200,
                                 GSL_INTEG_GAUSS61, w, &r, &e);
    return st ? NAN : r;
}

/* The direct reference: slab and baseplate Ritz bases whole (order p),
 * the layer and the foundation in the stiffness of one generalised
 * eigenproblem, the cross integrals of the two bases by adaptive
 * quadrature (their y variables differ: 2y/W_s, 2y/W_b); against the
 * coupled modal problem with every free mode of both bases retained, which
 * must equal it to rounding. */
static void test_direct_ritz(void)
{
    st_case c, cb;
    mat_case(&c, ST_BED_PLATE);
    c.slab.basis_order = 6;
    c.slab.f_max = 1e7; /* every mode of the basis */
    c.foundation.stiffness = 100e6;
    st_bed_baseplate_case(&c, &cb);
    int p = c.slab.basis_order;
    size_t q = (size_t)p + 1, n1 = st_plate_ritz_size(p), n = 2 * n1;
    double kg = c.isolating_layer.k, kf = c.foundation.stiffness;
    double L = c.slab.length, Ws = c.slab.slab.width, Wb = c.slab.baseplate.width;
    double *K = calloc(n * n, sizeof *K), *M = calloc(n * n, sizeof *M);
    double *Ks = malloc(n1 * n1 * sizeof *Ks), *Ms = malloc(n1 * n1 * sizeof *Ms);
    double *Kb = malloc(n1 * n1 * sizeof *Kb), *Mb = malloc(n1 * n1 * sizeof *Mb);
    double *ev = malloc(n * sizeof *ev);
    gsl_integration_workspace *w = gsl_integration_workspace_alloc(200);
    st_error e;
    st_bed_modes *m = NULL;
    int rc = !K || !M || !Ks || !Ms || !Kb || !Mb || !ev || !w ||
             st_plate_ritz_matrices(&c, kg, Ks, Ms, NULL, &e) ||
             st_plate_ritz_matrices(&cb, kf, Kb, Mb, NULL, &e);
    if (!rc) {
        for (size_t j = 0; j < n1; j++)
            for (size_t i = 0; i < n1; i++) {
                K[i + j * n] = Ks[i + j * n1];
                M[i + j * n] = Ms[i + j * n1];
                K[(n1 + i) + (n1 + j) * n] = Kb[i + j * n1];
                M[(n1 + i) + (n1 + j) * n] = Mb[i + j * n1];
            }
        /* w unknowns m q + k: P_m(ξ) P_k(η); the x integral is
         * L/(2m+1) δ_mm' (same length) */
        for (size_t ma = 0; ma < q; ma++)
            for (size_t ka = 0; ka < q; ka++)
                for (size_t kb = 0; kb < q; kb++) {
                    double x = L / (2.0 * (double)ma + 1.0);
                    double sb = x * y_integral((int)ka, (int)kb, Ws, Wb, Ws, w);
                    double bb = x * y_integral((int)ka, (int)kb, Wb, Wb, Ws, w);
                    size_t ia = ma * q + ka, ib = ma * q + kb;
                    K[ia + (n1 + ib) * n] -= kg * sb;
                    K[(n1 + ib) + ia * n] -= kg * sb;
                    K[(n1 + ia) + (n1 + ib) * n] += kg * bb;
                }
        rc = LAPACKE_dsygvd(LAPACK_COL_MAJOR, 1, 'N', 'U', (lapack_int)n, K,
                            (lapack_int)n, M, (lapack_int)n, ev) != 0;
    }
    if (!rc)
        rc = st_bed_modes_for_case(&c, 1, &m, &e);
    st_test_true(!rc && m && m->n_modes == n, "direct Ritz reference (%zu "
                 "unknowns) and the coupled set (%zu modes): %s", n,
                 m ? m->n_modes : 0, rc ? e.msg : "ok");
    if (!rc && m && m->n_modes == n) {
        double worst = 0.0;
        for (int i = 0; i < 20; i++)
            worst = fmax(worst, fabs(sqrt(m->omega2[i] / ev[i]) - 1.0));
        st_test_le(worst, 1e-9, "plate p = 6, elastic baseplate 2.9 m on a "
                   "2.5 m slab, 100 MPa/m, every mode kept: the 20 lowest "
                   "coupled frequencies (%.5g-%.5g Hz) = the direct Ritz "
                   "solve, max relative error", sqrt(ev[0]) / (2 * M_PI),
                   sqrt(ev[19]) / (2 * M_PI));
    }
    st_bed_modes_free(m);
    gsl_integration_workspace_free(w);
    free(K);
    free(M);
    free(Ks);
    free(Ms);
    free(Kb);
    free(Mb);
    free(ev);
}

/* Relative difference of two receptance sets. */
static double rec_diff(const st_case *a, const st_case *b, const double *f,
                       size_t nf)
{
    st_error e;
    st_track *ta = NULL, *tb = NULL;
    st_point pts[2] = {{2.8, 0}, {3.115, 0}};
    double worst = INFINITY;
    if (st_track_alloc(a, &ta, &e) || st_track_alloc(b, &tb, &e)) {
        st_test_note("track: %s", e.msg);
        goto done;
    }
    st_rec_ws *wa = st_rec_ws_alloc(ta, 2), *wb = st_rec_ws_alloc(tb, 2);
    worst = 0.0;
    for (size_t i = 0; i < nf && wa && wb; i++) {
        double complex ra[4], rb[4];
        if (st_receptance_eval(ta, f[i], ST_LOAD_SYMMETRIC, pts, 2, pts, 2, wa,
                               ra, &e) ||
            st_receptance_eval(tb, f[i], ST_LOAD_SYMMETRIC, pts, 2, pts, 2, wb,
                               rb, &e)) {
            worst = INFINITY;
            break;
        }
        for (int k = 0; k < 4; k++)
            worst = fmax(worst, cabs(ra[k] - rb[k]) / cabs(rb[k]));
    }
    st_rec_ws_free(wa);
    st_rec_ws_free(wb);
done:
    st_track_free(ta);
    st_track_free(tb);
    return worst;
}

/* (a) a very stiff foundation is the rigid ground. */
static void test_stiff_limit(int model)
{
    st_case c0, c;
    mat_case(&c0, model);
    const char *what = model == ST_BED_PLATE ? "plate" : "beam";
    const double f[] = {5.0, 20.0, 29.0, 45.0, 80.0, 150.0, 400.0, 1000.0,
                        1800.0};
    size_t nf = sizeof f / sizeof f[0];
    double err[2];
    const double kf[2] = {1e12, 1e14};
    for (int r = 0; r < 2; r++) {
        c = c0;
        c.foundation.stiffness = kf[r];
        err[r] = rec_diff(&c, &c0, f, nf);
        st_test_note("%s: k_f = %g Pa/m: max relative receptance difference "
                     "from the rigid ground, 5-1800 Hz, %.3g (k_g/k_f = %.3g)",
                     what, kf[r], err[r], c.isolating_layer.k / kf[r]);
    }
    st_test_le(err[1], 1e-6, "%s: k_f = 1e14 Pa/m: receptance (fastener and "
               "mid-span, 9 frequencies) = the rigid-ground model, max "
               "relative difference", what);
    st_test_true(err[0] > 30.0 * err[1], "%s: the difference falls as k_g/k_f "
                 "(%.3g at 1e12, %.3g at 1e14 Pa/m)", what, err[0], err[1]);
    /* the slab's modes: those of today's model, baseplate modes above */
    st_error e;
    st_bed_modes *m0 = NULL, *m = NULL;
    if (!st_bed_modes_for_case(&c0, 1, &m0, &e) &&
        !st_bed_modes_for_case(&c, 1, &m, &e)) {
        double worst = 0.0;
        for (size_t i = 0; i < m0->n_modes && i < m->n_modes; i++)
            worst = fmax(worst, fabs(sqrt(m->omega2[i] / m0->omega2[i]) - 1.0) *
                                    (m0->omega2[i] > 0));
        /* the bounce moves by ½ K_g/K_f = 1.1e-7: bound by k_g/k_f */
        st_test_le(worst, c.isolating_layer.k / c.foundation.stiffness,
                   "%s: k_f = 1e14 Pa/m: the %zu lowest frequencies = the "
                   "rigid-ground model's, max relative difference (limit "
                   "k_g/k_f)", what, m0->n_modes);
        st_test_true(m->n_modes > m0->n_modes &&
                         m->n_base > 0 && !m0->n_base,
                     "%s: the coupled set adds %zu baseplate modes and %zu "
                     "baseplate points", what, m->n_modes - m0->n_modes,
                     m->n_base);
    } else {
        st_test_true(0, "%s: modes (%s)", what, e.msg);
    }
    st_bed_modes_free(m0);
    st_bed_modes_free(m);
}

/* A free–free set carries the baseplate: re-supported (as the study and
 * the sweeps do) it gives the case's coupled modes; a copy keeps it. */
static void test_resupport(void)
{
    st_case c;
    mat_case(&c, ST_BED_PLATE);
    c.foundation.stiffness = 100e6;
    st_error e;
    st_bed_modes *f = NULL, *g = NULL, *s1 = NULL, *s2 = NULL;
    st_section sec;
    int rc = st_bed_modes_for_case(&c, 0, &f, &e) ||
             !(g = st_bed_modes_copy(f)) ||
             st_section_eval(&c.slab, &sec, &e) ||
             st_bed_support(g, c.isolating_layer.k, c.isolating_layer.loss_factor,
                            sec.mu, c.slab.damping_ratio, &s1, &e) ||
             st_bed_modes_for_case(&c, 1, &s2, &e);
    st_test_true(!rc, "free set, copy, re-support (%s)", rc ? e.msg : "ok");
    if (!rc) {
        double d = 0.0;
        for (size_t i = 0; i < s1->n_modes; i++)
            d = fmax(d, fabs(s1->omega2[i] - s2->omega2[i]) /
                            fmax(s2->omega2[i], 1.0));
        st_test_true(s1->n_modes == s2->n_modes && s1->n_base == s2->n_base,
                     "re-supported copy: %zu modes, %zu baseplate points",
                     s1->n_modes, s1->n_base);
        st_test_le(d, 1e-12, "re-supported copy of the free set = the case's "
                   "supported modes, max relative ω² difference");
    }
    st_bed_modes_free(f);
    st_bed_modes_free(g);
    st_bed_modes_free(s1);
    st_bed_modes_free(s2);
}

/* Baseplate points: refused off the baseplate and without a foundation. */
static void test_points(void)
{
    st_case c;
    mat_case(&c, ST_BED_PLATE);
    char why[256];
    st_test_true(st_bed_baseplate_point_check(&c, 1.0, 0.0, why, sizeof why) ==
                     ST_EINVAL && strstr(why, "no [foundation]"),
                 "no foundation: baseplate point refused (%s)", why);
    c.foundation.stiffness = 100e6;
    st_test_true(st_bed_baseplate_point_check(&c, 1.0, 1.4, why, sizeof why) ==
                     ST_OK,
                 "y = 1.4 m is on the 2.9 m baseplate (off the 2.5 m slab)");
    st_test_true(st_bed_baseplate_point_check(&c, 1.0, 1.5, why, sizeof why) ==
                     ST_EINVAL && strstr(why, "outside the baseplate"),
                 "y = 1.5 m refused (%s)", why);
    st_error e;
    st_bed_modes *m = NULL;
    double bad[2] = {6.0, 0.0};
    int rc = st_bed_modes_at_baseplate(&c, NULL, 0, bad, 1, &m, &e);
    st_test_true(rc == ST_EINVAL && !m && strstr(e.msg, "baseplate point 1"),
                 "st_bed_modes_at_baseplate refuses x = 6 m: %s", e.msg);
}

/* ------------------------------------------------------------ (c) input */

static char dir[64];

/* The damping-mat case with extra appended, loaded with the override set
 * (or none); the message must start with pre (line > 0: the line of the
 * appended text, counted from 1; 0: pre is given whole) and name needle. */
static const char *base_case = "cases/crts3_damping.ini";

static void bad_case(const char *what, const char *extra, const char *set,
                     int code, int line, const char *pre_given,
                     const char *needle)
{
    char path[128], base[65536];
    snprintf(path, sizeof path, "%s/f.ini", dir);
    FILE *in = fopen(base_case, "r");
    size_t n = in ? fread(base, 1, sizeof base - 1, in) : 0;
    if (in)
        fclose(in);
    base[n] = '\0';
    int lines = 0;
    for (size_t i = 0; i < n; i++)
        lines += base[i] == '\n';
    FILE *fp = fopen(path, "w");
    if (!fp || !n) {
        st_test_true(0, "%s: cannot write the case", what);
        if (fp)
            fclose(fp);
        return;
    }
    fputs(base, fp);
    fputs(extra, fp);
    fclose(fp);
    st_case c;
    st_error e;
    const char *sets[1] = {set};
    int rc = st_case_load(path, sets, set ? 1 : 0, &c, &e);
    char pre[256];
    if (line > 0)
        snprintf(pre, sizeof pre, "%s:%d: ", path, lines + line);
    else
        snprintf(pre, sizeof pre, "%s", pre_given);
    st_test_true(rc == code && !strncmp(e.msg, pre, strlen(pre)) &&
                     strstr(e.msg, needle),
                 "%s: code %d (expected %d), message \"%s\" starts with "
                 "\"%s\" and names \"%s\"", what, rc, code, rc ? e.msg : "",
                 pre, needle);
}

static void test_input(void)
{
    snprintf(dir, sizeof dir, "/tmp/st_test_found_XXXXXX");
    if (!mkdtemp(dir)) {
        st_test_true(0, "temporary folder");
        return;
    }
    const char *ok = "[foundation]\nstiffness = 100 MPa/m\n";
    bad_case("header without stiffness", "[foundation]\nloss_factor = 0.1\n",
             NULL, ST_EINVAL, 1, NULL, "missing key [foundation] stiffness");
    bad_case("negative stiffness", "[foundation]\nstiffness = -5 MPa/m\n",
             NULL, ST_EINVAL, 2, NULL, "key foundation.stiffness");
    bad_case("stiffness in N/m (not per area)",
             "[foundation]\nstiffness = 100 MN/m\n", NULL, ST_EPARSE, 2, NULL,
             "foundation.stiffness");
    bad_case("loss factor 2", "[foundation]\nstiffness = 100 MPa/m\n"
             "loss_factor = 2\n", NULL, ST_EINVAL, 3, NULL,
             "key foundation.loss_factor");
    bad_case("unknown baseplate model", "[foundation]\nstiffness = 100 MPa/m\n"
             "baseplate = wobbly\n", NULL, ST_EPARSE, 3, NULL,
             "not one of elastic, rigid");
    bad_case("unknown key", "[foundation]\nstiffness = 100 MPa/m\nk = 3\n",
             NULL, ST_EPARSE, 3, NULL, "unknown key 'k' in section [foundation]");
    bad_case("duplicated stiffness", "[foundation]\nstiffness = 100 MPa/m\n"
             "stiffness = 50 MPa/m\n", NULL, ST_EPARSE, 3, NULL,
             "duplicated key [foundation] stiffness");
    bad_case("a foundation under the rigid bed", ok, "slab.model=rigid",
             ST_EINVAL, 0, "--set slab.model=rigid: ", "plate or beam");
    bad_case("a foundation under a modes file",
             "[slab]\nmodes_file = modes.csv\n[foundation]\n"
             "stiffness = 100 MPa/m\n", "slab.model=file", ST_EINVAL, 0,
             "--set slab.model=file: ", "plate or beam");
    bad_case("baseplate narrower than the slab", ok,
             "slab.baseplate_width=2 m", ST_EINVAL, 0,
             "--set slab.baseplate_width=2 m: ", "narrower than slab.slab_width");
    bad_case("no baseplate height", ok, "slab.baseplate_height=0", ST_EINVAL,
             0, "--set slab.baseplate_height=0: ", "baseplate_height");
    bad_case("foundation stiffness set to text", "", "foundation.stiffness=soft",
             ST_EPARSE, 0, "--set foundation.stiffness=soft: ",
             "foundation.stiffness");
    /* the stiffness line is the place when the file's keys conflict */
    base_case = "cases/rigid_support.ini";
    bad_case("a foundation in the rigid-support case", ok, NULL, ST_EINVAL, 2,
             NULL, "rigid ground");
    base_case = "cases/crts3_damping.ini";
    char path[128];
    snprintf(path, sizeof path, "%s/f.ini", dir);
    unlink(path);
    rmdir(dir);
}

int main(void)
{
    gsl_set_error_handler_off();
    test_two_mass(ST_BED_PLATE, ST_BASEPLATE_RIGID, 2.9);
    test_two_mass(ST_BED_PLATE, ST_BASEPLATE_ELASTIC, 2.5);
    test_two_mass(ST_BED_BEAM, ST_BASEPLATE_RIGID, 2.9);
    test_two_mass(ST_BED_BEAM, ST_BASEPLATE_ELASTIC, 2.5);
    test_direct_ritz();
    test_euler_pairs();
    test_damping_note();
    test_stiff_limit(ST_BED_PLATE);
    test_stiff_limit(ST_BED_BEAM);
    test_resupport();
    test_points();
    test_input();
    return st_test_summary();
}
