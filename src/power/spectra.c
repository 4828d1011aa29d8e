/* src/power/spectra.c — power spectra under the case's roughness
 * (MODEL.md §7, docs/POWER.md).
 *
 * Per frequency: the contact forces per unit roughness F and the rail
 * receptance between the contacts A_R (st_force_stationary), the rail
 * deflections u = A_R F, the impact power of every wheel ½ Re F_j* iω u_j,
 * and the parts of st_track_power (input, rail, pads, bed).  These are the
 * powers of a unit roughness amplitude; under random roughness |r|²/2
 * becomes S_r df, so every PSD is 2 S_r times them.  Frequencies are
 * independent, so the OpenMP loop gives the same numbers on any number of
 * threads. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <omp.h>

#include "first_error.h"
#include "power_impl.h"
#include "../force/force_impl.h" /* st_force_ws_lend_vehicle_memo */

void st_power_spectra_free(st_power_spectra *s)
{
    if (!s)
        return;
    free(s->f), free(s->sr), free(s->F), free(s->u), free(s->pt_wheel);
    free(s->pt), free(s->rail), free(s->fastener), free(s->bed);
    free(s->bed_near), free(s->wheel_x);
    free(s);
}

static st_power_spectra *spectra_alloc(size_t nf, size_t nw)
{
    st_power_spectra *s = calloc(1, sizeof *s);
    if (!s)
        return NULL;
    s->nf = nf;
    s->nw = nw;
    s->f = malloc(nf * sizeof *s->f);
    s->sr = malloc(nf * sizeof *s->sr);
    s->F = malloc(nf * nw * sizeof *s->F);
    s->u = malloc(nf * nw * sizeof *s->u);
    s->pt_wheel = malloc(nf * nw * sizeof *s->pt_wheel);
    s->pt = malloc(nf * sizeof *s->pt);
    s->rail = malloc(nf * sizeof *s->rail);
    s->fastener = malloc(nf * sizeof *s->fastener);
    s->bed = malloc(nf * sizeof *s->bed);
    s->bed_near = malloc(nf * sizeof *s->bed_near);
    s->wheel_x = malloc(nw * sizeof *s->wheel_x);
    if (!s->f || !s->sr || !s->F || !s->u || !s->pt_wheel || !s->pt ||
        !s->rail || !s->fastener || !s->bed || !s->bed_near || !s->wheel_x) {
        st_power_spectra_free(s);
        return NULL;
    }
    return s;
}

/* Per-thread scratch: the force workspace, A_R, the points. */
typedef struct {
    st_force_ws *fws;
    double complex *AR;
    st_point *pts;
    st_power_flow_ws *pw;
} worker;

static void worker_free(worker *w)
{
    st_force_ws_free(w->fws);
    st_power_flow_ws_free(w->pw);
    free(w->AR);
    free(w->pts);
}

static int worker_alloc(const st_track *t, const st_power_spectra *s,
                        struct st_vehicle_memo *vmemo, worker *w, st_error *err)
{
    memset(w, 0, sizeof *w);
    w->fws = st_force_ws_alloc(t, err);
    if (!w->fws)
        return err->code ? err->code : ST_ENOMEM;
    st_force_ws_lend_vehicle_memo(w->fws, vmemo);
    w->pw = st_power_flow_ws_alloc(t, s->nw, err);
    if (!w->pw) {
        worker_free(w);
        return err->code ? err->code : ST_ENOMEM;
    }
    w->AR = malloc(s->nw * s->nw * sizeof *w->AR);
    w->pts = malloc(s->nw * sizeof *w->pts);
    if (!w->AR || !w->pts) {
        worker_free(w);
        ST_ERROR(err, ST_ENOMEM, "power spectra: out of memory (%zu wheels)",
                 s->nw);
    }
    for (size_t j = 0; j < s->nw; j++) {
        w->pts[j].x = s->wheel_x[j];
        w->pts[j].rail = ST_RAIL_LEFT;
    }
    return ST_OK;
}

/* Frequency i: fills every array at i.  Balance errors to *bal, *wsum. */
static int one_freq(const st_track *t, const st_wheel_input *wi,
                    st_power_spectra *s, size_t i, worker *w, double *bal,
                    double *wsum, st_error *err)
{
    size_t nw = s->nw;
    double f = s->f[i], om = 2.0 * M_PI * f;
    double complex *F = s->F + i * nw, *u = s->u + i * nw;
    int rc = st_force_stationary(t, w->fws, f, F, w->AR, err);
    if (rc != ST_OK)
        return rc;
    st_power_parts pp;
    /* the force workspace's receptance set-up at f serves the power too */
    rc = st_track_power_flow(t, f, w->pts, F, nw, s->near_dist,
                             st_force_rec_ws(w->fws), w->pw, &pp, err);
    if (rc != ST_OK)
        return rc;
    double sr = st_wheel_input_psd(wi, f);
    double g = 2.0 * sr, sum = 0.0;
    s->sr[i] = sr;
    for (size_t j = 0; j < nw; j++) {
        double complex uj = 0.0;
        for (size_t k = 0; k < nw; k++)
            uj += w->AR[j + k * nw] * F[k];
        u[j] = uj;
        /* ½ Re{F* iω u} = −½ ω Im{F* u} */
        double p1 = -0.5 * om * cimag(conj(F[j]) * uj);
        sum += p1;
        s->pt_wheel[i * nw + j] = g * p1;
    }
    s->pt[i] = g * pp.input;
    s->rail[i] = g * pp.rail;
    s->fastener[i] = g * pp.fastener;
    s->bed[i] = g * pp.bed;
    s->bed_near[i] = g * pp.bed_near;
    double ref = fabs(pp.input) > 0.0 ? fabs(pp.input) : 1.0;
    *bal = fabs(pp.input - pp.rail - pp.fastener - pp.bed) / ref;
    *wsum = fabs(sum - pp.input) / ref;
    if (!isfinite(*bal) || !isfinite(*wsum))
        ST_ERROR(err, ST_ENAN, "power at %g Hz: not finite", f);
    return ST_OK;
}

static int check_grid(const double *f, size_t nf, st_error *err)
{
    if (nf == 0)
        ST_ERROR(err, ST_EINVAL, "power spectra: no frequency");
    for (size_t i = 0; i < nf; i++)
        if (!(f[i] > 0.0) || !isfinite(f[i]) || (i > 0 && !(f[i] > f[i - 1])))
            ST_ERROR(err, ST_EINVAL, "power spectra: frequency %zu = %g Hz: "
                     "must be > 0, finite and ascending", i, f[i]);
    return ST_OK;
}

int st_power_spectra_compute(const st_track *t, const st_roughness *rough,
                             const double *f, size_t nf,
                             const st_power_opts *o, st_power_spectra **out,
                             st_error *err)
{
    return st_power_spectra_compute_memo(t, rough, f, nf, o, NULL, out, err);
}

int st_power_spectra_compute_memo(const st_track *t,
                                  const st_roughness *rough, const double *f,
                                  size_t nf, const st_power_opts *o,
                                  struct st_vehicle_memo *vmemo,
                                  st_power_spectra **out, st_error *err)
{
    *out = NULL;
    if (vmemo && !(o && o->n_threads == 1))
        ST_ERROR(err, ST_EINVAL, "power spectra: a vehicle memo serves one "
                 "thread (n_threads = 1)");
    int rc = check_grid(f, nf, err);
    if (rc != ST_OK)
        return rc;
    st_force_ws *probe = st_force_ws_alloc(t, err);
    if (!probe)
        return err->code ? err->code : ST_ENOMEM;
    size_t nw = st_force_n_wheels(probe);
    st_power_spectra *s = spectra_alloc(nf, nw);
    if (!s) {
        st_force_ws_free(probe);
        ST_ERROR(err, ST_ENOMEM, "power spectra: out of memory (%zu "
                 "frequencies)", nf);
    }
    memcpy(s->f, f, nf * sizeof *f);
    memcpy(s->wheel_x, st_force_wheel_x(probe), nw * sizeof *s->wheel_x);
    s->p0 = st_force_static_load(probe);
    s->near_dist = o && o->near_dist > 0.0 ? o->near_dist : 0.0;
    st_force_ws_free(probe);
    st_wheel_input wi;
    if ((rc = st_wheel_input_init(st_track_case(t), rough, s->p0, &wi, err))) {
        st_power_spectra_free(s);
        return rc;
    }

    int nt = o && o->n_threads > 0 ? o->n_threads : omp_get_max_threads();
    st_first_error fe;
    st_first_error_init(&fe);
    double bal = 0.0, wsum = 0.0;
#pragma omp parallel num_threads(nt) if (nt > 1)
    {
        st_error e = {0};
        worker w;
        double b_loc = 0.0, w_loc = 0.0;
        int ok = worker_alloc(t, s, vmemo, &w, &e) == ST_OK;
        if (!ok)
            st_first_error_set(&fe, 0, &e);
#pragma omp for schedule(static)
        for (size_t i = 0; i < nf; i++) {
            double b1, w1;
            if (!ok || st_first_error_skip(&fe, i))
                continue;
            if (one_freq(t, &wi, s, i, &w, &b1, &w1, &e) != ST_OK) {
                st_first_error_set(&fe, i, &e);
                continue;
            }
            b_loc = fmax(b_loc, b1);
            w_loc = fmax(w_loc, w1);
        }
        /* max is exact in any order: thread-count independent */
#pragma omp critical(st_power_max)
        {
            bal = fmax(bal, b_loc);
            wsum = fmax(wsum, w_loc);
        }
        if (ok)
            worker_free(&w);
    }
    if (st_first_error_failed(&fe)) {
        st_power_spectra_free(s);
        return st_first_error_raise(&fe, err);
    }
    s->balance = bal;
    s->wheel_sum = wsum;
    *out = s;
    return ST_OK;
}
