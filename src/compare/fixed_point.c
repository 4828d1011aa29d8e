/* src/compare/fixed_point.c — a fixed-point acceleration record beside the
 * prediction of st_response_compute at the same points (docs/COMPARE.md).
 *
 * Why the prediction's window is the record's Welch length: the Welch
 * estimate averages K Hann-windowed periodograms of hop h = seg/2.  A
 * transient that lies inside the record, away from its ends by half a
 * segment, meets on average Σ_s w² = U/h per sample (Hann at 50 %
 * overlap: (1 + cos²)/2 averages 3/4 and U = 3 seg/8), so the estimate
 * integrates to its energy over K h dt: it estimates E(f)/T_w,
 * T_w = K h dt, whatever silence the record holds before and after the
 * passage.  A stationary record gives the same: its mean square. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "st_impl.h"
#include "slabtrack_compare.h"

enum { N_STEPS = 3 };
static const double A0_SQ = 1e-12; /* (1e-6 m/s²)², ISO 1683 */
/* docs/RESPONSE.md, "Resolution": a band with fewer bins of the
 * prediction's grid than this is not converged (2-3 dB at df = 1 Hz) */
static const double BAND_MIN_BINS = 5.0;

static void step(const st_fp_compare_opts *o, int k, const char *what)
{
    if (o->progress)
        o->progress(k, N_STEPS, what, o->progress_ctx);
}

void st_fp_compare_free(st_fp_compare *r)
{
    if (!r)
        return;
    free(r->f);
    free(r->rec_psd);
    free(r->pred_psd);
    free(r->band);
    free(r->rec_db);
    free(r->pred_db);
    free(r->diff_db);
    free(r->stat_db);
    free(r->t_e);
    free(r->pred_converged);
    st_response_free(r->pred);
    free(r);
}

/* The Welch segment: the given one, or the power of two >= 0.8 s halved
 * while the record holds fewer than two (bounded: with a step below
 * ~1e-20 s the doubling would wrap to 0). */
static size_t segment(const st_fp_record *rec, size_t seg)
{
    if (seg)
        return seg;
    seg = 8;
    while ((double)seg * rec->dt < 0.8 && seg < ((size_t)1 << 40))
        seg *= 2;
    while (seg > 64 && rec->n < 2 * seg)
        seg /= 2;
    return seg;
}

/* The bands [*k_lo, *k_hi] the record carries: a band needs two Welch
 * bins, and its top edge below f_s/2.5 (aliasing). */
static int plan_bands(const st_fp_record *rec, const st_fp_compare_opts *o,
                      double df, int *k_lo, int *k_hi, int *narrowed,
                      st_error *err)
{
    double lo = o->band_lo > 0 ? o->band_lo : 20.0;
    double hi = o->band_hi > 0 ? o->band_hi : 1000.0;
    if (!(lo <= hi) || !isfinite(hi))
        ST_ERROR(err, ST_EINVAL, "bands %g-%g Hz: need 0 < lo <= hi", lo, hi);
    double r20 = pow(10.0, 1.0 / 20.0), fs = 1.0 / rec->dt;
    double T = (double)rec->n * rec->dt;
    int a = st_third_octave_index(lo), b = st_third_octave_index(hi);
    int a0 = a, b0 = b;
    while (a <= b && st_third_octave_centre(a) * (r20 - 1 / r20) < 2 * df)
        a++;
    while (b >= a && st_third_octave_centre(b) * r20 > fs / 2.5)
        b--;
    if (a > a0 && o->band_lo > 0)
        ST_ERROR(err, ST_EINVAL, "a record of %.4g s in Welch segments of "
                 "%.4g s (%.4g Hz bins) is too short for the %g Hz band (a "
                 "band needs two bins: segments of %.4g s, and a record of "
                 "several); the lowest band it carries is %g Hz", T,
                 1.0 / df, df, st_third_octave_nominal(a0),
                 2.0 / (st_third_octave_centre(a0) * (r20 - 1 / r20)),
                 st_third_octave_nominal(a));
    if (b < b0 && o->band_hi > 0)
        ST_ERROR(err, ST_EINVAL, "sampled at %.6g Hz the record cannot "
                 "carry the %g Hz band (its top edge must lie below f_s/2.5 "
                 "= %.6g Hz: aliasing)", fs, st_third_octave_nominal(b0),
                 fs / 2.5);
    if (a > b)
        ST_ERROR(err, ST_EINVAL, "no one-third-octave band of %g-%g Hz can "
                 "be estimated from %.4g s sampled at %.6g Hz (Welch bins of "
                 "%.4g Hz)", lo, hi, T, fs, df);
    *k_lo = a;
    *k_hi = b;
    *narrowed = a > a0 || b < b0;
    return ST_OK;
}

/* The record's effective duration: T_w (Σ E_s)²/(K Σ E_s²). */
static double effective_duration(const double *x, size_t seg, size_t nseg,
                                 double welch_s)
{
    size_t hop = seg / 2;
    double s1 = 0.0, s2 = 0.0;
    for (size_t s = 0; s < nseg; s++) {
        double e = 0.0;
        for (size_t j = 0; j < seg; j++) {
            double w = 0.5 * (1.0 - cos(2.0 * M_PI * (double)j / (double)seg));
            double v = w * x[s * hop + j];
            e += v * v;
        }
        s1 += e;
        s2 += e * e;
    }
    return s2 > 0.0 ? welch_s * s1 * s1 / ((double)nseg * s2) : 0.0;
}

static int check_record(const st_fp_record *rec, size_t seg, st_error *err)
{
    if (!rec || !rec->at || !rec->accel || rec->n_ch == 0)
        ST_ERROR(err, ST_EINVAL, "compare: no record channel");
    if (!(rec->dt > 0.0) || !isfinite(rec->dt) || !isfinite(1.0 / rec->dt))
        ST_ERROR(err, ST_EINVAL, "compare: time step %g s is not > 0",
                 rec->dt);
    if (seg < 8 || seg > rec->n)
        ST_ERROR(err, ST_EINVAL, "compare: %zu samples, Welch segments of "
                 "%zu: need 8 <= segment <= samples", rec->n, seg);
    for (size_t p = 0; p < rec->n_ch; p++)
        for (size_t i = 0; i < rec->n; i++)
            if (!isfinite(rec->accel[p][i]))
                ST_ERROR(err, ST_EINVAL, "compare: channel %zu, sample %zu "
                         "is not a number", p + 1, i + 1);
    return ST_OK;
}

static int alloc_result(st_fp_compare *r, size_t nch, size_t nbands,
                        st_error *err)
{
    size_t nz = r->nb * nch, bz = nbands * nch;
    r->f = malloc(r->nb * sizeof *r->f);
    r->rec_psd = malloc(nz * sizeof *r->rec_psd);
    r->pred_psd = malloc(nz * sizeof *r->pred_psd);
    r->band = malloc(nbands * sizeof *r->band);
    r->rec_db = malloc(bz * sizeof *r->rec_db);
    r->pred_db = malloc(bz * sizeof *r->pred_db);
    r->diff_db = malloc(bz * sizeof *r->diff_db);
    r->stat_db = malloc(bz * sizeof *r->stat_db);
    r->t_e = malloc(nch * sizeof *r->t_e);
    r->pred_converged = malloc(nbands * sizeof *r->pred_converged);
    if (!r->f || !r->rec_psd || !r->pred_psd || !r->band || !r->rec_db ||
        !r->pred_db || !r->diff_db || !r->stat_db || !r->t_e ||
        !r->pred_converged)
        ST_ERROR(err, ST_ENOMEM, "compare: out of memory (%zu Welch bins, "
                 "%zu channels)", r->nb, nch);
    return ST_OK;
}

/* The record's Welch spectra, their effective durations. */
static int record_spectra(const st_fp_record *rec, st_fp_compare *r,
                          st_error *err)
{
    size_t nch = rec->n_ch;
    double *col = malloc(r->nb * sizeof *col);
    if (!col)
        ST_ERROR(err, ST_ENOMEM, "compare: out of memory");
    for (size_t k = 0; k < r->nb; k++)
        r->f[k] = (double)k / ((double)r->seg * rec->dt);
    for (size_t p = 0; p < nch; p++) {
        size_t nk;
        int rc = st_welch_psd(rec->accel[p], rec->n, rec->dt, r->seg, col,
                              &nk, err);
        if (rc != ST_OK) {
            free(col);
            return rc;
        }
        for (size_t k = 0; k < r->nb; k++)
            r->rec_psd[k * nch + p] = col[k];
        r->t_e[p] = effective_duration(rec->accel[p], r->seg, r->n_seg,
                                       r->welch_s);
    }
    free(col);
    return ST_OK;
}

/* The prediction at the record's points over the bands' span. */
static int predict(const st_case *c, const st_fp_record *rec,
                   const st_fp_compare_opts *o, int k_lo, int k_hi,
                   st_fp_compare *r, st_error *err)
{
    double lo, hi, dum;
    st_third_octave_edges(k_lo, &lo, &dum);
    st_third_octave_edges(k_hi, &dum, &hi);
    double df = o->df > 0 ? o->df : (c->solver.df > 0 ? c->solver.df : 1.0);
    st_response_opts ro;
    st_response_opts_init(&ro);
    ro.fmin = fmax(lo - 2.0 * df, 0.5 * lo);
    ro.fmax = hi + 2.0 * df;
    ro.df = df;
    ro.window_s = r->window_s;
    ro.roughness_only = o->roughness_only;
    return st_response_compute(c, rec->at, rec->n_ch, &ro, &r->pred, err);
}

static int band_levels(const st_fp_record *rec, int k_lo, st_fp_compare *r,
                       st_error *err)
{
    size_t nch = rec->n_ch, nf = r->pred->nf;
    double *rc = malloc(r->nb * sizeof *rc), *pc = malloc(nf * sizeof *pc);
    if (!rc || !pc) {
        free(rc), free(pc);
        ST_ERROR(err, ST_ENOMEM, "compare: out of memory");
    }
    int bad = ST_OK;
    for (size_t p = 0; p < nch && !bad; p++) {
        for (size_t k = 0; k < r->nb; k++) {
            rc[k] = r->rec_psd[k * nch + p];
            r->pred_psd[k * nch + p] = st_spectrum_at(
                r->pred->f, r->pred->accel + p, nch, nf, r->f[k]);
        }
        for (size_t i = 0; i < nf; i++)
            pc[i] = r->pred->accel[i * nch + p];
        for (size_t b = 0; b < r->n_bands && !bad; b++) {
            int k = k_lo + (int)b;
            double lo, hi;
            st_third_octave_edges(k, &lo, &hi);
            double er = st_band_integral(r->f, rc, r->nb, lo, hi);
            double ep = st_band_integral(r->pred->f, pc, nf, lo, hi);
            size_t z = b * nch + p;
            r->band[b] = k;
            if (!(er > 0.0) || !(ep > 0.0) || !isfinite(er) || !isfinite(ep)) {
                bad = ST_ERROR_SET(err, ST_EINVAL,
                             "compare: point %zu has no %s energy in the %g "
                             "Hz band (a zero or constant channel?)", p + 1,
                             er > 0.0 ? "predicted" : "recorded",
                             st_third_octave_nominal(k));
                break;
            }
            r->rec_db[z] = 10.0 * log10(er / A0_SQ);
            r->pred_db[z] = 10.0 * log10(ep / A0_SQ);
            r->diff_db[z] = r->rec_db[z] - r->pred_db[z];
            double bt = (hi - lo) * r->t_e[p];
            r->stat_db[z] = 10.0 * log10(1.0 + 1.0 / sqrt(bt));
            r->pred_converged[b] =
                (hi - lo) / r->pred->delta >= BAND_MIN_BINS;
        }
    }
    free(rc), free(pc);
    return bad;
}

int st_fp_compare_compute(const st_case *c, const st_fp_record *rec,
                          const st_fp_compare_opts *o, st_fp_compare **out,
                          st_error *err)
{
    if (!c || !rec || !o || !out)
        ST_ERROR(err, ST_EINVAL, "st_fp_compare_compute: NULL argument");
    *out = NULL;
    if (!rec->at)
        ST_ERROR(err, ST_EINVAL, "compare: no record channel");
    size_t seg = segment(rec, o->seg);
    int rc = check_record(rec, seg, err);
    if (rc == ST_OK)
        rc = st_response_check(c, rec->at, rec->n_ch, err);
    if (rc != ST_OK)
        return rc;
    if (!(o->window_s >= 0.0) || !isfinite(o->window_s))
        ST_ERROR(err, ST_EINVAL, "compare: window %g s: must be >= 0",
                 o->window_s);
    double df_w = 1.0 / ((double)seg * rec->dt);
    int k_lo = 0, k_hi = 0, narrowed = 0;
    if ((rc = plan_bands(rec, o, df_w, &k_lo, &k_hi, &narrowed, err)) != ST_OK)
        return rc;

    st_fp_compare *r = calloc(1, sizeof *r);
    if (!r)
        ST_ERROR(err, ST_ENOMEM, "compare: out of memory");
    r->n_ch = rec->n_ch;
    r->seg = seg;
    r->n_seg = (rec->n - seg) / (seg / 2) + 1;
    r->welch_s = (double)r->n_seg * (double)(seg / 2) * rec->dt;
    r->window_s = o->window_s > 0 ? o->window_s : r->welch_s;
    r->nb = seg / 2 + 1;
    r->n_bands = (size_t)(k_hi - k_lo + 1);
    r->narrowed = narrowed;
    rc = alloc_result(r, rec->n_ch, r->n_bands, err);
    if (rc == ST_OK) {
        step(o, 1, "Welch spectra of the record");
        rc = record_spectra(rec, r, err);
    }
    if (rc == ST_OK) {
        step(o, 2, "prediction at the points (moving formulation)");
        rc = predict(c, rec, o, k_lo, k_hi, r, err);
    }
    if (rc == ST_OK) {
        step(o, 3, "band levels");
        rc = band_levels(rec, k_lo, r, err);
    }
    if (rc != ST_OK) {
        st_fp_compare_free(r);
        return rc;
    }
    *out = r;
    return ST_OK;
}
