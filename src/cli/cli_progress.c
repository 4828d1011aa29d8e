/* src/cli/cli_progress.c — the steps of a long command on stderr: one
 * line rewritten in place when stderr is a terminal, or with --progress a
 * line per step (batch logs); never on stdout, never in an output file. */
#include <string.h>
#include <unistd.h>

#include "cli.h"

int cli_progress_init(cli_progress *p, const cli_args *a)
{
    p->cmd = a->cmd;
    p->tty = isatty(STDERR_FILENO);
    p->shown = 0;
    p->offset = 0;
    p->last_bucket = -1;
    return p->tty || cli_opt(a, "--progress") != NULL;
}

void cli_progress_step(int step, int n_steps, const char *what, void *ctx)
{
    cli_progress *p = ctx;
    step += p->offset;
    n_steps += p->offset;
    if (!p->tty && n_steps > 50) {
        int bucket = (int)(50.0 * step / n_steps);
        if (bucket == p->last_bucket && step < n_steps)
            return;
        p->last_bucket = bucket;
    }
    if (p->tty)
        fprintf(stderr, "\r%s: step %d/%d: %-40s", p->cmd, step, n_steps, what);
    else
        fprintf(stderr, "%s: step %d/%d: %s\n", p->cmd, step, n_steps, what);
    p->shown = 1;
    fflush(stderr);
}

void cli_progress_end(cli_progress *p)
{
    if (p->tty && p->shown)
        fputc('\n', stderr);
    p->shown = 0;
}
