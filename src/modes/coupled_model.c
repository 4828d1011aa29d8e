/* src/modes/coupled_model.c — assembly of the finite coupled model
 * of MODEL.md §8 (docs/MODES.md): M, C, K and the hysteretic Kh, dense and
 * symmetric.
 *
 * Layout along x: unit u occupies [u L_u, u L_u + L_slab] and carries its
 * fasteners at u L_u + x_j.  The rail runs from half a fastener spacing
 * before the first fastener of unit 0 to half a spacing after the last
 * fastener of the last unit.  The cut is at mid-span, a symmetry plane of
 * the periodic rail, and the ends slide (ψ = 0, no shear force): the exact
 * condition there for every standing wave symmetric about the cut, among
 * them the pinned–pinned mode with its nodes at the fasteners.  Free ends
 * (an option) give end-localised rail modes instead, and pinned ends would
 * add supports the track does not have.  The P2 mode decays within ~2 m of
 * the wheel and does not see the ends.  Nodes sit at the fasteners, at the wheel and
 * every ≤ d / elems_per_span in between.
 *
 * Both rails are loaded alike (a wheelset).  If every track-bed mode is
 * symmetric or antisymmetric about the track centre line, the model keeps
 * one rail, one wheel and the symmetric bed modes with half their modal
 * mass and stiffness (half the bed per rail: the energies of the two-rail
 * model divided by two, so M and K stay symmetric and the eigenproblem is
 * unchanged); otherwise it keeps both rails with one wheel each. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "modes_impl.h"

#define CM_X_TOL 1e-9      /* m: key points closer than this coincide */

void st_cmodel_free(st_cmodel *m)
{
    if (!m)
        return;
    free(m->M);
    free(m->K);
    free(m->C);
    free(m->Kh);
    free(m->part);
    free(m->node_x);
    free(m->rail_dof);
    free(m->psi_dof);
    free(m->fast_node);
    free(m->bed_mode);
    free(m->idx);
    free(m->coef);
    st_eig_cache_free(m->eig);
    st_lanczos_free(m->lz);
    free(m);
}

int st_cmodel_keep_reduction(st_cmodel *m, st_error *err)
{
    if (!m->eig && !(m->eig = st_eig_cache_alloc()))
        ST_ERROR(err, ST_ENOMEM, "modes: out of memory");
    return ST_OK;
}

int st_cmodel_use_lanczos(st_cmodel *m, st_error *err)
{
    if (m->lz)
        return ST_OK;
    st_lanczos_opts o;
    st_lanczos_opts_init(&o);
    /* one vector more than the units on the rails modelled: the
     * near-degenerate clusters of identical units */
    o.block = (size_t)(m->R * m->n_units) + 1;
    if (o.block > ST_LANCZOS_MAX_BLOCK)
        o.block = ST_LANCZOS_MAX_BLOCK;
    if (!(m->lz = st_lanczos_alloc(&o)))
        ST_ERROR(err, ST_ENOMEM, "modes: out of memory");
    return ST_OK;
}

/* A spring k between two linear combinations of DOFs: adds k v vᵀ to A,
 * v = Σ coef[i] e_idx[i] (idx < 0: the ground, skipped). */
static void add_link(double *A, size_t n, const long *idx, const double *coef,
                     size_t len, double k)
{
    if (k == 0.0)
        return;
    for (size_t a = 0; a < len; a++) {
        if (idx[a] < 0)
            continue;
        for (size_t b = 0; b < len; b++)
            if (idx[b] >= 0)
                A[(size_t)idx[a] + (size_t)idx[b] * n] += k * coef[a] * coef[b];
    }
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Rail nodes: key points (ends, fasteners, wheel) subdivided. */
static int place_nodes(const st_case *c, const st_cm_opts *o, double xw,
                       st_cmodel *m, st_error *err)
{
    int nu = o->n_units, nf = c->slab.fasteners;
    double d = c->fastener.spacing, lu = st_case_period(c);
    size_t nk = (size_t)(nu * nf) + 3, n = 0;
    double *key = malloc(nk * sizeof *key);
    if (!key)
        ST_ERROR(err, ST_ENOMEM, "modes: out of memory");
    key[n++] = st_case_fastener_x(c, 0) - 0.5 * d;
    key[n++] = (nu - 1) * lu + st_case_fastener_x(c, nf - 1) + 0.5 * d;
    for (int u = 0; u < nu; u++)
        for (int j = 0; j < nf; j++)
            key[n++] = u * lu + st_case_fastener_x(c, j);
    key[n++] = xw;
    qsort(key, n, sizeof *key, cmp_double);
    size_t cap = 1;
    double hmax = d / o->elems_per_span;
    for (size_t k = 1; k < n; k++)
        cap += (size_t)ceil((key[k] - key[k - 1]) / hmax - 1e-9) + 1;
    m->node_x = malloc(cap * sizeof *m->node_x);
    if (!m->node_x) {
        free(key);
        ST_ERROR(err, ST_ENOMEM, "modes: out of memory");
    }
    size_t nn = 0;
    m->node_x[nn++] = key[0];
    for (size_t k = 1; k < n; k++) {
        double len = key[k] - key[k - 1];
        if (len <= CM_X_TOL)
            continue;
        int ne = (int)ceil(len / hmax - 1e-9);
        for (int e = 1; e <= ne; e++)
            m->node_x[nn++] = key[k - 1] + len * e / ne;
    }
    m->n_nodes = nn;
    free(key);
    return ST_OK;
}

static size_t nearest_node(const st_cmodel *m, double x)
{
    size_t best = 0;
    for (size_t k = 1; k < m->n_nodes; k++)
        if (fabs(m->node_x[k] - x) < fabs(m->node_x[best] - x))
            best = k;
    return best;
}

/* Mirror symmetry of the bed and the kept modes (all, or the symmetric
 * ones when folded) into sel (room for b->n_modes): *R, *n_sel. */
static void select_bed(const st_bed_modes *b, size_t *sel, size_t *n_sel,
                       int *R)
{
    int mirror = 1;
    *n_sel = 0;
    for (size_t i = 0; i < b->n_modes; i++) {
        int par = st_bed_mode_parity(b, i);
        if (par == 0)
            mirror = 0;
        if (par == 1)
            sel[(*n_sel)++] = i;
    }
    *R = mirror ? 1 : 2;
    if (!mirror) {
        *n_sel = b->n_modes;
        for (size_t i = 0; i < b->n_modes; i++)
            sel[i] = i;
    }
}

static int choose_bed(const st_bed_modes *b, st_cmodel *m,
                      st_error *err)
{
    m->R = 1;
    m->n_bed = 0;
    if (!b)
        return ST_OK;
    m->bed_mode = malloc((b->n_modes ? b->n_modes : 1) * sizeof *m->bed_mode);
    if (!m->bed_mode)
        ST_ERROR(err, ST_ENOMEM, "modes: out of memory");
    select_bed(b, m->bed_mode, &m->n_bed, &m->R);
    m->bed_scale = m->R == 1 ? 0.5 : 1.0;
    return ST_OK;
}

static int alloc_arrays(st_cmodel *m, st_error *err)
{
    size_t n = m->n;
    m->M = calloc(n * n, sizeof *m->M);
    m->K = calloc(n * n, sizeof *m->K);
    m->C = calloc(n * n, sizeof *m->C);
    m->Kh = calloc(n * n, sizeof *m->Kh);
    m->part = calloc(n, 1);
    m->rail_dof = malloc((size_t)m->R * m->n_nodes * sizeof *m->rail_dof);
    m->psi_dof = malloc((size_t)m->R * m->n_nodes * sizeof *m->psi_dof);
    m->fast_node = malloc((size_t)(m->n_units * m->nf) * sizeof *m->fast_node);
    if (!m->M || !m->K || !m->C || !m->Kh || !m->part || !m->rail_dof ||
        !m->psi_dof || !m->fast_node)
        ST_ERROR(err, ST_ENOMEM, "modes: out of memory (%zu DOFs)", n);
    return ST_OK;
}

static void assemble_rail(const st_case *c, st_cmodel *m)
{
    const st_rail_params *r = &c->rail;
    double area = r->mass / r->density;
    double ei = r->youngs_modulus * r->second_moment;
    double kga = r->shear_coefficient * r->youngs_modulus /
                 (2.0 * (1.0 + r->poisson_ratio)) * area;
    size_t n = m->n;
    for (int s = 0; s < m->R; s++)
        for (size_t k = 0; k + 1 < m->n_nodes; k++) {
            double Ke[16], Me[16];
            st_timo_element(ei, kga, r->mass, r->density * r->second_moment,
                            m->node_x[k + 1] - m->node_x[k], Ke, Me);
            size_t k0 = (size_t)s * m->n_nodes + k;
            const long dof[4] = {m->rail_dof[k0], m->psi_dof[k0],
                                 m->rail_dof[k0 + 1], m->psi_dof[k0 + 1]};
            for (size_t a = 0; a < 4; a++)
                for (size_t b = 0; b < 4; b++) {
                    if (dof[a] < 0 || dof[b] < 0)
                        continue; /* a sliding end: ψ = 0 */
                    size_t ij = (size_t)dof[a] + (size_t)dof[b] * n;
                    m->K[ij] += Ke[a + 4 * b];
                    m->Kh[ij] += r->loss_factor * Ke[a + 4 * b];
                    m->M[ij] += Me[a + 4 * b];
                }
        }
}

/* Fastener (u, j) on rail s: rail w → [baseplate] → bed point. */
static void assemble_fastener(const st_case *c, st_cmodel *m, int u, int j,
                              int s, long bp, long *idx, double *coef)
{
    const st_fastener_params *f = &c->fastener;
    const st_bed_modes *b = m->bed;
    size_t n = m->n, len = 0;
    long rw = !m->has_rail
                  ? -1
                  : m->rail_dof[(size_t)s * m->n_nodes +
                                m->fast_node[u * m->nf + j]];
    idx[len] = rw;
    coef[len++] = 1.0;
    size_t top = len;
    if (bp >= 0) { /* upper pad rail–baseplate, the lower pad continues */
        idx[len] = bp;
        coef[len++] = -1.0;
        add_link(m->K, n, idx, coef, len, f->stiffness);
        add_link(m->Kh, n, idx, coef, len, f->stiffness * f->loss_factor);
        add_link(m->C, n, idx, coef, len, f->damping);
        idx[0] = bp;
        coef[0] = 1.0;
        len = top;
    }
    for (size_t i = 0; b && i < m->n_bed; i++) {
        idx[len] = (long)(m->bed_dof0 + (size_t)u * m->n_bed + i);
        coef[len++] = -b->shape[m->bed_mode[i] * b->n_nodes +
                                (size_t)(s * m->nf + j)];
    }
    double k = bp >= 0 ? f->lower_stiffness : f->stiffness;
    double eta = bp >= 0 ? f->lower_loss_factor : f->loss_factor;
    double cv = bp >= 0 ? f->lower_damping : f->damping;
    add_link(m->K, n, idx, coef, len, k);
    add_link(m->Kh, n, idx, coef, len, k * eta);
    add_link(m->C, n, idx, coef, len, cv);
}

static void assemble_bed(st_cmodel *m)
{
    const st_bed_modes *b = m->bed;
    size_t n = m->n;
    for (int u = 0; u < m->n_units; u++)
        for (size_t i = 0; i < m->n_bed; i++) {
            size_t q = m->bed_dof0 + (size_t)u * m->n_bed + i, k = m->bed_mode[i];
            double mm = b->modal_mass[k] * m->bed_scale;
            double w = sqrt(fmax(b->omega2[k], 0.0));
            m->M[q + q * n] += mm;
            m->K[q + q * n] += mm * b->omega2[k];
            m->Kh[q + q * n] += mm * b->eta_omega2[k];
            m->C[q + q * n] += 2.0 * b->zeta[k] * w * mm;
            m->part[q] = ST_CM_BED;
        }
}

static void assemble_wheels(const st_case *c, st_cmodel *m)
{
    size_t n = m->n;
    for (size_t w = 0; w < m->n_wheels; w++) {
        size_t q = m->wheel_dof[w];
        long idx[2] = {(long)q, m->rail_dof[w * m->n_nodes + m->contact_node]};
        const double coef[2] = {1.0, -1.0};
        m->M[q + q * n] = 0.5 * c->vehicle.wheelset_mass;
        m->K[q + q * n] += c->vehicle.primary_stiffness;
        m->C[q + q * n] += c->vehicle.primary_damping;
        add_link(m->K, n, idx, coef, 2, m->k_contact);
        m->part[q] = ST_CM_WHEEL;
    }
}

static int layout(const st_case *c, const st_cm_opts *o, st_cmodel *m,
                  st_error *err)
{
    int rc;
    double lu = st_case_period(c);
    m->nf = c->slab.fasteners;
    m->n_units = o->n_units;
    m->d = c->fastener.spacing;
    m->wheel_x = (o->n_units / 2) * lu + c->vehicle.wheel_x;
    double x_a = st_case_fastener_x(c, 0) - 0.5 * m->d;
    double x_b = (o->n_units - 1) * lu + st_case_fastener_x(c, m->nf - 1) +
                 0.5 * m->d;
    if (!(m->wheel_x >= x_a && m->wheel_x <= x_b))
        ST_ERROR(err, ST_EINVAL, "modes: vehicle.wheel_x = %g m lies outside "
                 "the rail of the model (%g..%g m in the middle unit)",
                 c->vehicle.wheel_x, x_a - (o->n_units / 2) * lu,
                 x_b - (o->n_units / 2) * lu);
    if ((rc = place_nodes(c, o, m->wheel_x, m, err)))
        return rc;
    if ((rc = choose_bed(m->bed, m, err)))
        return rc;
    int with_rail = !o->rail_clamped;
    m->n_wheels = with_rail && !o->no_wheel ? (size_t)m->R : 0;
    int slide = !o->free_ends;
    size_t per = 2 * m->n_nodes - (slide ? 2 : 0);
    size_t nrail = with_rail ? per * (size_t)m->R : 0;
    m->has_rail = with_rail;
    int bplate = c->fastener.baseplate_mass > 0.0;
    size_t nbp = bplate ? (size_t)(m->R * m->n_units * m->nf) : 0;
    m->bed_dof0 = nrail + nbp;
    m->n = m->bed_dof0 + (size_t)m->n_units * m->n_bed + m->n_wheels;
    if (m->n == 0)
        ST_ERROR(err, ST_EINVAL, "modes: the model has no degrees of freedom");
    if ((rc = alloc_arrays(m, err)))
        return rc;
    for (size_t s = 0; s < (size_t)m->R; s++)
        for (size_t k = 0; k < m->n_nodes; k++) {
            size_t q = s * m->n_nodes + k, base = s * per;
            int end = k == 0 || k + 1 == m->n_nodes;
            m->rail_dof[q] = with_rail ? (long)(base + k) : -1;
            m->psi_dof[q] = with_rail && !(slide && end)
                                ? (long)(base + m->n_nodes + k - (size_t)slide)
                                : -1;
        }
    for (size_t k = 0; k < nrail + nbp; k++)
        m->part[k] = ST_CM_RAIL;
    for (int u = 0; u < m->n_units; u++)
        for (int j = 0; j < m->nf; j++)
            m->fast_node[u * m->nf + j] =
                nearest_node(m, u * lu + st_case_fastener_x(c, j));
    m->contact_node = nearest_node(m, m->wheel_x);
    for (size_t w = 0; w < m->n_wheels; w++)
        m->wheel_dof[w] = m->n - m->n_wheels + w;
    return ST_OK;
}

/* M, C, K, Kh from scratch on the layout of m (zeroed first): rail,
 * fasteners (and baseplates), bed modes, wheels. */
static void assemble(const st_case *c, st_cmodel *m)
{
    size_t nn = m->n * m->n;
    memset(m->M, 0, nn * sizeof *m->M);
    memset(m->K, 0, nn * sizeof *m->K);
    memset(m->C, 0, nn * sizeof *m->C);
    memset(m->Kh, 0, nn * sizeof *m->Kh);
    if (m->has_rail)
        assemble_rail(c, m);
    int bplate = c->fastener.baseplate_mass > 0.0;
    size_t nbp = bplate ? (size_t)(m->R * m->n_units * m->nf) : 0;
    size_t nrail = m->bed_dof0 - nbp;
    for (int s = 0; s < m->R; s++)
        for (int u = 0; u < m->n_units; u++)
            for (int j = 0; j < m->nf; j++) {
                long bp = -1;
                if (bplate) {
                    bp = (long)(nrail + (size_t)((s * m->n_units + u) * m->nf + j));
                    m->M[(size_t)bp * (m->n + 1)] = c->fastener.baseplate_mass;
                }
                assemble_fastener(c, m, u, j, s, bp, m->idx, m->coef);
            }
    if (m->bed)
        assemble_bed(m);
    assemble_wheels(c, m);
}

/* Static wheel load and contact stiffness from the public vehicle and
 * contact functions (MODEL.md §4–5). */
static int wheel_load(const st_case *c, st_cmodel *m, st_error *err)
{
    st_vehicle *v = NULL;
    int rc = st_vehicle_alloc(c, &v, err);
    if (rc)
        return rc;
    m->p0 = st_vehicle_static_load(v);
    m->k_contact = st_contact_stiffness(c, m->p0);
    st_vehicle_free(v);
    return ST_OK;
}

int st_cmodel_alloc(const st_case *c, const st_bed_modes *bed,
                    const st_cm_opts *given, st_cmodel **out, st_error *err)
{
    *out = NULL;
    st_cm_opts resolved = *given, *o = &resolved;
    if (o->n_units == 0) /* the case's */
        o->n_units = c->solver.n_units > 0 ? c->solver.n_units : 5;
    if (o->n_units < 1 || o->elems_per_span < 1)
        ST_ERROR(err, ST_EINVAL, "modes: need n_units >= 1 (%d) and "
                 "elements per span >= 1 (%d)", o->n_units, o->elems_per_span);
    if (bed && bed->n_nodes != (size_t)(2 * c->slab.fasteners))
        ST_ERROR(err, ST_EINVAL, "modes: track-bed modes have %zu nodes, the "
                 "case %d fastener pairs", bed->n_nodes, c->slab.fasteners);
    st_cmodel *m = calloc(1, sizeof *m);
    if (!m)
        ST_ERROR(err, ST_ENOMEM, "modes: out of memory");
    m->bed = bed;
    m->f_pp = st_timo_pinned_freq(&c->rail, c->fastener.spacing);
    int rc = wheel_load(c, m, err);
    if (!rc)
        rc = layout(c, o, m, err);
    if (!rc) {
        m->idx = malloc((m->n_bed + 2) * sizeof *m->idx);
        m->coef = malloc((m->n_bed + 2) * sizeof *m->coef);
        if (!m->idx || !m->coef)
            rc = ST_ERROR_SET(err, ST_ENOMEM, "modes: out of memory");
    }
    if (!rc)
        assemble(c, m);
    if (rc)
        st_cmodel_free(m);
    else
        *out = m;
    return rc;
}

int st_cmodel_set_bed(st_cmodel *m, const st_case *c, const st_bed_modes *bed,
                      st_error *err)
{
    if (!m->bed || !bed || bed->n_modes != m->bed->n_modes ||
        bed->n_nodes != m->bed->n_nodes)
        ST_ERROR(err, ST_EINVAL, "modes: the new track-bed set (%zu modes) "
                 "is not a re-supported set of the model's (%zu modes)",
                 bed ? bed->n_modes : 0, m->bed ? m->bed->n_modes : 0);
    size_t *sel = malloc((bed->n_modes ? bed->n_modes : 1) * sizeof *sel), ns;
    int R;
    if (!sel)
        ST_ERROR(err, ST_ENOMEM, "modes: out of memory");
    select_bed(bed, sel, &ns, &R);
    if (ns != m->n_bed || R != m->R) {
        free(sel);
        ST_ERROR(err, ST_EINVAL, "modes: the re-supported track bed keeps %zu "
                 "modes on %d rail(s), the model %zu on %d", ns, R, m->n_bed,
                 m->R);
    }
    memcpy(m->bed_mode, sel, ns * sizeof *sel);
    free(sel);
    m->bed = bed;
    assemble(c, m);
    return ST_OK;
}

size_t st_cmodel_n_dof(const st_cmodel *m) { return m->n; }

double complex st_cmodel_bed_w(const st_cmodel *m, const double complex *x,
                               int u, int j, int r)
{
    const st_bed_modes *b = m->bed;
    double complex w = 0.0;
    for (size_t i = 0; b && i < m->n_bed; i++)
        w += b->shape[m->bed_mode[i] * b->n_nodes + (size_t)(r * m->nf + j)] *
             x[m->bed_dof0 + (size_t)u * m->n_bed + i];
    return w;
}
