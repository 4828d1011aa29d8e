/* tests/test_cli_errors.c — bad input through the slabtrack executable.
 *
 * Runs `slabtrack receptance BADCASE --force-at 3.115 --response-at 3.115
 * -o <tmp>/out.csv` (binary: $ST_TEST_BUILD/slabtrack, default
 * build/slabtrack) on small bad case files written here, with stderr
 * captured to a file, and checks what a user relies on: a non-zero exit,
 * a "file:line: problem" message on stderr, and no output file left
 * behind (the error comes before any computation or output). */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "st_test.h"

extern char **environ;

/* A run that takes longer than this is killed and fails. */
static const double run_timeout_s = 60.0;

static const char good_case[] =
    "[rail]\nmass = 60.64 kg/m\nyoungs_modulus = 206 GPa\n"
    "poisson_ratio = 0.3\ndensity = 7850 kg/m^3\n"
    "second_moment = 3217 cm^4\nshear_coefficient = 0.4\n"
    "loss_factor = 0.01\ncentre_distance = 1.505 m\n"
    "[fastener]\nstiffness = 30 MN/m\ndamping = 30 kN*s/m\n"
    "spacing = 0.63 m\n"
    "[slab]\nmodel = rigid\nlength = 5.6 m\ngap = 70 mm\nfasteners = 9\n"
    "first_fastener = 0.28 m\n";
/* Line numbers in good_case. */
enum { L_RAIL_MASS = 2, L_FASTENER_SPACING = 13, L_SLAB_FASTENERS = 18 };

static char tmpdir[256];

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (f) {
        fputs(text, f);
        fclose(f);
    }
}

/* good_case with line `line` (1-based) replaced by `repl` (or extra text
 * appended when line = 0). */
static void write_variant(const char *path, int line, const char *repl)
{
    char text[4096];
    size_t w = 0;
    int at = 1;
    for (const char *p = good_case; *p; at++) {
        const char *e = strchr(p, '\n');
        size_t n = (size_t)(e - p) + 1;
        if (at == line)
            w += (size_t)snprintf(text + w, sizeof text - w, "%s\n", repl);
        else
            w += (size_t)snprintf(text + w, sizeof text - w, "%.*s", (int)n, p);
        p = e + 1;
    }
    if (line == 0)
        snprintf(text + w, sizeof text - w, "%s\n", repl);
    write_text(path, text);
}

/* Run the CLI with stderr into errpath; returns the exit status, or -1 if
 * it could not be run or did not end normally. */
static int run_cli(const char *exe, char *const argv[], const char *errpath)
{
    posix_spawn_file_actions_t fa;
    pid_t pid;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 2, errpath,
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    int rc = posix_spawn(&pid, exe, &fa, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0)
        return -1;
    int status = 0;
    struct timespec nap = {0, 20000000};
    for (double t = 0; ; t += 0.02) {
        pid_t r = waitpid(pid, &status, WNOHANG);
        if (r == pid)
            break;
        if (r < 0 && errno != EINTR)
            return -1;
        if (t > run_timeout_s) {
            kill(pid, SIGKILL);
            waitpid(pid, &status, 0);
            return -1;
        }
        nanosleep(&nap, NULL);
    }
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/* One bad-input class: case from (line, repl), extra argv (a --set), and
 * what stderr must contain: "<case>:<want_line>:" (or "--set" when
 * want_line < 0) and the problem. */
static void check(const char *exe, const char *what, int line,
                  const char *repl, const char *set, int want_line,
                  const char *problem)
{
    static int n;
    char casepath[512], outpath[512], errpath[512], place[600];
    char err[4096];
    snprintf(casepath, sizeof casepath, "%s/bad%02d.ini", tmpdir, ++n);
    snprintf(outpath, sizeof outpath, "%s/out.csv", tmpdir);
    snprintf(errpath, sizeof errpath, "%s/stderr%02d.txt", tmpdir, n);
    write_variant(casepath, line, repl);
    remove(outpath);
    char *argv[12];
    int a = 0;
    argv[a++] = (char *)"slabtrack";
    argv[a++] = (char *)"receptance";
    argv[a++] = casepath;
    argv[a++] = (char *)"--force-at";
    argv[a++] = (char *)"3.115";
    argv[a++] = (char *)"--response-at";
    argv[a++] = (char *)"3.115";
    argv[a++] = (char *)"-o";
    argv[a++] = outpath;
    if (set) {
        argv[a++] = (char *)"--set";
        argv[a++] = (char *)set;
    }
    argv[a] = NULL;
    int code = run_cli(exe, argv, errpath);
    st_test_slurp(errpath, err, sizeof err);
    char *nl = strchr(err, '\n');
    if (nl && nl[1] == '\0')
        *nl = '\0';
    if (want_line > 0)
        snprintf(place, sizeof place, "%s:%d:", casepath, want_line);
    else
        snprintf(place, sizeof place, "--set %s:", set ? set : "");
    st_test_true(code > 0, "cli %s: non-zero exit (got %d)", what, code);
    st_test_true(strstr(err, place) && strstr(err, problem),
                 "cli %s: stderr \"%s\" has \"%s\" and \"%s\"", what, err,
                 place, problem);
    st_test_true(access(outpath, F_OK) != 0,
                 "cli %s: no output file %s left behind", what, outpath);
    remove(casepath);
    remove(errpath);
    remove(outpath);
}

/* An option that the moving power does not take: an error naming it, no
 * output file (the case itself is good). */
static void check_power_option(const char *exe, const char *what,
                               const char *opt, const char *val,
                               const char *problem)
{
    char casepath[512], outpath[512], errpath[512], err[4096];
    snprintf(casepath, sizeof casepath, "%s/good_power.ini", tmpdir);
    snprintf(outpath, sizeof outpath, "%s/out_power.csv", tmpdir);
    snprintf(errpath, sizeof errpath, "%s/stderr_power.txt", tmpdir);
    write_variant(casepath, -1, "");
    remove(outpath);
    char *argv[] = {(char *)"slabtrack", (char *)"power", casepath,
                    (char *)"--formulation", (char *)"moving", (char *)opt,
                    (char *)val, (char *)"-o", outpath, NULL};
    int code = run_cli(exe, argv, errpath);
    st_test_slurp(errpath, err, sizeof err);
    st_test_true(code > 0 && strstr(err, problem), "cli power --formulation "
                 "moving %s: non-zero exit (%d) and stderr \"%s\" has \"%s\"",
                 what, code, err, problem);
    st_test_true(access(outpath, F_OK) != 0, "cli power --formulation moving "
                 "%s: no output file left behind", what);
    remove(casepath), remove(errpath), remove(outpath);
}

/* The moving force's parametric lines say where they stop being converged
 * (docs/MOVING.md, "Convergence of the parametric lines"): with N f_L
 * reaching 2 v/d (N = 20 on the 5.67 m period, 2 v/d = 18 f_L at
 * 300 km/h) and the default kappa_max of 12 rad/m (2 v/d needs 21.9) the
 * CSV says so; with N = 10 (only v/d, converged to 1 %) it does not. */
static void check_parametric_note(const char *exe, const char *harm,
                                  int want)
{
    char casepath[512], outpath[512], errpath[512], out[65536], set[64];
    snprintf(casepath, sizeof casepath, "%s/good_par.ini", tmpdir);
    snprintf(outpath, sizeof outpath, "%s/out_par.csv", tmpdir);
    snprintf(errpath, sizeof errpath, "%s/stderr_par.txt", tmpdir);
    snprintf(set, sizeof set, "solver.harmonics=%s", harm);
    write_variant(casepath, -1, "");
    char *argv[] = {(char *)"slabtrack", (char *)"force", casepath,
                    (char *)"--formulation", (char *)"moving",
                    (char *)"--fmin", (char *)"1", (char *)"--fmax",
                    (char *)"20", (char *)"--df", (char *)"5", (char *)"--set",
                    set, (char *)"-o", outpath, NULL};
    int code = run_cli(exe, argv, errpath);
    st_test_slurp(outpath, out, sizeof out);
    int has = strstr(out, "2 v/d = 264.5503 Hz are NOT converged") != NULL;
    st_test_true(code == 0 && has == want, "cli force --formulation moving "
                 "%s: exit %d, \"NOT converged\" note %s (want %s)", set,
                 code, has ? "present" : "absent", want ? "present" : "absent");
    remove(casepath), remove(errpath), remove(outpath);
}

/* A long command's steps on stderr with --progress (stderr a file here,
 * not a terminal), none without it, none in the CSV: cmd[0] the command,
 * then its options (up to 16, NULL-ended); every line of want[] (NULL-
 * ended) must be on stderr. */
static void check_progress(const char *exe, const char *const *cmd,
                           const char *const *want, int with)
{
    char casepath[512], outpath[512], errpath[512], out[65536], err[4096];
    snprintf(casepath, sizeof casepath, "%s/good_prog.ini", tmpdir);
    snprintf(outpath, sizeof outpath, "%s/out_prog.csv", tmpdir);
    snprintf(errpath, sizeof errpath, "%s/stderr_prog.txt", tmpdir);
    write_variant(casepath, -1, "");
    char *argv[24] = {(char *)"slabtrack", (char *)cmd[0], casepath};
    int n = 3;
    for (int i = 1; cmd[i] && n < 19; i++)
        argv[n++] = (char *)cmd[i];
    argv[n++] = (char *)"-o";
    argv[n++] = outpath;
    argv[n++] = with ? (char *)"--progress" : NULL;
    argv[n] = NULL;
    int code = run_cli(exe, argv, errpath);
    st_test_slurp(outpath, out, sizeof out);
    st_test_slurp(errpath, err, sizeof err);
    int steps = 1;
    for (int i = 0; want[i]; i++)
        steps &= strstr(err, want[i]) != NULL;
    st_test_true(code == 0 && steps == with && !strstr(err, "step") == !with &&
                 !strstr(out, "step"),
                 "cli %s%s: exit %d, step lines on stderr %s (want %s), none "
                 "in the CSV; stderr \"%s\"", cmd[0], with ? " --progress" : "",
                 code, steps ? "present" : "absent",
                 with ? "present" : "absent", err);
    remove(casepath), remove(errpath), remove(outpath);
}

static void check_progress_both(const char *exe)
{
    static const char *const force[] = {
        "force", "--formulation", "moving", "--fmin", "1", "--fmax", "20",
        "--df", "5", "--set", "solver.harmonics=10", NULL};
    static const char *const force_want[] = {
        "force: step 1/", "track, vehicle and roughness\n",
        "contact forces of the moving train\n", NULL};
    static const char *const cmap[] = {
        "coupling-map", "--param", "fastener.stiffness", "--from", "20MN/m",
        "--to", "40MN/m", "--n", "3", NULL};
    static const char *const cmap_want[] = {
        "coupling-map: step 3/3: undamped coupled modes of the values\n",
        NULL};
    static const char *const modes[] = {"modes", "--fmax", "300", NULL};
    static const char *const modes_want[] = {
        "modes: step 1/5: track-bed modes\n",
        "modes: step 3/5: undamped modes of ",
        "modes: step 4/5: damped modes in a basis of ",
        "modes: step 5/5: energies and labels of ", NULL};
    /* compare of a fixed-point record: 2 s of a sine at 2048 Hz */
    char rec[512];
    snprintf(rec, sizeof rec, "%s/prog_rec.csv", tmpdir);
    FILE *f = fopen(rec, "w");
    if (f) {
        fputs("t_s,acc\n", f);
        for (int i = 0; i < 4096; i++)
            fprintf(f, "%.9f,%.6f\n", i / 2048.0, sin(0.4 * i) + 0.1 * sin(i));
        fclose(f);
    }
    const char *const cmp[] = {
        "compare", "--time-domain", rec, "--point", "rail:3.115=acc",
        "--band-lo", "125", "--band-hi", "160", "--set",
        "vehicle.model=wheel", "--set", "solver.harmonics=2", NULL};
    static const char *const cmp_want[] = {
        "compare: step 1/3: Welch spectra of the record\n",
        "compare: step 2/3: prediction at the points (moving formulation)\n",
        "compare: step 3/3: band levels\n", NULL};
    for (int with = 1; with >= 0; with--) {
        check_progress(exe, force, force_want, with);
        check_progress(exe, cmap, cmap_want, with);
        check_progress(exe, modes, modes_want, with);
        check_progress(exe, cmp, cmp_want, with);
    }
    remove(rec);
}

int main(void)
{
    const char *build = getenv("ST_TEST_BUILD");
    char exe[512];
    snprintf(exe, sizeof exe, "%s/slabtrack", build && *build ? build : "build");
    if (access(exe, X_OK) != 0) {
        st_test_true(0, "CLI binary %s not found or not executable (%s): "
                     "build it with `make` first", exe, strerror(errno));
        return st_test_summary();
    }
    snprintf(tmpdir, sizeof tmpdir, "/tmp/st_test_cli_XXXXXX");
    if (!mkdtemp(tmpdir)) {
        st_test_true(0, "mkdtemp: %s", strerror(errno));
        return st_test_summary();
    }
    check(exe, "unknown key", L_RAIL_MASS, "masss = 60.64 kg/m", NULL,
          L_RAIL_MASS, "unknown key 'masss'");
    check(exe, "bad unit", L_FASTENER_SPACING, "spacing = 30 MN/m", NULL,
          L_FASTENER_SPACING, "unit 'MN/m' is not a length");
    check(exe, "out of range", L_RAIL_MASS, "mass = -60.64 kg/m", NULL,
          L_RAIL_MASS, "out of range");
    check(exe, "fasteners outside slab", L_SLAB_FASTENERS, "fasteners = 10",
          NULL, L_SLAB_FASTENERS, "fasteners outside the slab");
    check(exe, "bad --set", -1, "", "fastener.spacing=0.63 MN/m", -1,
          "is not a length");
    check(exe, "--set geometry", -1, "", "slab.length=5 m", -1,
          "fasteners outside the slab");
    check_power_option(exe, "with --vs-set", "--vs-set",
                       "isolating_layer.k=900MPa/m",
                       "available with the stationary formulation only");
    check_power_option(exe, "with quasi-static receptance", "--set",
                       "solver.doppler=quasi-static",
                       "needs the moving-load Green's function");
    check_parametric_note(exe, "20", 1);
    check_parametric_note(exe, "10", 0);
    check_progress_both(exe);
    rmdir(tmpdir);
    return st_test_summary();
}
