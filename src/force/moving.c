/* src/force/moving.c — the moving formulation (MODEL.md §6): the
 * wheels travel at v over the periodic track, so the receptance matrix
 * between the contact points is periodic in time with the slab-passing
 * frequency f_L = v/L_u:
 *     A_R(t; ω) = Σ_m a_m(ω) e^{i m ω_L t},
 * a_m the Fourier coefficients over the common shift ξ = vt of the
 * stationary receptances α(X_j + ξ, X_k + ξ; ω) (FFTW over n_xi positions;
 * the fastener-passing family v/d is the harmonic L_u/d of ω_L).  A force
 * component at Ω then drives the rail at Ω + mω_L and the contact forces
 * at the harmonics Ω_n = Ω + nω_L, n = −N..N, solve the truncated Hill
 * system
 *     (A_W(Ω_n) + A_C) F_n + Σ_n' a_{n−n'}(Ω_n') F_n' = r e δ_n0.
 * The receptance is taken at the frequency of the force that drives it
 * (quasi-stationary: no Doppler shift of the track's waves; see
 * docs/MOVING.md for the speed range this holds in).
 *
 * Frequencies live on the grid (k + ½) δ, δ = f_L / m_sub, so that every
 * Ω_n is a grid point and none is zero; negative ones follow from
 * α(−ω) = conj α(ω), hence a_m(−ω) = conj a_{−m}(ω). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <complex.h>
#include <float.h>

#include <cblas.h>
#include <fftw3.h>
#include <lapacke.h>

#include "first_error.h"
#include "force_impl.h"
#include "hill.h"
#include "../track/track_impl.h"

struct st_moving {
    size_t nw;
    int N, m_sub, n_xi;
    double fL, delta, speed, kc;
    size_t nk;            /* Ω_k = (k + ½) δ, k < nk */
    size_t ni;            /* coefficient frequencies (i + ½) δ, i < ni */
    double complex *coef; /* ni × (4N+1) × nw², a_m at +(i+½)δ */
    double complex *aw;   /* ni × nw², A_W at +(i+½)δ */
    double complex *F;    /* nk × (2N+1) × nw */
    double *s;            /* wheel offsets behind the leading wheel */
    /* the receptance between wheels i, j depends on x_lo = min(x_i, x_j)
     * and the separation |x_i − x_j| only (reciprocity), so the sweep
     * samples one force and the nu distinct separations per position */
    size_t nu;            /* distinct separations ≥ 0 */
    double *sep;          /* nu of them */
    int *pair;            /* nw²: separation of pair (i, j) */
    double complex *ph;   /* (4N+1) × nw²: e^{i2πm(x_lo − η0)/L} */
    double eta0;          /* the sample grid η0 + qL/n_xi */
    int reference;        /* opts.reference: square groups of every pair */
    double *x0;           /* the wheels at t = 0 */
    /* a band-limited solve (opts.fmin > 0; NULL: everything): the Ω_k
     * solved and the coefficient frequencies they use */
    unsigned char *need_k, *need_i;
    double kmax_need;     /* the κ_max the Ω_k of the bed power were
                           * chosen for (opts.power), 0 without */
    long ring_min;        /* the Doppler correction's least ring, in units
                           * (MOVING_RING_DB) */
    st_hill_stats hill;   /* how the Hill systems were solved */
    size_t hill_period;   /* the fastener family's harmonic L_u/d (0: the
                           * units are no whole number of spans) */
};

static size_t nm(const st_moving *m) { return (size_t)(4 * m->N + 1); }

/* a_m (nw × nw) at the signed grid index i (frequency (i + ½) δ). */
static void coef_at(const st_moving *m, long i, int mm, double complex *out)
{
    size_t n2 = m->nw * m->nw;
    if (i >= 0) {
        memcpy(out, m->coef + ((size_t)i * nm(m) + (size_t)(mm + 2 * m->N)) * n2,
               n2 * sizeof *out);
    } else {
        const double complex *src =
            m->coef + ((size_t)(-i - 1) * nm(m) + (size_t)(-mm + 2 * m->N)) * n2;
        for (size_t q = 0; q < n2; q++)
            out[q] = conj(src[q]);
    }
}

static void aw_at(const st_moving *m, long i, double complex *out)
{
    size_t n2 = m->nw * m->nw;
    const double complex *src = m->aw + (size_t)(i >= 0 ? i : -i - 1) * n2;
    for (size_t q = 0; q < n2; q++)
        out[q] = i >= 0 ? src[q] : conj(src[q]);
}

/* The wheels' separations: m->sep, m->pair and the phases m->ph of the
 * shift from the sample grid η0 + qL/n_xi to each pair's lower wheel:
 *     a^{ij}_m = e^{i2πm(x_lo − η0)/L} ĝ_m(|x_i − x_j|),
 * ĝ_m the coefficients of g(η, s) = α(η + s, η) sampled on the grid (a
 * shift of the samples, so the two differ by the aliasing of both). */
static int separations(st_moving *m, const double *x0, double L,
                       st_error *err)
{
    size_t nw = m->nw, n2 = nw * nw, nmm = nm(m);
    m->sep = malloc(n2 * sizeof *m->sep);
    m->pair = malloc(n2 * sizeof *m->pair);
    m->ph = malloc(nmm * n2 * sizeof *m->ph);
    if (!m->sep || !m->pair || !m->ph)
        ST_ERROR(err, ST_ENOMEM, "moving formulation: out of memory");
    m->eta0 = x0[0];
    m->x0 = malloc(nw * sizeof *m->x0);
    if (!m->x0)
        ST_ERROR(err, ST_ENOMEM, "moving formulation: out of memory");
    memcpy(m->x0, x0, nw * sizeof *x0);
    m->nu = 0;
    for (size_t j = 0; j < nw; j++)
        for (size_t i = 0; i < nw; i++) {
            double sv = fabs(x0[i] - x0[j]), lo = fmin(x0[i], x0[j]);
            size_t u = 0;
            while (u < m->nu && fabs(m->sep[u] - sv) > 1e-9 * L)
                u++;
            if (u == m->nu)
                m->sep[m->nu++] = sv;
            m->pair[i + j * nw] = (int)u;
            for (int mm = -2 * m->N; mm <= 2 * m->N; mm++)
                m->ph[(size_t)(mm + 2 * m->N) * n2 + i + j * nw] =
                    cexp(I * 2.0 * M_PI * mm * (lo - m->eta0) / L);
        }
    return ST_OK;
}

/* The reference path (opts.reference): the receptance matrix between the
 * wheels x0[j] + Lq/n_xi as square groups, every pair sampled. */
static int coefficients_groups(const st_track *t, const st_moving *m,
                               double f_hz, st_rec_ws *ws, st_point *pts,
                               double complex *al, double complex *ft,
                               double complex *coef, st_error *err)
{
    size_t nw = m->nw, n2 = nw * nw, nx = (size_t)m->n_xi;
    double L = st_case_period(st_track_case(t));
    for (size_t q = 0; q < nx; q++)
        for (size_t j = 0; j < nw; j++)
            pts[q * nw + j] =
                (st_point){m->x0[j] + L * (double)q / (double)nx, ST_RAIL_LEFT};
    int rc = st_receptance_eval_groups(t, f_hz, ST_LOAD_SYMMETRIC, pts, nw, nx,
                                       ws, al, err);
    if (rc != ST_OK)
        return rc;
    fftw_complex *in = fftw_alloc_complex(nx), *out = fftw_alloc_complex(nx);
    fftw_plan p = NULL;
    if (in && out) {
        int n = (int)nx;
#pragma omp critical(st_fftw_planner)
        p = fftw_plan_dft_1d(n, in, out, FFTW_FORWARD, FFTW_ESTIMATE);
    }
    if (!p) {
        fftw_free(in), fftw_free(out);
        ST_ERROR(err, ST_ENOMEM, "moving formulation: out of memory");
    }
    for (size_t z = 0; z < n2; z++) {
        for (size_t q = 0; q < nx; q++)
            memcpy(&in[q], &al[q * n2 + z], sizeof in[q]);
        fftw_execute(p);
        for (int mm = -2 * m->N; mm <= 2 * m->N; mm++) {
            size_t row = (size_t)(((mm % m->n_xi) + m->n_xi) % m->n_xi);
            memcpy(&coef[(size_t)(mm + 2 * m->N) * n2 + z], &out[row],
                   sizeof out[row]);
            coef[(size_t)(mm + 2 * m->N) * n2 + z] /= (double)nx;
        }
    }
#pragma omp critical(st_fftw_planner)
    fftw_destroy_plan(p);
    fftw_free(in), fftw_free(out);
    (void)ft;
    return ST_OK;
}

/* Fourier coefficients over ξ of the receptance matrix between the wheels
 * at f_hz, into coef (nm × nw²), and the vehicle receptance into aw: one
 * fan (a force at η_q, responses at η_q + s_u) per position. */
static int coefficients(const st_track *t, const st_moving *m, double f_hz,
                        st_rec_ws *ws, st_vehicle *veh, st_point *pts,
                        double complex *al, double complex *ft,
                        const fftw_plan plan, double complex *coef,
                        double complex *aw, st_error *err)
{
    size_t n2 = m->nw * m->nw, nu = m->nu, nx = (size_t)m->n_xi;
    double L = st_case_period(st_track_case(t));
    if (m->reference) {
        int rc = coefficients_groups(t, m, f_hz, ws, pts, al, ft, coef, err);
        if (rc != ST_OK)
            return rc;
        return veh ? st_vehicle_receptance(veh, f_hz, aw, err) : ST_OK;
    }
    st_point *force = pts, *resp = pts + nx;
    for (size_t q = 0; q < nx; q++) {
        double eta = m->eta0 + L * (double)q / (double)nx;
        force[q] = (st_point){eta, ST_RAIL_LEFT};
        for (size_t u = 0; u < nu; u++)
            resp[q * nu + u] = (st_point){eta + m->sep[u], ST_RAIL_LEFT};
    }
    int rc = st_receptance_eval_fans(t, f_hz, ST_LOAD_SYMMETRIC, force, resp,
                                     nu, nx, ws, al, err);
    if (rc != ST_OK)
        return rc;
    fftw_execute_dft(plan, (fftw_complex *)al, (fftw_complex *)ft);
    for (int mm = -2 * m->N; mm <= 2 * m->N; mm++) {
        size_t row = (size_t)(((mm % m->n_xi) + m->n_xi) % m->n_xi);
        const double complex *g = ft + row * nu;
        const double complex *ph = m->ph + (size_t)(mm + 2 * m->N) * n2;
        double complex *dst = coef + (size_t)(mm + 2 * m->N) * n2;
        for (size_t q = 0; q < n2; q++)
            dst[q] = ph[q] * g[m->pair[q]] / (double)nx;
    }
    return veh ? st_vehicle_receptance(veh, f_hz, aw, err) : ST_OK;
}

/* The harmonic distance of the fastener family, L_u/d, when whole: the
 * Hill system's strongest coupling above a few hundred Hz (docs/MOVING.md,
 * "Session 9"); 0 otherwise. */
static size_t hill_period(const st_case *c)
{
    double q = st_case_period(c) / c->fastener.spacing;
    return fabs(q - round(q)) < 1e-6 * q && q >= 2.0 ? (size_t)round(q) : 0;
}

/* Assemble the Hill system of Ω_k into h->H (S = nw(2N+1) unknowns,
 * harmonic-major: block (n, n') is a_{n−n'}(Ω_n'), plus A_W(Ω_n) + 1/k_c
 * on the diagonal); ‖H‖∞ in the |re| + |im| norm, summed while copying
 * (h->r holds the row sums: st_hill_solve overwrites it). */
static double hill_assemble(const st_moving *m, size_t k, st_hill_ws *h,
                            double complex *blk)
{
    size_t nw = m->nw, nh = (size_t)(2 * m->N + 1), S = nw * nh;
    double complex *H = h->H;
    double *rs = (double *)h->r; /* S doubles fit in S complex */
    memset(rs, 0, S * sizeof *rs);
    for (size_t b = 0; b < nh; b++) {     /* column block n' */
        long ib = (long)k + ((long)b - m->N) * m->m_sub;
        for (size_t a = 0; a < nh; a++) { /* row block n */
            coef_at(m, ib, (int)a - (int)b, blk);
            if (a == b) {
                double complex *aw = blk + nw * nw;
                aw_at(m, ib, aw);
                for (size_t q = 0; q < nw * nw; q++)
                    blk[q] += aw[q];
                for (size_t j = 0; j < nw; j++)
                    blk[j + j * nw] += 1.0 / m->kc;
            }
            for (size_t j = 0; j < nw; j++)
                for (size_t i = 0; i < nw; i++) {
                    double complex v = blk[i + j * nw];
                    H[(a * nw + i) + (b * nw + j) * S] = v;
                    rs[a * nw + i] += fabs(creal(v)) + fabs(cimag(v));
                }
        }
    }
    double anrm = 0.0;
    for (size_t i = 0; i < S; i++)
        anrm = fmax(anrm, rs[i]);
    return anrm;
}

int st_moving_hill_matrix(const st_moving *m, size_t k, st_hill_ws *h,
                          st_error *err)
{
    double complex *blk = malloc(2 * m->nw * m->nw * sizeof *blk);
    if (!blk)
        ST_ERROR(err, ST_ENOMEM, "moving formulation: out of memory");
    hill_assemble(m, k, h, blk);
    free(blk);
    return ST_OK;
}

/* Assemble and solve the Hill system of Ω_k with right-hand side h->rhs
 * into x (st_hill_solve; the reference path: zgesv). */
static int hill_solve(st_moving *m, size_t k, st_hill_ws *h,
                      double complex *blk, double complex *x, st_error *err)
{
    size_t S = h->S;
    double anrm = hill_assemble(m, k, h, blk);
    lapack_int n = (lapack_int)S, info;
    if (m->reference) {
        memcpy(x, h->rhs, S * sizeof *x);
        info = LAPACKE_zgesv_work(LAPACK_COL_MAJOR, n, 1, h->H, n, h->piv, x, n);
    } else {
        st_hill_info how;
        info = st_hill_solve(h, anrm, ST_HILL_ITER_MAX, x, &how);
#pragma omp atomic
        m->hill.iterations += how.iterations;
        if (how.path != ST_HILL_GMRES) {
#pragma omp atomic
            m->hill.fallback++;
        }
        if (how.path == ST_HILL_ZGESV) {
#pragma omp atomic
            m->hill.zgesv++;
        }
#pragma omp atomic
        m->hill.systems++;
    }
    if (info != 0)
        ST_ERROR(err, ST_ESING, "moving formulation: Hill system singular at "
                 "%g Hz", (k + 0.5) * m->delta);
    return ST_OK;
}

void st_moving_hill_stats(const st_moving *m, st_hill_stats *s)
{
    *s = m->hill;
}

/* Positions per period: a multiple of the segments per period, so that
 * (1) each wheel meets the same few places within a segment again and
 * again (their shape functions are computed once per frequency), and
 * (2) the fastener-passing family, whose coefficients decay only like
 * 1/m² (the receptance has a kink over each fastener), aliases onto
 * itself and never onto the slab-passing lines. */
#define N_XI_MIN 192

/* Positions per period for the Doppler correction: the same rule with a
 * lower floor, since only the correction (a few per cent of the
 * receptance) carries its aliasing (docs/MOVING.md). */
#define N_XI_DOPPLER_MIN 64

int st_moving_n_xi_doppler(const st_track *t, int N)
{
    int nseg = (int)st_track_n_segments(t);
    int want = 4 * N + 1 > N_XI_DOPPLER_MIN ? 4 * N + 1 : N_XI_DOPPLER_MIN;
    return nseg * ((want + nseg - 1) / nseg);
}

static int auto_n_xi(const st_track *t, int N)
{
    int nseg = (int)st_track_n_segments(t);
    int want = 4 * N + 1 > N_XI_MIN ? 4 * N + 1 : N_XI_MIN;
    return nseg * ((want + nseg - 1) / nseg);
}

/* Per-thread resources of the coefficient sweep. */
typedef struct {
    st_rec_ws *ws;
    st_vehicle *veh;
    st_point *pts;
    double complex *al, *ft;
} sweep_ws;

static void sweep_free(sweep_ws *w)
{
    st_rec_ws_free(w->ws);
    st_vehicle_free(w->veh);
    free(w->pts);
    fftw_free(w->al);
    fftw_free(w->ft);
}

static int sweep_alloc(const st_track *t, const st_moving *m, sweep_ws *w,
                       int with_vehicle, st_error *err)
{
    size_t nx = (size_t)m->n_xi, nw = m->nw;
    size_t n = m->reference ? nx * nw * nw : nx * m->nu;
    memset(w, 0, sizeof *w);
    w->ws = m->reference ? st_rec_ws_alloc_groups(t, nw, nx)
                         : st_rec_ws_alloc_groups(t, m->nu, nx);
    w->pts = malloc(nx * (m->reference ? nw : 1 + m->nu) * sizeof *w->pts);
    w->al = fftw_malloc(n * sizeof *w->al);
    w->ft = fftw_malloc(n * sizeof *w->ft);
    int rc = (w->ws && w->pts && w->al && w->ft) ? ST_OK
             : ST_ERROR_SET(err, ST_ENOMEM, "moving formulation: out of memory");
    if (rc == ST_OK && with_vehicle)
        rc = st_vehicle_alloc(st_track_case(t), &w->veh, err);
    return rc;
}

static fftw_plan make_plan(const st_moving *m, double complex *in,
                           double complex *out)
{
    int n = m->n_xi, nu = (int)m->nu;
    fftw_plan p;
#pragma omp critical(st_fftw_planner)
    p = fftw_plan_many_dft(1, &n, nu, (fftw_complex *)in, NULL, nu, 1,
                           (fftw_complex *)out, NULL, nu, 1, FFTW_FORWARD,
                           FFTW_ESTIMATE);
    return p;
}

/* Fill m->coef and m->aw at (i + ½) δ, i < m->ni, in parallel. */
static int sweep(const st_track *t, st_moving *m, st_error *err)
{
    st_first_error fail;
    st_first_error_init(&fail);
    size_t n2 = m->nw * m->nw;
#pragma omp parallel
    {
        sweep_ws w;
        st_error e;
        int rc = sweep_alloc(t, m, &w, 1, &e);
        fftw_plan plan = rc == ST_OK ? make_plan(m, w.al, w.ft) : NULL;
        if (rc == ST_OK && !plan)
            rc = ST_ERROR_SET(&e, ST_EINVAL, "moving formulation: FFTW could "
                              "not plan a transform of %d points", m->n_xi);
        if (rc != ST_OK)
            st_first_error_set(&fail, 0, &e);
#pragma omp for schedule(dynamic, 8)
        for (size_t i = 0; i < m->ni; i++) {
            if (rc != ST_OK || st_first_error_skip(&fail, i))
                continue;
            if (m->need_i && !m->need_i[i]) { /* outside a limited band */
                memset(m->coef + i * nm(m) * n2, 0, nm(m) * n2 * sizeof *m->coef);
                memset(m->aw + i * n2, 0, n2 * sizeof *m->aw);
                continue;
            }
            double f = ((double)i + 0.5) * m->delta;
            if (coefficients(t, m, f, w.ws, w.veh, w.pts, w.al, w.ft, plan,
                             m->coef + i * nm(m) * n2, m->aw + i * n2,
                             &e) != ST_OK)
                st_first_error_set(&fail, i, &e);
        }
        if (plan) {
#pragma omp critical(st_fftw_planner)
            fftw_destroy_plan(plan);
        }
        sweep_free(&w);
    }
    return st_first_error_raise(&fail, err);
}

/* The Hill systems: GMRES preconditioned by the harmonics' diagonal
 * blocks, the single-precision LU refined to double where it does not
 * settle (hill.c). */
static int hill_all(st_moving *m, st_error *err)
{
    size_t nw = m->nw, nh = (size_t)(2 * m->N + 1), S = nw * nh;
    st_first_error fail;
    st_first_error_init(&fail);
    memset(&m->hill, 0, sizeof m->hill);
#pragma omp parallel
    {
        st_error e;
        st_hill_ws h;
        double complex *blk = malloc(2 * nw * nw * sizeof *blk);
        int rc = st_hill_ws_alloc(&h, nw, nh, m->hill_period, &e);
        if (rc == ST_OK && !blk)
            rc = ST_ERROR_SET(&e, ST_ENOMEM, "moving formulation: out of "
                              "memory");
        if (rc != ST_OK)
            st_first_error_set(&fail, 0, &e);
#pragma omp for schedule(dynamic, 8)
        for (size_t k = 0; k < m->nk; k++) {
            if (rc != ST_OK || st_first_error_skip(&fail, k))
                continue;
            double complex *rhs = m->F + k * S;
            if (m->need_k && !m->need_k[k]) { /* outside a limited band */
                memset(rhs, 0, S * sizeof *rhs);
                continue;
            }
            double om = 2.0 * M_PI * ((double)k + 0.5) * m->delta;
            memset(h.rhs, 0, S * sizeof *h.rhs);
            for (size_t j = 0; j < nw; j++)
                h.rhs[(size_t)m->N * nw + j] = cexp(-I * om * m->s[j] / m->speed);
            if (hill_solve(m, k, &h, blk, rhs, &e) != ST_OK)
                st_first_error_set(&fail, k, &e);
        }
        free(blk);
        st_hill_ws_free(&h);
    }
    return st_first_error_raise(&fail, err);
}

double st_moving_track_fmax(const st_case *c, double fmax_out)
{
    double fL = c->vehicle.speed / st_case_period(c);
    int N = c->solver.harmonics;
    double top = fmax(fmax_out + (N + 1) * fL, 2.0 * N * fL);
    if (c->solver.doppler) {
        double k = c->solver.kappa_max > 0.0 ? c->solver.kappa_max
                                             : ST_DOPPLER_KAPPA_MAX;
        if (c->solver.kappa_max_auto) { /* the largest range per Ω */
            double lo, hi;
            st_moving_kappa_span(c, N, fmax_out + N * fL, &lo, &hi);
            k = fmax(k, hi);
        }
        top += c->vehicle.speed * k / (2.0 * M_PI);
    }
    return top;
}

/* The band the track was built for (st_rec_begin's limit). */
double st_moving_design_band(const st_case *c)
{
    return fmax(c->solver.fmax, 2500.0);
}

/* Refuse, before computing, a band the track was not built for: the
 * receptance harmonics reach f_top (+ v κ_max / 2π for the moving-load
 * Green's function's lattice rows). */
static int check_band(const st_case *c, const char *what, int N, double f_top,
                      int quasi_static, double kappa_max, st_error *err)
{
    double reach = f_top + (quasi_static ? 0.0
                            : c->vehicle.speed * kappa_max / (2.0 * M_PI));
    if (reach > st_moving_design_band(c) * (1.0 + 1e-12))
        ST_ERROR(err, ST_EINVAL, "%s: %d harmonics of f_L = %g Hz%s reach "
                 "%.6g Hz, above the band the track was built for "
                 "(max(solver.fmax, 2500 Hz) = %g Hz): raise solver.fmax to "
                 "at least %.6g or lower solver.harmonics", what, N,
                 c->vehicle.speed / st_case_period(c),
                 quasi_static ? "" : " and the moving-load lattice "
                                     "(v kappa_max / 2 pi)",
                 reach, st_moving_design_band(c), reach);
    return ST_OK;
}

/* A band-limited solve (opts.fmin): Ω_k is needed when one of its
 * sidebands Ω_k + n f_L, |n| ≤ N, shows inside [fmin, fmax] (at |f|, as
 * st_moving_psd and st_moving_deflection_psd sum them; the wheels' impact
 * power too), and, for the bed power (power), when it lies within
 * N f_L + v κ_max/2π of the band (the bed power lattice's reach, at ±ω);
 * a needed Ω_k needs the coefficients of all its harmonics.  With fmin
 * below every sideband's reach nothing is left out: need_k and need_i
 * stay NULL (the full solve). */
static int band_needs(st_moving *m, double fmin, int power, double kmax,
                      st_error *err)
{
    size_t k_from = 0, n_need = 0;
    while (k_from < m->nk && st_moving_freq(m, k_from) < fmin)
        k_from++;
    m->need_k = calloc(m->nk, 1);
    m->need_i = calloc(m->ni, 1);
    if (!m->need_k || !m->need_i)
        ST_ERROR(err, ST_ENOMEM, "moving formulation: out of memory");
    double reach = (double)m->N * m->fL + m->speed * kmax / (2.0 * M_PI) +
                   2.0 * m->delta;
    for (size_t k = 0; k < m->nk; k++) {
        double om = st_moving_freq(m, k);
        int need = power && (om >= fmin - reach || om <= reach - fmin);
        for (int n = -m->N; !need && n <= m->N; n++) {
            long o = (long)k + (long)n * m->m_sub;
            if (o < 0)
                o = -o - 1; /* a negative frequency shows at |f| */
            need = o >= (long)k_from && o < (long)m->nk;
        }
        if (!need)
            continue;
        m->need_k[k] = 1;
        n_need++;
        for (int n = -m->N; n <= m->N; n++) {
            long ib = (long)k + (long)n * m->m_sub;
            m->need_i[ib < 0 ? -ib - 1 : ib] = 1;
        }
    }
    m->kmax_need = power ? kmax : 0.0;
    if (n_need == m->nk) { /* the whole grid: the full solve */
        free(m->need_k), free(m->need_i);
        m->need_k = NULL, m->need_i = NULL;
    }
    return ST_OK;
}

/* The rough-rail Doppler correction's ring (docs/MOVING.md, "The ring against the wheel
 * separations"): the rule of the parametric ring (ring_for, below) with
 * MOVING_RING_DB of decay beyond the largest wheel separation, for the
 * slowest wave below the lattice's top row (ni δ + v κ_max/2π).  The
 * lattice is refined when v/δ is shorter and thinned to no fewer units. */
#define MOVING_RING_DB 80.0
static int ring_for(const st_track *t, const double *x0, size_t nw,
                    double f_top, double margin_db, const char *what,
                    st_moving_ring *ring, st_error *err);

int st_moving_rough_ring(const st_track *t, const double *x0, size_t nw,
                         size_t ni, double delta, double kappa_max,
                         st_moving_ring *ring, st_error *err)
{
    const st_case *c = st_track_case(t);
    double f_top = fmin((double)ni * delta +
                            c->vehicle.speed * kappa_max / (2.0 * M_PI),
                        st_moving_design_band(c));
    return ring_for(t, x0, nw, f_top, MOVING_RING_DB, "moving formulation",
                    ring, err);
}

static int solve(const st_track *t, const st_moving_opts *o, double fmax,
                 double df, double ring_scale, int per_omega,
                 st_moving **out, st_error *err);

int st_moving_solve(const st_track *t, const st_moving_opts *o, double fmax,
                    double df, st_moving **out, st_error *err)
{
    return solve(t, o, fmax, df, 1.0, 1, out, err);
}

int st_moving_solve_ring(const st_track *t, const st_moving_opts *o,
                         double fmax, double df, double ring_scale,
                         st_moving **out, st_error *err)
{
    return solve(t, o, fmax, df, ring_scale, 0, out, err);
}

/* st_moving_solve; per_omega 0: every Ω on the lattice's whole ring (the
 * decay rule's ring times ring_scale). */
static int solve(const st_track *t, const st_moving_opts *o, double fmax,
                 double df, double ring_scale, int per_omega,
                 st_moving **out, st_error *err)
{
    *out = NULL;
    const st_case *c = st_track_case(t);
    int n_xi = o->n_xi ? o->n_xi : auto_n_xi(t, o->harmonics);
    if (o->harmonics < 0 || o->harmonics > 200 || n_xi < 4 * o->harmonics + 1
        || !(df > 0.0) || !(fmax > df))
        ST_ERROR(err, ST_EINVAL, "moving formulation: need 0 <= N <= 200, "
                 "n_xi >= 4N + 1 (N = %d, n_xi = %d), 0 < df < fmax",
                 o->harmonics, n_xi);
    if (!(c->vehicle.speed > 0.0))
        ST_ERROR(err, ST_EINVAL, "moving formulation: vehicle.speed must be > 0");
    double kmax = o->kappa_max > 0.0 ? o->kappa_max : ST_DOPPLER_KAPPA_MAX;
    if (o->kappa_auto && !o->quasi_static) { /* the largest range per Ω */
        double lo;
        st_moving_kappa_span(c, o->harmonics,
                             fmax + o->harmonics * c->vehicle.speed /
                                        st_case_period(c),
                             &lo, &kmax);
    }
    int rc0 = check_band(c, "moving formulation", o->harmonics,
                         fmax + o->harmonics * c->vehicle.speed /
                                    st_case_period(c),
                         o->quasi_static, kmax, err);
    if (rc0 != ST_OK)
        return rc0;
    st_moving *m = calloc(1, sizeof *m);
    if (!m)
        ST_ERROR(err, ST_ENOMEM, "moving formulation: out of memory");
    st_vehicle *veh = NULL;
    int rc = st_vehicle_alloc(c, &veh, err);
    if (rc != ST_OK) {
        free(m);
        return rc;
    }
    m->nw = st_vehicle_n_wheels(veh);
    m->N = o->harmonics;
    m->reference = o->reference;
    m->n_xi = n_xi;
    m->speed = c->vehicle.speed;
    m->fL = m->speed / st_case_period(c);
    m->m_sub = (int)floor(m->fL / df + 0.5);
    if (m->m_sub < 1)
        m->m_sub = 1;
    m->delta = m->fL / m->m_sub;
    m->kc = st_contact_stiffness(c, st_vehicle_static_load(veh));
    m->hill_period = hill_period(c);
    m->nk = (size_t)floor(fmax / m->delta - 0.5) + 1;
    m->ni = m->nk + (size_t)m->N * (size_t)m->m_sub;
    size_t n2 = m->nw * m->nw, S = m->nw * (size_t)(2 * m->N + 1);
    m->s = malloc(m->nw * sizeof *m->s);
    double *x0 = malloc(m->nw * sizeof *x0);
    m->coef = malloc(m->ni * nm(m) * n2 * sizeof *m->coef);
    m->aw = malloc(m->ni * n2 * sizeof *m->aw);
    m->F = malloc(m->nk * S * sizeof *m->F);
    if (!m->s || !x0 || !m->coef || !m->aw || !m->F) {
        size_t ni = m->ni;
        free(x0);
        st_vehicle_free(veh);
        st_moving_free(m);
        ST_ERROR(err, ST_ENOMEM, "moving formulation: out of memory for %zu "
                 "frequencies", ni);
    }
    memcpy(m->s, st_vehicle_wheel_offsets(veh), m->nw * sizeof *m->s);
    for (size_t j = 0; j < m->nw; j++)
        x0[j] = c->vehicle.wheel_x - m->s[j];
    st_vehicle_free(veh);
    rc = separations(m, x0, st_case_period(c), err);
    m->ring_min = 12;
    double *need = NULL; /* per Ω: the units of its sub-ring */
    double *kq = NULL;   /* per Ω: its κ range (kappa_auto) */
    if (rc == ST_OK && !o->quasi_static && o->kappa_auto) {
        kq = malloc(m->ni * sizeof *kq);
        if (!kq)
            rc = ST_ERROR_SET(err, ST_ENOMEM, "moving formulation: out of "
                              "memory");
        for (size_t k = 0; rc == ST_OK && k < m->ni; k++)
            kq[k] = st_moving_kappa_need(c, m->N, ((double)k + 0.5) * m->delta);
    }
    if (rc == ST_OK && !o->quasi_static) {
        st_moving_ring ring;
        rc = st_moving_rough_ring(t, x0, m->nw, m->ni, m->delta, kmax, &ring,
                                  err);
        if (rc == ST_OK)
            m->ring_min = (long)ceil(ring_scale * ring.units - 1e-9);
        if (rc == ST_OK && per_omega && !o->reference) {
            need = malloc(m->ni * sizeof *need);
            rc = need ? st_moving_rough_needs_ranges(t, x0, m->nw, m->ni,
                                                     m->delta, kmax, kq, need,
                                                     err)
                      : ST_ERROR_SET(err, ST_ENOMEM, "moving formulation: "
                                     "out of memory");
        }
    }
    if (rc == ST_OK && o->fmin > 0.0 && !o->reference)
        rc = band_needs(m, o->fmin, o->power, kmax, err);
    if (rc == ST_OK)
        rc = sweep(t, m, err);
    if (rc == ST_OK && !o->quasi_static)
        rc = st_doppler_correct_ranges(t, m->speed, x0, m->nw, m->N,
                                       o->n_xi ? m->n_xi
                                               : st_moving_n_xi_doppler(t, m->N),
                                       m->delta, 0.5, m->ni, kmax,
                                       !o->reference, m->ring_min, need, kq,
                                       m->need_i, m->coef, err);
    free(x0), free(need), free(kq);
    if (rc == ST_OK)
        rc = hill_all(m, err);
    if (rc != ST_OK) {
        st_moving_free(m);
        return rc;
    }
    *out = m;
    return ST_OK;
}

void st_moving_free(st_moving *m)
{
    if (!m)
        return;
    free(m->coef), free(m->aw), free(m->F), free(m->s);
    free(m->sep), free(m->pair), free(m->ph), free(m->x0);
    free(m->need_k), free(m->need_i);
    free(m);
}

size_t st_moving_n_freq(const st_moving *m) { return m->nk; }
size_t st_moving_n_wheels(const st_moving *m) { return m->nw; }
double st_moving_df(const st_moving *m) { return m->delta; }
double st_moving_passing_hz(const st_moving *m) { return m->fL; }

double st_moving_freq(const st_moving *m, size_t k)
{
    return ((double)k + 0.5) * m->delta;
}

double complex st_moving_receptance(const st_moving *m, size_t k, int mm,
                                    size_t a, size_t b)
{
    if (mm < -2 * m->N || mm > 2 * m->N || k >= m->ni)
        return 0.0;
    size_t n2 = m->nw * m->nw;
    return m->coef[(k * nm(m) + (size_t)(mm + 2 * m->N)) * n2 + a + b * m->nw];
}

double complex st_moving_force(const st_moving *m, size_t k, int n, size_t j)
{
    if (n < -m->N || n > m->N)
        return 0.0;
    size_t S = m->nw * (size_t)(2 * m->N + 1);
    return m->F[k * S + (size_t)(n + m->N) * m->nw + j];
}

int st_moving_power_psd(const st_track *t, const st_moving *m,
                        const double *sr, double kappa_max, double *bed,
                        double *impact, st_error *err)
{
    double kmax = kappa_max > 0.0 ? kappa_max : ST_DOPPLER_KAPPA_MAX;
    if (m->need_k && !(kmax <= m->kmax_need))
        ST_ERROR(err, ST_EINVAL, "moving bed power: the band-limited solve "
                 "was made %s (st_moving_opts.power = 1 with kappa_max >= "
                 "%g rad/m)", m->kmax_need > 0.0 ? "for a smaller kappa_max"
                                                 : "without the bed power",
                 kmax);
    double *x0 = malloc(m->nw * sizeof *x0);
    /* the components a band-limited solve left out have F = 0: their sr
     * is zeroed so that the bed power skips them and the rows only they
     * reach */
    double *sr_used = m->need_k ? malloc(m->nk * sizeof *sr_used) : NULL;
    if (!x0 || (m->need_k && !sr_used)) {
        free(x0), free(sr_used);
        ST_ERROR(err, ST_ENOMEM, "moving bed power: out of memory");
    }
    for (size_t k = 0; sr_used && k < m->nk; k++)
        sr_used[k] = m->need_k[k] ? sr[k] : 0.0;
    for (size_t j = 0; j < m->nw; j++)
        x0[j] = st_track_case(t)->vehicle.wheel_x - m->s[j];
    int rc = st_doppler_bed_power(t, m->speed, x0, m->nw, m->N,
                                  st_moving_n_xi_doppler(t, m->N), m->delta, m->nk,
                                  m->F, sr_used ? sr_used : sr, kmax,
                                  !m->reference, bed, impact, err);
    free(x0), free(sr_used);
    return rc;
}

int st_moving_bed_psd(const st_track *t, const st_moving *m,
                      const double *sr, double kappa_max, double *psd,
                      st_error *err)
{
    return st_moving_power_psd(t, m, sr, kappa_max, psd, NULL, err);
}

void st_moving_psd(const st_moving *m, const double *sr, double *psd)
{
    size_t nw = m->nw;
    memset(psd, 0, m->nk * nw * sizeof *psd);
    for (size_t k = 0; k < m->nk; k++)
        for (int n = -m->N; n <= m->N; n++) {
            long o = (long)k + (long)n * m->m_sub; /* Ω_k + n f_L */
            if (o < 0)
                o = -o - 1; /* a negative frequency shows at |f| */
            if (o >= (long)m->nk)
                continue;
            for (size_t j = 0; j < nw; j++) {
                double complex F = st_moving_force(m, k, n, j);
                psd[(size_t)o * nw + j] += creal(F * conj(F)) * sr[k];
            }
        }
}

void st_moving_deflection_psd(const st_moving *m, const double *sr,
                              double *psd)
{
    size_t nw = m->nw, n2 = nw * nw, S = nw * (size_t)(2 * m->N + 1);
    memset(psd, 0, m->nk * nw * sizeof *psd);
    for (size_t k = 0; k < m->nk; k++) {
        double om = 2.0 * M_PI * st_moving_freq(m, k);
        for (int n = -m->N; n <= m->N; n++) {
            long ib = (long)k + (long)n * m->m_sub; /* Ω_k + n f_L */
            long o = ib < 0 ? -ib - 1 : ib;        /* shown at |f| */
            if (o >= (long)m->nk)
                continue;
            /* A_W at the signed frequency, as aw_at gives it to the Hill
             * system: α(−ω) = conj α(ω) */
            const double complex *aw = m->aw + (size_t)o * n2;
            const double complex *F = m->F + k * S + (size_t)(n + m->N) * nw;
            for (size_t j = 0; j < nw; j++) {
                double complex u = -F[j] / m->kc;
                if (n == 0)
                    u += cexp(-I * om * m->s[j] / m->speed);
                for (size_t l = 0; l < nw; l++)
                    u -= (ib < 0 ? conj(aw[j + l * nw]) : aw[j + l * nw]) * F[l];
                psd[(size_t)o * nw + j] += creal(u * conj(u)) * sr[k];
            }
        }
    }
}

/* Parametric excitation: a smooth rail, the static load P_0 on every wheel.
 * The force is P_0 + Σ_{n≠0} F_n e^{i n ω_L t}; the mean is fixed by the
 * vehicle's weight, so the n = 0 equation (the vehicle's static position)
 * is dropped and a_n(0) P_0 drives the others:
 *     (A_W(nω_L) + A_C) F_n + Σ_{n'≠0} a_{n−n'}(n'ω_L) F_n' = −a_n(0) P_0 1.
 * The static receptance a_n(0) is taken at st_freq_static(f_L). */
/* The Doppler correction's ring for the parametric excitation (docs/
 * MOVING.md, "The parametric ring"): its lattice on the grid q f_L / M is
 * a ring of M units, so the nearest image of a wheel pair Δ apart lies
 * M L_u − Δ away.  M is the least number of units over which the slowest
 * wave of the track below the lattice's top row, measured as the fall of
 * the point receptance between na and 2 na units (na ≥ 4 and ≥ 3 m: far
 * enough for the faster waves to have gone), has decayed by
 * PARAMETRIC_RING_DB beyond the largest wheel separation.  A fall of more
 * than DECAY_FLOOR_DB over that span is counted as that (the solver's
 * rounding floor); at least PARAMETRIC_RING_MIN units, and a track needing
 * more than PARAMETRIC_RING_MAX is refused. */
#define PARAMETRIC_RING_DB 80.0
#define PARAMETRIC_RING_MIN 12
#define PARAMETRIC_RING_MAX 240
#define DECAY_FLOOR_DB 240.0
#define DECAY_STEP 1.02 /* the frequency grid of the decay, 1 Hz .. f_top */

/* The probe of the track's slowest wave (ring_for and the ring per Ω):
 * the point receptance of a load under the first wheel at na and 2 na
 * units (na ≥ 4 and ≥ 3 m: far enough for the faster waves to have gone),
 * its fall over span metres, and the wheels' spread. */
typedef struct {
    st_point f, r[2];
    double span, sep;
    st_rec_ws *ws;
} decay_probe;

static int probe_open(const st_track *t, const double *x0, size_t nw,
                      decay_probe *p)
{
    double L = st_case_period(st_track_case(t)), lo = x0[0], hi = x0[0];
    for (size_t j = 1; j < nw; j++)
        lo = fmin(lo, x0[j]), hi = fmax(hi, x0[j]);
    int na = (int)ceil(fmax(4.0 * L, 3.0) / L - 1e-9), nb = 2 * na;
    p->span = (double)(nb - na) * L;
    p->sep = hi - lo;
    p->f = (st_point){x0[0], ST_RAIL_LEFT};
    p->r[0] = (st_point){x0[0] + na * L, ST_RAIL_LEFT};
    p->r[1] = (st_point){x0[0] + nb * L, ST_RAIL_LEFT};
    p->ws = st_rec_ws_alloc(t, 2);
    return p->ws ? ST_OK : ST_ENOMEM;
}

/* The probe's receptances at f: a[0] at na, a[1] at 2 na units. */
static int probe_at(const st_track *t, decay_probe *p, double f,
                    double complex a[2], st_error *err)
{
    return st_receptance_eval(t, f, ST_LOAD_SYMMETRIC, &p->f, 1, p->r, 2,
                              p->ws, a, err);
}

/* Their fall over the span, dB (at most DECAY_FLOOR_DB). */
static double probe_fall(const double complex a[2])
{
    return cabs(a[1]) > 0.0
               ? fmin(DECAY_FLOOR_DB, 20.0 * log10(cabs(a[0]) / cabs(a[1])))
               : DECAY_FLOOR_DB;
}

static int ring_for(const st_track *t, const double *x0, size_t nw,
                    double f_top, double margin_db, const char *what,
                    st_moving_ring *ring, st_error *err)
{
    double L = st_case_period(st_track_case(t));
    decay_probe p;
    if (probe_open(t, x0, nw, &p) != ST_OK)
        ST_ERROR(err, ST_ENOMEM, "%s: out of memory", what);
    double span = p.span;
    ring->sep_m = p.sep;
    ring->decay_db_m = INFINITY;
    ring->decay_hz = 0.0;
    int rc = ST_OK;
    for (double fr = 1.0; rc == ST_OK && fr < f_top * DECAY_STEP; fr *= DECAY_STEP) {
        double fe = fmin(fr, f_top);
        double complex a[2];
        rc = probe_at(t, &p, fe, a, err);
        double db = rc == ST_OK ? probe_fall(a) : DECAY_FLOOR_DB;
        if (rc == ST_OK && db / span < ring->decay_db_m)
            ring->decay_db_m = db / span, ring->decay_hz = fe;
    }
    st_rec_ws_free(p.ws);
    if (rc != ST_OK)
        return rc;
    double need = ring->decay_db_m > 0.0
                      ? (ring->sep_m + margin_db / ring->decay_db_m) / L
                      : INFINITY;
    if (!(need <= PARAMETRIC_RING_MAX))
        ST_ERROR(err, ST_EINVAL, "%s: the slowest wave of "
                 "the track decays by only %.3g dB/m (at %.4g Hz): a Doppler "
                 "ring of more than %d units would be needed for %g dB beyond "
                 "the wheels' %.3g m; use solver.doppler = quasi-static or "
                 "a shorter train (vehicle.n_cars, vehicle.car_gap)",
                 what, ring->decay_db_m, ring->decay_hz, PARAMETRIC_RING_MAX,
                 margin_db, ring->sep_m);
    ring->units = (int)ceil(need - 1e-9);
    if (ring->units < PARAMETRIC_RING_MIN)
        ring->units = PARAMETRIC_RING_MIN;
    return ST_OK;
}

int st_moving_parametric_ring(const st_track *t, const double *x0, size_t nw,
                              double f_top, st_moving_ring *ring,
                              st_error *err)
{
    return ring_for(t, x0, nw, f_top, PARAMETRIC_RING_DB,
                    "parametric excitation", ring, err);
}

/* A ring per Ω (docs/MOVING.md, "Session 10: a ring per Ω"): Ω_k may sum
 * its κ on a sub-ring of the lattice's points (a ring j times shorter)
 * where the image of the farthest wheel pair on it, one sub-ring length
 * minus the wheels' spread away, has fallen by MOVING_SUBRING_DB under
 * the moving-frame decay of the slowest wave its κ range reaches: the
 * point receptance's fall per metre between 4 and 8 units (ring_for) times
 * |c_g| / (|c_g| + v), c_g the group velocity there (the group delay
 * between the two points): a wave the load leaves behind decays in time
 * at η = decay · |c_g| and recedes from it at |c_g| + v.  Per-row force
 * PSD errors measured at 1.8-3.8 times that image's amplitude (session 9's
 * tables, the slab bounce, the pinned-pinned wave and the rail's waves):
 * 60 dB leaves about 0.4 % of the 1 % per row. */
#define MOVING_SUBRING_DB 60.0
#define SUBRING_STEP 1.01  /* the decay's frequency grid, 1 Hz .. f_top */
#define GROUP_DELAY_H 1e-4 /* relative frequency step of the group delay */

int st_moving_rough_needs(const st_track *t, const double *x0, size_t nw,
                          size_t ni, double delta, double kappa_max,
                          double *need, st_error *err)
{
    return st_moving_rough_needs_ranges(t, x0, nw, ni, delta, kappa_max, NULL,
                                        need, err);
}

int st_moving_rough_needs_ranges(const st_track *t, const double *x0,
                                 size_t nw, size_t ni, double delta,
                                 double kappa_max, const double *kappa,
                                 double *need, st_error *err)
{
    const st_case *c = st_track_case(t);
    double L = st_case_period(c), v = c->vehicle.speed;
    double w = v * kappa_max / (2.0 * M_PI);
    double f_top = fmin((double)ni * delta + w, st_moving_design_band(c));
    size_t np = (size_t)ceil(log(fmax(f_top, 1.0)) / log(SUBRING_STEP)) + 2;
    double *pf = malloc(np * sizeof *pf), *pm = malloc(np * sizeof *pm);
    decay_probe p;
    int rc = probe_open(t, x0, nw, &p);
    if (!pf || !pm || rc != ST_OK) {
        free(pf), free(pm), st_rec_ws_free(p.ws);
        ST_ERROR(err, ST_ENOMEM, "moving formulation: out of memory");
    }
    double sep = p.sep, span = p.span;
    size_t n = 0;
    for (double fr = 1.0; rc == ST_OK && n < np && fr < f_top * SUBRING_STEP;
         fr *= SUBRING_STEP) {
        double fe = fmin(fr, f_top), md = 0.0;
        double complex a[2], b[2];
        rc = probe_at(t, &p, fe, a, err);
        if (rc == ST_OK)
            rc = probe_at(t, &p, fe * (1.0 + GROUP_DELAY_H), b, err);
        if (rc == ST_OK && cabs(a[0]) > 0.0 && cabs(a[1]) > 0.0 &&
            cabs(b[0]) > 0.0 && cabs(b[1]) > 0.0) {
            double db = probe_fall(a);
            /* the group delay over the span: the phase of a(nb)/a(na)
             * against the frequency */
            double dphi = carg(b[1] * conj(b[0]) * conj(a[1] * conj(a[0])));
            double tau = fabs(dphi) / (2.0 * M_PI * fe * GROUP_DELAY_H);
            double cg = tau > 0.0 ? span / tau : INFINITY;
            md = db / span * (isinf(cg) ? 1.0 : cg / (cg + v));
        }
        pf[n] = fe, pm[n++] = md; /* 0 (no decay measured): the whole ring */
    }
    st_rec_ws_free(p.ws);
    for (size_t k = 0; rc == ST_OK && k < ni; k++) {
        /* the window Ω_k ± v κ_max/2π (at |ω|), and the profile's points
         * just outside it */
        double fk = ((double)k + 0.5) * delta;
        double wk = kappa ? v * fmin(kappa[k], kappa_max) / (2.0 * M_PI) : w;
        double wlo = fmax(fk - wk, 0.0), whi = fk + wk, mmin = INFINITY;
        for (size_t z = 0; z < n; z++) {
            int inside = pf[z] >= wlo && pf[z] <= whi;
            int edge = (z + 1 < n && pf[z] < wlo && pf[z + 1] >= wlo) ||
                       (z > 0 && pf[z] > whi && pf[z - 1] <= whi);
            if (inside || edge)
                mmin = fmin(mmin, pm[z]);
        }
        need[k] = mmin > 0.0 && isfinite(mmin)
                      ? (sep + MOVING_SUBRING_DB / mmin) / L
                      : INFINITY;
    }
    free(pf), free(pm);
    return rc;
}

/* The fastener-passing lines n v/d of st_moving_parametric that N and
 * κ_max converge to 1 % (docs/MOVING.md, "Convergence of the parametric
 * lines" and "Automatic N and κ_max", measured on the rigid base at
 * 300 km/h): line n needs κ_max ≥ 2π n/d + LINE_KAPPA_SPARE +
 * LINE_KAPPA_GROWTH (n − 1) (the wavenumbers of its harmonic and of the
 * slab-passing ones around it: 2v/d was 5.6 % off at 2π 2/d + 2, 3v/d 7 %
 * at 2π 3/d + 2) and N f_L ≥ n v/d + LINE_N_SPARE f_L. */
#define LINE_KAPPA_SPARE 2.0
#define LINE_KAPPA_GROWTH 4.0
#define LINE_N_SPARE 1.0
/* From the fourth line on, N must couple the next fastener harmonic too:
 * 4v/d at N = 4 L_u/d + 1 = 37 came out 3.1 % below N = 46 (the reference
 * case, 8 wheels; 1.1 % on one wheel on the rigid base), and at N = 46
 * within 0.5 % of the time domain (docs/MOVING.md, "Lines above 3v/d";
 * it also needs LINE_XI_PER_HARMONIC positions, st_moving_choose).  The
 * rule is measured up to the fourth line: no line above is claimed. */
#define LINE_N_NEXT_FROM 4
#define LINES_MEASURED 4

int st_moving_lines_converged(const st_case *c, int N, double kappa_max,
                              double *f_hz, double *kappa_next, int *n_next)
{
    double d = c->fastener.spacing, v = c->vehicle.speed;
    double fL = v / st_case_period(c), kmax = kappa_max > 0.0 ? kappa_max
                                                              : ST_DOPPLER_KAPPA_MAX;
    int n = 0;
    for (;; n++) {
        if (n == LINES_MEASURED) {
            *kappa_next = 0.0, *n_next = 0; /* no rule known */
            break;
        }
        *kappa_next = 2.0 * M_PI * (n + 1) / d + LINE_KAPPA_SPARE +
                      LINE_KAPPA_GROWTH * n;
        int coupled = n + 1 >= LINE_N_NEXT_FROM ? n + 2 : n + 1;
        *n_next = (int)ceil((coupled * v / d) / fL + LINE_N_SPARE - 1e-9);
        if (kmax * (1.0 + 1e-12) < *kappa_next || N < *n_next)
            break;
    }
    *f_hz = n * v / d;
    return n;
}

/* Positions per period for the parametric lines' Doppler correction: the
 * default's rule, or, when the caller sets n_xi for the receptance
 * harmonics (st_moving_choice_n_xi: 16 or 24 per unit of the lines'
 * fastener harmonic), half of them, as a multiple of the rail segments:
 * the correction is a few per cent of the harmonics and carries their
 * aliasing only so much.  On the reference case (8 wheels) 432 → 216
 * positions moved the first three lines by at most 0.02 % and cut the
 * parametric step 3.06 → 2.09 s CPU; for four lines 864 → 432, 0.01 %,
 * 12.1 → 7.5 s (docs/MOVING.md, "The parametric lattice's rows"). */
int st_moving_correction_n_xi(const st_track *t, int N, int n_xi)
{
    int least = st_moving_n_xi_doppler(t, N), nseg = (int)st_track_n_segments(t);
    if (n_xi <= 0)
        return least;
    int half = nseg * ((n_xi / 2 + nseg - 1) / nseg);
    return half > least ? half : least;
}

/* The parametric excitation's Doppler correction on the full lattice of
 * before issue 10's row selection: the grid q f_L / M, every row solving
 * every κ, rows q M added to coef (2N + 1 of them). */
static int parametric_full_lattice(const st_track *t, const st_moving *m,
                                   const double *x0, int n_xi, int M,
                                   double kmax, double complex *coef,
                                   st_error *err)
{
    size_t n2 = m->nw * m->nw, blk = nm(m) * n2;
    size_t ni = (size_t)(2 * m->N) * (size_t)M + 1;
    double complex *corr = calloc(ni * blk, sizeof *corr);
    if (!corr)
        ST_ERROR(err, ST_ENOMEM, "parametric excitation: out of memory");
    int rc = st_doppler_correct(t, m->speed, x0, m->nw, m->N, n_xi,
                                m->fL / M, 0.0, ni, kmax, 0, corr, err);
    for (size_t q = 0; rc == ST_OK && q <= (size_t)(2 * m->N); q++)
        for (size_t z = 0; z < blk; z++)
            coef[q * blk + z] += corr[q * (size_t)M * blk + z];
    free(corr);
    return rc;
}

int st_moving_parametric(const st_track *t, const st_moving_opts *o,
                         double complex *Fn, st_error *err)
{
    return st_moving_parametric_lattice(t, o, o->reference, Fn, err);
}

int st_moving_parametric_lattice(const st_track *t, const st_moving_opts *o,
                                 int full_lattice, double complex *Fn,
                                 st_error *err)
{
    const st_case *c = st_track_case(t);
    int n_xi = o->n_xi ? o->n_xi : auto_n_xi(t, o->harmonics);
    if (o->harmonics < 1 || o->harmonics > 200 || n_xi < 4 * o->harmonics + 1)
        ST_ERROR(err, ST_EINVAL, "parametric excitation: need 1 <= N <= 200 "
                 "and n_xi >= 4N + 1 (N = %d, n_xi = %d)", o->harmonics, n_xi);
    if (!(c->vehicle.speed > 0.0))
        ST_ERROR(err, ST_EINVAL, "parametric excitation: vehicle.speed must "
                 "be > 0");
    /* the coefficients at q f_L, q ≤ 2N */
    int rc = check_band(c, "parametric excitation", o->harmonics,
                        2.0 * o->harmonics * c->vehicle.speed /
                            st_case_period(c),
                        o->quasi_static,
                        o->kappa_max > 0.0 ? o->kappa_max
                                           : ST_DOPPLER_KAPPA_MAX, err);
    if (rc != ST_OK)
        return rc;
    st_moving m = {0};
    st_vehicle *veh = NULL;
    rc = st_vehicle_alloc(c, &veh, err);
    if (rc != ST_OK)
        return rc;
    m.nw = st_vehicle_n_wheels(veh);
    m.N = o->harmonics;
    m.reference = o->reference;
    m.n_xi = n_xi;
    m.speed = c->vehicle.speed;
    m.fL = m.speed / st_case_period(c);
    double p0 = st_vehicle_static_load(veh);
    m.kc = st_contact_stiffness(c, p0);
    size_t nw = m.nw, n2 = nw * nw, nh = (size_t)(2 * m.N), S = nw * nh;
    size_t ncf = (size_t)(2 * m.N + 1); /* frequencies n' f_L, n' = 0..2N */
    double *x0 = malloc(nw * sizeof *x0);
    double complex *coef = malloc(ncf * nm(&m) * n2 * sizeof *coef);
    double complex *aw = malloc(ncf * n2 * sizeof *aw);
    double complex *H = malloc(S * S * sizeof *H);
    double complex *blk = malloc(n2 * sizeof *blk);
    int *piv = malloc(S * sizeof *piv);
    sweep_ws w = {0};
    const double *s = st_vehicle_wheel_offsets(veh);
    if (!x0 || !coef || !aw || !H || !blk || !piv)
        rc = ST_ERROR_SET(err, ST_ENOMEM, "parametric excitation: out of memory");
    for (size_t j = 0; rc == ST_OK && j < nw; j++)
        x0[j] = c->vehicle.wheel_x - s[j];
    if (rc == ST_OK)
        rc = separations(&m, x0, st_case_period(c), err);
    if (rc == ST_OK)
        rc = sweep_alloc(t, &m, &w, 0, err);
    fftw_plan plan = rc == ST_OK ? make_plan(&m, w.al, w.ft) : NULL;
    if (rc == ST_OK && !plan)
        rc = ST_ERROR_SET(err, ST_EINVAL, "parametric excitation: FFTW could "
                          "not plan a transform of %d points", m.n_xi);
    for (size_t q = 0; rc == ST_OK && q < ncf; q++) {
        double f = q == 0 ? st_freq_static(m.fL) : (double)q * m.fL;
        rc = coefficients(t, &m, f, w.ws, NULL, w.pts, w.al, w.ft, plan,
                          coef + q * nm(&m) * n2, NULL, err);
        if (rc == ST_OK && q > 0)
            rc = st_vehicle_receptance(veh, f, aw + q * n2, err);
    }
    if (rc == ST_OK && !o->quasi_static) {
        /* The Doppler correction on a lattice of step f_L / M, a ring of M
         * units sized from the track's wave decay; not thinned (the
         * thinning's 78 m ignores the wheels' separations).  Only its rows
         * q M are the lines' frequencies: they solve every κ, the rows
         * between the residue of κ that reaches them (about 1/M of the κ);
         * full_lattice keeps every κ of every row (the path before, that
         * the regression guard compares with). */
        double kmax = o->kappa_max > 0.0 ? o->kappa_max : ST_DOPPLER_KAPPA_MAX;
        double f_top = fmin(2.0 * m.N * m.fL + m.speed * kmax / (2.0 * M_PI),
                            st_moving_design_band(c));
        int nxd = st_moving_correction_n_xi(t, m.N, o->n_xi);
        st_moving_ring ring;
        rc = st_moving_parametric_ring(t, x0, nw, f_top, &ring, err);
        if (rc == ST_OK && !full_lattice)
            rc = st_doppler_correct_lines(t, m.speed, x0, nw, m.N, nxd, m.fL,
                                          ncf, ring.units, kmax, coef, err);
        else if (rc == ST_OK)
            rc = parametric_full_lattice(t, &m, x0, nxd, ring.units, kmax,
                                         coef, err);
    }
    /* a_m at the signed multiple q of f_L */
#define COEF(q, mm) (coef + ((size_t)((q) < 0 ? -(q) : (q)) * nm(&m) + \
                     (size_t)(((q) < 0 ? -(mm) : (mm)) + 2 * m.N)) * n2)
    int idx[2 * 200];
    for (int n = -m.N, k = 0; n <= m.N; n++)
        if (n != 0)
            idx[k++] = n;
    for (size_t b = 0; rc == ST_OK && b < nh; b++) {
        int nb = idx[b];
        for (size_t a = 0; a < nh; a++) {
            int na = idx[a];
            const double complex *src = COEF(nb, na - nb);
            for (size_t q = 0; q < n2; q++)
                blk[q] = nb < 0 ? conj(src[q]) : src[q];
            if (a == b) {
                const double complex *sw = aw + (size_t)(nb < 0 ? -nb : nb) * n2;
                for (size_t q = 0; q < n2; q++)
                    blk[q] += nb < 0 ? conj(sw[q]) : sw[q];
                for (size_t j = 0; j < nw; j++)
                    blk[j + j * nw] += 1.0 / m.kc;
            }
            for (size_t j = 0; j < nw; j++)
                for (size_t i = 0; i < nw; i++)
                    H[(a * nw + i) + (b * nw + j) * S] = blk[i + j * nw];
        }
    }
    double complex *rhs = malloc(S * sizeof *rhs);
    if (rc == ST_OK && !rhs)
        rc = ST_ERROR_SET(err, ST_ENOMEM, "parametric excitation: out of memory");
    for (size_t a = 0; rc == ST_OK && a < nh; a++) {
        const double complex *a0 = COEF(0, idx[a]); /* a_n(0) */
        for (size_t i = 0; i < nw; i++) {
            double complex v = 0.0;
            for (size_t j = 0; j < nw; j++)
                v += a0[i + j * nw];
            rhs[a * nw + i] = -v * p0;
        }
    }
#undef COEF
    if (rc == ST_OK &&
        LAPACKE_zgesv_work(LAPACK_COL_MAJOR, (lapack_int)S, 1, H, (lapack_int)S,
                           piv, rhs, (lapack_int)S) != 0)
        rc = ST_ERROR_SET(err, ST_ESING, "parametric excitation: Hill system "
                          "singular");
    for (size_t a = 0, k = 0; rc == ST_OK && a < (size_t)(2 * m.N + 1); a++) {
        int n = (int)a - m.N;
        for (size_t j = 0; j < nw; j++)
            Fn[a * nw + j] = n == 0 ? p0 : rhs[k * nw + j];
        if (n != 0)
            k++;
    }
    if (plan) {
#pragma omp critical(st_fftw_planner)
        fftw_destroy_plan(plan);
    }
    sweep_free(&w);
    free(x0), free(coef), free(aw), free(H), free(blk), free(piv), free(rhs);
    free(m.sep), free(m.pair), free(m.ph), free(m.x0);
    st_vehicle_free(veh);
    return rc;
}
