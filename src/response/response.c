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

#include <gsl/gsl_rng.h>

#include "gsl_scope.h"
#include "response_history.h"
#include "st_impl.h"

#define A_REF 1e-6 /* m/s², ISO 1683 */
#define V_REF 1e-9 /* m/s */

/* A baseplate point: a [foundation], on the baseplate of its unit (x
 * modulo L_u, the baseplate as long as the slab), not on the gap. */
static int check_baseplate(const st_case *c, size_t k, const st_at *a,
                           double L, st_error *err)
{
    if (!isfinite(a->x) || !isfinite(a->y))
        ST_ERROR(err, ST_EINVAL, "point %zu (baseplate:%g,%g): not finite",
                 k + 1, a->x, a->y);
    if (!(c->foundation.stiffness > 0.0))
        ST_ERROR(err, ST_EINVAL, "point %zu (baseplate:%g,%g): the case has "
                 "no [foundation]: the baseplate is the rigid ground, its "
                 "displacement and acceleration are identically zero",
                 k + 1, a->x, a->y);
    double xs = a->x - L * floor(a->x / L);
    if (xs > c->slab.length + 1e-9)
        ST_ERROR(err, ST_EINVAL, "point %zu (baseplate:%g,%g): x is on the gap "
                 "between baseplates (%g..%g m from a slab start)", k + 1,
                 a->x, a->y, c->slab.length, L);
    char why[256];
    if (st_bed_baseplate_point_check(c, xs, a->y, why, sizeof why) != ST_OK)
        ST_ERROR(err, ST_EINVAL, "point %zu (baseplate:%g,%g): %s", k + 1,
                 a->x, a->y, why);
    return ST_OK;
}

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
        if (a->kind == ST_AT_BASEPLATE) {
            if (check_baseplate(c, k, a, L, err) != ST_OK)
                return ST_EINVAL;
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
    free(r->th_disp), free(r->th_vel), free(r->th_accel);
    free(r->rms_accel_max), free(r->rms_vel_max);
    free(r->peak_disp), free(r->peak_vel), free(r->peak_accel);
    free(r);
}

/* Supported shapes at the slab and baseplate points (n_at × n_modes, rail
 * rows 0: the slab's grid rows at a slab point, the baseplate part of the
 * coupled modes at a baseplate point, so both read the same modal
 * coordinates) and the track built on the same modes. */
static int build_track(const st_case *c, const st_at *at, size_t n_at,
                       st_track **t, double **shape, st_error *err)
{
    size_t ns = 0, nb = 0;
    double L = st_case_period(c);
    double *xy = malloc(4 * n_at * sizeof *xy), *bxy = xy + 2 * n_at;
    if (!xy)
        ST_ERROR(err, ST_ENOMEM, "response: out of memory");
    for (size_t k = 0; k < n_at; k++) {
        if (at[k].kind == ST_AT_RAIL)
            continue;
        double *p = at[k].kind == ST_AT_SLAB ? xy + 2 * ns++ : bxy + 2 * nb++;
        p[0] = at[k].x - L * floor(at[k].x / L);
        p[1] = at[k].y;
    }
    *shape = NULL;
    if (!ns && !nb) {
        free(xy);
        return st_track_alloc(c, t, err);
    }
    st_bed_modes *bed = NULL;
    int rc = nb ? st_bed_modes_at_baseplate(c, xy, ns, bxy, nb, &bed, err)
                : st_bed_modes_at(c, 1, xy, ns, &bed, err);
    free(xy);
    if (rc == ST_OK)
        rc = st_track_alloc_with_bed(c, bed, t, err);
    if (rc == ST_OK) {
        size_t nm = bed->n_modes, g0 = bed->n_grid - ns, b0 = bed->n_base - nb;
        *shape = calloc(n_at * (nm ? nm : 1), sizeof **shape);
        if (!*shape)
            rc = ST_ERROR_SET(err, ST_ENOMEM, "response: out of memory");
        for (size_t i = 0; *shape && i < nm; i++)
            for (size_t k = 0, s = 0, b = 0; k < n_at; k++) {
                double *dst = &(*shape)[k + i * n_at];
                if (at[k].kind == ST_AT_SLAB)
                    *dst = bed->grid_shape[g0 + s++ + i * bed->n_grid];
                else if (at[k].kind == ST_AT_BASEPLATE)
                    *dst = bed->base_shape[b0 + b++ + i * bed->n_base];
            }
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

/* The response's own time (the point's x as given): the lattice reads a
 * slab or baseplate point in the unit at x mod L_u, which sees the train
 * (x − x mod L_u)/v earlier than the point itself. */
static double delay_of(const st_at *a, double L, double v)
{
    return a->kind == ST_AT_RAIL ? 0.0 : L * floor(a->x / L) / v;
}

/* The ESD and a synthesised passage in one lattice pass: the roughness
 * components' amplitudes c_k = sqrt(2 S_r δ) e^{iφ_k} (phases from the
 * seed, GSL mt19937 as st_time_history), the rows from 0 Hz (the static
 * bowl's spectrum reaches down to 0), the lattice's ring long enough to
 * hold the train, the points' spread and the field's decay; the record
 * starts with the first wheel lead_m before the first point. */
static int passage(const st_track *t, const st_response_lattice *in0,
                   unsigned long seed, st_response *r, st_error *err)
{
    const st_case *c = st_track_case(t);
    st_response_lattice in = *in0;
    size_t n_at = in.n_at, nw = in.n_wheels, nb = in.i0 + in.n_out;
    double v = in.speed, L = st_case_period(c);
    double xf = in.wheel_x[0], xb = xf, plo = INFINITY, phi = -INFINITY;
    for (size_t j = 1; j < nw; j++)
        xf = fmax(xf, in.wheel_x[j]), xb = fmin(xb, in.wheel_x[j]);
    for (size_t k = 0; k < n_at; k++) {
        double xe = in.at[k].x;
        plo = fmin(plo, xe), phi = fmax(phi, xe);
    }
    in.span_m = (xf - xb) + (phi - plo);
    in.i0 = 0;
    in.n_out = nb;
    double complex *amp = malloc(in.n_comp * sizeof *amp);
    double *esd = malloc(nb * n_at * sizeof *esd);
    double *shift = malloc(n_at * sizeof *shift);
    gsl_rng *rng = st_gsl_rng_alloc(gsl_rng_mt19937);
    in.amp = amp; /* a synthesis: the ring holds the record */
    long rr = st_response_rows(t, &in);
    size_t rows = nb * (size_t)rr;
    double complex *spec = malloc(rows * n_at * sizeof *spec);
    int rc = ST_OK;
    if (!amp || !esd || !shift || !rng || !spec)
        rc = ST_ERROR_SET(err, ST_ENOMEM, "time history: out of memory");
    if (rc == ST_OK) {
        gsl_rng_set(rng, seed);
        for (size_t k = 0; k < in.n_comp; k++)
            amp[k] = sqrt(2.0 * in.sr[k] * in.delta) *
                     cexp(I * 2.0 * M_PI * gsl_rng_uniform(rng));
        in.spec = spec;
        rc = st_response_esd(t, &in, esd, err);
    }
    if (rc == ST_OK) {
        double drow = in.delta / (double)rr, P = 1.0 / drow;
        r->lead_m = 0.5 * (P * v - in.span_m);
        /* the first wheel X_f + v t0 = plo − lead */
        r->t0 = (plo - r->lead_m - xf) / v;
        for (size_t k = 0; k < n_at; k++)
            shift[k] = r->t0 - delay_of(&in.at[k], L, v);
        memcpy(r->esd, esd + in0->i0 * n_at, in0->n_out * n_at * sizeof *esd);
        rc = st_response_records(spec, rows, n_at, drow, shift, r, err);
    }
    gsl_rng_free(rng);
    free(amp), free(esd), free(shift), free(spec);
    return rc;
}

static int compute(const st_track *t, const st_at *at, size_t n_at,
                   const double *shape, const st_response_opts *o,
                   st_response *r, st_error *err)
{
    const st_case *c = st_track_case(t);
    st_moving_opts mo;
    st_moving_opts_init(&mo);
    mo.harmonics = c->solver.harmonics;
    mo.quasi_static = !c->solver.doppler;
    mo.kappa_max = c->solver.kappa_max;
    mo.kappa_auto = c->solver.kappa_max_auto; /* its range per Ω */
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
        rc = o->time_history ? passage(t, &in, o->seed, r, err)
                             : st_response_esd(t, &in, r->esd, err);
    }
    for (size_t z = 0; rc == ST_OK && z < n_out * n_at; z++)
        if (!isfinite(r->esd[z]))
            rc = ST_ERROR_SET(err, ST_ENAN, "response: the ESD of point %zu at "
                              "%g Hz is not finite", z % n_at + 1,
                              st_moving_freq(m, i0 + z / n_at));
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
