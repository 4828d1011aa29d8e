/* tests/test_study_cli.c — `slabtrack study` through the executable
 * ($ST_TEST_BUILD/slabtrack, default build/slabtrack):
 *  - resume: a study killed with SIGKILL after 0, 3 and 6 finished designs
 *    (and once with a journal line cut short), and with SIGTERM after 2,
 *    and restarted with --resume
 *    computes only the missing designs and writes the same bytes as an
 *    uninterrupted run; an existing output file is untouched until the
 *    study completes; a journal of another study is refused;
 *  - a design table gives the rows of the same designs on the grid;
 *  - the same --seed gives the same file;
 *  - MPI (build/slabtrack-mpi under mpirun, when built): 1, 2 and 3 ranks
 *    give the same bytes as one process;
 *  - bad tables, unknown keys, values out of range, empty ranges: refused
 *    before computing (file:line where there is a file), no output, no
 *    journal. */
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "slabtrack.h"
#include "st_test.h"

static char tmp[256], exe[512], mpi_exe[512];
static const char *const common[] = {
    "cases/crts3_geotextile.ini", "--set", "slab.model=beam", "--set",
    "vehicle.n_cars=1", "--points", "60", "--log", "--fmin", "2", "--fmax",
    "400", "--threads", "1", NULL};
static const char *const grid[] = {
    "--grid", "isolating_layer.k=20MPa/m:900MPa/m:4:log", "--grid",
    "isolating_layer.loss_factor=0.1:0.3:2", NULL};

/* argv: [exe study] common extra... -o out */
static size_t build_argv(const char **argv, const char *prog,
                         const char *const *extra, const char *out)
{
    size_t n = 0;
    argv[n++] = prog;
    argv[n++] = "study";
    for (size_t i = 0; common[i]; i++)
        argv[n++] = common[i];
    for (size_t i = 0; extra && extra[i]; i++)
        argv[n++] = extra[i];
    if (out) {
        argv[n++] = "-o";
        argv[n++] = out;
    }
    argv[n] = NULL;
    return n;
}

static pid_t spawn(const char *const *argv, const char *errpath)
{
    pid_t pid = fork();
    if (pid == 0) {
        int fd = open(errpath, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        int nul = open("/dev/null", O_WRONLY);
        if (fd >= 0)
            dup2(fd, 2);
        if (nul >= 0)
            dup2(nul, 1);
        execv(argv[0], (char *const *)argv);
        _exit(127);
    }
    return pid;
}

static int wait_exit(pid_t pid)
{
    int st;
    if (pid < 0 || waitpid(pid, &st, 0) != pid)
        return -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static int run(const char *const *argv, const char *errpath)
{
    return wait_exit(spawn(argv, errpath));
}

static char *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *b = malloc((size_t)n + 1);
    if (b && fread(b, 1, (size_t)n, f) != (size_t)n) {
        free(b);
        b = NULL;
    }
    if (b)
        b[n] = '\0';
    if (len)
        *len = (size_t)n;
    fclose(f);
    return b;
}

static int same_file(const char *a, const char *b)
{
    size_t la, lb;
    char *x = slurp(a, &la), *y = slurp(b, &lb);
    int same = x && y && la == lb && memcmp(x, y, la) == 0;
    free(x), free(y);
    return same;
}

static int exists(const char *p)
{
    return access(p, F_OK) == 0;
}

/* Complete design lines of a journal (after its first line). */
static int journal_lines(const char *path)
{
    char *s = slurp(path, NULL);
    int n = -1;
    for (char *p = s; p && *p; p++)
        n += *p == '\n';
    free(s);
    return n;
}

static void sleep_ms(int ms)
{
    struct timespec t = {0, ms * 1000000L};
    nanosleep(&t, NULL);
}

/* "study: resuming, K of N designs done" / "C computed in this run". */
static long find_num(const char *errpath, const char *key)
{
    char *s = slurp(errpath, NULL);
    const char *p = s ? strstr(s, key) : NULL;
    long v = -1;
    if (p) {
        const char *q = p;
        while (q > s && q[-1] != ' ' && q[-1] != ',')
            q--;
        /* the number right before key */
        const char *e = p;
        while (e > s && e[-1] == ' ')
            e--;
        const char *b = e;
        while (b > s && b[-1] >= '0' && b[-1] <= '9')
            b--;
        v = b < e ? strtol(b, NULL, 10) : -1;
        (void)q;
    }
    free(s);
    return v;
}

/* Replace the first occurrence of from by to in file path (to no longer
 * than from); 1 if done. */
static int replace_in_file(const char *path, const char *from, const char *to)
{
    size_t n = 0;
    char *s = slurp(path, &n);
    char *p = s ? strstr(s, from) : NULL;
    FILE *f = p ? fopen(path, "wb") : NULL;
    if (f) {
        fwrite(s, 1, (size_t)(p - s), f);
        fputs(to, f);
        size_t lf = strlen(from);
        fwrite(p + lf, 1, n - (size_t)(p - s) - lf, f);
        fclose(f);
    }
    free(s);
    return f != NULL;
}

/* The journal jr of the grid study left by a kill: with its version
 * changed, --resume is refused by name (both versions), output none, the
 * journal kept; with the version put back, --resume completes it to the
 * bytes of the uninterrupted run ref (the version alone was refused). */
static void resume_other_version(const char *ref, const char *out,
                                 const char *jr, const char *err)
{
    char mine[64], tag[96], other_tag[96];
    snprintf(mine, sizeof mine, "slabtrack %s", st_version());
    snprintf(tag, sizeof tag, "# %s study journal ", mine);
    snprintf(other_tag, sizeof other_tag, "# slabtrack 0.0.9 study journal ");
    const char *argv[64];
    const char *res[8] = {grid[0], grid[1], grid[2], grid[3], "--resume", NULL};
    build_argv(argv, exe, res, out);
    int edited = exists(jr) && replace_in_file(jr, tag, other_tag);
    int rc = run(argv, err);
    char *msg = slurp(err, NULL);
    char want[160];
    snprintf(want, sizeof want, "was written by slabtrack 0.0.9, this is %s",
             mine);
    st_test_true(edited && rc != 0 && msg && strstr(msg, want) &&
                 !exists(out) && exists(jr),
                 "--resume on a journal of slabtrack 0.0.9: refused (\"%s\", "
                 "want \"%s\"), no output, the journal kept",
                 msg ? strtok(msg, "\n") : "", want);
    free(msg);
    /* a journal from before the version was written in it */
    edited = replace_in_file(jr, other_tag, "# slabtrack study journal ");
    rc = run(argv, err);
    msg = slurp(err, NULL);
    st_test_true(edited && rc != 0 && msg &&
                 strstr(msg, "was written by an earlier slabtrack (no version "
                        "in its journal)") && !exists(out),
                 "--resume on a journal without a version: refused (\"%s\")",
                 msg ? strtok(msg, "\n") : "");
    free(msg);
    edited = replace_in_file(jr, "# slabtrack study journal ", tag);
    rc = run(argv, err);
    st_test_true(edited && rc == 0 && same_file(out, ref) && !exists(jr),
                 "the same journal with this version (%s) resumes: exit %d, "
                 "the CSV byte-identical to the uninterrupted run", mine, rc);
    unlink(out);
}

static void test_resume(const char *ref)
{
    const int kill_at[4] = {0, 3, 6, 2};
    for (int t = 0; t < 4; t++) {
        int sig = t == 3 ? SIGTERM : SIGKILL;
        char out[300], jr[320], err[320], err2[320];
        snprintf(out, sizeof out, "%s/resume%d.csv", tmp, kill_at[t]);
        snprintf(jr, sizeof jr, "%s.journal", out);
        snprintf(err, sizeof err, "%s/kill%d.err", tmp, kill_at[t]);
        snprintf(err2, sizeof err2, "%s/resume%d.err", tmp, kill_at[t]);
        FILE *f = fopen(out, "w");
        if (f) {
            fputs("an older file of this name\n", f);
            fclose(f);
        }
        const char *argv[64];
        build_argv(argv, exe, grid, out);
        pid_t pid = spawn(argv, err);
        int lines = -1;
        for (int w = 0; w < 20000; w++) {
            lines = exists(jr) ? journal_lines(jr) : -1;
            if (lines >= kill_at[t])
                break;
            sleep_ms(2);
        }
        kill(pid, sig);
        int st = 0;
        waitpid(pid, &st, 0);
        int killed = WIFSIGNALED(st) || (WIFEXITED(st) && WEXITSTATUS(st));
        lines = journal_lines(jr);
        char *old = slurp(out, NULL);
        st_test_true(killed && old && strcmp(old, "an older file of this "
                     "name\n") == 0, "%s after %d designs (journal: %d "
                     "complete lines): stopped %d, the existing %s untouched",
                     sig == SIGTERM ? "SIGTERM" : "SIGKILL", kill_at[t], lines,
                     killed, out);
        free(old);
        if (t == 1 && (f = fopen(jr, "a"))) { /* a line cut by the kill */
            fputs("7\t20000000,0.3,cut short", f);
            fclose(f);
        }
        const char *res[8] = {grid[0], grid[1], grid[2], grid[3], "--resume",
                              NULL};
        build_argv(argv, exe, res, out);
        int rc = run(argv, err2);
        long done = find_num(err2, "of 8 designs done");
        long now = find_num(err2, "computed in this run");
        if (done < 0)
            done = 0;
        st_test_true(rc == 0 && same_file(out, ref) && !exists(jr),
                     "--resume after the kill at %d%s: exit %d, the CSV is "
                     "byte-identical to the uninterrupted run, journal removed",
                     kill_at[t], t == 1 ? " (and a journal line cut short)" : "",
                     rc);
        st_test_true(done == lines && now == 8 - lines, "--resume: %ld designs "
                     "read back from the journal (%d complete lines), %ld "
                     "computed (must be the %d missing: none twice)", done,
                     lines, now, 8 - lines);
    }
    /* the journal of another study is refused */
    char out[300], jr[320], err[320];
    snprintf(out, sizeof out, "%s/other.csv", tmp);
    snprintf(jr, sizeof jr, "%s.journal", out);
    snprintf(err, sizeof err, "%s/other.err", tmp);
    const char *argv[64];
    build_argv(argv, exe, grid, out);
    pid_t pid = spawn(argv, err);
    for (int w = 0; w < 20000 && !(exists(jr) && journal_lines(jr) >= 1); w++)
        sleep_ms(2);
    kill(pid, SIGKILL);
    waitpid(pid, NULL, 0);
    const char *g2[8] = {"--grid", "isolating_layer.k=20MPa/m:900MPa/m:3:log",
                         grid[2], grid[3], "--resume", NULL};
    build_argv(argv, exe, g2, out);
    int rc = run(argv, err);
    char *msg = slurp(err, NULL);
    st_test_true(rc != 0 && msg && strstr(msg, "journal of another study") &&
                 !exists(out), "--resume with other designs: refused (\"%s\"), "
                 "no output", msg ? strtok(msg, "\n") : "");
    free(msg);
    build_argv(argv, exe, grid, out);
    rc = run(argv, err);
    msg = slurp(err, NULL);
    st_test_true(rc != 0 && msg && strstr(msg, "--resume continues it"),
                 "a journal left and no --resume: refused, the journal kept "
                 "(\"%s\")", msg ? strtok(msg, "\n") : "");
    free(msg);
    resume_other_version(ref, out, jr, err);
    unlink(jr);
}

/* Data rows of a CSV (lines not starting with '#', after the header). */
static size_t data_rows(const char *path, char rows[][4096], size_t max)
{
    FILE *f = fopen(path, "r");
    size_t n = 0;
    int header = 1;
    char line[4096];
    while (f && n < max && fgets(line, sizeof line, f)) {
        if (line[0] == '#')
            continue;
        if (header) {
            header = 0;
            continue;
        }
        snprintf(rows[n++], 4096, "%s", line);
    }
    if (f)
        fclose(f);
    return n;
}

static void test_table(const char *ref)
{
    char tab[300], out[300], err[300];
    snprintf(tab, sizeof tab, "%s/designs.csv", tmp);
    snprintf(out, sizeof out, "%s/table.csv", tmp);
    snprintf(err, sizeof err, "%s/table.err", tmp);
    FILE *f = fopen(tab, "w");
    if (!f)
        return;
    fputs("# two designs of the grid, in another order\n"
          "isolating_layer.loss_factor, isolating_layer.k\n"
          "0.3, 900 MPa/m\n\n0.1, 20e6\n", f);
    fclose(f);
    const char *ex[3] = {"--table", tab, NULL}, *argv[64];
    build_argv(argv, exe, ex, out);
    int rc = run(argv, err);
    static char a[16][4096], b[16][4096];
    size_t na = data_rows(ref, a, 16), nb = data_rows(out, b, 16);
    /* the table's rows start with loss factor, k; the grid's with k, eta */
    int ok = rc == 0 && na == 8 && nb == 2;
    for (int i = 0; ok && i < 2; i++) {
        const char *g = a[i == 0 ? 7 : 0];
        const char *c1 = strchr(g, ','), *c2 = strchr(c1 + 1, ',');
        const char *t1 = strchr(b[i], ','), *t2 = strchr(t1 + 1, ',');
        ok = strcmp(c2, t2) == 0;
    }
    st_test_true(ok, "--table of 2 grid designs (keys in another order, unit "
                 "suffixes, comments, blank lines): exit %d, their metrics "
                 "are the grid's rows to the last digit", rc);
}

/* Column k of the data rows of a CSV, parsed. */
static size_t column(const char *path, const char *name, double *v, size_t max)
{
    static char rows[16][4096];
    size_t n = data_rows(path, rows, 16), k = 0;
    FILE *f = fopen(path, "r");
    char line[8192];
    while (f && fgets(line, sizeof line, f) && line[0] == '#')
        ;
    if (f)
        fclose(f);
    int found = 0;
    for (char *t = strtok(line, ",\n"); t; t = strtok(NULL, ",\n"), k++)
        if (strcmp(t, name) == 0) {
            found = 1;
            break;
        }
    for (size_t i = 0; found && i < n && i < max; i++) {
        const char *p = rows[i];
        for (size_t j = 0; j < k; j++)
            p = strchr(p, ',') + 1;
        v[i] = strtod(p, NULL);
    }
    return found ? n : 0;
}

/* The same sample twice, the second time with the report options: the
 * same CSV; the ranking is the CSV's order of the metric. */
static void test_seed_and_report(void)
{
    char o1[300], o2[300], err[300], md[300], png[300];
    snprintf(o1, sizeof o1, "%s/s1.csv", tmp);
    snprintf(o2, sizeof o2, "%s/s2.csv", tmp);
    snprintf(err, sizeof err, "%s/seed.err", tmp);
    snprintf(md, sizeof md, "%s/s2.md", tmp);
    snprintf(png, sizeof png, "%s/s2.png", tmp);
    const char *ex[] = {"--sample", "3", "--method", "lhs", "--range",
                        "isolating_layer.k=20MPa/m:900MPa/m:log", "--seed",
                        "5", "--no-modes", NULL};
    const char *ex2[] = {ex[0], ex[1], ex[2], ex[3], ex[4], ex[5], ex[6],
                         ex[7], ex[8], "--rank", "p_bed_w:max", "--where",
                         "tl_db>=-100", "--pareto", "p_bed_w,force_rms_n",
                         "--summary", md, "--plot", png, NULL};
    const char *argv[64];
    build_argv(argv, exe, ex, o1);
    int r1 = run(argv, err);
    build_argv(argv, exe, ex2, o2);
    int r2 = run(argv, err);
    st_test_true(r1 == 0 && r2 == 0 && same_file(o1, o2), "--sample 3 --method "
                 "lhs --seed 5 twice, the second with --rank, --where, "
                 "--pareto, --summary, --plot: the same CSV");
    double pb[16], k[16];
    size_t n = column(o1, "p_bed_w", pb, 16);
    column(o1, "isolating_layer.k", k, 16);
    size_t best = 0;
    for (size_t i = 1; i < n; i++)
        if (pb[i] > pb[best])
            best = i;
    char *s = slurp(md, NULL), want[64];
    snprintf(want, sizeof want, "| 1 | %zu | %.4g |", best + 1, k[best]);
    st_test_true(n == 3 && s && strstr(s, want) && strstr(s, "## Pareto front"),
                 "--summary: the first of --rank p_bed_w:max is the CSV's "
                 "largest p_bed_w (\"%s\"), a Pareto front is listed", want);
    free(s);
    int gp = system("command -v gnuplot >/dev/null 2>&1") == 0;
    st_test_true(!gp || exists(png), "--plot: the figure is written%s",
                 gp ? "" : " (no gnuplot: not checked)");
}

static void test_mpi(const char *ref)
{
    if (access(mpi_exe, X_OK) != 0 || system("command -v mpirun >/dev/null "
                                             "2>&1") != 0) {
        st_test_note("SKIP: MPI: %s or mpirun not found (no mpicc at build "
                     "time; `apt-get install openmpi-bin libopenmpi-dev`)",
                     mpi_exe);
        return;
    }
    for (int np = 1; np <= 3; np++) {
        char out[300], err[300], npb[8];
        snprintf(out, sizeof out, "%s/mpi%d.csv", tmp, np);
        snprintf(err, sizeof err, "%s/mpi%d.err", tmp, np);
        snprintf(npb, sizeof npb, "%d", np);
        const char *argv[80];
        const char *pre[] = {"/usr/bin/env", "mpirun", "--allow-run-as-root",
                             "--oversubscribe", "-np", npb};
        size_t n = build_argv(argv + 6, mpi_exe, grid, out);
        memcpy(argv, pre, sizeof pre);
        argv[6 + n] = NULL;
        int rc = run(argv, err);
        st_test_true(rc == 0 && same_file(out, ref), "mpirun -np %d "
                     "slabtrack-mpi study: exit %d, the same bytes as one "
                     "process", np, rc);
    }
}

/* A bad study: non-zero exit, the message, no output, no journal. */
static void refused(const char *what, const char *const *extra,
                    const char *expect)
{
    char out[300], jr[320], err[300];
    snprintf(out, sizeof out, "%s/bad.csv", tmp);
    snprintf(jr, sizeof jr, "%s.journal", out);
    snprintf(err, sizeof err, "%s/bad.err", tmp);
    const char *argv[64];
    build_argv(argv, exe, extra, out);
    int rc = run(argv, err);
    char *msg = slurp(err, NULL);
    if (msg)
        msg[strcspn(msg, "\n")] = '\0';
    st_test_true(rc != 0 && msg && strstr(msg, expect) && !exists(out) &&
                 !exists(jr), "%s: refused (exit %d, \"%s\" has \"%s\"), no "
                 "output, no journal", what, rc, msg ? msg : "", expect);
    free(msg);
    unlink(out);
    unlink(jr);
}

static void bad_table(const char *what, const char *text, const char *expect)
{
    char tab[300];
    snprintf(tab, sizeof tab, "%s/bad_table.csv", tmp);
    FILE *f = fopen(tab, "w");
    if (!f)
        return;
    fputs(text, f);
    fclose(f);
    char exp[400];
    snprintf(exp, sizeof exp, "%s%s", tab, expect);
    const char *ex[3] = {"--table", tab, NULL};
    refused(what, ex, exp);
}

static void test_refused(void)
{
    bad_table("table: unknown key in the header",
              "isolating_layer.k,isolating_layer.stiffness\n1e8,0.2\n",
              ":1: column 2: isolating_layer.stiffness: no such case key "
              "(docs/CASE_FILES.md)");
    bad_table("table: bad unit on line 3",
              "isolating_layer.k,isolating_layer.loss_factor\n"
              "20 MPa/m,0.1\n30 MN,0.2\n", ":3: isolating_layer.k = 30 MN");
    bad_table("table: value out of range on line 4",
              "isolating_layer.k,isolating_layer.loss_factor\n"
              "20 MPa/m,0.1\n# comment\n-5 MPa/m,0.2\n",
              ":4: isolating_layer.k = -5e+06 Pa/m: out of range");
    bad_table("table: a missing value on line 2",
              "isolating_layer.k,isolating_layer.loss_factor\n20 MPa/m\n",
              ":2: 1 values, the header has 2 keys");
    bad_table("table: only a header", "isolating_layer.k\n",
              ": no design (only the header)");
    const char *g1[] = {"--grid", "isolating_layer.kg=1:2:3", NULL};
    /* the one message of a key lookup by name (st_case_key_by_name, as the
     * getters of src/api and the Python package give it) */
    refused("--grid: unknown key", g1,
            "isolating_layer.kg: no such case key (docs/CASE_FILES.md)");
    const char *g2[] = {"--grid", "isolating_layer.loss_factor=-1:0.3:2", NULL};
    refused("--grid: value out of range", g2, "out of range");
    const char *g3[] = {"--grid", "isolating_layer.k=5MPa/m:5MPa/m:3", NULL};
    refused("--grid: empty range", g3, "empty range");
    const char *g4[] = {"--sample", "4", "--range",
                        "isolating_layer.k=9MPa/m:9MPa/m", NULL};
    refused("--range: empty range", g4, "empty range");
    const char *g5[] = {"--grid", "solver.fmax=100:200:2", NULL};
    refused("--grid: a frequency-grid key", g5, "the frequency grid is the "
            "study's own");
    const char *g6[] = {"--grid", "slab.length=1:2:2", NULL};
    refused("--grid: a design inconsistent with the case (fasteners off "
            "the slab)", g6, "design 1 (slab.length=1)");
}

int main(void)
{
    const char *b = getenv("ST_TEST_BUILD");
    snprintf(exe, sizeof exe, "%s/slabtrack", b ? b : "build");
    snprintf(mpi_exe, sizeof mpi_exe, "%s/slabtrack-mpi", b ? b : "build");
    snprintf(tmp, sizeof tmp, "/tmp/st-study-XXXXXX");
    if (!mkdtemp(tmp)) {
        st_test_true(0, "mkdtemp: %s", strerror(errno));
        return st_test_summary();
    }
    char ref[300], err[300];
    snprintf(ref, sizeof ref, "%s/ref.csv", tmp);
    snprintf(err, sizeof err, "%s/ref.err", tmp);
    const char *argv[64];
    build_argv(argv, exe, grid, ref);
    int rc = run(argv, err);
    char jr[320];
    snprintf(jr, sizeof jr, "%s.journal", ref);
    st_test_true(rc == 0 && exists(ref) && !exists(jr), "uninterrupted 4 x 2 "
                 "grid study: exit %d, CSV written, journal removed", rc);
    test_refused();
    test_table(ref);
    test_seed_and_report();
    test_resume(ref);
    test_mpi(ref);
    char cmd[400];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmp);
    if (system(cmd) != 0)
        st_test_note("could not remove %s", tmp);
    return st_test_summary();
}
