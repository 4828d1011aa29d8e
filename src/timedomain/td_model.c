/* src/timedomain/td_model.c — the finite model of the time-domain window.
 *
 * One rail under symmetric loading (both rails alike, MODEL.md §6): the
 * rail is a chain of 2-node Timoshenko elements (the interdependent
 * interpolation element, exact static shape functions and consistent mass
 * with rotary inertia; our own copy of the element of tests/support), n_el
 * per fastener span.  The track bed of every unit enters through its
 * supported modes, each a modal coordinate q_i of the unit.  Symmetric
 * loading folds the two rails as H_LL + H_LR (src/track/bed_stiffness.c):
 * a mode that is mirror-symmetric across the track (φ_R = φ_L) is driven by
 * both rails, Σ (φ_L + φ_R) f = 2 Σ φ_L f, which for one rail is the same
 * mode with half its modal mass, stiffness and damping and the left-rail
 * shape at the fasteners; an antisymmetric mode (φ_R = −φ_L) is not driven
 * at all and is left out.  A mode that is neither is refused.
 *
 * The fastener is the spring–damper k_p, c_p between the rail node and the
 * bed displacement Σ φ_L q under it.  Time-domain damping is viscous, so the
 * hysteretic terms become their equivalent viscous value at ω_ref
 * (slabtrack_timedomain.h).  At both ends of the window, end_units units get
 * mass-proportional damping α (quadratic ramp to end_alpha at the very end)
 * that absorbs the waves the wheel sends out. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "timedomain_impl.h"
#include "../rail/rail_impl.h"

void td_shape(double len, double phi_s, double xi, double N[4])
{
    double s = xi / len, s2 = s * s, s3 = s2 * s, q = 1.0 / (1.0 + phi_s);
    N[0] = q * (2 * s3 - 3 * s2 - phi_s * s + 1 + phi_s);
    N[1] = q * len * (s3 - (2 + phi_s / 2) * s2 + (1 + phi_s / 2) * s);
    N[2] = q * (-2 * s3 + 3 * s2 + phi_s * s);
    N[3] = q * len * (s3 - (1 - phi_s / 2) * s2 - (phi_s / 2) * s);
}

void td_fastener_mv(const td_model *m, const double *x, double *y)
{
    size_t nm = m->n_modes;
    for (int u = 0; u < m->n_units; u++) {
        size_t b = (size_t)u * m->block;
        const double *xq = x + b + m->q0;
        double *yq = y + b + m->q0;
        for (int j = 0; j < m->nf; j++) {
            size_t r = b + m->dof[m->fnode[j]];
            const double *ph = m->phi + (size_t)j * nm;
            double d = x[r];
            for (size_t i = 0; i < nm; i++)
                d -= ph[i] * xq[i];
            d *= m->cp;
            y[r] += d;
            for (size_t i = 0; i < nm; i++)
                yq[i] -= ph[i] * d;
        }
    }
}

void td_band_mv(const td_model *m, const double *A, const double *x,
                double *y)
{
    size_t n = m->n, kl = m->kl, ld = 2 * kl + 1;
    memset(y, 0, n * sizeof *y);
    for (size_t j = 0; j < n; j++) {
        size_t i0 = j > kl ? j - kl : 0, i1 = j + kl < n ? j + kl : n - 1;
        const double *col = A + j * ld + kl - j;
        double xj = x[j];
        for (size_t i = i0; i <= i1; i++)
            y[i] += col[i] * xj;
    }
}

/* Add v at (i,j) and (j,i) of a full-band matrix (A = NULL: measure kl). */
static void add(td_model *m, double *A, size_t i, size_t j, double v)
{
    size_t d = i > j ? i - j : j - i;
    if (!A) {
        if (d > m->kl)
            m->kl = d;
        return;
    }
    size_t ld = 2 * m->kl + 1;
    A[(m->kl + i - j) + j * ld] += v;
    if (i != j)
        A[(m->kl + j - i) + i * ld] += v;
}

static double end_alpha(const td_model *m, const st_td_opts *o, int u)
{
    int e = o->end_units;
    double s = 0.0;
    if (u < e)
        s = (double)(e - u) / e;
    else if (u >= m->n_units - e)
        s = (double)(u - (m->n_units - e) + 1) / e;
    return o->end_alpha * s * s;
}

static void assemble(td_model *m, const st_td_opts *o, int fill)
{
    double *K = fill ? m->K : NULL, *M = fill ? m->M : NULL;
    double *C = fill ? m->C : NULL, *Cr = fill ? m->Cr : NULL;
    for (int u = 0; u < m->n_units; u++) {
        size_t b = (size_t)u * m->block;
        double al = end_alpha(m, o, u);
        for (size_t k = 0; k < m->nodes; k++) {
            double Ke[16], Me[16];
            st_timo_element(m->ei, m->kga, m->ra, m->ri, m->xn[k + 1] - m->xn[k],
                            Ke, Me);
            size_t g[4] = {b + m->dof[k], b + m->dof[k] + 1, b + m->dof[k + 1],
                           b + m->dof[k + 1] + 1};
            for (int p = 0; p < 4; p++)
                for (int q = 0; q <= p; q++) {
                    double dk = Ke[p + 4 * q], dm = Me[p + 4 * q];
                    add(m, K, g[p], g[q], dk);
                    add(m, M, g[p], g[q], dm);
                    add(m, C, g[p], g[q], m->beta * dk + al * dm);
                    add(m, Cr, g[p], g[q], m->beta * dk + al * dm);
                }
        }
        for (int j = 0; j < m->nf; j++) {
            size_t r = b + m->dof[m->fnode[j]];
            add(m, K, r, r, m->kp);
            add(m, C, r, r, m->cp);
            for (size_t i = 0; i < m->n_modes; i++) {
                double pi = m->phi[(size_t)j * m->n_modes + i];
                size_t qi = b + m->q0 + i;
                add(m, K, r, qi, -m->kp * pi);
                add(m, C, r, qi, -m->cp * pi);
                for (size_t l = 0; l <= i; l++) {
                    double pl = m->phi[(size_t)j * m->n_modes + l];
                    add(m, K, qi, b + m->q0 + l, m->kp * pi * pl);
                    add(m, C, qi, b + m->q0 + l, m->cp * pi * pl);
                }
            }
        }
        for (size_t i = 0; i < m->n_modes; i++) {
            size_t qi = b + m->q0 + i;
            add(m, K, qi, qi, m->mk[i]);
            add(m, M, qi, qi, m->mm[i]);
            add(m, C, qi, qi, m->mc[i] + al * m->mm[i]);
            add(m, Cr, qi, qi, m->mc[i] + al * m->mm[i]);
        }
    }
}

/* Keep the symmetric modes with half their modal properties. */
static int take_modes(td_model *m, const st_bed_modes *bed, double w_ref,
                      st_error *err)
{
    size_t nb = (size_t)(2 * m->nf), nm = bed ? bed->n_modes : 0;
    if (bed && bed->n_nodes != nb)
        ST_ERROR(err, ST_EINVAL, "time domain: bed has %zu nodes, expected %zu",
                 bed->n_nodes, nb);
    m->phi = malloc((size_t)m->nf * (nm + 1) * sizeof *m->phi);
    m->mm = malloc((nm + 1) * sizeof *m->mm);
    m->mk = malloc((nm + 1) * sizeof *m->mk);
    m->mc = malloc((nm + 1) * sizeof *m->mc);
    m->kept = malloc((nm + 1) * sizeof *m->kept);
    if (!m->phi || !m->mm || !m->mk || !m->mc || !m->kept)
        ST_ERROR(err, ST_ENOMEM, "time domain: out of memory (bed modes)");
    size_t keep = 0;
    for (size_t i = 0; i < nm; i++) {
        int par = st_bed_mode_parity(bed, i);
        if (par == -1)
            continue; /* antisymmetric: not driven by symmetric loading */
        if (par == 0)
            ST_ERROR(err, ST_EINVAL, "time domain: bed mode %zu is neither "
                     "symmetric nor antisymmetric across the track", i + 1);
        double mi = 0.5 * bed->modal_mass[i], w2 = bed->omega2[i];
        m->mm[keep] = mi;
        m->mk[keep] = mi * w2;
        m->mc[keep] = mi * (2.0 * bed->zeta[i] * sqrt(w2) +
                            bed->eta_omega2[i] / w_ref);
        keep++;
    }
    m->n_modes = keep;
    /* φ stored fastener-major for the assembly loops */
    keep = 0;
    for (size_t i = 0; i < nm; i++) {
        const double *s = bed->shape + i * nb;
        double amax = 0, da = 0;
        for (int j = 0; j < m->nf; j++) {
            amax = fmax(amax, fabs(s[j]));
            da = fmax(da, fabs(s[j] + s[j + m->nf]));
        }
        if (da <= 1e-6 * amax)
            continue;
        m->kept[keep] = i;
        for (int j = 0; j < m->nf; j++)
            m->phi[(size_t)j * m->n_modes + keep] = s[j];
        keep++;
    }
    return ST_OK;
}

static int mesh(td_model *m, const st_case *c, st_error *err)
{
    int nf = m->nf;
    double x0 = st_case_fastener_x(c, 0), h = c->fastener.spacing / m->n_el;
    size_t cap = 16;
    for (int j = 0; j < nf; j++) {
        double a = st_case_fastener_x(c, j) - x0;
        double e = j + 1 < nf ? st_case_fastener_x(c, j + 1) - x0 : m->lu;
        cap += (size_t)lround((e - a) / h) + 2;
    }
    m->xn = malloc(cap * sizeof *m->xn);
    m->dof = malloc(cap * sizeof *m->dof);
    m->fnode = malloc((size_t)nf * sizeof *m->fnode);
    if (!m->xn || !m->dof || !m->fnode)
        ST_ERROR(err, ST_ENOMEM, "time domain: out of memory (mesh)");
    size_t k = 0;
    for (int j = 0; j < nf; j++) {
        double a = st_case_fastener_x(c, j) - x0;
        double e = j + 1 < nf ? st_case_fastener_x(c, j + 1) - x0 : m->lu;
        long ne = lround((e - a) / h);
        if (ne < 1)
            ne = 1;
        m->fnode[j] = (int)k;
        for (long i = 0; i < ne; i++)
            m->xn[k++] = a + (e - a) * (double)i / (double)ne;
    }
    m->nodes = k;
    m->xn[k] = m->lu;
    return ST_OK;
}

int td_model_build(const st_case *c, const st_bed_modes *bed,
                   const st_td_opts *o, td_model *m, st_error *err)
{
    memset(m, 0, sizeof *m);
    const st_rail_params *r = &c->rail;
    double w_ref = 2.0 * M_PI * o->f_ref;
    m->nf = c->slab.fasteners;
    m->n_units = o->n_units;
    m->n_el = o->n_el;
    m->lu = st_case_period(c);
    m->ei = r->youngs_modulus * r->second_moment;
    m->kga = r->shear_coefficient * r->youngs_modulus /
             (2.0 * (1.0 + r->poisson_ratio)) * (r->mass / r->density);
    m->ra = r->mass;
    m->ri = r->density * r->second_moment;
    m->beta = r->loss_factor / w_ref;
    m->kp = c->fastener.stiffness;
    m->cp = c->fastener.damping +
            c->fastener.loss_factor * c->fastener.stiffness / w_ref;
    int st = mesh(m, c, err);
    if (st == ST_OK)
        st = take_modes(m, bed, w_ref, err);
    if (st != ST_OK) {
        td_model_free(m);
        return st;
    }
    size_t mid = (size_t)m->fnode[m->nf / 2];
    m->q0 = 2 * (mid + 1);
    for (size_t k = 0; k <= m->nodes; k++)
        m->dof[k] = 2 * k + (k > mid ? m->n_modes : 0);
    m->block = 2 * m->nodes + m->n_modes;
    m->dof[m->nodes] = m->block; /* node 0 of the next block */
    m->n = (size_t)m->n_units * m->block + 2;
    m->kl = 0;
    assemble(m, o, 0);
    size_t sz = (2 * m->kl + 1) * m->n;
    m->K = calloc(sz, sizeof *m->K);
    m->M = calloc(sz, sizeof *m->M);
    m->C = calloc(sz, sizeof *m->C);
    m->Cr = calloc(sz, sizeof *m->Cr);
    if (!m->K || !m->M || !m->C || !m->Cr) {
        td_model_free(m);
        ST_ERROR(err, ST_ENOMEM, "time domain: out of memory (%zu equations, "
                 "band %zu)", m->n, m->kl);
    }
    assemble(m, o, 1);
    return ST_OK;
}

void td_model_free(td_model *m)
{
    if (!m)
        return;
    free(m->xn), free(m->dof), free(m->fnode), free(m->phi);
    free(m->mm), free(m->mk), free(m->mc), free(m->kept);
    free(m->K), free(m->M), free(m->C), free(m->Cr);
    memset(m, 0, sizeof *m);
}
