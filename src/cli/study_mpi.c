/* src/cli/study_mpi.c — a study across MPI ranks (docs/STUDY.md), built
 * into build/slabtrack-mpi when mpicc is present (-DST_MPI); without MPI
 * these are no-ops and the study runs in one process.
 *
 * Every rank parses the same command line, loads the case and makes the
 * same designs (deterministic), so only indices travel: rank 0 deals
 * chunks of T designs (T = --threads, at least 1) to the ranks as they
 * ask — two chunks ahead so a rank never waits for rank 0 — and computes
 * chunks itself between its polls; each rank runs st_study_run on its
 * chunk and sends the rows back as text, which rank 0 journals and puts
 * in place.  A design's row does not depend on the rank that computed it,
 * so the file is the same bytes on any number of ranks. */
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "study_cli.h"

#ifndef ST_MPI

int study_mpi_init(int *argc, char ***argv, int *rank, int *size)
{
    (void)argc, (void)argv;
    *rank = 0;
    *size = 1;
    return 0;
}

void study_mpi_finalize(void)
{
}

void study_mpi_bcast_rc(int size, int *rc)
{
    (void)size, (void)rc;
}

int study_mpi_run(study_run *r, int size, st_error *err)
{
    (void)r, (void)size, (void)err;
    return -1;
}

#else

#include <mpi.h>

enum { TAG_WORK = 1, TAG_ROWS = 2 };

static int we_initialised;

int study_mpi_init(int *argc, char ***argv, int *rank, int *size)
{
    int done = 0, provided;
    MPI_Initialized(&done);
    if (!done) {
        /* OpenMP threads compute, only the main thread calls MPI */
        if (MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided) !=
            MPI_SUCCESS)
            return cli_fail("study: MPI_Init failed");
        we_initialised = 1;
    }
    MPI_Comm_rank(MPI_COMM_WORLD, rank);
    MPI_Comm_size(MPI_COMM_WORLD, size);
    if (*rank != 0) { /* rank 0 speaks for the study */
        if (!freopen("/dev/null", "w", stdout) ||
            !freopen("/dev/null", "w", stderr))
            return 1;
    }
    return 0;
}

void study_mpi_finalize(void)
{
    if (we_initialised)
        MPI_Finalize();
    we_initialised = 0;
}

void study_mpi_bcast_rc(int size, int *rc)
{
    if (size > 1)
        MPI_Bcast(rc, 1, MPI_INT, 0, MPI_COMM_WORLD);
}

/* The rows of one chunk, collected as "INDEX<TAB>ROW\n" text. */
typedef struct {
    study_run *r;
    const unsigned long long *idx;
    char *buf;
    size_t len, cap;
    int bad;
} chunk_rows;

static int collect(size_t i, const st_design_metrics *m, void *ctx)
{
    chunk_rows *c = ctx;
    size_t g = (size_t)c->idx[i];
    char *row = study_format_row(c->r, g, m);
    if (!row)
        return c->bad = 1;
    size_t need = c->len + strlen(row) + 32;
    if (need > c->cap) {
        size_t cap = 2 * need;
        char *b = realloc(c->buf, cap);
        if (!b) {
            free(row);
            return c->bad = 1;
        }
        c->buf = b;
        c->cap = cap;
    }
    c->len += (size_t)snprintf(c->buf + c->len, c->cap - c->len, "%zu\t%s\n",
                               g, row);
    free(row);
    return 0;
}

/* Run the designs idx[0..m-1]: rows into c (text), status returned. */
static int run_chunk(study_run *r, const unsigned long long *idx, size_t m,
                     chunk_rows *c, st_error *err)
{
    double *v = malloc(m * r->n_keys * sizeof *v);
    if (!v)
        return ST_ERROR_SET(err, ST_ENOMEM, "out of memory");
    for (size_t i = 0; i < m; i++)
        memcpy(v + i * r->n_keys, r->values + (size_t)idx[i] * r->n_keys,
               r->n_keys * sizeof *v);
    memset(c, 0, sizeof *c);
    c->r = r;
    c->idx = idx;
    int rc = st_study_run(r->st, v, m, NULL, collect, c, err);
    free(v);
    if (rc == ST_OK && c->bad)
        rc = ST_ERROR_SET(err, ST_ENOMEM, "out of memory");
    return rc;
}

static int worker(study_run *r)
{
    for (;;) {
        MPI_Status st;
        int m;
        MPI_Probe(0, TAG_WORK, MPI_COMM_WORLD, &st);
        MPI_Get_count(&st, MPI_UNSIGNED_LONG_LONG, &m);
        unsigned long long *idx = malloc(((size_t)m + 1) * sizeof *idx);
        if (!idx)
            MPI_Abort(MPI_COMM_WORLD, 1);
        MPI_Recv(idx, m, MPI_UNSIGNED_LONG_LONG, 0, TAG_WORK, MPI_COMM_WORLD,
                 MPI_STATUS_IGNORE);
        if (m == 0) {
            free(idx);
            return 0;
        }
        chunk_rows c;
        st_error e;
        int rc = run_chunk(r, idx, (size_t)m, &c, &e);
        free(idx);
        if (rc != ST_OK) {
            char msg[sizeof e.msg + 2];
            int l = snprintf(msg, sizeof msg, "E%s", e.msg);
            MPI_Send(msg, l + 1, MPI_CHAR, 0, TAG_ROWS, MPI_COMM_WORLD);
        } else {
            MPI_Send(c.buf ? c.buf : "", (int)c.len + 1, MPI_CHAR, 0,
                     TAG_ROWS, MPI_COMM_WORLD);
        }
        free(c.buf);
    }
}

/* Rank 0's side of the dealing. */
typedef struct {
    study_run *r;
    unsigned long long *todo;
    size_t n_todo, next, chunk;
    int *out;       /* chunks a rank holds */
    int *stopped;
    int bad;
    st_error first;
} dealer;

static void deal(dealer *d, int w)
{
    size_t m = d->bad ? 0 : d->n_todo - d->next;
    if (m > d->chunk)
        m = d->chunk;
    MPI_Send(d->todo + d->next, (int)m, MPI_UNSIGNED_LONG_LONG, w, TAG_WORK,
             MPI_COMM_WORLD);
    d->next += m;
    if (m)
        d->out[w]++;
    else
        d->stopped[w] = 1;
}

/* Rows text "INDEX<TAB>ROW\n"... into place (journal, progress). */
static void take_rows(dealer *d, char *s)
{
    if (s[0] == 'E') {
        if (!d->bad)
            ST_ERROR_SET(&d->first, ST_EINVAL, "%s", s + 1);
        d->bad = 1;
        return;
    }
    while (*s) {
        char *nl = strchr(s, '\n'), *tab = strchr(s, '\t');
        if (!nl || !tab || tab > nl)
            break;
        *nl = '\0';
        size_t i = strtoull(s, NULL, 10);
        if (i < d->r->n && study_finished(d->r, i, strdup(tab + 1)) && !d->bad) {
            d->bad = 1;
            ST_ERROR_SET(&d->first, ST_EIO, "journal write failed");
        }
        s = nl + 1;
    }
}

static void poll_rows(dealer *d, int size)
{
    for (;;) {
        int flag, n;
        MPI_Status st;
        MPI_Iprobe(MPI_ANY_SOURCE, TAG_ROWS, MPI_COMM_WORLD, &flag, &st);
        if (!flag)
            return;
        MPI_Get_count(&st, MPI_CHAR, &n);
        char *buf = malloc((size_t)n + 1);
        if (!buf)
            MPI_Abort(MPI_COMM_WORLD, 1);
        MPI_Recv(buf, n, MPI_CHAR, st.MPI_SOURCE, TAG_ROWS, MPI_COMM_WORLD,
                 MPI_STATUS_IGNORE);
        buf[n] = '\0';
        take_rows(d, buf);
        free(buf);
        d->out[st.MPI_SOURCE]--;
        if (!d->stopped[st.MPI_SOURCE])
            deal(d, st.MPI_SOURCE);
        (void)size;
    }
}

static int master(study_run *r, int size, st_error *err)
{
    dealer d = {0};
    d.r = r;
    int nt = 0; /* --threads was checked when the study was set up */
    if (cli_int_opt(&r->a, "--threads", 1, &nt))
        nt = 1;
    d.chunk = nt > 1 ? (size_t)nt : 1;
    d.todo = malloc((r->n + 1) * sizeof *d.todo);
    d.out = calloc((size_t)size, sizeof *d.out);
    d.stopped = calloc((size_t)size, sizeof *d.stopped);
    if (!d.todo || !d.out || !d.stopped)
        MPI_Abort(MPI_COMM_WORLD, 1);
    for (size_t i = 0; i < r->n; i++)
        if (!r->row[i])
            d.todo[d.n_todo++] = i;
    for (int ahead = 0; ahead < 2; ahead++)
        for (int w = 1; w < size; w++)
            if (!d.stopped[w])
                deal(&d, w);
    for (;;) {
        poll_rows(&d, size);
        if (!d.bad && d.next < d.n_todo) {
            size_t m = d.n_todo - d.next;
            if (m > d.chunk)
                m = d.chunk;
            const unsigned long long *idx = d.todo + d.next;
            d.next += m;
            chunk_rows c;
            st_error e;
            if (run_chunk(r, idx, m, &c, &e) != ST_OK) {
                if (!d.bad)
                    d.first = e;
                d.bad = 1;
            } else {
                take_rows(&d, c.buf ? c.buf : (char *)"");
            }
            free(c.buf);
            continue;
        }
        int busy = 0;
        for (int w = 1; w < size; w++) {
            if (!d.stopped[w] && d.out[w] == 0)
                deal(&d, w); /* nothing left: stop it */
            busy |= d.out[w] > 0 || !d.stopped[w];
        }
        if (!busy)
            break;
        struct timespec ts = {0, 1000000}; /* 1 ms: do not spin a core */
        nanosleep(&ts, NULL);
    }
    free(d.todo);
    free(d.out);
    free(d.stopped);
    if (d.bad) {
        *err = d.first;
        return d.first.code ? d.first.code : ST_EINVAL;
    }
    return ST_OK;
}

int study_mpi_run(study_run *r, int size, st_error *err)
{
    if (size < 2)
        return -1;
    int rc = r->rank == 0 ? master(r, size, err) : worker(r);
    MPI_Barrier(MPI_COMM_WORLD);
    return rc;
}

#endif
