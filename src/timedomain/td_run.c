/* src/timedomain/td_run.c — Newmark integration of the wheel moving over
 * the sliding window (docs/TIMEDOMAIN.md).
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
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <fftw3.h>
#include <lapacke.h>

#include "timedomain_impl.h"

st_td_opts st_td_defaults(void)
{
    return (st_td_opts){.dt = 5e-5, .n_el = 6, .n_units = 13, .end_units = 3,
                        .end_alpha = 400.0, .run_in = 0.25, .duration = 2.0,
                        .f_ref = 500.0, .rough_fmin = 2.0, .rough_fmax = 1500.0,
                        .seed = 1, .dynamic_only = 0};
}

void st_td_result_free(st_td_result *r)
{
    if (!r)
        return;
    free(r->force), free(r->rail_u), free(r->wheel_u), free(r->bed_u);
    free(r->bed_f), free(r->bed_psd), free(r->rail_v);
    free(r->roughness);
    free(r);
}

static int check(const st_case *c, const st_td_opts *o, st_error *err)
{
    if (c->vehicle.model != ST_VEHICLE_WHEEL)
        ST_ERROR(err, ST_EINVAL, "time domain: vehicle.model must be wheel "
                 "(one wheel on its primary suspension) in this version");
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
    return ST_OK;
}

/* The roughness r(x_w(t_n)) at the n_s steps (zero for a smooth rail). */
static int roughness(const st_case *c, const st_td_opts *o, double p0,
                     size_t ns, double *r, st_error *err)
{
    memset(r, 0, ns * sizeof *r);
    if (!(o->rough_fmax > 0.0))
        return ST_OK;
    double T = (double)ns * o->dt;
    size_t k0 = (size_t)ceil(o->rough_fmin * T), k1 = (size_t)floor(o->rough_fmax * T);
    if (k1 < k0)
        ST_ERROR(err, ST_EINVAL, "time domain: no roughness bin in %g-%g Hz",
                 o->rough_fmin, o->rough_fmax);
    size_t nk = k1 - k0 + 1;
    st_roughness *rg = NULL;
    double *sr = malloc(nk * sizeof *sr), *F = malloc(ns * sizeof *F);
    double complex *H = calloc(nk, sizeof *H);
    int st = (sr && F && H) ? st_roughness_alloc(c, &rg, err) : ST_ENOMEM;
    st_wheel_input wi;
    if (st == ST_OK)
        st = st_wheel_input_init(c, rg, p0, &wi, err);
    if (st == ST_OK) {
        for (size_t k = 0; k < nk; k++)
            sr[k] = st_wheel_input_psd(&wi, (double)(k0 + k) / T);
        st = st_time_history(T, k0, nk, sr, H, 1, o->seed, ns, r, F, err);
    } else if (st == ST_ENOMEM) {
        ST_ERROR_SET(err, st, "time domain: out of memory (roughness)");
    }
    st_roughness_free(rg);
    free(sr), free(F), free(H);
    return st;
}

/* Everything one run needs beside the model. */
typedef struct {
    int reference;             /* the band-LU path of before issue 10 */
    double *ab, *abs_;         /* reference: K_eff and K, LAPACK band LU */
    lapack_int *ipiv, *ipiv_s;
    td_solver se, ss;          /* K_eff and K, condensed Cholesky */
    td_csr mc;                 /* M and C without the pads, sparse rows */
    double *G;                 /* ncol columns of K_eff⁻¹ */
    size_t ncol, gb;           /* columns, first equation of the wheel block */
    double *u, *v, *a, *t1, *t2, *rhs, *r;
} td_work;

static void work_free(td_work *w)
{
    td_solver_free(&w->se), td_solver_free(&w->ss), td_csr_free(&w->mc);
    free(w->ab), free(w->abs_), free(w->ipiv), free(w->ipiv_s), free(w->G);
    free(w->u), free(w->v), free(w->a), free(w->t1), free(w->t2);
    free(w->rhs), free(w->r);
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
    w->gb = (size_t)(m->n_units / 2) * m->block;
    if (w->reference) {
        w->ab = calloc(ld * n, sizeof *w->ab);
        w->abs_ = calloc(ld * n, sizeof *w->abs_);
        w->ipiv = malloc(n * sizeof *w->ipiv);
        w->ipiv_s = malloc(n * sizeof *w->ipiv_s);
    }
    w->G = calloc(w->ncol * n, sizeof *w->G);
    w->u = calloc(n, sizeof *w->u);
    w->v = calloc(n, sizeof *w->v);
    w->a = calloc(n, sizeof *w->a);
    w->t1 = malloc(n * sizeof *w->t1);
    w->t2 = malloc(n * sizeof *w->t2);
    w->rhs = malloc(n * sizeof *w->rhs);
    w->r = malloc(nrec * sizeof *w->r);
    if ((w->reference && (!w->ab || !w->abs_ || !w->ipiv || !w->ipiv_s)) ||
        !w->G || !w->u || !w->v || !w->a || !w->t1 || !w->t2 || !w->rhs ||
        !w->r)
        ST_ERROR(err, ST_ENOMEM, "time domain: out of memory (%zu equations, "
                 "band %zu)", n, kl);
    double dt = o->dt;
    for (size_t k = 0; k <= m->nodes; k++)
        for (size_t d = 0; d < 2; d++)
            w->G[(2 * k + d) * n + w->gb + m->dof[k] + d] = 1.0;
    if (!w->reference) {
        int st = td_solver_build(m, 1.0, 2.0 / dt, 4.0 / (dt * dt), &w->se, err);
        if (st == ST_OK)
            st = td_solver_build(m, 1.0, 0.0, 0.0, &w->ss, err);
        if (st == ST_OK && td_csr_build(m, m->M, m->Cr, &w->mc) != ST_OK)
            ST_ERROR(err, ST_ENOMEM, "time domain: out of memory (%zu "
                     "equations)", n);
        for (size_t k = 0; st == ST_OK && k < w->ncol; k++)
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
    if (LAPACKE_dgbtrs(LAPACK_COL_MAJOR, 'N', N, L, L, (lapack_int)w->ncol,
                       w->ab, LD, w->ipiv, w->G, N) != 0)
        ST_ERROR(err, ST_ESING, "time domain: back-substitution failed");
    return ST_OK;
}

/* Element of the wheel block holding x (from its fastener 0), its shape
 * functions and the column indices of its four DOFs. */
static void locate(const td_model *m, double x, size_t *k, double N[4],
                   size_t col[4])
{
    while (*k + 1 < m->nodes && x >= m->xn[*k + 1])
        (*k)++;
    double len = m->xn[*k + 1] - m->xn[*k];
    td_shape(len, 12.0 * m->ei / (m->kga * len * len), x - m->xn[*k], N);
    for (int i = 0; i < 4; i++)
        col[i] = 2 * (*k) + (size_t)i;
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

static double contact_w(const td_model *m, const td_work *w, const double *u,
                        const double N[4], const size_t col[4])
{
    double s = 0.0;
    for (int i = 0; i < 4; i++)
        s += N[i] * u[w->gb + m->dof[col[i] / 2] + col[i] % 2];
    return s;
}

/* Bed displacement under the fastener nearest to x in the wheel block. */
static double bed_w(const td_model *m, const td_work *w, double x)
{
    if (m->n_modes == 0)
        return 0.0;
    int jb = 0;
    double best = INFINITY;
    for (int j = 0; j <= m->nf; j++) {
        double xf = j < m->nf ? m->xn[m->fnode[j]] : m->lu;
        if (fabs(xf - x) < best)
            best = fabs(xf - x), jb = j;
    }
    size_t b = w->gb + (jb == m->nf ? m->block : 0);
    int j = jb == m->nf ? 0 : jb;
    double s = 0.0;
    for (size_t i = 0; i < m->n_modes; i++)
        s += m->phi[(size_t)j * m->n_modes + i] * w->u[b + m->q0 + i];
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

static int integrate(const st_case *c, const st_td_opts *o, const td_model *m,
                     td_work *w, size_t ns, size_t n0, st_td_result *res,
                     bed_rec *br, st_error *err)
{
    size_t n = m->n, k = 0, col[4];
    lapack_int N_ = (lapack_int)n, L = (lapack_int)m->kl;
    lapack_int LD = (lapack_int)(3 * m->kl + 1);
    double dt = o->dt, a0 = 4.0 / (dt * dt), a1 = 2.0 / dt, a2 = 4.0 / dt;
    double vel = c->vehicle.speed, Nf[4], kh = res->k_h;
    double p0 = o->dynamic_only ? 0.0 : res->p0;
    double mw = 0.5 * c->vehicle.wheelset_mass, k1 = c->vehicle.primary_stiffness;
    double c1 = c->vehicle.primary_damping, kw = k1 + a1 * c1 + a0 * mw;
    double x0 = st_case_fastener_x(c, 0);
    double x = fmod(c->vehicle.wheel_x - x0, m->lu);
    if (x < 0)
        x += m->lu;
    /* static equilibrium under P_0 at the start */
    locate(m, x, &k, Nf, col);
    memset(w->rhs, 0, n * sizeof *w->rhs);
    for (int i = 0; i < 4; i++)
        w->rhs[w->gb + m->dof[col[i] / 2] + col[i] % 2] += Nf[i] * p0;
    if (!w->reference)
        td_solver_solve(&w->ss, w->rhs);
    else if (LAPACKE_dgbtrs(LAPACK_COL_MAJOR, 'N', N_, L, L, 1, w->abs_, LD,
                            w->ipiv_s, w->rhs, N_) != 0)
        ST_ERROR(err, ST_ESING, "time domain: static solve failed");
    memcpy(w->u, w->rhs, n * sizeof *w->u);
    double z = contact_w(m, w, w->u, Nf, col) + p0 / kh - w->r[0];
    double zv = 0.0, za = 0.0, fw = p0 + k1 * z;
    for (size_t s = 1; s < ns; s++) {
        x += vel * dt;
        if (x >= m->lu) {
            shift(m, w);
            bed_rec_shift(m, br, dt, s >= n0);
            x -= m->lu;
            k = 0;
        }
        locate(m, x, &k, Nf, col);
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
        double wf = contact_w(m, w, w->rhs, Nf, col), g = 0.0;
        const double *Gc[4];
        for (int i = 0; i < 4; i++)
            Gc[i] = w->G + col[i] * n;
        for (int i = 0; i < 4; i++)
            g += Nf[i] * contact_w(m, w, Gc[i], Nf, col);
        double rw = fw + mw * (a0 * z + a2 * zv + za) + c1 * (a1 * z + zv);
        double P = kh * (rw / kw - wf + w->r[s]) / (1.0 + kh / kw + kh * g);
        double zn = (rw - P) / kw, zan = a0 * (zn - z) - a2 * zv - za;
        zv += 0.5 * dt * (za + zan);
        za = zan;
        z = zn;
        for (size_t i = 0; i < n; i++) {
            double un = w->rhs[i] + P * (Nf[0] * Gc[0][i] + Nf[1] * Gc[1][i] +
                                         Nf[2] * Gc[2][i] + Nf[3] * Gc[3][i]);
            double an = a0 * (un - w->u[i]) - a2 * w->v[i] - w->a[i];
            w->v[i] += 0.5 * dt * (w->a[i] + an);
            w->a[i] = an;
            w->u[i] = un;
        }
        if (!isfinite(P))
            ST_ERROR(err, ST_ENAN, "time domain: contact force not finite at "
                     "step %zu", s);
        bed_rec_step(m, w, br);
        if (s >= n0) {
            size_t i = s - n0;
            res->force[i] = P;
            res->rail_u[i] = contact_w(m, w, w->u, Nf, col);
            res->rail_v[i] = contact_w(m, w, w->v, Nf, col);
            res->wheel_u[i] = z;
            res->bed_u[i] = bed_w(m, w, x);
            res->roughness[i] = w->r[s];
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
    st_td_result *res = calloc(1, sizeof *res);
    if (!res)
        ST_ERROR(err, ST_ENOMEM, "time domain: out of memory");
    if (c->slab.model != ST_BED_RIGID)
        st = st_bed_modes_for_case(c, 1, &bed, err);
    if (st == ST_OK)
        st = st_vehicle_alloc(c, &veh, err);
    if (st == ST_OK)
        st = td_model_build(c, bed, o, &m, err);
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
        res->force = malloc(nrec * sizeof(double));
        res->rail_u = malloc(nrec * sizeof(double));
        res->wheel_u = malloc(nrec * sizeof(double));
        res->bed_u = malloc(nrec * sizeof(double));
        res->roughness = malloc(nrec * sizeof(double));
        res->rail_v = malloc(nrec * sizeof(double));
        if (!res->force || !res->rail_u || !res->wheel_u || !res->bed_u ||
            !res->roughness || !res->rail_v) {
            ST_ERROR_SET(err, ST_ENOMEM, "time domain: out of memory (%zu "
                         "samples)", nrec);
            st = ST_ENOMEM;
        }
    }
    if (st == ST_OK)
        st = factor(&m, o, &w, ns, err);
    if (st == ST_OK)
        st = roughness(c, o, res->p0, ns, w.r, err);
    bed_rec br = {0};
    if (st == ST_OK &&
        bed_rec_alloc(&m, m.lu / (c->vehicle.speed * o->dt), &br) != ST_OK) {
        ST_ERROR_SET(err, ST_ENOMEM, "time domain: out of memory (bed power)");
        st = ST_ENOMEM;
    }
    if (st == ST_OK)
        st = integrate(c, o, &m, &w, ns, n0, res, &br, err);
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
