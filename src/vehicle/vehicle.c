/* src/vehicle/vehicle.c — the wheel receptance matrix A_W(ω) of the
 * vertical multibody train (MODEL.md §4, docs/VEHICLE.md).
 *
 * One rail side: half of every body.  Per car, ten DOFs, all upward:
 * the four half-wheelsets (bounce), the two bogies (bounce + pitch) and the
 * carbody (bounce + pitch).  A point at offset s (m behind the car's first
 * wheel) of a body centred at s_c moves by z + (s − s_c) θ.  Every
 * spring–damper has an extension that is a linear combination bᵀq of at
 * most three DOFs, so it adds k b bᵀ to K and c b bᵀ to C; the masses are diagonal.
 * The cars are not coupled to each other: D is block diagonal by car.
 *
 * K, C and M are assembled once, in LAPACK band storage (the DOFs of a car
 * are ordered w1 w2 | z_b1 θ_b1 | z_c θ_c | z_b2 θ_b2 | w3 w4, which gives a
 * half-bandwidth of 3 whatever the number of cars).  Per frequency,
 * D(ω) = K + iωC − ω²M is filled into preallocated band storage and one
 * LAPACKE_zgbsv solves D X = E with E the unit forces at the wheel DOFs;
 * A_W is X at the wheel rows.  Nothing is allocated per frequency.
 *
 * The `wheel` model is the same machinery with one DOF: M_w/2 on k_1, c_1
 * to a fixed bogie (the bogie is ground). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <lapacke.h>

#include "vehicle_impl.h"

enum { CAR_DOFS = 10, CAR_WHEELS = 4, CAR_SPRINGS = 6, SPRING_DOFS = 3 };

/* A spring–damper whose extension is Σ w[i] q[dof[i]]. */
typedef struct {
    int n;
    size_t dof[SPRING_DOFS];
    double w[SPRING_DOFS];
    double k, c;
} spring;

/* ------------------------------------------------------------ checks */

typedef struct {
    const char *key;
    double value;
    int may_be_zero;
    int train_only; /* the wheel model needs only M_w, k_1, c_1 (+ P_0) */
} param_check;

static int check_params(const st_vehicle_params *p, st_error *err)
{
    const param_check tab[] = {
        {"carbody_mass", p->carbody_mass, 0, 0},
        {"bogie_mass", p->bogie_mass, 0, 0},
        {"wheelset_mass", p->wheelset_mass, 0, 0},
        {"primary_stiffness", p->primary_stiffness, 0, 0},
        {"primary_damping", p->primary_damping, 1, 0},
        {"carbody_pitch_inertia", p->carbody_pitch_inertia, 0, 1},
        {"bogie_pitch_inertia", p->bogie_pitch_inertia, 0, 1},
        {"secondary_stiffness", p->secondary_stiffness, 0, 1},
        {"secondary_damping", p->secondary_damping, 1, 1},
        {"wheelbase", p->wheelbase, 0, 1},
        {"bogie_distance", p->bogie_distance, 0, 1},
        {"car_gap", p->car_gap, 0, 1},
    };
    if (p->model != ST_VEHICLE_TRAIN && p->model != ST_VEHICLE_WHEEL)
        ST_ERROR(err, ST_EINVAL, "vehicle.model = %d is not train or wheel",
                 p->model);
    for (size_t i = 0; i < sizeof tab / sizeof tab[0]; i++) {
        double x = tab[i].value;
        if (tab[i].train_only && p->model == ST_VEHICLE_WHEEL)
            continue;
        if (!isfinite(x) || x < 0.0 || (x == 0.0 && !tab[i].may_be_zero))
            ST_ERROR(err, ST_EINVAL, "vehicle.%s = %g must be %s", tab[i].key,
                     x, tab[i].may_be_zero ? ">= 0" : "> 0");
    }
    if (p->model == ST_VEHICLE_WHEEL)
        return ST_OK;
    if (p->n_cars < 1)
        ST_ERROR(err, ST_EINVAL, "vehicle.n_cars = %d must be >= 1", p->n_cars);
    if (!(p->bogie_distance > p->wheelbase))
        ST_ERROR(err, ST_EINVAL, "vehicle.bogie_distance = %g m must exceed "
                 "vehicle.wheelbase = %g m", p->bogie_distance, p->wheelbase);
    return ST_OK;
}

/* ---------------------------------------------------------- assembly */

/* The bodies and springs of car `car` (DOFs from 10 car, wheels from
 * 4 car); fills masses, wheel offsets/DOFs and six springs. */
static void build_car(const st_vehicle_params *p, size_t car, double *m,
                      double *offset, size_t *wdof, spring *lk)
{
    const double a = p->wheelbase, lb = p->bogie_distance;
    const double s0 = (double)car * (lb + a + p->car_gap);
    const double sw[CAR_WHEELS] = {0.0, a, lb, lb + a};
    const double sb[2] = {0.5 * a, lb + 0.5 * a}, sc = 0.5 * (lb + a);
    const size_t d = CAR_DOFS * car;
    /* Local DOFs: w1 w2 zb1 θb1 zc θc zb2 θb2 w3 w4. */
    const size_t w_loc[CAR_WHEELS] = {0, 1, 8, 9};
    const size_t b_loc[2] = {2, 6}, c_loc = 4;

    m[d + c_loc] = 0.5 * p->carbody_mass;
    m[d + c_loc + 1] = 0.5 * p->carbody_pitch_inertia;
    for (int b = 0; b < 2; b++) {
        m[d + b_loc[b]] = 0.5 * p->bogie_mass;
        m[d + b_loc[b] + 1] = 0.5 * p->bogie_pitch_inertia;
        /* Secondary: bogie centre against the carbody above it. */
        lk[4 + b] = (spring){3,
                           {d + b_loc[b], d + c_loc, d + c_loc + 1},
                           {1.0, -1.0, -(sb[b] - sc)},
                           p->secondary_stiffness,
                           p->secondary_damping};
    }
    for (int j = 0; j < CAR_WHEELS; j++) {
        size_t wd = d + w_loc[j], bd = d + b_loc[j / 2];
        m[wd] = 0.5 * p->wheelset_mass;
        offset[CAR_WHEELS * car + (size_t)j] = s0 + sw[j];
        wdof[CAR_WHEELS * car + (size_t)j] = wd;
        /* Primary: the wheel against the bogie frame point above it. */
        lk[j] = (spring){3,
                       {wd, bd, bd + 1},
                       {1.0, -1.0, -(sw[j] - sb[j / 2])},
                       p->primary_stiffness,
                       p->primary_damping};
    }
}

static int spring_width(const spring *l)
{
    int w = 0;
    for (int i = 0; i < l->n; i++)
        for (int j = 0; j < l->n; j++) {
            int d = abs((int)l->dof[i] - (int)l->dof[j]);
            w = d > w ? d : w;
        }
    return w;
}

/* Symmetric band storage, (2 bw + 1) rows: element (i, j), |i − j| ≤ bw. */
static double *band_at(double *band, int bw, size_t i, size_t j)
{
    return band + (size_t)(bw + (int)i - (int)j) + j * (size_t)(2 * bw + 1);
}

static void add_spring(st_vehicle *v, const spring *l)
{
    for (int i = 0; i < l->n; i++)
        for (int j = 0; j < l->n; j++) {
            double bb = l->w[i] * l->w[j];
            *band_at(v->kb, v->bw, l->dof[i], l->dof[j]) += l->k * bb;
            *band_at(v->cb, v->bw, l->dof[i], l->dof[j]) += l->c * bb;
        }
}

/* Sizes, masses, offsets and springs of the case's vehicle.  *lk is
 * allocated here (freed by the caller). */
static int build(st_vehicle *v, const st_vehicle_params *p, spring **lk,
                 size_t *n_springs, st_error *err)
{
    size_t n_cars = p->model == ST_VEHICLE_WHEEL ? 0 : (size_t)p->n_cars;
    v->n_w = p->model == ST_VEHICLE_WHEEL ? 1 : CAR_WHEELS * n_cars;
    v->n_dof = p->model == ST_VEHICLE_WHEEL ? 1 : CAR_DOFS * n_cars;
    *n_springs = p->model == ST_VEHICLE_WHEEL ? 1 : CAR_SPRINGS * n_cars;
    v->offset = calloc(v->n_w, sizeof *v->offset);
    v->wdof = calloc(v->n_w, sizeof *v->wdof);
    v->m = calloc(v->n_dof, sizeof *v->m);
    *lk = calloc(*n_springs, sizeof **lk);
    if (!v->offset || !v->wdof || !v->m || !*lk)
        ST_ERROR(err, ST_ENOMEM, "vehicle: out of memory (%zu DOFs)", v->n_dof);
    if (p->model == ST_VEHICLE_WHEEL) {
        /* The bogie is fixed: the primary spring goes to ground. */
        v->m[0] = 0.5 * p->wheelset_mass;
        (*lk)[0] = (spring){1, {0}, {1.0}, p->primary_stiffness,
                          p->primary_damping};
        return ST_OK;
    }
    for (size_t car = 0; car < n_cars; car++)
        build_car(p, car, v->m, v->offset, v->wdof, *lk + CAR_SPRINGS * car);
    return ST_OK;
}

int st_vehicle_alloc(const st_case *c, st_vehicle **out, st_error *err)
{
    *out = NULL;
    const st_vehicle_params *p = &c->vehicle;
    int st = check_params(p, err);
    if (st != ST_OK)
        return st;
    st_vehicle *v = calloc(1, sizeof *v);
    if (!v)
        ST_ERROR(err, ST_ENOMEM, "vehicle: out of memory");
    v->model = p->model;
    v->p0 = ST_GRAVITY * (p->carbody_mass / 8.0 + p->bogie_mass / 4.0 +
                          p->wheelset_mass / 2.0);
    spring *lk = NULL;
    size_t n_springs = 0;
    st = build(v, p, &lk, &n_springs, err);
    if (st != ST_OK)
        goto fail;
    for (size_t i = 0; i < n_springs; i++) {
        int w = spring_width(&lk[i]);
        v->bw = w > v->bw ? w : v->bw;
    }
    size_t nb = (size_t)(2 * v->bw + 1) * v->n_dof;
    v->kb = calloc(nb, sizeof *v->kb);
    v->cb = calloc(nb, sizeof *v->cb);
    v->ab = calloc((size_t)(3 * v->bw + 1) * v->n_dof, sizeof *v->ab);
    v->x = calloc(v->n_dof * v->n_w, sizeof *v->x);
    v->ipiv = calloc(v->n_dof, sizeof *v->ipiv);
    if (!v->kb || !v->cb || !v->ab || !v->x || !v->ipiv) {
        st = ST_ERROR_SET(err, ST_ENOMEM, "vehicle: out of memory (%zu DOFs)",
                          v->n_dof);
        goto fail;
    }
    for (size_t i = 0; i < n_springs; i++)
        add_spring(v, &lk[i]);
    free(lk);
    *out = v;
    return ST_OK;
fail:
    free(lk);
    st_vehicle_free(v);
    return st;
}

void st_vehicle_free(st_vehicle *v)
{
    if (!v)
        return;
    free(v->offset);
    free(v->wdof);
    free(v->kb);
    free(v->cb);
    free(v->m);
    free(v->ab);
    free(v->x);
    free(v->ipiv);
    free(v);
}

size_t st_vehicle_n_wheels(const st_vehicle *v) { return v->n_w; }

const double *st_vehicle_wheel_offsets(const st_vehicle *v)
{
    return v->offset;
}

double st_vehicle_static_load(const st_vehicle *v) { return v->p0; }

/* ------------------------------------------------------ per frequency */

/* D(ω) into zgbsv's layout: (kl + ku + 1 + i − j, j), 1-based, with the
 * first kl rows left for the fill-in of the factorisation. */
static void fill_dynamic_stiffness(st_vehicle *v, double omega)
{
    const int bw = v->bw, ldab = 3 * bw + 1, ldb = 2 * bw + 1;
    const double w2 = omega * omega;
    for (size_t j = 0; j < v->n_dof; j++) {
        double complex *col = v->ab + j * (size_t)ldab;
        const double *kc = v->kb + j * (size_t)ldb;
        const double *cc = v->cb + j * (size_t)ldb;
        memset(col, 0, (size_t)ldab * sizeof *col);
        for (int r = 0; r < ldb; r++)
            col[bw + r] = kc[r] + I * omega * cc[r];
        col[2 * bw] -= w2 * v->m[j];
    }
}

int st_vehicle_receptance(st_vehicle *v, double f_hz, double complex *A,
                          st_error *err)
{
    if (!(f_hz > 0.0) || !isfinite(f_hz))
        ST_ERROR(err, ST_EINVAL, "vehicle receptance: frequency %g Hz must be "
                 "> 0 (the train is free: A_W diverges at 0 Hz)", f_hz);
    const double omega = 2.0 * M_PI * f_hz;
    const size_t n = v->n_dof;
    fill_dynamic_stiffness(v, omega);
    memset(v->x, 0, n * v->n_w * sizeof *v->x);
    for (size_t j = 0; j < v->n_w; j++)
        v->x[v->wdof[j] + j * n] = 1.0;
    lapack_int info = LAPACKE_zgbsv(LAPACK_COL_MAJOR, (lapack_int)n, v->bw,
                                    v->bw, (lapack_int)v->n_w, v->ab,
                                    3 * v->bw + 1, v->ipiv, v->x,
                                    (lapack_int)n);
    if (info > 0)
        ST_ERROR(err, ST_ESING, "vehicle dynamic stiffness singular at %.6g Hz "
                 "(an undamped natural frequency of the train)", f_hz);
    if (info < 0)
        ST_ERROR(err, ST_EINVAL, "vehicle receptance: LAPACKE_zgbsv argument "
                 "%d invalid (a bug)", (int)-info);
    for (size_t j = 0; j < v->n_w; j++)
        for (size_t i = 0; i < v->n_w; i++) {
            double complex a = v->x[v->wdof[i] + j * n];
            if (!isfinite(creal(a)) || !isfinite(cimag(a)))
                ST_ERROR(err, ST_ENAN, "vehicle receptance not finite at "
                         "%.6g Hz", f_hz);
            A[i + j * v->n_w] = a;
        }
    return ST_OK;
}
