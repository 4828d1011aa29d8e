/* src/cli/cli_output.c — every file slabtrack writes (CSV, time history,
 * figures) goes through cli_out, which does what coreutils do:
 *
 * - a regular file is written under a temporary name in its folder and
 *   renamed over the target only when complete, so an error or an
 *   interrupt leaves the earlier file intact and no partial output; the
 *   new file gets the old file's mode, or 0666 & ~umask when it is new;
 * - a device or a FIFO (/dev/null, /dev/stdout, a pipe) is written in
 *   place: renaming over it would replace the node with a regular file;
 * - a symbolic link is followed to the file it names (the link stays);
 * - a read-only target is refused, and so is a target that is one of the
 *   command's input files (-o case.ini would replace the case);
 * - SIGINT, SIGTERM, SIGHUP and SIGPIPE remove the temporary files before
 *   the process dies, and a file-size limit (SIGXFSZ) is a write error. */
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cli.h"

/* ---------------------------------------------------------- temporaries */

/* Temporary files and folders alive now, removed by the signal handler
 * (unlink, then rmdir: both are async-signal-safe and each fails
 * harmlessly on the other kind). */
#define CLI_MAX_TMP 8
static char tmp_name[CLI_MAX_TMP][CLI_PATH_MAX + 16];
static volatile sig_atomic_t tmp_live[CLI_MAX_TMP];

static void on_fatal_signal(int sig)
{
    for (int i = CLI_MAX_TMP - 1; i >= 0; i--)
        if (tmp_live[i]) {
            unlink(tmp_name[i]);
            rmdir(tmp_name[i]);
        }
    signal(sig, SIG_DFL);
    raise(sig);
}

static void install_handlers(void)
{
    static int done;
    if (done)
        return;
    done = 1;
    /* SIGPIPE too: a reader that goes away (a FIFO's, a pipe's) still
     * kills the process as usual, but not before its temporaries go */
    static const int sigs[] = {SIGINT, SIGTERM, SIGHUP, SIGPIPE};
    for (size_t i = 0; i < sizeof sigs / sizeof sigs[0]; i++) {
        struct sigaction sa, old;
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = on_fatal_signal;
        sigemptyset(&sa.sa_mask);
        /* a signal ignored by the parent (nohup) stays ignored */
        if (sigaction(sigs[i], NULL, &old) == 0 && old.sa_handler == SIG_IGN)
            continue;
        sigaction(sigs[i], &sa, NULL);
    }
    signal(SIGXFSZ, SIG_IGN); /* write() then fails with EFBIG */
}

int cli_tmp_register(const char *name)
{
    install_handlers();
    for (int i = 0; i < CLI_MAX_TMP; i++)
        if (!tmp_live[i]) {
            snprintf(tmp_name[i], sizeof tmp_name[i], "%s", name);
            tmp_live[i] = 1;
            return i;
        }
    return -1;
}

void cli_tmp_forget(int slot)
{
    if (slot >= 0 && slot < CLI_MAX_TMP)
        tmp_live[slot] = 0;
}

/* ---------------------------------------------------------- input files */

#define CLI_MAX_INPUTS 16
static struct {
    dev_t dev;
    ino_t ino;
    char name[CLI_PATH_MAX];
} inputs[CLI_MAX_INPUTS];
static int n_inputs;

void cli_input_add(const char *path)
{
    struct stat st;
    if (!path || !*path || n_inputs >= CLI_MAX_INPUTS || stat(path, &st) != 0)
        return;
    inputs[n_inputs].dev = st.st_dev;
    inputs[n_inputs].ino = st.st_ino;
    snprintf(inputs[n_inputs].name, sizeof inputs[n_inputs].name, "%s", path);
    n_inputs++;
}

static const char *input_named(const struct stat *st)
{
    for (int i = 0; i < n_inputs; i++)
        if (inputs[i].dev == st->st_dev && inputs[i].ino == st->st_ino)
            return inputs[i].name;
    return NULL;
}

/* ---------------------------------------------------------------- -o */

/* The file a path names once its symbolic links are followed (the path
 * itself when it is no link, or names nothing yet). */
static int follow_links(const char *path, char *out, size_t n)
{
    char cur[CLI_PATH_MAX], link[CLI_PATH_MAX];
    if (snprintf(cur, sizeof cur, "%s", path) >= (int)sizeof cur)
        return ENAMETOOLONG;
    for (int hop = 0; hop < 40; hop++) {
        ssize_t len = readlink(cur, link, sizeof link - 1);
        if (len < 0) {
            if (errno != EINVAL && errno != ENOENT && errno != ENOTDIR)
                return errno;
            if (snprintf(out, n, "%s", cur) >= (int)n)
                return ENAMETOOLONG;
            return 0;
        }
        link[len] = '\0';
        char next[CLI_PATH_MAX];
        const char *slash = strrchr(cur, '/');
        int w;
        if (link[0] == '/' || !slash)
            w = snprintf(next, sizeof next, "%s", link);
        else
            w = snprintf(next, sizeof next, "%.*s/%s", (int)(slash - cur),
                         cur, link);
        if (w >= (int)sizeof next)
            return ENAMETOOLONG;
        memcpy(cur, next, sizeof cur);
    }
    return ELOOP;
}

static mode_t new_file_mode(void)
{
    mode_t mask = umask(0);
    umask(mask);
    return 0666 & ~mask;
}

int cli_out_open_as(cli_out *o, const char *opt, const char *path)
{
    memset(o, 0, sizeof *o);
    o->slot = -1;
    o->opt = opt;
    if (!path || strcmp(path, "-") == 0) {
        o->fp = stdout;
        o->to_stdout = 1;
        return 0;
    }
    int e = follow_links(path, o->path, sizeof o->path);
    if (e)
        return cli_fail("%s %s: %s", opt, path, strerror(e));
    struct stat st;
    int exists = stat(o->path, &st) == 0;
    if (exists) {
        const char *in = input_named(&st);
        if (in)
            return cli_fail("%s %s: this is the input file %s: refusing to "
                            "overwrite it", opt, path, in);
        if (S_ISDIR(st.st_mode))
            return cli_fail("%s %s: is a folder", opt, path);
        if (!S_ISREG(st.st_mode)) {
            /* device, FIFO, socket: write where it is */
            int fd = open(o->path, O_WRONLY | O_NOCTTY);
            if (fd < 0)
                return cli_fail("%s %s: cannot write: %s", opt, path,
                                strerror(errno));
            o->fp = fdopen(fd, "w");
            if (!o->fp) {
                close(fd);
                return cli_fail("%s %s: cannot write: %s", opt, path,
                                strerror(errno));
            }
            o->in_place = 1;
            return 0;
        }
        /* root may write anything: a file without write permission is
         * still one its owner meant to keep */
        if (access(o->path, W_OK) != 0 || (st.st_mode & 0222) == 0)
            return cli_fail("%s %s: the file is read-only (not replaced)", opt,
                            path);
    }
    if (snprintf(o->tmp, sizeof o->tmp, "%s.tmpXXXXXX", o->path) >=
        (int)sizeof o->tmp)
        return cli_fail("%s %s: %s", opt, path, strerror(ENAMETOOLONG));
    int fd = mkstemp(o->tmp);
    if (fd < 0)
        return cli_fail("%s %s: cannot create the file: %s", opt, path,
                        strerror(errno));
    o->slot = cli_tmp_register(o->tmp);
    if (fchmod(fd, exists ? st.st_mode & 07777 : new_file_mode()) != 0 ||
        !(o->fp = fdopen(fd, "w"))) {
        e = errno;
        close(fd);
        unlink(o->tmp);
        cli_tmp_forget(o->slot);
        return cli_fail("%s %s: cannot write: %s", opt, path, strerror(e));
    }
    if (exists && geteuid() == 0 && fchown(fd, st.st_uid, st.st_gid) != 0) {
        /* keep going: the file is written, with root's ownership */
    }
    return 0;
}

int cli_out_open(cli_out *o, const char *path)
{
    return cli_out_open_as(o, "-o", path);
}

int cli_out_commit(cli_out *o)
{
    if (o->to_stdout) {
        if (fflush(stdout) != 0 || ferror(stdout))
            return cli_fail("stdout: write error: %s", strerror(errno ? errno : EIO));
        return 0;
    }
    int e = 0;
    errno = 0;
    if (fflush(o->fp) != 0 || ferror(o->fp))
        e = errno ? errno : EIO;
    if (fclose(o->fp) != 0 && !e)
        e = errno ? errno : EIO;
    o->fp = NULL;
    if (o->in_place)
        return e ? cli_fail("%s %s: write error: %s", o->opt, o->path,
                            strerror(e))
                 : 0;
    if (!e && rename(o->tmp, o->path) != 0)
        e = errno;
    if (e)
        unlink(o->tmp);
    cli_tmp_forget(o->slot);
    return e ? cli_fail("%s %s: write error: %s (any earlier file of that "
                        "name is left as it was)", o->opt, o->path,
                        strerror(e))
             : 0;
}

void cli_out_abort(cli_out *o)
{
    if (o->to_stdout || !o->fp)
        return;
    fclose(o->fp);
    o->fp = NULL;
    if (!o->in_place) {
        unlink(o->tmp);
        cli_tmp_forget(o->slot);
    }
}

void cli_csv_header(FILE *fp, const cli_args *a, const st_case *c)
{
    fprintf(fp, "# slabtrack %s %s\n", ST_VERSION, a->cmd);
    fprintf(fp, "# case: %s (%s)\n", c->name, c->path);
    fprintf(fp, "# options:%s\n", a->cmdline);
}

/* ------------------------------------------------------------- figures */

/* The text goes between single quotes in a gnuplot script, where only
 * '' is special (it stands for one quote): doubling every quote keeps the
 * text a string, whatever it holds (a quote followed by .system('...').
 * would otherwise run a shell command).  A line break would end the
 * command: control characters become '?'.  With enhanced text gnuplot also
 * reads '_' '^' '{' '}' '@' '&' '~' as markup, escaped by a backslash. */
static const char *plot_string(const char *s, int enhanced, char *buf,
                               size_t size)
{
    size_t n = 0;
    for (; *s && n + 3 < size; s++) {
        unsigned char ch = (unsigned char)*s;
        if (ch < 0x20 || ch == 0x7f) {
            buf[n++] = '?';
            continue;
        }
        if (enhanced && strchr("_^{}@&~", ch))
            buf[n++] = '\\';
        else if (ch == '\'')
            buf[n++] = '\'';
        buf[n++] = (char)ch;
    }
    buf[n] = '\0';
    return buf;
}

const char *cli_plot_text(const char *s)
{
    static char buf[256];
    return plot_string(s, 1, buf, sizeof buf);
}

const char *cli_plot_plain(const char *s)
{
    static char buf[256];
    return plot_string(s, 0, buf, sizeof buf);
}

int cli_plot_message_panel(char *script, size_t size, double x0, double x1,
                           const char *message)
{
    /* a constant above the y range: gnuplot refuses a plot whose points
     * are all undefined, and draws nothing of a function out of range */
    return snprintf(script, size,
                    "set label 99 '%s' at graph 0.5, graph 0.5 center\n"
                    "set xrange [%.9g:%.9g]\nset yrange [0:1]\n"
                    "set format y ''\nplot 2 notitle\n"
                    "unset label 99\nset autoscale y\nset format y '%%g'\n",
                    cli_plot_text(message), x0, x1);
}

/* gnuplot's exit status 127 is the shell's "not found"; otherwise its first
 * message that names a line of the script says what went wrong. */
static int gnuplot_failed(const char *plot_path, const char *log, int status)
{
    if (WIFEXITED(status) && WEXITSTATUS(status) == 127)
        return cli_fail("--plot %s: gnuplot is not installed (`make deps` "
                        "installs it)", plot_path);
    char line[256], msg[256] = "";
    FILE *f = fopen(log, "r");
    while (f && fgets(line, sizeof line, f)) {
        char *p = line + strspn(line, " ");
        p[strcspn(p, "\n")] = '\0';
        if (strncmp(p, "line ", 5) == 0 || (!msg[0] && *p && *p != '^'))
            snprintf(msg, sizeof msg, "%s", p);
        if (strncmp(p, "line ", 5) == 0)
            break;
    }
    if (f)
        fclose(f);
    return cli_fail("--plot %s: gnuplot failed: %s", plot_path,
                    msg[0] ? msg : "no message");
}

/* Copy a finished file into an open output. */
static int copy_into(const char *from, cli_out *o)
{
    FILE *in = fopen(from, "rb");
    if (!in)
        return -1;
    char buf[65536];
    size_t got;
    int bad = 0;
    while ((got = fread(buf, 1, sizeof buf, in)) > 0)
        if (fwrite(buf, 1, got, o->fp) != got) {
            bad = 1;
            break;
        }
    bad |= ferror(in);
    fclose(in);
    return bad ? -1 : 0;
}

int cli_gnuplot(const char *plot_path, const char *script_body)
{
    const char *dot = strrchr(plot_path, '.');
    int svg = dot && strcmp(dot, ".svg") == 0;
    cli_out o;
    if (cli_out_open_as(&o, "--plot", plot_path))
        return 1;
    /* gnuplot writes into a private folder under a name of our own, so no
     * user text ever reaches its `set output` */
    char dir[] = "/tmp/slabtrack-figure-XXXXXX", fig[64];
    if (!mkdtemp(dir)) {
        cli_out_abort(&o);
        return cli_fail("--plot %s: cannot create a temporary folder: %s",
                        plot_path, strerror(errno));
    }
    int sd = cli_tmp_register(dir);
    char log[64], cmd[128];
    snprintf(fig, sizeof fig, "%s/figure.%s", dir, svg ? "svg" : "png");
    snprintf(log, sizeof log, "%s/gnuplot.log", dir);
    int sf = cli_tmp_register(fig), sl = cli_tmp_register(log);
    /* gnuplot's messages go to a log of our own, never to our stdout (it
     * may be the CSV of `-o -`); the first one is quoted when it fails */
    snprintf(cmd, sizeof cmd, "gnuplot >'%s' 2>&1", log);
    int rc = 0;
    /* a gnuplot that exits early (not installed: the shell's 127) closes
     * the pipe under our writes; SIGPIPE would end the program there (the
     * handler removes the temporaries, but no message).  Ignored while the
     * pipe is open, the writes fail with EPIPE and pclose's status says
     * what happened. */
    struct sigaction ign = {0}, old;
    ign.sa_handler = SIG_IGN;
    sigemptyset(&ign.sa_mask);
    sigaction(SIGPIPE, &ign, &old);
    FILE *gp = popen(cmd, "w");
    if (!gp) {
        rc = cli_fail("--plot %s: cannot run gnuplot", plot_path);
    } else {
        if (svg)
            fprintf(gp, "set terminal svg size 1000,700 dynamic font 'Helvetica,13'\n");
        else
            fprintf(gp, "set terminal pngcairo size 1200,800 font 'Helvetica,12'\n");
        /* x axes end at the data (autoscale would round a log axis up to
         * the next decade: 10 kHz for data to 2 kHz); a script's own
         * xrange still rules */
        fprintf(gp, "set output '%s'\nset autoscale xfix\n%s\nunset output\n",
                fig, script_body);
        int st = pclose(gp);
        if (st != 0)
            rc = gnuplot_failed(plot_path, log, st);
    }
    sigaction(SIGPIPE, &old, NULL);
    if (rc == 0 && copy_into(fig, &o) != 0)
        rc = cli_fail("--plot %s: cannot copy the figure from %s", plot_path,
                      fig);
    unlink(fig);
    cli_tmp_forget(sf);
    unlink(log);
    cli_tmp_forget(sl);
    rmdir(dir);
    cli_tmp_forget(sd);
    if (rc) {
        cli_out_abort(&o);
        return rc;
    }
    return cli_out_commit(&o);
}
