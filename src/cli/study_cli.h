/* src/cli/study_cli.h — the pieces of `slabtrack study` (docs/STUDY.md):
 * cmd_study.c (options, designs, rows, the CSV), study_journal.c (the
 * journal of finished designs and --resume), study_report.c (--rank,
 * --pareto, --summary, --plot), study_mpi.c (designs dealt to MPI ranks). */
#ifndef ST_STUDY_CLI_H
#define ST_STUDY_CLI_H

#include <stdio.h>

#include "cli.h"
#include "slabtrack_study.h"

typedef struct {
    cli_args a;
    st_case c;
    st_study *st;
    int formulation;
    size_t n_keys;
    const char *key[ST_STUDY_MAX_KEYS];
    const st_case_key *kd[ST_STUDY_MAX_KEYS];
    int key_log[ST_STUDY_MAX_KEYS];   /* axis log-spaced (plots) */
    size_t grid_n[ST_STUDY_MAX_KEYS]; /* grid: values per key, else 0 */
    double *values;                   /* n × n_keys, SI */
    size_t n;
    double bands[ST_STUDY_MAX_BANDS][2];
    size_t n_bands;
    char **row;            /* the CSV row of each finished design, or NULL */
    size_t n_done;         /* rows present */
    char *columns;         /* the column line (no newline) */
    char header[4096];     /* the # lines before it */
    /* journal */
    int jfd;               /* -1: none (stdout) */
    char jpath[1100];
    /* progress */
    double t0;
    size_t n_run, n_todo;  /* designs computed in this run / to compute */
    int tty, last_step;
    int rank;              /* MPI rank (0 without MPI) */
    int n_ranks;           /* MPI ranks (1 without MPI) */
    st_bed_modes *given;   /* rank 0: the set rank 1 sent, once received */
    int have_given;        /* 1 once rank 0 has received it (or "none") */
} study_run;

/* cmd_study.c: the row text of design i (malloc'ed, no newline) and the
 * bookkeeping of a finished design: journal, progress. */
char *study_format_row(const study_run *r, size_t i, const st_design_metrics *m);
int study_finished(study_run *r, size_t i, char *row);
/* The design table at path (--table): its header's keys (names[k], 160
 * bytes each), the study set up on them (r->st, from r->c and r->a) and
 * every row checked on the case (r->values, r->n).  1 after a message. */
int study_table_read(study_run *r, const char *path, char (*names)[160]);

/* study_journal.c */
int study_journal_open(study_run *r, int resume);
int study_journal_append(study_run *r, size_t i, const char *row);
void study_journal_close(study_run *r, int remove_it);

/* study_report.c: the actions on the finished table. */
int study_report(const study_run *r);

/* study_mpi.c: rank / size (0 / 1 without MPI) and the MPI study; returns
 * -1 when the run is not under MPI with more than one rank. */
int study_mpi_init(int *argc, char ***argv, int *rank, int *size);
void study_mpi_finalize(void);
int study_mpi_run(study_run *r, int size, st_error *err);
/* Rank 0's status to every rank (after the journal is read). */
void study_mpi_bcast_rc(int size, int *rc);
/* The free–free bed set shared (st_study_alloc_with_bed): rank 1 builds
 * it and sends it to rank 0, which meanwhile solves the plate basis
 * check's p ∓ 2 basis for its warning (st_plate_basis_check_given: p's
 * frequencies are the set's).  study_mpi_bed_recv: on rank 0 of several, the set rank 1
 * sent (NULL: none, build it); elsewhere NULL.  study_mpi_bed_send: on
 * rank 1, r->st's set (or "none").  Both reached by every rank alike. */
st_bed_modes *study_mpi_bed_recv(const study_run *r);
void study_mpi_bed_send(const study_run *r);

#endif
