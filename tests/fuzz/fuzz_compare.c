/* tests/fuzz/fuzz_compare.c — the record reader of `compare`
 * (src/cli/cli_record.c, through the static wrapper of src/cli/cmd_compare.c
 * included here) and its Welch plan, on the default columns; and the
 * fixed-point form: columns by number, no time column (--rate).  Its messages go to stderr: run.sh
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
    const char *const by_number[2] = {"1", "2"};
    cli_record rr;
    if (cli_record_read("--time-domain", path, NULL, 1000.0, by_number, 2,
                        &rr) == 0)
        cli_record_free(&rr);
    return 0;
}
