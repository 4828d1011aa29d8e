/* src/cli/study_journal.c — the journal of a study's finished designs
 * (docs/STUDY.md): FILE.csv.journal, one line "INDEX<TAB>ROW" per design,
 * written with one write() and fsync'ed as each design finishes, after a
 * first line naming the program's version and the study, by a fingerprint
 * of the version, header, columns, designs and case.  A journal of
 * another version is refused by name: its rows may not be this version's
 * numbers, and a resumed file must be the bytes of one uninterrupted run.
 * --resume reads the complete lines back (a line cut
 * by a kill or a power loss is dropped and the file truncated there), so
 * only the missing designs are computed; the rows are the same text, so
 * the final CSV is the same bytes.  The journal is removed once the CSV
 * is in place. */
#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "study_cli.h"

static uint64_t fnv(uint64_t h, const void *p, size_t n)
{
    const unsigned char *b = p;
    for (size_t i = 0; i < n; i++) {
        h ^= b[i];
        h *= 1099511628211ULL;
    }
    return h;
}

static uint64_t fingerprint(const study_run *r)
{
    uint64_t h = 14695981039346656037ULL;
    h = fnv(h, st_version(), strlen(st_version()));
    h = fnv(h, r->header, strlen(r->header));
    h = fnv(h, r->columns, strlen(r->columns));
    h = fnv(h, r->values, r->n * r->n_keys * sizeof *r->values);
    return fnv(h, &r->c, sizeof r->c);
}

static int write_all(int fd, const char *s, size_t n)
{
    while (n) {
        ssize_t w = write(fd, s, n);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0)
            return -1;
        s += w;
        n -= (size_t)w;
    }
    return 0;
}

#define JOURNAL_TAG "# slabtrack "

/* The program that wrote a journal, from its first line s (JOURNAL_TAG
 * VERSION " study journal ..."): "slabtrack 0.4.0" in v, or "" if s is not
 * a journal's first line.  Journals from before the version was written
 * begin "# slabtrack study journal". */
static void journal_version(const char *s, char *v, size_t n)
{
    size_t lt = strlen(JOURNAL_TAG);
    v[0] = '\0';
    if (strncmp(s, JOURNAL_TAG, lt) != 0)
        return;
    s += lt;
    if (strncmp(s, "study journal ", 14) == 0) {
        snprintf(v, n, "an earlier slabtrack (no version in its journal)");
        return;
    }
    size_t l = strcspn(s, " \n");
    if (strncmp(s + l, " study journal ", 15) == 0)
        snprintf(v, n, "slabtrack %.*s", (int)(l < 64 ? l : 64), s);
}

/* Read the journal fd of study r: fill r->row, return the length of the
 * complete part, -1 on a read error, -2 for another study's journal and
 * -3 for a journal of another version (named in other[0..n-1]). */
static long read_back(study_run *r, int fd, const char *first, char *other,
                      size_t n_other)
{
    struct stat st;
    if (fstat(fd, &st) != 0)
        return -1;
    size_t n = (size_t)st.st_size;
    char *buf = malloc(n + 1);
    if (!buf)
        return -1;
    size_t got = 0;
    while (got < n) {
        ssize_t k = read(fd, buf + got, n - got);
        if (k < 0 && errno == EINTR)
            continue;
        if (k <= 0)
            break;
        got += (size_t)k;
    }
    buf[got] = '\0';
    size_t lf = strlen(first);
    if (got < lf || memcmp(buf, first, lf) != 0) {
        journal_version(buf, other, n_other);
        char mine[80];
        snprintf(mine, sizeof mine, "slabtrack %s", st_version());
        int other_version = other[0] && strcmp(other, mine) != 0;
        free(buf);
        return other_version ? -3 : -2;
    }
    size_t pos = lf;
    while (pos < got) {
        char *nl = memchr(buf + pos, '\n', got - pos);
        if (!nl)
            break; /* a line cut short: dropped */
        *nl = '\0';
        char *end;
        errno = 0;
        unsigned long long i = strtoull(buf + pos, &end, 10);
        if (end == buf + pos || *end != '\t' || errno || i >= r->n ||
            !end[1])
            break;
        if (!r->row[i]) {
            r->row[i] = strdup(end + 1);
            if (!r->row[i])
                break;
            r->n_done++;
        }
        pos = (size_t)(nl - buf) + 1;
    }
    free(buf);
    return (long)pos;
}

int study_journal_open(study_run *r, int resume)
{
    snprintf(r->jpath, sizeof r->jpath, "%s.journal", r->a.out);
    char first[160];
    snprintf(first, sizeof first, JOURNAL_TAG "%s study journal %016" PRIx64
             " %zu designs\n", st_version(), fingerprint(r), r->n);
    int fd = open(r->jpath, O_RDWR);
    if (fd >= 0 && !resume) {
        close(fd);
        return cli_fail("%s: the journal of an unfinished study: --resume "
                        "continues it (or remove the file)", r->jpath);
    }
    if (fd >= 0) {
        char other[80];
        long keep = read_back(r, fd, first, other, sizeof other);
        if (keep == -3) {
            close(fd);
            return cli_fail("--resume: %s was written by %s, this is "
                            "slabtrack %s: its designs may not give this "
                            "version's numbers; remove it to start the study "
                            "afresh", r->jpath, other, st_version());
        }
        if (keep == -2) {
            close(fd);
            return cli_fail("--resume: %s is the journal of another study "
                            "(case, options or designs differ)", r->jpath);
        }
        if (keep < 0 || ftruncate(fd, keep) != 0 ||
            lseek(fd, 0, SEEK_END) < 0) {
            close(fd);
            return cli_fail("--resume: %s: cannot read it back", r->jpath);
        }
        r->jfd = fd;
        return 0;
    }
    if (errno != ENOENT)
        return cli_fail("%s: %s", r->jpath, strerror(errno));
    fd = open(r->jpath, O_WRONLY | O_CREAT | O_EXCL, 0666);
    if (fd < 0)
        return cli_fail("%s: cannot create the journal: %s", r->jpath,
                        strerror(errno));
    if (write_all(fd, first, strlen(first)) || fsync(fd)) {
        close(fd);
        unlink(r->jpath);
        return cli_fail("%s: write error", r->jpath);
    }
    r->jfd = fd;
    return 0;
}

int study_journal_append(study_run *r, size_t i, const char *row)
{
    if (r->jfd < 0)
        return 0;
    size_t n = strlen(row) + 32;
    char *line = malloc(n);
    if (!line)
        return cli_fail("study: out of memory");
    int l = snprintf(line, n, "%zu\t%s\n", i, row);
    int bad = write_all(r->jfd, line, (size_t)l) || fsync(r->jfd);
    free(line);
    return bad ? cli_fail("%s: write error: %s", r->jpath, strerror(errno)) : 0;
}

void study_journal_close(study_run *r, int remove_it)
{
    if (r->jfd < 0)
        return;
    close(r->jfd);
    r->jfd = -1;
    if (remove_it)
        unlink(r->jpath);
}
