/* src/track/cell.c — the unit cell of the periodic track as a finite
 * dynamic-stiffness model: exact Timoshenko rail segments between its base
 * nodes (the fasteners and the points that cut each span into segments
 * shorter than seg_max), the fastener + track-bed stiffness at the fastener
 * nodes.  Load and response points never become nodes: they enter through
 * the exact dynamic shape functions of their segment (points.c). */
#include <math.h>
#include <string.h>

#include "track_impl.h"

/* Add a 4×4 segment stiffness for every rail between nodes i and i+1. */
static void add_segment(double complex *D, size_t ld, int R, size_t i,
                        const double complex *K)
{
    int nd = 2 * R;
    for (int r = 0; r < R; r++) {
        size_t dof[4] = {i * nd + 2 * r, i * nd + 2 * r + 1,
                         (i + 1) * nd + 2 * r, (i + 1) * nd + 2 * r + 1};
        for (int a = 0; a < 4; a++)
            for (int b = 0; b < 4; b++)
                D[dof[a] + dof[b] * ld] += K[a + 4 * b];
    }
}

int st_cell_assemble(const st_track *t, double omega, int R,
                     const double complex *kfs, const double *s,
                     const int *base_id, size_t n_nodes,
                     const double complex *kseg_base, double complex *D,
                     st_error *err)
{
    int nd = 2 * R, nf = t->nf;
    size_t ld = n_nodes * (size_t)nd;
    memset(D, 0, ld * ld * sizeof *D);
    for (size_t i = 0; i + 1 < n_nodes; i++) {
        int b0 = base_id[i], b1 = base_id[i + 1];
        if (b0 >= 0 && b1 == b0 + 1) {
            add_segment(D, ld, R, i, kseg_base + 16 * (size_t)b0);
        } else {
            double complex K[16];
            int rc = st_timoshenko_segment(&t->c.rail, omega, s[i + 1] - s[i],
                                           K, err);
            if (rc != ST_OK)
                return rc;
            add_segment(D, ld, R, i, K);
        }
    }
    /* Fastener + bed stiffness between the w DOFs of the fastener nodes. */
    int nk = R * nf;
    for (size_t i = 0; i < n_nodes; i++) {
        int fi = base_id[i] >= 0 ? t->base_fastener[base_id[i]] : -1;
        if (fi < 0)
            continue;
        for (size_t k = 0; k < n_nodes; k++) {
            int fk = base_id[k] >= 0 ? t->base_fastener[base_id[k]] : -1;
            if (fk < 0)
                continue;
            for (int r = 0; r < R; r++)
                for (int q = 0; q < R; q++) {
                    size_t di = i * nd + 2 * r, dk = k * nd + 2 * q;
                    D[di + dk * ld] += kfs[(r * nf + fi) + (q * nf + fk) * nk];
                }
        }
    }
    return ST_OK;
}
