/* src/bed/bed_support.c — a free–free track-bed unit put on the isolating
 * layer, exactly within its modal basis (MODEL.md §3).
 *
 * The Winkler layer resists w only, so its stiffness is (k_g/μ) M_w.  In
 * the basis of the retained free–free modes Φ (scaled to unit modal mass)
 * the supported problem is the small standard eigenproblem
 *     (Λ_free + (k_g/μ) Φᵀ M_w Φ) q = ω² q,
 * exact within the subspace spanned by Φ: the supported modes are Φ Q.
 * The layer's hysteretic share of mode i's stiffness is
 * η_g (k_g/μ) q_iᵀ Φᵀ M_w Φ q_i.  When Φᵀ M_w Φ is not known (mw = NULL:
 * thin models without rotary inertia, where M_w = M, and mode files) the
 * modes keep their shapes and shift, ω² + k_g/μ, with η_g k_g/μ. */
#include <complex.h>
#include <lapacke.h>
#include <cblas.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bed_impl.h"

static int copy_grid(const st_bed_modes *f, st_bed_modes *s, st_error *err)
{
    s->n_grid = f->n_grid;
    if (!f->n_grid || !f->grid_xy || !f->grid_shape) {
        s->n_grid = 0;
        return ST_OK;
    }
    size_t nm = f->n_modes ? f->n_modes : 1;
    s->grid_xy = malloc(2 * f->n_grid * sizeof *s->grid_xy);
    s->grid_shape = malloc(f->n_grid * nm * sizeof *s->grid_shape);
    if (!s->grid_xy || !s->grid_shape)
        ST_ERROR(err, ST_ENOMEM, "support: out of memory (grid)");
    memcpy(s->grid_xy, f->grid_xy, 2 * f->n_grid * sizeof *s->grid_xy);
    memcpy(s->grid_shape, f->grid_shape,
           f->n_grid * f->n_modes * sizeof *s->grid_shape);
    return ST_OK;
}

/* Thin models and files: same shapes, ω² + k_g/μ. */
static int shift_only(const st_bed_modes *f, double kmu, double eta_g,
                      double zeta, st_bed_modes *s, st_error *err)
{
    size_t nm = f->n_modes, nn = f->n_nodes;
    memcpy(s->shape, f->shape, nn * nm * sizeof *s->shape);
    memcpy(s->peak, f->peak, nm * sizeof *s->peak);
    memcpy(s->modal_mass, f->modal_mass, nm * sizeof *s->modal_mass);
    memcpy(s->label, f->label, nm * sizeof *s->label);
    for (size_t i = 0; i < nm; i++) {
        s->omega2[i] = f->omega2[i] + kmu;
        s->eta_omega2[i] = eta_g * kmu;
        s->zeta[i] = zeta;
    }
    return copy_grid(f, s, err);
}

/* dst (rows × nc) = src (rows × nk) diag(scale) Q, Q nk × nc with leading
 * dimension ldq (scale NULL: the identity): one dgemm, on diag(scale) Q
 * formed in a scratch when there is a scale (the triple loop it replaces
 * was 28 M instructions a study design on the reference plate's grid).
 * ST_ENOMEM if the scratch cannot be allocated. */
static int combine_ld(const double *src, size_t rows, size_t nk,
                      const double *scale, const double *Q, size_t ldq,
                      size_t nc, double *dst, st_error *err)
{
    if (rows == 0 || nc == 0)
        return ST_OK;
    if (nk == 0) {
        memset(dst, 0, rows * nc * sizeof *dst);
        return ST_OK;
    }
    double *sq = NULL;
    if (scale) {
        if (!(sq = malloc(nk * nc * sizeof *sq)))
            ST_ERROR(err, ST_ENOMEM, "support: out of memory (%zu x %zu)", nk,
                     nc);
        for (size_t j = 0; j < nc; j++)
            for (size_t k = 0; k < nk; k++)
                sq[k + j * nk] = scale[k] * Q[k + j * ldq];
    }
    cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, (int)rows, (int)nc,
                (int)nk, 1.0, src, (int)rows, sq ? sq : Q,
                (int)(sq ? nk : ldq), 0.0, dst, (int)rows);
    free(sq);
    return ST_OK;
}

/* dst (rows × nm) = src (rows × nm) diag(scale) Q; Q is nm × nm. */
static int combine(const double *src, size_t rows, size_t nm,
                   const double *scale, const double *Q, double *dst,
                   st_error *err)
{
    return combine_ld(src, rows, nm, scale, Q, nm, nm, dst, err);
}

static double col_peak(const double *a, size_t rows)
{
    double p = 0.0;
    for (size_t r = 0; r < rows; r++)
        p = fmax(p, fabs(a[r]));
    return p;
}

/* Supported mode i of unit modal mass: ω² (rounding below 0 clamped), its
 * hysteretic share, ζ, and the peak over the grid (or the nodes). */
static void set_mode(st_bed_modes *s, size_t i, double w2, double eta_w2,
                     double zeta)
{
    size_t nn = s->n_nodes;
    s->omega2[i] = fmax(w2, 0.0);
    s->eta_omega2[i] = eta_w2;
    s->modal_mass[i] = 1.0;
    s->zeta[i] = zeta;
    s->peak[i] = s->n_grid ? col_peak(s->grid_shape + i * s->n_grid, s->n_grid)
                           : col_peak(s->shape + i * nn, nn);
}

/* Thick models: the modal-basis eigenproblem of the header comment. */
static int modal_solve(const st_bed_modes *f, double kmu, double eta_g,
                       double zeta, st_bed_modes *s, st_error *err)
{
    size_t nm = f->n_modes, nn = f->n_nodes;
    double *A = malloc(nm * nm * sizeof *A), *ev = malloc(nm * sizeof *ev);
    double *sc = malloc(nm * sizeof *sc);
    if (!A || !ev || !sc) {
        free(A);
        free(ev);
        free(sc);
        ST_ERROR(err, ST_ENOMEM, "support: out of memory (%zu modes)", nm);
    }
    /* Scale to unit modal mass: φ/√m_i (a no-op for mass-normalised sets). */
    for (size_t i = 0; i < nm; i++)
        sc[i] = 1.0 / sqrt(f->modal_mass[i]);
    for (size_t j = 0; j < nm; j++)
        for (size_t i = 0; i < nm; i++)
            A[i + j * nm] = kmu * f->mw[i + j * nm] * sc[i] * sc[j] +
                            (i == j ? f->omega2[i] : 0.0);
    lapack_int info = LAPACKE_dsyevd(LAPACK_COL_MAJOR, 'V', 'U',
                                     (lapack_int)nm, A, (lapack_int)nm, ev);
    int rc = ST_OK;
    if (info != 0) {
        rc = ST_ERROR_SET(err, ST_ESING, "support: dsyevd failed (info %d)",
                          (int)info);
        goto done;
    }
    if ((rc = combine(f->shape, nn, nm, sc, A, s->shape, err)))
        goto done;
    if ((rc = copy_grid(f, s, err)))
        goto done;
    if (s->n_grid &&
        (rc = combine(f->grid_shape, s->n_grid, nm, sc, A, s->grid_shape, err)))
        goto done;
    for (size_t i = 0; i < nm; i++) {
        const double *qi = A + i * nm;
        double qmq = 0.0, big = -1.0;
        size_t arg = 0;
        for (size_t k = 0; k < nm; k++) {
            double t = 0.0;
            for (size_t l = 0; l < nm; l++)
                t += f->mw[k + l * nm] * sc[k] * sc[l] * qi[l];
            qmq += qi[k] * t;
            if (fabs(qi[k]) > big) {
                big = fabs(qi[k]);
                arg = k;
            }
        }
        set_mode(s, i, ev[i], eta_g * kmu * qmq, zeta);
        memcpy(s->label[i], f->label[arg], sizeof s->label[i]);
    }
done:
    free(A);
    free(ev);
    free(sc);
    return rc;
}

/* With a baseplate on its foundation (foundation.c): slab modes q_s and
 * baseplate modes q_b, both unit modal mass, one coupled problem
 *     [Λ_s + k_g C_ss    −k_g C_sb              ] q = ω² q,
 *     [−k_g C_bs         Λ_b + k_g C_bb + k_f C_f]
 * C_ss = Φᵀ M_w Φ / μ (as without the foundation), the rest from the base.
 * The hysteretic share of mode i is η_g (layer energy) + η_f (foundation
 * energy), the diagonal of the loss matrices in the coupled modes, as the
 * layer's share is without the foundation. */
static int coupled_solve(const st_bed_modes *f, double k_g, double mu,
                         double eta_g, double zeta, st_bed_modes *s,
                         st_error *err)
{
    const st_bed_base *b = f->base;
    size_t ns = f->n_modes, nb = b->nb, n = ns + nb, nn = f->n_nodes;
    double *A = malloc(n * n * sizeof *A), *ev = malloc(n * sizeof *ev);
    double *L = malloc(n * n * sizeof *L), *sc = malloc((ns ? ns : 1) * sizeof *sc);
    int rc = ST_OK;
    if (!A || !ev || !L || !sc) {
        rc = ST_ERROR_SET(err, ST_ENOMEM, "support: out of memory (%zu "
                          "modes)", n);
        goto done;
    }
    for (size_t i = 0; i < ns; i++)
        sc[i] = 1.0 / sqrt(f->modal_mass[i]);
    /* L: the layer's stiffness per k_g; A = Λ + k_g L + k_f C_f */
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < n; i++) {
            double l;
            if (i < ns && j < ns)
                l = (f->mw ? f->mw[i + j * ns] * sc[i] * sc[j]
                           : (i == j ? 1.0 : 0.0)) / mu;
            else if (i < ns)
                l = -b->csb[i + (j - ns) * ns] * sc[i];
            else if (j < ns)
                l = -b->csb[j + (i - ns) * ns] * sc[j];
            else
                l = b->cbb[(i - ns) + (j - ns) * nb];
            L[i + j * n] = l;
            A[i + j * n] = k_g * l;
        }
    for (size_t i = 0; i < ns; i++)
        A[i + i * n] += f->omega2[i];
    for (size_t j = 0; j < nb; j++)
        for (size_t i = 0; i < nb; i++)
            A[(ns + i) + (ns + j) * n] +=
                b->k_f * b->cf[i + j * nb] + (i == j ? b->omega2[i] : 0.0);
    lapack_int info = LAPACKE_dsyevd(LAPACK_COL_MAJOR, 'V', 'U',
                                     (lapack_int)n, A, (lapack_int)n, ev);
    if (info != 0) {
        rc = ST_ERROR_SET(err, ST_ESING, "support: dsyevd failed on the "
                          "slab and baseplate (info %d)", (int)info);
        goto done;
    }
    /* slab part of the shapes at the nodes and on the grid */
    if ((rc = combine_ld(f->shape, nn, ns, sc, A, n, n, s->shape, err)))
        goto done;
    if (f->n_grid && f->grid_xy && f->grid_shape) {
        s->n_grid = f->n_grid;
        s->grid_xy = malloc(2 * f->n_grid * sizeof *s->grid_xy);
        s->grid_shape = malloc(f->n_grid * n * sizeof *s->grid_shape);
        if (!s->grid_xy || !s->grid_shape) {
            rc = ST_ERROR_SET(err, ST_ENOMEM, "support: out of memory (grid)");
            goto done;
        }
        memcpy(s->grid_xy, f->grid_xy, 2 * f->n_grid * sizeof *s->grid_xy);
        if ((rc = combine_ld(f->grid_shape, s->n_grid, ns, sc, A, n, n,
                             s->grid_shape, err)))
            goto done;
    }
    /* baseplate part on its grid */
    s->n_base = b->n_grid;
    s->base_xy = malloc((b->n_grid ? 2 * b->n_grid : 1) * sizeof *s->base_xy);
    s->base_shape = malloc((b->n_grid ? b->n_grid * n : 1) *
                           sizeof *s->base_shape);
    if (!s->base_xy || !s->base_shape) {
        rc = ST_ERROR_SET(err, ST_ENOMEM, "support: out of memory "
                          "(baseplate grid)");
        goto done;
    }
    memcpy(s->base_xy, b->grid_xy, 2 * b->n_grid * sizeof *s->base_xy);
    if ((rc = combine_ld(b->grid_shape, b->n_grid, nb, NULL, A + ns, n, n,
                         s->base_shape, err)))
        goto done;
    for (size_t i = 0; i < n; i++) {
        const double *qi = A + i * n;
        double layer = 0.0, found = 0.0, big = -1.0;
        size_t arg = 0;
        for (size_t k = 0; k < n; k++) {
            double t = 0.0;
            for (size_t l = 0; l < n; l++)
                t += L[k + l * n] * qi[l];
            layer += qi[k] * t;
            if (k >= ns) {
                double u = 0.0;
                for (size_t l = 0; l < nb; l++)
                    u += b->cf[(k - ns) + l * nb] * qi[ns + l];
                found += qi[k] * u;
            }
            if (fabs(qi[k]) > big) {
                big = fabs(qi[k]);
                arg = k;
            }
        }
        set_mode(s, i, ev[i], eta_g * k_g * layer + b->eta_f * b->k_f * found,
                 zeta);
        if (arg < ns)
            memcpy(s->label[i], f->label[arg], sizeof s->label[i]);
        else
            snprintf(s->label[i], sizeof s->label[i], "baseplate-%.21s",
                     b->label[arg - ns]);
    }
done:
    free(A);
    free(ev);
    free(L);
    free(sc);
    return rc;
}

int st_bed_support(const st_bed_modes *f, double k_g, double eta_g,
                   double mu, double zeta, st_bed_modes **out, st_error *err)
{
    *out = NULL;
    if (!f)
        ST_ERROR(err, ST_EINVAL, "support: no free–free modes");
    if (!(k_g >= 0.0) || !(mu > 0.0) || !(eta_g >= 0.0) || !(zeta >= 0.0) ||
        !isfinite(k_g) || !isfinite(mu))
        ST_ERROR(err, ST_EINVAL, "support: need k_g >= 0 (%g Pa/m), μ > 0 "
                 "(%g kg/m²), η_g >= 0 (%g), ζ >= 0 (%g)", k_g, mu, eta_g,
                 zeta);
    for (size_t i = 0; i < f->n_modes; i++)
        if (!(f->modal_mass[i] > 0.0) || !isfinite(f->omega2[i]))
            ST_ERROR(err, ST_EINVAL, "support: mode %zu has modal mass %g, "
                     "ω² %g", i + 1, f->modal_mass[i], f->omega2[i]);
    if (f->base && f->base->ns != f->n_modes)
        ST_ERROR(err, ST_EINVAL, "support: the baseplate was coupled to %zu "
                 "slab modes, the set has %zu", f->base->ns, f->n_modes);
    size_t n = f->n_modes + (f->base ? f->base->nb : 0);
    st_bed_modes *s = st_bed_modes_alloc(n, f->n_nodes, 0);
    if (!s)
        ST_ERROR(err, ST_ENOMEM, "support: out of memory (%zu modes)", n);
    double kmu = k_g / mu;
    int rc = f->base ? coupled_solve(f, k_g, mu, eta_g, zeta, s, err)
             : f->mw && f->n_modes
                 ? modal_solve(f, kmu, eta_g, zeta, s, err)
                 : shift_only(f, kmu, eta_g, zeta, s, err);
    s->supported = 1;
    if (rc)
        st_bed_modes_free(s);
    else
        *out = s;
    return rc;
}
