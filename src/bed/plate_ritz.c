/* src/bed/plate_ritz.c — the slab unit as a free–free Mindlin plate,
 * Rayleigh–Ritz in a tensor-product Legendre basis.
 *
 * Method (docs/TRACK_BED.md): w, θx, θy are each expanded in
 * P_m(ξ) P_n(η), m, n = 0..p.  A free edge has only natural boundary
 * conditions, so the complete polynomial basis needs no constraint and the
 * three rigid-body modes (bounce, pitch, roll) are exactly in it.  Every
 * energy integral is a product of one-dimensional integrals of Legendre
 * polynomials and their first derivatives; they are polynomials of degree
 * <= 2p, so Gauss–Legendre with p + 2 points is exact.  The Legendre
 * polynomials are orthogonal, so M is diagonal; we still use LAPACK's
 * generalised solver so the code does not depend on that.
 *
 * Symmetry: the plate is symmetric about x = L/2 and y = 0.  With w even
 * (odd) in ξ, θx has the opposite parity in ξ and θy the same; likewise in
 * η with the roles swapped.  The problem splits into four independent
 * blocks of about n/4 unknowns each (64× less work than one dense solve). */
#include <complex.h>
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cblas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_sf_legendre.h>

#include "bed_impl.h"
#include "gsl_scope.h"

/* One-dimensional integrals over [0, len] of the Legendre basis in
 * ξ = 2x/len − 1: X[ab][i + j q] = ∫ φ_i^(a) φ_j^(b) dx, a, b ∈ {0, 1},
 * q = p + 1, index ab = 2a + b. */
typedef struct {
    double *X[4];
} ritz_1d;

size_t st_plate_ritz_size(int p)
{
    size_t q = (size_t)(p + 1);
    return 3 * q * q;
}

int st_plate_legendre(int p, double xi, double *P)
{
    if (p == 0) {
        P[0] = 1.0;
        return GSL_SUCCESS;
    }
    return gsl_sf_legendre_Pl_array(p, xi, P);
}

static void free_1d(ritz_1d *r)
{
    for (int k = 0; k < 4; k++) {
        free(r->X[k]);
        r->X[k] = NULL; /* ctx_free may free it again after a failure */
    }
}

static int integrals_1d(int p, double len, ritz_1d *r, st_error *err)
{
    size_t q = (size_t)(p + 1), nq = (size_t)(p + 2);
    double *P = malloc(2 * q * sizeof *P);
    gsl_integration_glfixed_table *t = st_gsl_glfixed_table_alloc(nq);
    int ok = P && t;
    for (int k = 0; k < 4; k++) {
        r->X[k] = calloc(q * q, sizeof *r->X[k]);
        ok = ok && r->X[k];
    }
    if (!ok) {
        free(P);
        if (t) /* GSL's free does not take NULL */
            gsl_integration_glfixed_table_free(t);
        free_1d(r);
        ST_ERROR(err, ST_ENOMEM, "plate: out of memory (1-D integrals)");
    }
    double *dP = P + q, s = 2.0 / len; /* d/dx = s d/dξ */
    int status = GSL_SUCCESS;
    for (size_t k = 0; k < nq && status == GSL_SUCCESS; k++) {
        double xi, wq;
        status = gsl_integration_glfixed_point(-1.0, 1.0, k, &xi, &wq, t);
        if (status == GSL_SUCCESS)
            status = gsl_sf_legendre_Pl_deriv_array(p, xi, P, dP);
        if (status != GSL_SUCCESS)
            break;
        wq *= 0.5 * len;
        for (size_t j = 0; j < q; j++)
            for (size_t i = 0; i < q; i++) {
                r->X[0][i + j * q] += wq * P[i] * P[j];
                r->X[1][i + j * q] += wq * s * P[i] * dP[j];
                r->X[2][i + j * q] += wq * s * dP[i] * P[j];
                r->X[3][i + j * q] += wq * s * s * dP[i] * dP[j];
            }
    }
    free(P);
    gsl_integration_glfixed_table_free(t);
    if (status != GSL_SUCCESS) {
        free_1d(r);
        ST_ERROR(err, ST_ENAN, "plate: Legendre quadrature failed (%s)",
                 gsl_strerror(status));
    }
    return ST_OK;
}

static int check_plate(const st_case *c, st_section *sec, st_error *err)
{
    int rc = st_section_eval(&c->slab, sec, err);
    if (rc)
        return rc;
    int p = c->slab.basis_order;
    if (p < 2 || p > 60)
        ST_ERROR(err, ST_EINVAL, "plate: basis_order %d outside 2..60", p);
    if (!(sec->length > 0.0) || !(sec->width > 0.0))
        ST_ERROR(err, ST_EINVAL, "plate: length %g m, width %g m must be > 0",
                 sec->length, sec->width);
    if (!(sec->shear_gh > 0.0) || !(sec->rot_inertia > 0.0) ||
        !(sec->bending_d > 0.0) || !(sec->poisson > -1.0 && sec->poisson < 0.5))
        ST_ERROR(err, ST_EINVAL, "plate: section needs D, κGh, I_ρ > 0 and "
                 "-1 < ν < 0.5 (shear coefficient %g)",
                 c->slab.shear_coefficient);
    return ST_OK;
}

/* What every matrix entry needs: the section and the 1-D integrals. */
typedef struct {
    st_section sec;
    size_t q, nb, n; /* p + 1, (p+1)², 3 (p+1)² */
    ritz_1d X, Y;
} plate_ctx;

static void ctx_free(plate_ctx *t)
{
    free_1d(&t->X);
    free_1d(&t->Y);
}

static int ctx_init(const st_case *c, plate_ctx *t, st_error *err)
{
    memset(t, 0, sizeof *t);
    int rc = check_plate(c, &t->sec, err);
    if (rc)
        return rc;
    int p = c->slab.basis_order;
    t->q = (size_t)(p + 1);
    t->nb = t->q * t->q;
    t->n = 3 * t->nb;
    if ((rc = integrals_1d(p, t->sec.length, &t->X, err)))
        return rc;
    if ((rc = integrals_1d(p, t->sec.width, &t->Y, err)))
        ctx_free(t);
    return rc;
}

/* K(i, j) for unknowns i = (f, m, n), j = (g, r, s): the bending energy
 * D[κx² + κy² + 2ν κx κy + (1−ν)/2 κxy²] plus the shear energy
 * S(γx² + γy²) plus the Winkler term k_w w², each term a product of an x-
 * and a y-integral. */
/* The entry from the fields f, g and the indices of the 1-D integrals. */
static double k_entry_at(const plate_ctx *t, double k_w, size_t f, size_t g,
                         size_t ix, size_t iy)
{
    double D = t->sec.bending_d, S = t->sec.shear_gh, nu = t->sec.poisson;
    double cs = 0.5 * (1.0 - nu);
#define XX(ab) (t->X.X[ab][ix])
#define YY(ab) (t->Y.X[ab][iy])
    switch (f * 3 + g) {
    case 0: /* w, w */
        return S * (XX(3) * YY(0) + XX(0) * YY(3)) + k_w * XX(0) * YY(0);
    case 1: /* w, θx: −S w_i,x θx_j */
        return -S * XX(2) * YY(0);
    case 2: /* w, θy */
        return -S * XX(0) * YY(2);
    case 3: /* θx, w */
        return -S * XX(1) * YY(0);
    case 4: /* θx, θx */
        return D * (XX(3) * YY(0) + cs * XX(0) * YY(3)) + S * XX(0) * YY(0);
    case 5: /* θx, θy */
        return D * (nu * XX(2) * YY(1) + cs * XX(1) * YY(2));
    case 6: /* θy, w */
        return -S * XX(0) * YY(1);
    case 7: /* θy, θx */
        return D * (nu * XX(1) * YY(2) + cs * XX(2) * YY(1));
    default: /* θy, θy */
        return D * (XX(0) * YY(3) + cs * XX(3) * YY(0)) + S * XX(0) * YY(0);
    }
#undef XX
#undef YY
}

static double k_entry(const plate_ctx *t, double k_w, size_t i, size_t j)
{
    size_t q = t->q;
    return k_entry_at(t, k_w, i / t->nb, j / t->nb,
                      i % t->nb / q + (j % t->nb / q) * q,
                      i % q + (j % q) * q);
}

/* M(i, j): μ w² + I_ρ (θx² + θy²); translational part only if w_only. */
static double m_entry(const plate_ctx *t, size_t i, size_t j, int w_only)
{
    size_t q = t->q, f = i / t->nb;
    if (f != j / t->nb || (w_only && f != 0))
        return 0.0;
    size_t ix = i % t->nb / q + (j % t->nb / q) * q, iy = i % q + (j % q) * q;
    double rho = f == 0 ? t->sec.mu : t->sec.rot_inertia;
    return rho * t->X.X[0][ix] * t->Y.X[0][iy];
}

int st_plate_ritz_matrices(const st_case *c, double k_w, double *K,
                           double *M, double *Mw, st_error *err)
{
    plate_ctx t;
    int rc = ctx_init(c, &t, err);
    if (rc)
        return rc;
    size_t n = t.n;
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < n; i++) {
            if (K)
                K[i + j * n] = k_entry(&t, k_w, i, j);
            if (M)
                M[i + j * n] = m_entry(&t, i, j, 0);
            if (Mw)
                Mw[i + j * n] = m_entry(&t, i, j, 1);
        }
    ctx_free(&t);
    return ST_OK;
}

void st_plate_ritz_free(st_plate_ritz *r)
{
    if (!r)
        return;
    free(r->omega2);
    free(r->coef);
    free(r->sym);
    free(r);
}

/* Unknowns of symmetry class cls (bit 0: w odd in ξ, bit 1: w odd in η). */
static size_t class_index(int p, int cls, size_t *idx)
{
    size_t q = (size_t)(p + 1), k = 0;
    int sx = cls & 1, sy = (cls >> 1) & 1;
    int px[3] = {sx, 1 - sx, sx}, py[3] = {sy, sy, 1 - sy};
    for (size_t f = 0; f < 3; f++)
        for (size_t m = 0; m < q; m++)
            for (size_t nn = 0; nn < q; nn++)
                if ((int)(m % 2) == px[f] && (int)(nn % 2) == py[f])
                    idx[k++] = f * q * q + m * q + nn;
    return k;
}

typedef struct {
    double w2;
    int cls;
    size_t col; /* column in the block's eigenvector matrix */
} mode_ref;

static int cmp_mode(const void *a, const void *b)
{
    double x = ((const mode_ref *)a)->w2, y = ((const mode_ref *)b)->w2;
    return (x > y) - (x < y);
}

/* The block mass is diagonal when its off-diagonal entries are rounding
 * next to the diagonal (|B_ij| <= DIAG_MASS_TOL sqrt(B_ii B_jj)): the
 * Legendre polynomials are orthogonal, so Gauss–Legendre gives zero up to
 * rounding (about 1e-17 of the diagonal).  Then D^{-1/2} K D^{-1/2} is the
 * standard problem and LAPACK's Cholesky and dsygst (0.37 G instructions of
 * the reference slab's two solves, callgrind) are not needed. */
#define DIAG_MASS_TOL 1e-12

static int mass_is_diagonal(const double *B, size_t nk)
{
    for (size_t j = 0; j < nk; j++) {
        if (!(B[j + j * nk] > 0.0))
            return 0;
        for (size_t i = 0; i < j; i++)
            if (fabs(B[i + j * nk]) >
                DIAG_MASS_TOL * sqrt(B[i + i * nk] * B[j + j * nk]))
                return 0;
    }
    return 1;
}

/* One symmetry block: assemble K and M over the unknowns idx[0..nk-1] and
 * find the eigenpairs with ω² <= omega2_max (all if infinite).  With a
 * diagonal mass (mass_is_diagonal, unless how is ST_PLATE_SOLVE_GENERAL)
 * by dsyevr of the scaled K, else by dsygvx on the pencil.  (dsyevr_2stage
 * for the eigenvalues only took 5 % more instructions than dsyevr on the
 * reference slab's blocks of about 400: its bulge chasing outweighs what
 * its dgemm-rich band reduction saves at this size.)
 * A, B are nk × nk scratch, Z receives the eigenvectors (M-normalised;
 * untouched for ST_PLATE_SOLVE_VALUES), ev the eigenvalues, *found their
 * number; iw has room for 2 nk integers.  K is positive semi-definite, so
 * any negative eigenvalue is rounding: the lower end of the search
 * interval is −omega2_max. */
static int solve_block(const plate_ctx *t, double k_w, double omega2_max,
                       int how, const size_t *idx, size_t nk, double *A,
                       double *B, double *Z, double *ev, lapack_int *iw,
                       size_t *found, st_error *err)
{
    /* each unknown's field and Legendre degrees, once (k_entry's and
     * m_entry's divisions were half of the assembly: 65 → 26 M
     * instructions for the reference slab's two solves) */
    size_t q = t->q, *fmn = malloc(3 * (nk ? nk : 1) * sizeof *fmn);
    if (!fmn)
        ST_ERROR(err, ST_ENOMEM, "plate: out of memory");
    for (size_t i = 0; i < nk; i++) {
        fmn[3 * i] = idx[i] / t->nb;
        fmn[3 * i + 1] = idx[i] % t->nb / q;
        fmn[3 * i + 2] = idx[i] % q;
    }
    for (size_t j = 0; j < nk; j++) {
        const size_t *cj = fmn + 3 * j;
        for (size_t i = 0; i <= j; i++) {
            const size_t *ci = fmn + 3 * i;
            size_t ix = ci[1] + cj[1] * q, iy = ci[2] + cj[2] * q;
            A[i + j * nk] = k_entry_at(t, k_w, ci[0], cj[0], ix, iy);
            B[i + j * nk] = ci[0] != cj[0] ? 0.0
                            : (ci[0] == 0 ? t->sec.mu : t->sec.rot_inertia) *
                                  t->X.X[0][ix] * t->Y.X[0][iy];
        }
    }
    free(fmn);
    lapack_int m = 0, ln = (lapack_int)nk, info;
    char range = isfinite(omega2_max) ? 'V' : 'A';
    /* abstol = 2 safe-min: eigenvalues to full relative accuracy. */
    double abstol = 2.0 * LAPACKE_dlamch('S');
    if (how != ST_PLATE_SOLVE_GENERAL && mass_is_diagonal(B, nk)) {
        /* D^{-1/2} into B's first column: below its (0, 0) entry (read
         * first) it is the lower triangle, which the assembly leaves
         * unused, and no other diagonal entry lies in it */
        double *s = B;
        for (size_t i = 0; i < nk; i++)
            s[i] = 1.0 / sqrt(B[i + i * nk]);
        for (size_t j = 0; j < nk; j++)
            for (size_t i = 0; i <= j; i++)
                A[i + j * nk] *= s[i] * s[j];
        info = LAPACKE_dsyevr(LAPACK_COL_MAJOR,
                              how == ST_PLATE_SOLVE_VALUES ? 'N' : 'V', range,
                              'U', ln, A, ln, -omega2_max, omega2_max, 0, 0,
                              abstol, &m, ev, Z, ln, iw);
        if (info != 0)
            ST_ERROR(err, ST_ESING, "plate: dsyevr failed (info %d)",
                     (int)info);
        if (how != ST_PLATE_SOLVE_VALUES)
            for (size_t k = 0; k < (size_t)m; k++)
                for (size_t i = 0; i < nk; i++)
                    Z[i + k * nk] *= s[i];
    } else {
        info = LAPACKE_dsygvx(LAPACK_COL_MAJOR, 1,
                              how == ST_PLATE_SOLVE_VALUES ? 'N' : 'V', range,
                              'U', ln, A, ln, B, ln, -omega2_max, omega2_max,
                              0, 0, abstol, &m, ev, Z, ln, iw);
        if (info != 0)
            ST_ERROR(err, ST_ESING, "plate: dsygvx failed (info %d)",
                     (int)info);
    }
    *found = (size_t)m;
    return ST_OK;
}

int st_plate_ritz_solve(const st_case *c, double k_w, double omega2_max,
                        st_plate_ritz **out, st_error *err)
{
    return st_plate_ritz_solve_how(c, k_w, omega2_max, ST_PLATE_SOLVE_FAST,
                                   out, err);
}

int st_plate_ritz_solve_how(const st_case *c, double k_w, double omega2_max,
                            int how, st_plate_ritz **out, st_error *err)
{
    *out = NULL;
    plate_ctx t;
    int rc = ctx_init(c, &t, err);
    if (rc)
        return rc;
    int p = c->slab.basis_order, vectors = how != ST_PLATE_SOLVE_VALUES;
    size_t n = t.n, nk[4], nf[4];
    double *Z[4] = {0}, *ev[4] = {0};
    size_t *idx[4] = {0};
    double *A = malloc(n * n / 2 * sizeof *A), *B = malloc(n * n / 2 * sizeof *B);
    lapack_int *iw = malloc(2 * n * sizeof *iw);
    mode_ref *ref = malloc(n * sizeof *ref);
    st_plate_ritz *r = calloc(1, sizeof *r);
    if (!A || !B || !iw || !ref || !r) {
        rc = ST_ERROR_SET(err, ST_ENOMEM, "plate: out of memory (n = %zu)", n);
        goto done;
    }
    size_t nsel = 0;
    for (int cls = 0; cls < 4; cls++) {
        idx[cls] = malloc(n * sizeof *idx[cls]);
        if (!idx[cls]) {
            rc = ST_ERROR_SET(err, ST_ENOMEM, "plate: out of memory");
            goto done;
        }
        nk[cls] = class_index(p, cls, idx[cls]);
        Z[cls] = malloc((vectors ? nk[cls] : 1) * nk[cls] * sizeof *Z[cls]);
        ev[cls] = malloc(nk[cls] * sizeof *ev[cls]);
        if (!Z[cls] || !ev[cls]) {
            rc = ST_ERROR_SET(err, ST_ENOMEM, "plate: out of memory");
            goto done;
        }
        if ((rc = solve_block(&t, k_w, omega2_max, how, idx[cls], nk[cls], A,
                              B, Z[cls], ev[cls], iw, &nf[cls], err)))
            goto done;
        for (size_t k = 0; k < nf[cls]; k++)
            ref[nsel++] = (mode_ref){fmax(ev[cls][k], 0.0), cls, k};
    }
    qsort(ref, nsel, sizeof *ref, cmp_mode);
    r->p = p;
    r->length = t.sec.length;
    r->width = t.sec.width;
    r->n = n;
    r->n_modes = nsel;
    r->omega2 = malloc((nsel ? nsel : 1) * sizeof *r->omega2);
    r->sym = malloc((nsel ? nsel : 1) * sizeof *r->sym);
    r->coef = vectors ? calloc((nsel ? nsel : 1) * n, sizeof *r->coef) : NULL;
    if (!r->omega2 || !r->sym || (vectors && !r->coef)) {
        rc = ST_ERROR_SET(err, ST_ENOMEM, "plate: out of memory");
        goto done;
    }
    for (size_t i = 0; i < nsel; i++) {
        int cls = ref[i].cls;
        r->omega2[i] = ref[i].w2;
        r->sym[i] = cls;
        if (!vectors)
            continue;
        const double *z = Z[cls] + ref[i].col * nk[cls];
        for (size_t k = 0; k < nk[cls]; k++)
            r->coef[idx[cls][k] + i * n] = z[k];
    }
done:
    free(A);
    free(B);
    free(iw);
    free(ref);
    for (int cls = 0; cls < 4; cls++) {
        free(Z[cls]);
        free(ev[cls]);
        free(idx[cls]);
    }
    ctx_free(&t);
    if (rc)
        st_plate_ritz_free(r);
    else
        *out = r;
    return rc;
}

double st_plate_ritz_w(const st_plate_ritz *r, const double *coef, double x,
                       double y)
{
    double Px[61], Py[61], w = 0.0;
    size_t q = (size_t)(r->p + 1);
    /* Points are inside the plate, so GSL cannot fail here. */
    st_plate_legendre(r->p, fmin(fmax(2.0 * x / r->length - 1.0, -1.0), 1.0),
                      Px);
    st_plate_legendre(r->p, fmin(fmax(2.0 * y / r->width, -1.0), 1.0), Py);
    for (size_t m = 0; m < q; m++) {
        double s = 0.0;
        for (size_t nn = 0; nn < q; nn++)
            s += coef[m * q + nn] * Py[nn];
        w += Px[m] * s;
    }
    return w;
}

/* mw = Φᵀ M_w Φ over the w unknowns (the only ones M_w touches), by two
 * dgemm (the loops they replace took 0.27 G instructions for the
 * reference slab's 99 modes of 625 w unknowns, the dgemm 0.02 G; the sums
 * in another order: mw to rounding). */
static int project_mw(const st_case *c, const st_plate_ritz *r, double *mw,
                      st_error *err)
{
    plate_ctx t;
    int rc = ctx_init(c, &t, err);
    if (rc)
        return rc;
    size_t n = r->n, nb = t.nb, nm = r->n_modes;
    double *Mw = malloc(nb * nb * sizeof *Mw);
    double *T = malloc(nb * (nm ? nm : 1) * sizeof *T);
    if (!Mw || !T) {
        rc = ST_ERROR_SET(err, ST_ENOMEM, "plate: out of memory (M_w)");
        goto done;
    }
    for (size_t b = 0; b < nb; b++)
        for (size_t a = 0; a < nb; a++)
            Mw[a + b * nb] = m_entry(&t, a, b, 1);
    if (nm > 0) {
        int ib = (int)nb, im = (int)nm, in = (int)n;
        cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, ib, im, ib,
                    1.0, Mw, ib, r->coef, in, 0.0, T, ib);
        cblas_dgemm(CblasColMajor, CblasTrans, CblasNoTrans, im, im, ib, 1.0,
                    r->coef, in, T, ib, 0.0, mw, im);
    }
done:
    free(Mw);
    free(T);
    ctx_free(&t);
    return rc;
}

static int plate_free(const st_case *c, const double *xy, size_t n_pts,
                      size_t max_modes, st_bed_modes **out, st_error *err);

/* The library's own call: every mode up to f_max (the whole basis with
 * f_max = INFINITY), no limit on their number. */
int st_bed_plate_free_modes(const st_case *c, st_bed_modes **out, st_error *err)
{
    return plate_free(c, NULL, 0, (size_t)-1, out, err);
}

/* w of every mode of r at the n_pts points appended to m's grid. */
static int sample_points(const st_plate_ritz *r, const double *xy,
                         size_t n_pts, st_bed_modes *m, st_error *err)
{
    int rc = st_bed_grid_extend(m, xy, n_pts, err);
    if (rc)
        return rc;
    size_t g0 = m->n_grid - n_pts;
    for (size_t i = 0; i < r->n_modes; i++)
        for (size_t k = 0; k < n_pts; k++)
            m->grid_shape[g0 + k + i * m->n_grid] =
                st_plate_ritz_w(r, r->coef + i * r->n, xy[2 * k],
                                xy[2 * k + 1]);
    return ST_OK;
}

/* The track's bed from a case: at most ST_BED_MAX_MODES modes. */
int st_bed_plate_free_modes_at(const st_case *c, const double *xy, size_t n_pts,
                         st_bed_modes **out, st_error *err)
{
    return plate_free(c, xy, n_pts, ST_BED_MAX_MODES, out, err);
}

static int plate_free(const st_case *c, const double *xy, size_t n_pts,
                      size_t max_modes, st_bed_modes **out, st_error *err)
{
    *out = NULL;
    if (c->slab.fasteners < 1)
        ST_ERROR(err, ST_EINVAL, "plate: %d fasteners per unit",
                 c->slab.fasteners);
    if (!(c->slab.f_max > 0.0))
        ST_ERROR(err, ST_EINVAL, "plate: f_max %g Hz must be > 0",
                 c->slab.f_max);
    double wmax = 2.0 * M_PI * c->slab.f_max;
    /* the basis check at start-up may have solved this plate already */
    st_plate_ritz *r = st_plate_memo_take(c, 0.0, wmax * wmax);
    int rc = r ? ST_OK : st_plate_ritz_solve(c, 0.0, wmax * wmax, &r, err);
    if (rc)
        return rc;
    size_t nm = r->n_modes;
    if (nm > max_modes) {
        st_plate_ritz_free(r);
        ST_ERROR(err, ST_EINVAL, "slab.f_max = %g Hz: %zu plate modes below "
                 "it, more than the %d a unit may carry (the cost of every "
                 "receptance grows with them; the basis of slab.basis_order "
                 "= %d holds %zu): lower slab.f_max", c->slab.f_max, nm,
                 ST_BED_MAX_MODES, c->slab.basis_order,
                 st_plate_ritz_size(c->slab.basis_order));
    }
    st_bed_modes *m = st_bed_modes_alloc(nm, 2 * (size_t)c->slab.fasteners, 1);
    if (!m) {
        st_plate_ritz_free(r);
        ST_ERROR(err, ST_ENOMEM, "plate: out of memory (%zu modes)", nm);
    }
    for (size_t i = 0; i < nm; i++) {
        m->omega2[i] = r->omega2[i];
        m->eta_omega2[i] = 0.0;
        m->modal_mass[i] = 1.0;
        m->zeta[i] = c->slab.damping_ratio;
    }
    m->supported = 0;
    rc = st_plate_sample(c, r, m, err);
    if (!rc && n_pts)
        rc = sample_points(r, xy, n_pts, m, err);
    if (!rc)
        rc = project_mw(c, r, m->mw, err);
    st_plate_ritz_free(r);
    if (rc)
        st_bed_modes_free(m);
    else
        *out = m;
    return rc;
}

/* Sorted frequencies (Hz) of the free plate with basis order p up to
 * f_max; *n of them.  park: the solution is the one the bed build of c
 * solves (p = slab.basis_order, f_max = slab.f_max): keep it for that
 * build (plate_memo.c) instead of freeing it. */
static int plate_freqs(const st_case *c0, int p, double f_max, int park,
                       double **f, size_t *n, st_error *err)
{
    st_case c = *c0;
    c.slab.basis_order = p;
    double w = 2.0 * M_PI * f_max;
    /* only p's solve, parked for the bed build, needs the shapes */
    st_plate_ritz *r = park ? st_plate_memo_take(&c, 0.0, w * w) : NULL;
    int rc = r ? ST_OK
               : st_plate_ritz_solve_how(&c, 0.0, w * w,
                                         park ? ST_PLATE_SOLVE_FAST
                                              : ST_PLATE_SOLVE_VALUES,
                                         &r, err);
    if (rc)
        return rc;
    *n = r->n_modes;
    *f = malloc((*n ? *n : 1) * sizeof **f);
    if (!*f) {
        st_plate_ritz_free(r);
        ST_ERROR(err, ST_ENOMEM, "plate: out of memory");
    }
    for (size_t i = 0; i < *n; i++)
        (*f)[i] = sqrt(r->omega2[i]) / (2.0 * M_PI);
    if (park)
        st_plate_memo_park(&c, 0.0, w * w, r);
    else
        st_plate_ritz_free(r);
    return ST_OK;
}

int st_plate_basis_check(const st_case *c, double tol, st_plate_check *out,
                         st_error *err)
{
    return st_plate_basis_check_given(c, tol, NULL, NULL, out, err);
}

int st_plate_basis_check_given(const st_case *c, double tol,
                               const st_bed_modes *(*free_set)(void *ctx),
                               void *ctx, st_plate_check *out, st_error *err)
{
    if (!c || !out)
        ST_ERROR(err, ST_EINVAL, "st_plate_basis_check: NULL argument");
    if (c->slab.model != ST_BED_PLATE)
        ST_ERROR(err, ST_EINVAL, "st_plate_basis_check: the bed is not a "
                 "plate");
    if (!(c->slab.f_max > 0.0) || !isfinite(c->slab.f_max) || !(tol > 0.0))
        ST_ERROR(err, ST_EINVAL, "st_plate_basis_check: f_max %g Hz, "
                 "tolerance %g", c->slab.f_max, tol);
    int p = c->slab.basis_order, q = p >= 4 ? p - 2 : p + 2;
    double *fp = NULL, *fq = NULL;
    size_t np = 0, nq = 0;
    /* q's frequencies lie above p's (p - 2) or below (p + 2): room above;
     * solved first, so that a caller's set can arrive meanwhile */
    int rc = plate_freqs(c, q, 1.5 * c->slab.f_max, 0, &fq, &nq, err);
    const st_bed_modes *m = !rc && free_set ? free_set(ctx) : NULL;
    if (!rc && m) { /* p's frequencies are the set's */
        if (m->supported || m->base)
            rc = ST_ERROR_SET(err, ST_EINVAL, "st_plate_basis_check: the "
                              "given set is not the plate's free-free one");
        else if (!(fp = malloc((m->n_modes ? m->n_modes : 1) * sizeof *fp)))
            rc = ST_ERROR_SET(err, ST_ENOMEM, "plate: out of memory");
        for (size_t i = 0; !rc && i < m->n_modes; i++)
            fp[i] = sqrt(m->omega2[i]) / (2.0 * M_PI);
        np = m->n_modes;
    } else if (!rc) { /* p's solve is the bed build's: parked for it
                       * (plate_memo.c) */
        rc = plate_freqs(c, p, c->slab.f_max, 1, &fp, &np, err);
    }
    if (!rc) {
        *out = (st_plate_check){.p = p, .q = q, .n_modes = np};
        int ok = 1;
        /* the three rigid-body modes are exactly in every basis */
        for (size_t i = 3; i < np; i++) {
            double d = i < nq ? fabs(fq[i] - fp[i]) / fp[i] : INFINITY;
            if (d > out->max_diff)
                out->max_diff = d, out->f_worst = fp[i];
            ok = ok && d <= tol;
            if (ok)
                out->resolved_hz = fp[i];
        }
    }
    free(fp);
    free(fq);
    return rc;
}
