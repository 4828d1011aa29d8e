/* tests/test_calib_points.c — track-bed mode shapes at arbitrary points
 * (st_bed_modes_at), each model against something independent of the
 * point evaluation:
 *  - plate, on the layer: the shapes at points of the modal-basis support
 *    against a direct Ritz solve with the Winkler layer in K (a second
 *    method), and at the fastener positions against the node shapes;
 *  - beam, thin (Euler limit): against the closed-form free–free Euler
 *    shapes; y is ignored;
 *  - file: bilinear interpolation is exact for shapes linear in x and y;
 *  - points off the unit are refused. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <gsl/gsl_errno.h>

#include "slabtrack.h"
#include "../src/bed/bed_impl.h"
#include "euler_beam.h"
#include "st_test.h"

static double mac(const double *a, const double *b, size_t n)
{
    double ab = 0, aa = 0, bb = 0;
    for (size_t k = 0; k < n; k++) {
        ab += a[k] * b[k];
        aa += a[k] * a[k];
        bb += b[k] * b[k];
    }
    return ab * ab / (aa * bb);
}

static const double *at(const st_bed_modes *m, size_t n_pts, size_t i)
{
    return m->grid_shape + i * m->n_grid + m->n_grid - n_pts;
}

/* Seven slab points, not on any symmetry line except one. */
static const double pts[14] = {0.30, 0.90,  1.40, -0.90, 2.80, 0.00, 2.80,
                               1.10, 4.20, -1.10, 5.30, 0.90, 5.10, -0.35};

static void test_plate_supported(void)
{
    st_case c;
    st_case_reference(&c);
    c.slab.basis_order = 14;
    c.slab.f_max = 2500.0;
    st_error err;
    st_bed_modes *m = NULL, *ref = NULL;
    int rc = st_bed_modes_at(&c, 1, pts, 7, &m, &err);
    int rc2 = st_bed_modes_for_case(&c, 1, &ref, &err);
    st_test_true(rc == 0 && rc2 == 0 && m && ref, "plate: supported modes "
                 "with and without points");
    if (rc || rc2)
        return;
    /* the points change nothing else */
    double d = 0.0;
    for (size_t i = 0; i < m->n_modes; i++) {
        d = fmax(d, fabs(m->omega2[i] - ref->omega2[i]) / (1 + ref->omega2[i]));
        d = fmax(d, fabs(m->peak[i] - ref->peak[i]) / ref->peak[i]);
        for (size_t p = 0; p < m->n_nodes; p++)
            d = fmax(d, fabs(m->shape[p + i * m->n_nodes] -
                             ref->shape[p + i * m->n_nodes]) / ref->peak[i]);
    }
    st_test_abs(d, 0.0, 0.0, "plate: frequencies, peaks, node shapes with "
                "points = without (identical)");
    /* direct Ritz solve with k_g in K */
    st_plate_ritz *r = NULL;
    double wmax = 2 * M_PI * 700.0;
    rc = st_plate_ritz_solve(&c, c.isolating_layer.k, wmax * wmax, &r, &err);
    st_test_true(rc == 0 && r && r->n_modes >= 10, "direct supported Ritz solve");
    if (rc)
        return;
    double worst_f = 0.0, worst_mac = 0.0;
    for (size_t i = 0; i < 10; i++) {
        double w[7];
        for (int k = 0; k < 7; k++)
            w[k] = st_plate_ritz_w(r, r->coef + i * r->n, pts[2 * k],
                                   pts[2 * k + 1]);
        worst_f = fmax(worst_f, fabs(sqrt(m->omega2[i] / r->omega2[i]) - 1));
        worst_mac = fmax(worst_mac, 1.0 - mac(w, at(m, 7, i), 7));
    }
    st_test_le(worst_f, 2e-5, "plate on 900 MPa/m, first 10 modes: frequency "
               "modal basis vs direct (max rel. diff)");
    st_test_le(worst_mac, 1e-6, "plate on 900 MPa/m, first 10 modes: 1 - MAC "
               "at 7 points, modal basis vs direct");
    /* points at the fastener nodes = the node shapes (left rail) */
    double xy[4] = {st_case_fastener_x(&c, 3), 0.5 * c.rail.centre_distance,
                    st_case_fastener_x(&c, 6), -0.5 * c.rail.centre_distance};
    st_bed_modes *mn = NULL;
    rc = st_bed_modes_at(&c, 1, xy, 2, &mn, &err);
    d = 0.0;
    size_t nf = (size_t)c.slab.fasteners;
    for (size_t i = 0; !rc && i < mn->n_modes; i++) {
        d = fmax(d, fabs(at(mn, 2, i)[0] - mn->shape[3 + i * mn->n_nodes]) /
                        mn->peak[i]);
        d = fmax(d, fabs(at(mn, 2, i)[1] - mn->shape[nf + 6 + i * mn->n_nodes]) /
                        mn->peak[i]);
    }
    st_test_abs(d, 0.0, 1e-12, "plate: points on fasteners L4, R7 = node "
                "shapes (max diff / peak)");
    st_bed_modes_free(mn);
    st_plate_ritz_free(r);
    st_bed_modes_free(m);
    st_bed_modes_free(ref);
}

/* ----------------------------------------------------- beam, Euler limit */

static void test_beam_free(void)
{
    st_case c;
    st_case_reference(&c);
    c.slab.model = ST_BED_BEAM;
    c.slab.slab.height = 1.5e-4;
    c.slab.filling.height = 1.5e-4;
    st_section s;
    st_error err;
    st_section_eval(&c.slab, &s, &err);
    double L = c.slab.length, scale = sqrt(s.bending_ei / s.mu) / (L * L);
    c.slab.f_max = 18.5 * 18.5 * scale / (2.0 * M_PI);
    double xy[14];
    memcpy(xy, pts, sizeof xy);
    st_bed_modes *m = NULL;
    int rc = st_bed_modes_at(&c, 0, xy, 7, &m, &err);
    st_test_true(rc == 0 && m && m->n_modes == 7, "thin beam: 2 rigid + 5 "
                 "flexible modes with points");
    if (rc || !m)
        return;
    double worst = 0.0, lin = 0.0;
    for (int n = 1; n <= 5; n++) {
        double bl = st_euler_root((n + 0.5) * M_PI), w[7];
        for (int k = 0; k < 7; k++)
            w[k] = st_euler_w(bl, L, xy[2 * k]);
        worst = fmax(worst, 1.0 - mac(w, at(m, 7, (size_t)n + 1), 7));
    }
    /* rigid pair: constant and linear in x */
    double one[7], x[7];
    for (int k = 0; k < 7; k++) {
        one[k] = 1.0;
        x[k] = xy[2 * k] - 0.5 * L;
    }
    lin = fmax(1.0 - mac(one, at(m, 7, 0), 7), 1.0 - mac(x, at(m, 7, 1), 7));
    st_test_le(worst, 1e-9, "thin beam (h/L = 5e-5): 1 - MAC at 7 points vs "
               "closed-form Euler shapes, bending 1..5 (max)");
    st_test_le(lin, 1e-12, "thin beam: bounce constant, pitch linear at the "
               "points (1 - MAC)");
    /* y is ignored */
    double xy2[4] = {2.2, 1.2, 2.2, -0.4};
    st_bed_modes *m2 = NULL;
    rc = st_bed_modes_at(&c, 0, xy2, 2, &m2, &err);
    double d = 0.0;
    for (size_t i = 0; !rc && i < m2->n_modes; i++)
        d = fmax(d, fabs(at(m2, 2, i)[0] - at(m2, 2, i)[1]));
    st_test_abs(d, 0.0, 0.0, "beam: w(2.2, 1.2) = w(2.2, -0.4) (y ignored)");
    st_bed_modes_free(m2);
    st_bed_modes_free(m);
}

/* ------------------------------------------------------------ file model */

static void test_file(void)
{
    char dir[] = "/tmp/slabtrack-points-XXXXXX", path[128];
    if (!mkdtemp(dir)) {
        st_test_true(0, "temporary folder");
        return;
    }
    snprintf(path, sizeof path, "%s/modes.csv", dir);
    st_case c;
    st_case_reference(&c);
    c.slab.model = ST_BED_FILE;
    snprintf(c.slab.modes_file, sizeof c.slab.modes_file, "%s", path);
    int nf = c.slab.fasteners;
    double g = c.rail.centre_distance;
    /* mode 1: w = 1 + 0.2 x − 0.5 y; mode 2: w = x − 2.8 + 3 y */
    FILE *fp = fopen(path, "w");
    fprintf(fp, "#support = free\n");
    for (int i = 0; i < 2; i++) {
        fprintf(fp, "%g, 1000, 0.02", 40.0 + 10 * i);
        for (int r = 0; r < 2; r++)
            for (int j = 0; j < nf; j++) {
                double x = st_case_fastener_x(&c, j), y = r ? -g / 2 : g / 2;
                fprintf(fp, ", %.17g", i ? x - 2.8 + 3 * y : 1 + 0.2 * x - 0.5 * y);
            }
        fprintf(fp, "\n");
    }
    fclose(fp);
    double xy[6] = {0.5, 0.1, 3.0, -0.7, 5.32, 0.7525};
    st_bed_modes *m = NULL;
    st_error err;
    int rc = st_bed_modes_at(&c, 1, xy, 3, &m, &err);
    st_test_true(rc == 0 && m && m->n_modes == 2, "file: modes with points");
    double d = 0.0;
    for (int k = 0; !rc && k < 3; k++) {
        double x = xy[2 * k], y = xy[2 * k + 1];
        d = fmax(d, fabs(at(m, 3, 0)[k] - (1 + 0.2 * x - 0.5 * y)));
        d = fmax(d, fabs(at(m, 3, 1)[k] - (x - 2.8 + 3 * y)));
    }
    st_test_abs(d, 0.0, 1e-13, "file: bilinear interpolation of shapes linear "
                "in x, y (max error, m)");
    st_bed_modes_free(m);
    double off[2] = {0.1, 0.0}; /* before the first fastener x_0 = 0.28 */
    m = NULL;
    rc = st_bed_modes_at(&c, 1, off, 1, &m, &err);
    st_test_true(rc == ST_EINVAL && !m && strstr(err.msg, "fastener lattice"),
                 "file: a point before the first fastener refused: %s", err.msg);
    unlink(path);
    rmdir(dir);
}

static void test_outside(void)
{
    st_case c;
    st_case_reference(&c);
    char why[256];
    st_test_true(st_bed_point_check(&c, 5.6, 1.25, why, sizeof why) == 0,
                 "plate: the corner (5.6, 1.25) is on the slab");
    st_test_true(st_bed_point_check(&c, 5.7, 0.0, why, sizeof why) == ST_EINVAL,
                 "plate: x = 5.7 m refused: %s", why);
    st_test_true(st_bed_point_check(&c, 1.0, -1.3, why, sizeof why) == ST_EINVAL,
                 "plate: y = -1.3 m refused: %s", why);
    st_test_true(st_bed_point_check(&c, NAN, 0.0, why, sizeof why) == ST_EINVAL,
                 "NaN refused: %s", why);
    st_bed_modes *m = NULL;
    st_error err;
    double xy[4] = {1.0, 0.0, -0.5, 0.0};
    int rc = st_bed_modes_at(&c, 1, xy, 2, &m, &err);
    st_test_true(rc == ST_EINVAL && !m && strstr(err.msg, "point 2"),
                 "st_bed_modes_at names the point off the slab: %s", err.msg);
}

int main(void)
{
    test_plate_supported();
    test_beam_free();
    test_file();
    test_outside();
    return st_test_summary();
}
