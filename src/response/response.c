/* src/response/response.c — `slabtrack response`: the fixed-point response
 * of the case's train under its roughness (docs/RESPONSE.md).
 *
 * The moving formulation gives the contact forces of every roughness
 * component and sideband (st_moving_solve); st_response_esd sums their
 * Floquet fields at the points into the energy spectral density of one
 * passage; the PSD over a stated passage window T_p is ESD/T_p, which is
 * what a Welch spectrum of a record of length T_p around the passage
 * estimates (the response outside the window being negligible). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "st_impl.h"

#define A_REF 1e-6 /* m/s², ISO 1683 */
#define V_REF 1e-9 /* m/s */

int st_response_check(const st_case *c, const st_at *at, size_t n_at,
                      st_error *err)
{
    if (n_at == 0)
        ST_ERROR(err, ST_EINVAL, "response: no point given");
    double L = st_case_period(c);
    for (size_t k = 0; k < n_at; k++) {
        const st_at *a = &at[k];
        if (a->kind == ST_AT_RAIL) {
            if (!isfinite(a->x))
                ST_ERROR(err, ST_EINVAL, "point %zu (rail:%g): x is not "
                         "finite", k + 1, a->x);
            continue;
        }
        if (a->kind != ST_AT_SLAB)
            ST_ERROR(err, ST_EINVAL, "point %zu: unknown kind %d", k + 1,
                     a->kind);
        if (!isfinite(a->x) || !isfinite(a->y))
            ST_ERROR(err, ST_EINVAL, "point %zu (slab:%g,%g): not finite",
                     k + 1, a->x, a->y);
        if (c->slab.model == ST_BED_RIGID)
            ST_ERROR(err, ST_EINVAL, "point %zu (slab:%g,%g): the track bed is "
                     "rigid (slab.model = rigid): the slab does not move",
                     k + 1, a->x, a->y);
        double xs = a->x - L * floor(a->x / L);
        if (xs > c->slab.length + 1e-9 && c->slab.model != ST_BED_FILE)
            ST_ERROR(err, ST_EINVAL, "point %zu (slab:%g,%g): x is on the gap "
                     "between slabs (%g..%g m from a slab start)", k + 1,
                     a->x, a->y, c->slab.length, L);
        char why[256];
        if (st_bed_point_check(c, xs, a->y, why, sizeof why) != ST_OK)
            ST_ERROR(err, ST_EINVAL, "point %zu (slab:%g,%g): %s", k + 1,
                     a->x, a->y, why);
    }
    return ST_OK;
}

void st_response_free(st_response *r)
{
    if (!r)
        return;
    free(r->f), free(r->esd), free(r->disp), free(r->vel), free(r->accel);
    free(r);
}

/* Supported shapes at the slab points (n_at × n_modes, rail rows 0) and
 * the track built on the same modes. */
static int build_track(const st_case *c, const st_at *at, size_t n_at,
                       st_track **t, double **shape, st_error *err)
{
    size_t ns = 0;
    double L = st_case_period(c);
    double *xy = malloc(2 * n_at * sizeof *xy);
    if (!xy)
        ST_ERROR(err, ST_ENOMEM, "response: out of memory");
    for (size_t k = 0; k < n_at; k++)
        if (at[k].kind == ST_AT_SLAB) {
            xy[2 * ns] = at[k].x - L * floor(at[k].x / L);
            xy[2 * ns + 1] = at[k].y;
            ns++;
        }
    *shape = NULL;
    if (!ns) {
        free(xy);
        return st_track_alloc(c, t, err);
    }
    st_bed_modes *bed = NULL;
    int rc = st_bed_modes_at(c, 1, xy, ns, &bed, err);
    free(xy);
    if (rc == ST_OK)
        rc = st_track_alloc_with_bed(c, bed, t, err);
    if (rc == ST_OK) {
        size_t nm = bed->n_modes, g0 = bed->n_grid - ns;
        *shape = calloc(n_at * (nm ? nm : 1), sizeof **shape);
        if (!*shape)
            rc = ST_ERROR_SET(err, ST_ENOMEM, "response: out of memory");
        for (size_t i = 0; *shape && i < nm; i++)
            for (size_t k = 0, s = 0; k < n_at; k++)
                if (at[k].kind == ST_AT_SLAB)
                    (*shape)[k + i * n_at] =
                        bed->grid_shape[g0 + s++ + i * bed->n_grid];
    }
    st_bed_modes_free(bed);
    return rc;
}

static double kappa_max_of(const st_case *c)
{
    return c->solver.kappa_max > 0.0 ? c->solver.kappa_max : ST_DOPPLER_KAPPA_MAX;
}

static double component_margin(const st_case *c)
{
    return c->vehicle.speed * kappa_max_of(c) / (2.0 * M_PI);
}

static int compute(const st_track *t, const st_at *at, size_t n_at,
                   const double *shape, const st_response_opts *o,
                   st_response *r, st_error *err)
{
    const st_case *c = st_track_case(t);
    st_moving_opts mo = {.harmonics = c->solver.harmonics,
                         .quasi_static = !c->solver.doppler,
                         .kappa_max = c->solver.kappa_max};
    st_vehicle *veh = NULL;
    st_roughness *rough = NULL;
    st_moving *m = NULL;
    double complex *F = NULL;
    double *sr = NULL, *x0 = NULL;
    int rc = st_vehicle_alloc(c, &veh, err);
    if (rc == ST_OK)
        rc = st_roughness_alloc(c, &rough, err);
    /* the components up to v κ_max/2π above the band: a component's field
     * reaches the frequencies Ω + vκ/2π, |κ| ≤ κ_max, so every κ of the
     * integral is then covered up to the band's top (docs/RESPONSE.md) */
    if (rc == ST_OK)
        rc = st_moving_solve(t, &mo, o->fmax + component_margin(c), o->df, &m,
                             err);
    size_t nk = 0, nw = 0, S = 0;
    if (rc == ST_OK) {
        nk = st_moving_n_freq(m);
        nw = st_moving_n_wheels(m);
        S = nw * (size_t)(2 * mo.harmonics + 1);
        F = malloc(nk * S * sizeof *F);
        sr = malloc(nk * sizeof *sr);
        x0 = malloc(nw * sizeof *x0);
        if (!F || !sr || !x0)
            rc = ST_ERROR_SET(err, ST_ENOMEM, "response: out of memory");
    }
    st_wheel_input wi;
    if (rc == ST_OK)
        rc = st_wheel_input_init(c, rough, st_vehicle_static_load(veh), &wi, err);
    double delta = 0.0;
    size_t i0 = 0, n_out = 0;
    if (rc == ST_OK) {
        const double *s = st_vehicle_wheel_offsets(veh);
        for (size_t j = 0; j < nw; j++)
            x0[j] = c->vehicle.wheel_x - s[j];
        for (size_t k = 0; k < nk; k++) {
            sr[k] = st_wheel_input_psd(&wi, st_moving_freq(m, k));
            for (int n = -mo.harmonics; n <= mo.harmonics; n++)
                for (size_t j = 0; j < nw; j++)
                    F[k * S + (size_t)(n + mo.harmonics) * nw + j] =
                        st_moving_force(m, k, n, j);
        }
        delta = st_moving_df(m);
        while (i0 < nk && st_moving_freq(m, i0) < o->fmin)
            i0++;
        while (i0 + n_out < nk && st_moving_freq(m, i0 + n_out) <= o->fmax)
            n_out++;
        if (n_out == 0)
            rc = ST_ERROR_SET(err, ST_EINVAL, "response: no frequency in "
                              "%g..%g Hz on the moving grid of step %g Hz",
                              o->fmin, o->fmax, delta);
        r->window_s = o->window_s > 0.0
                          ? o->window_s
                          : (s[nw - 1] + 2.0 * st_case_period(c)) / c->vehicle.speed;
    }
    if (rc == ST_OK) {
        r->nf = n_out;
        r->n_at = n_at;
        r->delta = delta;
        r->fL = st_moving_passing_hz(m);
        r->harmonics = mo.harmonics;
        r->parametric = !o->roughness_only;
        r->n_wheels = nw;
        r->kappa_max = kappa_max_of(c);
        size_t n = n_out * n_at;
        r->f = malloc(n_out * sizeof *r->f);
        r->esd = malloc(n * sizeof *r->esd);
        r->disp = malloc(n * sizeof *r->disp);
        r->vel = malloc(n * sizeof *r->vel);
        r->accel = malloc(n * sizeof *r->accel);
        if (!r->f || !r->esd || !r->disp || !r->vel || !r->accel)
            rc = ST_ERROR_SET(err, ST_ENOMEM, "response: out of memory");
    }
    /* the parametric excitation: P_0 at n = 0 and its harmonics */
    double complex *par = NULL;
    if (rc == ST_OK && !o->roughness_only) {
        par = calloc((size_t)(2 * mo.harmonics + 1) * nw, sizeof *par);
        if (!par)
            rc = ST_ERROR_SET(err, ST_ENOMEM, "response: out of memory");
        else if (mo.harmonics > 0)
            rc = st_moving_parametric(t, &mo, par, err);
        else
            for (size_t j = 0; j < nw; j++)
                par[j] = st_vehicle_static_load(veh);
    }
    if (rc == ST_OK) {
        st_response_lattice in = {
            .speed = c->vehicle.speed, .n_wheels = nw, .wheel_x = x0,
            .harmonics = mo.harmonics, .delta = delta,
            .ring = (long)floor(r->fL / delta + 0.5), .n_comp = nk,
            .force = F, .sr = sr, .kappa_max = r->kappa_max, .at = at,
            .n_at = n_at, .slab_shape = shape, .i0 = i0, .n_out = n_out,
            .par = par};
        rc = st_response_esd(t, &in, r->esd, err);
    }
    if (rc == ST_OK)
        for (size_t i = 0; i < n_out; i++) {
            double f = st_moving_freq(m, i0 + i), w2 = pow(2.0 * M_PI * f, 2);
            r->f[i] = f;
            for (size_t k = 0; k < n_at; k++) {
                size_t z = i * n_at + k;
                r->disp[z] = r->esd[z] / r->window_s;
                r->vel[z] = w2 * r->disp[z];
                r->accel[z] = w2 * r->vel[z];
            }
        }
    st_moving_free(m);
    st_roughness_free(rough);
    st_vehicle_free(veh);
    free(F), free(sr), free(x0), free(par);
    return rc;
}

int st_response_compute(const st_case *c0, const st_at *at, size_t n_at,
                        const st_response_opts *o, st_response **out,
                        st_error *err)
{
    *out = NULL;
    int rc = st_response_check(c0, at, n_at, err);
    if (rc != ST_OK)
        return rc;
    if (!(o->fmin > 0.0) || !(o->fmax >= o->fmin) || !(o->df > 0.0) ||
        !(o->window_s >= 0.0))
        ST_ERROR(err, ST_EINVAL, "response: need 0 < fmin <= fmax, df > 0 "
                 "and a window >= 0 s");
    if (!(c0->vehicle.speed > 0.0))
        ST_ERROR(err, ST_EINVAL, "response: vehicle.speed must be > 0");
    st_case c = *c0;
    /* N and κ_max left automatic: the rough-rail values of st_moving_choose
     * (docs/MOVING.md, "Automatic N and κ_max") for every use below */
    st_moving_choice ch;
    st_moving_choose(&c, o->fmax, &ch);
    c.solver.harmonics = ch.harmonics;
    c.solver.kappa_max = ch.kappa_max;
    c.solver.fmax = st_moving_track_fmax(&c, o->fmax + component_margin(&c));
    st_track *t = NULL;
    double *shape = NULL;
    st_response *r = calloc(1, sizeof *r);
    if (!r)
        ST_ERROR(err, ST_ENOMEM, "response: out of memory");
    rc = build_track(&c, at, n_at, &t, &shape, err);
    if (rc == ST_OK)
        rc = compute(t, at, n_at, shape, o, r, err);
    st_track_free(t);
    free(shape);
    if (rc != ST_OK) {
        st_response_free(r);
        return rc;
    }
    *out = r;
    return ST_OK;
}

size_t st_response_bands(const st_response *r, size_t k, int *band,
                         double *accel_db, double *vel_db, size_t max)
{
    size_t nb = 0;
    if (!r || k >= r->n_at || r->nf < 2)
        return 0;
    double f0 = r->f[0], f1 = r->f[r->nf - 1];
    double *a = malloc(r->nf * sizeof *a), *v = malloc(r->nf * sizeof *v);
    if (!a || !v) {
        free(a), free(v);
        return 0;
    }
    for (size_t i = 0; i < r->nf; i++) {
        a[i] = r->accel[i * r->n_at + k];
        v[i] = r->vel[i * r->n_at + k];
    }
    for (int b = st_third_octave_index(f0) - 1;
         b <= st_third_octave_index(f1) + 1 && nb < max; b++) {
        double lo, hi;
        st_third_octave_edges(b, &lo, &hi);
        if (lo < f0 || hi > f1)
            continue;
        double ea = st_band_integral(r->f, a, r->nf, lo, hi);
        double ev = st_band_integral(r->f, v, r->nf, lo, hi);
        if (!(ea > 0.0) || !(ev > 0.0))
            continue; /* nothing reaches the point: no level */
        band[nb] = b;
        accel_db[nb] = 10.0 * log10(ea / (A_REF * A_REF));
        vel_db[nb] = 10.0 * log10(ev / (V_REF * V_REF));
        nb++;
    }
    free(a), free(v);
    return nb;
}
