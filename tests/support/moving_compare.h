/* tests/support/moving_compare.h — what the moving formulation's checks
 * share: the one-third-octave comparison of two PSDs (tests/
 * test_moving_fast.c, test_moving_ring.c), their case and its track
 * (test_moving_band.c, test_moving_fast.c, test_moving.c,
 * test_parametric_lines.c). */
#ifndef MOVING_COMPARE_H
#define MOVING_COMPARE_H

#include <stddef.h>

#include "slabtrack.h"

/* The largest |ΔL| = |10 log10(∫a / ∫b)| (dB) over the one-third octaves
 * band_lo..band_hi (st_third_octave_centre's index; -17 is 20 Hz) of
 * column j of nc of the PSDs a and b (nk rows at f, st_band_integral);
 * *at its band's centre (unchanged if every band is 0 dB). */
double st_test_worst_band_db(const double *f, const double *a, const double *b,
                             size_t nk, size_t nc, size_t j, int band_lo,
                             int band_hi, double *at);

/* The force PSDs (unit roughness, st_moving_psd) of two moving solves on
 * one grid, every wheel: the largest band |ΔL| over band_lo..band_hi
 * (*band_db at *band_at) and, when row_rel is not NULL, the largest row
 * |a/b − 1| between those bands' edges (*row_rel at *row_at). */
void st_test_moving_psd_worst(const st_moving *a, const st_moving *b,
                              int band_lo, int band_hi, double *band_db,
                              double *band_at, double *row_rel,
                              double *row_at);

/* The track of case c, or NULL after a failed check naming the error. */
st_track *st_test_track(const st_case *c);

/* The reference case on the bed model `bed` at kmh km/h, built for a
 * moving solve to f_out Hz with N = 10: solver.fmax f_out + 11 f_L. */
void st_test_moving_case(st_case *c, st_bed_model bed, double kmh,
                         double f_out);

#endif
