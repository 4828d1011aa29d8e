/* src/timedomain/td_fixed.c — what an accelerometer at a fixed point of the
 * track records as the train passes (issue 13), in the time domain.
 *
 * The window slides with the train, so a fixed point of the track enters
 * it at the front (ahead of the train, at rest), sees every wheel come and
 * go, and leaves at the back.  The track is periodic with the unit, so
 * rail:X and slab:X,Y name the same point of every unit: each window block
 * is a slot holding its unit's record since the unit entered, and every
 * unit that entered after the run-in and leaves is one passage.  Its
 * energy spectral density, 2 Δt² |Σ x e^{−iωt}|² (one-sided, the record
 * zero-padded to a power of two), is what the frequency domain's
 * st_response_esd predicts per passage: the passages of a run are
 * realisations of the same random transient (units L_u apart see
 * different stretches of the one roughness profile).
 *
 * Rail points read the nodal displacements, velocities and accelerations
 * through the element's shape functions at the point (as the contact
 * does); slab points the unit's modal coordinates times the supported
 * modes' shapes at (X, Y) (the symmetric modes the window keeps: the
 * antisymmetric ones are not driven under symmetric loading). */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "timedomain_impl.h"

void td_fixed_free(td_fixed *f)
{
    if (!f)
        return;
    free(f->slab), free(f->elem), free(f->shp), free(f->psi), free(f->xp);
    free(f->buf), free(f->len), free(f->lead), free(f->whole);
    fftw_free(f->x), fftw_free(f->X);
    if (f->plan) {
#pragma omp critical(st_fftw_planner)
        fftw_destroy_plan(f->plan);
    }
    memset(f, 0, sizeof *f);
}

int td_fixed_alloc(const td_model *m, const st_case *c, const st_td_opts *o,
                   const double *bed_shape, size_t ns, double speed,
                   st_td_result *res, td_fixed *f, st_error *err)
{
    memset(f, 0, sizeof *f);
    size_t na = o->n_at, nm = m->n_modes, nu = (size_t)m->n_units;
    res->n_at = na;
    if (na == 0)
        return ST_OK;
    double steps_unit = m->lu / (speed * o->dt);
    f->n_at = na;
    f->cap = (size_t)ceil((double)nu * steps_unit) + 4;
    f->nfft = 1;
    while (f->nfft < f->cap)
        f->nfft *= 2;
    /* one passage per unit leaving, at most one a unit of travel */
    f->max_pass = (size_t)ceil((double)ns / steps_unit) + 1;
    double fmax = o->esd_fmax > 0.0 ? o->esd_fmax : 0.4 / o->dt;
    double df = 1.0 / ((double)f->nfft * o->dt);
    size_t n_esd = (size_t)floor(fmax / df) + 1;
    if (n_esd > f->nfft / 2 + 1)
        n_esd = f->nfft / 2 + 1;
    size_t nh = o->n_histories > 0 ? (size_t)o->n_histories : 0;
    if (nh > f->max_pass)
        nh = f->max_pass;
    f->max_hist = nh;
    f->slab = calloc(na, sizeof *f->slab);
    f->elem = calloc(na, sizeof *f->elem);
    f->shp = calloc(4 * na, sizeof *f->shp);
    f->psi = calloc(na * (nm ? nm : 1), sizeof *f->psi);
    f->xp = calloc(na, sizeof *f->xp);
    f->buf = calloc(nu * na * 3 * f->cap, sizeof *f->buf);
    f->len = calloc(nu, sizeof *f->len);
    f->lead = calloc(nu, sizeof *f->lead);
    f->whole = calloc(nu, sizeof *f->whole);
    f->x = fftw_malloc(f->nfft * sizeof *f->x);
    f->X = fftw_malloc((f->nfft / 2 + 1) * sizeof *f->X);
    res->esd = calloc(f->max_pass * na * 3 * n_esd, sizeof *res->esd);
    res->hist = calloc((nh ? nh : 1) * na * 3 * f->cap, sizeof *res->hist);
    res->hist_len = calloc(nh ? nh : 1, sizeof *res->hist_len);
    res->hist_lead = calloc(nh ? nh : 1, sizeof *res->hist_lead);
    if (!f->slab || !f->elem || !f->shp || !f->psi || !f->xp || !f->buf ||
        !f->len || !f->lead || !f->whole || !f->x || !f->X || !res->esd ||
        !res->hist || !res->hist_len || !res->hist_lead)
        ST_ERROR(err, ST_ENOMEM, "time domain: out of memory (fixed points, "
                 "%zu passages of %zu samples)", f->max_pass, f->cap);
#pragma omp critical(st_fftw_planner)
    f->plan = fftw_plan_dft_r2c_1d((int)f->nfft, f->x, f->X, FFTW_ESTIMATE);
    if (!f->plan)
        ST_ERROR(err, ST_ENOMEM, "time domain: out of memory (FFT plan)");
    res->n_esd = n_esd;
    res->esd_df = df;
    res->hist_cap = f->cap;
    res->n_hist = 0;
    res->n_pass = 0;
    double x0 = st_case_fastener_x(c, 0);
    size_t s = 0, n_slab = 0;
    for (size_t k = 0; k < na; k++)
        n_slab += o->at[k].kind == ST_AT_SLAB;
    for (size_t k = 0; k < na; k++) {
        double x = o->at[k].x - x0;
        x -= m->lu * floor(x / m->lu);
        if (x >= m->lu)
            x = 0.0;
        f->xp[k] = x;
        f->lead[k] = SIZE_MAX;
        if (o->at[k].kind == ST_AT_SLAB) {
            f->slab[k] = 1;
            for (size_t i = 0; i < nm; i++)
                f->psi[k * nm + i] = bed_shape[s + m->kept[i] * n_slab];
            s++;
            continue;
        }
        size_t e = 0;
        while (e + 1 < m->nodes && x >= m->xn[e + 1])
            e++;
        double len = m->xn[e + 1] - m->xn[e];
        td_shape(len, 12.0 * m->ei / (m->kga * len * len), x - m->xn[e],
                 f->shp + 4 * k);
        f->elem[k] = e;
    }
    for (size_t u = 0; u < nu; u++)
        f->lead[u] = SIZE_MAX;
    return ST_OK;
}

static double point_value(const td_model *m, const td_fixed *f, size_t k,
                          size_t base, const double *x)
{
    double s = 0.0;
    if (f->slab[k]) {
        const double *q = x + base + m->q0, *p = f->psi + k * m->n_modes;
        for (size_t i = 0; i < m->n_modes; i++)
            s += p[i] * q[i];
        return s;
    }
    size_t e = f->elem[k];
    const double *N = f->shp + 4 * k;
    for (int i = 0; i < 4; i++) {
        size_t d = 2 * e + (size_t)i;
        s += N[i] * x[base + m->dof[d / 2] + d % 2];
    }
    return s;
}

void td_fixed_step(const td_model *m, const double *u, const double *v,
                   const double *a, size_t lead_block, double x_lead,
                   td_fixed *f)
{
    if (!f->n_at)
        return;
    size_t na = f->n_at, cap = f->cap;
    const double *st[3] = {u, v, a};
    for (size_t b = 0; b < (size_t)m->n_units; b++) {
        if (f->len[b] >= cap)
            continue;
        size_t base = b * m->block;
        double *slot = f->buf + b * na * 3 * cap;
        for (size_t k = 0; k < na; k++)
            for (int q = 0; q < 3; q++)
                slot[(k * 3 + (size_t)q) * cap + f->len[b]] =
                    point_value(m, f, k, base, st[q]);
        /* the passage's time origin: the leading wheel over point 0 */
        if (b == lead_block && f->lead[b] == SIZE_MAX && x_lead >= f->xp[0])
            f->lead[b] = f->len[b];
        f->len[b]++;
    }
}

void td_fixed_shift(const td_model *m, double dt, int entered_after_run_in,
                    td_fixed *f, st_td_result *res)
{
    if (!f->n_at)
        return;
    size_t na = f->n_at, cap = f->cap, nu = (size_t)m->n_units;
    size_t slot = na * 3 * cap, ne = res->n_esd;
    if (f->whole[0] && res->n_pass < f->max_pass) {
        size_t p = res->n_pass++;
        for (size_t kq = 0; kq < na * 3; kq++) {
            memset(f->x, 0, f->nfft * sizeof *f->x);
            memcpy(f->x, f->buf + kq * cap, f->len[0] * sizeof *f->x);
            fftw_execute_dft_r2c(f->plan, f->x, f->X);
            double *e = res->esd + (p * na * 3 + kq) * ne;
            for (size_t i = 0; i < ne; i++) {
                const double *z = (const double *)&f->X[i]; /* re, im */
                double p2 = z[0] * z[0] + z[1] * z[1];
                e[i] = (i == 0 ? 1.0 : 2.0) * dt * dt * p2;
            }
        }
        size_t nh = res->n_hist;
        if (nh < f->max_hist) {
            memcpy(res->hist + nh * slot, f->buf, slot * sizeof *res->hist);
            res->hist_len[nh] = f->len[0];
            res->hist_lead[nh] = f->lead[0];
            res->n_hist++;
        }
    }
    memmove(f->buf, f->buf + slot, (nu - 1) * slot * sizeof *f->buf);
    memset(f->buf + (nu - 1) * slot, 0, slot * sizeof *f->buf);
    memmove(f->len, f->len + 1, (nu - 1) * sizeof *f->len);
    memmove(f->lead, f->lead + 1, (nu - 1) * sizeof *f->lead);
    memmove(f->whole, f->whole + 1, (nu - 1) * sizeof *f->whole);
    f->len[nu - 1] = 0;
    f->lead[nu - 1] = SIZE_MAX;
    f->whole[nu - 1] = entered_after_run_in;
}
