/* src/response/response_history.h — the synthesised passage's records
 * (src/response/response_history.c). */
#ifndef ST_RESPONSE_HISTORY_H
#define ST_RESPONSE_HISTORY_H

#include "st_impl.h"

/* The running-RMS window (s): ISO 2631-1's maximum transient vibration
 * value, linear integration over the last second. */
#define ST_RESPONSE_RMS_WINDOW 1.0

/* From the passage's Fourier transform spec[i n_at + k] (m s) at the
 * lattice rows f_i = (i + ½) drow, i < rows, the records of r (nt, dt,
 * th_*, running-RMS maxima, peaks) over one period 1/drow, the point k's
 * record advanced by shift_s[k] (u_k(t + shift)).  r->t0 is left as it is. */
int st_response_records(const double complex *spec, size_t rows, size_t n_at,
                        double drow, const double *shift_s, st_response *r,
                        st_error *err);

#endif
