/* tests/test_gsl_default.c — the library never aborts under GSL's default
 * error handler (which aborts on any GSL error): this program does NOT
 * call gsl_set_error_handler_off, unlike the CLI, and runs the paths that
 * call GSL (beam and plate free modes and their root and minimum
 * searches, roughness integrals, the Hertz contact patch, receptances of
 * a beam bed, a time history, design samples, a calibration), including
 * inputs at their limits.  An abort ends the program without its summary:
 * run_tests.sh counts it.
 *
 * GSL errors that no precondition of the library can rule out: a GSL
 * allocation that fails (gsl_*_alloc calls the error handler with
 * GSL_ENOMEM before it returns NULL).  This program replaces malloc,
 * calloc and realloc (glibc's __libc_* underneath) and makes the n-th
 * allocation made by libgsl itself fail, for every n the call makes:
 * each must come back as an error code, the program still running.  (Not
 * under a sanitizer, whose runtime owns malloc.) */
#define _GNU_SOURCE /* dl_iterate_phdr */
#include <complex.h>
#include <errno.h>
#include <link.h>
#include <math.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_sf_bessel.h>

#include "slabtrack.h"
#include "slabtrack_calib.h"
#include "slabtrack_study.h"
#include "st_test.h"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define FAULTS 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(memory_sanitizer)
#define FAULTS 0
#endif
#endif
#ifndef FAULTS
#define FAULTS 1
#endif

#if FAULTS
void *__libc_malloc(size_t n);
void *__libc_calloc(size_t n, size_t size);
void *__libc_realloc(void *p, size_t n);

/* The executable segments of libgsl.so (not libgslcblas). */
static uintptr_t gsl_lo[8], gsl_hi[8];
static int gsl_nseg;
static atomic_long gsl_allocs;  /* allocations by libgsl since the reset */
static atomic_long gsl_fail_at; /* the one to fail (1-based), 0: none */

static int find_gsl(struct dl_phdr_info *info, size_t size, void *data)
{
    (void)size, (void)data;
    if (!info->dlpi_name || !strstr(info->dlpi_name, "/libgsl.so"))
        return 0;
    for (int i = 0; i < info->dlpi_phnum && gsl_nseg < 8; i++) {
        const ElfW(Phdr) *ph = &info->dlpi_phdr[i];
        if (ph->p_type == PT_LOAD && (ph->p_flags & PF_X)) {
            gsl_lo[gsl_nseg] = info->dlpi_addr + ph->p_vaddr;
            gsl_hi[gsl_nseg++] = info->dlpi_addr + ph->p_vaddr + ph->p_memsz;
        }
    }
    return 1;
}

static int fail_now(const void *caller)
{
    uintptr_t a = (uintptr_t)caller;
    int gsl = 0;
    for (int i = 0; i < gsl_nseg; i++)
        gsl |= a >= gsl_lo[i] && a < gsl_hi[i];
    if (!gsl)
        return 0;
    long n = atomic_fetch_add(&gsl_allocs, 1) + 1;
    if (n != atomic_load(&gsl_fail_at))
        return 0;
    errno = ENOMEM;
    return 1;
}

void *malloc(size_t n)
{
    return fail_now(__builtin_return_address(0)) ? NULL : __libc_malloc(n);
}

void *calloc(size_t n, size_t size)
{
    return fail_now(__builtin_return_address(0)) ? NULL
                                                 : __libc_calloc(n, size);
}

void *realloc(void *p, size_t n)
{
    return fail_now(__builtin_return_address(0)) ? NULL : __libc_realloc(p, n);
}

/* Run call(ctx) once to count its GSL allocations, then once for each of
 * them failing (at most max_runs, spread over them); each run must return
 * an error (non-zero), never abort.  Returns the count. */
static long each_gsl_alloc_fails(const char *what, int (*call)(void *),
                                 void *ctx, long max_runs)
{
    atomic_store(&gsl_fail_at, 0);
    atomic_store(&gsl_allocs, 0);
    int rc0 = call(ctx);
    long n = atomic_load(&gsl_allocs);
    long runs = 0, refused = 0;
    long step = n > max_runs ? (n + max_runs - 1) / max_runs : 1;
    for (long i = 1; i <= n; i += step) {
        atomic_store(&gsl_allocs, 0);
        atomic_store(&gsl_fail_at, i);
        refused += call(ctx) != 0;
        runs++;
    }
    atomic_store(&gsl_fail_at, 0);
    st_test_true(rc0 == 0 && n > 0 && refused == runs,
                 "%s: %ld GSL allocations; made to fail one at a time (%ld "
                 "runs, every %ld), under GSL's default handler: %ld of %ld "
                 "came back as an error, none aborted", what, n, runs, step,
                 refused, runs);
    return n;
}
#endif /* FAULTS */

static void modes(st_bed_model model, double f_max, const char *what)
{
    st_case c;
    st_case_reference(&c);
    c.slab.model = model;
    c.slab.f_max = f_max;
    st_bed_modes *m = NULL;
    st_error e = {0};
    int rc = model == ST_BED_BEAM ? st_bed_beam_free_modes(&c, &m, &e)
                                  : st_bed_plate_free_modes(&c, &m, &e);
    st_test_true(rc == ST_OK || e.msg[0], "%s, f_max %g Hz, default GSL "
                 "handler: returned (%s)", what, f_max,
                 rc == ST_OK ? "ok" : e.msg);
    st_bed_modes_free(m);
}

#if FAULTS
static int call_modes(void *ctx)
{
    const st_case *c = ctx;
    st_bed_modes *m = NULL;
    st_error e = {0};
    int rc = c->slab.model == ST_BED_BEAM ? st_bed_beam_free_modes(c, &m, &e)
                                          : st_bed_plate_free_modes(c, &m, &e);
    st_bed_modes_free(m);
    return rc;
}

static int call_contact(void *ctx)
{
    return !isfinite(st_contact_filter2(ctx, 1e5, 0.05));
}

static int call_sample(void *ctx)
{
    const st_design_axis ax[2] = {{1e7, 1e9, 1, 0}, {0.05, 0.3, 0, 0}};
    double *v = NULL;
    st_error e = {0};
    int rc = st_design_sample(*(const int *)ctx, ax, 2, 16, 7, &v, &e);
    free(v);
    return rc;
}

static int call_time_history(void *ctx)
{
    (void)ctx;
    enum { NK = 8, NT = 64 };
    double sr[NK], r[NT], F[NT];
    double complex H[NK];
    for (int k = 0; k < NK; k++)
        sr[k] = 1e-10, H[k] = 1e8;
    st_error e = {0};
    return st_time_history(1.0, 1, NK, sr, H, 1, 3, NT, r, F, &e);
}

typedef struct {
    st_case c;
    st_sensors *s;
    st_measured *m;
    st_calib_key k;
} calib_ctx;

static int call_calibrate(void *ctx)
{
    calib_ctx *x = ctx;
    st_calib_opts o;
    st_calib_opts_init(&o);
    st_calib_result *r = NULL;
    st_error e = {0};
    int rc = st_calibrate(&x->c, x->s, x->m, &x->k, 1, &o, &r, &e);
    st_calib_result_free(r);
    return rc;
}

/* The reference plate on its layer, one key fitted to three rigid-body
 * modes measured at seven sensors (as test_calib's close modes). */
static int calib_setup(calib_ctx *x)
{
    st_case_reference(&x->c);
    x->c.slab.basis_order = 14;
    const char *sens = "name,x_m,y_m\nA,0.3,0.9\nB,1.4,-0.9\nC,2.8,0\n"
                       "D,2.8,1.1\nE,4.2,-1.1\nF,5.3,0.9\nG,5.3,-0.9\n";
    st_error e = {0};
    x->s = NULL;
    x->m = NULL;
    if (st_sensors_parse(sens, strlen(sens), "s.csv", &x->s, &e))
        return 1;
    char text[1024];
    int len = snprintf(text, sizeof text, "freq_hz,A,B,C,D,E,F,G\n");
    const double fm[3] = {173.5, 174.4, 175.2}; /* bounce, pitch, roll */
    for (int j = 0; j < 3; j++) {
        len += snprintf(text + len, sizeof text - (size_t)len, "%g", fm[j]);
        for (size_t k = 0; k < x->s->n; k++)
            len += snprintf(text + len, sizeof text - (size_t)len, ",%g",
                            j == 0 ? 1.0 : j == 1 ? x->s->xy[2 * k] - 2.8
                                                  : x->s->xy[2 * k + 1]);
        len += snprintf(text + len, sizeof text - (size_t)len, "\n");
    }
    return st_measured_parse(text, (size_t)len, "m.csv", x->s, &x->m, &e) ||
           st_calib_key_parse("isolating_layer.k", &x->c, &x->k, &e);
}

static int caller_handler_calls;
static void caller_handler(const char *reason, const char *file, int line,
                           int gsl_errno)
{
    (void)reason, (void)file, (void)line, (void)gsl_errno;
    caller_handler_calls++;
}

/* A caller's own handler: not called for the library's GSL errors, and
 * in place again when the library returns. */
static void caller_handler_kept(st_case *c)
{
    gsl_error_handler_t *before = gsl_set_error_handler(caller_handler);
    atomic_store(&gsl_allocs, 0);
    atomic_store(&gsl_fail_at, 1);
    int rc = call_modes(c);
    atomic_store(&gsl_fail_at, 0);
    gsl_error_handler_t *after = gsl_set_error_handler(before);
    st_test_true(rc == ST_ENOMEM && caller_handler_calls == 0 &&
                 after == caller_handler,
                 "beam free modes, first GSL allocation failing, under the "
                 "caller's handler: %s (ST_ENOMEM), the caller's handler "
                 "called %d times (0) and in place afterwards (%s)",
                 st_strerror(rc), caller_handler_calls,
                 after == caller_handler ? "yes" : "no");
    gsl_set_error_handler(caller_handler);
    gsl_sf_result r;
    int st = gsl_sf_bessel_J1_e(1e-310, &r); /* underflow: GSL_EUNDRFLW */
    st_test_true(caller_handler_calls == 1 && st == GSL_EUNDRFLW,
                 "and GSL's own errors outside the library reach it (%d call, "
                 "status %d)", caller_handler_calls, st);
    gsl_set_error_handler(before);
}

/* Every GSL allocation of the library's GSL paths made to fail. */
static void gsl_alloc_faults(void)
{
    dl_iterate_phdr(find_gsl, NULL);
    if (!st_test_true(gsl_nseg > 0, "libgsl.so's code found (%d segments)",
                      gsl_nseg))
        return;
    st_case c;
    st_case_reference(&c);
    c.slab.model = ST_BED_BEAM;
    each_gsl_alloc_fails("beam free modes", call_modes, &c, 50);
    caller_handler_kept(&c);
    st_case_reference(&c);
    /* 23 Gauss points, a rule GSL computes (it holds 2-20, 32, 64, ...
     * precomputed, which allocate nothing: the roughness's 20) */
    c.slab.basis_order = 21;
    each_gsl_alloc_fails("plate free modes (order 21)", call_modes, &c, 50);
    st_case_reference(&c);
    c.contact.filter = 1;
    each_gsl_alloc_fails("Hertz contact filter", call_contact, &c, 50);
    int sobol = ST_SAMPLE_SOBOL, lhs = ST_SAMPLE_LHS;
    each_gsl_alloc_fails("Sobol sample", call_sample, &sobol, 50);
    each_gsl_alloc_fails("Latin hypercube", call_sample, &lhs, 50);
    each_gsl_alloc_fails("time history", call_time_history, NULL, 50);
    calib_ctx x;
    if (st_test_true(calib_setup(&x) == 0, "calibration set up"))
        each_gsl_alloc_fails("calibration (1 key, 3 modes)", call_calibrate,
                             &x, 12);
    st_measured_free(x.m);
    st_sensors_free(x.s);
}
#endif /* FAULTS */

int main(void)
{
#if FAULTS
    gsl_alloc_faults();
#else
    printf("skip: GSL allocation failures (a sanitizer owns malloc)\n");
#endif
    modes(ST_BED_BEAM, 2500.0, "beam free modes");
    modes(ST_BED_BEAM, 1.0, "beam free modes, cut-off below the first");
    modes(ST_BED_BEAM, 2e4, "beam free modes, high cut-off");
    modes(ST_BED_PLATE, 500.0, "plate free modes");

    st_case c;
    st_case_reference(&c);
    c.slab.model = ST_BED_BEAM;
    c.contact.filter = 1;
    st_error e = {0};
    st_roughness *r = NULL;
    int rc = st_roughness_alloc(&c, &r, &e);
    st_test_true(rc == ST_OK, "roughness (Sato, Hertz filter), default GSL "
                 "handler (%s)", rc ? e.msg : "ok");
    if (r) {
        double s = st_roughness_psd_n(r, 1.0) + st_roughness_psd_n(r, 1e-9) +
                   st_roughness_psd_n(r, 1e9);
        st_test_true(isfinite(s), "roughness PSD at 1, 1e-9 and 1e9 1/m is "
                     "finite: %g", s);
        st_roughness_free(r);
    }
    double f2 = st_contact_filter2(&c, 1e5, 1e-4) + st_contact_filter2(&c, 1e5, 10.0);
    st_test_true(isfinite(f2), "Hertz contact filter at 0.1 mm and 10 m: %g", f2);

    st_track *t = NULL;
    rc = st_track_alloc(&c, &t, &e);
    st_test_true(rc == ST_OK, "beam-bed track, default GSL handler (%s)",
                 rc ? e.msg : "ok");
    if (t) {
        st_rec_ws *ws = st_rec_ws_alloc(t, 1);
        st_point p = {3.115, 0};
        double complex a = 0;
        int bad = 0;
        for (double f = 1.0; f <= 2000.0 && ws; f *= 1.5)
            if (st_receptance_eval(t, f, ST_LOAD_SYMMETRIC, &p, 1, &p, 1, ws,
                                   &a, &e) != ST_OK || !isfinite(cabs(a)))
                bad++;
        st_test_true(ws && bad == 0, "beam-bed receptances 1-2000 Hz (%d bad)",
                     bad);
        st_rec_ws_free(ws);
        st_track_free(t);
    }
    return st_test_summary();
}
