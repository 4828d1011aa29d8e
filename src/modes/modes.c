/* src/modes/modes.c — the mode table of the coupled model: the
 * undamped modes, the damped modes in their basis, kinetic-energy fractions
 * and labels (docs/MODES.md).
 *
 * Energy fractions: the mass matrix is block diagonal by part (the pads and
 * the contact spring are massless), so the kinetic energy of a complex
 * mode ψ splits exactly into ψ_sᴴ M_ss ψ_s per part s (wheel; rail with
 * baseplates; track bed); the fractions are these over ψᴴ M ψ.
 *
 * Labels, in this order of precedence (thresholds in modes_impl.h):
 *  - the wheel's share e_wheel >= ST_LABEL_E_WHEEL and the rail at the
 *    contact moving with the wheel, Re(w_rail/w_wheel) >= 1/2: the P2
 *    family (wheel and rail in phase on the track stiffness).  With
 *    e_bed >= ST_LABEL_E_BED_SPLIT the P2 mode shares its energy with a
 *    track-bed mode: P2-inphase if the bed under the fasteners of the
 *    wheel's unit moves with the rail (Re Σ_j conj(w_rail,j) w_bed,j > 0),
 *    else P2-antiphase; otherwise P2;
 *  - e_wheel >= ST_LABEL_E_WHEEL, wheel against rail, Re(w_rail/w_wheel)
 *    < 0: P1 (on the contact spring);
 *  - e_bed >= ST_LABEL_DOMINANT: bed-<label of the bed mode carrying most
 *    of the bed's kinetic energy>, e.g. bed-bounce, bed-bending-2;
 *  - e_rail >= ST_LABEL_DOMINANT: rail; then, among the rail modes with
 *    |f − f_pp| <= ST_LABEL_PP_BAND f_pp (f_pp: closed-form pinned–pinned
 *    frequency of one span), pinned-pinned for those whose rms deflection
 *    at the fastener nodes is below ST_LABEL_PP_NODES times the rms over
 *    all rail nodes, and for the one with the smallest such ratio if it is
 *    below 1;
 *  - otherwise mixed. */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cblas.h>

#include "modes_impl.h"

void st_modes_free(st_modes *s)
{
    if (!s)
        return;
    free(s->freq_hz);
    free(s->damping_ratio);
    free(s->e_wheel);
    free(s->e_rail);
    free(s->e_bed);
    free(s->shape);
    free(s->label);
    free(s);
}

static st_modes *modes_alloc(size_t n_dof, size_t k)
{
    st_modes *s = calloc(1, sizeof *s);
    if (!s)
        return NULL;
    size_t kk = k ? k : 1;
    s->n_modes = k;
    s->n_dof = n_dof;
    s->freq_hz = malloc(kk * sizeof *s->freq_hz);
    s->damping_ratio = malloc(kk * sizeof *s->damping_ratio);
    s->e_wheel = malloc(kk * sizeof *s->e_wheel);
    s->e_rail = malloc(kk * sizeof *s->e_rail);
    s->e_bed = malloc(kk * sizeof *s->e_bed);
    s->shape = malloc(n_dof * kk * sizeof *s->shape);
    s->label = calloc(kk, sizeof *s->label);
    if (!s->freq_hz || !s->damping_ratio || !s->e_wheel || !s->e_rail ||
        !s->e_bed || !s->shape || !s->label) {
        st_modes_free(s);
        return NULL;
    }
    return s;
}

/* Ψ = X Y (n × k complex) from real X (n × m) and complex Y (m × k). */
static int expand(size_t n, size_t m, size_t k, const double *X,
                  const double complex *Y, double complex *P)
{
    double *yr = malloc(m * k * sizeof *yr), *yi = malloc(m * k * sizeof *yi);
    double *pr = malloc(n * k * sizeof *pr), *pi = malloc(n * k * sizeof *pi);
    int bad = !yr || !yi || !pr || !pi;
    if (!bad) {
        for (size_t i = 0; i < m * k; i++) {
            yr[i] = creal(Y[i]);
            yi[i] = cimag(Y[i]);
        }
        cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, (int)n, (int)k,
                    (int)m, 1.0, X, (int)n, yr, (int)m, 0.0, pr, (int)n);
        cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, (int)n, (int)k,
                    (int)m, 1.0, X, (int)n, yi, (int)m, 0.0, pi, (int)n);
        for (size_t i = 0; i < n * k; i++)
            P[i] = pr[i] + I * pi[i];
    }
    free(yr);
    free(yi);
    free(pr);
    free(pi);
    return bad;
}

/* y = M x for k columns (ld n): dsymm on the leading block [0, nc), the
 * diagonal tail (the bed's modal coordinates, the wheel) entry by entry. */
static void mass_times(const st_cmodel *cm, size_t nc, size_t k,
                       const double *x, double *y)
{
    size_t n = cm->n;
    if (nc > 0)
        cblas_dsymm(CblasColMajor, CblasLeft, CblasUpper, (int)nc, (int)k, 1.0,
                    cm->M, (int)n, x, (int)n, 0.0, y, (int)n);
    for (size_t r = 0; r < k; r++)
        for (size_t i = nc; i < n; i++)
            y[i + r * n] = cm->M[i + i * n] * x[i + r * n];
}

/* Energies e = xᴴ M x by part of every shape, then the shapes scaled to a
 * largest entry of 1 (real).  Real shapes (the undamped modes) skip the
 * imaginary product: it is zero. */
static int energies(const st_cmodel *cm, st_modes *s)
{
    size_t n = cm->n, k = s->n_modes, nc = st_eig_lumped_tail(n, cm->M);
    double *pr = malloc(n * k * sizeof *pr), *pi = malloc(n * k * sizeof *pi);
    double *mr = malloc(n * k * sizeof *mr), *mi = malloc(n * k * sizeof *mi);
    int bad = !pr || !pi || !mr || !mi;
    if (!bad) {
        int real = 1;
        for (size_t i = 0; i < n * k; i++) {
            pr[i] = creal(s->shape[i]);
            pi[i] = cimag(s->shape[i]);
            real = real && pi[i] == 0.0;
        }
        mass_times(cm, nc, k, pr, mr);
        if (real)
            memset(mi, 0, n * k * sizeof *mi);
        else
            mass_times(cm, nc, k, pi, mi);
        for (size_t r = 0; r < k; r++) {
            double e[3] = {0.0, 0.0, 0.0}, big = -1.0;
            size_t arg = 0;
            for (size_t i = 0; i < n; i++) {
                size_t q = i + r * n;
                e[cm->part[i]] += pr[q] * mr[q] + pi[q] * mi[q];
                if (cabs(s->shape[q]) > big) {
                    big = cabs(s->shape[q]);
                    arg = q;
                }
            }
            double tot = e[0] + e[1] + e[2];
            s->e_wheel[r] = e[ST_CM_WHEEL] / tot;
            s->e_rail[r] = e[ST_CM_RAIL] / tot;
            s->e_bed[r] = e[ST_CM_BED] / tot;
            double complex sc = 1.0 / s->shape[arg];
            for (size_t i = 0; i < n; i++)
                s->shape[i + r * n] *= sc;
        }
    }
    free(pr);
    free(pi);
    free(mr);
    free(mi);
    return bad;
}

static void bed_label(const st_cmodel *cm, const double complex *x, char *out,
                      size_t len)
{
    size_t best = 0;
    double big = -1.0;
    for (size_t i = 0; i < cm->n_bed; i++) {
        double e = 0.0;
        for (int u = 0; u < cm->n_units; u++)
            e += cm->bed->modal_mass[cm->bed_mode[i]] *
                 pow(cabs(x[cm->bed_dof0 + (size_t)u * cm->n_bed + i]), 2);
        if (e > big) {
            big = e;
            best = i;
        }
    }
    snprintf(out, len, "bed-%s", cm->n_bed ? cm->bed->label[cm->bed_mode[best]]
                                           : "mode");
}

/* Rail rms deflection at the fastener nodes over its rms at all nodes. */
static double node_ratio(const st_cmodel *cm, const double complex *x)
{
    double all = 0.0, at = 0.0;
    for (size_t k = 0; k < cm->n_nodes; k++)
        all += pow(cabs(x[cm->rail_dof[k]]), 2);
    size_t nfa = (size_t)(cm->n_units * cm->nf);
    for (size_t j = 0; j < nfa; j++)
        at += pow(cabs(x[cm->rail_dof[cm->fast_node[j]]]), 2);
    return all > 0.0 ? sqrt((at / nfa) / (all / cm->n_nodes)) : 1.0;
}

/* Second pass over the rail modes near f_pp: those with a clear nodal
 * pattern, and the most nodal one in the band if it deflects less at the
 * fasteners than on average (a wheel at mid-span spoils the exact pattern
 * of the periodic rail). */
static void label_pinned(const st_cmodel *cm, st_modes *s)
{
    if (!cm->has_rail)
        return;
    size_t best = s->n_modes;
    double rbest = 1.0;
    for (size_t r = 0; r < s->n_modes; r++) {
        if (strcmp(s->label[r], "rail") != 0 ||
            fabs(s->freq_hz[r] - cm->f_pp) > ST_LABEL_PP_BAND * cm->f_pp)
            continue;
        double q = node_ratio(cm, s->shape + r * cm->n);
        if (q < ST_LABEL_PP_NODES)
            snprintf(s->label[r], sizeof s->label[r], "pinned-pinned");
        if (q < rbest) {
            rbest = q;
            best = r;
        }
    }
    if (best < s->n_modes)
        snprintf(s->label[best], sizeof s->label[best], "pinned-pinned");
}

static void label_one(const st_cmodel *cm, st_modes *s, size_t r)
{
    const double complex *x = s->shape + r * cm->n;
    char *lab = s->label[r];
    size_t len = sizeof s->label[r];
    double ew = s->e_wheel[r], eb = s->e_bed[r], er = s->e_rail[r];
    if (cm->n_wheels && ew >= ST_LABEL_E_WHEEL) {
        double complex ww = x[cm->wheel_dof[0]];
        double complex wr = x[cm->rail_dof[cm->contact_node]];
        double rho = cabs(ww) > 0.0 ? creal(wr / ww) : 0.0;
        if (rho >= 0.5) {
            if (eb < ST_LABEL_E_BED_SPLIT) {
                snprintf(lab, len, "P2");
                return;
            }
            int u = cm->n_units / 2;
            double corr = 0.0;
            for (int j = 0; j < cm->nf; j++)
                corr += creal(conj(x[cm->rail_dof[cm->fast_node[u * cm->nf + j]]]) *
                              st_cmodel_bed_w(cm, x, u, j, 0));
            snprintf(lab, len, corr > 0.0 ? "P2-inphase" : "P2-antiphase");
            return;
        }
        if (rho < 0.0) {
            snprintf(lab, len, "P1");
            return;
        }
    }
    if (eb >= ST_LABEL_DOMINANT)
        bed_label(cm, x, lab, len);
    else if (er >= ST_LABEL_DOMINANT)
        snprintf(lab, len, "rail");
    else
        snprintf(lab, len, "mixed");
}

/* The undamped solve: modes up to wmax (rad/s). */
static int undamped(const st_cmodel *cm, double wmax, double **w2, double **X,
                    size_t *m, st_error *err)
{
    size_t n = cm->n;
    *w2 = malloc(n * sizeof **w2);
    *X = malloc(n * n * sizeof **X);
    if (!*w2 || !*X)
        ST_ERROR(err, ST_ENOMEM, "modes: out of memory (%zu DOFs)", n);
    if (cm->lz && st_eig_lanczos(cm->lz, n, cm->M, cm->K, wmax * wmax, *w2,
                                 *X, m))
        return ST_OK;
    return st_eig_undamped_cached(n, cm->M, cm->K, wmax * wmax, cm->eig, *w2,
                                  *X, m, err);
}

static int fill(const st_cmodel *cm, const st_modes_opts *o, const double *w2,
                const double *X, size_t m, st_modes **out, st_error *err)
{
    size_t n = cm->n, k = 0, nreal = 0;
    double wrep = 2.0 * M_PI * o->f_max;
    double complex *lam = malloc((m ? m : 1) * sizeof *lam);
    double complex *Y = o->damped ? malloc((m ? m * m : 1) * sizeof *Y) : NULL;
    int rc = ST_OK;
    if (!lam || (o->damped && !Y)) {
        rc = ST_ERROR_SET(err, ST_ENOMEM, "modes: out of memory");
        goto done;
    }
    if (o->damped) {
        if (o->progress) {
            char what[96];
            snprintf(what, sizeof what, "damped modes in a basis of %zu "
                     "undamped ones", m);
            o->progress(2, 3, what, o->progress_ctx);
        }
        rc = st_eig_damped(n, m, X, w2, cm->C, cm->Kh, lam, Y, &k, &nreal, err);
        if (rc)
            goto done;
    } else {
        for (k = 0; k < m; k++)
            lam[k] = I * sqrt(fmax(w2[k], 0.0));
    }
    while (k > 0 && cabs(lam[k - 1]) > wrep)
        k--;
    st_modes *s = modes_alloc(n, k);
    if (!s) {
        rc = ST_ERROR_SET(err, ST_ENOMEM, "modes: out of memory");
        goto done;
    }
    s->n_basis = m;
    s->n_overdamped = nreal;
    if (o->progress) {
        char what[96];
        snprintf(what, sizeof what, "energies and labels of %zu modes", k);
        o->progress(o->damped ? 3 : 2, o->damped ? 3 : 2, what,
                    o->progress_ctx);
    }
    if (o->damped) {
        if (expand(n, m, k, X, Y, s->shape))
            rc = ST_ERROR_SET(err, ST_ENOMEM, "modes: out of memory");
    } else {
        for (size_t i = 0; i < n * k; i++)
            s->shape[i] = X[i];
    }
    if (!rc && energies(cm, s))
        rc = ST_ERROR_SET(err, ST_ENOMEM, "modes: out of memory");
    for (size_t r = 0; r < k && !rc; r++) {
        s->freq_hz[r] = cabs(lam[r]) / (2.0 * M_PI);
        s->damping_ratio[r] = cabs(lam[r]) > 0.0 ? -creal(lam[r]) / cabs(lam[r])
                                                 : 0.0;
        label_one(cm, s, r);
    }
    if (!rc)
        label_pinned(cm, s);
    if (rc)
        st_modes_free(s);
    else
        *out = s;
done:
    free(lam);
    free(Y);
    return rc;
}

int st_modes_solve(const st_cmodel *cm, const st_modes_opts *o,
                   st_modes **out, st_error *err)
{
    *out = NULL;
    if (!(o->f_max > 0.0) || (o->damped && !(o->cut_factor >= 1.0)))
        ST_ERROR(err, ST_EINVAL, "modes: need f_max > 0 (%g Hz) and a basis "
                 "cut factor >= 1 (%g)", o->f_max, o->cut_factor);
    double *w2 = NULL, *X = NULL;
    size_t m = 0;
    double cut = o->damped ? o->cut_factor : 1.0;
    if (o->progress) {
        char what[96];
        snprintf(what, sizeof what, "undamped modes of %zu DOF", cm->n);
        o->progress(1, o->damped ? 3 : 2, what, o->progress_ctx);
    }
    int rc = undamped(cm, 2.0 * M_PI * o->f_max * cut, &w2, &X, &m, err);
    if (!rc)
        rc = fill(cm, o, w2, X, m, out, err);
    free(w2);
    free(X);
    return rc;
}
