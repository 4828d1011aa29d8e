/* tests/fuzz/fuzz_measured.c — the readers of a calibration's measured
 * data (src/calib/measured.c): each input read as a sensors file and as a
 * modes file over seven fixed sensors, then checked against the reference
 * case's slab. */
#include <string.h>

#include "slabtrack.h"
#include "slabtrack_calib.h"
#include "fuzz_support.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static const char sensors_text[] =
    "name,x_m,y_m\nA,0.3,0.9\nB,1.4,-0.9\nC,2.8,0\nD,2.8,1.1\n"
    "E,4.2,-1.1\nF,5.3,0.9\nG,5.3,-0.9\n";

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static st_sensors *fixed;
    static st_case c;
    st_error err;
    if (!fixed) {
        st_case_reference(&c);
        if (st_sensors_parse(sensors_text, strlen(sensors_text), "s.csv",
                             &fixed, &err) != ST_OK)
            abort();
    }
    const char *text = (const char *)data;
    st_sensors *s = NULL;
    if (st_sensors_parse(text, size, "sensors.csv", &s, &err) == ST_OK) {
        (void)st_sensors_check(s, &c, &err);
        st_sensors_free(s);
    }
    st_measured *m = NULL;
    if (st_measured_parse(text, size, "modes.csv", fixed, &m, &err) == ST_OK)
        st_measured_free(m);
    return 0;
}
