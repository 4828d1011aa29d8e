/* src/vehicle/vehicle_memo.c — the wheel receptance A_W by frequency,
 * kept across the designs of a study (vehicle_impl.h).
 *
 * A_W depends on the vehicle and the frequency only, yet a stationary
 * design recomputed it at each of its frequencies: one banded zgbsv of the
 * train's 20 DOFs with 8 right-hand sides, 78 k instructions a frequency
 * on the reference case (7.6 % of a design).  The memo knows its vehicle
 * by the matrices themselves (K, C, M in band storage, the wheel DOFs):
 * a design that changes the vehicle empties it, so an entry is always
 * what st_vehicle_receptance gives for the vehicle asking. */
#include <stdlib.h>
#include <string.h>

#include "vehicle_impl.h"

/* The most a memo may hold (A_W of every frequency): 8 wheels on the
 * 1 Hz grid take 2 MB; a 17-car train (68 wheels) 148 MB, not kept. */
#define VEHICLE_MEMO_MAX_BYTES (64u << 20)

struct st_vehicle_memo {
    double *f;            /* ascending frequencies (Hz) */
    size_t nf, filled;
    unsigned char *have;  /* nf: entry i computed */
    double complex *a;    /* nf × n_w², A_W at f[i] */
    /* the vehicle of the entries: sizes and matrices */
    size_t n_w, n_dof;
    int bw, model;
    double *kb, *cb, *m;
    size_t *wdof;
};

st_vehicle_memo *st_vehicle_memo_alloc(const double *f, size_t nf)
{
    st_vehicle_memo *m = calloc(1, sizeof *m);
    if (!m)
        return NULL;
    m->nf = nf;
    m->f = malloc((nf ? nf : 1) * sizeof *m->f);
    m->have = calloc(nf ? nf : 1, 1);
    if (!m->f || !m->have) {
        st_vehicle_memo_free(m);
        return NULL;
    }
    if (nf)
        memcpy(m->f, f, nf * sizeof *f);
    return m;
}

static void forget_vehicle(st_vehicle_memo *m)
{
    free(m->a), free(m->kb), free(m->cb), free(m->m), free(m->wdof);
    m->a = NULL, m->kb = m->cb = m->m = NULL, m->wdof = NULL;
    m->n_w = m->n_dof = 0;
    m->filled = 0;
    memset(m->have, 0, m->nf ? m->nf : 1);
}

void st_vehicle_memo_free(st_vehicle_memo *m)
{
    if (!m)
        return;
    forget_vehicle(m);
    free(m->f);
    free(m->have);
    free(m);
}

size_t st_vehicle_memo_filled(const st_vehicle_memo *m)
{
    return m ? m->filled : 0;
}

static size_t band_len(const st_vehicle *v)
{
    return (size_t)(2 * v->bw + 1) * v->n_dof;
}

static int same_vehicle(const st_vehicle_memo *m, const st_vehicle *v)
{
    return m->a && m->n_w == v->n_w && m->n_dof == v->n_dof &&
           m->bw == v->bw && m->model == v->model &&
           memcmp(m->kb, v->kb, band_len(v) * sizeof *v->kb) == 0 &&
           memcmp(m->cb, v->cb, band_len(v) * sizeof *v->cb) == 0 &&
           memcmp(m->m, v->m, v->n_dof * sizeof *v->m) == 0 &&
           memcmp(m->wdof, v->wdof, v->n_w * sizeof *v->wdof) == 0;
}

/* Binds m to v (emptied); 0 if it cannot hold v's entries. */
static int bind_vehicle(st_vehicle_memo *m, const st_vehicle *v)
{
    forget_vehicle(m);
    size_t nb = band_len(v), nn = v->n_w * v->n_w;
    if (m->nf == 0 || nn > VEHICLE_MEMO_MAX_BYTES / sizeof *m->a / m->nf)
        return 0;
    m->a = malloc(m->nf * nn * sizeof *m->a);
    m->kb = malloc(nb * sizeof *m->kb);
    m->cb = malloc(nb * sizeof *m->cb);
    m->m = malloc(v->n_dof * sizeof *m->m);
    m->wdof = malloc(v->n_w * sizeof *m->wdof);
    if (!m->a || !m->kb || !m->cb || !m->m || !m->wdof) {
        forget_vehicle(m);
        return 0;
    }
    memcpy(m->kb, v->kb, nb * sizeof *m->kb);
    memcpy(m->cb, v->cb, nb * sizeof *m->cb);
    memcpy(m->m, v->m, v->n_dof * sizeof *m->m);
    memcpy(m->wdof, v->wdof, v->n_w * sizeof *m->wdof);
    m->n_w = v->n_w;
    m->n_dof = v->n_dof;
    m->bw = v->bw;
    m->model = v->model;
    return 1;
}

/* Index of f_hz in the memo's grid, or nf. */
static size_t grid_index(const st_vehicle_memo *m, double f_hz)
{
    size_t lo = 0, hi = m->nf;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (m->f[mid] < f_hz)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo < m->nf && m->f[lo] == f_hz ? lo : m->nf;
}

int st_vehicle_receptance_memo(st_vehicle *v, st_vehicle_memo *m, double f_hz,
                               double complex *A, st_error *err)
{
    size_t i = m ? grid_index(m, f_hz) : 0;
    if (!m || i == m->nf || (!same_vehicle(m, v) && !bind_vehicle(m, v)))
        return st_vehicle_receptance(v, f_hz, A, err);
    size_t nn = v->n_w * v->n_w;
    double complex *e = m->a + i * nn;
    if (!m->have[i]) {
        int rc = st_vehicle_receptance(v, f_hz, e, err);
        if (rc != ST_OK)
            return rc;
        m->have[i] = 1;
        m->filled++;
    }
    memcpy(A, e, nn * sizeof *A);
    return ST_OK;
}
