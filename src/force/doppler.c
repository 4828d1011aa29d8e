/* src/force/doppler.c — the moving-load Green's function of the
 * periodic track (after Sheng, Jones & Thompson 2005): the Doppler
 * correction of the moving formulation's receptance harmonics.
 *
 * A force e^{iΩt} riding at x = X_j + vt is, at frequency ω, the travelling
 * wave (1/v) e^{−iκ(x − X_j)}, κ = (ω − Ω)/v, whose response is
 * e^{−iκx} p(x; κ, ω), p periodic in x (st_wave_load_response).  Seen from
 * wheel k riding at X_k + vt the response is
 *     Σ_m e^{i(Ω + mω_L)t} B^{kj}_m(Ω),
 *     B^{kj}_m(Ω) = (1/2π) ∫ dκ e^{−iκ(X_k − X_j)} e^{i2πmX_k/L} p_m(κ, Ω + vκ),
 * p_m the Fourier coefficients of p over the period.  At ω = Ω (no Doppler
 * shift) the integral is the quasi-stationary a_m(Ω) that moving.c computes
 * exactly from point receptances, so only the difference is integrated here:
 *     B_m = a_m + (1/2π) ∫ dκ e^{..} [p_m(κ, Ω + vκ) − p_m(κ, Ω)].
 * Its integrand falls off faster than either term (the free rail's
 * κ^{-2} tail cancels), and is cut at |κ| ≤ κ_max (docs/MOVING.md gives the
 * convergence).
 *
 * The κ-integral is a trapezoidal sum on the frequency grid itself:
 * ω_i = (i + ½)δ and κ_q = (ω_i − Ω_k)/v = q·2πδ/v, so every lattice point
 * (q, i) is one travelling-wave solve at a grid frequency, used once for
 * the moving term of Ω_{i−q} and once for the quasi-stationary term of Ω_i.
 * The sum's error is that of a ring of v/δ = m_sub·L_u: the load's images
 * m_sub units away, which the track's waves reach damped by m_sub times
 * their decay per unit (≥ 4.6 dB per unit on the reference track: 70 dB).
 *
 * A row solves only the κ its terms use (row_columns: on a refined
 * lattice, one residue in r for the rows between the kept Ω), and on a
 * mirror-symmetric cell only κ ≥ 0 (cell_symmetric, row_samples).
 *
 * Rows of the lattice are solved in fixed chunks, in parallel; each chunk
 * accumulates into its own buffer, added to the result in chunk order: the
 * same sums in the same order whatever the number of threads. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <complex.h>
#include <cblas.h>
#include <fftw3.h>

#include "first_error.h"
#include "force_impl.h"
#include "../track/track_impl.h"

#define CHUNK 16 /* lattice rows per chunk (bed power; the correction's
                  * block_rows) */
/* The correction's block: CHUNK sk rows, at most CHUNK_MAX.  Each chunk
 * adds a buffer of its rows ± Q sk Ω into the result, so with a thinned
 * lattice (sk > 1) a chunk of CHUNK rows spent 5× more on that sum than
 * on its terms (the narrow band at 0.05 Hz, sk = 21); CHUNK sk rows keep
 * the sum below a third of them (and chunk_blocks groups blocks). */
#define CHUNK_MAX 256
/* The lattice's ring, in units: its images are this far away, where the
 * slowest wave of the reference track has decayed by ≥ 55 dB (4.6 dB per
 * unit near the pinned–pinned frequency, docs/MOVING.md). */
#define DOPPLER_RING_MIN 12
/* ... and in metres, for thinning a longer ring: 12 units of the
 * reference track (6.5 m); the track's waves decay per metre, and a track
 * of short units (the smeared track of tests/test_moving.c, 0.29 m) needs
 * far more than 12 of them. */
#define DOPPLER_RING_MIN_M 78.0

typedef struct {
    const st_track *t;
    double speed, delta, dk, period, phi;
    const double *x0;
    size_t nw, ni, n_rows;
    int N, n_xi, Q;
    long sk;            /* lattice rows per κ step (the ring thinned) */
    size_t block;       /* lattice rows per block: the p_m held at once */
    size_t chunk;       /* lattice rows per chunk (whole blocks): the unit
                         * of the parallel loop and of its row buffer */
    long r, off;        /* refined lattice: Ω kept every r-th row from off */
    int sub;            /* 1: rows that are no kept Ω solve only the κ
                         * their moving terms use (row_columns) */
    int mirror;         /* 1: the cell is symmetric about c (cell_symmetric):
                         * p(x; −κ) = p(2c − x; κ) */
    double xs;          /* the sample grid xs + qL/n_xi (symmetric about c
                         * when mirror; 0 otherwise) */
    double complex *gph; /* nm: e^{−i2πm xs/L}/n_xi, the grid's shift to
                          * x = 0 and the transform's scale */
    double complex *ph; /* nm × nw: e^{i2πmX_a/L} */
    size_t nu;          /* distinct wheel separations X_a − X_b */
    int *pair;          /* nw²: the separation of pair (a, b) */
    double complex *eq; /* nk × nu: (δ/v) e^{−iκ_q Δ_u} */
    const unsigned char *need; /* per kept Ω: 0 = not wanted (a band-limited
                                * solve); NULL: every kept Ω */
    int *neg;           /* nu: the separation −Δ_u (with the mirror; NULL:
                         * the quasi-stationary product in full) */
    double complex *mph; /* nm: e^{−i4πmc/L}, p_m(−κ) = mph_m p_{−m}(κ) */
    const unsigned char *jk; /* per kept Ω: the step j of its sub-ring (its
                              * columns q ≡ 0 mod j, weight j: a ring j
                              * times shorter, sub_step); NULL: 1 */
    const int *qk;      /* per kept Ω: its own κ range |q| ≤ qk (≤ Q; the
                         * automatic κ range per Ω, kappa_columns); NULL: Q */
} dop;

static size_t nmh(const dop *d) { return (size_t)(4 * d->N + 1); }

static long floor_div(long a, long b)
{
    return a >= 0 ? a / b : -((-a + b - 1) / b);
}

static long gcd(long a, long b)
{
    a = a < 0 ? -a : a, b = b < 0 ? -b : b;
    while (b) {
        long t = a % b;
        a = b, b = t;
    }
    return a;
}

/* The centre c of the unit's fasteners, about which a symmetric cell is
 * mirrored (cell_symmetric, the correction's and the bed power's
 * mirror). */
static double fastener_centre(const st_case *c)
{
    return 0.5 * (st_case_fastener_x(c, 0) +
                  st_case_fastener_x(c, c->slab.fasteners - 1));
}

/* The phases of the Fourier coefficients over the period of a field
 * sampled on the grid xs + zL/n_xi, |m| ≤ 2N: g_m = e^{−i2πm xs/L}/n_xi
 * (the grid's shift to x = 0 and the transform's scale), and, for a cell
 * mirrored about c, mph_m = e^{−i4πmc/L}: p(x; −κ) = p(2c − x; κ) makes
 * p_m(−κ) = mph_m p_{−m}(κ) (tests/test_bed_power_mirror.c,
 * tests/test_doppler_mirror.c).  mph may be NULL. */
static void grid_phases(int N, double xs, double cc, double L, int n_xi,
                        double complex *g, double complex *mph)
{
    for (int m = -2 * N; m <= 2 * N; m++) {
        g[m + 2 * N] = cexp(-I * 2.0 * M_PI * m * xs / L) / n_xi;
        if (mph)
            mph[m + 2 * N] = cexp(-I * 4.0 * M_PI * m * cc / L);
    }
}

/* p_m, m = −2N..2N, of one transformed column ft (n_xi ≥ 4N + 1 points):
 * the transform's rows n_xi + m (m < 0) and m (m ≥ 0), as two runs (the
 * modulo per entry was 4 % of the Green's row), times g (grid_phases). */
static void transform_coefficients(const double complex *ft, size_t nx,
                                   const double complex *g, int N,
                                   double complex *out)
{
    size_t h = (size_t)(2 * N), nm = (size_t)(4 * N + 1);
    for (size_t mi = 0; mi < h; mi++)
        out[mi] = g[mi] * ft[nx - h + mi];
    for (size_t mi = h; mi < nm; mi++)
        out[mi] = g[mi] * ft[mi - h];
}

/* The coefficients of −κ from those of κ on a mirrored cell:
 * out_m = mph_m src_{−m}. */
static void mirror_coefficients(const double complex *mph,
                                const double complex *src, size_t nm,
                                double complex *out)
{
    for (size_t mi = 0; mi < nm; mi++)
        out[mi] = mph[mi] * src[nm - 1 - mi];
}

/* A chunk's buffer holds the kept Ω_k of rows [k0, k0 + span) only, each
 * nm × nu (on a refined lattice 1 row in r: the slices of every row were
 * r times the memory: 71.6 MB peak for the 20–200 Hz run at 1 Hz on a
 * lattice of r = 5, sk = 4, above the memory estimate's limit of 1.5x,
 * 69 MB; 51.1 MB with the kept slices only). */
static size_t buf_slots(const dop *d, size_t span)
{
    return span / (size_t)d->r + 1;
}

static double complex *buf_slice(const dop *d, double complex *buf, long k0,
                                 long k)
{
    long j0 = -floor_div(d->off - k0, d->r); /* the first kept index ≥ k0 */
    return buf + (size_t)((k - d->off) / d->r - j0) * nmh(d) * d->nu;
}

/* Per-thread resources: the samples' travelling-wave responses and their
 * Fourier coefficients over the period. */
typedef struct {
    st_rec_ws *ws;
    st_point *pts;
    double *kap;
    double complex *u, *ft; /* n_xi × nk */
    double complex *phase;  /* 6 n_xi */
    double complex *cm;     /* block × nk × nm: p_m of the block's rows */
    double complex *buf;    /* the kept Ω of chunk + 2Q sk rows, nm × nu */
    double complex *qs;     /* nu × (2N + 1): the mirrored product's half */
    fftw_plan plan;
    fftw_plan plan1;        /* one column (the sub-lattice rows) */
    fftw_plan plan_half;    /* the Q + 1 columns κ ≥ 0 (a mirrored row) */
    unsigned char *used;    /* 2 nk: the columns a row uses, and those it
                             * solves (a band-limited lattice) */
    size_t solved;          /* travelling-wave solves (κ columns) so far */
} dop_ws;

static void ws_free(dop_ws *w)
{
    st_rec_ws_free(w->ws);
    free(w->pts), free(w->kap), free(w->cm), free(w->buf), free(w->phase);
    free(w->qs);
    free(w->used);
#pragma omp critical(st_fftw_planner)
    {
        if (w->plan)
            fftw_destroy_plan(w->plan);
        if (w->plan1)
            fftw_destroy_plan(w->plan1);
        if (w->plan_half)
            fftw_destroy_plan(w->plan_half);
    }
    fftw_free(w->u), fftw_free(w->ft);
}

static int ws_alloc(const dop *d, dop_ws *w, st_error *err)
{
    size_t nk = (size_t)(2 * d->Q + 1), nx = (size_t)d->n_xi;
    memset(w, 0, sizeof *w);
    w->ws = st_rec_ws_alloc(d->t, nx);
    w->pts = malloc(nx * sizeof *w->pts);
    w->kap = malloc(nk * sizeof *w->kap);
    w->phase = malloc(st_wave_load_scratch(d->t, nx, nk) * sizeof *w->phase);
    w->u = fftw_malloc(nx * nk * sizeof *w->u);
    w->ft = fftw_malloc(nx * nk * sizeof *w->ft);
    w->cm = malloc(d->block * nk * nmh(d) * sizeof *w->cm);
    w->buf = malloc(buf_slots(d, d->chunk + 2 * (size_t)d->Q * (size_t)d->sk) *
                    nmh(d) * d->nu * sizeof *w->buf);
    w->used = malloc(2 * nk);
    w->qs = malloc(d->nu * (size_t)(2 * d->N + 1) * sizeof *w->qs);
    if (!w->ws || !w->pts || !w->kap || !w->u || !w->ft || !w->cm || !w->buf ||
        !w->phase || !w->used || !w->qs)
        return ST_ERROR_SET(err, ST_ENOMEM, "Doppler correction: out of memory");
    int n = d->n_xi;
#pragma omp critical(st_fftw_planner)
    w->plan = fftw_plan_many_dft(1, &n, (int)nk, (fftw_complex *)w->u, NULL, 1,
                                 n, (fftw_complex *)w->ft, NULL, 1, n,
                                 FFTW_FORWARD, FFTW_ESTIMATE);
#pragma omp critical(st_fftw_planner)
    w->plan1 = fftw_plan_dft_1d(n, (fftw_complex *)w->u, (fftw_complex *)w->ft,
                                FFTW_FORWARD, FFTW_ESTIMATE | FFTW_UNALIGNED);
    /* planned on the arrays it runs on (SIMD codelets where they are
     * aligned; the unaligned plan took twice the instructions) */
    size_t c0 = (size_t)d->Q * nx;
#pragma omp critical(st_fftw_planner)
    w->plan_half = fftw_plan_many_dft(1, &n, d->Q + 1,
                                      (fftw_complex *)(w->u + c0), NULL, 1, n,
                                      (fftw_complex *)(w->ft + c0), NULL, 1,
                                      n, FFTW_FORWARD, FFTW_ESTIMATE);
    if (!w->plan || !w->plan1 || !w->plan_half)
        return ST_ERROR_SET(err, ST_EINVAL, "Doppler correction: FFTW could "
                            "not plan a transform of %d points", n);
    for (int q = 0; q < n; q++)
        w->pts[q] = (st_point){d->xs + d->period * q / n, ST_RAIL_LEFT};
    for (int q = -d->Q; q <= d->Q; q++)
        w->kap[q + d->Q] = q * d->dk;
    return ST_OK;
}

/* Is lattice row i a kept Ω (an Ω_k of the output grid, and wanted)? */
static int kept_row(const dop *d, long i)
{
    return i >= d->off && i < (long)d->ni && (i - d->off) % d->r == 0 &&
           (!d->need || d->need[(i - d->off) / d->r]);
}

/* The sub-ring step j of kept row i's Ω (1: the lattice's whole ring): it
 * sums the columns q ≡ 0 (mod j) with weight j, a trapezoidal sum on the
 * κ step j dk, whose ring is j times shorter and a subset of the
 * lattice's points (docs/MOVING.md, "Session 10: a ring per Ω"). */
static long sub_step(const dop *d, long i)
{
    return d->jk ? (long)d->jk[(i - d->off) / d->r] : 1;
}

/* The κ range |q| ≤ sub_top of kept row i's Ω, in columns (its own
 * automatic range, docs/MOVING.md "Session 10: a κ range per Ω"; Q: the
 * lattice's). */
static long sub_top(const dop *d, long i)
{
    return d->qk ? (long)d->qk[(i - d->off) / d->r] : (long)d->Q;
}

/* Is column q on the sub-ring of kept row i's Ω and inside its κ range? */
static int on_sub_ring(const dop *d, long i, long q)
{
    return q % sub_step(d, i) == 0 && labs(q) <= sub_top(d, i);
}

/* Does row i (kept: kept_row(i)) use column q: a quasi-stationary term of
 * its own Ω whose moving partner, row i + q sk, is in the lattice, a
 * moving term of Ω_{i − q sk}, or a mirrored one (*mir)? */
static int column_used(const dop *d, long li, int kept, long q, int *mir)
{
    long sk = d->sk, half = d->phi != 0.0;
    long km = q * sk - li - half, kv = li - q * sk;
    /* each Ω reads the columns of its sub-ring and κ range only (sub_step,
     * sub_top; the mirrored term of Ω_km is its column −q) */
    *mir = km >= 0 && kept_row(d, km) && on_sub_ring(d, km, q);
    return (kept && q * sk < (long)d->n_rows - li && on_sub_ring(d, li, q)) ||
           (kept_row(d, kv) && on_sub_ring(d, kv, q)) || *mir;
}

/* The columns q row i needs (the reference path: all of them): those of
 * its quasi-stationary terms (a kept Ω whose moving partner, row
 * i + q sk, is in the lattice), its moving terms (the kept Ω_k,
 * k = i − q sk) and its mirrored ones (k = q sk − i − ½ on the grid
 * (i + ½)δ); their hull [q0, q0 + (nq − 1) step].  A refined lattice's row
 * between the kept Ω needs one residue, q sk ≡ i − off (mod r), its
 * mirrored terms included (below): the sub-lattice in steps of r.  The rows at
 * the top of the lattice, above the last Ω, need only the κ that reach
 * back into the band. */
static void row_columns(const dop *d, size_t i, long *q0, long *step,
                        size_t *nq)
{
    long li = (long)i, half = d->phi != 0.0;
    *q0 = -d->Q, *step = 1, *nq = (size_t)(2 * d->Q + 1);
    if (!d->sub)
        return;
    int kept = kept_row(d, li), mirrored = 0;
    long qa = d->Q + 1, qb = -d->Q - 1, g = 0;
    for (long q = -d->Q; q <= d->Q; q++) {
        int mir;
        if (column_used(d, li, kept, q, &mir)) {
            qa = q < qa ? q : qa;
            qb = q;
            g = gcd(g, q - qa);
        }
        mirrored |= mir;
    }
    if (qa > qb) {
        *nq = 0;
        return;
    }
    *q0 = qa;
    if (d->jk || d->qk) {
        /* sub-rings or κ ranges per Ω: the used columns' hull and common
         * step (a kept row whose Ω takes the sub-ring of step j and whose
         * neighbours' moving terms lie on multiples of j: step j; a row
         * between the kept Ω of a refined lattice: a multiple of r) */
        *step = g > 0 ? g : 1;
        *nq = (size_t)((qb - qa) / *step + 1);
        return;
    }
    /* a mirrored term of row i reaches Ω_k, k = q sk − i − half: on the
     * residue q ≡ i + half + off, that of its moving terms when
     * 2 off + half ≡ 0 (mod r), as lattice_refine places off (the
     * parametric lattice's rows below its κ reach, Q of them, are all
     * mirrored) */
    if (mirrored && (2 * d->off + half) % d->r == 0)
        mirrored = 0;
    if (d->r > 1 && !kept && !mirrored) {
        /* the moving terms' residue: (i − q sk − off) ≡ 0 (mod r), one q
         * in r (gcd(r, sk) = 1, lattice_thin) */
        long q = qa;
        while (q < qa + d->r && ((li - q * d->sk - d->off) % d->r + d->r) %
                                        d->r != 0)
            q++;
        *q0 = q;
        *step = d->r;
    }
    *nq = *q0 > qb ? 0 : (size_t)((qb - *q0) / *step + 1);
}

/* Does row_samples solve κ ≥ 0 only for these columns (row_columns)? */
static int row_mirrored(const dop *d, long q0, long step)
{
    return d->mirror && d->mph && q0 < 0 && (2 * q0) % step == 0;
}

/* p(x_q; κ) for the row's columns c = 0..nq−1, κ = (q0 + c step) dk, into
 * w->u (n_xi × nk): with the mirror, a row whose columns reach below κ = 0
 * and are symmetric about it (row_mirrored: step 1, or 2 q0 ≡ 0 mod step,
 * the rows between the kept Ω of a lattice refined twice) solves κ ≥ 0
 * only, up to max(qb, −q0): row_coefficients takes κ < 0 from their
 * coefficients. */
static int row_samples(const dop *d, dop_ws *w, double f, long q0, long step,
                       size_t nq, st_error *err)
{
    size_t nx = (size_t)d->n_xi;
    if (!row_mirrored(d, q0, step)) {
        w->solved += nq;
        return st_wave_load_periodic(d->t, f, (double)q0 * d->dk,
                                     (double)step * d->dk, nq, w->pts, nx,
                                     w->ws, w->u, w->phase, err);
    }
    long qb = q0 + ((long)nq - 1) * step, qm = qb > -q0 ? qb : -q0;
    long qs = q0 + step * ((-q0 + step - 1) / step); /* the first q ≥ 0 */
    /* κ_qs .. κ_qm at columns (qs − q0)/step .. (qm − q0)/step (≤ 2Q:
     * inside w->u) */
    w->solved += (size_t)((qm - qs) / step + 1);
    return st_wave_load_periodic(d->t, f, (double)qs * d->dk,
                                 (double)step * d->dk,
                                 (size_t)((qm - qs) / step + 1), w->pts, nx,
                                 w->ws, w->u + (size_t)((qs - q0) / step) * nx,
                                 w->phase, err);
}

/* p_m of one solved column c of w->ft into column q of cm (the scale
 * 1/n_xi in d->gph: its division per entry was two). */
static void column_coefficients(const dop *d, const dop_ws *w, size_t c,
                                long q, double complex *cm)
{
    size_t nx = (size_t)d->n_xi;
    transform_coefficients(w->ft + c * nx, nx, d->gph, d->N,
                           cm + (size_t)(q + d->Q) * nmh(d));
}

/* row_coefficients of a band-limited lattice (d->need): the wanted Ω are
 * scattered (the band's residues modulo f_L), so a row's columns are
 * not one run but several: each run of the columns it uses (folded onto
 * κ ≥ 0 with the mirror; in steps of r between the kept Ω of a refined
 * lattice) is one travelling-wave solve at the row's frequency (whose
 * set-up the workspace keeps), and only the used columns are
 * transformed. */
static int row_coefficients_band(const dop *d, dop_ws *w, size_t i,
                                 double complex *cm, st_error *err)
{
    size_t nx = (size_t)d->n_xi, nk = (size_t)(2 * d->Q + 1);
    long li = (long)i, Q = d->Q;
    int kept = kept_row(d, li), mir, any = 0;
    unsigned char *used = w->used, *solve = w->used + nk;
    for (long q = -Q; q <= Q; q++) {
        used[q + Q] = (unsigned char)column_used(d, li, kept, q, &mir);
        any |= used[q + Q];
    }
    if (!any)
        return ST_OK;
    for (long q = -Q; q <= Q; q++)
        solve[q + Q] = d->mirror ? q >= 0 && (used[q + Q] || used[-q + Q])
                                 : used[q + Q];
    double f = ((double)i + d->phi) * d->delta;
    if (f == 0.0)
        f = st_freq_static(d->delta); /* the static row, just above 0 */
    /* a refined lattice's row between the kept Ω uses one residue of q
     * (two, folded with the mirror): its runs are taken in steps of r,
     * solved into w->ft (free until the transforms) and scattered (one
     * solve per used column was the band path's cost on such a lattice) */
    long s = d->r > 1 && !kept ? d->r : 1;
    for (long c0 = 0; c0 < s; c0++)
        for (long q = -Q + c0; q <= Q;) {
            if (!solve[q + Q]) {
                q += s;
                continue;
            }
            long q1 = q;
            while (q1 + s <= Q && solve[q1 + s + Q])
                q1 += s;
            size_t n = (size_t)((q1 - q) / s + 1);
            double complex *dst = s == 1 ? w->u + (size_t)(q + Q) * nx : w->ft;
            w->solved += n;
            int rc = st_wave_load_periodic(d->t, f, (double)q * d->dk,
                                           (double)s * d->dk, n, w->pts, nx,
                                           w->ws, dst, w->phase, err);
            if (rc != ST_OK)
                return rc;
            for (size_t j = 0; s > 1 && j < n; j++)
                memcpy(w->u + (size_t)(q + (long)j * s + Q) * nx, dst + j * nx,
                       nx * sizeof *dst);
            q = q1 + s;
        }
    for (long q = -Q; d->mirror && q < 0; q++)
        if (used[q + Q]) {
            const double complex *src = w->u + (size_t)(-q + Q) * nx;
            double complex *dst = w->u + (size_t)(q + Q) * nx;
            for (size_t z = 0; z < nx; z++)
                dst[z] = src[nx - 1 - z];
        }
    for (long q = -Q; q <= Q; q++)
        if (used[q + Q]) {
            size_t c = (size_t)(q + Q);
            fftw_execute_dft(w->plan1, (fftw_complex *)(w->u + c * nx),
                             (fftw_complex *)(w->ft + c * nx));
            column_coefficients(d, w, c, q, cm);
        }
    return ST_OK;
}

/* The coefficients of a mirrored row (row_mirrored): the solved κ ≥ 0
 * transformed (Q + 1 columns in one plan on a kept row), and
 * p_m(−κ) = mph_m p_{−m}(κ) for κ < 0 (the transforms of the mirrored
 * samples were as many again; tests/test_bed_power_mirror.c checks the
 * identity). */
static void mirrored_coefficients(const dop *d, dop_ws *w, long q0,
                                  long step, size_t nq, double complex *cm)
{
    size_t nx = (size_t)d->n_xi, nm = nmh(d);
    long qb = q0 + ((long)nq - 1) * step, qm = qb > -q0 ? qb : -q0;
    long qs = q0 + step * ((-q0 + step - 1) / step); /* the first q ≥ 0 */
    if (step == 1 && q0 == -d->Q && qm == d->Q) {
        size_t c0 = (size_t)d->Q * nx;
        fftw_execute_dft(w->plan_half, (fftw_complex *)(w->u + c0),
                         (fftw_complex *)(w->ft + c0));
    } else
        for (long q = qs; q <= qm; q += step) {
            size_t c = (size_t)((q - q0) / step) * nx;
            fftw_execute_dft(w->plan1, (fftw_complex *)(w->u + c),
                             (fftw_complex *)(w->ft + c));
        }
    for (long q = qs; q <= qm; q += step)
        column_coefficients(d, w, (size_t)((q - q0) / step), q, cm);
    for (long q = q0; q < 0; q += step)
        mirror_coefficients(d->mph, cm + (size_t)(-q + d->Q) * nm, nm,
                            cm + (size_t)(q + d->Q) * nm);
}

/* p_m(κ_q, ω_i) for the row's columns q (row_columns; every other column
 * of cm is left unset: no term reads it) and |m| ≤ 2N into cm (nk × nm),
 * origin x = 0. */
static int row_coefficients(const dop *d, dop_ws *w, size_t i,
                            double complex *cm, st_error *err)
{
    if (d->need)
        return row_coefficients_band(d, w, i, cm, err);
    size_t nx = (size_t)d->n_xi, nq;
    long q0, step;
    row_columns(d, i, &q0, &step, &nq);
    if (nq == 0)
        return ST_OK;
    double f = ((double)i + d->phi) * d->delta;
    if (f == 0.0)
        f = st_freq_static(d->delta); /* the static row, just above 0 */
    int rc = row_samples(d, w, f, q0, step, nq, err);
    if (rc != ST_OK)
        return rc;
    if (row_mirrored(d, q0, step)) {
        mirrored_coefficients(d, w, q0, step, nq, cm);
        return ST_OK;
    }
    if (nq == (size_t)(2 * d->Q + 1))
        fftw_execute_dft(w->plan, (fftw_complex *)w->u, (fftw_complex *)w->ft);
    else
        for (size_t c = 0; c < nq; c++)
            fftw_execute_dft(w->plan1, (fftw_complex *)(w->u + c * nx),
                             (fftw_complex *)(w->ft + c * nx));
    for (size_t c = 0; c < nq; c++)
        column_coefficients(d, w, c, q0 + (long)c * step, cm);
    return ST_OK;
}

/* Is the cell mirror-symmetric about its fasteners' centre c,
 * p(x; −κ) = p(2c − x; κ)?  An exact identity of a symmetric cell, checked
 * on the grid *xs + qL/n_xi symmetric about c at two frequencies and two
 * wavenumbers to 1e-9 of the largest response; an asymmetric cell (slab,
 * bed or fasteners) fails it by far more.  *xs is set to that grid's
 * start; *sym to the answer. */
#define MIRROR_TOL 1e-9
static int cell_symmetric(const st_track *t, int n_xi, double *xs, int *sym,
                          st_error *err)
{
    static const double f_try[2] = {31.7, 613.0}, k_try[2] = {0.77, 3.1};
    const st_case *c = st_track_case(t);
    double L = st_case_period(c);
    double cc = fastener_centre(c);
    *xs = cc - 0.5 * L * (double)(n_xi - 1) / (double)n_xi;
    size_t nx = (size_t)n_xi;
    st_rec_ws *ws = st_rec_ws_alloc(t, nx);
    st_point *pts = malloc(nx * sizeof *pts);
    double complex *u = malloc(2 * nx * sizeof *u);
    double complex *sc = malloc(st_wave_load_scratch(t, nx, 2) * sizeof *sc);
    int rc = ws && pts && u && sc ? ST_OK
             : ST_ERROR_SET(err, ST_ENOMEM, "moving-load Green's function: "
                            "out of memory");
    *sym = 1;
    for (size_t q = 0; rc == ST_OK && q < nx; q++)
        pts[q] = (st_point){*xs + L * (double)q / (double)nx, ST_RAIL_LEFT};
    for (int a = 0; rc == ST_OK && *sym && a < 2; a++)
        for (int b = 0; rc == ST_OK && *sym && b < 2; b++) {
            rc = st_wave_load_periodic(t, f_try[a], -k_try[b], 2.0 * k_try[b],
                                       2, pts, nx, ws, u, sc, err);
            double big = 0.0, diff = 0.0;
            for (size_t z = 0; rc == ST_OK && z < nx; z++) {
                big = fmax(big, cabs(u[z]));
                diff = fmax(diff, cabs(u[z] - u[nx + nx - 1 - z]));
            }
            *sym = rc == ST_OK && diff <= MIRROR_TOL * big;
        }
    st_rec_ws_free(ws);
    free(pts), free(u), free(sc);
    return rc;
}

/* buf[Ω_k from k0][m][u] += sign (δ/v) e^{−iκΔ_u} c_m for κ = κ_q, or for
 * κ = −κ_q with neg (a mirrored row at negative frequency, where
 * p_m(−κ, −ω) = conj p_{−m}(κ, ω)).  The wheel factor e^{i2πmX_a/L} is
 * common to every term and applied once at the end. */
static void add_term(const dop *d, double complex *buf, long k0, long k,
                     int q, const double complex *c, double sign, int neg)
{
    size_t nu = d->nu, nm = nmh(d);
    const double complex *e = d->eq + (size_t)(q + d->Q) * nu;
    double *out = (double *)buf_slice(d, buf, k0, k);
    for (size_t mi = 0; mi < nm; mi++) {
        double complex cv = sign * (neg ? conj(c[nm - 1 - mi]) : c[mi]);
        double cr = creal(cv), ci = cimag(cv), sg = neg ? -1.0 : 1.0;
        double *o = out + 2 * mi * nu;
        for (size_t u = 0; u < nu; u++) {
            double er = creal(e[u]), ei = sg * cimag(e[u]);
            o[2 * u] += cr * er - ci * ei;
            o[2 * u + 1] += cr * ei + ci * er;
        }
    }
}

/* slice[m][u] −= S(Δ_u, m) = Σ_q eq[q][u] c[q][m] over every κ_q,
 * |q| ≤ Q, on a mirror-symmetric cell: with c[−q][−m] = mph_{−m} c[q][m]
 * (p_m(−κ) = mph_m p_{−m}(κ), tests/test_bed_power_mirror.c) and
 * eq[q][u] = eq[−q][neg u] the sum is
 *     S(−Δ, −m) = mph_{−m} S(Δ, m),
 * so only m ≥ 0 is multiplied (2N + 1 of the 4N + 1 columns; the identity
 * on the κ sum is tests/test_doppler_mirror.c's).  On a sub-ring of step j
 * (sub_step) the sum runs over q ≡ 0 (mod j), |q| ≤ Q, weight j: as
 * symmetric; so is the Ω's own κ range |q| ≤ top (sub_top). */
static void mirrored_product(const dop *d, const double complex *c,
                             double complex *slice, double complex *qs,
                             long j, long top)
{
    size_t nu = d->nu, nm = nmh(d), h = (size_t)(2 * d->N);
    long qf = -(top / j) * j; /* the sub-ring's first column */
    const double complex wj = (double)j, zero = 0.0;
    cblas_zgemm(CblasColMajor, CblasNoTrans, CblasTrans, (int)nu, (int)h + 1,
                (int)(2 * (top / j) + 1), &wj,
                d->eq + (size_t)(qf + d->Q) * nu, (int)(j * (long)nu),
                c + (size_t)(qf + d->Q) * nm + h, (int)(j * (long)nm), &zero,
                qs, (int)nu);
    for (size_t m = 0; m <= h; m++) {
        const double complex *s = qs + m * nu;
        double complex *pos = slice + (h + m) * nu;
        for (size_t u = 0; u < nu; u++)
            pos[u] -= s[u];
        if (m == 0)
            continue;
        double complex f = d->mph[h - m];
        double complex *ngv = slice + (h - m) * nu;
        for (size_t u = 0; u < nu; u++)
            ngv[d->neg[u]] -= f * s[u];
    }
}

/* Mirror and quasi-stationary terms of lattice row i (its p_m in c) into
 * buf (Ω from k0).  The quasi-stationary terms all go to Ω_i: one matrix
 * product over κ, (nu × nk)(nk × nm).
 *
 * On the grid iδ, row 0 is ω = 0, where hysteretic damping changes sign:
 * a moving term's integrand p_m(κ, Ω + vκ) jumps there, at a lattice node,
 * and the trapezoidal sum takes the mean of its two sides, ½ p_m(κ, 0+)
 * (the row, solved just above 0) + ½ p_m(κ, 0−) (its mirror).  Taking
 * 0+ alone was an error of ½ dk times the jump (0.7 % of the correction
 * at Ω = f_L on the rigid base, proportional to the κ step).  The row's
 * own quasi-stationary terms (Ω = 0+, no jump) keep the full weight; c is
 * halved afterwards for the moving terms of block_moving_terms. */
static void row_terms(const dop *d, size_t i, double complex *c,
                      double complex *buf, long k0, double complex *qs)
{
    size_t nm = nmh(d), nu = d->nu, nk = (size_t)(2 * d->Q + 1);
    int half = d->phi != 0.0, zero = !half && i == 0;
    for (int q = -d->Q; q <= d->Q; q++) {
        /* the row's mirror at −ω_i is row −i−1 (grid (i + ½)δ) or −i (grid
         * iδ, where row 0 is its own mirror, the side 0−): its κ is −κ_q,
         * and it is the moving term of Ω_k, k = mirror + q */
        long km = -(long)i - half + q * d->sk;
        /* Ω_km's column −q, on its sub-ring and κ range only, with its
         * weight */
        if (kept_row(d, km) && on_sub_ring(d, km, q))
            add_term(d, buf, k0, km, q, c + (size_t)(q + d->Q) * nm,
                     (zero ? 0.5 : 1.0) * (double)sub_step(d, km), 1);
    }
    if (kept_row(d, (long)i)) {
        /* quasi-stationary term of Ω_i at κ_q, where its moving partner
         * (row i + q sk) lies in the band: q sk < n_rows − i; on Ω_i's
         * sub-ring q ≡ 0 (mod j) from qf, weight j, up to its κ range */
        long j = sub_step(d, (long)i), top = sub_top(d, (long)i);
        long qf = -(top / j) * j;
        long qt = ((long)d->n_rows - 1 - (long)i) / d->sk;
        if (qt > top)
            qt = top;
        long nq = qt >= qf ? (qt - qf) / j + 1 : 0;
        const double complex mwj = -(double)j, one = 1.0;
        if (qt == top && d->neg)
            mirrored_product(d, c, buf_slice(d, buf, k0, (long)i), qs, j,
                             top);
        else if (nq > 0)
            cblas_zgemm(CblasColMajor, CblasNoTrans, CblasTrans, (int)nu,
                        (int)nm, (int)nq, &mwj,
                        d->eq + (size_t)(qf + d->Q) * nu, (int)(j * (long)nu),
                        c + (size_t)(qf + d->Q) * nm, (int)(j * (long)nm),
                        &one, buf_slice(d, buf, k0, (long)i), (int)nu);
    }
    for (size_t z = 0; zero && z < nk * nm; z++)
        c[z] *= 0.5;
}

/* Moving terms of the block's rows [i0, i1) (their p_m in cm, nk × nm
 * each) into its chunk's buffer (Ω from k0): Ω_k receives row i at κ_q,
 * q = i − k.  Per target one matrix product, (nu × n)(n × nm) over its
 * n ≤ block terms: consecutive rows
 * i hold their column q = i − k at the constant stride (nk + 1) nm, and
 * the factors e^{−iκ_q Δ_u} of consecutive q are contiguous. */
static void block_moving_terms(const dop *d, size_t i0, size_t i1,
                               const double complex *cm, double complex *buf,
                               long k0)
{
    size_t nm = nmh(d), nu = d->nu, nk = (size_t)(2 * d->Q + 1);
    long sk = d->sk, reach = (long)d->Q * sk;
    long klo = (long)i0 - reach, khi = (long)i1 + reach;
    if (klo < 0)
        klo = 0;
    if (khi > (long)d->ni)
        khi = (long)d->ni;
    const double complex one = 1.0;
    for (long k = klo; k < khi; k++) {
        if (!kept_row(d, k))
            continue; /* a row of the refined lattice between the Ω */
        /* rows i = k + q sk of the block, |q| ≤ Q */
        long qa = -floor_div(k - (long)i0, sk); /* ceil((i0 − k)/sk) */
        long qb = floor_div((long)i1 - 1 - k, sk);
        long top = sub_top(d, k); /* Ω_k's κ range */
        if (qa < -top)
            qa = -top;
        if (qb > top)
            qb = top;
        /* Ω_k's sub-ring: q ≡ 0 (mod j), weight j (sub_step) */
        long j = sub_step(d, k);
        qa = -floor_div(-qa, j) * j, qb = floor_div(qb, j) * j;
        if (qb < qa)
            continue;
        long ia = k + qa * sk;
        const double complex *c =
            cm + ((size_t)(ia - (long)i0) * nk + (size_t)(qa + d->Q)) * nm;
        const double complex *e = d->eq + (size_t)(qa + d->Q) * nu;
        const double complex wj = (double)j;
        cblas_zgemm(CblasColMajor, CblasNoTrans, CblasTrans, (int)nu, (int)nm,
                    (int)((qb - qa) / j + 1), &wj, e, (int)(j * (long)nu), c,
                    (int)((size_t)j * ((size_t)sk * nk + 1) * nm), &one,
                    buf_slice(d, buf, k0, k), (int)nu);
    }
}

/* The lattice is a ring of v/δ (m_sub units, *ring); when the output grid
 * is too coarse for DOPPLER_RING_MIN units, the lattice runs on δ/r and
 * only every r-th Ω (offset *off) is kept: r odd keeps the (k + ½) grid
 * (phi = ½) on the finer one.  The reference path's lattice and the bed
 * power's; the correction's fast path refines and thins (lattice_thin). */
static long lattice_refine(double speed, double delta, double L, double phi,
                           long ring_min, long *ring, long *off)
{
    *ring = (long)floor(speed / (delta * L) + 0.5);
    if (*ring < 1)
        *ring = 1;
    long r = 1;
    while (r * *ring < ring_min)
        r += phi != 0.0 ? 2 : 1;
    *off = phi != 0.0 ? (r - 1) / 2 : 0;
    return r;
}

/* The fast path's lattice: rows on δ/r, every r-th (from off) a kept Ω,
 * the κ step sk rows: a ring of r·ring/sk units.  A refined lattice's row
 * between the kept Ω solves one residue of the κ (row_columns), a kept
 * row all of them (half with the mirror), so per Ω the lattice solves
 * about (w_kept + (r − 1)/r) times the ring's columns: refining by the
 * least odd r and not thinning (15 -> 45 units for 26 needed, the 1 Hz
 * grid) solved 2.3x the columns of r = 2 (30 units, its rows between
 * the Ω on the mirror too).  Any r: an even r
 * puts the (k + ½) grid on the rows jδ/r (phi 0, off r/2); gcd(r, sk) = 1
 * (a common factor leaves rows that no Ω uses).  The ring keeps
 * ≥ need_m metres. */
typedef struct {
    long r, sk, off;
    double phi; /* the lattice's rows (i + phi) δ/r */
} lattice;


/* A lattice row's set-up (the cell's factorisations at its frequency),
 * in units of ring (a unit is κ_max L_u/π columns): perf of the Green's
 * row (reference case, 1 Hz, r = 2) puts it at 19 µs against 3.5 µs a
 * column, about 0.25 units; 0.5 leans towards fewer rows (less memory
 * per row buffer) where two lattices cost about the same. */
#define LATTICE_ROW_UNITS 0.5

static lattice lattice_thin(long ring, long r_max, double phi, double L,
                            double need_m, int mirror)
{
    lattice best = {1, 1, 0, phi};
    double best_cost = INFINITY;
    for (long r = 1; r <= r_max; r++) {
        long sk = (long)floor((double)(r * ring) * L / need_m);
        while (sk > 1 && gcd(r, sk) != 1)
            sk--;
        if (sk < 1)
            continue;
        double units = (double)(r * ring) / (double)sk;
        /* with the mirror a kept row solves κ ≥ 0 only, and so do the
         * rows between of r = 2 (their residue is its own negative) */
        double between = (double)(r - 1) / (double)r;
        if (mirror && r == 2)
            between *= 0.5;
        double cost = units * ((mirror ? 0.5 : 1.0) + between) +
                      LATTICE_ROW_UNITS * (double)r;
        if (cost < best_cost) {
            best_cost = cost;
            best.r = r, best.sk = sk;
        }
    }
    if (phi != 0.0 && best.r % 2 == 0)
        best.phi = 0.0, best.off = best.r / 2; /* (k + ½)δ = (kr + r/2)δ/r */
    else
        best.off = phi != 0.0 ? (best.r - 1) / 2 : 0;
    return best;
}

/* The correction's block, the rows whose p_m are held at once: CHUNK sk
 * rows (at most CHUNK_MAX), divided by the refinement r: the per-thread
 * p_m grow with the κ columns, r times more on a refined lattice (the
 * 1 Hz grid refined 15 -> 45 units peaked 13 MB higher with CHUNK rows,
 * above the memory estimate's 1.5x; docs/MOVING.md). */
static size_t block_rows(long sk, long r)
{
    long rows = CHUNK * sk < CHUNK_MAX ? CHUNK * sk : CHUNK_MAX;
    rows /= r;
    return (size_t)(rows < 1 ? 1 : rows);
}

/* The correction's chunk, in blocks: a chunk's buffer spans its rows
 * ± Q sk, every kept Ω of which is cleared and added into the result once
 * per chunk, so a chunk of one block (8 rows on the 1 Hz grid, r = 2,
 * against a reach of 2 Q sk = 636) cleared and added each Ω about 80
 * times, 40 per row solved (the parametric lines' one-row blocks: 1875).
 * Chunks of about 2 Q sk / CHUNK_REACH_PARTS rows (72 on the 1 Hz grid)
 * clear and add it about CHUNK_REACH_PARTS + 1 times, for a buffer at
 * most 1/CHUNK_REACH_PARTS longer; 4 parts measured the same within the
 * noise, for twice the buffer's growth. */
#define CHUNK_REACH_PARTS 8
static size_t chunk_blocks(size_t block, long Q, long sk)
{
    size_t n = (size_t)(2 * Q * sk) / (CHUNK_REACH_PARTS * block);
    return n < 1 ? 1 : n;
}

/* A pair's separation and its place in the a-major pair order. */
typedef struct {
    double s;
    size_t i;
} pair_sep;

static int by_separation(const void *a, const void *b)
{
    const pair_sep *p = a, *q = b;
    return (p->s > q->s) - (p->s < q->s);
}

/* Sorted: the pairs' separations in order, a group being those within tol
 * of its smallest; then the pairs in their own order (a-major, as the
 * greedy grouping visits them) number the groups as they first meet them
 * and give each the separation of its first pair, as the greedy grouping
 * does (the same groups and numbers whenever distinct separations lie
 * more than 2 tol apart, as a train's do).  O(nw² log nw); the greedy
 * search it replaced was O(nw² nu), 1.4 s for 200 irregular wheels.
 * Returns 0 when out of memory (a train always has the separation 0). */
size_t st_doppler_separations(const double *x0, size_t nw, double L,
                              double *sep, int *pair)
{
    double tol = 1e-9 * L;
    size_t np = nw * nw;
    pair_sep *ps = malloc(np * sizeof *ps);
    size_t *group = malloc(np * sizeof *group); /* by value, then number */
    if (!ps || !group) {
        free(ps), free(group);
        return 0;
    }
    for (size_t i = 0; i < np; i++)
        ps[i] = (pair_sep){x0[i / nw] - x0[i % nw], i};
    qsort(ps, np, sizeof *ps, by_separation);
    size_t ng = 0;
    for (size_t j = 0, k = 0; j < np; j = k, ng++)
        for (k = j; k < np && ps[k].s - ps[j].s <= tol; k++)
            group[ps[k].i] = ng;
    free(ps);
    size_t *number = malloc(ng * sizeof *number), nu = 0;
    if (!number) {
        free(group);
        return 0;
    }
    for (size_t g = 0; g < ng; g++)
        number[g] = SIZE_MAX;
    for (size_t i = 0; i < np; i++) {
        size_t g = group[i];
        if (number[g] == SIZE_MAX) {
            number[g] = nu;
            sep[nu++] = x0[i / nw] - x0[i % nw];
        }
        if (pair)
            pair[i / nw + (i % nw) * nw] = (int)number[g];
    }
    free(group), free(number);
    return nu;
}

/* The correction's lattice: the v/δ ring refined to ≥ ring_min units
 * (lattice_refine); on the fast path a ring far longer than needed (a fine
 * output grid) is thinned, a short one refined and thinned (lattice_thin),
 * to ≥ ring_min units and ≥ DOPPLER_RING_MIN_M metres (but no more metres
 * than the refined ring), each row then serving the Ω sk rows apart.
 * correct() and the memory estimate (st_doppler_correct_bytes) both take
 * it from here, so the estimate follows the lattice that is solved. */
static lattice correct_lattice(double speed, double delta, double L,
                               double phi, long ring_min, int thin,
                               int mirror)
{
    long ring, off, r = lattice_refine(speed, delta, L, phi, ring_min, &ring,
                                       &off);
    if (!thin)
        return (lattice){r, 1, off, phi};
    double need = fmax((double)ring_min * L,
                       fmin(DOPPLER_RING_MIN_M, (double)(r * ring) * L));
    return lattice_thin(ring, 2 * r + 1, phi, L, need, mirror);
}

/* The mirror's tables: d->mph, the phases of p_m(−κ) = mph_m p_{−m}(κ)
 * on the mirror's centre c, the middle of the unit's fasteners (the
 * coefficients of κ < 0, row_coefficients), and d->neg (in the same
 * allocation), the separation −Δ_u of each Δ_u within the separations'
 * own 1e-9 L (mirrored_product).  A separation without its negative (none
 * in a train: (a, b) and (b, a)) leaves d->neg NULL, the product in full.
 * ST_ENOMEM when out of memory. */
static int mirror_tables(dop *d, const double *sep, double L)
{
    size_t nu = d->nu, nm = nmh(d);
    /* one block: the complex table first (its alignment), then the ints */
    double complex *mph = malloc(nm * sizeof *mph + nu * sizeof(int));
    if (!mph)
        return ST_ENOMEM;
    int *neg = (int *)(mph + nm);
    for (size_t u = 0; u < nu; u++) {
        size_t v = 0;
        while (v < nu && fabs(sep[v] + sep[u]) > 1e-9 * L)
            v++;
        if (v == nu) {
            neg = NULL;
            break;
        }
        neg[u] = (int)v;
    }
    d->mph = mph, d->neg = neg;
    return ST_OK;
}

/* The sub-ring steps (sub_step) of the ni Ω on the lattice lat, whose
 * ring is r v/(δ L) / sk units: Ω_k takes the largest j whose ring, j
 * times shorter, keeps need[k] units and the floors (DOPPLER_RING_MIN
 * units, DOPPLER_RING_MIN_M metres).  *jk NULL when every j is 1 (the
 * lattice's whole ring for every Ω, the path of before); ST_ENOMEM. */
static int sub_rings(lattice lat, double speed, double delta, double L,
                     const double *need, size_t ni, unsigned char **jk)
{
    *jk = NULL;
    if (!need)
        return ST_OK;
    double ring = floor(speed / (delta * L) + 0.5);
    double units = (double)lat.r * (ring < 1.0 ? 1.0 : ring) / (double)lat.sk;
    double floor_units = fmax(DOPPLER_RING_MIN, DOPPLER_RING_MIN_M / L);
    unsigned char *j = malloc(ni ? ni : 1);
    if (!j)
        return ST_ENOMEM;
    int any = 0;
    for (size_t k = 0; k < ni; k++) {
        double want = fmax(need[k], floor_units), s = floor(units / want + 1e-9);
        j[k] = (unsigned char)(s < 1.0 ? 1 : s > 255.0 ? 255 : s);
        any |= j[k] > 1;
    }
    if (any)
        *jk = j;
    else
        free(j);
    return ST_OK;
}

/* The columns |q| ≤ qk[k] of each of the ni Ω whose κ range is kappa[k]
 * (rad/m; the lattice's Q at most, one column at least), on the κ step
 * dk: *qk NULL when kappa is NULL (every Ω the lattice's Q); ST_ENOMEM. */
static int kappa_columns(const double *kappa, size_t ni, double dk, int Q,
                         int **qk)
{
    *qk = NULL;
    if (!kappa)
        return ST_OK;
    int *q = malloc((ni ? ni : 1) * sizeof *q);
    if (!q)
        return ST_ENOMEM;
    for (size_t k = 0; k < ni; k++) {
        double c = floor(kappa[k] / dk + 1e-9);
        q[k] = !(c < (double)Q) ? Q : c < 1.0 ? 1 : (int)c;
    }
    *qk = q;
    return ST_OK;
}

/* The Doppler correction (st_doppler_correct_ranges) with a lattice ring
 * of at least ring_min units, Ω_k's sub-ring keeping need[k] (NULL: the
 * whole ring for every Ω) and its κ range kappa[k] (NULL: kappa_max). */
static int correct(const st_track *t, double speed, const double *x0,
                   size_t nw, int N, int n_xi, double delta, double phi,
                   size_t ni, double kappa_max, int thin, long ring_min,
                   const double *need, const double *kappa,
                   const unsigned char *want, double complex *coef,
                   size_t *columns, st_error *err)
{
    const st_case *c = st_track_case(t);
    if (nw == 0 || !(speed > 0.0) || !(kappa_max > 0.0) ||
        (phi != 0.0 && phi != 0.5))
        ST_ERROR(err, ST_EINVAL, "Doppler correction: need a wheel, "
                 "speed > 0 and kappa_max > 0");
    double L = st_case_period(c);
    /* the sample grid: symmetric about the slab's middle fastener(s) when
     * the cell is mirror-symmetric there (the fast path only) */
    int mirror = 0;
    double xs = 0.0;
    if (thin) {
        int rc = cell_symmetric(t, n_xi, &xs, &mirror, err);
        if (rc != ST_OK)
            return rc;
        if (!mirror)
            xs = 0.0;
    }
    lattice lat = correct_lattice(speed, delta, L, phi, ring_min, thin,
                                  mirror);
    long r = lat.r, sk = lat.sk, off = lat.off;
    double lphi = lat.phi;
    double dd = delta / (double)r;
    size_t ni_in = (size_t)r * (ni - 1) + (size_t)off + 1;
    dop d = {t, speed, dd, 2.0 * M_PI * dd * (double)sk / speed, L, lphi, x0,
             nw, ni_in, 0, N, n_xi, 0, sk,
             block_rows(sk, r), 0, r, off,
             thin, mirror, xs, NULL, NULL, 0, NULL, NULL, NULL, NULL, NULL,
             NULL, NULL};
    d.Q = (int)floor(kappa_max / d.dk);
    if (d.Q < 1)
        d.Q = 1;
    d.chunk = d.block * chunk_blocks(d.block, d.Q, sk);
    d.need = thin ? want : NULL; /* the reference path solves every row */
    unsigned char *jk = NULL; /* the reference path: the whole ring */
    if (thin && sub_rings(lat, speed, delta, L, need, ni, &jk) != ST_OK)
        ST_ERROR(err, ST_ENOMEM, "Doppler correction: out of memory");
    d.jk = jk;
    int *qk = NULL; /* NULL: every Ω on the lattice's κ range */
    if (kappa_columns(kappa, ni, d.dk, d.Q, &qk) != ST_OK) {
        free(jk);
        ST_ERROR(err, ST_ENOMEM, "Doppler correction: out of memory");
    }
    d.qk = qk;
    d.ph = malloc((size_t)(4 * N + 1) * nw * sizeof *d.ph);
    d.pair = malloc(nw * nw * sizeof *d.pair);
    double *sep = malloc(nw * nw * sizeof *sep);
    if (!d.ph || !d.pair || !sep) {
        free(d.ph), free(d.pair), free(sep), free(jk), free(qk);
        ST_ERROR(err, ST_ENOMEM, "Doppler correction: out of memory");
    }
    /* the integrand depends on a wheel pair through X_a − X_b only */
    d.nu = st_doppler_separations(x0, nw, d.period, sep, d.pair);
    d.eq = d.nu ? malloc((size_t)(2 * d.Q + 1) * d.nu * sizeof *d.eq) : NULL;
    if (!d.eq) {
        free(d.ph), free(d.pair), free(sep), free(jk), free(qk);
        ST_ERROR(err, ST_ENOMEM, "Doppler correction: out of memory");
    }
    for (int m = -2 * N; m <= 2 * N; m++)
        for (size_t a = 0; a < nw; a++)
            d.ph[(size_t)(m + 2 * N) * nw + a] =
                cexp(I * 2.0 * M_PI * m * x0[a] / d.period);
    for (int q = -d.Q; q <= d.Q; q++)
        for (size_t u = 0; u < d.nu; u++)
            d.eq[(size_t)(q + d.Q) * d.nu + u] =
                dd * (double)sk / speed * cexp(-I * q * d.dk * sep[u]);
    d.gph = malloc((size_t)(4 * N + 1) * sizeof *d.gph);
    if (!d.gph || (mirror && mirror_tables(&d, sep, L) != ST_OK)) {
        free(d.ph), free(d.pair), free(d.eq), free(d.gph), free(sep);
        free(jk), free(qk);
        ST_ERROR(err, ST_ENOMEM, "Doppler correction: out of memory");
    }
    free(sep);
    grid_phases(N, d.xs, fastener_centre(c), L, n_xi, d.gph, d.mph);
    double flim = fmax(c->solver.fmax, 2500.0); /* the track's design band */
    d.n_rows = (size_t)floor(flim / dd - lphi) + 1;
    if (d.n_rows > ni_in + (size_t)d.Q * (size_t)sk)
        d.n_rows = ni_in + (size_t)d.Q * (size_t)sk; /* no Ω_k < ni reaches
                                                        * further */
    size_t n2 = nw * nw, nm = nmh(&d), nk = (size_t)(2 * d.Q + 1), nu = d.nu;
    size_t n_chunks = (d.n_rows + d.chunk - 1) / d.chunk;
    size_t span = d.chunk + 2 * (size_t)d.Q * (size_t)sk; /* Ω reached by a
                                                          * chunk */
    /* the correction of every kept Ω by the wheels' separations (nu), as
     * the chunks sum it */
    double complex *acc = calloc(ni * nm * nu, sizeof *acc);
    if (!acc) {
        free(d.ph), free(d.pair), free(d.eq), free(d.gph), free(d.mph);
        free(jk), free(qk);
        ST_ERROR(err, ST_ENOMEM, "Doppler correction: out of memory");
    }
    st_first_error fail;
    st_first_error_init(&fail);
    size_t solved = 0; /* the travelling-wave solves, every thread's */
    /* BLAS threads are the caller's (the CLI runs BLAS on one thread under
     * these OpenMP loops, docs/LIBRARY.md): the library does not set them */
#pragma omp parallel
    {
        dop_ws w;
        st_error e;
        int rc = ws_alloc(&d, &w, &e);
        if (rc != ST_OK)
            st_first_error_set(&fail, 0, &e);
#pragma omp for ordered schedule(static, 1)
        for (size_t ch = 0; ch < n_chunks; ch++) {
            size_t i0 = ch * d.chunk,
                   i1 = i0 + d.chunk < d.n_rows ? i0 + d.chunk : d.n_rows;
            long k0 = (long)i0 - (long)d.Q * sk;
            int ok = rc == ST_OK && !st_first_error_skip(&fail, ch);
            if (ok) {
                /* only the kept Ω's slices are summed into and read
                 * (a thinned chunk's buffer is tens of MB: clearing all of
                 * it was a tenth of the narrow band's time) */
                for (size_t sp = 0; sp < span; sp++)
                    if (kept_row(&d, k0 + (long)sp))
                        memset(buf_slice(&d, w.buf, k0, k0 + (long)sp), 0,
                               nm * nu * sizeof *w.buf);
                for (size_t b0 = i0; ok && b0 < i1; b0 += d.block) {
                    size_t b1 = b0 + d.block < i1 ? b0 + d.block : i1;
                    for (size_t i = b0; ok && i < b1; i++) {
                        double complex *cm = w.cm + (i - b0) * nk * nm;
                        ok = row_coefficients(&d, &w, i, cm, &e) == ST_OK;
                        if (ok)
                            row_terms(&d, i, cm, w.buf, k0, w.qs);
                        else
                            st_first_error_set(&fail, ch, &e);
                    }
                    if (ok)
                        block_moving_terms(&d, b0, b1, w.cm, w.buf, k0);
                }
            }
#pragma omp ordered
            {
                if (ok && !st_first_error_skip(&fail, ch)) {
                    /* mirrored rows reach Ω_k below k0 only from the first
                     * chunks; the buffer covers [k0, k0 + span) */
                    for (size_t s = 0; s < span; s++) {
                        long k = k0 + (long)s;
                        if (!kept_row(&d, k))
                            continue;
                        double complex *dst =
                            acc + (size_t)((k - off) / r) * nm * nu;
                        const double complex *src =
                            buf_slice(&d, w.buf, k0, k);
                        for (size_t z = 0; z < nm * nu; z++)
                            dst[z] += src[z];
                    }
                }
            }
        }
#pragma omp atomic
        solved += w.solved;
        ws_free(&w);
    }
    if (columns)
        *columns = solved;
    /* every pair from its separation's sum, with its wheel factor
     * e^{i2πmX_a/L}: once per Ω (each Ω is summed from about
     * (chunk + 2Q sk)/chunk chunks, which expanded it each time: 3 % of a
     * moving design) */
    int rc = st_first_error_raise(&fail, err);
    for (size_t k = 0; rc == ST_OK && k < ni; k++) {
        long row = (long)k * r + off;
        if (!kept_row(&d, row))
            continue;
        double complex *dst = coef + k * nm * n2;
        const double complex *src = acc + k * nm * nu;
        for (size_t mi = 0; mi < nm; mi++)
            for (size_t z = 0; z < n2; z++)
                dst[mi * n2 + z] += d.ph[mi * nw + z % nw] *
                                    src[mi * nu + (size_t)d.pair[z]];
    }
    free(acc), free(jk), free(qk);
    free(d.ph), free(d.eq), free(d.pair), free(d.gph), free(d.mph);
    return rc;
}

int st_doppler_correct_ranges(const st_track *t, double speed,
                              const double *x0, size_t nw, int N, int n_xi,
                              double delta, double phi, size_t ni,
                              double kappa_max, int thin, long ring_min,
                              const double *need, const double *kappa,
                              const unsigned char *want,
                              double complex *coef, st_error *err)
{
    return correct(t, speed, x0, nw, N, n_xi, delta, phi, ni, kappa_max, thin,
                   ring_min > DOPPLER_RING_MIN ? ring_min : DOPPLER_RING_MIN,
                   need, kappa, want, coef, NULL, err);
}

int st_doppler_correct_columns(const st_track *t, double speed,
                               const double *x0, size_t nw, int N, int n_xi,
                               double delta, double phi, size_t ni,
                               double kappa_max, long ring_min,
                               const double *need, const double *kappa,
                               double complex *coef, size_t *columns,
                               st_error *err)
{
    return correct(t, speed, x0, nw, N, n_xi, delta, phi, ni, kappa_max, 1,
                   ring_min > DOPPLER_RING_MIN ? ring_min : DOPPLER_RING_MIN,
                   need, kappa, NULL, coef, columns, err);
}

int st_doppler_correct_rings(const st_track *t, double speed,
                             const double *x0, size_t nw, int N, int n_xi,
                             double delta, double phi, size_t ni,
                             double kappa_max, int thin, long ring_min,
                             const double *need, const unsigned char *want,
                             double complex *coef, st_error *err)
{
    return st_doppler_correct_ranges(t, speed, x0, nw, N, n_xi, delta, phi,
                                     ni, kappa_max, thin, ring_min, need,
                                     NULL, want, coef, err);
}

int st_doppler_correct_band(const st_track *t, double speed,
                            const double *x0, size_t nw, int N, int n_xi,
                            double delta, double phi, size_t ni,
                            double kappa_max, int thin, long ring_min,
                            const unsigned char *want,
                            double complex *coef, st_error *err)
{
    return st_doppler_correct_rings(t, speed, x0, nw, N, n_xi, delta, phi, ni,
                                    kappa_max, thin, ring_min, NULL, want,
                                    coef, err);
}

int st_doppler_correct(const st_track *t, double speed, const double *x0,
                       size_t nw, int N, int n_xi, double delta, double phi,
                       size_t ni, double kappa_max, int thin,
                       double complex *coef, st_error *err)
{
    return correct(t, speed, x0, nw, N, n_xi, delta, phi, ni, kappa_max, thin,
                   DOPPLER_RING_MIN, NULL, NULL, NULL, coef, NULL, err);
}

/* The parametric lines' grid q f_L is the output grid of a lattice refined
 * r = ring times: only its rows q·ring solve every κ, the rows between
 * solve the one residue their moving terms use (row_columns), and r > 1
 * leaves the κ step unthinned (the ring is the caller's, sized from the
 * wheels' separations). */
int st_doppler_correct_lines(const st_track *t, double speed,
                             const double *x0, size_t nw, int N, int n_xi,
                             double f_pass, size_t nq, int ring,
                             double kappa_max, double complex *coef,
                             st_error *err)
{
    if (ring < 2)
        ST_ERROR(err, ST_EINVAL, "Doppler correction: the parametric ring "
                 "needs >= 2 units (got %d)", ring);
    return correct(t, speed, x0, nw, N, n_xi, f_pass, 0.0, nq, kappa_max, 1,
                   ring, NULL, NULL, NULL, coef, NULL, err);
}

/* ---- Track-bed power under the moving formulation ----
 *
 * One roughness component Ω_k (unit complex amplitude) makes the wheels'
 * forces F_{n,j} at Ω_k + nω_L; at frequency ω = Ω_k + vκ their field is
 * the single Floquet wave of the load Σ_{n,j} F_{n,j} e^{iκ_n X_j}
 * e^{−iκ_n x} / v, κ_n = κ − 2πn/L_u (all harmonics share λ = e^{−iκL_u}).
 * Every cell sees the train pass once and takes in the energy
 *     E = (1/4πv) ∫ dκ Π(κ),  Π = Re Σ_f f_s* iω u_s  (load without 1/v),
 * so the mean bed power is (v/L_u) E times the roughness component's
 * mean square 2 S_r δ: P = (S_r δ / 2π L_u) ∫ dκ Π, and the power lands at
 * the bed's frequency ω.  The κ-integral is the same lattice as the
 * Doppler correction (rows ω_i, columns κ_q), truncated at κ_max: the bed
 * takes little from short waves.  A negative ω (rows mirrored through
 * U(−κ, −ω) = conj U(κ, ω)) counts at |ω|. */
/* One row of the bed power lattice as a component reads it: directly, or
 * through the conjugates of its mirror at −ω (ex, ur, pm, M). */
typedef struct {
    size_t nw, nm;
    int N, n;
    long Q, Mh, ring;
    size_t nk_out;
    const double complex *ex; /* nk × nw: e^{iκ_q X_j} */
    const double complex *ur; /* nk × n: rail deflections at the fasteners */
    const double complex *pm; /* nk × nm: p_m of the row's field */
    const double complex *M;  /* n × n: the bed form */
    double om_scale;          /* ω δ dd / v (the impact power's factor) */
} bp_row;

/* Per-thread scratch of component_power. */
typedef struct {
    double complex *uc, *ch, *chj, *vh; /* n, 2N+1, (2N+1) nw, 2N+1 */
} bp_scratch;

/* The part of the bed power (returned: Re uᴴ M u of its field) and of
 * every wheel's impact power (added into cb at Ω_k + h f_L, the force's
 * frame, times sr) that the row takes from component ko, whose harmonic
 * h has its wavenumber at column q_h = base + sgn h Mh (only the
 * harmonics with |q_h| ≤ Q: a contiguous range). */
static double component_power(const bp_row *g, long base, long sgn, long ko,
                              const double complex *Fk, double sr,
                              bp_scratch *w, double *cb)
{
    long N = g->N, Q = g->Q, Mh = g->Mh;
    size_t nw = g->nw, nm = g->nm;
    int n = g->n;
    /* |base + sgn h Mh| ≤ Q */
    long ha = sgn < 0 ? -floor_div(-(base - Q), Mh) : -floor_div(Q + base, Mh);
    long hb = sgn < 0 ? floor_div(base + Q, Mh) : floor_div(Q - base, Mh);
    if (ha < -N)
        ha = -N;
    if (hb > N)
        hb = N;
    if (ha > hb)
        return 0.0;
    for (int z = 0; z < n; z++)
        w->uc[z] = 0.0;
    for (long h = ha; h <= hb; h++) {
        long qh = base + sgn * h * Mh;
        const double complex *ej = g->ex + (size_t)(qh + Q) * nw;
        const double complex *Fh = Fk + (size_t)(h + N) * nw;
        double complex *cj = w->chj + (size_t)(h + N) * nw, cf = 0.0;
        for (size_t j = 0; j < nw; j++) {
            cj[j] = Fh[j] * ej[j];
            cf += cj[j];
        }
        w->ch[h + N] = cf;
        const double complex *u = g->ur + (size_t)(qh + Q) * (size_t)n;
        for (int z = 0; z < n; z++)
            w->uc[z] += cf * u[z];
    }
    double complex form = 0.0;
    for (int zq = 0; zq < n; zq++) {
        double complex sm = 0.0;
        for (int zp = 0; zp < n; zp++)
            sm += conj(w->uc[zp]) * g->M[zp + zq * n];
        form += sm * w->uc[zq];
    }
    /* input power of each wheel's load over the cell:
     * Re iω L Σ_h c_hj* Σ_h' c_h' p_{h−h'}(κ_h') (the L cancels the
     * period of the cell average) */
    /* v_h = Σ_h' c_h' p_{h−h'}(κ_h') for h in [ha, hb] (the other h carry
     * no load), h' outer: for one h' the p_{h−h'} of consecutive h are
     * consecutive in pm, so the inner loop runs over contiguous real and
     * imaginary parts (the h-outer loop strode Mh nm through pm per term);
     * every v_h still sums its terms in ascending h', the same bits */
    double *vr = (double *)(w->vh + N);
    for (long h = ha; h <= hb; h++)
        vr[2 * h] = vr[2 * h + 1] = 0.0;
    for (long h2 = ha; h2 <= hb; h2++) {
        double complex c = w->ch[h2 + N];
        if (c == 0.0)
            continue;
        const double *pq = (const double *)(g->pm +
                                            (size_t)(base + sgn * h2 * Mh + Q) * nm +
                                            (size_t)(2 * N - h2));
        double cr = creal(c), ci = cimag(c);
        for (long h = ha; h <= hb; h++) {
            double pr = pq[2 * h], pi = pq[2 * h + 1];
            vr[2 * h] += cr * pr - ci * pi;
            vr[2 * h + 1] += cr * pi + ci * pr;
        }
    }
    double fac = -sr * g->om_scale; /* Re(i ω s) = −ω Im s */
    for (long h = ha; h <= hb; h++) {
        long b = ko + h * g->ring; /* Ω_k + h f_L */
        if (b < 0)
            b = -b - 1; /* at |f| */
        if (b >= (long)g->nk_out)
            continue;
        const double complex *cj = w->chj + (size_t)(h + N) * nw;
        double complex vv = w->vh[h + N];
        for (size_t j = 0; j < nw; j++)
            cb[(size_t)b * nw + j] += fac * cimag(conj(cj[j]) * vv);
    }
    return creal(form);
}

/* Does a component k = r ko + off, ko in [k_lo, k_hi] (the hull of those
 * of nonzero roughness), reach bed power lattice row i: directly,
 * |i − k| ≤ span, or through the row's mirror at −ω_i, k ≤ span − i − 1? */
static int row_reached(size_t i, long r, long off, long span, long k_lo,
                       long k_hi)
{
    long li = (long)i, a = r * k_lo + off, b = r * k_hi + off;
    return k_lo <= k_hi &&
           ((a <= li + span && b >= li - span) || a <= span - li - 1);
}

int st_doppler_bed_power(const st_track *t, double speed, const double *x0,
                         size_t nw, int N, int n_xi, double delta,
                         size_t nk_out, const double complex *F,
                         const double *sr, double kappa_max, int thin,
                         double *psd, double *in_psd, st_error *err)
{
    const st_case *c = st_track_case(t);
    if (nw == 0 || !(speed > 0.0) || !(kappa_max > 0.0))
        ST_ERROR(err, ST_EINVAL, "moving bed power: need a wheel, speed "
                 "> 0 and kappa_max > 0");
    /* a mirror-symmetric cell (as for the correction): the rows solve
     * κ ≥ 0 only, on the position grid xs + zL/n_xi symmetric about c,
     * and read κ < 0 off the mirrored points (fastener j ↔ nf − 1 − j) */
    int sym = 0;
    double xs = 0.0, cc = 0.0;
    if (thin) {
        int rc0 = cell_symmetric(t, n_xi, &xs, &sym, err);
        if (rc0 != ST_OK)
            return rc0;
        cc = fastener_centre(c);
        for (int j = 0; sym && j < c->slab.fasteners; j++)
            sym = fabs(st_case_fastener_x(c, j) +
                          st_case_fastener_x(c, c->slab.fasteners - 1 - j) -
                          2.0 * cc) <= 1e-9 * st_case_period(c);
        if (!sym)
            xs = 0.0;
    }
    double L = st_case_period(c);
    long ring, off, r = lattice_refine(speed, delta, L, 0.5,
                                       DOPPLER_RING_MIN, &ring, &off);
    long Mh = ring * r; /* harmonic spacing, in rows */
    double dd = delta / (double)r, dk = 2.0 * M_PI * dd / speed;
    int Q = (int)floor(kappa_max / dk);
    if (Q < 1)
        Q = 1;
    size_t nk = (size_t)(2 * Q + 1), n_rows = (size_t)r * nk_out;
    double flim = fmax(c->solver.fmax, 2500.0);
    if ((double)n_rows * dd > flim)
        ST_ERROR(err, ST_EINVAL, "moving bed power: %g Hz is above the band "
                 "the track was built for", (double)n_rows * dd);
    int nf = c->slab.fasteners;
    size_t S = nw * (size_t)(2 * N + 1);
    double *prow = calloc(n_rows, sizeof *prow);
    /* impact power by the force's own (wheel-frame) frequency Ω_k + h f_L:
     * the frame the contact force and a time-domain F(t) v(t) are in */
    double *pin = calloc(nk_out * nw, sizeof *pin);
    size_t nm = (size_t)(4 * N + 1);
    /* e^{iκ_q X_j} for every lattice column and wheel, and conjugated
     * (the mirrored rows) */
    double complex *ex = malloc(2 * nk * nw * sizeof *ex), *exc = ex + nk * nw;
    if (n_xi < 4 * N + 1) {
        free(prow), free(ex), free(pin);
        ST_ERROR(err, ST_EINVAL, "moving bed power: need n_xi >= 4N + 1 "
                 "(N = %d, n_xi = %d)", N, n_xi);
    }
    if (!prow || !ex || !pin) {
        free(prow), free(ex), free(pin);
        ST_ERROR(err, ST_ENOMEM, "moving bed power: out of memory");
    }
    for (long q = -Q; q <= Q; q++)
        for (size_t j = 0; j < nw; j++)
            exc[(size_t)(q + Q) * nw + j] =
                conj(ex[(size_t)(q + Q) * nw + j] = cexp(I * (double)q * dk * x0[j]));
    /* the position grid's shift to x = 0 for the Fourier coefficients,
     * and (mph) the mirror's phase e^{−i4πmc/L}: on the grid symmetric
     * about c, p(x; −κ) = p(2c − x; κ) makes p_m(−κ) = e^{−i4πmc/L}
     * p_{−m}(κ), so with the mirror only the κ ≥ 0 columns are
     * transformed (the transforms were 13 % of the bed power's
     * instructions, half of them of the mirrored columns) */
    double complex *gph = malloc(2 * nm * sizeof *gph), *mph = gph + nm;
    if (!gph) {
        free(prow), free(ex), free(pin);
        ST_ERROR(err, ST_ENOMEM, "moving bed power: out of memory");
    }
    grid_phases(N, xs, cc, L, n_xi, gph, mph);
    /* e^{−iκ_q x_j} at the fasteners, the same for every row */
    double complex *efx = malloc(nk * (size_t)nf * sizeof *efx);
    if (!efx) {
        free(prow), free(ex), free(pin), free(gph);
        ST_ERROR(err, ST_ENOMEM, "moving bed power: out of memory");
    }
    for (size_t q = 0; q < nk; q++)
        for (int j = 0; j < nf; j++)
            efx[q * (size_t)nf + (size_t)j] =
                cexp(-I * (double)((long)q - Q) * dk * st_case_fastener_x(c, j));
    long k_lo = 0, k_hi = (long)nk_out - 1; /* the components of sr != 0 */
    while (k_lo <= k_hi && sr[k_lo] == 0.0)
        k_lo++;
    while (k_hi >= k_lo && sr[k_hi] == 0.0)
        k_hi--;
    st_first_error fail;
    st_first_error_init(&fail);
#pragma omp parallel
    {
        st_error e;
        int rc = ST_OK;
        /* the fasteners (both rails at most), then n_xi positions over the
         * period for the Fourier coefficients p_m of the input power */
        size_t np = 2 * (size_t)nf + (size_t)n_xi;
        st_rec_ws *ws = st_rec_ws_alloc(t, np);
        st_point *pts = malloc(np * sizeof *pts);
        double complex *p = fftw_malloc(np * nk * sizeof *p);
        double complex *ur = malloc(np * nk * sizeof *ur);
        double complex *urc = malloc(np * nk * sizeof *urc);
        double complex *pmc = malloc(nm * nk * sizeof *pmc);
        double complex *Mc = malloc(4 * (size_t)nf * (size_t)nf * sizeof *Mc);
        double complex *ft = fftw_malloc((size_t)n_xi * nk * sizeof *ft);
        double complex *pm = malloc(nm * nk * sizeof *pm);
        double complex *scr = malloc(st_wave_load_scratch(t, np, nk) * sizeof *scr);
        /* the bed form of st_track_bed_form: (R nf)² ≤ (2 nf)² entries, and
         * the rail deflections at the fasteners (sized from the track, no
         * cap on the fasteners a unit) */
        double complex *M = malloc(4 * (size_t)nf * (size_t)nf * sizeof *M);
        size_t nh = (size_t)(2 * N + 1);
        bp_scratch cw = {malloc(2 * (size_t)nf * sizeof *cw.uc),
                         calloc(nh, sizeof *cw.ch),
                         calloc(nh * nw, sizeof *cw.chj),
                         malloc(nh * sizeof *cw.vh)};
        fftw_plan plan = NULL;
        double *cb = malloc(nk_out * nw * sizeof *cb);
        if (!ws || !pts || !p || !ur || !ft || !pm || !scr || !M || !cw.uc ||
            !cb || !cw.ch || !cw.chj || !cw.vh || !urc || !pmc || !Mc)
            rc = ST_ERROR_SET(&e, ST_ENOMEM, "moving bed power: out of memory");
        if (rc != ST_OK)
            st_first_error_set(&fail, 0, &e);
        size_t n_chunks = (n_rows + CHUNK - 1) / CHUNK;
#pragma omp for ordered schedule(static, 1)
        for (size_t chk = 0; chk < n_chunks; chk++) {
          if (cb)
              memset(cb, 0, nk_out * nw * sizeof *cb);
          size_t i_end = (chk + 1) * CHUNK < n_rows ? (chk + 1) * CHUNK : n_rows;
          int ok = rc == ST_OK && !st_first_error_skip(&fail, chk);
          for (size_t i = chk * CHUNK; ok && i < i_end; i++) {
            if (!row_reached(i, r, off, Q + (long)N * Mh, k_lo, k_hi))
                continue; /* prow[i] = 0: no component of nonzero sr */
            /* a failure below ends the chunk: it is recorded at chk */
            ok = 0;
            double f = ((double)i + 0.5) * dd;
            int n = 0;
            if (st_track_bed_form(t, f, ws, M, &n, &e) != ST_OK) {
                st_first_error_set(&fail, chk, &e);
                continue;
            }
            int R = n / nf;
            size_t nr = (size_t)n + (size_t)n_xi; /* response points */
            for (int rr = 0; rr < R; rr++)
                for (int j = 0; j < nf; j++)
                    pts[rr * nf + j] = (st_point){st_case_fastener_x(c, j), rr};
            for (int z = 0; z < n_xi; z++)
                pts[n + z] = (st_point){xs + L * z / n_xi, ST_RAIL_LEFT};
            if (sym ? st_wave_load_periodic(t, f, 0.0, dk, (size_t)Q + 1,
                                               pts, nr, ws, p + (size_t)Q * nr,
                                               scr, &e)
                       : st_wave_load_periodic(t, f, -Q * dk, dk, nk, pts, nr,
                                               ws, p, scr, &e)) {
                st_first_error_set(&fail, chk, &e);
                continue;
            }
            for (long q = 1; sym && q <= Q; q++) {
                /* p(x; −κ) = p(2c − x; κ) at the fasteners (the samples'
                 * coefficients by mph below) */
                const double complex *src = p + (size_t)(Q + q) * nr;
                double complex *dst = p + (size_t)(Q - q) * nr;
                for (int rr = 0; rr < R; rr++)
                    for (int j = 0; j < nf; j++)
                        dst[rr * nf + j] = src[rr * nf + nf - 1 - j];
            }
            /* the transformed columns: κ ≥ 0 with the mirror, else all */
            size_t q_ft = sym ? (size_t)Q : 0;
            if (!plan) {
                int len = n_xi;
#pragma omp critical(st_fftw_planner)
                plan = fftw_plan_many_dft(1, &len, (int)(nk - q_ft),
                                          (fftw_complex *)(p + q_ft * nr + n),
                                          NULL, 1, (int)nr,
                                          (fftw_complex *)(ft + q_ft * (size_t)n_xi),
                                          NULL, 1, n_xi, FFTW_FORWARD,
                                          FFTW_ESTIMATE | FFTW_UNALIGNED);
                if (!plan) {
                    ST_ERROR_SET(&e, ST_EINVAL, "moving bed power: FFTW could "
                                 "not plan a transform of %d points", n_xi);
                    st_first_error_set(&fail, chk, &e);
                    continue;
                }
            }
            fftw_execute_dft(plan, (fftw_complex *)(p + q_ft * nr + n),
                             (fftw_complex *)(ft + q_ft * (size_t)n_xi));
            for (size_t q = q_ft; q < nk; q++)
                transform_coefficients(ft + q * (size_t)n_xi, (size_t)n_xi,
                                       gph, N, pm + q * nm);
            for (size_t q = 0; q < q_ft; q++) /* κ_q < 0: the mirror's */
                mirror_coefficients(mph, pm + (2 * (size_t)Q - q) * nm, nm,
                                    pm + q * nm);
            for (size_t q = 0; q < nk; q++)
                for (int rr = 0; rr < R; rr++)
                    for (int j = 0; j < nf; j++)
                        ur[q * (size_t)n + (size_t)(rr * nf + j)] =
                            efx[q * (size_t)nf + (size_t)j] *
                            p[(size_t)(rr * nf + j) + q * nr];
            double acc = 0.0;
            long span = Q + (long)N * Mh;
            if ((long)i < span) {
                /* the row's mirror at −ω: U(−κ, −ω) = conj U(κ, ω), read
                 * through conjugated copies (κ = −q_h dk: column q_h of
                 * the conjugates, with p_m(−κ, −ω) = conj p_{−m}(κ, ω)) */
                for (size_t z = 0; z < nk * (size_t)n; z++)
                    urc[z] = conj(ur[z]);
                for (size_t q = 0; q < nk; q++)
                    for (size_t mi = 0; mi < nm; mi++)
                        pmc[q * nm + mi] = conj(pm[q * nm + nm - 1 - mi]);
                for (int z = 0; z < n * n; z++)
                    Mc[z] = conj(M[z]);
            }
            for (int mirror = 0; mirror < 2; mirror++) {
                /* components k = r k_out + off reaching row i */
                long kmin = mirror ? 0 : (long)i - span;
                long kmax = mirror ? span - (long)i - 1 : (long)i + span;
                long ko0 = -floor_div(-(kmin - off), r), ko1 = floor_div(kmax - off, r);
                if (ko0 < 0)
                    ko0 = 0;
                if (ko1 > (long)nk_out - 1)
                    ko1 = (long)nk_out - 1;
                bp_row row = {nw, nm, N, n, Q, Mh, ring, nk_out,
                              mirror ? exc : ex, mirror ? urc : ur,
                              mirror ? pmc : pm, mirror ? Mc : M,
                              2.0 * M_PI * f * (mirror ? -1.0 : 1.0) * delta *
                                  dd / speed};
                for (long ko = ko0; ko <= ko1; ko++) {
                    if (sr[ko] == 0.0)
                        continue;
                    /* κ_h = q_h dk in lattice steps: direct (ω_i − Ω_k)/v
                     * − h Mh; mirrored (−ω_i − Ω_k)/v − h Mh, from the
                     * conjugates' column −that */
                    long k = r * ko + off;
                    acc += sr[ko] * component_power(&row, mirror ? (long)i + k + 1
                                                                 : (long)i - k,
                                                    mirror ? 1 : -1, ko,
                                                    F + (size_t)ko * S, sr[ko],
                                                    &cw, cb);
                }
            }
            prow[i] = acc * delta * dd / (L * speed);
            ok = 1;
          }
#pragma omp ordered
          {
              if (ok && !st_first_error_skip(&fail, chk))
                  for (size_t z = 0; z < nk_out * nw; z++)
                      pin[z] += cb[z];
          }
        }
        free(cb), free(cw.uc), free(cw.ch), free(cw.chj), free(cw.vh);
        st_rec_ws_free(ws);
        free(pts), fftw_free(p), free(ur), fftw_free(ft), free(pm), free(scr);
        free(M), free(urc), free(pmc), free(Mc);
        if (plan) {
#pragma omp critical(st_fftw_planner)
            fftw_destroy_plan(plan);
        }
    }
    int rc = st_first_error_raise(&fail, err);
    if (rc == ST_OK)
        for (size_t ko = 0; ko < nk_out; ko++) {
            double s = 0.0;
            for (long q = 0; q < r; q++)
                s += prow[(size_t)(r * (long)ko + q)];
            psd[ko] = s / delta;
            for (size_t j = 0; in_psd && j < nw; j++)
                in_psd[(size_t)ko * nw + j] = pin[(size_t)ko * nw + j] / delta;
        }
    free(prow), free(ex), free(pin), free(gph), free(efx);
    return rc;
}

/* ---- The correction's memory (st_moving_memory_estimate) ----
 *
 * What correct() allocates for these arguments, on its own lattice
 * (correct_lattice, block_rows, chunk_blocks, Q, buf_slots): *shared the
 * sums of the kept Ω (acc), *per_thread one thread's workspace (ws_alloc:
 * the block's p_m, its chunk's row buffer of the kept Ω among chunk + 2Q sk rows, the samples'
 * responses and their transform, the wave-load scratch; not the receptance
 * workspace).  The mirror symmetry changes the lattice chosen, so it is
 * tested as correct() tests it (four travelling-wave solves).  Bytes; nu
 * the distinct wheel separations. */
int st_doppler_correct_bytes(const st_track *t, double speed, size_t nu,
                             int N, int n_xi, double delta, double phi,
                             size_t ni, double kappa_max, int thin,
                             long ring_min, double *shared,
                             double *per_thread, st_error *err)
{
    const st_case *c = st_track_case(t);
    double L = st_case_period(c);
    if (ring_min < DOPPLER_RING_MIN)
        ring_min = DOPPLER_RING_MIN;
    int mirror = 0;
    if (thin) {
        double xs;
        int rc = cell_symmetric(t, n_xi, &xs, &mirror, err);
        if (rc != ST_OK)
            return rc;
    }
    lattice lat = correct_lattice(speed, delta, L, phi, ring_min, thin,
                                  mirror);
    double dd = delta / (double)lat.r;
    double dk = 2.0 * M_PI * dd * (double)lat.sk / speed;
    double Q = floor(kappa_max / dk);
    if (Q < 1.0)
        Q = 1.0;
    double nk = 2.0 * Q + 1.0, nm = 4.0 * N + 1.0, nx = n_xi;
    size_t block = block_rows(lat.sk, lat.r);
    size_t span = block * chunk_blocks(block, (long)Q, lat.sk) +
                  2 * (size_t)Q * (size_t)lat.sk;
    double slots = (double)(span / (size_t)lat.r + 1);
    double cplx = sizeof(double complex), ch = (double)block;
    *shared = cplx * (double)ni * nm * (double)nu;
    *per_thread = cplx * (ch * nk * nm + slots * nm * (double)nu +
                          2.0 * nx * nk + (2.0 * N + 1.0) * (double)nu +
                          (double)st_wave_load_scratch(t, (size_t)n_xi,
                                                       (size_t)nk));
    return ST_OK;
}
