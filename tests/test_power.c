/* tests/test_power.c — power spectra, levels, bands and peaks
 * (src/power, docs/POWER.md) against independent references:
 *  - energy balance P_t = P_rail + P_fastener + P_s at every frequency for
 *    the rigid, beam and plate track beds (P_s = 0 on the rigid base), and
 *    the impact power of the wheels from A_R F against st_track_power's;
 *  - one wheel on a rigid base: the P_t PSD equals S_F Re(Y) by hand, with
 *    the receptance α from st_receptance_eval, S_F = |F|² S_r and the
 *    mobility Y = iωα (the factor 2 of |r|²/2 → S_r);
 *  - the transmission loss does not depend on the roughness amplitude and
 *    the powers scale with it (sato_a × 2.385);
 *  - Parseval: the band totals against GSL's integral of the linear
 *    interpolant, contiguous one-third octaves adding up to the total, and
 *    the mean square of a time history (st_time_history) against the RMS
 *    contact force;
 *  - level arithmetic against hand values, the peak finder on a synthetic
 *    spectrum, the band list parser. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_interp.h>

#include "slabtrack_power.h"
#include "st_test.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

void openblas_set_num_threads(int num_threads);

static double *log_grid(size_t n, double f0, double f1)
{
    double *f = malloc(n * sizeof *f);
    for (size_t i = 0; i < n; i++)
        f[i] = f0 * pow(f1 / f0, (double)i / (double)(n - 1));
    return f;
}

/* Spectra of case c on f[0..n-1]; NULL (and a failed check) on error. */
static st_power_spectra *spectra(const st_case *c, const double *f, size_t n,
                                 st_track **tp)
{
    st_error e;
    st_track *t = NULL;
    st_roughness *r = NULL;
    st_power_spectra *s = NULL;
    st_power_opts o = {st_case_period(c), 0};
    if (st_track_alloc(c, &t, &e) || st_roughness_alloc(c, &r, &e) ||
        st_power_spectra_compute(t, r, f, n, &o, &s, &e)) {
        st_test_true(0, "power spectra: %s", e.msg);
        s = NULL;
    }
    st_roughness_free(r);
    if (tp)
        *tp = t;
    else
        st_track_free(t);
    return s;
}

static void test_balance(int model, const char *name)
{
    st_case c;
    st_case_reference(&c);
    c.slab.model = model;
    c.vehicle.n_cars = 1;
    size_t n = 48;
    double *f = log_grid(n, 1.0, 2000.0);
    st_power_spectra *s = spectra(&c, f, n, NULL);
    if (s) {
        double worst = 0, wsum = 0, bedmax = 0, ptmin = INFINITY;
        for (size_t i = 0; i < n; i++) {
            double res = s->pt[i] - s->rail[i] - s->fastener[i] - s->bed[i];
            worst = fmax(worst, fabs(res) / s->pt[i]);
            double sum = 0;
            for (size_t j = 0; j < s->nw; j++)
                sum += s->pt_wheel[i * s->nw + j];
            wsum = fmax(wsum, fabs(sum - s->pt[i]) / s->pt[i]);
            bedmax = fmax(bedmax, fabs(s->bed[i]));
            ptmin = fmin(ptmin, s->pt[i]);
        }
        st_test_le(worst, 1e-6, "%s bed, %zu wheels, %zu f in 1-2000 Hz: max |P_t "
                   "- P_rail - P_fastener - P_s| / P_t", name, s->nw, n);
        st_test_le(wsum, 1e-9, "%s bed: max |sum_j 1/2 Re F_j* iw (A_R F)_j - "
                   "st_track_power input| / P_t", name);
        st_test_true(ptmin > 0, "%s bed: P_t > 0 at every frequency (min %.3e "
                     "W/Hz)", name, ptmin);
        if (model == ST_BED_RIGID)
            st_test_abs(bedmax, 0.0, 0.0, "rigid base: max |P_s| = 0");
        else
            st_test_true(bedmax > 0, "%s bed: P_s > 0 (max %.3e W/Hz)", name,
                         bedmax);
    }
    st_power_spectra_free(s);
    free(f);
}

/* One wheel on a rigid base: P_t = S_F Re(iωα), all parts by hand. */
static void test_hand_factor(void)
{
    st_case c;
    st_case_reference(&c);
    c.slab.model = ST_BED_RIGID;
    c.vehicle.model = ST_VEHICLE_WHEEL;
    c.vehicle.wheel_x = 3.115;
    size_t n = 9;
    double *f = log_grid(n, 3.0, 1900.0);
    st_track *t = NULL;
    st_power_spectra *s = spectra(&c, f, n, &t);
    st_error e;
    st_rec_ws *ws = t ? st_rec_ws_alloc(t, 1) : NULL;
    st_force_ws *fw = t ? st_force_ws_alloc(t, &e) : NULL;
    st_roughness *r = NULL;
    st_roughness_alloc(&c, &r, &e);
    if (s && ws && fw && r) {
        double worst = 0;
        st_point p = {3.115, 0};
        for (size_t i = 0; i < n; i++) {
            double complex al, F;
            st_receptance_eval(t, f[i], ST_LOAD_SYMMETRIC, &p, 1, &p, 1, ws, &al, &e);
            st_force_stationary(t, fw, f[i], &F, NULL, &e);
            double sf = creal(F * conj(F)) * st_roughness_psd_f(r, f[i], c.vehicle.speed);
            double ref = sf * creal(I * 2 * M_PI * f[i] * al);
            worst = fmax(worst, fabs(s->pt[i] - ref) / ref);
        }
        st_test_le(worst, 1e-12, "one wheel, rigid base, %zu f: P_t PSD vs S_F "
                   "Re(iw alpha) by hand (max rel. error)", n);
    }
    st_roughness_free(r);
    st_force_ws_free(fw);
    st_rec_ws_free(ws);
    st_track_free(t);
    st_power_spectra_free(s);
    free(f);
}

static void test_amplitude(void)
{
    st_case c, c2;
    st_case_reference(&c);
    c.slab.model = ST_BED_BEAM;
    c.vehicle.n_cars = 1;
    c2 = c;
    c2.roughness.sato_a *= 2.385;
    size_t n = 30;
    double *f = log_grid(n, 2.0, 1500.0);
    st_power_spectra *a = spectra(&c, f, n, NULL), *b = spectra(&c2, f, n, NULL);
    if (a && b) {
        double dtl = 0, dpt = 0, dps = 0;
        for (size_t i = 0; i < n; i++) {
            dtl = fmax(dtl, fabs(st_power_tl_db(b->pt[i], b->bed[i]) -
                                 st_power_tl_db(a->pt[i], a->bed[i])));
            dpt = fmax(dpt, fabs(b->pt[i] / a->pt[i] - 2.385) / 2.385);
            dps = fmax(dps, fabs(b->bed[i] / a->bed[i] - 2.385) / 2.385);
        }
        st_test_le(dtl, 1e-10, "sato_a x 2.385: max |change of E_TL| (dB)");
        st_test_le(dpt, 1e-12, "sato_a x 2.385: P_t ratio vs 2.385 (max rel)");
        st_test_le(dps, 1e-12, "sato_a x 2.385: P_s ratio vs 2.385 (max rel)");
        st_power_band ba, bb;
        st_power_band_total(a, 2.0, 1500.0, &ba, NULL);
        st_power_band_total(b, 2.0, 1500.0, &bb, NULL);
        st_test_abs(st_power_tl_db(bb.pt, bb.bed), st_power_tl_db(ba.pt, ba.bed),
                    1e-10, "sato_a x 2.385: E_TL over 2-1500 Hz (dB)");
        st_test_abs(st_power_level_db(bb.pt) - st_power_level_db(ba.pt),
                    10 * log10(2.385), 1e-10,
                    "sato_a x 2.385: band E_VL of P_t rises by 10 lg 2.385 dB");
    }
    st_power_spectra_free(a);
    st_power_spectra_free(b);
    free(f);
}

static void test_parseval(void)
{
    st_case c;
    st_case_reference(&c);
    c.slab.model = ST_BED_BEAM;
    c.vehicle.model = ST_VEHICLE_WHEEL;
    /* bins k/T of a T-second record, 2-400 Hz */
    double T = 2.0;
    size_t k0 = 4, nk = 797, nt = 2048;
    double *f = malloc(nk * sizeof *f);
    for (size_t k = 0; k < nk; k++)
        f[k] = (double)(k0 + k) / T;
    st_power_spectra *s = spectra(&c, f, nk, NULL);
    if (s) {
        /* band total against GSL's integral of the linear interpolant */
        gsl_interp *li = gsl_interp_alloc(gsl_interp_linear, nk);
        gsl_interp_accel *acc = gsl_interp_accel_alloc();
        double ref = NAN, lo = 7.3, hi = 311.7;
        if (gsl_interp_init(li, f, s->bed, nk) == GSL_SUCCESS)
            gsl_interp_eval_integ_e(li, f, s->bed, lo, hi, acc, &ref);
        st_power_band b;
        st_power_band_total(s, lo, hi, &b, NULL);
        st_test_rel(b.bed, ref, 1e-12, "P_s over %g-%g Hz vs GSL integral of "
                    "the linear interpolant (W)", lo, hi);
        /* contiguous one-third octaves add up to the total */
        double sum = 0, e0, e1, lo_k, hi_k;
        st_third_octave_edges(-22, &e0, &hi_k);
        st_third_octave_edges(-7, &lo_k, &e1);
        for (int k = -22; k <= -7; k++) {
            st_third_octave_edges(k, &lo_k, &hi_k);
            st_power_band_total(s, lo_k, hi_k, &b, NULL);
            sum += b.pt;
        }
        st_power_band_total(s, e0, e1, &b, NULL);
        st_test_rel(sum, b.pt, 1e-12, "sum of 16 one-third-octave P_t totals vs "
                    "the total over %.4g-%.4g Hz", e0, e1);
        /* the time record: mean square = the discrete sum Σ S_F / T, and
         * the trapezoid (RMS of st_power_force_rms) + its end corrections */
        double *sr = malloc(nk * sizeof *sr), *r = malloc(nt * sizeof *r);
        double *F = malloc(nt * sizeof *F);
        st_error e;
        if (st_time_history(T, k0, nk, s->sr, s->F, 1, 7, nt, r, F, &e) == ST_OK) {
            double ms = 0;
            for (size_t i = 0; i < nt; i++)
                ms += F[i] * F[i] / (double)nt;
            double y0 = creal(s->F[0] * conj(s->F[0])) * s->sr[0];
            double y1 = creal(s->F[nk - 1] * conj(s->F[nk - 1])) * s->sr[nk - 1];
            double rms = st_power_force_rms(s, 0, f[0], f[nk - 1]);
            double disc = rms * rms + 0.5 * (y0 + y1) / T;
            st_test_rel(ms, disc, 1e-9, "time history (T = %g s, %zu samples): "
                        "mean square force vs rms^2 (trapezoid) + end terms "
                        "(N^2)", T, nt);
        } else {
            st_test_true(0, "time history: %s", e.msg);
        }
        free(sr), free(r), free(F);
        gsl_interp_accel_free(acc);
        gsl_interp_free(li);
    }
    st_power_spectra_free(s);
    free(f);
}

static void test_levels(void)
{
    st_test_abs(st_power_level_db(1e-6), 60.0, 1e-12, "E_VL(1e-6 W) = 60 dB");
    st_test_abs(st_power_level_db(1e-12), 0.0, 1e-12, "E_VL(1e-12 W) = 0 dB");
    st_test_abs(st_power_level_db(2.385), 123.774883, 1e-6,
                "E_VL(2.385 W) = 120 + 10 lg 2.385 dB");
    st_test_true(isinf(st_power_level_db(0.0)) && st_power_level_db(0.0) < 0,
                 "E_VL(0) = -inf");
    st_test_abs(st_power_tl_db(1.0, 1e-3), 30.0, 1e-12, "E_TL(1 W, 1 mW) = 30 dB");
    st_test_abs(st_power_tl_db(4.0, 1.0), 6.0205999, 1e-6, "E_TL(4, 1) = 6.02 dB");
    st_test_true(isinf(st_power_tl_db(1.0, 0.0)), "E_TL(P_s = 0) = +inf");
}

static void test_peaks(void)
{
    /* Lorentzians at 100 (tall), 300, 600, plus a 1 dB ripple at 450 */
    size_t n = 1000, idx[8];
    double *y = malloc(n * sizeof *y);
    for (size_t i = 0; i < n; i++) {
        double x = (double)i;
        y[i] = 1.0 + 100.0 / (1 + pow((x - 100) / 5, 2)) +
               20.0 / (1 + pow((x - 300) / 8, 2)) +
               10.0 / (1 + pow((x - 600) / 3, 2)) +
               0.3 / (1 + pow((x - 450) / 2, 2));
    }
    size_t np = st_power_peaks(y, n, 3.0, 8, idx);
    st_test_true(np == 3 && idx[0] == 100 && idx[1] == 300 && idx[2] == 600,
                 "peaks of a synthetic spectrum, prominence 3 dB: %zu found at "
                 "%zu %zu %zu (expected 3 at 100 300 600, not the 1 dB ripple "
                 "at 450)", np, np > 0 ? idx[0] : 0, np > 1 ? idx[1] : 0,
                 np > 2 ? idx[2] : 0);
    np = st_power_peaks(y, n, 0.5, 8, idx);
    st_test_true(np == 4, "prominence 0.5 dB: the ripple is found too (%zu peaks)",
                 np);
    np = st_power_peaks(y, n, 3.0, 1, idx);
    st_test_true(np == 1 && idx[0] == 100, "max 1 peak: the most prominent (%zu)",
                 np ? idx[0] : 0);
    double plat[7] = {1, 2, 5, 5, 5, 2, 1};
    np = st_power_peaks(plat, 7, 3.0, 8, idx);
    st_test_true(np == 1 && idx[0] == 2, "a plateau counts once, at its first "
                 "sample (%zu peaks, at %zu)", np, np ? idx[0] : 0);
    free(y);
}

static void test_bands(void)
{
    double b[8][2];
    size_t n;
    st_error e;
    int rc = st_power_parse_bands("20-80,500-650,850-1100", b, 8, &n, &e);
    st_test_true(rc == ST_OK && n == 3 && b[0][0] == 20 && b[0][1] == 80 &&
                 b[1][0] == 500 && b[2][1] == 1100,
                 "--bands 20-80,500-650,850-1100: 3 bands read");
    const char *bad[] = {"80-20", "x", "20-", "20-80,,30-40", "-5-10", "0-10"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        rc = st_power_parse_bands(bad[i], b, 8, &n, &e);
        st_test_true(rc == ST_EINVAL, "--bands '%s' refused: %s", bad[i],
                     rc ? e.msg : "accepted");
    }
}

int main(void)
{
    openblas_set_num_threads(1);
    gsl_set_error_handler_off();
    test_levels();
    test_peaks();
    test_bands();
    test_balance(ST_BED_RIGID, "rigid");
    test_balance(ST_BED_BEAM, "beam");
    test_balance(ST_BED_PLATE, "plate");
    test_hand_factor();
    test_amplitude();
    test_parseval();
    return st_test_summary();
}
