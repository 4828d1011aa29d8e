/* src/bed/beam_modes.c — the slab unit as a free–free Timoshenko beam
 * (`[slab] model = beam`), solved exactly.
 *
 * Method.  The beam (EI, κGA = S, ρA, ρI, length L, optional Winkler
 * foundation k per length on w) has, at angular frequency ω, with
 * a = ρAω² − k and b = ρIω², solutions e^{s x} whose λ = s² solve
 *
 *     EI S λ² + (EI a + S b) λ + a (b − S) = 0.                      (1)
 *
 * Measured from the centre, the free–free modes split into even (w even)
 * and odd ones.  For each root λ_j the even and odd solutions are written
 * with the entire functions ch = cosh(√λ x) and shs = sinh(√λ x)/√λ:
 *
 *     even:  w = S ch,                  ψ = (Sλ + a) shs
 *     odd:   w = −(EIλ − S + b) shs,    ψ = S ch
 *
 * which never degenerate (w = S resp. ψ = S at λ = 0, the cut-off
 * ω_c² = S/ρI) and need no branch choice: the same formulas hold below the
 * cut-off (one λ > 0, one λ < 0), above it (both λ < 0, the second
 * spectrum) and on a stiff foundation (complex conjugate λ).  The free-end
 * conditions M = EIψ' = 0, Q = S(w' − ψ) = 0 at x = L/2 give a 2 × 2
 * determinant per family; constant factors are dropped (a, in the even
 * family, whose root a = 0 is the supported bounce mode, handled by the
 * caller) and the determinant is divided by λ1 − λ2, which makes it a real,
 * symmetric function of the two roots, continuous in ω:
 *
 *     even:  [(Sλ1+a) ch1 shs2 − (Sλ2+a) ch2 shs1] / (λ1 − λ2)
 *     odd:   [λ1(EIλ2+b) shs1 ch2 − λ2(EIλ1+b) shs2 ch1] / (λ1 − λ2).
 *
 * Stable form: each basis function is scaled by e^{−|Re √λ| L/2} (> 0), so
 * nothing overflows, and the half-length symmetric form has no cosh² − sinh²
 * cancellation as the full-length 4 × 4 determinant has.
 *
 * Roots: a sign-change scan whose step keeps the phase change of the
 * fastest wave over the half-length below π/ST_BEAM_SCAN_DIV, plus a check
 * of every sampled local extremum that does not change sign (two close
 * roots), then gsl_root_fsolver_brent.  Shapes are analytic, mass-
 * normalised (∫ρA w² + ρI ψ² dx = 1) by Gauss–Legendre quadrature. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_min.h>
#include <gsl/gsl_roots.h>

#include "bed_impl.h"
#include "gsl_scope.h"

/* Scan resolution: the phase |√λ| L/2 of the fastest wave changes by at
 * most π/ST_BEAM_SCAN_DIV between samples.  Roots of one family are at
 * least ~π/2 apart in that phase except near crossings of the two
 * branches, which the extremum check catches. */
#define ST_BEAM_SCAN_DIV 64.0
/* Relative width of the final root bracket. */
#define ST_BEAM_ROOT_EPSREL 1e-13
#define ST_BEAM_MAX_ITER 200
/* Points of the plotting grid along x. */
#define ST_BEAM_GRID_POINTS 57
/* Gauss–Legendre points: base + per radian of the fastest wave over L. */
#define ST_BEAM_GL_BASE 64
#define ST_BEAM_GL_PER_RAD 4.0

int st_beam_from_case(const st_case *c, st_beam *b, st_error *err)
{
    st_section s;
    int rc = st_section_eval(&c->slab, &s, err);
    if (rc)
        return rc;
    if (!(s.length > 0.0) || !(s.width > 0.0) || !(s.shear_gh > 0.0))
        ST_ERROR(err, ST_EINVAL, "beam: slab length, width and shear "
                 "stiffness must be positive");
    b->ei = s.bending_ei * s.width;
    b->kga = s.shear_gh * s.width;
    b->rho_a = s.mu * s.width;
    b->rho_i = s.rot_inertia * s.width;
    b->length = s.length;
    b->k_found = 0.0;
    return ST_OK;
}

/* The two roots λ of (1) at omega. */
static void beam_lambdas(const st_beam *b, double omega, double complex lam[2])
{
    double S = b->kga, EI = b->ei;
    double a = b->rho_a * omega * omega - b->k_found;
    double bb = b->rho_i * omega * omega;
    double A = EI * S, B = EI * a + S * bb, C = a * (bb - S);
    /* B² − 4AC written as a sum of squares plus 4 EI S² a: no cancellation
     * for a > 0 (every free beam). */
    double t = EI * a - S * bb;
    double disc = t * t + 4.0 * EI * S * S * a;
    if (disc >= 0.0) {
        double q = -0.5 * (B + copysign(sqrt(disc), B));
        lam[0] = q / A;
        lam[1] = q != 0.0 ? C / q : 0.0;
    } else {
        lam[0] = (-B + I * sqrt(-disc)) / (2.0 * A);
        lam[1] = conj(lam[0]);
    }
}

/* Scaled basis functions: e^{−sig} cosh(√λ x) and e^{−sig} sinh(√λ x)/√λ. */
static void beam_basis(double complex lam, double x, double sig,
                       double complex *ch, double complex *shs)
{
    double complex s = csqrt(lam), z = s * x;
    double complex ep = cexp(z - sig), em = cexp(-z - sig);
    *ch = 0.5 * (ep + em);
    if (cabs(z) < 1e-2) {
        double complex z2 = z * z;
        *shs = x * exp(-sig) *
               (1.0 + z2 / 6.0 * (1.0 + z2 / 20.0 * (1.0 + z2 / 42.0)));
    } else {
        *shs = 0.5 * (ep - em) / s;
    }
}

/* Scale exponent |Re √λ| L/2 of root lam. */
static double beam_sigma(const st_beam *b, double complex lam)
{
    return fabs(creal(csqrt(lam))) * 0.5 * b->length;
}

double st_beam_char(const st_beam *b, int family, double omega)
{
    double complex lam[2], ch[2], shs[2];
    double h = 0.5 * b->length;
    beam_lambdas(b, omega, lam);
    if (lam[0] == lam[1]) { /* the removable double root of (1) */
        omega *= 1.0 + 1e-9;
        beam_lambdas(b, omega, lam);
    }
    for (int j = 0; j < 2; j++)
        beam_basis(lam[j], h, beam_sigma(b, lam[j]), &ch[j], &shs[j]);
    double S = b->kga, EI = b->ei;
    double a = b->rho_a * omega * omega - b->k_found;
    double bb = b->rho_i * omega * omega;
    double complex d;
    if (family == ST_BEAM_EVEN)
        d = (S * lam[0] + a) * ch[0] * shs[1] - (S * lam[1] + a) * ch[1] * shs[0];
    else
        d = lam[0] * (EI * lam[1] + bb) * shs[0] * ch[1] -
            lam[1] * (EI * lam[0] + bb) * shs[1] * ch[0];
    return creal(d / (lam[0] - lam[1]));
}

/* ------------------------------------------------------------- roots */

typedef struct {
    const st_beam *b;
    int family;
    double sign; /* for the extremum search: minimise sign·f */
} beam_fn_ctx;

static double beam_fn(double omega, void *p)
{
    const beam_fn_ctx *q = p;
    return q->sign * st_beam_char(q->b, q->family, omega);
}

typedef struct {
    double omega;
    int family;
} beam_root;

typedef struct {
    beam_root *r;
    size_t n, cap;
} root_list;

static int root_push(root_list *l, double omega, int family)
{
    if (l->n == l->cap) {
        size_t cap = l->cap ? 2 * l->cap : 32;
        beam_root *r = realloc(l->r, cap * sizeof *r);
        if (!r)
            return ST_ENOMEM;
        l->r = r;
        l->cap = cap;
    }
    l->r[l->n++] = (beam_root){omega, family};
    return ST_OK;
}

/* Brent on a bracket [lo, hi] with a sign change of f. */
static int beam_refine(gsl_root_fsolver *s, beam_fn_ctx *q, double lo,
                       double hi, double *root)
{
    gsl_function F = {beam_fn, q};
    q->sign = 1.0;
    /* GSL's preconditions checked here: its error handler aborts unless
     * the calling program turned it off */
    double flo = beam_fn(lo, q), fhi = beam_fn(hi, q);
    if (!isfinite(flo) || !isfinite(fhi) || flo * fhi > 0.0)
        return ST_ENOCONV;
    if (gsl_root_fsolver_set(s, &F, lo, hi) != GSL_SUCCESS)
        return ST_ENOCONV;
    for (int it = 0; it < ST_BEAM_MAX_ITER; it++) {
        if (gsl_root_fsolver_iterate(s) != GSL_SUCCESS)
            break;
        lo = gsl_root_fsolver_x_lower(s);
        hi = gsl_root_fsolver_x_upper(s);
        if (gsl_root_test_interval(lo, hi, 0.0, ST_BEAM_ROOT_EPSREL) ==
            GSL_SUCCESS)
            break;
    }
    *root = gsl_root_fsolver_root(s);
    return ST_OK;
}

/* A sampled extremum m of f between lo and hi without a sign change: look
 * for the true extremum; if f changes sign there, two close roots hide in
 * [lo, hi] and *mid splits them.  Returns 1 if so. */
static int beam_split(gsl_min_fminimizer *mz, beam_fn_ctx *q, double lo,
                      double m, double hi, double fm, double *mid)
{
    gsl_function F = {beam_fn, q};
    q->sign = fm > 0.0 ? 1.0 : -1.0;
    /* gsl_min_fminimizer_set's precondition (see beam_refine) */
    double fl = beam_fn(lo, q), fx = beam_fn(m, q), fh = beam_fn(hi, q);
    if (!(isfinite(fl) && isfinite(fx) && isfinite(fh) && fx < fl && fx < fh))
        return 0;
    if (gsl_min_fminimizer_set(mz, &F, m, lo, hi) != GSL_SUCCESS)
        return 0;
    for (int it = 0; it < ST_BEAM_MAX_ITER; it++) {
        if (gsl_min_fminimizer_iterate(mz) != GSL_SUCCESS)
            return 0;
        if (gsl_min_fminimizer_f_minimum(mz) < 0.0) {
            *mid = gsl_min_fminimizer_x_minimum(mz);
            return 1;
        }
        double a = gsl_min_fminimizer_x_lower(mz);
        double c = gsl_min_fminimizer_x_upper(mz);
        if (gsl_min_test_interval(a, c, 0.0, 1e-10) == GSL_SUCCESS)
            return 0;
    }
    return 0;
}

/* Step of the scan at omega (see ST_BEAM_SCAN_DIV). */
static double beam_step(const st_beam *b, double omega, double omega_max)
{
    double complex lam[2];
    beam_lambdas(b, omega, lam);
    double k = fmax(sqrt(cabs(lam[0])), sqrt(cabs(lam[1])));
    /* |dk/dω| <= k/ω for every branch away from the cut-off, where k
     * itself is small; so this bounds the phase change. */
    double kh = k * 0.5 * b->length;
    double dw = kh > 0.0 ? omega * (M_PI / ST_BEAM_SCAN_DIV) / kh : omega;
    return fmin(dw, omega_max / ST_BEAM_SCAN_DIV);
}

static int beam_scan(const st_beam *b, int family, double omega_max,
                     gsl_root_fsolver *rs, gsl_min_fminimizer *mz,
                     root_list *out)
{
    beam_fn_ctx q = {b, family, 1.0};
    /* Start well below the first Euler free–free root (β L = 4.73) and the
     * foundation frequency: nothing lies below, ω = 0 is the rigid pair. */
    double w1 = 22.37 / (b->length * b->length) * sqrt(b->ei / b->rho_a);
    double wf = sqrt(b->k_found / b->rho_a);
    double w_prev = 0.0, f_prev = 0.0;
    double w = 1e-3 * fmin(w1, wf > 0.0 ? wf : w1);
    double f = st_beam_char(b, family, w);
    int have_prev = 0;
    while (w < omega_max) {
        double w_next = fmin(w + beam_step(b, w, omega_max), omega_max);
        double f_next = st_beam_char(b, family, w_next);
        double root, mid;
        int rc;
        if (!isfinite(f_next))
            return ST_ENAN;
        if (f == 0.0 || (f < 0.0) != (f_next < 0.0)) {
            if (f == 0.0)
                root = w;
            else if ((rc = beam_refine(rs, &q, w, w_next, &root)))
                return rc;
            if ((rc = root_push(out, root, family)))
                return rc;
        } else if (have_prev && (f_prev < 0.0) == (f < 0.0) &&
                   fabs(f) < fabs(f_prev) && fabs(f) < fabs(f_next) &&
                   beam_split(mz, &q, w_prev, w, w_next, f, &mid)) {
            if ((rc = beam_refine(rs, &q, w_prev, mid, &root)) ||
                (rc = root_push(out, root, family)) ||
                (rc = beam_refine(rs, &q, mid, w_next, &root)) ||
                (rc = root_push(out, root, family)))
                return rc;
        }
        w_prev = w;
        f_prev = f;
        have_prev = 1;
        w = w_next;
        f = f_next;
    }
    return ST_OK;
}

static int root_cmp(const void *x, const void *y)
{
    const beam_root *a = x, *b = y;
    return (a->omega > b->omega) - (a->omega < b->omega);
}

int st_beam_roots(const st_beam *b, double omega_max, double **omega,
                  int **family, size_t *n, st_error *err)
{
    root_list l = {NULL, 0, 0};
    int rc = ST_OK;
    *omega = NULL;
    *family = NULL;
    *n = 0;
    if (!(omega_max > 0.0) || !isfinite(omega_max))
        ST_ERROR(err, ST_EINVAL, "beam: frequency limit must be positive");
    st_gsl_scope_enter(); /* the solvers' allocations and iterations */
    gsl_root_fsolver *rs = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    gsl_min_fminimizer *mz = gsl_min_fminimizer_alloc(gsl_min_fminimizer_brent);
    if (!rs || !mz)
        rc = ST_ENOMEM;
    for (int fam = ST_BEAM_EVEN; fam <= ST_BEAM_ODD && !rc; fam++)
        rc = beam_scan(b, fam, omega_max, rs, mz, &l);
    size_t m = l.n ? l.n : 1;
    double *o = rc ? NULL : malloc(m * sizeof *o);
    int *f = rc ? NULL : malloc(m * sizeof *f);
    if (!rc && (!o || !f))
        rc = ST_ENOMEM;
    if (rc) {
        ST_ERROR_SET(err, rc, "beam: root search of the frequency equation "
                     "failed (%s)", st_strerror(rc));
        free(o);
        free(f);
    } else {
        if (l.n) /* no root: l.r is NULL, which qsort may not take */
            qsort(l.r, l.n, sizeof *l.r, root_cmp);
        for (size_t i = 0; i < l.n; i++) {
            o[i] = l.r[i].omega;
            f[i] = l.r[i].family;
        }
        *omega = o;
        *family = f;
        *n = l.n;
    }
    free(l.r);
    if (rs)
        gsl_root_fsolver_free(rs);
    if (mz)
        gsl_min_fminimizer_free(mz);
    st_gsl_scope_leave();
    return rc;
}

/* ------------------------------------------------------------ shapes */

/* Coefficients of the two basis columns of a flexible mode at its root:
 * the null vector of the end-condition row that has no cancellation (Q for
 * even modes, a product −S a shs; M for odd modes, EI S λ shs). */
static void beam_mode_coef(const st_beam *b, st_beam_mode *m)
{
    double h = 0.5 * b->length;
    double complex ch[2], shs[2];
    beam_lambdas(b, m->omega, m->lam);
    for (int j = 0; j < 2; j++) {
        m->sigma[j] = beam_sigma(b, m->lam[j]);
        beam_basis(m->lam[j], h, m->sigma[j], &ch[j], &shs[j]);
    }
    if (m->family == ST_BEAM_EVEN) {
        m->c[0] = shs[1];
        m->c[1] = -shs[0];
    } else {
        m->c[0] = m->lam[1] * shs[1];
        m->c[1] = -m->lam[0] * shs[0];
    }
}

void st_beam_mode_eval(const st_beam *b, const st_beam_mode *m, double x,
                       double *w, double *psi)
{
    double xc = x - 0.5 * b->length; /* from the centre */
    if (m->family == ST_BEAM_BOUNCE) {
        *w = creal(m->c[0]);
        *psi = 0.0;
        return;
    }
    if (m->family == ST_BEAM_PITCH) {
        *w = creal(m->c[0]) * xc;
        *psi = creal(m->c[0]);
        return;
    }
    double S = b->kga, EI = b->ei;
    double a = b->rho_a * m->omega * m->omega - b->k_found;
    double bb = b->rho_i * m->omega * m->omega;
    double complex ws = 0.0, ps = 0.0, ch, shs;
    for (int j = 0; j < 2; j++) {
        beam_basis(m->lam[j], xc, m->sigma[j], &ch, &shs);
        if (m->family == ST_BEAM_EVEN) {
            ws += m->c[j] * S * ch;
            ps += m->c[j] * (S * m->lam[j] + a) * shs;
        } else {
            ws -= m->c[j] * (EI * m->lam[j] - S + bb) * shs;
            ps += m->c[j] * S * ch;
        }
    }
    *w = creal(ws);
    *psi = creal(ps);
}

/* Composite Gauss–Legendre rule over [0, L]: panels of the 64-point rule,
 * which GSL tabulates to full precision (computed rules of other sizes are
 * good to about 1e-10 only). */
typedef struct {
    gsl_integration_glfixed_table *t;
    size_t panels;
    size_t n;      /* points in all */
    double length;
} beam_quad;

static int beam_quad_alloc(const st_beam *b, double omega_max, beam_quad *q)
{
    double complex lam[2];
    beam_lambdas(b, omega_max, lam);
    double k = fmax(sqrt(cabs(lam[0])), sqrt(cabs(lam[1])));
    double pts = ST_BEAM_GL_BASE + ceil(ST_BEAM_GL_PER_RAD * k * b->length);
    q->panels = (size_t)ceil(pts / ST_BEAM_GL_BASE);
    q->n = q->panels * ST_BEAM_GL_BASE;
    q->length = b->length;
    q->t = st_gsl_glfixed_table_alloc(ST_BEAM_GL_BASE);
    return q->t ? ST_OK : ST_ENOMEM;
}

static void beam_quad_free(beam_quad *q)
{
    if (q->t)
        gsl_integration_glfixed_table_free(q->t);
    q->t = NULL;
}

/* Point k (0 <= k < q->n) of the rule: position x and weight w. */
static void beam_quad_point(const beam_quad *q, size_t k, double *x, double *w)
{
    double h = q->length / (double)q->panels;
    double a = h * (double)(k / ST_BEAM_GL_BASE);
    gsl_integration_glfixed_point(a, a + h, k % ST_BEAM_GL_BASE, x, w, q->t);
}

/* Scale the flexible modes to ∫ρA w² + ρI ψ² = 1 and w(0) > 0. */
static int beam_normalise(const st_beam *b, st_beam_mode *m, size_t n,
                          const beam_quad *t)
{
    for (size_t i = 0; i < n; i++) {
        if (m[i].family == ST_BEAM_BOUNCE || m[i].family == ST_BEAM_PITCH)
            continue;
        double e = 0.0, xi, wi, w, psi;
        for (size_t k = 0; k < t->n; k++) {
            beam_quad_point(t, k, &xi, &wi);
            st_beam_mode_eval(b, &m[i], xi, &w, &psi);
            e += wi * (b->rho_a * w * w + b->rho_i * psi * psi);
        }
        if (!(e > 0.0) || !isfinite(e))
            return ST_ENAN;
        st_beam_mode_eval(b, &m[i], 0.0, &w, &psi);
        double g = (w < 0.0 ? -1.0 : 1.0) / sqrt(e);
        m[i].c[0] *= g;
        m[i].c[1] *= g;
    }
    return ST_OK;
}

int st_beam_modes(const st_beam *b, double omega_max, st_beam_mode **out,
                  size_t *n_out, st_error *err)
{
    double *om = NULL;
    int *fam = NULL;
    size_t nr = 0;
    *out = NULL;
    *n_out = 0;
    if (b->k_found != 0.0)
        ST_ERROR(err, ST_EINVAL, "beam: mode shapes are for the free beam");
    int rc = st_beam_roots(b, omega_max, &om, &fam, &nr, err);
    if (rc)
        return rc;
    st_beam_mode *m = calloc(nr + 2, sizeof *m);
    beam_quad t = {NULL, 0, 0, 0.0};
    if (!m || beam_quad_alloc(b, omega_max, &t)) {
        rc = ST_ERROR_SET(err, ST_ENOMEM, "beam: out of memory");
        goto done;
    }
    /* Rigid pair, already normalised: bounce w = c, pitch w = c (x − L/2),
     * ψ = c with c² (ρA L³/12 + ρI L) = 1. */
    double L = b->length;
    m[0].family = ST_BEAM_BOUNCE;
    m[0].c[0] = 1.0 / sqrt(b->rho_a * L);
    m[1].family = ST_BEAM_PITCH;
    m[1].c[0] = 1.0 / sqrt(b->rho_a * L * L * L / 12.0 + b->rho_i * L);
    for (size_t i = 0; i < nr; i++) {
        m[i + 2].omega = om[i];
        m[i + 2].family = fam[i];
        beam_mode_coef(b, &m[i + 2]);
    }
    if (beam_normalise(b, m, nr + 2, &t)) {
        rc = ST_ERROR_SET(err, ST_ENAN, "beam: a mode shape is not finite");
        goto done;
    }
    *out = m;
    *n_out = nr + 2;
    m = NULL;
done:
    free(m);
    free(om);
    free(fam);
    beam_quad_free(&t);
    return rc;
}

/* ----------------------------------------------------- the public set */

/* Shapes at the nodes and on the grid, peak and M_w = ∫ρA w_i w_j dx. */
static int beam_fill(const st_case *c, const st_beam *b,
                     const st_beam_mode *bm, const beam_quad *t,
                     st_bed_modes *m)
{
    size_t n = m->n_modes, nf = (size_t)c->slab.fasteners, ng = m->n_grid;
    double *wq = malloc(t->n * n * sizeof *wq);
    if (!wq)
        return ST_ENOMEM;
    double psi, xi, wi;
    for (size_t i = 0; i < n; i++) {
        double peak = 0.0, w;
        for (size_t p = 0; p < nf; p++) {
            st_beam_mode_eval(b, &bm[i], st_case_fastener_x(c, (int)p), &w, &psi);
            m->shape[p + i * m->n_nodes] = w;
            m->shape[nf + p + i * m->n_nodes] = w; /* both rails, same point */
        }
        for (size_t k = 0; k < ng; k++) {
            st_beam_mode_eval(b, &bm[i], m->grid_xy[2 * k], &w, &psi);
            m->grid_shape[k + i * ng] = w;
            peak = fmax(peak, fabs(w));
        }
        for (size_t k = 0; k < t->n; k++) {
            beam_quad_point(t, k, &xi, &wi);
            st_beam_mode_eval(b, &bm[i], xi, &w, &psi);
            wq[k + i * t->n] = w;
            peak = fmax(peak, fabs(w));
        }
        m->peak[i] = peak;
    }
    for (size_t i = 0; i < n; i++)
        for (size_t j = 0; j <= i; j++) {
            double s = 0.0;
            for (size_t k = 0; k < t->n; k++) {
                beam_quad_point(t, k, &xi, &wi);
                s += wi * b->rho_a * wq[k + i * t->n] * wq[k + j * t->n];
            }
            m->mw[i + j * n] = m->mw[j + i * n] = s;
        }
    free(wq);
    return ST_OK;
}

int st_bed_beam_free_modes(const st_case *c, st_bed_modes **out, st_error *err)
{
    return st_bed_beam_free_at(c, NULL, 0, out, err);
}

/* w of every mode at the n_pts points appended to m's grid (y ignored). */
static int beam_points(const st_beam *b, const st_beam_mode *bm,
                       const double *xy, size_t n_pts, st_bed_modes *m,
                       st_error *err)
{
    int rc = st_bed_grid_extend(m, xy, n_pts, err);
    if (rc)
        return rc;
    size_t g0 = m->n_grid - n_pts;
    double w, psi;
    for (size_t i = 0; i < m->n_modes; i++)
        for (size_t k = 0; k < n_pts; k++) {
            st_beam_mode_eval(b, &bm[i], xy[2 * k], &w, &psi);
            m->grid_shape[g0 + k + i * m->n_grid] = w;
        }
    return ST_OK;
}

double st_beam_mode_count(const st_beam *b, double omega_max)
{
    double a = b->rho_i / b->ei, bb = b->rho_a / b->kga, c = b->rho_a / b->ei;
    double w2 = omega_max * omega_max;
    double disc = sqrt(w2 * w2 * (a - bb) * (a - bb) + 4.0 * c * w2);
    double k1 = sqrt(0.5 * (w2 * (a + bb) + disc));
    double k2sq = 0.5 * (w2 * (a + bb) - disc); /* > 0 above the cut-off */
    double k2 = k2sq > 0.0 ? sqrt(k2sq) : 0.0;
    return (k1 + k2) * b->length / M_PI + 2.0;
}

int st_bed_beam_free_at(const st_case *c, const double *xy, size_t n_pts,
                        st_bed_modes **out, st_error *err)
{
    st_beam b;
    st_beam_mode *bm = NULL;
    size_t n = 0;
    st_bed_modes *m = NULL;
    beam_quad t = {NULL, 0, 0, 0.0};
    *out = NULL;
    if (c->slab.fasteners < 1)
        ST_ERROR(err, ST_EINVAL, "beam: the unit has no fasteners");
    if (!(c->slab.f_max > 0.0) || !isfinite(c->slab.f_max))
        ST_ERROR(err, ST_EINVAL, "beam: slab.f_max must be positive, not %g",
                 c->slab.f_max);
    int rc = st_beam_from_case(c, &b, err);
    double omega_max = 2.0 * M_PI * c->slab.f_max;
    double n_est = rc ? 0.0 : st_beam_mode_count(&b, omega_max);
    if (!rc && n_est > ST_BED_MAX_MODES)
        ST_ERROR(err, ST_EINVAL, "slab.f_max = %g Hz: about %.0f beam modes "
                 "below it, more than the %d a unit may carry (the cost of "
                 "every receptance grows with them): lower slab.f_max",
                 c->slab.f_max, n_est, ST_BED_MAX_MODES);
    if (!rc)
        rc = st_beam_modes(&b, omega_max, &bm, &n, err);
    if (rc)
        return rc;
    m = st_bed_modes_alloc(n, 2 * (size_t)c->slab.fasteners, 1);
    int qrc = beam_quad_alloc(&b, omega_max, &t);
    if (m) {
        m->n_grid = ST_BEAM_GRID_POINTS;
        m->grid_xy = calloc(2 * m->n_grid, sizeof *m->grid_xy);
        m->grid_shape = calloc(m->n_grid * n, sizeof *m->grid_shape);
    }
    if (!m || qrc || !m->grid_xy || !m->grid_shape) {
        rc = ST_ERROR_SET(err, ST_ENOMEM, "beam: out of memory");
        goto fail;
    }
    for (size_t k = 0; k < m->n_grid; k++)
        m->grid_xy[2 * k] = b.length * (double)k / (double)(m->n_grid - 1);
    for (size_t i = 0; i < n; i++) {
        m->omega2[i] = bm[i].omega * bm[i].omega;
        m->modal_mass[i] = 1.0;
        m->zeta[i] = c->slab.damping_ratio;
        if (i == 0)
            snprintf(m->label[i], sizeof m->label[i], "bounce");
        else if (i == 1)
            snprintf(m->label[i], sizeof m->label[i], "pitch");
        else
            snprintf(m->label[i], sizeof m->label[i], "bending-%zu", i); /* N nodal lines, as the plate */
    }
    if (beam_fill(c, &b, bm, &t, m)) {
        rc = ST_ERROR_SET(err, ST_ENOMEM, "beam: out of memory");
        goto fail;
    }
    if (n_pts && (rc = beam_points(&b, bm, xy, n_pts, m, err)))
        goto fail;
    free(bm);
    beam_quad_free(&t);
    *out = m;
    return ST_OK;
fail:
    free(bm);
    beam_quad_free(&t);
    st_bed_modes_free(m);
    return rc;
}
