/* src/modes/mac_track.c — the pieces of the coupling map that do
 * not depend on the model: the modal assurance criterion, the assignment
 * of the modes at one value to those at the previous one, the
 * intermodulation index and the ranges where it exceeds a threshold
 * (docs/MODES.md, "Coupling maps").
 *
 * Assignment: greedy best match.  Every pair (previous mode a, new mode b)
 * with MAC >= mac_min is a candidate; the candidates are taken in order of
 * decreasing MAC and a pair is accepted when neither mode is taken yet.
 * The greedy choice is optimal for the question asked here (is b the
 * continuation of a?) whenever each mode has one clear partner (MAC near
 * 1 against < 1/2 for the others), which is what a fine enough sweep
 * gives; it differs from the Hungarian (maximum total MAC) assignment
 * only inside clusters of near-degenerate modes (the same mode of several
 * identical slab units), where the identity of a branch is not defined
 * anyway.  A mode left without a partner starts a new branch (a mode
 * entering the frequency window or after a jump of the sweep); a previous
 * mode left without one ends its branch. */
#include <math.h>
#include <stdlib.h>

#include "modes_impl.h"

double st_mac(size_t n, const double *w, const double *a, const double *b)
{
    double ab = 0.0, aa = 0.0, bb = 0.0;
    for (size_t k = 0; k < n; k++) {
        double wk = w ? w[k] : 1.0;
        ab += wk * a[k] * b[k];
        aa += wk * a[k] * a[k];
        bb += wk * b[k] * b[k];
    }
    return aa > 0.0 && bb > 0.0 ? ab * ab / (aa * bb) : 0.0;
}

typedef struct {
    double mac;
    size_t a, b;
} pair;

static int cmp_pair(const void *p, const void *q)
{
    const pair *x = p, *y = q;
    if (x->mac != y->mac)
        return x->mac > y->mac ? -1 : 1;
    if (x->a != y->a)
        return x->a < y->a ? -1 : 1;
    return (x->b > y->b) - (x->b < y->b);
}

size_t st_mac_match_scratch(size_t na, size_t nb)
{
    return (na * nb + 1) * sizeof(pair) + (na + 1) * sizeof(unsigned char);
}

void st_mac_match(size_t n, const double *w, const double *A, size_t na,
                  const double *B, size_t nb, double mac_min, long *match,
                  double *mac, void *scratch)
{
    pair *p = scratch;
    size_t np = 0;
    for (size_t j = 0; j < nb; j++) {
        match[j] = -1;
        mac[j] = NAN;
        for (size_t i = 0; i < na; i++) {
            double v = st_mac(n, w, A + i * n, B + j * n);
            if (v >= mac_min)
                p[np++] = (pair){v, i, j};
        }
    }
    unsigned char *used = (unsigned char *)(p + na * nb + 1);
    for (size_t i = 0; i < na; i++)
        used[i] = 0;
    qsort(p, np, sizeof *p, cmp_pair);
    for (size_t k = 0; k < np; k++) {
        if (used[p[k].a] || match[p[k].b] >= 0)
            continue;
        used[p[k].a] = 1;
        match[p[k].b] = (long)p[k].a;
        mac[p[k].b] = p[k].mac;
    }
}

double st_intermod_index(const st_modes *s, size_t *arg)
{
    double best = 0.0;
    size_t at = s->n_modes;
    for (size_t r = 0; r < s->n_modes; r++) {
        if (s->label[r][0] != 'P' || s->label[r][1] != '2')
            continue;
        double v = 4.0 * (s->e_wheel[r] + s->e_rail[r]) * s->e_bed[r];
        if (at == s->n_modes || v > best) {
            best = v;
            at = r;
        }
    }
    if (arg)
        *arg = at;
    return best;
}

/* The abscissa where the index crosses thr between points i and i + 1. */
static double crossing(const double *v, const double *y, size_t i, double thr,
                       int lg)
{
    double t = (thr - y[i]) / (y[i + 1] - y[i]);
    if (lg && v[i] > 0.0 && v[i + 1] > 0.0)
        return exp(log(v[i]) + t * (log(v[i + 1]) - log(v[i])));
    return v[i] + t * (v[i + 1] - v[i]);
}

size_t st_cmap_bands(size_t n, const double *values, const double *index,
                     double threshold, int log_spacing, double (*band)[2],
                     int (*open)[2])
{
    size_t nb = 0;
    for (size_t i = 0; i < n;) {
        if (!(index[i] > threshold)) {
            i++;
            continue;
        }
        size_t j = i;
        while (j + 1 < n && index[j + 1] > threshold)
            j++;
        open[nb][0] = i == 0;
        open[nb][1] = j + 1 == n;
        band[nb][0] = i == 0 ? values[0]
                             : crossing(values, index, i - 1, threshold,
                                        log_spacing);
        band[nb][1] = j + 1 == n ? values[n - 1]
                                 : crossing(values, index, j, threshold,
                                            log_spacing);
        nb++;
        i = j + 1;
    }
    return nb;
}
