/* src/study/sweep.c — the design-screening sweep (docs/POWER.md): one
 * summary row per value of any numeric case key.
 *
 * Each value is a design of its own: the case file is re-read with the
 * caller's overrides plus "key=value" (so every key works and is validated
 * exactly as on the command line), its track built and its spectra
 * computed serially on one thread.  The values are spread over OpenMP
 * threads, but no floating-point result ever crosses a thread, so the rows
 * are the same on any number of threads.  The P2 family comes from the
 * coupling map of the modal-coupling module (slabtrack_modal.h) over the
 * same values, which follows the modes by MAC and gives the band to avoid. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <omp.h>

#include "../case/case_impl.h"
#include "first_error.h"
#include "../power/power_impl.h"
#include "slabtrack_modal.h"

double st_power_force_peak(const double *f, const double complex *F,
                           size_t nf, size_t nw)
{
    double best = -1.0, fpk = NAN;
    for (size_t i = 0; i < nf; i++) {
        if (f[i] < ST_P2_LO_HZ || f[i] > ST_P2_HI_HZ)
            continue;
        double a = cabs(F[i * nw]);
        if (a > best) {
            best = a;
            fpk = f[i];
        }
    }
    return fpk;
}

void st_power_row_fill(const st_power_spectra *s, st_sweep_row *row)
{
    double lo = s->f[0], hi = s->f[s->nf - 1];
    st_power_band b;
    st_power_band_total(s, lo, hi, &b, NULL);
    row->pt = b.pt;
    row->rail = b.rail;
    row->fastener = b.fastener;
    row->bed = b.bed;
    row->bed_near = b.bed_near;
    row->tl_db = st_power_tl_db(b.pt, b.bed);
    row->force_rms = st_power_force_rms(s, 0, lo, hi);
    row->force_rms_max = 0.0;
    for (size_t j = 0; j < s->nw; j++)
        row->force_rms_max = fmax(row->force_rms_max,
                                  st_power_force_rms(s, j, lo, hi));
    size_t k = st_power_top_peak(s->pt, s->nf);
    row->peak_pt_hz = k < s->nf ? s->f[k] : NAN;
    k = st_power_top_peak(s->bed, s->nf);
    row->peak_bed_hz = k < s->nf ? s->f[k] : NAN;
    row->fpeak_hz = st_power_force_peak(s->f, s->F, s->nf, s->nw);
    row->balance = s->balance;
    row->n_p2 = 1;
    row->p2_hz[0] = row->fpeak_hz;
}

int st_power_case_row(const st_case *c, double near_dist, st_sweep_row *row,
                      st_error *err)
{
    return st_power_case_row_bed(c, NULL, near_dist, row, err);
}

int st_power_case_row_bed(const st_case *c, const st_bed_modes *bed,
                          double near_dist, st_sweep_row *row, st_error *err)
{
    double *f = NULL;
    size_t nf = 0;
    st_roughness *rough = NULL;
    st_track *t = NULL;
    st_power_spectra *s = NULL;
    st_power_opts o = {near_dist, 1};
    int rc = st_case_freq_grid(c, &f, &nf, err);
    if (rc == ST_OK)
        rc = st_roughness_alloc(c, &rough, err);
    if (rc == ST_OK)
        rc = bed ? st_track_alloc_with_bed(c, bed, &t, err)
                 : st_track_alloc(c, &t, err);
    if (rc == ST_OK)
        rc = st_power_spectra_compute(t, rough, f, nf, &o, &s, err);
    if (rc == ST_OK)
        st_power_row_fill(s, row);
    st_power_spectra_free(s);
    st_track_free(t);
    st_roughness_free(rough);
    free(f);
    return rc;
}

/* Row i: the case with key = values[i] (st_case_with_number); with free
 * (free–free bed modes of a sweep over the isolating layer) the bed is
 * re-supported in its modal basis instead of solved again. */
static int one_value(const st_case *base, const st_sweep_opts *o, size_t i,
                     const st_bed_modes *free_modes, st_sweep_row *row,
                     st_error *err)
{
    st_case c;
    int rc = st_case_with_number(base, o->key, o->values[i], &c, err);
    if (rc != ST_OK)
        return rc;
    memset(row, 0, sizeof *row);
    row->value = o->values[i];
    st_bed_modes *bed = NULL;
    if (free_modes) {
        st_section sec;
        rc = st_section_eval(&c.slab, &sec, err);
        if (rc == ST_OK)
            rc = st_bed_support(free_modes, c.isolating_layer.k,
                                c.isolating_layer.loss_factor, sec.mu,
                                c.slab.damping_ratio, &bed, err);
        if (rc != ST_OK)
            return rc;
    }
    rc = st_power_case_row_bed(&c, bed, o->near_dist, row, err);
    st_bed_modes_free(bed);
    return rc;
}

/* Free–free bed modes to reuse, when only the isolating layer changes. */
static st_bed_modes *reusable_bed(const st_case *c, const st_sweep_opts *o)
{
    if (strcmp(o->key, "isolating_layer.k") != 0 &&
        strcmp(o->key, "isolating_layer.loss_factor") != 0)
        return NULL;
    st_error e;
    st_bed_modes *m = NULL;
    if (c->slab.model != ST_BED_PLATE && c->slab.model != ST_BED_BEAM)
        return NULL;
    if (st_bed_modes_for_case(c, 0, &m, &e) != ST_OK)
        return NULL;
    return m;
}

/* The P2 family and the band to avoid from the coupling map; on failure
 * the rows keep the |F/r| peak and s->note says why. */
static void modes(const st_case *c, const st_sweep_opts *o, st_sweep *s)
{
    st_error e;
    st_cmap *m = NULL;
    st_cmap_opts co;
    st_cmap_opts_init(&co);
    co.key = o->key;
    co.values = o->values;
    co.n_values = o->n_values;
    co.log_spacing = o->log_spacing;
    co.n_threads = o->n_threads;
    if (st_cmap_solve(c, &co, &m, &e) != ST_OK) {
        snprintf(s->note, sizeof s->note, "coupling map not used (P2 = peak "
                 "of |F/r| of wheel 1 in %g-%g Hz): %s", ST_P2_LO_HZ,
                 ST_P2_HI_HZ, e.msg);
        return;
    }
    for (size_t i = 0; i < s->n; i++)
        s->row[i].n_p2 = 0;
    for (size_t k = 0; k < m->n_points; k++) {
        const st_cmap_point *p = &m->pt[k];
        st_sweep_row *r = &s->row[p->value];
        if (strncmp(p->label, "P2", 2) == 0 && r->n_p2 < ST_SWEEP_MAX_P2)
            r->p2_hz[r->n_p2++] = p->freq_hz;
    }
    s->band = m->n_bands ? malloc(m->n_bands * sizeof *s->band) : NULL;
    if (s->band) {
        memcpy(s->band, m->band, m->n_bands * sizeof *s->band);
        s->n_bands = m->n_bands;
    }
    s->p2_from_modes = 1;
    st_cmap_free(m);
}

void st_sweep_free(st_sweep *s)
{
    if (!s)
        return;
    free(s->row);
    free(s->band);
    free(s);
}

int st_power_sweep(const st_case *c, const st_sweep_opts *o, st_sweep **out,
                   st_error *err)
{
    *out = NULL;
    if (!o->key || !strchr(o->key, '.') || o->n_values == 0 || !o->values)
        ST_ERROR(err, ST_EINVAL, "sweep: need a key SECTION.KEY and values");
    st_sweep *s = calloc(1, sizeof *s);
    if (!s || !(s->row = calloc(o->n_values, sizeof *s->row))) {
        free(s);
        ST_ERROR(err, ST_ENOMEM, "sweep: out of memory");
    }
    s->n = o->n_values;
    st_bed_modes *free_modes = reusable_bed(c, o);
    int nt = o->n_threads > 0 ? o->n_threads : omp_get_max_threads();
    size_t done = 0;
    st_first_error fe;
    st_first_error_init(&fe);
#pragma omp parallel num_threads(nt) if (nt > 1)
    {
        st_error e = {0};
#pragma omp for schedule(dynamic, 1)
        for (size_t i = 0; i < s->n; i++) {
            int rc = st_first_error_skip(&fe, i) ? ST_OK
                     : one_value(c, o, i, free_modes, &s->row[i], &e);
            if (rc != ST_OK)
                st_first_error_set(&fe, i, &e);
#pragma omp critical(st_sweep_done)
            {
                done++;
                if (o->progress)
                    o->progress(done, s->n, o->ctx);
            }
        }
    }
    st_bed_modes_free(free_modes);
    if (st_first_error_failed(&fe)) {
        st_sweep_free(s);
        return st_first_error_raise(&fe, err);
    }
    if (o->modes)
        modes(c, o, s);
    *out = s;
    return ST_OK;
}
