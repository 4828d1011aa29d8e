/* src/force/stationary.c — the stationary formulation of the
 * wheel–rail interaction (MODEL.md §6): all wheels of the train on one
 * rail side, at fixed positions over the periodic track, excited by one
 * roughness component that reaches wheel j with the delay s_j/v.
 *
 *     (A_W + A_C + A_R) F = r e,   e_j = e^{−iω s_j/v}
 *
 * A_W: wheel receptances of the multibody vehicle (upward wheel motion per
 * upward force), A_C = I/k_H, A_R: rail receptances between the contact
 * points (both rails loaded alike).  Compatibility at contact j: wheel up +
 * rail down + contact compression = roughness. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <lapacke.h>

#include "force_impl.h"
#include "../vehicle/vehicle_impl.h" /* st_vehicle_memo */

struct st_force_ws {
    st_vehicle *veh;
    st_vehicle_memo *vmemo; /* lent, or NULL */
    st_rec_ws *rec;
    size_t nw;
    double *x;          /* track positions of the wheels */
    const double *s;    /* offsets behind the leading wheel */
    double kc, speed;
    st_point *pts;
    double complex *AW, *AR, *M, *rhs;
    int *ipiv;
};

st_force_ws *st_force_ws_alloc(const st_track *t, st_error *err)
{
    const st_case *c = st_track_case(t);
    st_force_ws *w = calloc(1, sizeof *w);
    if (!w) {
        ST_ERROR_SET(err, ST_ENOMEM, "force: out of memory");
        return NULL;
    }
    if (st_vehicle_alloc(c, &w->veh, err) != ST_OK) {
        free(w);
        return NULL;
    }
    w->nw = st_vehicle_n_wheels(w->veh);
    w->s = st_vehicle_wheel_offsets(w->veh);
    w->kc = st_contact_stiffness(c, st_vehicle_static_load(w->veh));
    w->speed = c->vehicle.speed;
    size_t n = w->nw;
    w->rec = st_rec_ws_alloc(t, n);
    w->x = malloc(n * sizeof *w->x);
    w->pts = malloc(n * sizeof *w->pts);
    w->AW = malloc(n * n * sizeof *w->AW);
    w->AR = malloc(n * n * sizeof *w->AR);
    w->M = malloc(n * n * sizeof *w->M);
    w->rhs = malloc(n * sizeof *w->rhs);
    w->ipiv = malloc(n * sizeof *w->ipiv);
    if (!w->rec || !w->x || !w->pts || !w->AW || !w->AR || !w->M || !w->rhs ||
        !w->ipiv) {
        st_force_ws_free(w);
        ST_ERROR_SET(err, ST_ENOMEM, "force: out of memory (or %zu wheels "
                     "too many for one receptance call)", n);
        return NULL;
    }
    for (size_t j = 0; j < n; j++) {
        w->x[j] = c->vehicle.wheel_x - w->s[j];
        w->pts[j] = (st_point){w->x[j], ST_RAIL_LEFT};
    }
    return w;
}

void st_force_ws_free(st_force_ws *w)
{
    if (!w)
        return;
    st_vehicle_free(w->veh);
    st_rec_ws_free(w->rec);
    free(w->x), free(w->pts), free(w->AW), free(w->AR), free(w->M);
    free(w->rhs), free(w->ipiv);
    free(w);
}

void st_force_ws_lend_vehicle_memo(st_force_ws *w, st_vehicle_memo *m)
{
    w->vmemo = m;
}

size_t st_force_n_wheels(const st_force_ws *w)
{
    return w->nw;
}

const double *st_force_wheel_x(const st_force_ws *w)
{
    return w->x;
}

st_rec_ws *st_force_rec_ws(st_force_ws *w)
{
    return w->rec;
}

double st_force_static_load(const st_force_ws *w)
{
    return st_vehicle_static_load(w->veh);
}

int st_force_stationary(const st_track *t, st_force_ws *w, double f_hz,
                        double complex *F, double complex *A_R_out,
                        st_error *err)
{
    size_t n = w->nw;
    double omega = 2.0 * M_PI * f_hz;
    int rc = st_vehicle_receptance_memo(w->veh, w->vmemo, f_hz, w->AW, err);
    if (rc == ST_OK)
        rc = st_receptance_eval(t, f_hz, ST_LOAD_SYMMETRIC, w->pts, n, w->pts,
                                n, w->rec, w->AR, err);
    if (rc != ST_OK)
        return rc;
    for (size_t k = 0; k < n * n; k++)
        w->M[k] = w->AW[k] + w->AR[k];
    for (size_t j = 0; j < n; j++) {
        w->M[j + j * n] += 1.0 / w->kc;
        F[j] = cexp(-I * omega * w->s[j] / w->speed);
    }
    /* up to 8 wheels (two cars) LAPACK's call overhead is most of the
     * solve: 46 k instructions of zgesv for the reference train's 8 × 8 */
    lapack_int info =
        n <= ST_SMALL_SOLVE_MAX
            ? st_small_zsolve((int)n, w->M, 1, F)
            : LAPACKE_zgesv_work(LAPACK_COL_MAJOR, (lapack_int)n, 1, w->M,
                                 (lapack_int)n, w->ipiv, F, (lapack_int)n);
    if (info != 0)
        ST_ERROR(err, ST_ESING, "wheel-rail system singular at %g Hz", f_hz);
    for (size_t j = 0; j < n; j++)
        if (!isfinite(creal(F[j])) || !isfinite(cimag(F[j])))
            ST_ERROR(err, ST_ENAN, "wheel-rail force at %g Hz not finite", f_hz);
    if (A_R_out)
        memcpy(A_R_out, w->AR, n * n * sizeof *A_R_out);
    return ST_OK;
}
