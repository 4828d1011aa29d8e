/* tests/test_beam.c — the exact free–free Timoshenko beam track bed.
 *
 * (a) Euler limit: the roots β_n L of cos βL cosh βL = 1 (published table
 *     and the closed form solved here);
 * (b) a second method: quadratic Timoshenko finite elements (consistent
 *     mass, reduced shear integration), LAPACKE_dsygvd, on the reference
 *     slab beam, converging to the exact roots;
 * (c) orthonormality and the Rayleigh quotient of the analytic shapes by
 *     adaptive quadrature (not the code's Gauss–Legendre rule), and the
 *     sampling of st_bed_beam_free_modes (nodes, grid, M_w);
 * (d) the supported modes of st_bed_support from the free–free basis
 *     against the exact roots of the beam on the Winkler foundation. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <complex.h>
#include <lapacke.h>

#include <gsl/gsl_deriv.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_roots.h>

#include "../src/bed/bed_impl.h"
#include "euler_beam.h"
#include "st_test.h"

static st_case beam_case(void)
{
    st_case c;
    st_case_reference(&c);
    c.slab.model = ST_BED_BEAM;
    return c;
}

/* ------------------------------------------------------ (a) Euler limit */

static const double euler_published[5] = {4.7300408, 7.8532046, 10.9956078,
                                          14.1371655, 17.2787597};

static void test_euler_internal(void)
{
    /* Shear and rotary inertia negligible: EI/(κGA L²) = ρI/(ρA L²) =
     * 1e-14. */
    st_beam b = {.ei = 2.385, .kga = 2.385e14, .rho_a = 1.7, .rho_i = 1.7e-14,
                 .length = 1.0, .k_found = 0.0};
    double scale = sqrt(b.ei / b.rho_a) / (b.length * b.length);
    double *om, eps = 0.0;
    int *fam;
    size_t n;
    st_error err;
    int rc = st_beam_roots(&b, 18.5 * 18.5 * scale, &om, &fam, &n, &err);
    st_test_true(rc == ST_OK && n == 5, "Euler limit: 5 roots below βL = 18.5 "
                 "(got %zu)", n);
    for (size_t i = 0; i < n && i < 5; i++) {
        double bl = sqrt(om[i] / scale);
        st_test_rel(bl, euler_published[i], 1e-6,
                    "Euler limit beta_%zu L vs published root", i + 1);
        st_test_rel(bl, st_euler_root(euler_published[i]), 1e-9,
                    "Euler limit beta_%zu L vs cos(bL)cosh(bL)=1 solved here",
                    i + 1);
        st_test_true(fam[i] == (i % 2 ? ST_BEAM_ODD : ST_BEAM_EVEN),
                     "Euler limit mode %zu symmetry alternates", i + 1);
        eps = fmax(eps, fabs(bl / st_euler_root(euler_published[i]) - 1.0));
    }
    st_test_note("Euler limit: max relative error of beta_n L = %.2e", eps);
    free(om);
    free(fam);
}

/* Through the public path: a 5.6 m beam of two 0.15 mm layers. */
static void test_euler_public(void)
{
    st_case c = beam_case();
    c.slab.slab.height = 1.5e-4;
    c.slab.filling.height = 1.5e-4;
    c.slab.f_max = 1.0;
    st_section s;
    st_error err;
    st_section_eval(&c.slab, &s, &err);
    double L = c.slab.length;
    double scale = sqrt(s.bending_ei / s.mu) / (L * L);
    c.slab.f_max = 18.5 * 18.5 * scale / (2.0 * M_PI);
    st_bed_modes *m = NULL;
    int rc = st_bed_beam_free_modes(&c, &m, &err);
    st_test_true(rc == ST_OK && m && m->n_modes == 7,
                 "thin slab: st_bed_beam_free_modes gives 2 rigid + 5 flexible");
    if (rc || !m)
        return;
    st_test_abs(m->omega2[0] + m->omega2[1], 0.0, 0.0, "rigid modes at 0");
    for (size_t i = 0; i < 5; i++) {
        double bl = sqrt(sqrt(m->omega2[i + 2]) / scale);
        st_test_rel(bl, euler_published[i], 1e-6,
                    "thin slab (h/L = 5e-5) beta_%zu L vs published", i + 1);
    }
    st_test_true(strcmp(m->label[0], "bounce") == 0 &&
                 strcmp(m->label[1], "pitch") == 0 &&
                 strcmp(m->label[2], "bending-2") == 0 &&
                 strcmp(m->label[6], "bending-6") == 0,
                 "labels bounce, pitch, bending-2 .. bending-6 (nodal lines, as the plate)");
    st_bed_modes_free(m);
}

/* ------------------------------------------- (b) finite-element check */

/* Free–free quadratic Timoshenko elements: natural frequencies (rad/s,
 * ascending) of n_el elements into om[2(2 n_el + 1)]. */
static int fe_beam(const st_beam *b, int n_el, double *om)
{
    int nn = 2 * n_el + 1, n = 2 * nn;
    double *K = calloc((size_t)n * n, sizeof *K);
    double *M = calloc((size_t)n * n, sizeof *M);
    gsl_integration_glfixed_table *g2 = gsl_integration_glfixed_table_alloc(2);
    gsl_integration_glfixed_table *g3 = gsl_integration_glfixed_table_alloc(3);
    double le = b->length / n_el, jac = 0.5 * le;
    for (int e = 0; e < n_el; e++) {
        int d0 = 2 * (2 * e); /* first DOF of the element */
        for (int rule = 0; rule < 2; rule++) {
            /* rule 0: 3 points, bending and mass; rule 1: 2 points, shear */
            const gsl_integration_glfixed_table *t = rule ? g2 : g3;
            for (size_t k = 0; k < t->n; k++) {
                double xi, wt;
                gsl_integration_glfixed_point(-1.0, 1.0, k, &xi, &wt, t);
                double N[3] = {0.5 * xi * (xi - 1.0), 1.0 - xi * xi,
                               0.5 * xi * (xi + 1.0)};
                double dN[3] = {(xi - 0.5) / jac, -2.0 * xi / jac,
                                (xi + 0.5) / jac};
                for (int i = 0; i < 3; i++)
                    for (int j = 0; j < 3; j++) {
                        int wi = d0 + 2 * i, pi = wi + 1;
                        int wj = d0 + 2 * j, pj = wj + 1;
                        double f = wt * jac;
                        if (rule == 0) {
                            K[pi + pj * n] += f * b->ei * dN[i] * dN[j];
                            M[wi + wj * n] += f * b->rho_a * N[i] * N[j];
                            M[pi + pj * n] += f * b->rho_i * N[i] * N[j];
                        } else { /* S (w' − ψ)(w' − ψ) */
                            double S = f * b->kga;
                            K[wi + wj * n] += S * dN[i] * dN[j];
                            K[wi + pj * n] -= S * dN[i] * N[j];
                            K[pi + wj * n] -= S * N[i] * dN[j];
                            K[pi + pj * n] += S * N[i] * N[j];
                        }
                    }
            }
        }
    }
    int info = LAPACKE_dsygvd(LAPACK_COL_MAJOR, 1, 'N', 'U', n, K, n, M, n, om);
    for (int i = 0; i < n; i++)
        om[i] = sqrt(fmax(om[i], 0.0));
    free(K);
    free(M);
    gsl_integration_glfixed_table_free(g2);
    gsl_integration_glfixed_table_free(g3);
    return info;
}

static void test_fe(void)
{
    st_case c = beam_case();
    st_beam b;
    st_error err;
    st_beam_from_case(&c, &b, &err);
    double wmax = 2.0 * M_PI * c.slab.f_max, *om;
    int *fam;
    size_t n;
    if (st_beam_roots(&b, wmax, &om, &fam, &n, &err)) {
        st_test_true(0, "reference beam roots: %s", err.msg);
        return;
    }
    st_test_note("reference slab beam: %zu flexible modes below %.0f Hz "
                 "(cut-off %.0f Hz)", n, c.slab.f_max,
                 sqrt(b.kga / b.rho_i) / (2.0 * M_PI));
    static const int mesh[] = {10, 20, 40, 80};
    enum { NMESH = sizeof mesh / sizeof mesh[0] };
    double err_mesh[NMESH] = {0};
    double *fe[NMESH];
    for (int k = 0; k < NMESH; k++) {
        fe[k] = malloc(sizeof(double) * 2 * (2 * mesh[k] + 1));
        int info = fe_beam(&b, mesh[k], fe[k]);
        st_test_true(info == 0, "FE %d elements: dsygvd info = %d", mesh[k], info);
        for (size_t i = 0; i < n; i++)
            err_mesh[k] = fmax(err_mesh[k], fabs(fe[k][i + 2] / om[i] - 1.0));
    }
    st_test_note("mode  exact Hz    FE 10 el     FE 20 el     FE 40 el     FE 80 el");
    for (size_t i = 0; i < n; i++)
        st_test_note("%4zu %10.4f  %+.3e   %+.3e   %+.3e   %+.3e", i + 1,
                     om[i] / (2 * M_PI), fe[0][i + 2] / om[i] - 1.0,
                     fe[1][i + 2] / om[i] - 1.0, fe[2][i + 2] / om[i] - 1.0,
                     fe[3][i + 2] / om[i] - 1.0);
    for (int k = 0; k < NMESH; k++)
        st_test_note("FE %2d elements: max relative error %.3e", mesh[k],
                     err_mesh[k]);
    st_test_le(fe[NMESH - 1][1] / om[0], 1e-6,
               "FE rigid modes: omega_2 / omega_first-flexible");
    for (size_t i = 0; i < n; i++)
        st_test_rel(om[i], fe[NMESH - 1][i + 2], 1e-3,
                    "exact root %zu (%.1f Hz) vs FE 80 elements", i + 1,
                    om[i] / (2 * M_PI));
    for (int k = 1; k < NMESH; k++)
        st_test_le(err_mesh[k], err_mesh[k - 1] / 8.0,
                   "FE error falls >= 8x from %d to %d elements", mesh[k - 1],
                   mesh[k]);
    for (int k = 0; k < NMESH; k++)
        free(fe[k]);
    free(om);
    free(fam);
}

/* Second spectrum: a short, deep beam whose cut-off lies inside the band. */
static void test_fe_second_spectrum(void)
{
    st_beam b = {.ei = 2.385e8, .kga = 1.1e10, .rho_a = 1874.0, .rho_i = 15.0,
                 .length = 1.3, .k_found = 0.0};
    double wc = sqrt(b.kga / b.rho_i), *om;
    int *fam;
    size_t n;
    st_error err;
    if (st_beam_roots(&b, 2.5 * wc, &om, &fam, &n, &err)) {
        st_test_true(0, "deep beam roots: %s", err.msg);
        return;
    }
    double *fe = malloc(sizeof(double) * 2 * (2 * 160 + 1));
    fe_beam(&b, 160, fe);
    size_t above = 0;
    double e = 0.0;
    for (size_t i = 0; i < n; i++) {
        above += om[i] > wc;
        e = fmax(e, fabs(fe[i + 2] / om[i] - 1.0));
    }
    st_test_true(above >= 2, "deep beam: %zu of %zu roots above the cut-off "
                 "%.0f Hz", above, n, wc / (2 * M_PI));
    st_test_le(e, 1e-4, "deep beam up to 2.5 x cut-off: max relative "
               "deviation exact vs FE 160 elements (%zu modes, no root missed)",
               n);
    st_test_true(fe[n + 2] > 2.5 * wc && fe[n + 1] <= 2.5 * wc * (1 + 1e-4),
                 "deep beam: FE has no extra mode below 2.5 x cut-off");
    free(fe);
    free(om);
    free(fam);
}

/* ------------------------------------------- (c) shapes, orthonormality */

typedef struct {
    const st_beam *b;
    const st_beam_mode *mi, *mj;
    int what; /* 0: ρA w_i w_j + ρI ψ_i ψ_j, 1: ρA w_i w_j, 2: strain energy */
} quad_ctx;

static double eval_w(double x, void *p)
{
    const quad_ctx *q = p;
    double w, psi;
    st_beam_mode_eval(q->b, q->mi, x, &w, &psi);
    return w;
}

static double eval_psi(double x, void *p)
{
    const quad_ctx *q = p;
    double w, psi;
    st_beam_mode_eval(q->b, q->mi, x, &w, &psi);
    return psi;
}

static double integrand(double x, void *p)
{
    const quad_ctx *q = p;
    double wi, pi, wj, pj;
    st_beam_mode_eval(q->b, q->mi, x, &wi, &pi);
    st_beam_mode_eval(q->b, q->mj, x, &wj, &pj);
    if (q->what == 0)
        return q->b->rho_a * wi * wj + q->b->rho_i * pi * pj;
    if (q->what == 1)
        return q->b->rho_a * wi * wj;
    /* EI ψ'² + κGA (w' − ψ)², derivatives by gsl_deriv_central */
    double h = 2e-4 * q->b->length, dw, dp, e;
    gsl_function Fw = {eval_w, p}, Fp = {eval_psi, p};
    gsl_deriv_central(&Fw, x, h, &dw, &e);
    gsl_deriv_central(&Fp, x, h, &dp, &e);
    return q->b->ei * dp * dp + q->b->kga * (dw - pi) * (dw - pi);
}

static double quad(quad_ctx *q, gsl_integration_workspace *ws)
{
    gsl_function F = {integrand, q};
    double r, e;
    gsl_integration_qag(&F, 0.0, q->b->length, 1e-13, 1e-11, 1000,
                        GSL_INTEG_GAUSS61, ws, &r, &e);
    return r;
}

static void test_shapes(void)
{
    st_case c = beam_case();
    st_beam b;
    st_beam_mode *bm;
    size_t n;
    st_error err;
    st_beam_from_case(&c, &b, &err);
    if (st_beam_modes(&b, 2.0 * M_PI * c.slab.f_max, &bm, &n, &err)) {
        st_test_true(0, "st_beam_modes: %s", err.msg);
        return;
    }
    gsl_integration_workspace *ws = gsl_integration_workspace_alloc(1000);
    double e_orth = 0.0, e_ray = 0.0;
    for (size_t i = 0; i < n; i++) {
        for (size_t j = 0; j <= i; j++) {
            quad_ctx q = {&b, &bm[i], &bm[j], 0};
            e_orth = fmax(e_orth, fabs(quad(&q, ws) - (i == j)));
        }
        quad_ctx q = {&b, &bm[i], &bm[i], 2};
        double u = quad(&q, ws), w2 = bm[i].omega * bm[i].omega;
        if (i >= 2)
            e_ray = fmax(e_ray, fabs(u / w2 - 1.0));
        else
            e_ray = fmax(e_ray, u / (bm[2].omega * bm[2].omega));
    }
    st_test_le(e_orth, 1e-9, "max |int rhoA wi wj + rhoI psi_i psi_j - "
               "delta_ij| over %zu modes (adaptive qag)", n);
    st_test_le(e_ray, 1e-7, "Rayleigh quotient int EI psi'^2 + kGA (w'-psi)^2 "
               "= omega_i^2 (max relative deviation, rigid modes 0)");

    st_bed_modes *m = NULL;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    int rc = st_bed_beam_free_modes(&c, &m, &err);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double ms = 1e3 * (t1.tv_sec - t0.tv_sec) + 1e-6 * (t1.tv_nsec - t0.tv_nsec);
    st_test_true(rc == ST_OK && m && m->n_modes == n && m->n_nodes == 18,
                 "st_bed_beam_free_modes: %zu modes, 18 nodes", n);
    if (rc || !m)
        goto done;
    st_test_le(ms, 50.0, "st_bed_beam_free_modes time (ms)");
    double e_node = 0.0, e_grid = 0.0, e_mw = 0.0, e_om = 0.0, w, psi;
    for (size_t i = 0; i < n; i++) {
        e_om = fmax(e_om, fabs(sqrt(m->omega2[i]) - bm[i].omega));
        for (int p = 0; p < 9; p++) {
            st_beam_mode_eval(&b, &bm[i], st_case_fastener_x(&c, p), &w, &psi);
            e_node = fmax(e_node, fabs(m->shape[p + 18 * i] - w));
            e_node = fmax(e_node, fabs(m->shape[9 + p + 18 * i] - w));
        }
        for (size_t k = 0; k < m->n_grid; k++) {
            st_beam_mode_eval(&b, &bm[i], m->grid_xy[2 * k], &w, &psi);
            e_grid = fmax(e_grid, fabs(m->grid_shape[k + m->n_grid * i] - w) +
                                      fabs(m->grid_xy[2 * k + 1]));
        }
        for (size_t j = 0; j < n; j++) {
            quad_ctx q = {&b, &bm[i], &bm[j], 1};
            e_mw = fmax(e_mw, fabs(m->mw[i + n * j] - quad(&q, ws)));
        }
    }
    st_test_abs(e_om, 0.0, 1e-9, "omega2 = analytic roots^2");
    st_test_abs(e_node, 0.0, 1e-15, "node shapes L_p = R_p = w(x_p)");
    st_test_abs(e_grid, 0.0, 1e-15, "grid shapes w(x_k), y = 0");
    st_test_abs(e_mw, 0.0, 1e-10, "mw = int rhoA w_i w_j (adaptive qag)");
    st_test_rel(m->mw[0], 1.0, 1e-12, "mw bounce-bounce = 1");
    st_test_rel(m->mw[1 + n], 1.0 - b.rho_i * b.length * bm[1].c[0] * bm[1].c[0],
                1e-12, "mw pitch-pitch = 1 - rhoI L c^2 (rotary share)");
    st_test_true(m->mw[1 + n] < 1.0 - 1e-4, "thick beam: mw != I (pitch %.6f)",
                 m->mw[1 + n]);
    st_test_rel(m->peak[0], 1.0 / sqrt(b.rho_a * b.length), 1e-12,
                "peak of bounce = 1/sqrt(rhoA L)");
    st_test_true(m->grid_xy[0] == 0.0 &&
                 m->grid_xy[2 * (m->n_grid - 1)] == c.slab.length &&
                 m->n_grid == 57, "grid: 57 points from 0 to L");
    st_test_true(m->zeta[3] == c.slab.damping_ratio && m->eta_omega2[3] == 0.0 &&
                 m->supported == 0 && m->modal_mass[3] == 1.0,
                 "zeta, eta_omega2 = 0, supported = 0, modal mass 1");
    st_test_note("reference beam: %zu modes up to %.0f Hz in %.2f ms",
                 n, c.slab.f_max, ms);
done:
    st_bed_modes_free(m);
    gsl_integration_workspace_free(ws);
    free(bm);
}

/* ------------------------------------------ (d) on the isolating layer */

/* Exact supported frequencies (rad/s, ascending) below wmax: the roots of
 * the beam on the Winkler foundation k (N/m per m) plus the bounce
 * √(k/ρA), which the even frequency function leaves out. */
static size_t exact_supported(const st_beam *free_beam, double k, double wmax,
                              double **om)
{
    st_beam b = *free_beam;
    double *r;
    int *fam;
    size_t n;
    st_error err;
    b.k_found = k;
    *om = NULL;
    if (st_beam_roots(&b, wmax, &r, &fam, &n, &err))
        return 0;
    double wb = sqrt(k / b.rho_a);
    double *o = malloc((n + 1) * sizeof *o);
    size_t j = 0, i = 0;
    for (; j < n && r[j] < wb; j++)
        o[i++] = r[j];
    o[i++] = wb;
    for (; j < n; j++)
        o[i++] = r[j];
    free(r);
    free(fam);
    *om = o;
    return n + 1;
}

static void test_supported(double k_g)
{
    st_case c = beam_case();
    st_beam b;
    st_section s;
    st_error err;
    st_beam_from_case(&c, &b, &err);
    st_section_eval(&c.slab, &s, &err);
    double kmu = k_g / s.mu, wcmp = 2.0 * M_PI * 1000.0, *ex;
    size_t nex = exact_supported(&b, k_g * s.width, wcmp, &ex);
    st_test_true(nex > 4, "k_g = %.0f MPa/m: %zu exact supported modes below "
                 "1000 Hz", k_g / 1e6, nex);
    static const double fcut[] = {1200.0, 2500.0, 5000.0, 10000.0, 20000.0};
    enum { NF = sizeof fcut / sizeof fcut[0] };
    double e[NF];
    size_t kept[NF];
    st_bed_modes *fr[NF] = {0}, *sup[NF] = {0};
    for (int k = 0; k < NF; k++) {
        c.slab.f_max = fcut[k];
        e[k] = INFINITY;
        kept[k] = 0;
        if (st_bed_beam_free_modes(&c, &fr[k], &err) ||
            st_bed_support(fr[k], k_g, 0.1, s.mu, 0.02, &sup[k], &err)) {
            st_test_true(0, "k_g = %.0f MPa/m, f_max = %.0f: %s", k_g / 1e6,
                         fcut[k], err.msg);
            continue;
        }
        kept[k] = fr[k]->n_modes;
        e[k] = 0.0;
        for (size_t i = 0; i < nex && i < sup[k]->n_modes; i++)
            e[k] = fmax(e[k], fabs(sqrt(sup[k]->omega2[i]) / ex[i] - 1.0));
    }
    st_test_note("k_g = %.0f MPa/m: supported modes below 1000 Hz from the "
                 "free-free basis vs exact roots on the foundation", k_g / 1e6);
    st_test_note("  f_max (Hz)  free modes kept  max rel. error");
    for (int k = 0; k < NF; k++)
        st_test_note("  %10.0f  %15zu  %.3e", fcut[k], kept[k], e[k]);
    st_test_le(e[NF - 2], 1e-4, "k_g = %.0f MPa/m: basis of %zu free modes "
               "(f_max %.0f Hz) vs exact, max relative error", k_g / 1e6,
               kept[NF - 2], fcut[NF - 2]);
    st_test_le(e[NF - 1], e[0], "k_g = %.0f MPa/m: error falls with the "
               "number of retained modes (%zu -> %zu)", k_g / 1e6, kept[0],
               kept[NF - 1]);
    const st_bed_modes *f = fr[NF - 1], *sp = sup[NF - 1];
    if (f && sp) {
        size_t ib = 0;
        while (ib < sp->n_modes && strcmp(sp->label[ib], "bounce"))
            ib++;
        st_test_rel(ib < sp->n_modes ? sqrt(sp->omega2[ib]) : 0.0, sqrt(kmu),
                    1e-10, "k_g = %.0f MPa/m: supported bounce = sqrt(k_g/mu)",
                    k_g / 1e6);
        /* The exact list without its bounce, against free modes 1.. (pitch,
         * bending-1, ...): the order of the modes is kept. */
        double dmin = INFINITY, dmax = 0.0, wb = sqrt(kmu);
        for (size_t i = 1, j = 0; i < nex && j < nex; i++, j++) {
            if (ex[j] == wb)
                j++;
            double shift = sqrt(f->omega2[i] + kmu);
            double d = 1.0 - ex[j] / shift;
            dmin = fmin(dmin, d);
            dmax = fmax(dmax, d);
            st_test_note("  %-10s free %8.3f Hz  shift %8.3f Hz  exact %8.3f Hz"
                         "  below shift by %.3e", f->label[i],
                         sqrt(f->omega2[i]) / (2 * M_PI), shift / (2 * M_PI),
                         ex[j] / (2 * M_PI), d);
        }
        st_test_true(dmin > 0.0 && dmax < 0.02, "k_g = %.0f MPa/m: thick beam "
                     "supported frequencies below the plain shift by %.2e .. "
                     "%.2e (0 < d < 2 %%)", k_g / 1e6, dmin, dmax);
    }
    for (int k = 0; k < NF; k++) {
        st_bed_modes_free(fr[k]);
        st_bed_modes_free(sup[k]);
    }
    free(ex);
}

int main(void)
{
    gsl_set_error_handler_off();
    test_euler_internal();
    test_euler_public();
    test_fe();
    test_fe_second_spectrum();
    test_shapes();
    test_supported(25e6);
    test_supported(900e6);
    return st_test_summary();
}
