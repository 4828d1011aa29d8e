/* src/timedomain/td_run.c — Newmark integration of the train moving over
 * the sliding window (docs/TIMEDOMAIN.md).  One wheel is described below;
 * a train's W wheels each load the rail through their element's shape
 * functions, and the scalar compatibility becomes a W×W system
 * (contact_forces).
 *
 * Average acceleration (γ = ½, β = ¼: unconditionally stable, no numerical
 * damping, period error (ωΔt)²/12).  The track's effective matrix
 * K_eff = K + (2/Δt) C + (4/Δt²) M is factorised once (LAPACKE_dgbtrf).
 * Each step solves the track under its own inertia and damping only,
 * u_free = K_eff⁻¹ r, and then the wheel–rail compatibility in one scalar
 * equation: the contact at x in element e loads the rail through the
 * element's shape functions N, so the rail deflection under the wheel is
 * w = Nᵀu_free + g P with the flexibility g = Nᵀ K_eff⁻¹ N, built from the
 * columns of K_eff⁻¹ at the DOFs the wheel can meet (computed once by
 * back-substitution).  With the wheel's own effective stiffness k_w
 * (mass, primary suspension to the fixed bogie) and the contact spring
 * P = k_H (z_w − w + r), the compression force follows in closed form and
 * u = u_free + P K_eff⁻¹ N: the big matrix is never refactorised.
 *
 * Sliding window.  The wheel stays within one unit of the window's middle
 * block; when it leaves it, the state (u, u̇, ü) moves back by one block
 * (B equations) and the block entering at the front starts at rest.  Since
 * the track is periodic with the unit, the window's matrices are unchanged
 * by the shift, so the factorisation and the flexibility columns stay
 * valid; the record can be as long as wanted on a window of fixed size. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <fftw3.h>
#include <lapacke.h>

#include "timedomain_impl.h"

void st_td_opts_init(st_td_opts *o)
{
    memset(o, 0, sizeof *o); /* the pointers, the padding */
    o->dt = 5e-5;
    o->n_el = 6;
    o->n_units = 13;
    o->end_units = 3;
    o->end_alpha = 400.0;
    o->run_in = 0.25;
    o->duration = 2.0;
    o->f_ref = 500.0;
    o->rough_fmin = 2.0;
    o->rough_fmax = 1500.0;
    o->seed = 1;
    o->dynamic_only = 0;
    o->reference = 0;
    o->at = NULL;
    o->n_at = 0;
    o->esd_fmax = 2000.0;
    o->n_histories = 1;
}

void st_td_result_free(st_td_result *r)
{
    if (!r)
        return;
    free(r->force), free(r->rail_u), free(r->wheel_u), free(r->bed_u);
    free(r->bed_f), free(r->bed_psd), free(r->rail_v);
    free(r->roughness), free(r->wheel_s);
    free(r->esd), free(r->hist), free(r->hist_len), free(r->hist_lead);
    free(r);
}

static int check(const st_case *c, const st_td_opts *o, st_error *err)
{
    if (c->fastener.baseplate_mass > 0.0)
        ST_ERROR(err, ST_EINVAL, "time domain: fastener.baseplate_mass is not "
                 "supported (massless pads only)");
    if (!(o->dt > 0.0) || o->dt > 1e-3 || o->n_el < 1 || o->n_el > 64 ||
        o->n_units < 5 || o->end_units < 0 || 2 * o->end_units >= o->n_units ||
        !(o->end_alpha >= 0.0) || !(o->run_in >= 0.0) ||
        !(o->duration > 0.0) || !(o->f_ref > 0.0))
        ST_ERROR(err, ST_EINVAL, "time domain: bad options (dt %g s, n_el %d, "
                 "n_units %d, end_units %d, duration %g s, f_ref %g Hz)",
                 o->dt, o->n_el, o->n_units, o->end_units, o->duration, o->f_ref);
    if (!(c->vehicle.speed > 0.0))
        ST_ERROR(err, ST_EINVAL, "time domain: vehicle.speed must be > 0");
    if (o->rough_fmax > 0.0 &&
        !(o->rough_fmin > 0.0 && o->rough_fmin < o->rough_fmax &&
          o->rough_fmax < 0.4 / o->dt))
        ST_ERROR(err, ST_EINVAL, "time domain: roughness band %g-%g Hz must "
                 "lie in (0, 0.4/dt = %g Hz)", o->rough_fmin, o->rough_fmax,
                 0.4 / o->dt);
    if (o->n_at > 0 && !o->at)
        ST_ERROR(err, ST_EINVAL, "time domain: %zu fixed points but no list",
                 o->n_at);
    if (o->n_at > 0 && (!(o->esd_fmax >= 0.0) || o->n_histories < 0))
        ST_ERROR(err, ST_EINVAL, "time domain: bad fixed-point options "
                 "(esd_fmax %g Hz, n_histories %d)", o->esd_fmax,
                 o->n_histories);
    return o->n_at > 0 ? st_response_check(c, o->at, o->n_at, err) : ST_OK;
}

/* The roughness under every wheel at the n_s steps, r[j ns + n] (zero for
 * a smooth rail): one realisation of the profile, wheel j s_j behind the
 * leading one sees it s_j/v later, r_j(t) = r_0(t − s_j/v) — a phase
 * e^{−iω s_j/v} on every bin of the synthesis, exact for the periodic
 * profile of length vT. */
static int roughness(const st_case *c, const st_td_opts *o, double p0,
                     size_t ns, size_t nw, const double *s_w, double *r,
                     st_error *err)
{
    memset(r, 0, nw * ns * sizeof *r);
    if (!(o->rough_fmax > 0.0))
        return ST_OK;
    double T = (double)ns * o->dt;
    size_t k0 = (size_t)ceil(o->rough_fmin * T), k1 = (size_t)floor(o->rough_fmax * T);
    if (k1 < k0)
        ST_ERROR(err, ST_EINVAL, "time domain: no roughness bin in %g-%g Hz",
                 o->rough_fmin, o->rough_fmax);
    size_t nk = k1 - k0 + 1;
    st_roughness *rg = NULL;
    double *sr = malloc(nk * sizeof *sr), *r0 = malloc(ns * sizeof *r0);
    double complex *H = calloc(nk * nw, sizeof *H);
    int st = (sr && r0 && H) ? st_roughness_alloc(c, &rg, err) : ST_ENOMEM;
    st_wheel_input wi;
    if (st == ST_OK)
        st = st_wheel_input_init(c, rg, p0, &wi, err);
    if (st == ST_OK) {
        for (size_t k = 0; k < nk; k++) {
            double f = (double)(k0 + k) / T;
            sr[k] = st_wheel_input_psd(&wi, f);
            for (size_t j = 0; j < nw; j++)
                H[k * nw + j] = cexp(-2.0 * M_PI * I * f * s_w[j] /
                                     c->vehicle.speed);
        }
        st = st_time_history(T, k0, nk, sr, H, nw, o->seed, ns, r0, r, err);
    } else if (st == ST_ENOMEM) {
        ST_ERROR_SET(err, st, "time domain: out of memory (roughness)");
    }
    st_roughness_free(rg);
    free(sr), free(r0), free(H);
    return st;
}

/* Everything one run needs beside the model. */
typedef struct {
    int reference;             /* the band-LU path of before issue 10 */
    double *ab, *abs_;         /* reference: K_eff and K, LAPACK band LU */
    lapack_int *ipiv, *ipiv_s;
    td_solver se, ss;          /* K_eff and K, condensed Cholesky */
    td_csr mc;                 /* M and C without the pads, sparse rows */
    double *G;                 /* ncol columns of K_eff⁻¹ per wheel block */
    size_t ncol;               /* columns of one block: 2 (nodes + 1) */
    size_t gl, gmin;           /* the leading wheel's block, the lowest block
                                * a wheel can be in (gl − ceil(s_last/L_u)) */
    double *u, *v, *a, *t1, *t2, *rhs, *r;
    /* the train: wheel j at s[j] behind the leading wheel, in block
     * blk[j], element el[j], shape functions N[4j..4j+3] */
    size_t nw;
    const double *s;
    size_t *blk, *el;
    double *xl, *N, *z, *zv, *za, *fw, *wf, *rw, *A, *P;
} td_work;

static void work_free(td_work *w)
{
    td_solver_free(&w->se), td_solver_free(&w->ss), td_csr_free(&w->mc);
    free(w->ab), free(w->abs_), free(w->ipiv), free(w->ipiv_s), free(w->G);
    free(w->u), free(w->v), free(w->a), free(w->t1), free(w->t2);
    free(w->rhs), free(w->r);
    free(w->blk), free(w->el), free(w->xl), free(w->N), free(w->z), free(w->zv);
    free(w->za), free(w->fw), free(w->wf), free(w->rw), free(w->A), free(w->P);
}

/* Band storage for dgbtrf of s_k K + s_c C + s_m M. */
static void lapack_band(const td_model *m, double sk, double sc, double sm,
                        double *ab)
{
    size_t kl = m->kl, ld = 3 * kl + 1, lf = 2 * kl + 1;
    for (size_t j = 0; j < m->n; j++)
        for (size_t d = 0; d < lf; d++) {
            size_t s = d + j * lf;
            ab[kl + d + j * ld] = sk * m->K[s] + sc * m->C[s] + sm * m->M[s];
        }
}

static int factor(const td_model *m, const st_td_opts *o, td_work *w,
                  size_t nrec, st_error *err)
{
    size_t n = m->n, kl = m->kl, ld = 3 * kl + 1;
    w->reference = o->reference;
    w->ncol = 2 * (m->nodes + 1);
    size_t nblk = w->gl - w->gmin + 1, ncg = nblk * w->ncol;
    if (w->reference) {
        w->ab = calloc(ld * n, sizeof *w->ab);
        w->abs_ = calloc(ld * n, sizeof *w->abs_);
        w->ipiv = malloc(n * sizeof *w->ipiv);
        w->ipiv_s = malloc(n * sizeof *w->ipiv_s);
    }
    w->G = calloc(ncg * n, sizeof *w->G);
    w->u = calloc(n, sizeof *w->u);
    w->v = calloc(n, sizeof *w->v);
    w->a = calloc(n, sizeof *w->a);
    w->t1 = malloc(n * sizeof *w->t1);
    w->t2 = malloc(n * sizeof *w->t2);
    w->rhs = malloc(n * sizeof *w->rhs);
    w->r = malloc(nrec * w->nw * sizeof *w->r);
    size_t nw = w->nw;
    w->blk = calloc(nw, sizeof *w->blk);
    w->el = calloc(nw, sizeof *w->el);
    w->N = calloc(4 * nw, sizeof *w->N);
    w->xl = calloc(nw, sizeof *w->xl);
    w->z = calloc(nw, sizeof *w->z);
    w->zv = calloc(nw, sizeof *w->zv);
    w->za = calloc(nw, sizeof *w->za);
    w->fw = calloc(nw, sizeof *w->fw);
    w->wf = calloc(nw, sizeof *w->wf);
    w->rw = calloc(nw, sizeof *w->rw);
    w->A = calloc(nw * nw, sizeof *w->A);
    w->P = calloc(nw, sizeof *w->P);
    if ((w->reference && (!w->ab || !w->abs_ || !w->ipiv || !w->ipiv_s)) ||
        !w->G || !w->u || !w->v || !w->a || !w->t1 || !w->t2 || !w->rhs ||
        !w->r || !w->blk || !w->el || !w->xl || !w->N || !w->z || !w->zv || !w->za ||
        !w->fw || !w->wf || !w->rw || !w->A || !w->P)
        ST_ERROR(err, ST_ENOMEM, "time domain: out of memory (%zu equations, "
                 "band %zu)", n, kl);
    double dt = o->dt;
    for (size_t b = 0; b < nblk; b++)
        for (size_t k = 0; k <= m->nodes; k++)
            for (size_t d = 0; d < 2; d++)
                w->G[(b * w->ncol + 2 * k + d) * n + (w->gmin + b) * m->block +
                     m->dof[k] + d] = 1.0;
    if (!w->reference) {
        int st = td_solver_build(m, 1.0, 2.0 / dt, 4.0 / (dt * dt), &w->se, err);
        if (st == ST_OK)
            st = td_solver_build(m, 1.0, 0.0, 0.0, &w->ss, err);
        if (st == ST_OK && td_csr_build(m, m->M, m->Cr, &w->mc) != ST_OK)
            ST_ERROR(err, ST_ENOMEM, "time domain: out of memory (%zu "
                     "equations)", n);
        for (size_t k = 0; st == ST_OK && k < ncg; k++)
            td_solver_solve(&w->se, w->G + k * n);
        return st;
    }
    lapack_band(m, 1.0, 2.0 / dt, 4.0 / (dt * dt), w->ab);
    lapack_band(m, 1.0, 0.0, 0.0, w->abs_);
    lapack_int N = (lapack_int)n, L = (lapack_int)kl, LD = (lapack_int)ld;
    if (LAPACKE_dgbtrf(LAPACK_COL_MAJOR, N, N, L, L, w->ab, LD, w->ipiv) != 0 ||
        LAPACKE_dgbtrf(LAPACK_COL_MAJOR, N, N, L, L, w->abs_, LD, w->ipiv_s) != 0)
        ST_ERROR(err, ST_ESING, "time domain: track matrix singular "
                 "(%zu equations)", n);
    if (LAPACKE_dgbtrs(LAPACK_COL_MAJOR, 'N', N, L, L, (lapack_int)ncg,
                       w->ab, LD, w->ipiv, w->G, N) != 0)
        ST_ERROR(err, ST_ESING, "time domain: back-substitution failed");
    return ST_OK;
}

/* Puts wheel j of the train where the leading wheel's x (in block gl)
 * makes it: its block, the element holding it and the element's shape
 * functions.  The element search restarts when the wheel changes block. */
static void place(const td_model *m, td_work *w, size_t j, double x)
{
    double X = (double)w->gl * m->lu + x - w->s[j];
    double bf = floor(X / m->lu);
    size_t b = bf < (double)w->gmin ? w->gmin : (size_t)bf;
    if (b > w->gl)
        b = w->gl;
    double xl = X - (double)b * m->lu;
    if (xl < 0.0)
        xl = 0.0;
    if (b != w->blk[j])
        w->blk[j] = b, w->el[j] = 0;
    size_t k = w->el[j];
    while (k + 1 < m->nodes && xl >= m->xn[k + 1])
        k++;
    w->el[j] = k;
    w->xl[j] = xl;
    double len = m->xn[k + 1] - m->xn[k];
    td_shape(len, 12.0 * m->ei / (m->kga * len * len), xl - m->xn[k],
             w->N + 4 * j);
}

/* Equation of DOF i (0..3) of wheel j's element. */
static size_t wheel_eq(const td_model *m, const td_work *w, size_t j, int i)
{
    size_t d = 2 * w->el[j] + (size_t)i;
    return w->blk[j] * m->block + m->dof[d / 2] + d % 2;
}

/* Column of K_eff⁻¹ at DOF i (0..3) of wheel j's element. */
static const double *wheel_col(const td_model *m, const td_work *w, size_t j,
                               int i)
{
    size_t d = 2 * w->el[j] + (size_t)i;
    return w->G + ((w->blk[j] - w->gmin) * w->ncol + d) * m->n;
}

/* Rail deflection of u under wheel j. */
static double contact_w(const td_model *m, const td_work *w, size_t j,
                        const double *u)
{
    double s = 0.0;
    for (int i = 0; i < 4; i++)
        s += w->N[4 * j + (size_t)i] * u[wheel_eq(m, w, j, i)];
    return s;
}

/* Moves the window's state back by one block: the track ahead starts at rest. */
static void shift(const td_model *m, td_work *w)
{
    size_t n = m->n, B = m->block;
    double *s[3] = {w->u, w->v, w->a};
    for (int i = 0; i < 3; i++) {
        memmove(s[i], s[i] + B, (n - B) * sizeof(double));
        memset(s[i] + n - B, 0, B * sizeof(double));
    }
}

/* Bed displacement under the fastener nearest to wheel j. */
static double bed_w(const td_model *m, const td_work *w, size_t j)
{
    if (m->n_modes == 0)
        return 0.0;
    double x = w->xl[j];
    int jb = 0;
    double best = INFINITY;
    for (int f = 0; f <= m->nf; f++) {
        double xf = f < m->nf ? m->xn[m->fnode[f]] : m->lu;
        if (fabs(xf - x) < best)
            best = fabs(xf - x), jb = f;
    }
    size_t b = w->blk[j] * m->block + (jb == m->nf ? m->block : 0);
    int f = jb == m->nf ? 0 : jb;
    double s = 0.0;
    for (size_t i = 0; i < m->n_modes; i++)
        s += m->phi[(size_t)f * m->n_modes + i] * w->u[b + m->q0 + i];
    return s;
}

/* The track-bed power recorder: each slab unit's fastener forces on its
 * bed, f_s = k_p (u_r − u_s) + c_p (v_r − v_s), and bed velocities v_s
 * under them, from the step it enters the window (at the front) to the
 * step it leaves (at the back).  A unit's energy spectrum
 * Σ_f 2 Re(F̂_s* V̂_s) (one-sided, F̂ = Δt Σ f e^{−iωt}) is the energy the
 * bed took in at each frequency; the mean power is that per unit times
 * the units passed per second.  Units already in the window at the start,
 * or entering before the record starts, are not counted. */
typedef struct {
    size_t cap, nfft;
    double *fs, *vs;  /* n_units slots × nf × cap */
    size_t *len;      /* samples in each slot */
    int *whole;       /* the slot's unit entered at the front after n0 */
    double *acc;      /* nfft/2 + 1: summed energy spectra */
    size_t units;
    double *x;        /* nfft */
    fftw_complex *X1, *X2;
    fftw_plan plan;
} bed_rec;

static void bed_rec_free(bed_rec *b)
{
    free(b->fs), free(b->vs), free(b->len), free(b->whole), free(b->acc);
    fftw_free(b->x), fftw_free(b->X1), fftw_free(b->X2);
    if (b->plan)
        fftw_destroy_plan(b->plan);
}

static int bed_rec_alloc(const td_model *m, double steps_per_unit, bed_rec *b)
{
    memset(b, 0, sizeof *b);
    if (m->n_modes == 0)
        return ST_OK;
    b->cap = (size_t)ceil((double)m->n_units * steps_per_unit) + 4;
    b->nfft = 1;
    while (b->nfft < b->cap)
        b->nfft *= 2;
    size_t ns = (size_t)m->n_units * (size_t)m->nf * b->cap;
    b->fs = calloc(ns, sizeof *b->fs);
    b->vs = calloc(ns, sizeof *b->vs);
    b->len = calloc((size_t)m->n_units, sizeof *b->len);
    b->whole = calloc((size_t)m->n_units, sizeof *b->whole);
    b->acc = calloc(b->nfft / 2 + 1, sizeof *b->acc);
    b->x = fftw_malloc(b->nfft * sizeof *b->x);
    b->X1 = fftw_malloc((b->nfft / 2 + 1) * sizeof *b->X1);
    b->X2 = fftw_malloc((b->nfft / 2 + 1) * sizeof *b->X2);
    if (!b->fs || !b->vs || !b->len || !b->whole || !b->acc || !b->x ||
        !b->X1 || !b->X2)
        return ST_ENOMEM;
    b->plan = fftw_plan_dft_r2c_1d((int)b->nfft, b->x, b->X1, FFTW_ESTIMATE);
    return b->plan ? ST_OK : ST_ENOMEM;
}

/* Append the current fastener forces and bed velocities of every block. */
static void bed_rec_step(const td_model *m, const td_work *w, bed_rec *b)
{
    if (!b->fs)
        return;
    size_t B = m->block, nm = m->n_modes;
    for (int u = 0; u < m->n_units; u++) {
        if (b->len[u] >= b->cap)
            continue;
        size_t base = (size_t)u * B;
        for (int j = 0; j < m->nf; j++) {
            size_t dr = base + m->dof[m->fnode[j]];
            double us = 0.0, vs = 0.0;
            for (size_t i = 0; i < nm; i++) {
                double ph = m->phi[(size_t)j * nm + i];
                us += ph * w->u[base + m->q0 + i];
                vs += ph * w->v[base + m->q0 + i];
            }
            size_t at = ((size_t)u * (size_t)m->nf + (size_t)j) * b->cap + b->len[u];
            b->fs[at] = m->kp * (w->u[dr] - us) + m->cp * (w->v[dr] - vs);
            b->vs[at] = vs;
        }
        b->len[u]++;
    }
}

/* The unit in block 0 leaves: add its energy spectrum if whole, then move
 * the slots back one block; the new last block is a unit entering. */
static void bed_rec_shift(const td_model *m, bed_rec *b, double dt,
                          int entering_whole)
{
    if (!b->fs)
        return;
    size_t nf = (size_t)m->nf, cap = b->cap, nh = b->nfft / 2 + 1;
    if (b->whole[0]) {
        for (size_t j = 0; j < nf; j++) {
            const double *src[2] = {b->fs + j * cap, b->vs + j * cap};
            fftw_complex *dst[2] = {b->X1, b->X2};
            for (int s = 0; s < 2; s++) {
                memset(b->x, 0, b->nfft * sizeof *b->x);
                memcpy(b->x, src[s], b->len[0] * sizeof *b->x);
                fftw_execute_dft_r2c(b->plan, b->x, dst[s]);
            }
            for (size_t k = 0; k < nh; k++) {
                double re = b->X1[k][0] * b->X2[k][0] + b->X1[k][1] * b->X2[k][1];
                b->acc[k] += (k == 0 ? 1.0 : 2.0) * dt * dt * re;
            }
        }
        b->units++;
    }
    size_t slot = nf * cap;
    size_t nu = (size_t)m->n_units;
    memmove(b->fs, b->fs + slot, (nu - 1) * slot * sizeof *b->fs);
    memmove(b->vs, b->vs + slot, (nu - 1) * slot * sizeof *b->vs);
    memmove(b->len, b->len + 1, (nu - 1) * sizeof *b->len);
    memmove(b->whole, b->whole + 1, (nu - 1) * sizeof *b->whole);
    b->len[nu - 1] = 0;
    b->whole[nu - 1] = entering_whole;
}

/* The W×W wheel–rail compatibility of one step: with the rail under its
 * own inertia and damping u_free (w->rhs) and the flexibilities
 * g_ij = N_iᵀ K_eff⁻¹ N_j between the contacts, each wheel's
 *     P_i = k_H (z_i − w_i + r_i),  z_i = (R_i − P_i)/k_w,
 *     w_i = N_iᵀ u_free + Σ_j g_ij P_j
 * give (1/k_H + 1/k_w) P_i + Σ_j g_ij P_j = R_i/k_w − N_iᵀ u_free + r_i,
 * symmetric positive definite (K_eff⁻¹ is): one small Cholesky solve. */
static int contact_forces(const td_model *m, td_work *w, double kh, double kw,
                          const double *rw, size_t s, size_t ns)
{
    size_t nw = w->nw;
    for (size_t i = 0; i < nw; i++) {
        w->wf[i] = contact_w(m, w, i, w->rhs);
        w->P[i] = rw[i] / kw - w->wf[i] + w->r[i * ns + s];
    }
    for (size_t j = 0; j < nw; j++)
        for (size_t i = j; i < nw; i++) {
            double g = 0.0;
            for (int a = 0; a < 4; a++)
                g += w->N[4 * j + (size_t)a] *
                     contact_w(m, w, i, wheel_col(m, w, j, a));
            w->A[i + j * nw] = g + (i == j ? 1.0 / kh + 1.0 / kw : 0.0);
        }
    if (nw == 1) {
        w->P[0] /= w->A[0];
        return ST_OK;
    }
    lapack_int W = (lapack_int)nw;
    return LAPACKE_dposv(LAPACK_COL_MAJOR, 'L', W, 1, w->A, W, w->P, W) == 0
               ? ST_OK
               : ST_ESING;
}

static int integrate(const st_case *c, const st_td_opts *o, const td_model *m,
                     td_work *w, size_t ns, size_t n0, st_td_result *res,
                     bed_rec *br, td_fixed *fx, st_error *err)
{
    size_t n = m->n, nw = w->nw, nrec = ns - n0;
    lapack_int N_ = (lapack_int)n, L = (lapack_int)m->kl;
    lapack_int LD = (lapack_int)(3 * m->kl + 1);
    double dt = o->dt, a0 = 4.0 / (dt * dt), a1 = 2.0 / dt, a2 = 4.0 / dt;
    double vel = c->vehicle.speed, kh = res->k_h;
    double p0 = o->dynamic_only ? 0.0 : res->p0;
    double mw = 0.5 * c->vehicle.wheelset_mass, k1 = c->vehicle.primary_stiffness;
    double c1 = c->vehicle.primary_damping, kw = k1 + a1 * c1 + a0 * mw;
    double x0 = st_case_fastener_x(c, 0);
    double x = fmod(c->vehicle.wheel_x - x0, m->lu);
    if (x < 0)
        x += m->lu;
    double *rw = w->rw; /* the wheels' effective loads */
    /* static equilibrium under P_0 at every wheel at the start */
    memset(w->rhs, 0, n * sizeof *w->rhs);
    for (size_t j = 0; j < nw; j++) {
        w->blk[j] = SIZE_MAX;
        place(m, w, j, x);
        for (int i = 0; i < 4; i++)
            w->rhs[wheel_eq(m, w, j, i)] += w->N[4 * j + (size_t)i] * p0;
    }
    if (!w->reference)
        td_solver_solve(&w->ss, w->rhs);
    else if (LAPACKE_dgbtrs(LAPACK_COL_MAJOR, 'N', N_, L, L, 1, w->abs_, LD,
                            w->ipiv_s, w->rhs, N_) != 0)
        ST_ERROR(err, ST_ESING, "time domain: static solve failed");
    memcpy(w->u, w->rhs, n * sizeof *w->u);
    for (size_t j = 0; j < nw; j++) {
        w->z[j] = contact_w(m, w, j, w->u) + p0 / kh - w->r[j * ns];
        w->zv[j] = w->za[j] = 0.0;
        w->fw[j] = p0 + k1 * w->z[j];
    }
    for (size_t s = 1; s < ns; s++) {
        x += vel * dt;
        if (x >= m->lu) {
            shift(m, w);
            bed_rec_shift(m, br, dt, s >= n0);
            td_fixed_shift(m, dt, s >= n0, fx, res);
            x -= m->lu;
            for (size_t j = 0; j < nw; j++)
                w->blk[j] = SIZE_MAX; /* every wheel moved back a block */
        }
        for (size_t j = 0; j < nw; j++)
            place(m, w, j, x);
        for (size_t i = 0; i < n; i++) {
            w->t1[i] = a0 * w->u[i] + a2 * w->v[i] + w->a[i];
            w->t2[i] = a1 * w->u[i] + w->v[i];
        }
        if (!w->reference) {
            td_csr_mv2(&w->mc, w->t1, w->t2, w->rhs);
            td_fastener_mv(m, w->t2, w->rhs);
            td_solver_solve(&w->se, w->rhs);
        } else {
            td_band_mv(m, m->M, w->t1, w->rhs);
            td_band_mv(m, m->C, w->t2, w->t1);
            for (size_t i = 0; i < n; i++)
                w->rhs[i] += w->t1[i];
            if (LAPACKE_dgbtrs_work(LAPACK_COL_MAJOR, 'N', N_, L, L, 1, w->ab,
                                    LD, w->ipiv, w->rhs, N_) != 0)
                ST_ERROR(err, ST_ESING, "time domain: back-substitution failed");
        }
        for (size_t j = 0; j < nw; j++)
            rw[j] = w->fw[j] + mw * (a0 * w->z[j] + a2 * w->zv[j] + w->za[j]) +
                    c1 * (a1 * w->z[j] + w->zv[j]);
        if (contact_forces(m, w, kh, kw, rw, s, ns) != ST_OK)
            ST_ERROR(err, ST_ESING, "time domain: wheel–rail system not "
                     "positive definite at step %zu", s);
        for (size_t j = 0; j < nw; j++) {
            double zn = (rw[j] - w->P[j]) / kw;
            double zan = a0 * (zn - w->z[j]) - a2 * w->zv[j] - w->za[j];
            w->zv[j] += 0.5 * dt * (w->za[j] + zan);
            w->za[j] = zan;
            w->z[j] = zn;
            for (int a = 0; a < 4; a++) {
                const double *g = wheel_col(m, w, j, a);
                double f = w->P[j] * w->N[4 * j + (size_t)a];
                for (size_t i = 0; i < n; i++)
                    w->rhs[i] += f * g[i];
            }
        }
        for (size_t i = 0; i < n; i++) {
            double un = w->rhs[i];
            double an = a0 * (un - w->u[i]) - a2 * w->v[i] - w->a[i];
            w->v[i] += 0.5 * dt * (w->a[i] + an);
            w->a[i] = an;
            w->u[i] = un;
        }
        for (size_t j = 0; j < nw; j++)
            if (!isfinite(w->P[j]))
                ST_ERROR(err, ST_ENAN, "time domain: contact force of wheel "
                         "%zu not finite at step %zu", j + 1, s);
        bed_rec_step(m, w, br);
        td_fixed_step(m, w->u, w->v, w->a, w->gl, x, fx);
        if (s >= n0) {
            size_t i = s - n0;
            for (size_t j = 0; j < nw; j++) {
                size_t at = j * nrec + i;
                res->force[at] = w->P[j];
                res->rail_u[at] = contact_w(m, w, j, w->u);
                res->rail_v[at] = contact_w(m, w, j, w->v);
                res->wheel_u[at] = w->z[j];
                res->bed_u[at] = bed_w(m, w, j);
                res->roughness[at] = w->r[j * ns + s];
            }
        }
    }
    return ST_OK;
}

int st_td_run(const st_case *c, const st_td_opts *o, st_td_result **out,
              st_error *err)
{
    *out = NULL;
    int st = check(c, o, err);
    if (st != ST_OK)
        return st;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    st_bed_modes *bed = NULL;
    st_vehicle *veh = NULL;
    td_model m = {0};
    td_work w = {0};
    td_fixed fx = {0};
    double *xy = NULL, *shape = NULL;
    st_td_result *res = calloc(1, sizeof *res);
    if (!res)
        ST_ERROR(err, ST_ENOMEM, "time domain: out of memory");
    /* the bed's modes, with their shapes at the slab points */
    size_t n_slab = 0;
    xy = malloc((2 * o->n_at + 1) * sizeof *xy);
    if (!xy)
        st = ST_ERROR_SET(err, ST_ENOMEM, "time domain: out of memory");
    for (size_t k = 0; st == ST_OK && k < o->n_at; k++)
        if (o->at[k].kind == ST_AT_SLAB) {
            double L = st_case_period(c);
            xy[2 * n_slab] = o->at[k].x - L * floor(o->at[k].x / L);
            xy[2 * n_slab + 1] = o->at[k].y;
            n_slab++;
        }
    if (st == ST_OK && c->slab.model != ST_BED_RIGID)
        st = st_bed_modes_at(c, 1, xy, n_slab, &bed, err);
    if (st == ST_OK && n_slab) {
        size_t nm = bed->n_modes, g0 = bed->n_grid - n_slab;
        shape = malloc(n_slab * (nm ? nm : 1) * sizeof *shape);
        if (!shape)
            st = ST_ERROR_SET(err, ST_ENOMEM, "time domain: out of memory");
        for (size_t i = 0; shape && i < nm; i++)
            for (size_t k = 0; k < n_slab; k++)
                shape[k + i * n_slab] = bed->grid_shape[g0 + k + i * bed->n_grid];
    }
    if (st == ST_OK)
        st = st_vehicle_alloc(c, &veh, err);
    st_td_opts ow = *o;
    size_t nw = st == ST_OK ? st_vehicle_n_wheels(veh) : 0, span = 0;
    if (st == ST_OK) {
        const double *sj = st_vehicle_wheel_offsets(veh);
        double lu = st_case_period(c), last = sj[nw - 1];
        span = (size_t)ceil(last / lu - 1e-9);
        ow.n_units = o->n_units + (int)span;
        w.nw = nw;
        w.s = sj;
        w.gl = (size_t)(o->n_units / 2) + span;
        w.gmin = w.gl - span;
        res->n_wheels = nw;
        res->wheel_s = malloc(nw * sizeof *res->wheel_s);
        if (!res->wheel_s)
            st = ST_ERROR_SET(err, ST_ENOMEM, "time domain: out of memory");
        else
            memcpy(res->wheel_s, sj, nw * sizeof *sj);
    }
    if (st == ST_OK)
        st = td_model_build(c, bed, &ow, &m, err);
    size_t n0 = (size_t)llround(o->run_in / o->dt) + 1;
    size_t nrec = (size_t)llround(o->duration / o->dt);
    size_t ns = n0 + nrec;
    if (st == ST_OK) {
        res->p0 = st_vehicle_static_load(veh);
        res->k_h = st_contact_stiffness(c, res->p0);
        res->n = nrec;
        res->dt = o->dt;
        res->n_dof = m.n;
        res->kl = m.kl;
        size_t nv = nrec * nw;
        res->force = malloc(nv * sizeof(double));
        res->rail_u = malloc(nv * sizeof(double));
        res->wheel_u = malloc(nv * sizeof(double));
        res->bed_u = malloc(nv * sizeof(double));
        res->roughness = malloc(nv * sizeof(double));
        res->rail_v = malloc(nv * sizeof(double));
        if (!res->force || !res->rail_u || !res->wheel_u || !res->bed_u ||
            !res->roughness || !res->rail_v) {
            ST_ERROR_SET(err, ST_ENOMEM, "time domain: out of memory (%zu "
                         "samples)", nv);
            st = ST_ENOMEM;
        }
    }
    if (st == ST_OK)
        st = factor(&m, &ow, &w, ns, err);
    if (st == ST_OK)
        st = roughness(c, o, res->p0, ns, nw, w.s, w.r, err);
    if (st == ST_OK)
        st = td_fixed_alloc(&m, c, o, shape, ns, c->vehicle.speed, res, &fx,
                            err);
    bed_rec br = {0};
    if (st == ST_OK &&
        bed_rec_alloc(&m, m.lu / (c->vehicle.speed * o->dt), &br) != ST_OK) {
        ST_ERROR_SET(err, ST_ENOMEM, "time domain: out of memory (bed power)");
        st = ST_ENOMEM;
    }
    if (st == ST_OK)
        st = integrate(c, o, &m, &w, ns, n0, res, &br, &fx, err);
    if (st == ST_OK && br.units > 0) {
        size_t nh = br.nfft / 2 + 1;
        res->bed_f = malloc(nh * sizeof *res->bed_f);
        res->bed_psd = malloc(nh * sizeof *res->bed_psd);
        if (!res->bed_f || !res->bed_psd) {
            ST_ERROR_SET(err, ST_ENOMEM, "time domain: out of memory");
            st = ST_ENOMEM;
        } else {
            double rate = c->vehicle.speed / m.lu; /* units per second */
            for (size_t q = 0; q < nh; q++) {
                res->bed_f[q] = (double)q / ((double)br.nfft * o->dt);
                res->bed_psd[q] = rate * br.acc[q] / (double)br.units;
            }
            res->n_bed = nh;
            res->bed_units = br.units;
        }
    }
    bed_rec_free(&br);
    td_fixed_free(&fx);
    free(xy), free(shape);
    work_free(&w);
    td_model_free(&m);
    st_bed_modes_free(bed);
    st_vehicle_free(veh);
    if (st != ST_OK) {
        st_td_result_free(res);
        return st;
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    res->seconds = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    *out = res;
    return ST_OK;
}
