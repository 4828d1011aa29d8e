/* include/slabtrack_timedomain.h — the time-domain reference solution of
 * slabtrack's linear model (docs/TIMEDOMAIN.md).
 *
 * An independent second method for the moving formulation: the same finite
 * linear model (one Timoshenko rail under symmetric loading, fasteners, the
 * modal track bed of every slab unit, every wheel of the case's train on
 * its own primary suspension, a linear contact spring each) integrated in
 * time by Newmark's average acceleration rule, with the train moving at the
 * case's speed over a sliding window of slab units.  It shares no code with the frequency-domain
 * solvers: only the case data and the supported track-bed modes.
 *
 * Damping in the time domain is viscous.  Hysteretic terms of the case are
 * replaced by their equivalent viscous value at the reference frequency
 * f_ref: the rail loss factor η_r by stiffness-proportional damping
 * β = η_r/ω_ref on the rail elements, the pad loss factor by
 * c = η_p k_p/ω_ref, the isolating layer's η_g ω_i² by a modal viscous
 * term.  Cross-checks therefore use cases with these set small. */
#ifndef SLABTRACK_TIMEDOMAIN_H
#define SLABTRACK_TIMEDOMAIN_H

#include "slabtrack.h"

#include "slabtrack_begin.h"

typedef struct {
    double dt;          /* s, time step (Newmark average acceleration) */
    int n_el;           /* rail elements per fastener span */
    int n_units;        /* slab units in the sliding window, >= 5 */
    int end_units;      /* units at each window end with absorbing damping */
    double end_alpha;   /* 1/s, mass-proportional damping at the very ends */
    double run_in;      /* s, simulated before the record starts */
    double duration;    /* s, recorded */
    double f_ref;       /* Hz, hysteretic -> equivalent viscous */
    double rough_fmin;  /* Hz, band of the synthesised roughness; */
    double rough_fmax;  /*   rough_fmax <= 0: smooth rail */
    unsigned long seed; /* phases of the roughness realisation */
    int dynamic_only;   /* 1: no static load, the roughness response alone
                         * (no parametric excitation); 0: P_0 applied */
    int reference;      /* 1: the slower solver of before issue 10 (band LU
                         * of the whole window, dense band products), kept
                         * as the refactoring guard's reference; 0: the
                         * condensed Cholesky solver (docs/TIMEDOMAIN.md) */
    /* Fixed points (issue 13): rail:X or slab:X,Y (st_at, X from a slab
     * start, the same point in every unit).  Every unit that passes
     * through the whole window is one passage of the train over the
     * point; the run returns the energy spectral densities of each
     * passage and the time histories of the first n_histories. */
    const st_at *at;
    size_t n_at;
    double esd_fmax;    /* Hz, top of the passage ESDs (0: 0.4/dt) */
    int n_histories;    /* passages whose time histories are kept */
} st_td_opts;

/* dt 5e-5 s, 6 elements per span, 13 units, 3 absorbing units at each end
 * with α = 400/s, run-in 0.25 s, 2 s recorded, f_ref 500 Hz, roughness
 * 2–1500 Hz, seed 1, static load applied; no fixed points, ESDs to
 * 2000 Hz, one history kept.  A train's window is n_units plus the units
 * its length s_last spans (ceil(s_last/L_u)): the decay zones ahead of the
 * first and behind the last wheel are those of one wheel.  The condensed
 * solver (reference 0). */
void st_td_opts_init(st_td_opts *o);

/* One recorded run, n samples at dt from the end of the run-in, for each
 * of the n_wheels wheels, wheel-major: wheel j's sample i at [j n + i]
 * (wheel 0 the leading one, so the first n values are those of one
 * wheel's run).  The contact force is the total (static + dynamic)
 * compression force (N); the rail displacement is that of the rail under
 * the moving contact (m, down), the track-bed displacement that of the bed
 * under the fastener nearest to the contact (m, down; 0 for a rigid bed),
 * the roughness r(x_j(t)) under wheel j (one profile: wheel j sees the
 * leading wheel's roughness s_j/v later). */
typedef struct {
    size_t n;
    double dt;
    double *force, *rail_u, *wheel_u, *bed_u, *roughness;
    double *rail_v;  /* m/s, rail velocity ∂u/∂t under the contact */
    double p0;       /* N, static wheel load applied */
    double k_h;      /* N/m, contact stiffness */
    size_t n_dof;    /* equations of the window */
    size_t kl;       /* their band half-width */
    double seconds;  /* wall time of the integration */
    /* Power into the track bed (one rail side): one-sided PSD (W/Hz) at
     * bed_f[k], k < n_bed, from the energy spectra of the fastener forces
     * on the bed and the bed velocities under them, Σ_f 2 Re(F̂_s* V̂_s),
     * of every slab unit whose whole passage through the window was
     * recorded (bed_units of them), times the units passed per second
     * v/L_u.  n_bed = 0 for a rigid bed or too short a record. */
    size_t n_bed, bed_units;
    double *bed_f, *bed_psd;
    size_t n_wheels;
    double *wheel_s;   /* n_wheels: distance behind the leading wheel (m) */
    /* Fixed points (opts.at): n_pass whole passages of a unit through the
     * window, each recorded from the step the unit enters the window
     * ahead of the train to the step it leaves behind it.  Passage p,
     * point k, quantity q (0 displacement m, 1 velocity m/s, 2
     * acceleration m/s², down): the one-sided energy spectral density
     * esd[((p n_at + k) 3 + q) n_esd + i] at f = i esd_df (units² s/Hz,
     * 2 Δt² |Σ x e^{−iωt}|²), i < n_esd; the time histories of the first
     * n_hist passages hist[((h n_at + k) 3 + q) hist_cap + i], i <
     * hist_len[h], with the leading wheel over the point at sample
     * hist_lead[h]. */
    size_t n_at, n_pass, n_esd;
    double esd_df;
    double *esd;
    size_t n_hist, hist_cap;
    size_t *hist_len, *hist_lead;
    double *hist;
} st_td_result;

/* Run the case (fastener.baseplate_mass 0, a bed whose modes are
 * mirror-symmetric or antisymmetric across the track).  vehicle.model =
 * wheel: the one wheel; train: every wheel at its offset s_j, each its
 * unsprung mass M_w/2 on its primary suspension k_1, c_1 to a bogie held
 * fixed (the sprung masses above are left out: the train of the frequency
 * domain with very heavy bogies is the same model).  Fixed points are
 * checked as st_response_check does.  ST_EINVAL for unsupported cases or
 * options, ST_ENOMEM, ST_ESING. */
int st_td_run(const st_case *c, const st_td_opts *o, st_td_result **out,
              st_error *err);
void st_td_result_free(st_td_result *r);

/* The frequency-domain prediction a time-domain record is compared with
 * (slabtrack compare): the moving formulation of the track's case with N
 * slab-passing harmonics up to fmax on a grid of about df, the roughness
 * PSD of the case (times its contact filter) for Ω ≥ rough_fmin, for wheel
 * j.  PSDs at f[0..n-1] of the contact force (N²/Hz) and of the rail
 * acceleration under the moving contact, d²/dt² of the rail deflection
 * there ((m/s²)²/Hz; rail deflection at harmonic n:
 * u_n = r δ_n0 e_j − (A_W(Ω_n) F_n)_j − F_n,j/k_H).  The parametric lines of
 * the static load on a smooth rail at n f_L (n = 1..N): amplitudes of the
 * force (N) and of the rail acceleration (m/s²); a record that includes
 * the static load shows them on top of the PSDs. */
typedef struct {
    size_t n;
    double *f, *force_psd, *accel_psd;
    double *bed_psd; /* track-bed power PSD (W/Hz, one rail side, all the
                      * case's wheels; NULL for a rigid bed or the
                      * quasi-stationary receptance), st_moving_bed_psd */
    double *impact_psd; /* the wheel's impact power PSD (W/Hz), F ∂u/∂t
                         * at the contact (NULL with quasi-stationary) */
    size_t n_lines;
    double *line_f, *line_force, *line_accel;
    double p0, k_h, f_pass; /* N, N/m, slab-passing frequency f_L (Hz) */
} st_td_prediction;

int st_td_predict(const st_track *t, int N, double fmax, double df,
                  double rough_fmin, size_t wheel, st_td_prediction **out,
                  st_error *err);
void st_td_prediction_free(st_td_prediction *p);

#include "slabtrack_end.h"

#endif /* SLABTRACK_TIMEDOMAIN_H */
