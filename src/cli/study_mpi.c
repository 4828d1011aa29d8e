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

st_bed_modes *study_mpi_bed_recv(const study_run *r)
{
    (void)r;
    return NULL;
}

void study_mpi_bed_send(const study_run *r)
{
    (void)r;
}

#else

#include <mpi.h>

enum { TAG_WORK = 1, TAG_ROWS = 2, TAG_BED = 3 };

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

/* The free–free bed set from rank 1 to rank 0 (study_cli.h).  Every rank
 * used to solve the plate modes before its first design; rank 0 also
 * checks the plate basis for the warning, another Ritz solve of about the
 * same cost, so rank 1 builds the set while rank 0 checks, and sends it.
 * The set's bytes are sent as they are, so rank 0's designs are those of
 * a set it built itself.  A set with a baseplate (opaque) is not sent. */
enum { BED_OK, BED_MODES, BED_NODES, BED_MW, BED_GRID, BED_HEAD };

static size_t bed_doubles(const unsigned long long *h)
{
    size_t n = h[BED_MODES], g = h[BED_GRID];
    return 5 * n + h[BED_NODES] * n + (h[BED_MW] ? n * n : 0) + 2 * g + g * n;
}

/* The arrays of m in the order they travel: pointers and lengths. */
static size_t bed_arrays(st_bed_modes *m, double **p, size_t *len)
{
    size_t n = m->n_modes, k = 0;
    double *a[] = {m->omega2, m->eta_omega2, m->modal_mass, m->zeta, m->peak,
                   m->shape, m->mw, m->grid_xy, m->grid_shape};
    size_t l[] = {n, n, n, n, n, m->n_nodes * n, m->mw ? n * n : 0,
                  2 * m->n_grid, m->n_grid * n};
    for (size_t i = 0; i < sizeof l / sizeof *l; i++)
        if (l[i]) {
            p[k] = a[i];
            len[k++] = l[i];
        }
    return k;
}

void study_mpi_bed_send(const study_run *r)
{
    if (r->rank != 1)
        return;
    const st_bed_modes *m = r->st ? st_study_free_modes(r->st) : NULL;
    unsigned long long h[BED_HEAD] = {0};
    size_t nd = 0;
    double *buf = NULL;
    if (m && !m->base && (m->n_grid == 0 || (m->grid_xy && m->grid_shape))) {
        h[BED_MODES] = m->n_modes;
        h[BED_NODES] = m->n_nodes;
        h[BED_MW] = m->mw != NULL;
        h[BED_GRID] = m->n_grid;
        nd = bed_doubles(h);
        buf = malloc((nd ? nd : 1) * sizeof *buf);
        h[BED_OK] = buf != NULL && nd <= (size_t)1 << 30;
    }
    MPI_Send(h, BED_HEAD, MPI_UNSIGNED_LONG_LONG, 0, TAG_BED, MPI_COMM_WORLD);
    if (h[BED_OK]) {
        double *p[9];
        size_t len[9], off = 0, k = bed_arrays((st_bed_modes *)m, p, len);
        for (size_t i = 0; i < k; i++, off += len[i - 1])
            memcpy(buf + off, p[i], len[i] * sizeof *buf);
        MPI_Send(buf, (int)nd, MPI_DOUBLE, 0, TAG_BED, MPI_COMM_WORLD);
        MPI_Send(m->label, (int)(m->n_modes * sizeof *m->label), MPI_CHAR, 0,
                 TAG_BED, MPI_COMM_WORLD);
    }
    free(buf);
}

st_bed_modes *study_mpi_bed_recv(const study_run *r)
{
    if (r->rank != 0 || r->n_ranks < 2)
        return NULL;
    unsigned long long h[BED_HEAD];
    MPI_Recv(h, BED_HEAD, MPI_UNSIGNED_LONG_LONG, 1, TAG_BED, MPI_COMM_WORLD,
             MPI_STATUS_IGNORE);
    if (!h[BED_OK])
        return NULL;
    size_t nd = bed_doubles(h), n = h[BED_MODES], g = h[BED_GRID];
    st_bed_modes *m = st_bed_modes_alloc(n, h[BED_NODES], (int)h[BED_MW]);
    double *buf = malloc((nd ? nd : 1) * sizeof *buf);
    if (m && g) {
        m->n_grid = g;
        m->grid_xy = malloc(2 * g * sizeof *m->grid_xy);
        m->grid_shape = malloc(g * (n ? n : 1) * sizeof *m->grid_shape);
    }
    if (!m || !buf || (g && (!m->grid_xy || !m->grid_shape)))
        MPI_Abort(MPI_COMM_WORLD, 1); /* out of memory: as the dealing */
    MPI_Recv(buf, (int)nd, MPI_DOUBLE, 1, TAG_BED, MPI_COMM_WORLD,
             MPI_STATUS_IGNORE);
    MPI_Recv(m->label, (int)(n * sizeof *m->label), MPI_CHAR, 1, TAG_BED,
             MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    double *p[9];
    size_t len[9], off = 0, k = bed_arrays(m, p, len);
    for (size_t i = 0; i < k; i++, off += len[i - 1])
        memcpy(p[i], buf + off, len[i] * sizeof *buf);
    free(buf);
    return m;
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
static int run_chunk(study_run *r, st_study_ws *ws,
                     const unsigned long long *idx, size_t m, chunk_rows *c,
                     st_error *err)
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
    int rc = st_study_run_ws(r->st, ws, v, m, NULL, collect, c, err);
    free(v);
    if (rc == ST_OK && c->bad)
        rc = ST_ERROR_SET(err, ST_ENOMEM, "out of memory");
    return rc;
}

static int worker(study_run *r, st_study_ws *ws)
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
        int rc = run_chunk(r, ws, idx, (size_t)m, &c, &e);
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

static int master(study_run *r, st_study_ws *ws, int size, st_error *err)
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
            if (run_chunk(r, ws, idx, m, &c, &e) != ST_OK) {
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
    /* a rank's caches outlive the chunks it is dealt (they were rebuilt
     * per chunk: 34 % more CPU than one process, docs/STUDY.md) */
    st_study_ws *ws = NULL;
    st_error e;
    if (st_study_ws_alloc(r->st, &ws, &e) != ST_OK)
        MPI_Abort(MPI_COMM_WORLD, 1); /* out of memory: as the dealing */
    int rc = r->rank == 0 ? master(r, ws, size, err) : worker(r, ws);
    st_study_ws_free(ws);
    MPI_Barrier(MPI_COMM_WORLD);
    return rc;
}

#endif
