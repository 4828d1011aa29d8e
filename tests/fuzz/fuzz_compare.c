/* tests/fuzz/fuzz_compare.c — the time-domain record reader of `compare`
 * (a static function of src/cli/cmd_compare.c, included here) and its
 * Welch plan, on the default columns.  Its messages go to stderr: run.sh
 * passes -close_fd_mask=2. */
#include "../../src/cli/cmd_compare.c"
#include "fuzz_support.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size);
    const char *qcol[N_Q] = {"force_n", "rail_accel_ms2"};
    record r;
    if (read_record(path, "time_s", qcol, &r) == 0) {
        cli_args a;
        memset(&a, 0, sizeof a);
        a.cmd = "compare";
        estimate e = {0};
        if (plan(path, &r, &a, &e) == 0 && welch(&r, &e) == 0)
            (void)e;
        estimate_free(&e);
        record_free(&r);
    }
    return 0;
}
