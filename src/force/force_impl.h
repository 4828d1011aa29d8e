/* src/force/force_impl.h — internals of the moving-load module:
 * the moving-load Green's function (doppler.c) as moving.c uses it. */
#ifndef MOVING_LOAD_IMPL_H
#define MOVING_LOAD_IMPL_H

#include "st_impl.h"

/* doppler.c: add to the quasi-stationary receptance harmonics coef
 * (ni × (4N+1) × nw², as moving.c keeps them, at (i + phi)δ, phi = ½ or 0)
 * the Doppler correction of the moving-load Green's function, wavenumbers
 * |κ| ≤ kappa_max (rad/m), positions x0 of the wheels at t = 0; thin: a
 * lattice ring longer than twice the minimum is thinned to it (0: the
 * full lattice of before issue 10, the regression guard's reference). */
int st_doppler_correct(const st_track *t, double speed, const double *x0,
                       size_t nw, int N, int n_xi, double delta, double phi,
                       size_t ni, double kappa_max, int thin,
                       double complex *coef, st_error *err);
/* The same for the coefficient frequencies i with want[i] != 0 only (a
 * band-limited st_moving_solve; want NULL: every i, st_doppler_correct);
 * the others' coef are left as they are.  The lattice's ring keeps at
 * least ring_min units (and st_doppler_correct's 12): refined when v/δ is
 * shorter, never thinned below it. */
int st_doppler_correct_band(const st_track *t, double speed,
                            const double *x0, size_t nw, int N, int n_xi,
                            double delta, double phi, size_t ni,
                            double kappa_max, int thin, long ring_min,
                            const unsigned char *want,
                            double complex *coef, st_error *err);
/* The same with a ring per Ω (docs/MOVING.md, "Session 10: a ring per
 * Ω"): Ω_k (k < ni) sums its κ on the sub-ring of the lattice's points
 * j times coarser (a ring j times shorter, the largest j that keeps need[k]
 * units, 12 units and 78 m); need NULL: st_doppler_correct_band. */
int st_doppler_correct_rings(const st_track *t, double speed,
                             const double *x0, size_t nw, int N, int n_xi,
                             double delta, double phi, size_t ni,
                             double kappa_max, int thin, long ring_min,
                             const double *need, const unsigned char *want,
                             double complex *coef, st_error *err);

/* The same with a κ range per Ω as well (docs/MOVING.md, "Session 10: a
 * κ range per Ω"): Ω_k sums its κ over |κ| ≤ kappa[k] (rad/m, at most
 * kappa_max, the lattice's range); kappa NULL: st_doppler_correct_rings.
 * A lattice row solves the hull of the columns the Ω it serves use. */
int st_doppler_correct_ranges(const st_track *t, double speed,
                              const double *x0, size_t nw, int N, int n_xi,
                              double delta, double phi, size_t ni,
                              double kappa_max, int thin, long ring_min,
                              const double *need, const double *kappa,
                              const unsigned char *want,
                              double complex *coef, st_error *err);

/* st_doppler_correct_ranges on the fast path (thin, every Ω wanted),
 * with the travelling-wave solves it made, the lattice's κ columns solved
 * over every row, in *columns (the cost the ranges set; the tests'
 * count). */
int st_doppler_correct_columns(const st_track *t, double speed,
                               const double *x0, size_t nw, int N, int n_xi,
                               double delta, double phi, size_t ni,
                               double kappa_max, long ring_min,
                               const double *need, const double *kappa,
                               double complex *coef, size_t *columns,
                               st_error *err);

/* doppler.c: st_doppler_correct for the parametric lines, on their grid
 * q f_pass (q < nq, phi = 0: the static load is row 0) with a lattice
 * ring of `ring` units (≥ 2): the lattice runs on f_pass / ring, the rows
 * q·ring solve every κ (κ ≥ 0 on a mirror-symmetric cell) and the rows
 * between only the residue their moving terms use, about 1/ring of them;
 * the κ step is not thinned.  Equals st_doppler_correct on the grid
 * f_pass / ring (thin 0, every ring-th row kept) to rounding and the
 * sample grid's shift (tests/test_parametric_lines.c). */
int st_doppler_correct_lines(const st_track *t, double speed,
                             const double *x0, size_t nw, int N, int n_xi,
                             double f_pass, size_t nq, int ring,
                             double kappa_max, double complex *coef,
                             st_error *err);

/* doppler.c: the one-sided PSDs (W/Hz, one rail side) at the moving
 * formulation's frequencies (k + ½)δ, k < nk_out, of the track-bed power
 * (psd) and of the power each wheel puts into the track (in_psd, nk_out ×
 * nw, may be NULL), from its Hill forces F (nk_out × (2N+1) × nw, per unit
 * roughness) and the roughness PSD sr (m²/Hz at the same frequencies);
 * n_xi positions per period for the Fourier coefficients (≥ 4N + 1).
 * A lattice row that no component of nonzero sr reaches is not solved
 * (a band-limited solve zeroes the components the band does not need).
 * thin: on a mirror-symmetric cell the rows solve κ ≥ 0 only (0: both
 * signs, the path before, the regression guard's reference).  Its ring
 * is v/δ, refined to ≥ 12 units only (a longer ring refined changes its
 * κ quadrature's rows: docs/MOVING.md, "The ring against the wheel
 * separations"). */
int st_doppler_bed_power(const st_track *t, double speed, const double *x0,
                         size_t nw, int N, int n_xi, double delta,
                         size_t nk_out, const double complex *F,
                         const double *sr, double kappa_max, int thin,
                         double *psd, double *in_psd, st_error *err);

/* moving.c: st_moving_solve with the rough-rail lattices' ring (its
 * decay rule, docs/MOVING.md) times ring_scale for every Ω (1: the
 * uniform ring of before session 10; st_moving_solve gives an Ω whose
 * waves allow it a sub-ring, st_moving_rough_needs; 2: the convergence
 * checks of tests/test_moving_ring.c). */
int st_moving_solve_ring(const st_track *t, const st_moving_opts *o,
                         double fmax, double df, double ring_scale,
                         st_moving **out, st_error *err);

/* moving.c: the ring (in units) of the parametric excitation's Doppler
 * lattice for wheels at x0[0..nw-1] and lattice rows up to f_top (Hz):
 * the slowest wave of the track below f_top (decay_db_m, dB/m, at
 * decay_hz) decays by 80 dB over the ring beyond the largest wheel
 * separation sep_m.  ST_EINVAL if that needs more than 240 units. */
typedef struct {
    int units;
    double decay_db_m, decay_hz, sep_m;
} st_moving_ring;
int st_moving_parametric_ring(const st_track *t, const double *x0, size_t nw,
                              double f_top, st_moving_ring *ring,
                              st_error *err);

/* moving_auto.c: the solver.fmax of the track st_moving_spectra_compute
 * builds for a band up to fmax with the choice ch (the parametric lines'
 * track when they are asked for, else the rough rail's); the memory
 * estimate builds the same one. */
double st_moving_spectra_track_fmax(const st_case *c,
                                    const st_moving_choice *ch, double fmax,
                                    int parametric);

/* moving.c: the ring of st_moving_solve's rough-rail Doppler correction
 * (its ring_min before the ring_scale of st_moving_solve_ring) for ni
 * lattice rows of δ (Hz) and κ up to kappa_max: the parametric ring's rule
 * for the slowest wave below the lattice's top row ni δ + v κ_max/2π (at
 * most the track's design band).  The memory estimate sizes it so. */
int st_moving_rough_ring(const st_track *t, const double *x0, size_t nw,
                         size_t ni, double delta, double kappa_max,
                         st_moving_ring *ring, st_error *err);
/* moving.c: the units each of the ni Ω_k = (k + ½)δ of that correction
 * needs for its own sub-ring (docs/MOVING.md, "Session 10: a ring per
 * Ω"): the wheels' spread plus the length over which the slowest wave of
 * its window Ω_k ± v κ_max/2π, decaying as seen from the load, falls by
 * 60 dB (INFINITY: no decay measured, the whole ring). */
int st_moving_rough_needs(const st_track *t, const double *x0, size_t nw,
                          size_t ni, double delta, double kappa_max,
                          double *need, st_error *err);
/* ... with Ω_k's window Ω_k ± v kappa[k]/2π, its own κ range (kappa NULL:
 * kappa_max for every Ω). */
int st_moving_rough_needs_ranges(const st_track *t, const double *x0,
                                 size_t nw, size_t ni, double delta,
                                 double kappa_max, const double *kappa,
                                 double *need, st_error *err);

/* moving_auto.c: the κ range (rad/m) the rough-rail correction gives
 * Ω = f (Hz) with solver.kappa_max automatic, N harmonics (docs/MOVING.md,
 * "Session 10: a κ range per Ω"): the largest a force row of its
 * sidebands' window f ± N f_L needs, k_free + π/d (at least 6 rad/m), and
 * k_free + 3π/d near the pinned–pinned frequency. */
double st_moving_kappa_need(const st_case *c, int N, double f);
/* ... its least and largest over Ω in [0, f_top]. */
void st_moving_kappa_span(const st_case *c, int N, double f_top, double *lo,
                          double *hi);

/* moving.c: st_moving_parametric, whose Doppler lattice is with
 * full_lattice the one before st_doppler_correct_lines (every κ of every
 * row; o->reference sets it, with square groups of point receptances):
 * the regression guard of tests/test_parametric_lines.c. */
int st_moving_parametric_lattice(const st_track *t, const st_moving_opts *o,
                                 int full_lattice, double complex *Fn,
                                 st_error *err);

/* A static receptance (the ω = 0 row of a grid of step δ) is taken at
 * st_freq_static(δ) = min(ST_FREQ_STATIC_HZ, ST_FREQ_STATIC_REL δ): just
 * above 0 (hysteretic damping takes the sign of ω), far below the grid's
 * next row, and not so low that the rail segments' exact stiffness loses
 * its accuracy: their wave basis degenerates as ω → 0 (src/rail/
 * timoshenko.c), the relative error of a 0.3 m segment's stiffness grows
 * like 1/ω² (5.6e-8 at 1e-3 Hz, 4.1e-5 at 1.5e-5 Hz, 4.6e-3 at 3e-7 Hz),
 * and at 1e-6 δ it made the parametric lines depend on the ring (docs/
 * MOVING.md, "Convergence of the parametric lines"). */
#define ST_FREQ_STATIC_HZ 1e-3
#define ST_FREQ_STATIC_REL 1e-2

static inline double st_freq_static(double delta)
{
    double f = ST_FREQ_STATIC_REL * delta;
    return f < ST_FREQ_STATIC_HZ ? f : ST_FREQ_STATIC_HZ;
}

/* doppler.c: the distinct wheel separations X_a − X_b (equal within
 * 1e-9 L) into sep (nw² values), their count returned; pair[a + b nw]
 * (if not NULL) the index of the pair's separation; 0 when out of memory.
 * The Doppler correction's grouping, and the memory estimate's count of
 * it. */
size_t st_doppler_separations(const double *x0, size_t nw, double L,
                              double *sep, int *pair);

/* moving.c's rules that the memory estimate (moving_memory.c) needs as
 * the run applies them: positions per period of the Doppler correction
 * (≥ 4N + 1 and ≥ 64, a multiple of the segments), of the parametric
 * lines' correction (half the harmonics' n_xi, at least the former), and
 * the band the track is built for (st_rec_begin's limit). */
int st_moving_n_xi_doppler(const st_track *t, int N);
int st_moving_correction_n_xi(const st_track *t, int N, int n_xi);
double st_moving_design_band(const st_case *c);

/* doppler.c: the bytes st_doppler_correct_band (ring_min) or
 * st_doppler_correct_lines (delta = f_pass, phi = 0, ring_min = ring,
 * thin = 1) allocate, on the lattice correct() chooses: *shared once,
 * *per_thread on every thread; nu the distinct wheel separations
 * (st_moving_memory_estimate).  ST_OK, or the error of the cell's
 * symmetry test. */
int st_doppler_correct_bytes(const st_track *t, double speed, size_t nu,
                             int N, int n_xi, double delta, double phi,
                             size_t ni, double kappa_max, int thin,
                             long ring_min, double *shared,
                             double *per_thread, st_error *err);

/* stationary.c: lend the force workspace a vehicle receptance memo
 * (vehicle_impl.h; NULL: none): A_W is then looked up per frequency
 * instead of solved.  The memo stays the caller's and serves one thread. */
struct st_vehicle_memo;
void st_force_ws_lend_vehicle_memo(st_force_ws *w, struct st_vehicle_memo *m);

#endif /* MOVING_LOAD_IMPL_H */
