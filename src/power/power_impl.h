/* src/power/power_impl.h — internals of the power-flow module
 * (include/slabtrack_power.h, docs/POWER.md). */
#ifndef ST_POWER_IMPL_H
#define ST_POWER_IMPL_H

#include "st_impl.h"
#include "slabtrack_power.h"

/* Band of the |F/r| peak that stands for the P2 frequency when the
 * coupling map is not used (Hz). */
#define ST_P2_LO_HZ 20.0
#define ST_P2_HI_HZ 200.0

/* Index of the highest local maximum of y found by st_power_peaks with the
 * default prominence, or n if there is none. */
size_t st_power_top_peak(const double *y, size_t n);

/* Frequency of the largest |F/r| of wheel 1 (F: nf × nw, row f) in the P2
 * band, NAN if the grid misses the band. */
double st_power_force_peak(const double *f, const double complex *F,
                           size_t nf, size_t nw);

/* The sweep's summary row of a design's spectra (totals over the whole
 * grid, peaks, balance; P2 = the |F/r| peak).  row->value is left alone. */
void st_power_row_fill(const st_power_spectra *s, st_sweep_row *row);

/* st_power_spectra_compute with the vehicle receptance memo vmemo
 * (vehicle_impl.h; NULL: none) lent to the force on one thread
 * (o->n_threads = 1, else ST_EINVAL): a study thread's designs share it. */
struct st_vehicle_memo;
int st_power_spectra_compute_memo(const st_track *t,
                                  const st_roughness *rough, const double *f,
                                  size_t nf, const st_power_opts *o,
                                  struct st_vehicle_memo *vmemo,
                                  st_power_spectra **out, st_error *err);

/* power_flow_reference.c: st_track_power as it was before
 * issue 10 (1 to 64 forces), the refactoring guard's reference. */
int st_track_power_reference(const st_track *t, double f_hz,
                             const st_point *pts, const double complex *F,
                             size_t n, double near_dist, st_rec_ws *ws,
                             st_power_parts *out, st_error *err);

#endif /* ST_POWER_IMPL_H */
