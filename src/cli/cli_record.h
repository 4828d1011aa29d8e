/* src/cli/cli_record.h — the uniformly sampled CSV records `compare`
 * reads (cli_record.c). */
#ifndef ST_CLI_RECORD_H
#define ST_CLI_RECORD_H

#include <stddef.h>

#define CLI_RECORD_MAX_COLS 18

typedef struct {
    size_t n;       /* rows */
    double dt, t0;  /* s */
    size_t n_col;
    double *x[CLI_RECORD_MAX_COLS]; /* n values, NULL for a column not read */
    long last_line; /* the file's last line read */
} cli_record;

/* Read the columns cols[0..n_col-1] (NULL: none) of the record named by
 * option opt.  A column is a header name or, when no header field has
 * that name, a 1-based column number; a file whose first line is all
 * numbers has no header (numbers only).  tcol: the time column (s), which
 * must increase on a uniform grid; NULL: none, the rows sampled at rate Hz.
 * Every error names FILE:LINE; 0, or 1 after the message. */
int cli_record_read(const char *opt, const char *path, const char *tcol,
                    double rate, const char *const *cols, size_t n_col,
                    cli_record *r);
void cli_record_free(cli_record *r);
/* 1 if the file's header line (the first line not a comment) names the
 * column, else 0. */
int cli_record_has(const char *path, const char *name);

#endif
