/* tests/test_api.c — the library's version, complex and FFI entry points
 * (src/core/version.c, complex_parts.c, src/api/): each against the thing
 * it stands for (the header macros, C99 complex, sizeof, the st_case
 * fields of a case read from its file). */
#include <math.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "slabtrack.h"
#include "slabtrack_study.h"
#include "st_test.h"

static void test_version(void)
{
    st_test_true(strcmp(st_version(), ST_VERSION) == 0,
                 "st_version() \"%s\" = ST_VERSION \"%s\"", st_version(),
                 ST_VERSION);
    st_test_true(st_version_number() == ST_VERSION_MAJOR * 10000 +
                                            ST_VERSION_MINOR * 100 +
                                            ST_VERSION_PATCH,
                 "st_version_number() %d from the three macros",
                 st_version_number());
}

static void test_complex(void)
{
    st_complex z = st_complex_make(1.25, -3.5);
    st_test_true(creal(z) == 1.25 && cimag(z) == -3.5,
                 "st_complex_make(1.25, -3.5) = %g%+gi", creal(z), cimag(z));
    st_test_true(st_complex_real(z) == 1.25 && st_complex_imag(z) == -3.5,
                 "st_complex_real/imag give the parts back");
    double pair[2];
    memcpy(pair, &z, sizeof pair);
    st_test_true(sizeof(st_complex) == 2 * sizeof(double) && pair[0] == 1.25 &&
                     pair[1] == -3.5,
                 "layout: two doubles, re then im (as fftw_complex)");
}

static void test_struct_size(void)
{
    st_test_true(st_struct_size("st_case") == sizeof(st_case) &&
                     st_struct_size("st_power_spectra") ==
                         sizeof(st_power_spectra) &&
                     st_struct_size("st_modes") == sizeof(st_modes),
                 "st_struct_size = sizeof (st_case %zu bytes)",
                 st_struct_size("st_case"));
    st_test_true(st_struct_size("no_such") == 0 && st_struct_size(NULL) == 0,
                 "st_struct_size of an unknown name or NULL: 0");
}

static void test_case_get(void)
{
    st_case c;
    st_error e;
    const char *path = "cases/crts3_geotextile.ini";
    const char *set[] = {"isolating_layer.k=60MPa/m"};
    if (st_case_load(path, set, 1, &c, &e) != ST_OK) {
        st_test_true(0, "load %s: %s", path, e.msg);
        return;
    }
    double v;
    int rc = st_case_get_number(&c, "isolating_layer.k", &v, &e);
    st_test_true(rc == ST_OK && v == c.isolating_layer.k && v == 60e6,
                 "isolating_layer.k = %g Pa/m (the field, after --set)", v);
    rc = st_case_get_number(&c, "slab.fasteners", &v, &e);
    st_test_true(rc == ST_OK && v == c.slab.fasteners,
                 "slab.fasteners (int) = %g", v);
    rc = st_case_get_number(&c, "rail.second_moment", &v, &e);
    st_test_rel(v, 3217e-8, 1e-15, "rail.second_moment 3217 cm^4 in m^4");
    char buf[64];
    rc = st_case_get_text(&c, "slab.model", buf, sizeof buf, &e);
    st_test_true(rc == ST_OK && strcmp(buf, "plate") == 0,
                 "slab.model as text: \"%s\"", buf);
    rc = st_case_get_text(&c, "roughness.type", buf, sizeof buf, &e);
    st_test_true(rc == ST_OK && strcmp(buf, c.roughness.type) == 0,
                 "roughness.type: \"%s\"", buf);
    /* one lookup of a key by name: the getters and the study's keys
     * (--grid, --range, --table) give the same code and the same message */
    static const struct { const char *name, *msg; } bad[] = {
        {"slab.no_such", "slab.no_such: no such case key (docs/CASE_FILES.md)"},
        {"nodot", "nodot: need SECTION.KEY, e.g. isolating_layer.k"},
        {"slab.", "slab.: need SECTION.KEY, e.g. isolating_layer.k"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        st_error eg = {0}, et = {0}, es = {0};
        int rg = st_case_get_number(&c, bad[i].name, &v, &eg);
        int rt = st_case_get_text(&c, bad[i].name, buf, sizeof buf, &et);
        st_study *s = NULL;
        int rs = st_study_alloc(&c, &bad[i].name, 1, NULL, &s, &es);
        st_study_free(s);
        /* the coupling map's key: the same message after its prefix */
        st_cmap_opts co;
        st_cmap_opts_init(&co);
        const double val = 1e8;
        co.key = bad[i].name;
        co.values = &val;
        co.n_values = 1;
        st_cmap *cm = NULL;
        st_error ec = {0};
        char want_c[200];
        snprintf(want_c, sizeof want_c, "coupling map: --param %s",
                 bad[i].msg);
        int rcm = st_cmap_solve(&c, &co, &cm, &ec);
        st_cmap_free(cm);
        st_test_true(rcm == ST_EINVAL && strcmp(ec.msg, want_c) == 0,
                     "key \"%s\": st_cmap_solve says \"%s\"", bad[i].name,
                     ec.msg);
        st_test_true(rg == ST_EINVAL && rt == ST_EINVAL && rs == ST_EINVAL &&
                     strcmp(eg.msg, bad[i].msg) == 0 &&
                     strcmp(et.msg, bad[i].msg) == 0 &&
                     strcmp(es.msg, bad[i].msg) == 0,
                     "key \"%s\": get, get_text and study_alloc say \"%s\" "
                     "(want \"%s\")", bad[i].name, eg.msg, bad[i].msg);
    }
    rc = st_case_get_number(&c, "roughness.type", &v, &e);
    st_test_true(rc == ST_EINVAL, "text key as a number: ST_EINVAL (%s)",
                 e.msg);
    rc = st_case_get_text(&c, "rail.mass", buf, 4, &e);
    st_test_true(rc == ST_EINVAL, "buffer too small: ST_EINVAL (%s)", e.msg);
    c.slab.model = 99;
    rc = st_case_get_text(&c, "slab.model", buf, sizeof buf, &e);
    st_test_true(rc == ST_EINVAL, "enum out of range: ST_EINVAL (%s)", e.msg);
}

int main(void)
{
    gsl_set_error_handler_off();
    test_version();
    test_complex();
    test_struct_size();
    test_case_get();
    return st_test_summary();
}
