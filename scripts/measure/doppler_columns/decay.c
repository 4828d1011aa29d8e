/* decay.c -- strand 3 of session 10: the slow Bloch wave's decay (dB/m) of
 * the reference track and the damping mat, 1-2500 Hz, and the train's wheel
 * offsets.  Shares img.c's QEP.  (img.c header follows)
 * img.c -- strand 2 of session 10 (issue 10): the moving-frame spatial
 * response of the Doppler correction's integrand at one Omega,
 *   G(X; x_r) = (1/2pi) int_{|k|<=kmax} dk e^{-ikX} g(k),
 *   g = p(x_r; k, Omega + v k) [mov], p(x_r; k, Omega) [qs], mov - qs [dif],
 * by a trapezoidal sum on a ring of R_long = nunits L_u (images >= R_long
 * away), and the Bloch propagation constants of the cell (the quadratic
 * eigenproblem lambda^2 B + lambda (A + C) + B^T = 0 of the condensed cell,
 * lambda = e^{-ik L}) on a frequency grid across Omega +- v kmax / 2pi.
 * usage: img CASE(ref|mat) OMEGA_HZ KMAX NUNITS XR_MODE(0 fastener 4, 1 mid 4-5) TAG
 * writes out/img_TAG_G.txt: X  re/im G_mov  G_qs  G_dif   (X step 0.05 m, |X| <= 300)
 *        out/img_TAG_S.txt: X  re/im S_R(X) of the difference for rings of
 *            15, 20, 30, 60 units and the long ring (lattice sums)
 *        out/img_TAG_B.txt: f_hz  4 x (re, im kappa)
 *        header lines '#': alpha(x_r, Omega), v, L */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <lapacke.h>
#include "slabtrack.h"
#include "../../../src/track/track_impl.h"

#include "bloch.h"

int main(void)
{
    for (int cs = 0; cs < 2; cs++) {
        st_case c;
        st_case_reference(&c);
        if (cs)
            c.isolating_layer.k = 25e6;
        c.solver.fmax = 2600;
        st_error e;
        st_track *t;
        if (st_track_alloc(&c, &t, &e) != ST_OK)
            return 1;
        if (cs == 0) {
            st_vehicle *veh;
            st_vehicle_alloc(&c, &veh, &e);
            printf("# offsets");
            for (size_t j = 0; j < st_vehicle_n_wheels(veh); j++)
                printf(" %.4f", st_vehicle_wheel_offsets(veh)[j]);
            printf("\n");
            st_vehicle_free(veh);
        }
        st_rec_ws *ws = st_rec_ws_alloc(t, 4);
        st_point r = {c.vehicle.wheel_x, ST_RAIL_LEFT};
        char fn[64];
        snprintf(fn, sizeof fn, "out/decay_%s.txt", cs ? "mat" : "ref");
        FILE *fp = fopen(fn, "w");
        for (double f = 0.5; f <= 2500; f += 0.5) {
            double complex kap[4];
            if (bloch(t, ws, f, &r, kap, st_case_period(&c), &e) != ST_OK)
                return 1;
            double slow = INFINITY;
            for (int i = 0; i < 4; i++)
                if (fabs(cimag(kap[i])) < slow)
                    slow = fabs(cimag(kap[i]));
            fprintf(fp, "%.1f %.5f\n", f, slow * 20 / log(10));
        }
        fclose(fp);
        st_rec_ws_free(ws);
        st_track_free(t);
    }
    return 0;
}
