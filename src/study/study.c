/* src/study/study.c — design studies (include/slabtrack_study.h,
 * docs/STUDY.md).
 *
 * Set-up, once: the case's frequency grid, its roughness (unless a
 * [roughness] key is varied) and, for a plate or beam bed when no [slab]
 * key is varied, the free–free track-bed modes.  Per design: a copy of
 * the case with the design's keys set (st_case_set_number, the parser's
 * range checks, then st_case_validate), the supported bed modes
 * (re-supported from the free–free set, st_bed_support — what
 * st_bed_modes_for_case computes, without the plate solve), then
 *  - stationary: st_power_spectra_compute on one thread (force, powers,
 *    energy balance), the sweep's totals;
 *  - moving: st_moving_spectra_compute (the moving-load Green's function);
 * and the undamped coupled modes of the finite model for the P2 family and
 * the intermodulation index (docs/MODES.md).  Every design runs serially
 * on one thread: its numbers do not depend on where or when it runs.
 * When only [isolating_layer] keys vary, a thread keeps its coupled model
 * and re-beds it per design (what a rebuild computes, without the
 * allocation: 4 dense n × n matrices, n ≈ 700, freshly paged each time). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <omp.h>

#include "slabtrack_study.h"
#include "../case/case_impl.h"
#include "../power/power_impl.h"
#include "../track/track_impl.h" /* st_rail_memo */
#include "../vehicle/vehicle_impl.h" /* st_vehicle_memo */
#include "../modes/modes_impl.h" /* st_cmodel_keep_reduction */


struct st_study {
    st_case c;
    st_study_opts o;
    double bands[ST_STUDY_MAX_BANDS][2];
    size_t n_keys;
    const st_case_key *key[ST_STUDY_MAX_KEYS];
    char name[ST_STUDY_MAX_KEYS][160];
    double *f;
    size_t nf;
    size_t n_thirds;
    int third_k[ST_STUDY_MAX_THIRDS];
    st_roughness *rough;      /* NULL: built per design */
    st_bed_modes *free_modes; /* NULL: bed built per design */
    int reuse_model;          /* only [isolating_layer] keys vary: a
                               * thread's coupled model is re-bedded */
};

/* A thread's coupled model kept from design to design (reuse_model), and
 * the supported bed it points at. */
typedef struct {
    st_cmodel *cm;
    st_bed_modes *bed;
    st_rail_memo *rail; /* the wheels' rail shape functions by frequency */
    st_vehicle_memo *veh; /* the wheel receptance A_W by frequency */
} model_cache;

/* Entries of a thread's rail memo per frequency (a wheel off the nodes
 * takes one; more wheels are computed as without a memo), and the most
 * memory it may take: 16 × 2000 frequencies of the 1 Hz grid = 23 MB. */
#define RAIL_MEMO_PER_F 16
#define RAIL_MEMO_MAX_BYTES (64u << 20)

static const char *const grid_keys[] = {"solver.fmin", "solver.fmax",
                                        "solver.df", "solver.points",
                                        "solver.log", NULL};

void st_study_free(st_study *s)
{
    if (!s)
        return;
    free(s->f);
    st_roughness_free(s->rough);
    st_bed_modes_free(s->free_modes);
    free(s);
}

static int varies_section(const st_study *s, const char *sec)
{
    size_t n = strlen(sec);
    for (size_t i = 0; i < s->n_keys; i++)
        if (strncmp(s->name[i], sec, n) == 0 && s->name[i][n] == '.')
            return 1;
    return 0;
}

static int check_keys(st_study *s, const char *const *keys, size_t n,
                      st_error *err)
{
    if (n > ST_STUDY_MAX_KEYS)
        ST_ERROR(err, ST_EINVAL, "study: %zu keys, at most %d", n,
                 ST_STUDY_MAX_KEYS);
    for (size_t i = 0; i < n; i++) {
        int rc = st_case_numeric_key(keys[i], &s->key[i], err);
        if (rc != ST_OK)
            return rc;
        for (size_t g = 0; grid_keys[g]; g++)
            if (strcmp(keys[i], grid_keys[g]) == 0)
                ST_ERROR(err, ST_EINVAL, "%s: the frequency grid is the "
                         "study's own (--fmin/--fmax/--df/--points), not a "
                         "design key", keys[i]);
        for (size_t j = 0; j < i; j++)
            if (s->key[j] == s->key[i])
                ST_ERROR(err, ST_EINVAL, "%s: key given twice", keys[i]);
        snprintf(s->name[i], sizeof s->name[i], "%s", keys[i]);
    }
    s->n_keys = n;
    return ST_OK;
}

static void thirds(st_study *s)
{
    double f0 = s->f[0], f1 = s->f[s->nf - 1];
    s->n_thirds = 0;
    for (int k = -30; k <= 13 && s->n_thirds < ST_STUDY_MAX_THIRDS; k++) {
        double lo, hi;
        st_third_octave_edges(k, &lo, &hi);
        if (lo >= f0 && hi <= f1)
            s->third_k[s->n_thirds++] = k;
    }
}

/* Whether the study of case c over its keys uses one free–free bed set
 * (re-supported per design): a plate or beam bed with the slab and what
 * lies under the layer fixed (a free–free set carries the baseplate and
 * its foundation). */
static int uses_free_modes(const st_study *s, const st_case *c)
{
    return !varies_section(s, "slab") && !varies_section(s, "foundation") &&
           (c->slab.model == ST_BED_PLATE || c->slab.model == ST_BED_BEAM);
}

/* The study's free–free set: a copy of given (checked) or built. */
static int free_set(st_study *s, const st_case *c, const st_bed_modes *given,
                    st_error *err)
{
    if (!given)
        return st_bed_modes_for_case(c, 0, &s->free_modes, err);
    size_t n_nodes = 2 * (size_t)c->slab.fasteners;
    if (given->supported || given->n_nodes != n_nodes)
        ST_ERROR(err, ST_EINVAL, "study: the given track-bed modes are not "
                 "the free-free set of this case (%s, %zu nodes for %zu)",
                 given->supported ? "supported" : "free-free",
                 given->n_nodes, n_nodes);
    if (!(s->free_modes = st_bed_modes_copy(given)))
        ST_ERROR(err, ST_ENOMEM, "study: out of memory");
    return ST_OK;
}

int st_study_alloc(const st_case *c, const char *const *keys, size_t n_keys,
                   const st_study_opts *o, st_study **out, st_error *err)
{
    return st_study_alloc_with_bed(c, keys, n_keys, o, NULL, out, err);
}

const st_bed_modes *st_study_free_modes(const st_study *s)
{
    return s->free_modes;
}

int st_study_alloc_with_bed(const st_case *c, const char *const *keys,
                            size_t n_keys, const st_study_opts *o,
                            const st_bed_modes *free_modes, st_study **out,
                            st_error *err)
{
    *out = NULL;
    st_study *s = calloc(1, sizeof *s);
    if (!s)
        ST_ERROR(err, ST_ENOMEM, "study: out of memory");
    s->c = *c;
    if (o)
        s->o = *o;
    if (!(s->o.modes_fmax > 0.0))
        s->o.modes_fmax = 200.0; /* the coupling map's default */
    int rc = check_keys(s, keys, n_keys, err);
    if (rc == ST_OK && s->o.formulation != ST_STUDY_STATIONARY &&
        s->o.formulation != ST_STUDY_MOVING)
        rc = ST_ERROR_SET(err, ST_EINVAL, "study: formulation %d unknown",
                          s->o.formulation);
    if (rc == ST_OK && s->o.formulation == ST_STUDY_MOVING &&
        !c->solver.doppler)
        rc = ST_ERROR_SET(err, ST_EINVAL, "study: the moving formulation's "
                          "power needs the moving-load Green's function "
                          "(solver.doppler = exact)");
    if (rc == ST_OK && s->o.n_bands > ST_STUDY_MAX_BANDS)
        rc = ST_ERROR_SET(err, ST_EINVAL, "study: %zu bands, at most %d",
                          s->o.n_bands, ST_STUDY_MAX_BANDS);
    for (size_t b = 0; rc == ST_OK && b < s->o.n_bands; b++) {
        s->bands[b][0] = s->o.bands[b][0];
        s->bands[b][1] = s->o.bands[b][1];
        if (!(s->bands[b][0] > 0.0 && s->bands[b][1] > s->bands[b][0]))
            rc = ST_ERROR_SET(err, ST_EINVAL, "study: band %g-%g Hz: need 0 "
                              "< lo < hi", s->bands[b][0], s->bands[b][1]);
    }
    s->o.bands = NULL; /* the copy above is used */
    if (rc == ST_OK)
        rc = st_case_freq_grid(c, &s->f, &s->nf, err);
    if (rc == ST_OK)
        thirds(s);
    if (rc == ST_OK && !varies_section(s, "roughness"))
        rc = st_roughness_alloc(c, &s->rough, err);
    if (rc == ST_OK && uses_free_modes(s, c))
        rc = free_set(s, c, free_modes, err);
    if (rc != ST_OK) {
        st_study_free(s);
        return rc;
    }
    /* The layout, contact stiffness and every matrix entry but the bed's
     * depend on other sections: with only the isolating layer varied, the
     * model of one design re-bedded (st_cmodel_set_bed, as the coupling
     * map does) is the model of the next. */
    s->reuse_model = s->free_modes != NULL;
    for (size_t i = 0; i < s->n_keys; i++)
        if (strncmp(s->name[i], "isolating_layer.", 16) != 0)
            s->reuse_model = 0;
    *out = s;
    return ST_OK;
}

int st_study_design_case(const st_study *s, const double *values,
                         st_case *out, st_error *err)
{
    *out = s->c;
    for (size_t i = 0; i < s->n_keys; i++) {
        int rc = st_case_set_number(out, s->name[i], values[i], err);
        if (rc != ST_OK)
            return rc;
    }
    st_error e;
    if (st_case_validate(out, &e) != ST_OK)
        ST_ERROR(err, e.code ? e.code : ST_EINVAL, "%s", e.msg);
    return ST_OK;
}

/* The supported bed modes of design case c (NULL for the rigid model). */
static int design_bed(const st_study *s, const st_case *c, st_bed_modes **bed,
                      st_error *err)
{
    *bed = NULL;
    if (!s->free_modes)
        return st_bed_modes_for_case(c, 1, bed, err);
    st_section sec;
    int rc = st_section_eval(&c->slab, &sec, err);
    if (rc != ST_OK)
        return rc;
    return st_bed_support(s->free_modes, c->isolating_layer.k,
                          c->isolating_layer.loss_factor, sec.mu,
                          c->slab.damping_ratio, bed, err);
}

/* sqrt ∫ of column j of an n × nw PSD over [lo, hi], with scratch col. */
static double column_rms(const double *f, const double *psd, size_t n,
                         size_t nw, size_t j, double *col)
{
    for (size_t i = 0; i < n; i++)
        col[i] = psd[i * nw + j];
    return sqrt(st_band_integral(f, col, n, f[0], f[n - 1]));
}

/* The band totals of the metrics, from the PSDs f, force (wheel 1), pt,
 * bed over n samples. */
static void band_totals(const st_study *s, const double *f, size_t n,
                        const double *force1, const double *pt,
                        const double *bed, st_design_metrics *m)
{
    for (size_t b = 0; b < s->n_thirds; b++) {
        double lo, hi;
        st_third_octave_edges(s->third_k[b], &lo, &hi);
        m->third_force[b] = st_band_integral(f, force1, n, lo, hi);
        m->third_pt[b] = st_band_integral(f, pt, n, lo, hi);
        m->third_bed[b] = st_band_integral(f, bed, n, lo, hi);
    }
    for (size_t b = 0; b < s->o.n_bands; b++) {
        m->user_pt[b] = st_band_integral(f, pt, n, s->bands[b][0],
                                         s->bands[b][1]);
        m->user_bed[b] = st_band_integral(f, bed, n, s->bands[b][0],
                                          s->bands[b][1]);
    }
}

/* Totals under the stationary formulation: the sweep's row (sweep.c) and
 * the bands, the RMS rail deflection at the contacts. */
static int stationary(const st_study *s, const st_case *c,
                      const st_bed_modes *bed, const st_roughness *rough,
                      st_rail_memo *memo, st_vehicle_memo *vmemo,
                      st_design_metrics *m, st_error *err)
{
    st_track *t = NULL;
    st_power_spectra *p = NULL;
    st_power_opts po = {s->o.near_dist, 1};
    int rc = bed ? st_track_alloc_with_bed(c, bed, &t, err)
                 : st_track_alloc(c, &t, err);
    if (rc == ST_OK && memo) /* one thread: po.n_threads = 1 */
        st_track_lend_rail_memo(t, memo);
    if (rc == ST_OK)
        rc = st_power_spectra_compute_memo(t, rough, s->f, s->nf, &po, vmemo,
                                           &p, err);
    st_track_free(t);
    if (rc != ST_OK)
        return rc;
    size_t n = p->nf, nw = p->nw;
    double lo = p->f[0], hi = p->f[n - 1];
    double *col = malloc(2 * n * sizeof *col), *f1 = col + n;
    if (!col) {
        st_power_spectra_free(p);
        ST_ERROR(err, ST_ENOMEM, "study: out of memory");
    }
    st_sweep_row row;
    st_power_row_fill(p, &row); /* the sweep's totals, the same code */
    m->pt = row.pt;
    m->rail = row.rail;
    m->fastener = row.fastener;
    m->bed = row.bed;
    m->bed_near = row.bed_near;
    m->tl_db = row.tl_db;
    m->force_rms = row.force_rms;
    m->force_rms_max = row.force_rms_max;
    m->peak_pt_hz = row.peak_pt_hz;
    m->peak_bed_hz = row.peak_bed_hz;
    m->fpeak_hz = row.fpeak_hz;
    m->balance = row.balance;
    m->defl_rms_max = 0.0;
    for (size_t j = 0; j < nw; j++) {
        for (size_t i = 0; i < n; i++) {
            double complex u = p->u[i * nw + j];
            col[i] = creal(u * conj(u)) * p->sr[i];
        }
        m->defl_rms_max = fmax(m->defl_rms_max,
                               sqrt(st_band_integral(p->f, col, n, lo, hi)));
    }
    for (size_t i = 0; i < n; i++) {
        double complex F = p->F[i * nw];
        f1[i] = creal(F * conj(F)) * p->sr[i];
    }
    band_totals(s, p->f, n, f1, p->pt, p->bed, m);
    free(col);
    st_power_spectra_free(p);
    return ST_OK;
}

/* Totals under the moving formulation (as `power --formulation moving`):
 * no rail / fastener shares, no energy balance, no near-field P_s. */
static int moving(const st_study *s, const st_case *c, const st_bed_modes *bed,
                  const st_roughness *rough, st_design_metrics *m,
                  st_error *err)
{
    st_moving_spectra_opts mo = {.power = 1, .rough = rough, .bed = bed};
    st_moving_spectra *p = NULL;
    int rc = st_moving_spectra_compute(c, s->f, s->nf, &mo, &p, err);
    if (rc != ST_OK)
        return rc;
    size_t n = p->nf, nw = p->nw;
    double lo = p->f[0], hi = p->f[n - 1];
    double *col = malloc(n * sizeof *col);
    if (!col) {
        st_moving_spectra_free(p);
        ST_ERROR(err, ST_ENOMEM, "study: out of memory");
    }
    m->pt = st_band_integral(p->f, p->pt, n, lo, hi);
    m->bed = st_band_integral(p->f, p->bed, n, lo, hi);
    m->tl_db = st_power_tl_db(m->pt, m->bed);
    m->rail = m->fastener = m->bed_near = m->balance = NAN;
    m->defl_rms_max = 0.0;
    m->force_rms_max = 0.0;
    for (size_t j = 0; j < nw; j++) {
        double r = column_rms(p->f, p->fpsd, n, nw, j, col);
        if (j == 0)
            m->force_rms = r;
        m->force_rms_max = fmax(m->force_rms_max, r);
        m->defl_rms_max = fmax(m->defl_rms_max,
                               column_rms(p->f, p->defl_psd, n, nw, j, col));
    }
    size_t k = st_power_top_peak(p->pt, n);
    m->peak_pt_hz = k < n ? p->f[k] : NAN;
    k = st_power_top_peak(p->bed, n);
    m->peak_bed_hz = k < n ? p->f[k] : NAN;
    m->fpeak_hz = st_power_force_peak(p->f, p->F, n, nw);
    for (size_t i = 0; i < n; i++)
        col[i] = p->fpsd[i * nw];
    band_totals(s, p->f, n, col, p->pt, p->bed, m);
    free(col);
    st_moving_spectra_free(p);
    return ST_OK;
}

/* The P2 family (labels P2*) and the intermodulation index of the design's
 * undamped coupled modes (docs/MODES.md).  With a cache (and reuse_model)
 * the thread's model is re-bedded and takes bed over; otherwise a model of
 * its own. */
static int modes(const st_study *s, const st_case *c, st_bed_modes **bed,
                 model_cache *mc, st_design_metrics *m, st_error *err)
{
    st_cm_opts co;
    st_cm_opts_init(&co);
    st_modes_opts mo;
    st_modes_opts_init(&mo);
    mo.f_max = s->o.modes_fmax;
    mo.damped = 0;
    st_cmodel *cm = NULL;
    st_modes *md = NULL;
    int rc;
    if (mc && s->reuse_model) {
        rc = mc->cm ? st_cmodel_set_bed(mc->cm, c, *bed, err)
                    : st_cmodel_alloc(c, *bed, &co, &mc->cm, err);
        /* the rail block's reduction serves every design of the thread,
         * and its factors the Lanczos solve of the modes below the limit
         * (the dense solve, with the reduction, where it is not verified) */
        if (rc == ST_OK)
            rc = st_cmodel_keep_reduction(mc->cm, err);
        if (rc == ST_OK)
            rc = st_cmodel_use_lanczos(mc->cm, err);
        if (rc == ST_OK) {
            st_bed_modes_free(mc->bed); /* the model now points at *bed */
            mc->bed = *bed;
            *bed = NULL;
        }
        cm = mc->cm;
    } else {
        rc = st_cmodel_alloc(c, *bed, &co, &cm, err);
        /* the same solver as a re-bedded model's: a design's numbers do
         * not depend on the path */
        if (rc == ST_OK)
            rc = st_cmodel_use_lanczos(cm, err);
    }
    if (rc == ST_OK)
        rc = st_modes_solve(cm, &mo, &md, err);
    if (rc == ST_OK) {
        m->n_p2 = 0;
        for (size_t i = 0; i < md->n_modes; i++)
            if (strncmp(md->label[i], "P2", 2) == 0 && m->n_p2 < ST_SWEEP_MAX_P2)
                m->p2_hz[m->n_p2++] = md->freq_hz[i];
        m->p2_index = st_intermod_index(md, NULL);
    }
    st_modes_free(md);
    if (!(mc && s->reuse_model))
        st_cmodel_free(cm);
    return rc;
}

static int design(const st_study *s, const double *values,
                  st_design_metrics *m, model_cache *mc, st_error *err)
{
    memset(m, 0, sizeof *m);
    m->p2_index = NAN;
    st_case c;
    int rc = st_study_design_case(s, values, &c, err);
    if (rc != ST_OK)
        return rc;
    st_bed_modes *bed = NULL;
    st_roughness *rough = s->rough;
    rc = design_bed(s, &c, &bed, err);
    if (rc == ST_OK && !rough)
        rc = st_roughness_alloc(&c, &rough, err);
    /* a thread's designs share its rail memo (the first fills it) */
    if (rc == ST_OK && mc && !mc->rail &&
        s->o.formulation == ST_STUDY_STATIONARY &&
        s->nf * RAIL_MEMO_PER_F * sizeof(shape_cache) <= RAIL_MEMO_MAX_BYTES)
        mc->rail = st_rail_memo_alloc(s->f, s->nf, RAIL_MEMO_PER_F);
    /* and its vehicle memo (emptied by a design of another vehicle) */
    if (rc == ST_OK && mc && !mc->veh &&
        s->o.formulation == ST_STUDY_STATIONARY)
        mc->veh = st_vehicle_memo_alloc(s->f, s->nf);
    if (rc == ST_OK)
        rc = s->o.formulation == ST_STUDY_MOVING
                 ? moving(s, &c, bed, rough, m, err)
                 : stationary(s, &c, bed, rough, mc ? mc->rail : NULL,
                              mc ? mc->veh : NULL, m, err);
    if (rc == ST_OK && s->o.modes)
        rc = modes(s, &c, &bed, mc, m, err);
    if (rc == ST_OK && !s->o.modes) {
        m->n_p2 = 1;
        m->p2_hz[0] = m->fpeak_hz;
    }
    if (rough != s->rough)
        st_roughness_free(rough);
    st_bed_modes_free(bed);
    return rc;
}

int st_study_design(const st_study *s, const double *values,
                    st_design_metrics *m, st_error *err)
{
    return design(s, values, m, NULL, err);
}

static void cache_free(model_cache *mc)
{
    st_cmodel_free(mc->cm);
    st_bed_modes_free(mc->bed);
    st_rail_memo_free(mc->rail);
    st_vehicle_memo_free(mc->veh);
    memset(mc, 0, sizeof *mc);
}

struct st_study_ws {
    const st_study *s;
    int n_threads;
    model_cache *mc; /* one a thread */
};

static int study_threads(const st_study *s)
{
    return s->o.n_threads > 0 ? s->o.n_threads : omp_get_max_threads();
}

int st_study_ws_alloc(const st_study *s, st_study_ws **out, st_error *err)
{
    *out = NULL;
    st_study_ws *w = calloc(1, sizeof *w);
    int nt = study_threads(s);
    if (w)
        w->mc = calloc((size_t)nt, sizeof *w->mc);
    if (!w || !w->mc) {
        free(w);
        ST_ERROR(err, ST_ENOMEM, "study: out of memory");
    }
    w->s = s;
    w->n_threads = nt;
    *out = w;
    return ST_OK;
}

void st_study_ws_free(st_study_ws *w)
{
    if (!w)
        return;
    for (int i = 0; i < w->n_threads; i++)
        cache_free(&w->mc[i]);
    free(w->mc);
    free(w);
}

int st_study_run(const st_study *s, const double *values, size_t n_designs,
                 const unsigned char *skip, st_study_cb cb, void *ctx,
                 st_error *err)
{
    return st_study_run_ws(s, NULL, values, n_designs, skip, cb, ctx, err);
}

static int run_designs(const st_study *s, st_study_ws *w,
                       const double *values, size_t n_designs,
                       const unsigned char *skip, st_study_cb cb, void *ctx,
                       st_error *err);

/* Without a workspace, one for this call. */
int st_study_run_ws(const st_study *s, st_study_ws *w, const double *values,
                    size_t n_designs, const unsigned char *skip,
                    st_study_cb cb, void *ctx, st_error *err)
{
    if (w && w->s != s)
        ST_ERROR(err, ST_EINVAL, "study: the workspace is another study's");
    st_study_ws *own = NULL;
    if (!w && st_study_ws_alloc(s, &own, err) != ST_OK)
        return err->code;
    int rc = run_designs(s, w ? w : own, values, n_designs, skip, cb, ctx,
                         err);
    st_study_ws_free(own);
    return rc;
}

static int run_designs(const st_study *s, st_study_ws *w,
                       const double *values, size_t n_designs,
                       const unsigned char *skip, st_study_cb cb, void *ctx,
                       st_error *err)
{
    for (size_t i = 0; i < n_designs; i++) {
        st_case c;
        st_error e;
        if (!(skip && skip[i]) &&
            st_study_design_case(s, values + i * s->n_keys, &c, &e) != ST_OK)
            ST_ERROR(err, ST_EINVAL, "design %zu: %s", i + 1, e.msg);
    }
    int nt = w->n_threads;
    /* BLAS threads are the caller's (docs/LIBRARY.md) */
    int bad = 0, stop = 0;
    size_t bad_i = n_designs;
    st_error first = {0};
#pragma omp parallel num_threads(nt) if (nt > 1)
    {
        st_error e = {0};
        st_design_metrics m;
        /* a team is never larger than asked: one cache a thread */
        model_cache *mc = &w->mc[omp_get_thread_num()];
#pragma omp for schedule(dynamic, 1)
        for (size_t i = 0; i < n_designs; i++) {
            if ((skip && skip[i]) || stop)
                continue;
            int rc = design(s, values + i * s->n_keys, &m, mc, &e);
#pragma omp critical(st_study_done)
            {
                if (rc != ST_OK && (!bad || i < bad_i)) {
                    bad = 1;
                    bad_i = i;
                    first = e;
                } else if (rc == ST_OK && cb && !stop && cb(i, &m, ctx)) {
                    stop = 1;
                }
            }
        }
    }
    if (bad)
        ST_ERROR(err, first.code ? first.code : ST_EINVAL, "design %zu: %s",
                 bad_i + 1, first.msg);
    if (stop)
        ST_ERROR(err, ST_EINVAL, "study stopped by the caller");
    return ST_OK;
}

size_t st_study_n_thirds(const st_study *s)
{
    return s->n_thirds;
}

double st_study_third_centre(const st_study *s, size_t b, int *k)
{
    if (k)
        *k = s->third_k[b];
    return st_third_octave_centre(s->third_k[b]);
}

const double *st_study_freqs(const st_study *s, size_t *nf)
{
    *nf = s->nf;
    return s->f;
}

const st_case *st_study_case(const st_study *s)
{
    return &s->c;
}
