/* src/modes/bed_shift.c — the track-bed modes with and without
 * the wheel–rail system (issue 12, the seed's Fig. 22; docs/MODES.md
 * "Track-bed modes in the coupled system").
 *
 * Each supported bed mode i of one unit (on its layer alone, ω_i) is
 * paired with the coupled mode r whose track-bed motion in the wheel's
 * unit (the middle one, n_units/2) is most like it.  In that unit the
 * coupled mode's bed motion is Σ_k q_k φ_k with the unit's modal
 * coordinates q (DOFs bed_dof0 + u n_bed + k); the mass-weighted MAC with
 * φ_i is exact in those coordinates because the φ_k are mass-orthogonal:
 *     MAC_i(r) = m_i |q_i|² / Σ_k m_k |q_k|²,
 * m_k the modal masses (1 for a mass-normalised set).  1 − MAC is the
 * change of shape; (f_r − f_i)/f_i the shift.  With the symmetric folding
 * the antisymmetric bed modes are not in the model (a symmetric wheelset
 * does not excite them) and are not reported. */
#include <math.h>
#include <stdlib.h>

#include "modes_impl.h"

void st_bed_shift_free(st_bed_shift *b)
{
    if (!b)
        return;
    free(b->bed_mode);
    free(b->f_layer);
    free(b->f_coupled);
    free(b->coupled);
    free(b->mac);
    free(b);
}

int st_bed_shift_solve(const st_cmodel *m, const st_modes *s, double f_max,
                       st_bed_shift **out, st_error *err)
{
    *out = NULL;
    if (!m->bed || !m->n_bed)
        ST_ERROR(err, ST_EINVAL, "bed shift: the model has no track-bed modes");
    if (!(f_max > 0.0))
        ST_ERROR(err, ST_EINVAL, "bed shift: f_max %g Hz must be > 0", f_max);
    size_t nb = m->n_bed, u = (size_t)m->n_units / 2;
    st_bed_shift *b = calloc(1, sizeof *b);
    if (b) {
        b->bed_mode = malloc(nb * sizeof *b->bed_mode);
        b->f_layer = malloc(nb * sizeof *b->f_layer);
        b->f_coupled = malloc(nb * sizeof *b->f_coupled);
        b->coupled = malloc(nb * sizeof *b->coupled);
        b->mac = malloc(nb * sizeof *b->mac);
    }
    if (!b || !b->bed_mode || !b->f_layer || !b->f_coupled || !b->coupled ||
        !b->mac) {
        st_bed_shift_free(b);
        ST_ERROR(err, ST_ENOMEM, "bed shift: out of memory");
    }
    const double *mm = m->bed->modal_mass;
    for (size_t i = 0; i < nb; i++) {
        size_t bi = m->bed_mode[i];
        double w2 = m->bed->omega2[bi];
        double f = sqrt(w2 > 0.0 ? w2 : 0.0) / (2.0 * M_PI);
        if (f > f_max)
            continue;
        size_t k = b->n++, best_r = s->n_modes;
        double best = -1.0;
        for (size_t r = 0; r < s->n_modes; r++) {
            const double complex *q = s->shape + r * s->n_dof + m->bed_dof0 +
                                      u * nb;
            double num = 0.0, den = 0.0;
            for (size_t j = 0; j < nb; j++) {
                double a = mm[m->bed_mode[j]] * creal(q[j] * conj(q[j]));
                den += a;
                if (j == i)
                    num = a;
            }
            double mac = den > 0.0 ? num / den : 0.0;
            if (mac > best) {
                best = mac;
                best_r = r;
            }
        }
        b->bed_mode[k] = bi;
        b->f_layer[k] = f;
        b->coupled[k] = best_r;
        b->f_coupled[k] = best_r < s->n_modes ? s->freq_hz[best_r] : NAN;
        b->mac[k] = best_r < s->n_modes ? best : NAN;
    }
    *out = b;
    return ST_OK;
}
