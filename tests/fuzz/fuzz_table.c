/* tests/fuzz/fuzz_table.c — the design table of `slabtrack study --table`
 * (study_table_read, src/cli/cmd_study.c): header keys, the study set up
 * on them, every row parsed and checked on the reference case.  The slab
 * is rigid: the study's set-up then computes no track-bed modes (0.2 s a
 * run for the plate), which are not the reader's.  Its messages go to
 * stderr: run.sh passes -close_fd_mask=2. */
#include <string.h>

#include "../../src/cli/study_cli.h"
#include "fuzz_support.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static study_run r;
    static char names[ST_STUDY_MAX_KEYS][160];
    const char *path = fuzz_file(data, size);
    memset(&r, 0, sizeof r);
    st_case_reference(&r.c);
    r.c.slab.model = ST_BED_RIGID;
    r.a.cmd = "study";
    r.formulation = ST_STUDY_STATIONARY;
    (void)study_table_read(&r, path, names);
    free(r.values);
    st_study_free(r.st);
    return 0;
}
