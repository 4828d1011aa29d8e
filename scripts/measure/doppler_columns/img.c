/* img.c -- strand 2 of session 10 (issue 10): the moving-frame spatial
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

static int wave(const st_track *t, st_rec_ws *ws, double f, double k,
                const st_point *r, double complex *p, st_error *e)
{
    /* p(x_r; k, f) = e^{ik x_r} u(x_r); f < 0 from conj(p(-k, -f)) */
    int neg = f < 0;
    double ff = neg ? -f : f, kk = neg ? -k : k;
    if (ff < 1e-3)
        ff = 1e-3;
    double complex u;
    int rc = st_wave_load_response(t, ff, kk, 0.0, 1, r, 1, ws, &u, e);
    if (rc != ST_OK)
        return rc;
    double complex pp = cexp(I * kk * r->x) * u;
    *p = neg ? conj(pp) : pp;
    return ST_OK;
}

#include "bloch.h"

int main(int argc, char **argv)
{
    if (argc < 7)
        return 2;
    st_case c;
    st_case_reference(&c);
    if (!strcmp(argv[1], "mat"))
        c.isolating_layer.k = 25e6;
    double Om = atof(argv[2]), kmax = atof(argv[3]);
    int nun = atoi(argv[4]), mode = atoi(argv[5]);
    const char *tag = argv[6];
    int scan = argc > 7; /* ring table only */
    double v = c.vehicle.speed, L = st_case_period(&c);
    c.solver.fmax = fmax(2600.0, Om + v * kmax / (2 * M_PI) + 50);
    st_error e;
    st_track *t;
    if (st_track_alloc(&c, &t, &e) != ST_OK) {
        fprintf(stderr, "%s\n", e.msg);
        return 1;
    }
    st_rec_ws *ws = st_rec_ws_alloc(t, 4);
    double xf4 = st_case_fastener_x(&c, 4), xf5 = st_case_fastener_x(&c, 5);
    st_point r = {mode == 0 ? xf4 : 0.5 * (xf4 + xf5), ST_RAIL_LEFT};
    double Rl = nun * L, dk = 2 * M_PI / Rl;
    long Q = (long)floor(kmax / dk);
    size_t nq = (size_t)(2 * Q + 1);
    double complex *gm = malloc(nq * sizeof *gm), *gq = malloc(nq * sizeof *gq);
    if (st_wave_load_response(t, Om, -Q * dk, dk, nq, &r, 1, ws, gq, &e) != ST_OK) {
        fprintf(stderr, "%s\n", e.msg);
        return 1;
    }
    for (long q = -Q; q <= Q; q++)
        gq[q + Q] *= cexp(I * q * dk * r.x);
    for (long q = -Q; q <= Q; q++)
        if (wave(t, ws, Om + v * q * dk / (2 * M_PI), q * dk, &r, &gm[q + Q], &e)
            != ST_OK) {
            fprintf(stderr, "%s\n", e.msg);
            return 1;
        }
    double complex alpha;
    st_receptance_eval(t, Om, ST_LOAD_SYMMETRIC, &r, 1, &r, 1, ws, &alpha, &e);
    char fn[256];
    /* the integrand on the long ring's kappa grid: kappa, g_mov, g_qs */
    snprintf(fn, sizeof fn, "out/img_%s_K.txt", tag);
    FILE *fk = fopen(fn, "w");
    fprintf(fk, "# alpha %.10e %.10e dk %.12e Q %ld L %.6f v %.6f\n", creal(alpha), cimag(alpha), dk, Q, L, v);
    for (long q = -Q; q <= Q; q++)
        fprintf(fk, "%.12e %.12e %.12e %.12e %.12e\n", q * dk, creal(gm[q + Q]), cimag(gm[q + Q]), creal(gq[q + Q]), cimag(gq[q + Q]));
    fclose(fk);
    if (argc > 7 && !strcmp(argv[7], "konly")) { /* the integrand only (pole2.py) */
        st_rec_ws_free(ws);
        st_track_free(t);
        free(gm), free(gq);
        return 0;
    }
    FILE *fp;
    if (!scan) {
    snprintf(fn, sizeof fn, "out/img_%s_G.txt", tag);
    fp = fopen(fn, "w");
    fprintf(fp, "# case %s Omega %g kmax %g ring %d units x_r %.4f v %.6f L %.6f "
            "alpha %.10e %.10e Q %ld\n", argv[1], Om, kmax, nun, r.x, v, L,
            creal(alpha), cimag(alpha), Q);
    double h = L / 120; /* the unit grid X0 + jL on the samples */
    long nx = (long)floor(300.0 / h);
    for (long ix = -nx; ix <= nx; ix++) {
        double X = ix * h;
        double complex sm = 0, sq = 0, st = cexp(-I * dk * X),
                       ph = cexp(I * Q * dk * X);
        for (size_t q = 0; q < nq; q++) {
            sm += ph * gm[q];
            sq += ph * gq[q];
            ph *= st;
        }
        sm *= dk / (2 * M_PI), sq *= dk / (2 * M_PI);
        fprintf(fp, "%.3f %.10e %.10e %.10e %.10e %.10e %.10e\n", X, creal(sm),
                cimag(sm), creal(sq), cimag(sq), creal(sm - sq), cimag(sm - sq));
    }
    fclose(fp);
    /* the exact stationary receptance alpha(x_r, x_r - X) on the same X grid, 30 <= |X| <= 210 */
    snprintf(fn, sizeof fn, "out/img_%s_A.txt", tag);
    fp = fopen(fn, "w");
    for (long ix = -nx; ix <= nx; ix++) {
        double X = ix * h;
        if (fabs(X) < 30 || fabs(X) > 210)
            continue;
        st_point sp = {r.x - X, ST_RAIL_LEFT};
        double complex al;
        st_receptance_eval(t, Om, ST_LOAD_SYMMETRIC, &sp, 1, &r, 1, ws, &al, &e);
        fprintf(fp, "%.5f %.10e %.10e\n", X, creal(al), cimag(al));
    }
    fclose(fp);
    }
    /* lattice sums on sub-rings (every s-th column): the difference (as
     * doppler.c sums it), the moving term alone and the quasi-stationary
     * term alone; the ring error max_{|X| <= 45 m} |S_R - S_long| / |alpha| */
    static const int rings[] = {12, 15, 20, 24, 30, 40, 60, 80};
    snprintf(fn, sizeof fn, "out/img_%s_S.txt", tag);
    fp = fopen(fn, "w");
    fprintf(fp, "# alpha %.10e %.10e\n", creal(alpha), cimag(alpha));
    fprintf(fp, "# R_units  ring error / |alpha| of: difference (doppler.c), moving term, quasi-stationary term, "
            "split (difference + the exact quasi-stationary images sum_{n!=0} alpha(x_r, x_r - X - nR)) "
            "(max over |X| <= 45 m, step 0.25 m)\n");
    long nX = 361;
    double complex *sl = calloc(3 * (size_t)nX, sizeof *sl);
    for (long ix = 0; ix < nX; ix++) {
        double X = (ix - 180) * 0.25;
        for (long q = -Q; q <= Q; q++) {
            double complex ph = cexp(-I * q * dk * X);
            sl[3 * ix] += ph * (gm[q + Q] - gq[q + Q]);
            sl[3 * ix + 1] += ph * gm[q + Q];
            sl[3 * ix + 2] += ph * gq[q + Q];
        }
    }
    for (int a = 0; a < 8; a++) {
        if (nun % rings[a])
            continue;
        int s = nun / rings[a];
        double R = rings[a] * L;
        double worst[4] = {0, 0, 0, 0};
        for (long ix = 0; ix < nX; ix++) {
            double X = (ix - 180) * 0.25;
            double complex sr[3] = {0, 0, 0};
            for (long q = -(Q / s) * s; q <= Q; q += s) {
                double complex ph = cexp(-I * q * dk * X);
                sr[0] += ph * (gm[q + Q] - gq[q + Q]);
                sr[1] += ph * gm[q + Q];
                sr[2] += ph * gq[q + Q];
            }
            double complex img = 0;
            for (int n = -4; n <= 4; n++) {
                if (!n)
                    continue;
                st_point src_pt = {r.x - X - n * R, ST_RAIL_LEFT};
                double complex al;
                if (st_receptance_eval(t, Om, ST_LOAD_SYMMETRIC, &src_pt, 1, &r, 1,
                                       ws, &al, &e) != ST_OK) {
                    fprintf(stderr, "%s\n", e.msg);
                    return 1;
                }
                img += al;
            }
            for (int z = 0; z < 4; z++) {
                double complex d = z < 3 ? s * sr[z] - sl[3 * ix + z]
                                         : s * sr[0] - sl[3 * ix] +
                                               img * 2 * M_PI / dk;
                double dd = cabs(d) * dk / (2 * M_PI) / cabs(alpha);
                if (dd > worst[z])
                    worst[z] = dd;
            }
        }
        fprintf(fp, "%d %.3e %.3e %.3e %.3e\n", rings[a], worst[0], worst[1], worst[2], worst[3]);
    }
    free(sl);
    fclose(fp);
    if (scan) {
        st_rec_ws_free(ws);
        st_track_free(t);
        free(gm), free(gq);
        return 0;
    }
    snprintf(fn, sizeof fn, "out/img_%s_B.txt", tag);
    fp = fopen(fn, "w");
    double fa = Om - v * kmax / (2 * M_PI), fb = Om + v * kmax / (2 * M_PI);
    for (double f = fa; f <= fb; f += 0.25) {
        double complex kap[4];
        if (fabs(f) < 0.1)
            continue;
        if (bloch(t, ws, f, &r, kap, L, &e) != ST_OK)
            continue;
        fprintf(fp, "%.3f", f);
        for (int i = 0; i < 4; i++) /* f < 0: kappa(-f) conjugated, negated */
            fprintf(fp, " %.10e %.10e",
                    f < 0 ? -creal(kap[i]) : creal(kap[i]),
                    f < 0 ? cimag(kap[i]) : cimag(kap[i]));
        fprintf(fp, "\n");
    }
    fclose(fp);
    st_rec_ws_free(ws);
    st_track_free(t);
    free(gm), free(gq);
    return 0;
}
