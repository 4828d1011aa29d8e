/* tests/test_cli_safety.c — what slabtrack writes, and what it must never do
 * to a user's files or machine (docs/SAFETY.md):
 *
 * - user text (the --plot path, the case file's name) never reaches
 *   gnuplot as commands: both injection vectors of issue 15, and a line
 *   break in a name;
 * - -o onto a device or a FIFO writes in place (private nodes made with
 *   mknod in a temporary folder: never the system's /dev/null, /dev/full);
 *   onto a symbolic link writes the file it names; a read-only file and
 *   the input case are refused; new files are 0666 & ~umask, replaced
 *   files keep their mode;
 * - a write error (full device, file-size limit as a full disk) names the
 *   file, exits non-zero and leaves the earlier file intact, no temporary;
 * - SIGTERM, SIGINT and SIGPIPE while the output is written leave no temporary
 *   file, and the earlier file intact;
 * - sizes that would exhaust the machine are refused up front (--threads,
 *   sweep --n), and a record with a step of 1e-21 s ends (`compare` looped
 *   forever).
 *
 * Each probe runs the CLI ($ST_TEST_BUILD/slabtrack) through /bin/sh in a
 * private folder, under `timeout` so that a hang fails instead of
 * blocking the suite. */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "st_test.h"

static char dir[64], exe[512];

static const char small_case[] =
    "[rail]\nmass = 60.64 kg/m\nyoungs_modulus = 206 GPa\n"
    "poisson_ratio = 0.3\ndensity = 7850 kg/m^3\n"
    "second_moment = 3217 cm^4\nshear_coefficient = 0.4\n"
    "loss_factor = 0.01\ncentre_distance = 1.505 m\n"
    "[fastener]\nstiffness = 30 MN/m\ndamping = 30 kN*s/m\n"
    "spacing = 0.63 m\n"
    "[slab]\nmodel = rigid\nlength = 5.6 m\ngap = 70 mm\nfasteners = 9\n"
    "first_fastener = 0.28 m\n[solver]\nfmax = 50 Hz\n";

/* Run a shell command in the private folder; the exit status, or -1. */
static int sh(const char *fmt, ...) ST_TEST_PRINTF(1, 2);
static int sh(const char *fmt, ...)
{
    char cmd[4096];
    int n = snprintf(cmd, sizeof cmd, "cd '%s' && S='%s' && ", dir, exe);
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd + n, sizeof cmd - (size_t)n, fmt, ap);
    va_end(ap);
    int st = system(cmd);
    return st != -1 && WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static int exists(const char *name)
{
    char p[512];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    return access(p, F_OK) == 0;
}

static mode_t mode_of(const char *name, int follow)
{
    char p[512];
    struct stat st;
    snprintf(p, sizeof p, "%s/%s", dir, name);
    if ((follow ? stat(p, &st) : lstat(p, &st)) != 0)
        return 0;
    return st.st_mode;
}

/* The first line of a file (empty when it cannot be read). */
static const char *first_line(const char *name)
{
    static char buf[256];
    char p[512];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    buf[0] = '\0';
    FILE *f = fopen(p, "r");
    if (f) {
        if (!fgets(buf, sizeof buf, f))
            buf[0] = '\0';
        fclose(f);
    }
    buf[strcspn(buf, "\n")] = '\0';
    return buf;
}

static int no_temporaries(void)
{
    return sh("! ls -a | grep -q 'tmp'") == 0;
}

#define RUN_ARGS "receptance case.ini --force-at 3 "
#define RUN "timeout 60 \"$S\" " RUN_ARGS

static void test_plot_injection(void)
{
    if (sh("command -v gnuplot >/dev/null") != 0) {
        st_test_note("gnuplot not installed: figure probes skipped");
        return;
    }
    int rc = sh(RUN "-o r.csv --plot \"x';system('touch P1');'.png\" 2>err");
    st_test_true(rc == 0 && !exists("P1") && exists("x';system('touch P1');'.png"),
                 "--plot \"x';system('touch P1');'.png\": figure written under "
                 "that name, no shell command run (exit %d, P1 %s)", rc,
                 exists("P1") ? "created" : "absent");
    sh("cp case.ini \"c'.system('touch P2').'.ini\"");
    rc = sh("timeout 60 \"$S\" receptance \"c'.system('touch P2').'.ini\" "
            "--force-at 3 -o r2.csv --plot q.png 2>err");
    st_test_true(rc == 0 && !exists("P2") && exists("q.png"),
                 "case file c'.system('touch P2').'.ini: title is text, no "
                 "shell command run (exit %d, P2 %s)", rc,
                 exists("P2") ? "created" : "absent");
    /* a line break would end gnuplot's command: "!cmd" runs a shell */
    sh("cp case.ini \"$(printf 'n\\n!touch P3\\n.ini')\"");
    rc = sh("timeout 60 \"$S\" receptance \"$(printf 'n\\n!touch P3\\n.ini')\" "
            "--force-at 3 -o r3.csv --plot q3.svg 2>err");
    st_test_true(rc == 0 && !exists("P3") && exists("q3.svg"),
                 "case file named with line breaks and !touch: no shell "
                 "command run (exit %d, P3 %s)", rc,
                 exists("P3") ? "created" : "absent");
    /* every command that draws: the case's name reaches each title */
    static const char *const draw[] = {
        "force", "force --formulation moving", "power",
        "power --formulation moving", "modes --modes 1",
        "sweep --param fastener.stiffness --from 20MN/m --to 40MN/m --n 2",
        "coupling-map --param fastener.stiffness --from 20MN/m --to 40MN/m "
        "--n 2",
        "study --grid fastener.stiffness=20MN/m:40MN/m:2",
    };
    sh("cp case.ini \"d'.system('touch P4').'.ini\"");
    for (size_t i = 0; i < sizeof draw / sizeof *draw; i++) {
        sh("rm -f P4 d.png");
        rc = sh("timeout 120 \"$S\" %s \"d'.system('touch P4').'.ini\" "
                "-o d.csv --plot d.png 2>err", draw[i]);
        st_test_true(rc == 0 && !exists("P4") && exists("d.png"),
                     "%s on case file d'.system('touch P4').'.ini (a rigid "
                     "bed): figure drawn, no shell command run (exit %d, P4 "
                     "%s)", draw[i], rc, exists("P4") ? "created" : "absent");
    }
    /* gnuplot's messages never reach stdout, which may be the CSV */
    rc = sh("timeout 60 \"$S\" power case.ini -o - --plot e.png >out "
            "2>err; grep -v '^#' out | grep -v '^[-0-9.e+,a-z_na]*$' | "
            "grep -q .");
    st_test_true(rc != 0, "stdout holds nothing but the CSV when a figure "
                 "is drawn");
    st_test_true(no_temporaries(), "no temporary file left by the figures");
}

/* A figure gnuplot refuses: its own message, not a guess. */
static void test_plot_failure(void)
{
    if (sh("command -v gnuplot >/dev/null") != 0)
        return;
    sh("mkdir -p fakebin && printf '#!/bin/sh\\ncat >/dev/null; echo "
       "\"line 3: all points y value undefined!\" >&2; exit 1\\n' "
       ">fakebin/gnuplot && chmod +x fakebin/gnuplot");
    int rc = sh("PATH=\"$PWD/fakebin:$PATH\" timeout 60 \"$S\" " RUN_ARGS
                "-o f.csv --plot f.png 2>err");
    st_test_true(rc == 1 && sh("grep -q 'gnuplot failed: line 3: all points "
                               "y value undefined' err") == 0 &&
                     !exists("f.png"),
                 "a failing gnuplot: exit %d, its message quoted, no figure "
                 "file", rc);
    rc = sh("env PATH=/nonexistent \"$S\" " RUN_ARGS
            "-o g.csv --plot g.png 2>err");
    st_test_true(rc == 1 && sh("grep -q 'gnuplot is not installed' err") == 0,
                 "no gnuplot on PATH: exit %d, 'gnuplot is not installed'", rc);
    sh("rm -rf fakebin");
}

static void test_nodes(void)
{
    if (sh("mknod null c 1 3 && mknod full c 1 7") != 0) {
        st_test_note("mknod not permitted: device probes skipped");
    } else {
        int rc = sh(RUN "-o null 2>err");
        st_test_true(rc == 0 && S_ISCHR(mode_of("null", 0)),
                     "-o onto a character device (private c 1 3): exit %d, "
                     "still a device", rc);
        rc = sh(RUN "-o full 2>err && exit 0; grep -q 'full: write error: No "
                "space left on device' err && exit 3");
        st_test_true(rc == 3 && S_ISCHR(mode_of("full", 0)),
                     "-o onto a full device (private c 1 7): non-zero exit, "
                     "message naming it (status %d: 3 = both), still a "
                     "device", rc);
    }
    if (sh("mkfifo fifo") == 0) {
        int rc = sh("(timeout 60 cat fifo > fifo.out &) && " RUN "-o fifo 2>err"
                    " && sleep 0.3 && grep -q '^freq_hz,' fifo.out");
        st_test_true(rc == 0 && S_ISFIFO(mode_of("fifo", 0)),
                     "-o onto a FIFO: its reader gets the CSV (status %d), "
                     "still a FIFO", rc);
    }
    sh("echo old > target && ln -s target link");
    int rc = sh(RUN "-o link 2>err");
    st_test_true(rc == 0 && S_ISLNK(mode_of("link", 0)) &&
                 strstr(first_line("target"), "# slabtrack") != NULL,
                 "-o onto a symbolic link: the link stays, the file it names "
                 "gets the CSV (exit %d, target: \"%s\")", rc,
                 first_line("target"));
    sh("echo keep > ro && chmod 444 ro");
    rc = sh(RUN "-o ro 2>err; s=$?; grep -q 'ro: the file is read-only' err "
            "|| s=100; exit $s");
    st_test_true(rc > 0 && rc < 100 && strcmp(first_line("ro"), "keep") == 0,
                 "-o onto a 0444 file: refused with a message (status %d), "
                 "the file intact", rc);
    rc = sh(RUN "-o case.ini 2>err; s=$?; grep -q 'input file' err || "
            "s=100; exit $s");
    st_test_true(rc > 0 && rc < 100 &&
                 strcmp(first_line("case.ini"), "[rail]") == 0,
                 "-o the input case: refused with a message (status %d), "
                 "the case intact", rc);
    rc = sh("(timeout 60 \"$S\" receptance ./case.ini --force-at 3 -o "
            "\"$PWD/case.ini\" 2>err); s=$?; grep -q 'input file' err || "
            "s=100; exit $s");
    st_test_true(rc > 0 && rc < 100, "-o the input case by another path: "
                 "refused (status %d)", rc);
}

static void test_modes(void)
{
    int rc = sh("umask 022 && " RUN "-o u022.csv 2>err");
    st_test_true(rc == 0 && (mode_of("u022.csv", 0) & 07777) == 0644,
                 "umask 022: new file 0%o (want 0644)",
                 mode_of("u022.csv", 0) & 07777);
    rc = sh("umask 077 && " RUN "-o u077.csv 2>err");
    st_test_true(rc == 0 && (mode_of("u077.csv", 0) & 07777) == 0600,
                 "umask 077: new file 0%o (want 0600)",
                 mode_of("u077.csv", 0) & 07777);
    rc = sh("echo x > m.csv && chmod 640 m.csv && umask 022 && " RUN
            "-o m.csv 2>err");
    st_test_true(rc == 0 && (mode_of("m.csv", 0) & 07777) == 0640,
                 "a replaced file keeps its mode: 0%o (want 0640)",
                 mode_of("m.csv", 0) & 07777);
}

static void test_write_errors(void)
{
    /* a full disk, as the file-size limit: writes fail with EFBIG */
    int rc = sh("echo earlier > big.csv && (ulimit -f 8 && " RUN
                "--set solver.fmax=500 -o big.csv 2>err); s=$?; grep -q "
                "'big.csv: write error: File too large' err || s=100; exit $s");
    st_test_true(rc > 0 && rc < 100 && strcmp(first_line("big.csv"), "earlier") == 0,
                 "write error (8 KB file-size limit): message naming the "
                 "file, non-zero exit (status %d), earlier file intact", rc);
    st_test_true(no_temporaries(), "no temporary file left by the write error");
}

/* A signal while the time history (about 16 MB) is being written, sent
 * to the program (the child of timeout, which forwards TERM and INT but
 * would itself die of PIPE). */
static void test_signal(const char *sig)
{
    int rc = sh("echo earlier > th.csv && (timeout 120 \"$S\" force case.ini "
                "--set solver.fmax=2000 --time-history th.csv --duration 20 "
                "-o f.csv 2>err & echo $! > pid) && i=0; while [ $i -lt 6000 ] "
                "&& ! ls | grep -q 'th.csv.tmp'; do sleep 0.01; i=$((i+1)); "
                "done; ls | grep -q 'th.csv.tmp' || exit 9; "
                "kill -%s $(pgrep -P $(cat pid) || cat pid); "
                "while kill -0 $(cat pid) 2>/dev/null; do sleep 0.05; done; "
                "exit 0", sig);
    st_test_true(rc == 0, "SIG%s: the temporary file was seen being written "
                 "and the process ended (status %d)", sig, rc);
    st_test_true(no_temporaries() && strcmp(first_line("th.csv"), "earlier") == 0,
                 "SIG%s while writing: no temporary file left, earlier file "
                 "intact (first line \"%s\")", sig, first_line("th.csv"));
}

/* Options and records that asked for the impossible: refused at once. */
static void test_limits(void)
{
    int rc = sh(RUN "--set solver.fmax=5 -o a.csv >/dev/null 2>&1; timeout "
                "60 \"$S\" sweep case.ini --param fastener.stiffness --from "
                "1e7 --to 1e8 --n 2 --threads 100000 -o s.csv 2>err; s=$?; "
                "grep -q 'threads 100000: at most' err || s=100; exit $s");
    st_test_true(rc > 0 && rc < 100 && !exists("s.csv"),
                 "sweep --threads 100000: refused with the limit (status %d)",
                 rc);
    rc = sh("timeout 60 \"$S\" sweep case.ini --param fastener.stiffness "
            "--from 1e7 --to 1e8 --n 1e6 -o s.csv 2>err; s=$?; grep -q "
            "'n 1000000: at most 10000' err || s=100; exit $s");
    st_test_true(rc > 0 && rc < 100 && !exists("s.csv"),
                 "sweep --n 1e6: refused with the limit (status %d)", rc);
    /* 100 rows 1e-21 s apart: the Welch segment doubled until it wrapped */
    rc = sh("awk 'BEGIN { print \"time_s,force_n\"; for (i = 0; i < 100; "
            "i++) printf \"%%.17g,%%g\\n\", i * 1e-21, sin(i) }' > tiny.csv && "
            "timeout 20 \"$S\" compare case.ini --time-domain tiny.csv -o "
            "c.csv 2>err; s=$?; grep -q 'time step 1e-21 s' err || s=100; "
            "exit $s");
    st_test_true(rc > 0 && rc < 100 && !exists("c.csv"),
                 "compare on a record with a 1e-21 s step: ends with a "
                 "message on the step (status %d; 124 = hung)", rc);
}

/* Under an address-space limit OpenBLAS retried its 128 MB buffer forever
 * (100 % CPU, never ending): now too small a limit is "out of memory" at
 * once, and a limit that fits fewer threads runs on fewer. */
static void test_memory_limit(void)
{
    if (sh("(ulimit -v 1048576 && \"$S\" --version) >/dev/null 2>&1") != 0) {
        st_test_note("the binary does not start under ulimit -v 1 GB "
                     "(AddressSanitizer's shadow memory): limit probes skipped");
        return;
    }
    int rc = sh("(ulimit -v 131072 && OMP_NUM_THREADS=2 timeout 60 \"$S\" "
                RUN_ARGS "-o lim.csv 2>err); s=$?; grep -q 'out of memory' "
                "err || s=100; exit $s");
    st_test_true(rc > 0 && rc < 100 && !exists("lim.csv"),
                 "receptance under ulimit -v 128 MB, 2 threads: \"out of "
                 "memory\" at once (status %d; 124 = hung)", rc);
    rc = sh("(ulimit -v 393216 && OMP_NUM_THREADS=2 timeout 120 \"$S\" "
            RUN_ARGS "-o lim.csv 2>err)");
    st_test_true(rc == 0 && exists("lim.csv"), "receptance under ulimit -v "
                 "384 MB, 2 threads: runs (status %d; 124 = hung)", rc);
}

/* `slabtrack help COMMAND` and the project's own records in compare. */
static void test_reading_right(void)
{
    static const char *const cmds[] = {"receptance", "slab-modes", "force",
                                       "modes", "power", "sweep",
                                       "coupling-map", "compare"};
    int bad = 0;
    for (size_t i = 0; i < sizeof cmds / sizeof cmds[0]; i++)
        if (sh("\"$S\" help %s > h.txt && grep -q '^Example:' h.txt && grep "
               "-q '^  slabtrack %s ' h.txt && grep -q 'docs/CASE_FILES.md' "
               "h.txt", cmds[i], cmds[i]) != 0)
            bad++;
    st_test_true(bad == 0, "slabtrack help COMMAND: usage, a worked example "
                 "and the pointer to the case keys, for all 8 commands (%d "
                 "missing)", bad);
    int rc = sh("timeout 120 \"$S\" force case.ini --time-history own.csv "
                "--duration 20 -o f.csv 2>err && timeout 300 \"$S\" compare "
                "case.ini --time-domain own.csv -o cmp.csv 2>err && grep -q "
                "'^# summary: force: worst band' cmp.csv");
    st_test_true(rc == 0, "compare reads `force --time-history` output "
                 "without column options (status %d)", rc);
}

int main(void)
{
    const char *build = getenv("ST_TEST_BUILD");
    snprintf(exe, sizeof exe, "%s/slabtrack", build && *build ? build : "build");
    if (exe[0] != '/') {
        char cwd[256];
        if (getcwd(cwd, sizeof cwd)) {
            char abs_exe[800];
            snprintf(abs_exe, sizeof abs_exe, "%s/%s", cwd, exe);
            snprintf(exe, sizeof exe, "%.511s", abs_exe);
        }
    }
    if (access(exe, X_OK) != 0) {
        st_test_true(0, "CLI binary %s not found (%s): build it with `make`",
                     exe, strerror(errno));
        return st_test_summary();
    }
    snprintf(dir, sizeof dir, "/tmp/st_test_cli_safety_XXXXXX");
    if (!mkdtemp(dir)) {
        st_test_true(0, "mkdtemp: %s", strerror(errno));
        return st_test_summary();
    }
    char case_path[300];
    snprintf(case_path, sizeof case_path, "%s/case.ini", dir);
    FILE *f = fopen(case_path, "w");
    if (f) {
        fputs(small_case, f);
        fclose(f);
    }
    test_plot_injection();
    test_plot_failure();
    test_nodes();
    test_modes();
    test_write_errors();
    test_signal("TERM");
    test_signal("INT");
    test_signal("PIPE");
    test_limits();
    test_reading_right();
    test_memory_limit();
    sh("cd / && rm -rf '%s'", dir);
    return st_test_summary();
}
