/* src/track/receptance_eval.c — receptances between points of the
 * infinite periodic track, from the per-frequency line states of
 * periodic.c.
 *
 * A point at local position s inside the base segment [a, b] of its cell
 * is not made a node.  Splitting the segment at s into two exact segments
 * and condensing s gives its exact dynamic shape functions,
 *     u_s = T u_ab + G f_s,   T = −K_ss⁻¹ K_s,ab,   G = K_ss⁻¹,
 * and, by symmetry, a point force f at s acts on the ends as Tᵀ f.  So a
 * force is one back-substitution with the loaded cell factorised once per
 * frequency (periodic.c), and a response is T times its segment's end
 * displacements — in the loaded cell directly, in any other cell from the
 * boundary displacements carried there by the propagators P, Q and the
 * interior operator X of the base cell.  Two points in the same segment
 * add the clamped-segment term G computed with both points as nodes.
 * The sub-segments are shorter than their segment: their own
 * clamped–clamped poles lie further above the band. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "track_impl.h"

#define PROP_MAX_CELLS 100000 /* farthest response, in cells from the force */
#define SNAP_REL 1e-9         /* × L_u: a point this close to a node is on it */
#define G_MIN_FORCES 24       /* more forces than this: form the cell's inverse */

static void locate(const st_track *t, double x, point_op *p)
{
    double u = (x - t->x0) / t->period;
    p->cell = (long)floor(u);
    p->s = x - t->x0 - (double)p->cell * t->period;
    if (p->s >= t->period * (1.0 - 1e-12)) {
        p->cell++;
        p->s = 0.0;
    }
    if (p->s < 0.0)
        p->s = 0.0;
}

static int base_segments(const st_track *t, st_rec_ws *ws, st_error *err)
{
    double last = -1.0;
    for (size_t b = 0; b + 1 < t->n_base; b++) {
        double len = t->base_s[b + 1] - t->base_s[b];
        double complex *K = ws->kseg + 16 * b;
        if (b > 0 && fabs(len - last) <= 1e-12 * len) {
            memcpy(K, K - 16, 16 * sizeof *K);
            continue;
        }
        int rc = st_rail_wave_segment(&ws->wave, len, K, err);
        if (rc != ST_OK)
            return rc;
        last = len;
    }
    return ST_OK;
}

struct st_rail_memo {
    st_rail_params rail; /* the rail of the entries */
    int have_rail;
    double *f;           /* ascending frequencies (Hz) */
    size_t nf, per_f;
    size_t *count;       /* entries at frequency i */
    shape_cache *e;      /* nf × per_f */
};

st_rail_memo *st_rail_memo_alloc(const double *f, size_t nf, size_t per_f)
{
    for (size_t i = 1; i < nf; i++)
        if (!(f[i] > f[i - 1]))
            return NULL; /* a binary search needs them ascending */
    st_rail_memo *m = calloc(1, sizeof *m);
    if (!m)
        return NULL;
    m->nf = nf;
    m->per_f = per_f;
    m->f = malloc((nf ? nf : 1) * sizeof *m->f);
    m->count = calloc(nf ? nf : 1, sizeof *m->count);
    size_t ne = nf * per_f;
    m->e = malloc((ne ? ne : 1) * sizeof *m->e);
    if (!m->f || !m->count || !m->e) {
        st_rail_memo_free(m);
        return NULL;
    }
    memcpy(m->f, f, nf * sizeof *m->f);
    return m;
}

void st_rail_memo_free(st_rail_memo *m)
{
    if (!m)
        return;
    free(m->f), free(m->count), free(m->e);
    free(m);
}

size_t st_rail_memo_entries(const st_rail_memo *m)
{
    size_t n = 0;
    for (size_t i = 0; m && i < m->nf; i++)
        n += m->count[i];
    return n;
}

void st_track_lend_rail_memo(st_track *t, st_rail_memo *m)
{
    t->rail_memo = m;
}

/* The memo's entries at f_hz for t's rail (ws->memo_e, memo_n), if any. */
static void memo_select(const st_track *t, double f_hz, st_rec_ws *ws)
{
    st_rail_memo *m = t->rail_memo;
    ws->memo_e = NULL;
    ws->memo_n = NULL;
    if (!m || m->nf == 0)
        return;
    const st_rail_params *r = &t->c.rail;
    int same = m->have_rail && m->rail.mass == r->mass &&
               m->rail.youngs_modulus == r->youngs_modulus &&
               m->rail.poisson_ratio == r->poisson_ratio &&
               m->rail.density == r->density &&
               m->rail.second_moment == r->second_moment &&
               m->rail.shear_coefficient == r->shear_coefficient &&
               m->rail.loss_factor == r->loss_factor;
    if (!same) { /* another rail: start afresh */
        memset(m->count, 0, m->nf * sizeof *m->count);
        m->rail = *r;
        m->have_rail = 1;
    }
    size_t lo = 0, hi = m->nf;
    while (hi - lo > 1) {
        size_t mid = (lo + hi) / 2;
        if (m->f[mid] <= f_hz)
            lo = mid;
        else
            hi = mid;
    }
    if (m->f[lo] != f_hz)
        return;
    ws->memo_e = m->e + lo * m->per_f;
    ws->memo_n = m->count + lo;
}

/* A shape_cache entry for the split d1, d2 in entries e[0..n-1], or NULL
 * (the lent memo's entries, searched only when the workspace's miss). */
static const shape_cache *shape_find(const shape_cache *e, size_t n,
                                     double d1, double d2, double tol)
{
    for (size_t k = 0; k < n; k++)
        if (fabs(e[k].d1 - d1) <= tol && fabs(e[k].d2 - d2) <= tol)
            return &e[k];
    return NULL;
}

/* The first of the workspace's sorted keys with d1 ≥ lo. */
static size_t cache_lower(const st_rec_ws *ws, double lo)
{
    size_t a = 0, b = ws->n_cache;
    while (a < b) {
        size_t mid = (a + b) / 2;
        if (ws->cache_key[2 * mid] < lo)
            a = mid + 1;
        else
            b = mid;
    }
    return a;
}

/* The workspace's entry for the split d1, d2, or NULL: its keys are kept
 * sorted by d1 and searched by bisection (a linear search over the
 * entries, 704 bytes apart, was most of point_prepare in the moving
 * formulation's sweep of hundreds of positions and separations). */
static const shape_cache *cache_find(const st_rec_ws *ws, double d1,
                                     double d2, double tol)
{
    for (size_t k = cache_lower(ws, d1 - tol);
         k < ws->n_cache && ws->cache_key[2 * k] <= d1 + tol; k++)
        if (fabs(ws->cache_key[2 * k + 1] - d2) <= tol)
            return &ws->cache[ws->cache_ord[k]];
    return NULL;
}

/* Append e to the workspace's entries (if there is room) and its key;
 * its index, or -1 when there was no room. */
static int cache_add(st_rec_ws *ws, const shape_cache *e)
{
    if (ws->n_cache >= ws->cap_cache)
        return -1;
    size_t k = cache_lower(ws, e->d1), n = ws->n_cache;
    memmove(ws->cache_key + 2 * (k + 1), ws->cache_key + 2 * k,
            2 * (n - k) * sizeof *ws->cache_key);
    memmove(ws->cache_ord + k + 1, ws->cache_ord + k,
            (n - k) * sizeof *ws->cache_ord);
    ws->cache_key[2 * k] = e->d1;
    ws->cache_key[2 * k + 1] = e->d2;
    ws->cache_ord[k] = n;
    ws->cache[n] = *e;
    ws->n_cache = n + 1;
    return (int)n;
}

#define SPLIT_NODE (-2) /* geo_split: the point is on a node */

/* Shape functions of the point in its segment (one rail; same for all),
 * and into *split the cache entry they are (SPLIT_NODE on a node, -1
 * none). */

static int point_prepare(const st_track *t, double omega, const st_point *pt,
                         st_rec_ws *ws, point_op *p, int *split,
                         st_error *err)
{
    double x = pt->x;
    p->rail = pt->rail == ST_RAIL_RIGHT;
    locate(t, x, p);
    double snap = SNAP_REL * t->period;
    size_t lo = 0, hi = t->n_base - 1; /* base_s[lo] <= s < base_s[hi] */
    while (hi - lo > 1) {
        size_t mid = (lo + hi) / 2;
        if (t->base_s[mid] <= p->s)
            lo = mid;
        else
            hi = mid;
    }
    p->seg = (int)lo;
    p->node = -1;
    if (p->s - t->base_s[lo] <= snap)
        p->node = (int)lo;
    else if (t->base_s[hi] - p->s <= snap)
        p->node = (int)hi;
    if (p->node >= 0) {
        if (p->node == (int)(t->n_base - 1)) { /* right boundary: next cell */
            p->cell++;
            p->node = 0;
            p->s = 0.0;
        }
        p->seg = p->node < (int)(t->n_base - 1) ? p->node : p->node - 1;
        *split = SPLIT_NODE;
        return ST_OK;
    }
    double d1 = p->s - t->base_s[lo], d2 = t->base_s[hi] - p->s;
    /* Points at the same place within segments of the same length share
     * their shape functions (a position sweep hits few distinct ones). */
    double tol = 1e-12 * t->period;
    const shape_cache *sc = cache_find(ws, d1, d2, tol);
    *split = sc ? (int)(sc - ws->cache) : -1;
    if (!sc && ws->memo_e) { /* kept by an earlier track of this rail */
        sc = shape_find(ws->memo_e, *ws->memo_n, d1, d2, tol);
        if (sc)
            *split = cache_add(ws, sc); /* st_rec_split_segment's K1, K2 */
    }
    if (sc) {
        memcpy(p->T, sc->T, sizeof p->T);
        memcpy(p->G, sc->G, sizeof p->G);
        return ST_OK;
    }
    /* the rail's wavenumbers of st_rec_begin (this omega: the two sub-
     * segments are the lengths of a segment split, not a new frequency) */
    st_rail_wave wv;
    const st_rail_wave *w = &ws->wave;
    if (w->omega != omega) {
        st_rail_wave_at(&t->c.rail, omega, &wv);
        w = &wv;
    }
    double complex K1[16], K2[16];
    int rc = st_rail_wave_segment(w, d1, K1, err);
    if (rc == ST_OK)
        rc = st_rail_wave_segment(w, d2, K2, err);
    if (rc != ST_OK)
        return rc;
    /* node s is end 1 of K1 (DOFs 2,3) and end 0 of K2 (DOFs 0,1) */
    double complex Kss[4], R[8];
    for (int j = 0; j < 2; j++)
        for (int i = 0; i < 2; i++) {
            Kss[i + 2 * j] = K1[(2 + i) + 4 * (2 + j)] + K2[i + 4 * j];
            R[i + 2 * j] = -K1[(2 + i) + 4 * j];          /* ends a */
            R[i + 2 * (2 + j)] = -K2[i + 4 * (2 + j)];    /* ends b */
        }
    double complex det = Kss[0] * Kss[3] - Kss[1] * Kss[2];
    if (cabs(det) == 0.0 || !isfinite(creal(det)))
        ST_ERROR(err, ST_ESING, "point x = %g: singular segment split", x);
    p->G[0] = Kss[3] / det;
    p->G[1] = -Kss[1] / det;
    p->G[2] = -Kss[2] / det;
    p->G[3] = Kss[0] / det;
    for (int k = 0; k < 4; k++)
        for (int i = 0; i < 2; i++)
            p->T[i + 2 * k] = p->G[i] * R[2 * k] + p->G[i + 2] * R[1 + 2 * k];
    shape_cache e;
    e.d1 = d1;
    e.d2 = d2;
    memcpy(e.T, p->T, sizeof p->T);
    memcpy(e.G, p->G, sizeof p->G);
    memcpy(e.K1, K1, sizeof K1);
    memcpy(e.K2, K2, sizeof K2);
    *split = cache_add(ws, &e);
    if (ws->memo_e && *ws->memo_n < t->rail_memo->per_f)
        ws->memo_e[(*ws->memo_n)++] = e;
    return ST_OK;
}

int st_rec_split_segment(const st_track *t, double omega, const point_op *p,
                         const st_rec_ws *ws, double complex *K1,
                         double complex *K2, st_error *err)
{
    double d1 = p->s - t->base_s[p->seg], d2 = t->base_s[p->seg + 1] - p->s;
    const shape_cache *sc = cache_find(ws, d1, d2, 1e-12 * t->period);
    if (sc) {
        memcpy(K1, sc->K1, sizeof sc->K1);
        memcpy(K2, sc->K2, sizeof sc->K2);
        return ST_OK;
    }
    int rc = st_timoshenko_segment(&t->c.rail, omega, d1, K1, err);
    return rc == ST_OK ? st_timoshenko_segment(&t->c.rail, omega, d2, K2, err)
                       : rc;
}

/* Clamped-segment displacement at q per unit force at p, both inside the
 * same base segment at different positions: the segment as three exact
 * sub-segments with both points as nodes, ends fixed. */
static int same_segment_g(const st_track *t, double omega, const point_op *p,
                          const point_op *q, double complex *g, st_error *err)
{
    double a = t->base_s[p->seg], b = t->base_s[p->seg + 1];
    int swap = q->s < p->s;
    double s1 = swap ? q->s : p->s, s2 = swap ? p->s : q->s;
    double complex K0[16], K1[16], K2[16], M[16], rhs[4] = {0, 0, 0, 0};
    int rc = st_timoshenko_segment(&t->c.rail, omega, s1 - a, K0, err);
    if (rc == ST_OK)
        rc = st_timoshenko_segment(&t->c.rail, omega, s2 - s1, K1, err);
    if (rc == ST_OK)
        rc = st_timoshenko_segment(&t->c.rail, omega, b - s2, K2, err);
    if (rc != ST_OK)
        return rc;
    /* interior DOFs: (w1, ψ1, w2, ψ2) */
    for (int j = 0; j < 2; j++)
        for (int i = 0; i < 2; i++) {
            M[i + 4 * j] = K0[(2 + i) + 4 * (2 + j)] + K1[i + 4 * j];
            M[(2 + i) + 4 * (2 + j)] = K1[(2 + i) + 4 * (2 + j)] + K2[i + 4 * j];
            M[i + 4 * (2 + j)] = K1[i + 4 * (2 + j)];
            M[(2 + i) + 4 * j] = K1[(2 + i) + 4 * j];
        }
    rhs[swap ? 2 : 0] = 1.0; /* unit force at p's w */
    if (st_small_zsolve(4, M, 1, rhs) != 0)
        ST_ERROR(err, ST_ESING, "segment with two points singular");
    *g = rhs[swap ? 0 : 2];
    return ST_OK;
}

/* y = M x, M of order n (the propagators: n = nd, 2 or 4). */
static inline __attribute__((always_inline)) void
matvec(int n, const double complex *M, const double complex *x,
       double complex *y)
{
    for (int i = 0; i < n; i++) {
        double complex s = 0.0;
        for (int j = 0; j < n; j++)
            s += M[i + j * n] * x[j];
        y[i] = s;
    }
}

/* st_rec_far_boundary with nd a constant (2 or 4 once inlined): the walk
 * of a few hops per response is all loop and copy overhead otherwise. */
static inline __attribute__((always_inline)) void
far_walk(int nd, const double complex *M, const double complex *ub0,
         long hops, int rightwards, double complex *ub)
{
    double complex v[4], w[4];
    for (int d = 0; d < nd; d++)
        v[d] = ub0[d];
    for (long h = 0; h < hops; h++) {
        matvec(nd, M, v, w);
        for (int d = 0; d < nd; d++)
            v[d] = w[d];
    }
    double complex *near = rightwards ? ub : ub + nd;
    for (int d = 0; d < nd; d++)
        near[d] = v[d];
    matvec(nd, M, v, rightwards ? ub + nd : ub);
}

/* Boundary displacements (left, right: 2 nd values) of the cell `hops`
 * cells beyond a loaded cell, to the right (from the loaded cell's right
 * boundary ub0) or to the left (from its left boundary). */
void st_rec_far_boundary(const line_state *ls, const double complex *ub0,
                         long hops, int rightwards, double complex *ub)
{
    const double complex *M = rightwards ? ls->P : ls->Q;
    if (ls->nd == 2)
        far_walk(2, M, ub0, hops, rightwards, ub);
    else
        far_walk(4, M, ub0, hops, rightwards, ub);
}

/* w of rail r at point q of a cell whose boundary displacements are ub:
 * only the two end nodes of q's segment are recovered from the interior
 * operator (u_I = −X u_B); nd a constant once inlined. */
static inline __attribute__((always_inline)) double complex
far_point_nd(int nd, const line_state *ls, const point_op *q,
             const double complex *ub, int r)
{
    int nb = 2 * nd, ni = ls->nt - nb, last = ls->nt / nd - 1;
    double complex u[8];
    int n0 = q->node >= 0 ? q->node : q->seg;
    int nn = q->node >= 0 ? 1 : 2;
    for (int k = 0; k < nn; k++) {
        int node = n0 + k;
        for (int d = 0; d < 2; d++) {
            int dof = 2 * r + d;
            double complex v;
            if (node == 0) {
                v = ub[dof];
            } else if (node == last) {
                v = ub[nd + dof];
            } else {
                const double complex *x = ls->X + (node - 1) * nd + dof;
                v = 0.0;
                for (int b = 0; b < nb; b++)
                    v -= x[b * ni] * ub[b];
            }
            u[2 * k + d] = v;
        }
    }
    if (q->node >= 0)
        return u[0];
    return q->T[0] * u[0] + q->T[2] * u[1] + q->T[4] * u[2] + q->T[6] * u[3];
}

static double complex far_point_w(const line_state *ls, const point_op *q,
                                  const double complex *ub, int r)
{
    return ls->nd == 2 ? far_point_nd(2, ls, q, ub, r)
                       : far_point_nd(4, ls, q, ub, r);
}

/* Responses resp of line ls to the force at point p (rail index rf for a
 * full line; both rails for symmetric loading of a full line). */
/* A unit force at a point as sparse loads on the loaded cell's DOFs: its
 * equivalent nodal forces Tᵀ e_w (rail p->rail for a single-loaded full
 * line, both rails for symmetric loading of a full line). */

void st_rec_force_load(const line_state *ls, st_loading loading,
                       const point_op *p, sparse_load *L)
{
    int nd = ls->nd, R = ls->R;
    L->n = 0;
    L->u = NULL;
    for (int r = 0; r < R; r++) {
        if (R == 2 && loading == ST_LOAD_SINGLE && r != p->rail)
            continue;
        if (p->node >= 0) {
            L->dof[L->n] = p->node * nd + 2 * r;
            L->c[L->n++] = 1.0;
            continue;
        }
        for (int k = 0; k < 2; k++) {
            L->dof[L->n] = p->seg * nd + 2 * r + k;
            L->c[L->n++] = p->T[2 * k];
            L->dof[L->n] = (p->seg + 1) * nd + 2 * r + k;
            L->c[L->n++] = p->T[2 * (2 + k)];
        }
    }
}

/* Displacement of loaded-cell DOF `dof` under the sparse load L. */
double complex st_rec_u_dof(const line_state *ls, const sparse_load *L, int dof)
{
    if (L->u)
        return L->u[dof];
    double complex s = 0.0;
    for (int k = 0; k < L->n; k++)
        s += ls->G[dof + (size_t)L->dof[k] * ls->nt] * L->c[k];
    return s;
}

/* w of rail r at point q of the loaded cell. */
static double complex loaded_point_w(const line_state *ls,
                                     const sparse_load *L, const point_op *q,
                                     int r)
{
    int nd = ls->nd;
    if (q->node >= 0)
        return st_rec_u_dof(ls, L, q->node * nd + 2 * r);
    int a = q->seg * nd + 2 * r, b = (q->seg + 1) * nd + 2 * r;
    return q->T[0] * st_rec_u_dof(ls, L, a) + q->T[2] * st_rec_u_dof(ls, L, a + 1) +
           q->T[4] * st_rec_u_dof(ls, L, b) + q->T[6] * st_rec_u_dof(ls, L, b + 1);
}

/* Responses q[0..n_resp-1] of line ls to the unit force at p, from its
 * loaded-cell solution u_sol (or the Green's matrix G when NULL). */
static int one_force(const st_track *t, double omega, line_state *ls,
                     st_loading loading, const point_op *p,
                     const point_op *q, size_t n_resp, double complex *out,
                     const double complex *u_sol, st_error *err)
{
    int nd = ls->nd, nt = ls->nt, R = ls->R, rf = p->rail;
    sparse_load L;
    st_rec_force_load(ls, loading, p, &L);
    L.u = u_sol; /* its loaded-cell solution, or NULL: use G */
    double complex ul[4], ur[4];
    int have_b = 0;
    /* the boundary values carried outwards so far, per side: responses
     * further out continue from there instead of from the loaded cell */
    double complex carry[2][4];
    long carried[2] = {-1, -1};
    for (size_t i = 0; i < n_resp; i++) {
        int r = R == 2 ? q[i].rail : 0;
        if (q[i].cell == p->cell) {
            out[i] = loaded_point_w(ls, &L, &q[i], r);
            int loaded = R == 1 || loading == ST_LOAD_SYMMETRIC || r == rf;
            if (loaded && p->node < 0 && q[i].node < 0 && q[i].seg == p->seg) {
                double complex g = 0.0;
                if (fabs(q[i].s - p->s) <= SNAP_REL * t->period) {
                    g = p->G[0];
                } else {
                    int rc = same_segment_g(t, omega, p, &q[i], &g, err);
                    if (rc != ST_OK)
                        return rc;
                }
                out[i] += g;
            }
            continue;
        }
        long hops = q[i].cell > p->cell ? q[i].cell - p->cell - 1
                                        : p->cell - q[i].cell - 1;
        if (hops > PROP_MAX_CELLS)
            ST_ERROR(err, ST_EINVAL, "receptance: points %ld cells apart are "
                     "too far apart", hops);
        double complex ub[8];
        if (!have_b) {
            for (int d = 0; d < nd; d++) {
                ul[d] = st_rec_u_dof(ls, &L, d);
                ur[d] = st_rec_u_dof(ls, &L, nt - nd + d);
            }
            have_b = 1;
        }
        int right = q[i].cell > p->cell;
        if (carried[right] < 0 || carried[right] > hops) {
            for (int d = 0; d < nd; d++)
                carry[right][d] = right ? ur[d] : ul[d];
            carried[right] = 0;
        }
        /* ub: the near boundary of the cell `hops` out, then its far one */
        st_rec_far_boundary(ls, carry[right], hops - carried[right], right, ub);
        for (int d = 0; d < nd; d++)
            carry[right][d] = right ? ub[d] : ub[nd + d];
        carried[right] = hops;
        out[i] = far_point_w(ls, &q[i], ub, r);
    }
    return ST_OK;
}

/* The per-frequency part: check f, segment stiffnesses. */
int st_rec_begin(const st_track *t, double f_hz, size_t n_force,
                 size_t n_resp, st_rec_ws *ws, st_error *err)
{
    if (!(f_hz > 0.0) || !isfinite(f_hz))
        ST_ERROR(err, ST_EINVAL, "receptance: frequency %g Hz must be > 0",
                 f_hz);
    if (n_force > ws->max_points || n_resp > ws->max_points)
        ST_ERROR(err, ST_EINVAL, "receptance: %zu/%zu points exceed the "
                 "workspace's %zu", n_force, n_resp, ws->max_points);
    double fmax_design = fmax(t->c.solver.fmax, 2500.0);
    if (f_hz > fmax_design)
        ST_ERROR(err, ST_EINVAL, "receptance: %g Hz is above the band the "
                 "track was built for (max(solver.fmax, 2500 Hz) = %g Hz)",
                 f_hz, fmax_design);
    if (ws->prep_f == f_hz && ws->prep_t == t)
        return ST_OK; /* the same frequency again: segments and shape
                       * functions still hold */
    ws->prep_f = -1.0;
    ws->prep_lines = 0;
    ws->n_cache = 0;
    ws->n_last = 0;
    memo_select(t, f_hz, ws);
    st_rail_wave_at(&t->c.rail, 2.0 * M_PI * f_hz, &ws->wave);
    int rc = base_segments(t, ws, err);
    if (rc == ST_OK) {
        ws->prep_f = f_hz;
        ws->prep_t = t;
    }
    return rc;
}

/* Whether the workspace's point locations are t's (the same track, or one
 * with the same cells). */
static int geo_same_track(const st_track *t, const st_rec_ws *ws)
{
    return ws->geo_t == t && ws->geo_x0 == t->x0 &&
           ws->geo_period == t->period && t->n_base == ws->n_base_seg + 1 &&
           memcmp(ws->geo_base_s, t->base_s,
                  t->n_base * sizeof *t->base_s) == 0;
}

/* Slot `slot` (operator p) again for the point it held at the last
 * evaluation, at this frequency: its location stands and its shape
 * functions are its entry of the cache, if that is already there (the
 * same points in the same order add the same entries, frequency after
 * frequency).  0: prepare it afresh. */
static int point_again(const st_track *t, const st_rec_ws *ws,
                       const st_point *pt, size_t slot, point_op *p)
{
    const st_point *g = &ws->geo_pt[slot];
    if (g->x != pt->x || g->rail != pt->rail)
        return 0;
    int k = ws->geo_split[slot];
    if (k == SPLIT_NODE)
        return 1;
    if (k < 0 || (size_t)k >= ws->n_cache)
        return 0;
    const shape_cache *e = &ws->cache[k];
    double d1 = p->s - t->base_s[p->seg], d2 = t->base_s[p->seg + 1] - p->s;
    double tol = 1e-12 * t->period;
    if (!(fabs(e->d1 - d1) <= tol && fabs(e->d2 - d2) <= tol))
        return 0;
    memcpy(p->T, e->T, sizeof p->T);
    memcpy(p->G, e->G, sizeof p->G);
    return 1;
}

static int prepare_slot(const st_track *t, double omega, const st_point *pt,
                        size_t slot, int again, st_rec_ws *ws, st_error *err)
{
    point_op *p = &ws->pts[slot];
    if (again && point_again(t, ws, pt, slot, p))
        return ST_OK;
    int rc = point_prepare(t, omega, pt, ws, p, &ws->geo_split[slot], err);
    ws->geo_pt[slot] = *pt;
    return rc;
}

int st_rec_prepare_points(const st_track *t, double omega,
                          const st_point *force, size_t n_force,
                          const st_point *resp, size_t n_resp, st_rec_ws *ws,
                          st_error *err)
{
    int rc = ST_OK;
    int same = geo_same_track(t, ws);
    size_t held_f = same ? ws->geo_n[0] : 0, held_r = same ? ws->geo_n[1] : 0;
    for (size_t j = 0; rc == ST_OK && j < n_force; j++)
        rc = prepare_slot(t, omega, &force[j], j, j < held_f, ws, err);
    for (size_t i = 0; rc == ST_OK && i < n_resp; i++)
        rc = prepare_slot(t, omega, &resp[i], ws->max_points + i, i < held_r,
                          ws, err);
    /* a failure leaves slots half set: hold none */
    int keep = rc == ST_OK && t->n_base == ws->n_base_seg + 1;
    ws->geo_t = keep ? t : NULL;
    ws->geo_n[0] = keep ? n_force : 0;
    ws->geo_n[1] = keep ? n_resp : 0;
    if (keep && !same) {
        ws->geo_x0 = t->x0;
        ws->geo_period = t->period;
        memcpy(ws->geo_base_s, t->base_s, t->n_base * sizeof *t->base_s);
    }
    return rc;
}

/* Responses with the line states ready.  The forces are ws->pts[0..nf)
 * and the responses ws->pts[max_points ..); they come in groups: force j
 * belongs to group j / gf and sees the responses of its group,
 * [g gr, (g+1) gr).  alpha holds, group by group, gr × gf blocks. */
static int responses(const st_track *t, double omega, st_loading loading,
                     const st_point *force, const st_point *resp, size_t nf,
                     size_t gf, size_t gr, st_rec_ws *ws,
                     double complex *alpha, st_error *err)
{
    const point_op *pf = ws->pts, *pr = ws->pts + ws->max_points;
    int nl = (!t->mirror || loading == ST_LOAD_SYMMETRIC || !t->bed) ? 1 : 2;
    double complex *out[2] = {alpha, ws->anti};
    size_t ng = nf / gf, n = ng * gf * gr;
    if (nl == 2 && n > ws->n_anti)
        ST_ERROR(err, ST_EINVAL, "receptance: workspace too small for %zu "
                 "single-loading receptances", n);
    for (int l = 0; l < nl; l++) {
        line_state *ls = &ws->line[l];
        int rc = ST_OK;
        if (nf > G_MIN_FORCES) {
            rc = st_rec_ensure_G(ls, err);
        } else if (!ls->have_G) { /* every force's loaded cell at once */
            sparse_load L[G_MIN_FORCES];
            for (size_t j = 0; j < nf; j++)
                st_rec_force_load(ls, loading, &pf[j], &L[j]);
            rc = st_rec_solve_loads(ls, L, nf, ws->u, err);
        }
        if (rc != ST_OK)
            return rc;
        for (size_t j = 0; j < nf; j++) {
            size_t g = j / gf;
            rc = one_force(t, omega, ls, loading, &pf[j], pr + g * gr, gr,
                           out[l] + g * gf * gr + (j % gf) * gr,
                           ls->have_G ? NULL : ws->u + j * (size_t)ls->nt, err);
            if (rc != ST_OK)
                return rc;
        }
    }
    /* keep the forces' solutions for st_track_power (one line, dense) */
    ws->n_last = 0;
    if (nl == 1 && !ws->line[0].have_G && loading == ST_LOAD_SYMMETRIC) {
        memcpy(ws->last_pts, force, nf * sizeof *force);
        ws->n_last = nf;
    }
    if (t->mirror && loading == ST_LOAD_SINGLE) {
        /* α = ½(α_sym ± α_anti): + on the loaded rail, − on the other; a
         * rigid base does not couple the rails (α_anti = α_sym). */
        const double complex *anti = t->bed ? ws->anti : alpha;
        for (size_t j = 0; j < nf; j++) {
            size_t g = j / gf;
            for (size_t i = 0; i < gr; i++) {
                double sg = resp[g * gr + i].rail == force[j].rail ? 1.0 : -1.0;
                size_t k = g * gf * gr + (j % gf) * gr + i;
                alpha[k] = 0.5 * (alpha[k] + sg * anti[k]);
            }
        }
    }
    for (size_t k = 0; k < n; k++)
        if (!isfinite(creal(alpha[k])) || !isfinite(cimag(alpha[k])))
            ST_ERROR(err, ST_ENAN, "receptance at %g Hz is not finite",
                     omega / (2.0 * M_PI));
    return ST_OK;
}

/* Line states of the frequency: sym (and anti for single loading) or full. */
int st_rec_prepare_lines(const st_track *t, double omega, st_loading loading,
                         st_rec_ws *ws, st_error *err)
{
    /* ws->prep_lines: bit 0 the first line (sym or full), bit 1 anti; both
     * are kept until st_rec_begin sees another frequency */
    int rc = ST_OK;
    if (!(ws->prep_lines & 1)) {
        rc = st_line_prepare(t, omega, t->mirror ? LINE_SYM : LINE_FULL, ws,
                             &ws->line[0], err);
        if (rc == ST_OK)
            ws->prep_lines |= 1;
    }
    if (rc == ST_OK && t->mirror && loading == ST_LOAD_SINGLE && t->bed &&
        !(ws->prep_lines & 2)) {
        rc = st_line_prepare(t, omega, LINE_ANTI, ws, &ws->line[1], err);
        if (rc == ST_OK)
            ws->prep_lines |= 2;
    }
    if (rc != ST_OK)
        ws->prep_f = -1.0; /* a failed set-up is not reused */
    return rc;
}

int st_receptance_eval(const st_track *t, double f_hz, st_loading loading,
                       const st_point *force, size_t n_force,
                       const st_point *resp, size_t n_resp, st_rec_ws *ws,
                       double complex *alpha, st_error *err)
{
    double omega = 2.0 * M_PI * f_hz;
    int rc = st_rec_begin(t, f_hz, n_force, n_resp, ws, err);
    if (rc == ST_OK)
        rc = st_rec_prepare_points(t, omega, force, n_force, resp, n_resp, ws, err);
    if (rc == ST_OK)
        rc = st_rec_prepare_lines(t, omega, loading, ws, err);
    if (rc == ST_OK)
        rc = responses(t, omega, loading, force, resp, n_force, n_force,
                       n_resp, ws, alpha, err);
    return rc;
}

int st_receptance_eval_groups(const st_track *t, double f_hz,
                              st_loading loading, const st_point *pts,
                              size_t n, size_t n_groups, st_rec_ws *ws,
                              double complex *alpha, st_error *err)
{
    double omega = 2.0 * M_PI * f_hz;
    size_t nt = n * n_groups;
    int rc = st_rec_begin(t, f_hz, nt, nt, ws, err);
    if (rc == ST_OK)
        rc = st_rec_prepare_points(t, omega, pts, nt, pts, nt, ws, err);
    if (rc == ST_OK)
        rc = st_rec_prepare_lines(t, omega, loading, ws, err);
    if (rc == ST_OK)
        rc = responses(t, omega, loading, pts, pts, nt, n, n, ws, alpha, err);
    return rc;
}

int st_receptance_eval_fans(const st_track *t, double f_hz,
                            st_loading loading, const st_point *force,
                            const st_point *resp, size_t n_resp,
                            size_t n_fans, st_rec_ws *ws,
                            double complex *alpha, st_error *err)
{
    double omega = 2.0 * M_PI * f_hz;
    size_t nr = n_resp * n_fans;
    int rc = st_rec_begin(t, f_hz, n_fans, nr, ws, err);
    if (rc == ST_OK)
        rc = st_rec_prepare_points(t, omega, force, n_fans, resp, nr, ws, err);
    if (rc == ST_OK)
        rc = st_rec_prepare_lines(t, omega, loading, ws, err);
    if (rc == ST_OK)
        rc = responses(t, omega, loading, force, resp, n_fans, 1, n_resp, ws,
                       alpha, err);
    return rc;
}
