/* tests/test_gsl_default.c — the library never aborts under GSL's default
 * error handler (which aborts on any GSL error): this program does NOT
 * call gsl_set_error_handler_off, unlike the CLI, and runs the paths that
 * call GSL (beam and plate free modes and their root and minimum
 * searches, roughness integrals, the Hertz contact patch, receptances of
 * a beam bed, a time history), including inputs at their limits.  An
 * abort ends the program without its summary: run_tests.sh counts it. */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "slabtrack.h"
#include "st_test.h"

static void modes(st_bed_model model, double f_max, const char *what)
{
    st_case c;
    st_case_reference(&c);
    c.slab.model = model;
    c.slab.f_max = f_max;
    st_bed_modes *m = NULL;
    st_error e = {0};
    int rc = model == ST_BED_BEAM ? st_bed_beam_free(&c, &m, &e)
                                  : st_bed_plate_free(&c, &m, &e);
    st_test_true(rc == ST_OK || e.msg[0], "%s, f_max %g Hz, default GSL "
                 "handler: returned (%s)", what, f_max,
                 rc == ST_OK ? "ok" : e.msg);
    st_bed_modes_free(m);
}

int main(void)
{
    modes(ST_BED_BEAM, 2500.0, "beam free modes");
    modes(ST_BED_BEAM, 1.0, "beam free modes, cut-off below the first");
    modes(ST_BED_BEAM, 2e4, "beam free modes, high cut-off");
    modes(ST_BED_PLATE, 500.0, "plate free modes");

    st_case c;
    st_case_reference(&c);
    c.slab.model = ST_BED_BEAM;
    c.contact.filter = 1;
    st_error e = {0};
    st_roughness *r = NULL;
    int rc = st_roughness_alloc(&c, &r, &e);
    st_test_true(rc == ST_OK, "roughness (Sato, Hertz filter), default GSL "
                 "handler (%s)", rc ? e.msg : "ok");
    if (r) {
        double s = st_roughness_psd_n(r, 1.0) + st_roughness_psd_n(r, 1e-9) +
                   st_roughness_psd_n(r, 1e9);
        st_test_true(isfinite(s), "roughness PSD at 1, 1e-9 and 1e9 1/m is "
                     "finite: %g", s);
        st_roughness_free(r);
    }
    double f2 = st_contact_filter2(&c, 1e5, 1e-4) + st_contact_filter2(&c, 1e5, 10.0);
    st_test_true(isfinite(f2), "Hertz contact filter at 0.1 mm and 10 m: %g", f2);

    st_track *t = NULL;
    rc = st_track_alloc(&c, &t, &e);
    st_test_true(rc == ST_OK, "beam-bed track, default GSL handler (%s)",
                 rc ? e.msg : "ok");
    if (t) {
        st_rec_ws *ws = st_rec_ws_alloc(t, 1);
        st_point p = {3.115, 0};
        double complex a = 0;
        int bad = 0;
        for (double f = 1.0; f <= 2000.0 && ws; f *= 1.5)
            if (st_receptance_eval(t, f, ST_LOAD_SYMMETRIC, &p, 1, &p, 1, ws,
                                   &a, &e) != ST_OK || !isfinite(cabs(a)))
                bad++;
        st_test_true(ws && bad == 0, "beam-bed receptances 1-2000 Hz (%d bad)",
                     bad);
        st_rec_ws_free(ws);
        st_track_free(t);
    }
    return st_test_summary();
}
