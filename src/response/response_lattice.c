/* src/response/response_lattice.c — the energy spectral density of the
 * response at fixed points of the track as the train passes (docs/RESPONSE.md).
 *
 * A force e^{iΩt} riding at X_j + vt is, at frequency ω, the travelling
 * load (1/v) e^{−iκ(x − X_j)}, κ = (ω − Ω)/v (doppler.c's convention), and
 * its response the Floquet wave U(x; κ, ω) = e^{−iκx} p(x; κ, ω).  One
 * roughness component Ω_k of unit amplitude makes the wheels' forces
 * F_{n,j} at Ω_k + n ω_L, so a fixed point x sees
 *     û_k(ω) = (1/v) Σ_{n,j} F_{n,j} e^{iκ_n X_j} U(x; κ_n, ω),
 *     κ_n = (ω − Ω_k)/v − 2πn/L_u,
 * a transient (each wheel comes and goes) whose energy ∫|u|² dt is
 * ∫_0^∞ E df with, for a random roughness of one-sided PSD S_r,
 *     E(f) = Σ_k S_r(Ω_k) δ (|û_k(f)|² + |û_k(−f)|²).
 * On the grid ω_i = (i + ½)δ every κ_n is a lattice column q dk,
 * dk = 2πδ/v: q = i − k − n M (M = f_L/δ rows per harmonic), and the
 * mirrored ω = −ω_i, where U(x; −κ, −ω) = conj U(x; κ, ω), is column
 * −(i + k + 1 + n M).  So every output bin is one batch of travelling-
 * wave solves (st_wave_load_periodic) at the rail points and at the
 * fasteners of the slab points' unit (st_track_bed_point_map).  Σ_k is a
 * trapezoidal κ integral, exact but for the images of the field a ring of
 * v/δ away; a ring shorter than RING_MIN units is refined as in doppler.c
 * (rows on δ/r, each output bin the mean of its r rows). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "first_error.h"
#include "st_impl.h"
#include "../track/bed_point_map.h"
#include "../track/track_impl.h"

/* The ring's least length: 12 units and 78 m, as the Doppler correction's
 * (doppler.c: the slowest wave of the reference track decays by ≥ 55 dB
 * over 12 units; the waves decay per metre, so short units need more). */
#define RING_MIN 12
#define RING_MIN_M 78.0
/* parametric sub-frequencies per 1/(passage duration) */
#define PAR_SUB_PER_SPAN 8.0

typedef struct {
    st_rec_ws *ws;
    st_point *pts;             /* rail points, then fasteners */
    double complex *p, *scr;   /* wave-load output (np × nk), scratch */
    double complex *U;         /* n_at × nk: the field at each point */
    double complex *G;         /* n_at × R N_f: slab point map (R ≤ 2
                                * rails; st_track_bed_point_map refuses
                                * more than 128 nodes before writing) */
    double complex *acc;       /* n_at: û_k at one point set */
    double *par;               /* n_at: the bin's parametric ESD */
} lat_ws;

static void lat_free(lat_ws *w)
{
    st_rec_ws_free(w->ws);
    free(w->pts), free(w->p), free(w->scr), free(w->U), free(w->G);
    free(w->acc), free(w->par);
}

static int lat_alloc(const st_track *t, size_t np, size_t nk, size_t n_at,
                     lat_ws *w, st_error *err)
{
    memset(w, 0, sizeof *w);
    w->ws = st_rec_ws_alloc(t, np);
    w->pts = malloc(np * sizeof *w->pts);
    w->p = malloc(np * nk * sizeof *w->p);
    w->scr = malloc(st_wave_load_scratch(t, np, nk) * sizeof *w->scr);
    w->U = malloc(n_at * nk * sizeof *w->U);
    size_t nodes = 2 * (size_t)st_track_case(t)->slab.fasteners;
    w->G = malloc(n_at * nodes * sizeof *w->G);
    w->acc = malloc(n_at * sizeof *w->acc);
    w->par = malloc(n_at * sizeof *w->par);
    if (!w->ws || !w->pts || !w->p || !w->scr || !w->U || !w->G || !w->acc ||
        !w->par)
        ST_ERROR(err, ST_ENOMEM, "fixed-point response: out of memory");
    return ST_OK;
}

/* The field U(x_k; κ_q, f) at every point for κ_q = k0 + q dk, q < nk
 * (U[k + q n_at]). */
static int row_field(const st_track *t, const st_response_lattice *in,
                     double f, double k0, double dk, size_t nk,
                     size_t n_rail, lat_ws *w, st_error *err)
{
    const st_case *c = st_track_case(t);
    size_t n_at = in->n_at;
    size_t nf = (size_t)c->slab.fasteners, R = 0, np = n_rail;
    size_t n_slab = n_at - n_rail;
    if (n_slab) {
        /* the rail lines of the fasteners: R from the bed map */
        int nmap = 0;
        int rc = st_track_bed_point_map(t, f, w->ws, in->slab_shape, n_at,
                                        n_at, w->G, &nmap, err);
        if (rc != ST_OK)
            return rc;
        R = (size_t)nmap / nf;
        for (size_t r = 0; r < R; r++)
            for (size_t j = 0; j < nf; j++)
                w->pts[n_rail + r * nf + j] =
                    (st_point){st_case_fastener_x(c, (int)j), (int)r};
        np += R * nf;
    }
    int rc = st_wave_load_periodic(t, f, k0, dk, nk, w->pts, np, w->ws,
                                   w->p, w->scr, err);
    if (rc != ST_OK)
        return rc;
    for (size_t q = 0; q < nk; q++) {
        double kap = k0 + (double)q * dk;
        const double complex *pq = w->p + q * np;
        double complex *Uq = w->U + q * n_at;
        size_t kr = 0;
        for (size_t k = 0; k < n_at; k++) {
            if (in->at[k].kind == ST_AT_RAIL) {
                Uq[k] = cexp(-I * kap * w->pts[kr].x) * pq[kr];
                kr++;
                continue;
            }
            double complex s = 0.0;
            for (size_t z = 0; z < R * nf; z++) {
                double x = w->pts[n_rail + z].x;
                s += w->G[k + z * n_at] * cexp(-I * kap * x) * pq[n_rail + z];
            }
            Uq[k] = s;
        }
    }
    return ST_OK;
}

/* Σ_k S_r δ |û_k|² at fine row i (mirror: at −ω_i), added to e[n_at];
 * with a synthesis also ½ Σ_k c_k û_k(ω_i) (mirror: ½ conj(c_k û_k(−ω_i)))
 * added to x[n_at]. */
static void row_sum(const st_response_lattice *in, const double complex *ex,
                    long i, long r, long off, long M, int Q, int mirror,
                    lat_ws *w, double *e, double complex *x)
{
    size_t nw = in->n_wheels, n_at = in->n_at, S = nw * (size_t)(2 * in->harmonics + 1);
    int N = in->harmonics;
    long span = Q + (long)N * M;
    long kmin = mirror ? 0 : i - span, kmax = mirror ? span - i - 1 : i + span;
    double scale = in->delta / (in->speed * in->speed);
    for (long ko = 0; ko < (long)in->n_comp; ko++) {
        long k = r * ko + off;
        if (k < kmin || k > kmax || in->sr[ko] == 0.0)
            continue;
        memset(w->acc, 0, n_at * sizeof *w->acc);
        int any = 0;
        for (int h = -N; h <= N; h++) {
            long q = mirror ? i + k + 1 + h * M : i - k - h * M;
            if (q < -Q || q > Q)
                continue;
            const double complex *F = in->force + (size_t)ko * S + (size_t)(h + N) * nw;
            const double complex *ej = ex + (size_t)(q + Q) * nw;
            double complex cf = 0.0;
            for (size_t j = 0; j < nw; j++)
                cf += F[j] * (mirror ? conj(ej[j]) : ej[j]);
            const double complex *U = w->U + (size_t)(q + Q) * n_at;
            for (size_t a = 0; a < n_at; a++)
                w->acc[a] += cf * (mirror ? conj(U[a]) : U[a]);
            any = 1;
        }
        if (!any)
            continue;
        for (size_t a = 0; a < n_at; a++)
            e[a] += in->sr[ko] * scale * creal(w->acc[a] * conj(w->acc[a]));
        if (!x)
            continue;
        double complex c = 0.5 * in->amp[ko] / in->speed;
        for (size_t a = 0; a < n_at; a++)
            x[a] += mirror ? conj(c * w->acc[a]) : c * w->acc[a];
    }
}

/* The parametric excitation at fine row i: the deterministic forces
 * P_{n,j} e^{i n ω_L t} (P_0 the static load at n = 0) have, at a fixed
 * point, the transient û = (1/v) Σ_{n,j} P_{n,j} e^{iκ_n X_j} U(x; κ_n, ω),
 * κ_n = (ω − nω_L)/v = (i + ½ − nM) dk (half a lattice step off the
 * roughness columns: a batch of its own, spaced M dk), and a real signal's
 * one-sided ESD 2|û|².  U must hold the 2N + 1 columns n = N, N − 1, …. */
static void row_parametric(const st_response_lattice *in, double f,
                           lat_ws *w)
{
    int N = in->harmonics;
    size_t nw = in->n_wheels, n_at = in->n_at;
    double fL = (double)in->ring * in->delta;
    memset(w->acc, 0, n_at * sizeof *w->acc);
    for (int q = 0; q <= 2 * N; q++) {
        int n = N - q;
        double kap = 2.0 * M_PI * (f - n * fL) / in->speed;
        if (fabs(kap) > in->kappa_max)
            continue;
        double complex cf = 0.0;
        for (size_t j = 0; j < nw; j++)
            cf += in->par[(size_t)(n + N) * nw + j] * cexp(I * kap * in->wheel_x[j]);
        const double complex *U = w->U + (size_t)q * n_at;
        for (size_t a = 0; a < n_at; a++)
            w->acc[a] += cf * U[a];
    }
}

/* The batch of the parametric wavenumbers κ_n = (ω − nω_L)/v, n = N..−N,
 * at f, and their field summed into w->acc (v û_par). */
static int parametric_at(const st_track *t, const st_response_lattice *in,
                         double f, size_t n_rail, lat_ws *w, st_error *err)
{
    double fL = (double)in->ring * in->delta;
    int rc = row_field(t, in, f, 2.0 * M_PI * (f - in->harmonics * fL) / in->speed,
                       2.0 * M_PI * fL / in->speed,
                       (size_t)(2 * in->harmonics + 1), n_rail, w, err);
    if (rc == ST_OK)
        row_parametric(in, f, w);
    return rc;
}

/* Refinement r (odd) and the field's least ring in metres. */
static long refinement(const st_track *t, const st_response_lattice *in)
{
    double L = st_case_period(st_track_case(t));
    double ring_m = RING_MIN_M;
    if (in->amp) /* the record holds the train, the points and the decay */
        ring_m = fmax(RING_MIN_M, RING_MIN * L) + fmax(in->span_m, 0.0);
    long r = 1;
    while (r * in->ring < RING_MIN || (double)(r * in->ring) * L < ring_m)
        r += 2; /* odd: the (k + ½) grid stays on the finer one */
    return r;
}

long st_response_rows(const st_track *t, const st_response_lattice *in)
{
    return in->ring >= 1 ? refinement(t, in) : 1;
}

int st_response_esd(const st_track *t, const st_response_lattice *in,
                    double *esd, st_error *err)
{
    const st_case *c = st_track_case(t);
    if (in->n_wheels == 0 || !(in->speed > 0.0) ||
        !(in->kappa_max > 0.0) || !(in->delta > 0.0) || in->ring < 1 ||
        in->harmonics < 0 || in->n_at == 0)
        ST_ERROR(err, ST_EINVAL, "fixed-point response: need a wheel, "
                 "speed > 0, kappa_max > 0, delta > 0, ring >= 1, N >= 0 and "
                 "a point");
    size_t n_rail = 0;
    for (size_t k = 0; k < in->n_at; k++)
        n_rail += in->at[k].kind == ST_AT_RAIL;
    if (n_rail < in->n_at && (!st_track_bed(t) || !in->slab_shape))
        ST_ERROR(err, ST_EINVAL, "fixed-point response: a slab point needs "
                 "a track bed and its shapes there");
    if (in->amp && !in->spec)
        ST_ERROR(err, ST_EINVAL, "fixed-point response: a synthesis needs "
                 "its output");
    double L = st_case_period(c);
    long r = refinement(t, in);
    long off = (r - 1) / 2, M = in->ring * r;
    double dd = in->delta / (double)r, dk = 2.0 * M_PI * dd / in->speed;
    int Q = (int)floor(in->kappa_max / dk);
    if (Q < 1)
        Q = 1;
    size_t nk = (size_t)(2 * Q + 1), nw = in->n_wheels;
    size_t np = n_rail + 2 * (size_t)c->slab.fasteners;
    double flim = fmax(c->solver.fmax, 2500.0);
    if (((double)(in->i0 + in->n_out)) * in->delta > flim)
        ST_ERROR(err, ST_EINVAL, "fixed-point response: %g Hz is above the "
                 "band the track was built for",
                 (double)(in->i0 + in->n_out) * in->delta);
    double complex *ex = malloc(nk * nw * sizeof *ex);
    if (!ex)
        ST_ERROR(err, ST_ENOMEM, "fixed-point response: out of memory");
    for (int q = -Q; q <= Q; q++)
        for (size_t j = 0; j < nw; j++)
            ex[(size_t)(q + Q) * nw + j] = cexp(I * q * dk * in->wheel_x[j]);
    memset(esd, 0, in->n_out * in->n_at * sizeof *esd);
    /* The parametric ESD is a deterministic transient's: it varies on the
     * scale of 1/(its duration), v/(train length + 2 L_u) (the axles'
     * interference), far finer than a smooth roughness ESD; each bin takes
     * the mean over n_sub frequencies, ≤ v/(8 (span + 2 L_u)) apart.  It
     * reaches up to N f_L + v κ_max/2π only (|κ_n| ≤ κ_max). */
    double fL = (double)in->ring * in->delta, xlo = in->wheel_x[0], xhi = xlo;
    for (size_t j = 1; j < nw; j++)
        xlo = fmin(xlo, in->wheel_x[j]), xhi = fmax(xhi, in->wheel_x[j]);
    double step = in->speed / (PAR_SUB_PER_SPAN * (xhi - xlo + 2.0 * L));
    long n_sub = (long)ceil(in->delta / step - 1e-9);
    if (n_sub < 1)
        n_sub = 1;
    double par_reach = in->harmonics * fL + in->speed * in->kappa_max / (2.0 * M_PI);
    st_first_error fail;
    st_first_error_init(&fail);
#pragma omp parallel
    {
        lat_ws w;
        st_error e;
        int rc = lat_alloc(t, np, nk > (size_t)(2 * in->harmonics + 1) ? nk : (size_t)(2 * in->harmonics + 1), in->n_at, &w, &e);
        if (rc != ST_OK)
            st_first_error_set(&fail, 0, &e);
        for (size_t k = 0, kr = 0; rc == ST_OK && k < in->n_at; k++)
            if (in->at[k].kind == ST_AT_RAIL)
                w.pts[kr++] = (st_point){in->at[k].x, ST_RAIL_LEFT};
        /* each output bin is written by the thread of its first row only:
         * rows of one bin run on one thread, in order */
#pragma omp for schedule(dynamic, 1)
        for (size_t io = 0; io < in->n_out; io++) {
            if (rc != ST_OK || st_first_error_skip(&fail, io))
                continue;
            double *eo = esd + io * in->n_at;
            for (long s = 0; s < r; s++) {
                long i = (long)(in->i0 + io) * r + s;
                double f = ((double)i + 0.5) * dd;
                double complex *x = in->amp ? in->spec + (size_t)i * in->n_at : NULL;
                if (x)
                    memset(x, 0, in->n_at * sizeof *x);
                if (row_field(t, in, f, -Q * dk, dk, nk, n_rail, &w, &e) != ST_OK) {
                    st_first_error_set(&fail, io, &e);
                    break;
                }
                row_sum(in, ex, i, r, off, M, Q, 0, &w, eo, x);
                row_sum(in, ex, i, r, off, M, Q, 1, &w, eo, x);
                if (!x || !in->par || f > par_reach)
                    continue;
                /* the synthesis: the static loads' transient at the row */
                if (parametric_at(t, in, f, n_rail, &w, &e) != ST_OK) {
                    st_first_error_set(&fail, io, &e);
                    break;
                }
                for (size_t a = 0; a < in->n_at; a++)
                    x[a] += w.acc[a] / in->speed;
            }
            for (size_t a = 0; a < in->n_at; a++)
                eo[a] /= (double)r;
            double f_lo = (double)(in->i0 + io) * in->delta;
            if (!in->par || f_lo > par_reach || !(rc == ST_OK) ||
                st_first_error_skip(&fail, io))
                continue;
            /* the parametric ESD: the mean over n_sub frequencies of the bin */
            for (size_t a = 0; a < in->n_at; a++)
                w.par[a] = 0.0;
            for (long s = 0; s < n_sub; s++) {
                double f = f_lo + ((double)s + 0.5) * in->delta / (double)n_sub;
                if (parametric_at(t, in, f, n_rail, &w, &e) != ST_OK) {
                    st_first_error_set(&fail, io, &e);
                    break;
                }
                for (size_t a = 0; a < in->n_at; a++)
                    w.par[a] += 2.0 * creal(w.acc[a] * conj(w.acc[a])) /
                                (in->speed * in->speed);
            }
            for (size_t a = 0; a < in->n_at; a++)
                eo[a] += w.par[a] / (double)n_sub;
        }
        lat_free(&w);
    }
    free(ex);
    return st_first_error_raise(&fail, err);
}
