/* src/core/st_impl.h — internals shared between the modules of slabtrack.
 *
 * One raise macro: ST_ERROR fills the caller's st_error (message, library
 * source line) and returns the code from the current function.  Set a
 * breakpoint on st_error_set to catch every error at its origin. */
#ifndef ST_IMPL_H
#define ST_IMPL_H

#include "slabtrack.h"

#if defined(__GNUC__)
#define ST_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define ST_PRINTF(a, b)
#endif

int st_error_set(st_error *err, int code, const char *src_file, int src_line,
                 const char *fmt, ...) ST_PRINTF(5, 6);

#define ST_ERROR(err, code, ...)                                              \
    do {                                                                      \
        return st_error_set((err), (code), __FILE__, __LINE__, __VA_ARGS__);  \
    } while (0)

/* Record an error without returning (for cleanup paths with goto). */
#define ST_ERROR_SET(err, code, ...)                                          \
    st_error_set((err), (code), __FILE__, __LINE__, __VA_ARGS__)

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* src/receptance/wave_load.c: p(x) = e^{iκx} u(x) of st_wave_load_response
 * for uniform κ_q = k0 + q dk (p[i + q n_resp]); scratch: at least
 * st_wave_load_scratch(t, n_resp, n_kappa) complex values. */
size_t st_wave_load_scratch(const st_track *t, size_t n_resp, size_t n_kappa);
int st_wave_load_periodic(const st_track *t, double f_hz, double k0,
                          double dk, size_t n_kappa, const st_point *resp,
                          size_t n_resp, st_rec_ws *ws, double complex *p,
                          double complex *scratch, st_error *err);

/* src/receptance/receptance_eval.c: n_fans fans, each one force force[g]
 * and its n_resp responses resp[g n_resp + i]: alpha[g n_resp + i] is the
 * deflection at resp[g n_resp + i] per unit force at force[g] (loading as
 * st_receptance_eval).  Workspace: st_rec_ws_alloc_groups(t, n_resp,
 * n_fans) or larger.  The moving formulation's receptance harmonics need
 * one fan per position over the period (one force, the wheel
 * separations), where square groups would repeat every pair. */
int st_receptance_eval_fans(const st_track *t, double f_hz,
                            st_loading loading, const st_point *force,
                            const st_point *resp, size_t n_resp,
                            size_t n_fans, st_rec_ws *ws,
                            double complex *alpha, st_error *err);

/* src/receptance/power_flow.c: Re Σ f_s* iω u_s of a cell = Re(u_rᴴ M u_r)
 * for the rail deflections u_r at its fasteners (rail-major, *n values;
 * M is *n × *n, at most 2048 entries), symmetric loading, one rail side. */
int st_track_bed_form(const st_track *t, double f_hz, st_rec_ws *ws,
                      double complex *M, int *n, st_error *err);

/* src/receptance/power_flow_reference.c: st_track_power as it was before
 * issue 10 (1 to 64 forces), the refactoring guard's reference. */
int st_track_power_reference(const st_track *t, double f_hz,
                             const st_point *pts, const double complex *F,
                             size_t n, double near_dist, st_rec_ws *ws,
                             st_power_parts *out, st_error *err);

#endif /* ST_IMPL_H */
