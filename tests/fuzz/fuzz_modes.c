/* tests/fuzz/fuzz_modes.c — the track-bed modes file reader
 * (slab.model = file) for the reference case. */
#include "slabtrack.h"
#include "fuzz_support.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size);
    st_case c;
    st_case_reference(&c);
    c.slab.model = ST_BED_FILE;
    c.slab.fasteners = 2; /* 3 + 2 x 2 columns, as the seed */
    snprintf(c.slab.modes_file, sizeof c.slab.modes_file, "%s", path);
    st_bed_modes *m = NULL;
    st_error err;
    int support = 0;
    if (st_bed_file_read(&c, &m, &support, &err) == ST_OK)
        st_bed_modes_free(m);
    return 0;
}
