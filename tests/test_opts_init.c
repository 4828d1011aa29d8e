/* tests/test_opts_init.c — every public options struct's st_X_opts_init
 * against the defaults documented for it (docs/LIBRARY.md, "Options"):
 * each is initialised twice, once over zeros and once over 0xA5 bytes,
 * and the two must be the same bytes (so _init sets every field: nothing
 * is left to what the caller's memory held), then each field is compared
 * with the documented value, written here from the table, not from the
 * library. */
#include <math.h>
#include <string.h>

#include "slabtrack.h"
#include "slabtrack_calib.h"
#include "slabtrack_compare.h"
#include "slabtrack_modal.h"
#include "slabtrack_study.h"
#include "slabtrack_timedomain.h"
#include "st_test.h"

/* Initialise *zero over zeros and *junk over 0xA5 bytes and check the
 * two are byte-identical. */
#define INIT_BOTH(type, init, zero, junk)                                     \
    do {                                                                      \
        memset(&(zero), 0, sizeof(zero));                                     \
        memset(&(junk), 0xA5, sizeof(junk));                                  \
        init(&(zero));                                                        \
        init(&(junk));                                                        \
        st_test_true(memcmp(&(zero), &(junk), sizeof(type)) == 0,             \
                     #init ": every byte set (over zeros = over 0xA5, %zu "   \
                     "bytes)", sizeof(type));                                 \
    } while (0)

static void test_study(void)
{
    st_study_opts o, j;
    INIT_BOTH(st_study_opts, st_study_opts_init, o, j);
    st_test_true(o.formulation == ST_STUDY_STATIONARY && o.near_dist == 0.0 &&
                     o.modes == 1 && o.modes_fmax == 200.0 && !o.bands &&
                     o.n_bands == 0 && o.n_threads == 0,
                 "st_study_opts: stationary, near 0 m, modes on to 200 Hz, "
                 "no bands, threads 0");
}

static void test_moving(void)
{
    st_moving_opts o, j;
    INIT_BOTH(st_moving_opts, st_moving_opts_init, o, j);
    st_test_true(o.harmonics == 0 && o.n_xi == 0 && o.quasi_static == 0 &&
                     o.kappa_max == 12.0 && o.reference == 0,
                 "st_moving_opts: N 0, n_xi automatic, exact, kappa_max "
                 "12 rad/m, not the reference path");
}

static void test_response(void)
{
    st_response_opts o, j;
    INIT_BOTH(st_response_opts, st_response_opts_init, o, j);
    st_test_true(o.fmin == 0.0 && o.fmax == 0.0 && o.df == 0.0 &&
                     o.window_s == 0.0 && o.roughness_only == 0 &&
                     o.time_history == 0 && o.seed == 1,
                 "st_response_opts: no band, default window, parametric "
                 "on, no history, seed 1");
}

static void test_power(void)
{
    st_power_opts o, j;
    INIT_BOTH(st_power_opts, st_power_opts_init, o, j);
    st_test_true(o.near_dist == 0.0 && o.n_threads == 0,
                 "st_power_opts: near 0 m, threads 0");
    st_moving_spectra_opts m, mj;
    INIT_BOTH(st_moving_spectra_opts, st_moving_spectra_opts_init, m, mj);
    st_test_true(m.power == 0 && m.parametric == 0 && !m.rough && !m.bed &&
                     !m.progress && !m.progress_ctx,
                 "st_moving_spectra_opts: forces only, roughness and bed "
                 "built, no progress");
    st_sweep_opts w, wj;
    INIT_BOTH(st_sweep_opts, st_sweep_opts_init, w, wj);
    st_test_true(!w.key && !w.values && w.n_values == 0 &&
                     w.near_dist == 0.0 && w.n_threads == 0 && w.modes == 1 &&
                     w.log_spacing == 0 && !w.progress && !w.ctx,
                 "st_sweep_opts: no key, near 0 m, threads 0, modes on, "
                 "linear, no progress");
}

static void test_modal(void)
{
    st_cm_opts c, cj;
    INIT_BOTH(st_cm_opts, st_cm_opts_init, c, cj);
    st_test_true(c.n_units == 0 && c.elems_per_span == 6 &&
                     c.rail_clamped == 0 && c.no_wheel == 0 && c.free_ends == 0,
                 "st_cm_opts: the case's units, 6 elements a span, sliding "
                 "ends, one wheel");
    st_modes_opts m, mj;
    INIT_BOTH(st_modes_opts, st_modes_opts_init, m, mj);
    st_test_true(m.f_max == 200.0 && m.cut_factor == 1.5 && m.damped == 1,
                 "st_modes_opts: 200 Hz, cut factor 1.5, damped");
    st_cmap_opts p, pj;
    INIT_BOTH(st_cmap_opts, st_cmap_opts_init, p, pj);
    st_test_true(!p.key && !p.values && p.n_values == 0 && p.f_max == 200.0 &&
                     p.mac_min == 0.3 && p.threshold == 0.5 &&
                     p.log_spacing == 0 && p.n_units == 0 &&
                     p.elems_per_span == 0 && p.n_threads == 0 &&
                     p.full_rebuild == 0 && !p.progress && !p.progress_ctx,
                 "st_cmap_opts: 200 Hz, MAC 0.3, threshold 0.5, linear, "
                 "default model, threads 0, fast path, no progress");
}

static void test_calib(void)
{
    st_calib_opts o, j;
    INIT_BOTH(st_calib_opts, st_calib_opts_init, o, j);
    st_test_true(o.mac_min == 0.8 && o.mac_weight == 0.0 && o.free_free == 0 &&
                     o.max_iter == 100 && o.max_passes == 5 && !o.progress &&
                     !o.progress_ctx,
                 "st_calib_opts: MAC 0.8, frequencies only, supported, 100 "
                 "iterations, 5 passes, no progress");
}

static void test_compare(void)
{
    st_fp_compare_opts o, j;
    INIT_BOTH(st_fp_compare_opts, st_fp_compare_opts_init, o, j);
    st_test_true(o.band_lo == 0.0 && o.band_hi == 0.0 && o.seg == 0 &&
                     o.window_s == 0.0 && o.df == 0.0 &&
                     o.roughness_only == 0 && !o.progress && !o.progress_ctx,
                 "st_fp_compare_opts: every limit 0 (default), parametric "
                 "on, no progress");
}

static void test_timedomain(void)
{
    st_td_opts o, j;
    INIT_BOTH(st_td_opts, st_td_opts_init, o, j);
    st_test_true(o.dt == 5e-5 && o.n_el == 6 && o.n_units == 13 &&
                     o.end_units == 3 && o.end_alpha == 400.0 &&
                     o.run_in == 0.25 && o.duration == 2.0 &&
                     o.f_ref == 500.0 && o.rough_fmin == 2.0 &&
                     o.rough_fmax == 1500.0 && o.seed == 1 &&
                     o.dynamic_only == 0 && o.reference == 0 && !o.at &&
                     o.n_at == 0 && o.esd_fmax == 2000.0 &&
                     o.n_histories == 1,
                 "st_td_opts: dt 5e-5 s, 6 elements, 13 units, 3 absorbing "
                 "at 400/s, run-in 0.25 s, 2 s, f_ref 500 Hz, roughness "
                 "2-1500 Hz, seed 1, static load, condensed solver, no "
                 "points, ESDs to 2000 Hz, one history");
}

int main(void)
{
    test_moving();
    test_response();
    test_power();
    test_study();
    test_modal();
    test_calib();
    test_compare();
    test_timedomain();
    return st_test_summary();
}
