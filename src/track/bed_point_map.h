/* src/track/bed_point_map.h — the track-bed displacement at points of
 * the slab from the rail deflections at the fasteners of a cell (for the
 * fixed-point response, src/response/). */
#ifndef ST_BED_POINT_MAP_H
#define ST_BED_POINT_MAP_H

#include "st_impl.h"

/* w(P_k) = Σ_p G[k + p n_pts] u_r(p), k < n_pts: the track-bed displacement
 * (m, down) at points whose supported mode shapes are shape[k + i ld]
 * (i < the track's modes; ld ≥ n_pts), from the rail deflections u_r at
 * the fasteners of the same unit (rail-major, *n = R N_f values as
 * st_track_bed_form), symmetric loading, at f_hz.  The fastener forces
 * on the bed f_s = T u_r drive the modes, q_i = Σ_p φ_i(p) f_s(p) / d_i
 * (d_i the modal dynamic stiffness of st_bed_rail_stiffness).  G holds
 * n_pts × R N_f values.  ST_EINVAL for a rigid bed. */
int st_track_bed_point_map(const st_track *t, double f_hz, st_rec_ws *ws,
                           const double *shape, size_t ld, size_t n_pts,
                           double complex *G, int *n, st_error *err);

#endif
