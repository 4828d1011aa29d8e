/* tests/test_bed_support.c — the isolating layer put under a free–free set
 * (src/bed/bed_support.c), MODEL.md §3.
 *
 * References, independent of the code under test:
 *  - a direct Ritz eigen solve of the plate with the Winkler layer in the
 *    stiffness (K + k_g ∫w², full unblocked matrices, LAPACKE_dsygvd here);
 *    with every mode of the basis retained the modal-basis solution must
 *    equal it to rounding, and converge to it as more free modes are kept;
 *  - thin models (mw = NULL, or a Kirchhoff-limit plate): the plain shift
 *    ω² = ω_free² + k_g/μ is exact;
 *  - Rayleigh: adding the layer stiffness to a thick plate cannot raise a
 *    frequency above the plain shift (the layer does not carry the rotary
 *    inertia). */
#include <complex.h>
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "../src/bed/bed_impl.h"
#include "st_test.h"

#define N_CMP 10 /* supported frequencies compared */

/* Direct solve: the N_CMP lowest frequencies (Hz) with the layer in K. */
static int direct_freqs(const st_case *c, double k_g, double *f)
{
    st_error e;
    size_t n = st_plate_ritz_size(c->slab.basis_order);
    double *K = malloc(n * n * sizeof *K), *M = malloc(n * n * sizeof *M);
    double *ev = malloc(n * sizeof *ev);
    int rc = !K || !M || !ev ||
             st_plate_ritz_matrices(c, k_g, K, M, NULL, &e) != ST_OK;
    if (!rc)
        rc = LAPACKE_dsygvd(LAPACK_COL_MAJOR, 1, 'N', 'U', (lapack_int)n, K,
                            (lapack_int)n, M, (lapack_int)n, ev) != 0;
    for (int i = 0; i < N_CMP && !rc; i++)
        f[i] = sqrt(ev[i]) / (2.0 * M_PI);
    free(K);
    free(M);
    free(ev);
    return rc;
}

/* The reference case with a basis of order 14 (675 Ritz functions): the
 * identities tested here hold for any basis, and the direct solves of the
 * default order 24 (1875 functions) would take a minute. */
static void ref_case(st_case *c)
{
    st_case_reference(c);
    c->slab.basis_order = 14;
}

static int free_set(double f_max, st_case *c, st_bed_modes **m)
{
    st_error e;
    ref_case(c);
    c->slab.f_max = f_max;
    if (st_bed_plate_free_modes(c, m, &e)) {
        st_test_true(0, "free plate (f_max %g Hz): %s", f_max, e.msg);
        return 1;
    }
    return 0;
}

static double max_err(const st_bed_modes *s, const double *ref)
{
    double worst = 0.0;
    for (int i = 0; i < N_CMP; i++)
        worst = fmax(worst, fabs(sqrt(s->omega2[i]) / (2.0 * M_PI) - ref[i]) /
                                ref[i]);
    return worst;
}

static void test_direct(double k_g)
{
    static const double fmaxs[4] = {2500.0, 4000.0, 8000.0, 1e12};
    st_case c;
    st_error e;
    double ref[N_CMP];
    ref_case(&c);
    double mu = 749.5; /* replaced by the section's value below */
    st_section sec;
    if (st_section_eval(&c.slab, &sec, &e) || direct_freqs(&c, k_g, ref)) {
        st_test_true(0, "direct solve at k_g = %g", k_g);
        return;
    }
    mu = sec.mu;
    st_test_note("k_g = %g MPa/m: modal-basis solution vs direct solve "
                 "(first %d supported modes)", k_g * 1e-6, N_CMP);
    st_test_note("%12s %8s %14s", "free f_max", "modes", "max rel err");
    for (int k = 0; k < 4; k++) {
        st_bed_modes *f = NULL, *s = NULL;
        if (free_set(fmaxs[k], &c, &f))
            return;
        if (st_bed_support(f, k_g, 0.1, mu, 0.02, &s, &e)) {
            st_test_true(0, "support: %s", e.msg);
            st_bed_modes_free(f);
            return;
        }
        double err = max_err(s, ref);
        st_test_note("%12g %8zu %14.3e", fmaxs[k], f->n_modes, err);
        if (k == 3)
            st_test_le(err, 1e-6, "k_g = %g MPa/m, all %zu basis modes "
                       "retained: supported = direct within", k_g * 1e-6,
                       f->n_modes);
        if (k == 0)
            st_test_le(err, 1e-3, "k_g = %g MPa/m, modes <= 2500 Hz "
                       "retained: first %d within", k_g * 1e-6, N_CMP);
        st_bed_modes_free(f);
        st_bed_modes_free(s);
    }
}

/* Thin models: mw = NULL gives the plain shift; the input is untouched. */
static void test_shift(void)
{
    st_case c;
    st_error e;
    st_bed_modes *f = NULL, *s = NULL;
    if (free_set(2500.0, &c, &f))
        return;
    free(f->mw);
    f->mw = NULL;
    size_t nm = f->n_modes;
    double *w2 = malloc(nm * sizeof *w2), *sh = malloc(nm * f->n_nodes *
                                                       sizeof *sh);
    if (!w2 || !sh)
        goto done;
    memcpy(w2, f->omega2, nm * sizeof *w2);
    memcpy(sh, f->shape, nm * f->n_nodes * sizeof *sh);
    double k = 100e6, mu = 749.5;
    if (st_bed_support(f, k, 0.1, mu, 0.02, &s, &e)) {
        st_test_true(0, "support: %s", e.msg);
        goto done;
    }
    double worst = 0.0, eta = 0.0;
    for (size_t i = 0; i < nm; i++) {
        worst = fmax(worst, fabs(s->omega2[i] - (w2[i] + k / mu)) /
                                (w2[i] + k / mu));
        eta = fmax(eta, fabs(s->eta_omega2[i] - 0.1 * k / mu));
    }
    st_test_le(worst, 1e-15, "mw = NULL: omega^2 = omega_free^2 + k_g/mu "
               "(max rel err over %zu modes)", nm);
    st_test_le(eta, 1e-9, "mw = NULL: eta_omega2 = eta_g k_g/mu (abs err)");
    st_test_true(!memcmp(w2, f->omega2, nm * sizeof *w2) &&
                 !memcmp(sh, f->shape, nm * f->n_nodes * sizeof *sh),
                 "the input set is unchanged");
    st_test_true(s->supported == 1 && s->mw == NULL && s->zeta[0] == 0.02,
                 "result: supported = 1, mw = NULL, zeta set");
done:
    free(w2);
    free(sh);
    st_bed_modes_free(f);
    st_bed_modes_free(s);
}

/* Supported frequencies against the plain shift, for a plate of case c. */
static double shift_deficit(st_case *c, double k_g, int print, double *eta_ok)
{
    st_error e;
    st_section sec;
    st_bed_modes *f = NULL, *s = NULL;
    if (st_section_eval(&c->slab, &sec, &e) || st_bed_plate_free_modes(c, &f, &e) ||
        st_bed_support(f, k_g, 0.1, sec.mu, 0.02, &s, &e)) {
        st_test_true(0, "plate on the layer: %s", e.msg);
        st_bed_modes_free(f);
        return NAN;
    }
    double worst = 0.0, kmu = k_g / sec.mu;
    *eta_ok = 1.0;
    for (size_t i = 0; i < s->n_modes && i < N_CMP; i++) {
        double fs = sqrt(s->omega2[i]) / (2.0 * M_PI);
        double fsh = sqrt(f->omega2[i] + kmu) / (2.0 * M_PI);
        worst = fmax(worst, 1.0 - fs / fsh);
        if (fs > fsh * (1.0 + 1e-12) || s->eta_omega2[i] > 0.1 * kmu * 1.0000001)
            *eta_ok = 0.0;
        if (print)
            st_test_note("  %2zu %-14s supported %8.2f Hz, shift %8.2f Hz, "
                         "%6.3f %% below", i + 1, s->label[i], fs, fsh,
                         100.0 * (1.0 - fs / fsh));
    }
    st_bed_modes_free(f);
    st_bed_modes_free(s);
    return worst;
}

static void test_thick_thin(void)
{
    st_case c;
    double ok;
    ref_case(&c);
    st_test_note("reference (thick) plate on k_g = 900 MPa/m:");
    double d = shift_deficit(&c, 900e6, 1, &ok);
    st_test_true(ok == 1.0, "thick plate: every supported frequency <= plain "
                 "shift, eta share <= eta_g k_g/mu");
    st_test_le(d, 0.015, "thick plate, 900 MPa/m: largest deficit vs plain "
               "shift (MODEL.md: up to ~1 %%)");
    st_test_true(d > 1e-4, "thick plate: the deficit is real (%.3f %%)",
                 100.0 * d);
    /* Kirchhoff limit: the same plan form 0.02 and 0.01 m thick.  The
     * deficit comes from the rotary inertia I_ρ/μ = h²/12, so it must
     * vanish about like h² (the modes and their ω_free change with h too,
     * so the ratio is not exactly 4): the plain shift is the thin limit. */
    double dh[2];
    for (int k = 0; k < 2; k++) {
        c.slab.slab.height = 0.01 / (k + 1);
        c.slab.filling.height = 0.01 / (k + 1);
        c.slab.f_max = 300.0;
        dh[k] = shift_deficit(&c, 900e6, 0, &ok);
    }
    st_test_note("thin plates on 900 MPa/m: largest deficit %.3e (h = 0.02 m),"
                 " %.3e (h = 0.01 m)", dh[0], dh[1]);
    st_test_le(dh[1], 1e-4, "thin (h = 0.01 m) plate: supported ~ plain "
               "shift, largest deficit");
    st_test_true(dh[0] / dh[1] >= 3.5, "thin plates: deficit ratio %.3f >= "
                 "3.5 for h halved (vanishes in the Kirchhoff limit)",
                 dh[0] / dh[1]);
}

static void test_errors(void)
{
    st_case c;
    st_error e;
    st_bed_modes *f = NULL, *s = NULL;
    if (free_set(500.0, &c, &f))
        return;
    st_test_true(st_bed_support(f, -1.0, 0.1, 749.5, 0.02, &s, &e) ==
                     ST_EINVAL && !s, "negative k_g refused: %s", e.msg);
    st_test_true(st_bed_support(f, 1e8, 0.1, 0.0, 0.02, &s, &e) ==
                     ST_EINVAL && !s, "zero mu refused: %s", e.msg);
    st_bed_modes_free(f);
}

int main(void)
{
    gsl_set_error_handler_off();
    test_direct(25e6);
    test_direct(900e6);
    test_shift();
    test_thick_thin();
    test_errors();
    return st_test_summary();
}
