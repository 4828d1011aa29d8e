/* tests/fuzz/fuzz_roughness.c — the roughness file reader (one-third
 * octave levels or a profile) for the reference case. */
#include "slabtrack.h"
#include "fuzz_support.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size);
    st_case c;
    st_case_reference(&c);
    snprintf(c.roughness.type, sizeof c.roughness.type, "china_hsr+file");
    snprintf(c.roughness.file, sizeof c.roughness.file, "%s", path);
    st_roughness *r = NULL;
    st_error err;
    if (st_roughness_alloc(&c, &r, &err) == ST_OK)
        st_roughness_free(r);
    return 0;
}
