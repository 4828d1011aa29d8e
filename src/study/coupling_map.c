/* src/study/coupling_map.c — the coupling map (docs/MODES.md):
 * the undamped coupled modes of the finite model over a sweep of one case
 * key, tracked by the modal assurance criterion, with their energy
 * fractions, the intermodulation index per value and the band of the key
 * where it exceeds a threshold.
 *
 * Two paths to the model at one value:
 *  - isolating_layer.k: the free–free track-bed modes are solved once, and
 *    per value re-supported in their modal basis (st_bed_support) and the
 *    thread's model re-assembled in place (st_cmodel_set_bed: same layout,
 *    DOF map and storage).  This is exactly what a rebuild computes (the
 *    free–free modes do not depend on k_g), only without the plate solve
 *    and the layout;
 *  - any other key: the caller's case with key = value
 *    (st_case_with_number, which validates it) and a full rebuild.
 *
 * MAC coordinates.  The DOFs of the model are not comparable from value to
 * value: the bed DOFs are the modal coordinates of the *supported* modes,
 * whose shapes, order and signs change with k_g.  The MAC is therefore
 * taken on physical displacements sampled at fixed points — the wheel, the
 * rail at every FE node, the track bed of every unit on its sampling grid
 * (st_bed_modes.grid_*, or the fastener nodes if the set has no grid) —
 * each weighted by a lumped mass (wheel mass; rail mass per length times
 * the node's share of the elements; the unit's mass μ L W (times 1/2 when
 * the model is folded) spread evenly over the grid points), so that the
 * weighted inner product approximates the kinetic-energy one.  The samples
 * are stored already scaled by √weight.
 *
 * Threads: OpenMP over the values of a block of ST_CMAP_CHUNK values (one
 * model per thread), then the tracking of the block, sequentially, against
 * the last value of the previous block.  BLAS threads are the caller's
 * (the CLI and the tests run BLAS on one thread; the library does not set
 * them): each value's arithmetic is then the same whatever thread solves
 * it, so the map does not depend on the number of OpenMP threads. */
#include <cblas.h>
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../modes/modes_impl.h"
#include "../case/case_impl.h"

#define KEY_K "isolating_layer.k"

void st_cmap_opts_init(st_cmap_opts *o)
{
    memset(o, 0, sizeof *o);
    o->f_max = ST_CMAP_F_MAX;
    o->mac_min = ST_CMAP_MAC_MIN;
    o->threshold = ST_CMAP_THRESHOLD;
}

void st_cmap_free(st_cmap *m)
{
    if (!m)
        return;
    free(m->values);
    free(m->index);
    free(m->n_modes);
    free(m->pt);
    free(m->band);
    free(m->band_open);
    free(m);
}

/* What the map shares between the threads (read only in the loop). */
typedef struct {
    const st_case *c;
    const st_cmap_opts *o;
    int fast;                 /* isolating_layer.k path */
    st_bed_modes *free_modes; /* fast path: free–free set, solved once */
    double mu;                /* kg/m², slab section */
} shared;

/* One thread's model (fast path: re-bedded per value). */
typedef struct {
    st_cmodel *cm;
    st_bed_modes *bed;
} worker;

/* The result of one value. */
typedef struct {
    st_modes *s;      /* shapes freed once V is filled */
    double *V;        /* nc × n_modes MAC coordinates, √weight-scaled */
    size_t nc;
    double index;
    size_t n_dof;
    int rc;
    st_error err;
} slot;

static void slot_clear(slot *sl)
{
    st_modes_free(sl->s);
    free(sl->V);
    memset(sl, 0, sizeof *sl);
}

/* Number of MAC coordinates of model m. */
static size_t n_coords(const st_cmodel *m)
{
    size_t nb = !m->bed ? 0 : m->bed->n_grid ? m->bed->n_grid : m->bed->n_nodes;
    return m->n_wheels + (m->has_rail ? (size_t)m->R * m->n_nodes : 0) +
           (size_t)m->n_units * nb;
}

/* Samples of every mode of s at the fixed points, times √weight. */
static int fill_coords(const st_case *c, double mu, const st_cmodel *m,
                       slot *sl, st_error *err)
{
    const st_modes *s = sl->s;
    size_t nc = n_coords(m), k = s->n_modes, n = m->n;
    sl->nc = nc;
    sl->V = malloc((nc * k > 0 ? nc * k : 1) * sizeof *sl->V);
    if (!sl->V)
        ST_ERROR(err, ST_ENOMEM, "coupling map: out of memory");
    const st_bed_modes *b = m->bed;
    size_t ng = !b ? 0 : b->n_grid ? b->n_grid : b->n_nodes;
    const double *G = !b ? NULL : b->n_grid ? b->grid_shape : b->shape;
    double wb = b ? sqrt(m->bed_scale * mu * c->slab.length *
                         c->slab.slab.width / (double)ng) : 0.0;
    for (size_t r = 0; r < k; r++) {
        const double complex *x = s->shape + r * n;
        double *v = sl->V + r * nc;
        size_t q = 0;
        for (size_t w = 0; w < m->n_wheels; w++)
            v[q++] = sqrt(m->M[m->wheel_dof[w] * (n + 1)]) *
                     creal(x[m->wheel_dof[w]]);
        for (int rl = 0; m->has_rail && rl < m->R; rl++)
            for (size_t j = 0; j < m->n_nodes; j++) {
                double lo = j > 0 ? m->node_x[j] - m->node_x[j - 1] : 0.0;
                double hi = j + 1 < m->n_nodes ? m->node_x[j + 1] - m->node_x[j]
                                               : 0.0;
                double wr = sqrt(c->rail.mass * 0.5 * (lo + hi));
                v[q++] = wr * creal(x[m->rail_dof[(size_t)rl * m->n_nodes + j]]);
            }
        for (int u = 0; b && u < m->n_units; u++) {
            const double complex *qu = x + m->bed_dof0 + (size_t)u * m->n_bed;
            for (size_t g = 0; g < ng; g++) {
                double w = 0.0;
                for (size_t i = 0; i < m->n_bed; i++)
                    w += G[g + m->bed_mode[i] * ng] * creal(qu[i]);
                v[q++] = wb * w;
            }
        }
    }
    return ST_OK;
}

/* The model's options: n_units 0 is resolved from the case the model is
 * built on (st_cmodel_alloc). */
static void model_opts(const st_cmap_opts *o, st_cm_opts *co)
{
    st_cm_opts_init(co);
    if (o->n_units > 0)
        co->n_units = o->n_units;
    if (o->elems_per_span > 0)
        co->elems_per_span = o->elems_per_span;
}

/* Fast path: re-support, re-bed the thread's model. */
static int model_fast(const shared *sh, double v, worker *w, st_error *err)
{
    st_case cv = *sh->c;
    cv.isolating_layer.k = v;
    st_bed_modes *bed = NULL;
    int rc = st_bed_support(sh->free_modes, v, cv.isolating_layer.loss_factor,
                            sh->mu, cv.slab.damping_ratio, &bed, err);
    if (rc)
        return rc;
    if (!w->cm) {
        st_cm_opts co;
        model_opts(sh->o, &co);
        rc = st_cmodel_alloc(&cv, bed, &co, &w->cm, err);
        /* the rail block's reduction serves every value of the thread,
         * and its factors the Lanczos solve below f_max */
        if (!rc)
            rc = st_cmodel_keep_reduction(w->cm, err);
        if (!rc)
            rc = st_cmodel_use_lanczos(w->cm, err);
    } else {
        rc = st_cmodel_set_bed(w->cm, &cv, bed, err);
    }
    if (rc) {
        st_bed_modes_free(bed);
        return rc;
    }
    st_bed_modes_free(w->bed); /* the model now points at bed */
    w->bed = bed;
    return ST_OK;
}

/* Full path: the case with key = v, a full rebuild. */
static int model_full(const shared *sh, double v, worker *w, st_case *cv,
                      st_error *err)
{
    const st_cmap_opts *o = sh->o;
    int rc = st_case_with_number(sh->c, o->key, v, cv, err);
    st_cmodel_free(w->cm);
    st_bed_modes_free(w->bed);
    w->cm = NULL;
    w->bed = NULL;
    st_cm_opts co;
    if (!rc)
        rc = st_bed_modes_for_case(cv, 1, &w->bed, err);
    model_opts(o, &co);
    if (!rc)
        rc = st_cmodel_alloc(cv, w->bed, &co, &w->cm, err);
    /* the fast path's solver (the same numbers for the same model) */
    if (!rc)
        rc = st_cmodel_use_lanczos(w->cm, err);
    return rc;
}

static void solve_one(const shared *sh, size_t i, worker *w, slot *sl)
{
    st_case cv = *sh->c;
    double v = sh->o->values[i];
    st_error *err = &sl->err;
    int rc = sh->fast ? model_fast(sh, v, w, err)
                      : model_full(sh, v, w, &cv, err);
    st_modes_opts mo;
    st_modes_opts_init(&mo);
    mo.f_max = sh->o->f_max;
    mo.damped = 0;
    if (!rc)
        rc = st_modes_solve(w->cm, &mo, &sl->s, err);
    double mu = sh->mu;
    st_section sec;
    if (!rc && !sh->fast && cv.slab.model != ST_BED_RIGID &&
        (rc = st_section_eval(&cv.slab, &sec, err)) == ST_OK)
        mu = sec.mu;
    if (!rc)
        rc = fill_coords(&cv, mu, w->cm, sl, err);
    if (!rc) {
        sl->index = st_intermod_index(sl->s, NULL);
        free(sl->s->shape); /* not needed any more: keep the block small */
        sl->s->shape = NULL;
    }
    sl->n_dof = rc ? 0 : st_cmodel_n_dof(w->cm);
    sl->rc = rc;
}

/* The fast path's shared set-up and the checks of the key and values. */
static int setup(const st_case *c, const st_cmap_opts *o, shared *sh,
                 st_error *err)
{
    memset(sh, 0, sizeof *sh);
    sh->c = c;
    sh->o = o;
    const st_case_key *key;
    st_error e;
    if (st_case_key_by_name(o->key, &key, &e) != ST_OK)
        ST_ERROR(err, ST_EINVAL, "coupling map: --param %s", e.msg);
    if (o->n_values < 1 || !(o->f_max > 0.0) || !(o->mac_min >= 0.0) ||
        !(o->mac_min <= 1.0))
        ST_ERROR(err, ST_EINVAL, "coupling map: need values (%zu), f_max > 0 "
                 "(%g Hz) and 0 <= mac_min <= 1 (%g)", o->n_values, o->f_max,
                 o->mac_min);
    sh->fast = strcmp(o->key, KEY_K) == 0 && !o->full_rebuild;
    if (!sh->fast)
        return ST_OK;
    if (c->slab.model == ST_BED_RIGID)
        ST_ERROR(err, ST_EINVAL, "coupling map: %s: the track bed is rigid "
                 "(slab.model = rigid): isolating_layer.k has no effect",
                 c->name);
    for (size_t i = 0; i < o->n_values; i++) {
        char why[256];
        if (st_case_check_range(key, o->values[i], why, sizeof why))
            ST_ERROR(err, ST_EINVAL, "coupling map: %s = %g: %s", o->key,
                     o->values[i], why);
    }
    st_section sc;
    int rc = st_section_eval(&c->slab, &sc, err);
    if (rc)
        return rc;
    sh->mu = sc.mu;
    return st_bed_modes_for_case(c, 0, &sh->free_modes, err);
}

/* Tracking state between blocks. */
typedef struct {
    double *V;       /* previous value's coordinates */
    size_t nc, k;
    size_t *branch;  /* their branches */
    void *scratch;
    long *match;
    double *mac;
} track;

static int track_value(track *t, slot *sl, size_t iv, const st_cmap_opts *o,
                       st_cmap *m, size_t *cap, st_error *err)
{
    size_t k = sl->s->n_modes;
    if (t->V && sl->nc != t->nc)
        ST_ERROR(err, ST_EINVAL, "coupling map: %s = %g changes the model "
                 "layout (%zu sampling points, %zu before): the modes cannot "
                 "be tracked", o->key, o->values[iv], sl->nc, t->nc);
    free(t->scratch);
    free(t->match);
    free(t->mac);
    t->scratch = malloc(st_mac_match_scratch(t->k, k));
    t->match = malloc((k ? k : 1) * sizeof *t->match);
    t->mac = malloc((k ? k : 1) * sizeof *t->mac);
    size_t *br = malloc((k ? k : 1) * sizeof *br);
    if (m->n_points + k > *cap) {
        size_t nc = 2 * (m->n_points + k);
        st_cmap_point *p = realloc(m->pt, nc * sizeof *p);
        if (p) {
            m->pt = p;
            *cap = nc;
        }
    }
    if (!t->scratch || !t->match || !t->mac || !br || m->n_points + k > *cap) {
        free(br);
        ST_ERROR(err, ST_ENOMEM, "coupling map: out of memory");
    }
    if (t->V)
        st_mac_match(sl->nc, NULL, t->V, t->k, sl->V, k, o->mac_min, t->match,
                     t->mac, t->scratch);
    for (size_t j = 0; j < k; j++) {
        long a = t->V ? t->match[j] : -1;
        br[j] = a >= 0 ? t->branch[a] : m->n_branches++;
        st_cmap_point *p = &m->pt[m->n_points++];
        p->value = iv;
        p->branch = br[j];
        p->freq_hz = sl->s->freq_hz[j];
        p->e_wheel = sl->s->e_wheel[j];
        p->e_rail = sl->s->e_rail[j];
        p->e_bed = sl->s->e_bed[j];
        p->mac = a >= 0 ? t->mac[j] : NAN;
        memcpy(p->label, sl->s->label[j], sizeof p->label);
    }
    free(t->V);
    free(t->branch);
    t->V = sl->V;
    sl->V = NULL;
    t->nc = sl->nc;
    t->k = k;
    t->branch = br;
    m->index[iv] = sl->index;
    m->n_modes[iv] = k;
    return ST_OK;
}

static st_cmap *map_alloc(size_t n)
{
    st_cmap *m = calloc(1, sizeof *m);
    if (!m)
        return NULL;
    m->n_values = n;
    m->values = malloc(n * sizeof *m->values);
    m->index = malloc(n * sizeof *m->index);
    m->n_modes = calloc(n, sizeof *m->n_modes);
    m->band = malloc((n + 1) / 2 * sizeof *m->band);
    m->band_open = malloc((n + 1) / 2 * sizeof *m->band_open);
    if (!m->values || !m->index || !m->n_modes || !m->band || !m->band_open) {
        st_cmap_free(m);
        return NULL;
    }
    return m;
}

/* Solve the values [i0, i1) into slots, in parallel. */
#define CMAP_PROGRESS_WHAT "undamped coupled modes of the values"

/* Values i0..i1-1 in parallel.  Progress as each value is solved, called
 * only by the team's thread 0 (the calling thread, as documented);
 * *reported: the count last reported. */
static void solve_block(const shared *sh, size_t i0, size_t i1, worker *w,
                        slot *sl, int nt, int *reported)
{
    long n = (long)(i1 - i0);
    int done = 0;
    const st_cmap_opts *o = sh->o;
#pragma omp parallel for schedule(dynamic, 1) num_threads(nt)
    for (long i = 0; i < n; i++) {
        solve_one(sh, i0 + (size_t)i, &w[omp_get_thread_num()], &sl[i]);
        int d;
#pragma omp atomic capture
        d = ++done;
        if (o->progress && omp_get_thread_num() == 0) {
            *reported = (int)i0 + d;
            o->progress(*reported, (int)o->n_values, CMAP_PROGRESS_WHAT,
                        o->progress_ctx);
        }
    }
}

static int run(const shared *sh, st_cmap *m, int nt, st_error *err)
{
    const st_cmap_opts *o = sh->o;
    worker *w = calloc((size_t)nt, sizeof *w);
    slot *sl = calloc(ST_CMAP_CHUNK, sizeof *sl);
    track t = {0};
    size_t cap = 0;
    int reported = 0;
    int rc = !w || !sl ? ST_ERROR_SET(err, ST_ENOMEM, "coupling map: out of "
                                      "memory") : ST_OK;
    for (size_t i0 = 0; !rc && i0 < o->n_values; i0 += ST_CMAP_CHUNK) {
        size_t i1 = i0 + ST_CMAP_CHUNK < o->n_values ? i0 + ST_CMAP_CHUNK
                                                     : o->n_values;
        solve_block(sh, i0, i1, w, sl, nt, &reported);
        for (size_t i = i0; i < i1 && !rc; i++) {
            if (sl[i - i0].rc) {
                *err = sl[i - i0].err;
                rc = sl[i - i0].rc;
            } else {
                rc = track_value(&t, &sl[i - i0], i, o, m, &cap, err);
            }
            if (i == 0 && !rc)
                m->n_dof = sl[0].n_dof;
        }
        for (size_t i = 0; sl && i < ST_CMAP_CHUNK; i++)
            slot_clear(&sl[i]);
        if (!rc && o->progress && reported < (int)i1) {
            reported = (int)i1;
            o->progress(reported, (int)o->n_values, CMAP_PROGRESS_WHAT,
                        o->progress_ctx);
        }
    }
    for (int k = 0; w && k < nt; k++) {
        st_cmodel_free(w[k].cm);
        st_bed_modes_free(w[k].bed);
    }
    free(t.V);
    free(t.branch);
    free(t.scratch);
    free(t.match);
    free(t.mac);
    free(w);
    free(sl);
    return rc;
}

int st_cmap_solve(const st_case *c, const st_cmap_opts *o, st_cmap **out,
                  st_error *err)
{
    *out = NULL;
    shared sh;
    int rc = setup(c, o, &sh, err);
    st_cmap *m = rc ? NULL : map_alloc(o->n_values);
    if (!rc && !m)
        rc = ST_ERROR_SET(err, ST_ENOMEM, "coupling map: out of memory");
    int nt = o->n_threads > 0 ? o->n_threads : omp_get_max_threads();
    if (!rc) {
        memcpy(m->values, o->values, o->n_values * sizeof *m->values);
        m->resupported = sh.fast;
        rc = run(&sh, m, nt, err);
    }
    st_bed_modes_free(sh.free_modes);
    if (!rc)
        m->n_bands = st_cmap_bands(o->n_values, m->values, m->index,
                                   o->threshold, o->log_spacing, m->band,
                                   m->band_open);
    if (rc)
        st_cmap_free(m);
    else
        *out = m;
    return rc;
}
