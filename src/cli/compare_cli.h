/* src/cli/compare_cli.h — the two forms of `slabtrack compare`: the
 * moving contact's record (cmd_compare.c) and fixed-point records
 * (cmd_compare_fixed.c), which share the record reader (cli_record.h). */
#ifndef ST_COMPARE_CLI_H
#define ST_COMPARE_CLI_H

#include "cli.h"
#include "cli_record.h"

/* `compare CASE --time-domain FILE --point KIND:COORDS=COLUMN ...` for
 * the parsed arguments and the loaded case; 0 or 1 after the message. */
int cmd_compare_fixed(const cli_args *a, const st_case *c, const char *path);

#endif
