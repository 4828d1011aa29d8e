/* src/power/moving_spectra.c — the spectra of one design under the moving
 * formulation (docs/POWER.md, docs/MOVING.md): the contact forces of the
 * travelling train (st_moving_solve), their PSDs under the case's
 * roughness, and with the moving-load Green's function the impact power of
 * every wheel and the track-bed power of the whole train
 * (st_moving_power_psd).  `force --formulation moving`, `power
 * --formulation moving` and the study call this; the CLI only prints.
 *
 * N and κ_max are st_moving_choose's for the band (the case's values
 * where it sets them; chosen apart for the rough-rail Hill system and the
 * parametric lines where it leaves them automatic).  The track is built
 * for the highest frequency either reaches (solver.fmax of a copy of the
 * case), and the moving grid Ω_k = (k + ½) δ is cut to Ω_k ≥ f[0]: the
 * solve is band-limited to [f[0], f[nf-1]] (st_moving_opts.fmin, with the
 * bed power's reach when it is asked for), so a narrow band costs what
 * its sidebands need, not every Ω from 0 Hz. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "power_impl.h"
#include "../force/force_impl.h" /* st_moving_spectra_track_fmax */

void st_moving_spectra_free(st_moving_spectra *s)
{
    if (!s)
        return;
    free(s->f), free(s->sr), free(s->F), free(s->fpsd), free(s->pt);
    free(s->pt_wheel), free(s->bed), free(s->wheel_x), free(s->par);
    free(s->defl_psd);
    free(s);
}

/* Cut the first k0 of nk rows of width w off a malloc'ed array. */
static void drop_rows(void *a, size_t k0, size_t nk, size_t w, size_t size)
{
    if (a && k0)
        memmove(a, (char *)a + k0 * w * size, (nk - k0) * w * size);
}

/* The steps reported to o->progress: set-up, forces, the parametric
 * excitation and the power when asked for. */
typedef struct {
    const st_moving_spectra_opts *o;
    int step, n;
} steps;

static void step(steps *p, const char *what)
{
    if (p->o->progress)
        p->o->progress(++p->step, p->n, what, p->o->progress_ctx);
}

static int compute(const st_track *t, const st_roughness *rough,
                   const st_vehicle *veh, const st_moving_spectra_opts *o,
                   const st_moving_choice *ch, double fmin, double fmax,
                   double df, st_moving_spectra *s, steps *sp, st_error *err)
{
    const st_case *c = st_track_case(t);
    int power = o->power && c->solver.doppler;
    /* band-limited: only the Ω_k the band's rows need (fmin) */
    st_moving_opts mo = {.harmonics = ch->harmonics,
                         .quasi_static = !c->solver.doppler,
                         .kappa_max = ch->kappa_max, .fmin = fmin,
                         .power = power, .kappa_auto = ch->kappa_max_auto};
    st_moving_opts mp = mo;
    mp.fmin = 0.0, mp.power = 0, mp.kappa_auto = 0;
    mp.harmonics = ch->par_harmonics;
    mp.kappa_max = ch->par_kappa_max;
    mp.n_xi = st_moving_choice_n_xi(ch, t);
    st_moving *m = NULL;
    step(sp, "contact forces of the moving train");
    int rc = st_moving_solve(t, &mo, fmax, df, &m, err);
    if (rc != ST_OK)
        return rc;
    size_t nk = st_moving_n_freq(m), nw = st_moving_n_wheels(m), k0 = 0;
    s->nw = nw;
    s->harmonics = ch->harmonics;
    s->par_harmonics = ch->par_harmonics;
    s->fL = st_moving_passing_hz(m);
    s->p0 = st_vehicle_static_load(veh);
    if (o->parametric && s->par_harmonics > 0) {
        s->par = malloc((size_t)(2 * s->par_harmonics + 1) * nw * sizeof *s->par);
        step(sp, "parametric excitation");
        rc = s->par ? st_moving_parametric(t, &mp, s->par, err)
                    : ST_ERROR_SET(err, ST_ENOMEM, "parametric excitation: "
                                   "out of memory");
    }
    while (k0 < nk && st_moving_freq(m, k0) < fmin)
        k0++;
    if (rc == ST_OK && k0 >= nk)
        rc = ST_ERROR_SET(err, ST_EINVAL, "moving formulation: no frequency "
                          "in the band");
    if (rc == ST_OK) {
        s->f = malloc(nk * sizeof *s->f);
        s->sr = malloc(nk * sizeof *s->sr);
        s->F = malloc(nk * nw * sizeof *s->F);
        s->fpsd = malloc(nk * nw * sizeof *s->fpsd);
        s->defl_psd = malloc(nk * nw * sizeof *s->defl_psd);
        s->wheel_x = malloc(nw * sizeof *s->wheel_x);
        if (power) {
            s->pt = malloc(nk * sizeof *s->pt);
            s->pt_wheel = malloc(nk * nw * sizeof *s->pt_wheel);
            s->bed = malloc(nk * sizeof *s->bed);
        }
        if (!s->f || !s->sr || !s->F || !s->fpsd || !s->defl_psd ||
            !s->wheel_x ||
            (power && (!s->pt || !s->pt_wheel || !s->bed)))
            rc = ST_ERROR_SET(err, ST_ENOMEM, "moving formulation: out of "
                              "memory (%zu frequencies)", nk);
    }
    st_wheel_input wi;
    if (rc == ST_OK)
        rc = st_wheel_input_init(c, rough, s->p0, &wi, err);
    if (rc == ST_OK) {
        const double *off = st_vehicle_wheel_offsets(veh);
        for (size_t j = 0; j < nw; j++)
            s->wheel_x[j] = c->vehicle.wheel_x - off[j];
        for (size_t k = 0; k < nk; k++) {
            s->f[k] = st_moving_freq(m, k);
            s->sr[k] = st_wheel_input_psd(&wi, s->f[k]);
            for (size_t j = 0; j < nw; j++)
                s->F[k * nw + j] = st_moving_force(m, k, 0, j);
        }
        st_moving_psd(m, s->sr, s->fpsd);
        st_moving_deflection_psd(m, s->sr, s->defl_psd);
        if (power) {
            step(sp, "impact and track-bed power");
            rc = st_moving_power_psd(t, m, s->sr, ch->kappa_max, s->bed,
                                     s->pt_wheel, err);
        }
    }
    st_moving_free(m);
    if (rc != ST_OK)
        return rc;
    for (size_t k = 0; power && k < nk; k++) {
        s->pt[k] = 0.0;
        for (size_t j = 0; j < nw; j++)
            s->pt[k] += s->pt_wheel[k * nw + j];
    }
    drop_rows(s->f, k0, nk, 1, sizeof *s->f);
    drop_rows(s->sr, k0, nk, 1, sizeof *s->sr);
    drop_rows(s->F, k0, nk, nw, sizeof *s->F);
    drop_rows(s->fpsd, k0, nk, nw, sizeof *s->fpsd);
    drop_rows(s->defl_psd, k0, nk, nw, sizeof *s->defl_psd);
    drop_rows(s->pt, k0, nk, 1, sizeof *s->pt);
    drop_rows(s->pt_wheel, k0, nk, nw, sizeof *s->pt_wheel);
    drop_rows(s->bed, k0, nk, 1, sizeof *s->bed);
    s->nf = nk - k0;
    return ST_OK;
}

int st_moving_spectra_compute(const st_case *c0, const double *f, size_t nf,
                              const st_moving_spectra_opts *o,
                              st_moving_spectra **out, st_error *err)
{
    *out = NULL;
    if (nf == 0 || !(f[0] > 0.0) || !(f[nf - 1] >= f[0]))
        ST_ERROR(err, ST_EINVAL, "moving formulation: need ascending "
                 "frequencies > 0");
    st_moving_spectra_opts def = {0};
    if (!o)
        o = &def;
    st_case c = *c0;
    double fmin = f[0], fmax = f[nf - 1];
    double df = nf > 1 ? (fmax - fmin) / (double)(nf - 1) : 1.0;
    st_moving_choice ch;
    st_moving_choose(&c, fmax, &ch);
    steps sp = {o, 0, 2 + (o->parametric && ch.par_harmonics > 0) +
                          (o->power && c.solver.doppler)};
    step(&sp, "track, vehicle and roughness");
    /* every frequency used; the parametric lines' only when asked for */
    c.solver.fmax = st_moving_spectra_track_fmax(&c, &ch, fmax, o->parametric);
    st_roughness *rough = NULL;
    st_track *t = NULL;
    st_vehicle *veh = NULL;
    int rc = o->rough ? ST_OK : st_roughness_alloc(&c, &rough, err);
    if (rc == ST_OK)
        rc = o->bed ? st_track_alloc_with_bed(&c, o->bed, &t, err)
                    : st_track_alloc(&c, &t, err);
    if (rc == ST_OK)
        rc = st_vehicle_alloc(&c, &veh, err);
    st_moving_spectra *s = NULL;
    if (rc == ST_OK && !(s = calloc(1, sizeof *s)))
        rc = ST_ERROR_SET(err, ST_ENOMEM, "moving formulation: out of memory");
    if (rc == ST_OK)
        rc = compute(t, o->rough ? o->rough : rough, veh, o, &ch, fmin, fmax,
                     df, s, &sp, err);
    st_vehicle_free(veh);
    st_track_free(t);
    st_roughness_free(rough);
    if (rc != ST_OK) {
        st_moving_spectra_free(s);
        return rc;
    }
    *out = s;
    return ST_OK;
}
