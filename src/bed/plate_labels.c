/* src/bed/plate_labels.c — sampling and naming of the plate modes.
 *
 * A Ritz mode is a coefficient vector; here it becomes what the rest of
 * slabtrack uses: w at the 2 N_f fastener nodes, w on a sampling grid for
 * plots, the peak |w| over a finer grid, and a label from the nodal
 * pattern (rule in docs/TRACK_BED.md):
 *   - the lowest mode of the three classes with a rigid-body mode (w even
 *     in x and y; odd in x; odd in y) is "bounce", "pitch", "roll";
 *   - nx = number of sign changes of w along the lines y = const of the
 *     peak grid, ny = the same along the lines x = const: in each
 *     direction the most frequent count over the lines that carry at
 *     least LINE_AMPLITUDE × peak (ties: the smaller count), so that edge
 *     effects near the free edges and corners do not decide alone;
 *   - ny = 0: "bending-<nx>" (nx nodal lines across the length, symmetric
 *     in y), ny = 1: "torsion-<nx>" (antisymmetric in y: the centre line
 *     is nodal), nx = 0: "transverse-<ny>", otherwise "mixed-<nx>-<ny>".
 * Values below NODAL_TOL × peak count as zero, so a mode that only grazes
 * zero adds no nodal line. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include <cblas.h>
#include <gsl/gsl_errno.h>

#include "bed_impl.h"

#define GRID_NX 29       /* sampling grid points along x, edges included */
#define GRID_NY 9        /* ... and across, y */
#define PEAK_REFINE 4    /* the peak grid is this many times denser */
#define NODAL_TOL 1e-3   /* |w| < NODAL_TOL × peak counts as zero */
#define LINE_AMPLITUDE 0.1 /* lines weaker than this × peak do not vote */
#define MAX_COUNT 64     /* nodal counts above this are clipped */

/* P[k + i q] = P_k(2 t_i / len − shift), k = 0..p. */
static int legendre_table(int p, const double *t, size_t nt, double len,
                          double shift, double *P, st_error *err)
{
    size_t q = (size_t)(p + 1);
    for (size_t i = 0; i < nt; i++) {
        double xi = fmin(fmax(2.0 * t[i] / len - shift, -1.0), 1.0);
        int status = st_plate_legendre(p, xi, P + i * q);
        if (status != GSL_SUCCESS)
            ST_ERROR(err, ST_ENAN, "plate: Legendre values at %g (%s)", xi,
                     gsl_strerror(status));
    }
    return ST_OK;
}

/* Tensor grid of w: out[ix + iy nx] for the w coefficients c (q × q,
 * index m q + n); T is scratch of q × ny.  T = Cᵀ P_y, out = P_xᵀ T by
 * dgemm (callgrind, the reference slab's 99 modes on its three point sets:
 * 81 M instructions as loops, 14 M as dgemm; the same sums in another
 * order). */
static void grid_w(size_t q, const double *Px, size_t nx, const double *Py,
                   size_t ny, const double *c, double *T, double *out)
{
    int iq = (int)q, ix = (int)nx, iy = (int)ny;
    cblas_dgemm(CblasColMajor, CblasTrans, CblasNoTrans, iq, iy, iq, 1.0, c,
                iq, Py, iq, 0.0, T, iq);
    cblas_dgemm(CblasColMajor, CblasTrans, CblasNoTrans, ix, iy, iq, 1.0, Px,
                iq, T, iq, 0.0, out, ix);
}

static int sign_changes(const double *v, size_t n, size_t stride, double tol)
{
    int count = 0, last = 0;
    for (size_t i = 0; i < n; i++) {
        double x = v[i * stride];
        int s = x > tol ? 1 : (x < -tol ? -1 : 0);
        if (s && last && s != last)
            count++;
        if (s)
            last = s;
    }
    return count;
}

/* The most frequent nodal count over n lines of np points each: line k
 * starts at v + k dk, its points are stride apart. */
static int line_vote(const double *v, size_t n, size_t dk, size_t np,
                     size_t stride, double peak)
{
    int votes[MAX_COUNT + 1] = {0}, best = 0;
    for (size_t k = 0; k < n; k++) {
        const double *line = v + k * dk;
        double amp = 0.0;
        for (size_t i = 0; i < np; i++)
            amp = fmax(amp, fabs(line[i * stride]));
        if (amp < LINE_AMPLITUDE * peak)
            continue;
        int c = sign_changes(line, np, stride, NODAL_TOL * peak);
        votes[c < MAX_COUNT ? c : MAX_COUNT]++;
    }
    for (int c = 1; c <= MAX_COUNT; c++)
        if (votes[c] > votes[best])
            best = c;
    return best;
}

static void name_mode(int nx, int ny, char label[32])
{
    if (ny == 0)
        snprintf(label, 32, "bending-%d", nx);
    else if (ny == 1)
        snprintf(label, 32, "torsion-%d", nx);
    else if (nx == 0)
        snprintf(label, 32, "transverse-%d", ny);
    else
        snprintf(label, 32, "mixed-%d-%d", nx, ny);
}

static void linspace(double a, double b, size_t n, double *t)
{
    for (size_t i = 0; i < n; i++)
        t[i] = n > 1 ? a + (b - a) * (double)i / (double)(n - 1) : a;
}

/* Point sets: fastener nodes, plot grid, peak (and label) grid. */
enum { S_NODE, S_GRID, S_PEAK, S_COUNT };

typedef struct {
    size_t nx, ny;
    double *x, *y, *Px, *Py;
} point_set;

static int make_set(const st_plate_ritz *r, point_set *s, st_error *err)
{
    size_t q = (size_t)(r->p + 1);
    s->Px = malloc(s->nx * q * sizeof *s->Px);
    s->Py = malloc(s->ny * q * sizeof *s->Py);
    if (!s->Px || !s->Py)
        ST_ERROR(err, ST_ENOMEM, "plate: out of memory (sampling)");
    int rc = legendre_table(r->p, s->x, s->nx, r->length, 1.0, s->Px, err);
    if (!rc)
        rc = legendre_table(r->p, s->y, s->ny, r->width, 0.0, s->Py, err);
    return rc;
}

static int sets_alloc(const st_case *c, const st_plate_ritz *r,
                      point_set *S, st_error *err)
{
    size_t nf = (size_t)c->slab.fasteners;
    double L = r->length, W = r->width;
    size_t nx[S_COUNT] = {nf, GRID_NX, PEAK_REFINE * (GRID_NX - 1) + 1};
    size_t ny[S_COUNT] = {2, GRID_NY, PEAK_REFINE * (GRID_NY - 1) + 1};
    for (int k = 0; k < S_COUNT; k++) {
        S[k].nx = nx[k];
        S[k].ny = ny[k];
        S[k].x = malloc(nx[k] * sizeof *S[k].x);
        S[k].y = malloc(ny[k] * sizeof *S[k].y);
        if (!S[k].x || !S[k].y)
            ST_ERROR(err, ST_ENOMEM, "plate: out of memory (sampling)");
    }
    for (size_t j = 0; j < nf; j++)
        S[S_NODE].x[j] = st_case_fastener_x(c, (int)j);
    S[S_NODE].y[0] = 0.5 * c->rail.centre_distance;  /* left rail */
    S[S_NODE].y[1] = -0.5 * c->rail.centre_distance; /* right rail */
    for (int k = S_GRID; k <= S_PEAK; k++) {
        linspace(0.0, L, S[k].nx, S[k].x);
        linspace(-0.5 * W, 0.5 * W, S[k].ny, S[k].y);
    }
    for (int k = 0; k < S_COUNT; k++) {
        int rc = make_set(r, &S[k], err);
        if (rc)
            return rc;
    }
    return ST_OK;
}

static void sets_free(point_set *S)
{
    for (int k = 0; k < S_COUNT; k++) {
        free(S[k].x);
        free(S[k].y);
        free(S[k].Px);
        free(S[k].Py);
    }
}

static int check_nodes(const st_case *c, const st_plate_ritz *r,
                       st_error *err)
{
    int nf = c->slab.fasteners;
    double x0 = st_case_fastener_x(c, 0), x1 = st_case_fastener_x(c, nf - 1);
    if (x0 < 0.0 || x1 > r->length)
        ST_ERROR(err, ST_EINVAL, "plate: fasteners at %g..%g m outside the "
                 "slab (0..%g m)", x0, x1, r->length);
    if (!(c->rail.centre_distance >= 0.0) ||
        c->rail.centre_distance > r->width)
        ST_ERROR(err, ST_EINVAL, "plate: rail centre distance %g m wider "
                 "than the slab (%g m)", c->rail.centre_distance, r->width);
    return ST_OK;
}

int st_plate_sample(const st_case *c, const st_plate_ritz *r,
                    st_bed_modes *m, st_error *err)
{
    int rc = check_nodes(c, r, err);
    if (rc)
        return rc;
    point_set S[S_COUNT] = {{0}};
    size_t q = (size_t)(r->p + 1), nm = r->n_modes, ng = GRID_NX * GRID_NY;
    size_t px = PEAK_REFINE * (GRID_NX - 1) + 1;
    size_t py = PEAK_REFINE * (GRID_NY - 1) + 1, npk = px * py;
    double *T = malloc(q * py * sizeof *T), *v = malloc(npk * sizeof *v);
    m->n_grid = ng;
    m->grid_xy = malloc(2 * ng * sizeof *m->grid_xy);
    m->grid_shape = malloc(ng * (nm ? nm : 1) * sizeof *m->grid_shape);
    if (!T || !v || !m->grid_xy || !m->grid_shape) {
        rc = ST_ERROR_SET(err, ST_ENOMEM, "plate: out of memory (grid)");
        goto done;
    }
    if ((rc = sets_alloc(c, r, S, err)))
        goto done;
    for (size_t iy = 0; iy < GRID_NY; iy++)
        for (size_t ix = 0; ix < GRID_NX; ix++) {
            m->grid_xy[2 * (ix + iy * GRID_NX)] = S[S_GRID].x[ix];
            m->grid_xy[2 * (ix + iy * GRID_NX) + 1] = S[S_GRID].y[iy];
        }
    int seen[4] = {0, 0, 0, 0};
    static const char *const rigid[3] = {"bounce", "pitch", "roll"};
    for (size_t i = 0; i < nm; i++) {
        const double *cw = r->coef + i * r->n; /* w unknowns come first */
        const point_set *s;
#define EVAL(k, dst) (s = &S[k], grid_w(q, s->Px, s->nx, s->Py, s->ny, cw, T, dst))
        EVAL(S_NODE, m->shape + i * m->n_nodes);
        EVAL(S_GRID, m->grid_shape + i * ng);
        EVAL(S_PEAK, v);
        double peak = 0.0;
        for (size_t k = 0; k < npk; k++)
            peak = fmax(peak, fabs(v[k]));
        m->peak[i] = peak;
        int cls = r->sym[i];
        if (cls < 3 && !seen[cls]) {
            snprintf(m->label[i], sizeof m->label[i], "%s", rigid[cls]);
        } else {
            /* v[ix + iy px]: lines y = const are contiguous. */
            int nx = line_vote(v, py, px, px, 1, peak);
            int ny = line_vote(v, px, 1, py, px, peak);
            name_mode(nx, ny, m->label[i]);
        }
        seen[cls] = 1;
#undef EVAL
    }
done:
    sets_free(S);
    free(T);
    free(v);
    return rc;
}
