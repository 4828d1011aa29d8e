/* src/cli/cli.h — the command line of slabtrack: shared option parsing and
 * output handling of the subcommands. */
#ifndef ST_CLI_H
#define ST_CLI_H

#include <stdio.h>

#include "slabtrack.h"
#include "slabtrack_calib.h"
#include "../case/case_impl.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define CLI_MAX_SETS 64

/* Options every subcommand takes, plus the raw remainder. */
typedef struct {
    const char *cmd;
    const char *case_path;
    const char *sets[CLI_MAX_SETS + 6];
    size_t n_sets;
    const char *out;      /* -o FILE, "-" or NULL: stdout */
    const char *plot;     /* --plot FILE.png|.svg or NULL */
    int help;
    /* subcommand options, name/value pairs left for the command */
    int n_opt;
    const char *opt_name[32];
    const char *opt_val[32];
    char cmdline[2048];   /* the options as given, for the CSV header */
} cli_args;

/* A frequency grid from the case's [solver] section (after --fmin etc.). */
typedef struct {
    size_t n;
    double *f;
} cli_freqs;

int cli_parse(int argc, char **argv, int first, const char *const *cmd_opts,
              const char *const *cmd_flags, cli_args *a);
const char *cli_opt(const cli_args *a, const char *name);
int cli_opt_double(const cli_args *a, const char *name, double *v, int required);
int cli_load_case(const cli_args *a, st_case *c);
/* cli_load_case without the plate-basis warning (and its two Ritz
 * solves): for a process that prints nothing (an MPI rank but 0). */
int cli_load_case_unchecked(const cli_args *a, st_case *c);
/* The case file and the files it names, as inputs (cli_input_add). */
void cli_case_inputs(const char *path, const st_case *c);
/* cli_basis.c: a warning on stderr when the plate basis does not resolve
 * the modes up to slab.f_max (called by cli_load_case). */
void cli_warn_plate_basis(const st_case *c);
/* The same with order p's frequencies from the free–free set free_set(ctx)
 * returns, asked for after the p ∓ 2 solve (st_plate_basis_check_given). */
void cli_warn_plate_basis_given(const st_case *c,
                                const st_bed_modes *(*free_set)(void *ctx),
                                void *ctx);
int cli_freq_grid(const st_case *c, cli_freqs *g);
void cli_freqs_free(cli_freqs *g);
int cli_fail(const char *fmt, ...);

/* Every output file (cli_output.c): regular files written to a temporary
 * name and renamed on success, devices and FIFOs in place, symbolic links
 * followed, read-only targets and input files refused, temporaries removed
 * on SIGINT/SIGTERM/SIGHUP/SIGPIPE.  opt names the option in messages. */
#define CLI_PATH_MAX 4096
typedef struct {
    FILE *fp;
    const char *opt;
    char path[CLI_PATH_MAX];     /* the file written (links followed) */
    char tmp[CLI_PATH_MAX + 16]; /* its temporary name */
    int to_stdout, in_place, slot;
} cli_out;

int cli_out_open(cli_out *o, const char *path); /* -o */
int cli_out_open_as(cli_out *o, const char *opt, const char *path);
int cli_out_commit(cli_out *o);
void cli_out_abort(cli_out *o);
/* An input file of the command (outputs may not overwrite it). */
void cli_input_add(const char *path);
/* A temporary file or folder to remove if the process is interrupted;
 * returns its slot for cli_tmp_forget. */
int cli_tmp_register(const char *name);
void cli_tmp_forget(int slot);
void cli_csv_header(FILE *fp, const cli_args *a, const st_case *c);
/* cli_moving.c: the "# moving formulation:" header line of N and κ_max
 * as st_moving_choose(c, fmax) uses them, each "auto" or "set"
 * (parametric: 1 if the run computes the parametric lines). */
void cli_moving_choice(FILE *fp, const st_case *c, double fmax, int parametric);
/* Before a moving-formulation run on the grid f[0..nf-1]: 0 if its
 * st_moving_memory_estimate fits --max-memory SIZE (K, M, G, T: powers of 1000) or, without
 * it, the machine's RAM and ulimit -v; else 1 after the message with the
 * estimate and the key to change. */
int cli_moving_memory_check(const cli_args *a, const st_case *c,
                            const double *f, size_t nf, int parametric);
/* The same for `response` (st_response_compute's N and lattice). */
int cli_response_memory_check(const cli_args *a, const st_case *c,
                              const double *f, size_t nf, int parametric);

/* Run gnuplot with a script; the data files are the script's business.
 * The figure is written through cli_out (as -o). */
int cli_gnuplot(const char *plot_path, const char *script_body);
/* A user's text made safe inside a single-quoted gnuplot string with
 * enhanced text (static buffer). */
const char *cli_plot_text(const char *s);
/* ... for a script that has set termoption noenhanced (static buffer). */
const char *cli_plot_plain(const char *s);
/* A panel that says why it has nothing to draw (all its points undefined,
 * e.g. no track-bed power on a rigid bed), over the x range [x0, x1];
 * returns the length written. */
int cli_plot_message_panel(char *script, size_t size, double x0, double x1,
                           const char *message);

/* cli_keys.c: a case key named by --param, a value with its unit suffix,
 * an integer option (left unchanged when absent). */
int cli_find_key(const char *param, const st_case_key **key);
int cli_key_value(const cli_args *a, const char *opt, const st_case_key *key,
                  double *v);
int cli_int_opt(const cli_args *a, const char *name, int lo, int *v);
/* --threads P: 1 .. 4 per processor of the machine, and at most
 * cli_thread_cap (> 0: what the address-space limit allows, main.c). */
int cli_threads_opt(const cli_args *a, int *v);
extern int cli_thread_cap;

/* cli_measured.c: sensors.csv (checked against the case) and modes.csv
 * named by option opt; 0 or 1 after the message. */
int cli_load_sensors(const char *opt, const char *path, const st_case *c,
                     st_sensors **out);
int cli_load_measured(const char *opt, const char *path, const st_sensors *s,
                      st_measured **out);

/* cli_progress.c: the steps of a long command on stderr (a terminal, or
 * --progress).  init returns 1 when they are to be shown; step has the
 * shape of the library's progress callbacks (ctx: the cli_progress); end
 * finishes a line rewritten in place.  offset: steps the command showed
 * itself before a library call's own (step s of n is shown as offset + s
 * of offset + n).  In a log (not a terminal) a call with more than 50
 * steps prints a line per 2 % only. */
typedef struct {
    const char *cmd;
    int tty, shown;
    int offset;
    int last_bucket; /* the 2 % bucket last printed to a log, -1: none */
} cli_progress;
int cli_progress_init(cli_progress *p, const cli_args *a);
void cli_progress_step(int step, int n_steps, const char *what, void *ctx);
void cli_progress_end(cli_progress *p);

int cmd_receptance(int argc, char **argv);
int cmd_slab_modes(int argc, char **argv);
int cmd_force(int argc, char **argv);
int cmd_modes(int argc, char **argv);
int cmd_power(int argc, char **argv);
/* cmd_power.c: the # peaks line of a power PSD. */
void cli_power_peaks(FILE *fp, const char *what, const double *f,
                     const double *y, size_t n);
/* cmd_power_moving.c: `power --formulation moving` for the loaded case. */
int cmd_power_moving(const cli_args *a, const st_case *c,
                     const double (*user)[2], size_t n_user);
int cmd_sweep(int argc, char **argv);
int cmd_study(int argc, char **argv);
int cmd_coupling_map(int argc, char **argv);
int cmd_compare(int argc, char **argv);
int cmd_calibrate(int argc, char **argv);
int cmd_response(int argc, char **argv);

#endif
