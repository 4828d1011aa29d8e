/* tests/test_calib_files.c — the measured-data files of a calibration and
 * the updated case file: every class of bad input gives its status and a
 * "file:line:" message with the right line; through the executable, a bad
 * file gives no output file; -o writes a case that reads back with the
 * fitted values and keeps the comments. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "slabtrack.h"
#include "slabtrack_calib.h"
#include "st_test.h"

static const char good_sensors[] =
    "# test sensors\nname,x_m,y_m\nA,0.3,0.9\nB,2.8,0\n\nC,5.3,-0.9\n";

typedef struct {
    const char *text;
    int code;
    const char *where, *what;
} bad_text;

static void sensors_bad(const char *text, int code, const char *where,
                        const char *what)
{
    st_sensors *s = (st_sensors *)1;
    st_error err;
    int rc = st_sensors_parse(text, strlen(text), "sensors.csv", &s, &err);
    st_test_true(rc == code && !s && strncmp(err.msg, where, strlen(where)) == 0 &&
                 strstr(err.msg, what),
                 "sensors, %s: %s", what, rc ? err.msg : "accepted");
}

static void test_sensors(void)
{
    st_sensors *s = NULL;
    st_error err;
    int rc = st_sensors_parse(good_sensors, strlen(good_sensors), "s.csv", &s,
                              &err);
    st_test_true(rc == 0 && s && s->n == 3 && !strcmp(s->name[2], "C") &&
                 s->xy[4] == 5.3 && s->xy[5] == -0.9 && s->line[2] == 6,
                 "good sensors file: 3 sensors, C at (5.3, -0.9) line 6");
    st_case c;
    st_case_reference(&c);
    st_test_true(rc == 0 && st_sensors_check(s, &c, &err) == 0,
                 "good sensors on the reference slab");
    st_sensors_free(s);
    static const bad_text bad_sensors[] = {
        {"A,1,2\nB,2,3\n", ST_EPARSE, "sensors.csv:1:", "header"},
        {"name,x_m,y_m\nA,1,0\nA,2,0\n", ST_EPARSE, "sensors.csv:3:", "again"},
        {"name,x_m,y_m\nA,1,0\nB,nan,0\n", ST_EINVAL, "sensors.csv:3:", "not finite"},
        {"name,x_m,y_m\nA,1,0\nB,1.0.2,0\n", ST_EPARSE, "sensors.csv:3:", "not a number"},
        {"name,x_m,y_m\nA,1,0\nB,1\n", ST_EPARSE, "sensors.csv:3:", "expected 3"},
        {"name,x_m,y_m\nA b,1,0\nB,1,0\n", ST_EPARSE, "sensors.csv:2:", "letters"},
        {"name,x_m,y_m\nA,1,0\n", ST_EPARSE, "sensors.csv:2:", "at least 2"},
    };
    for (size_t i = 0; i < sizeof bad_sensors / sizeof *bad_sensors; i++)
        sensors_bad(bad_sensors[i].text, bad_sensors[i].code,
                    bad_sensors[i].where, bad_sensors[i].what);
    const char nul[] = "name,x_m,y_m\nA,1\0,0\nB,1,0\n";
    s = NULL;
    rc = st_sensors_parse(nul, sizeof nul - 1, "sensors.csv", &s, &err);
    st_test_true(rc == ST_EPARSE && !s && strstr(err.msg, "sensors.csv:2:"),
                 "a NUL byte inside a value: %s", rc ? err.msg : "accepted");
    /* outside the slab */
    const char *off = "name,x_m,y_m\nA,1,0\nB,2,0\nC,6.0,0\n";
    rc = st_sensors_parse(off, strlen(off), "sensors.csv", &s, &err);
    if (!rc)
        rc = st_sensors_check(s, &c, &err);
    st_test_true(rc == ST_EINVAL && strstr(err.msg, "sensors.csv:4: sensor 'C'") &&
                 strstr(err.msg, "outside the slab"),
                 "sensor outside the slab: %s", err.msg);
    st_sensors_free(s);
}

static st_sensors *sensors3(void)
{
    st_sensors *s = NULL;
    st_error err;
    st_sensors_parse(good_sensors, strlen(good_sensors), "s.csv", &s, &err);
    return s;
}

static void modes_bad(const char *text, int code, const char *where,
                      const char *what)
{
    st_sensors *s = sensors3();
    st_measured *m = (st_measured *)1;
    st_error err;
    int rc = st_measured_parse(text, strlen(text), "modes.csv", s, &m, &err);
    st_test_true(rc == code && !m && strncmp(err.msg, where, strlen(where)) == 0 &&
                 strstr(err.msg, what),
                 "modes, %s: %s", what, rc ? err.msg : "accepted");
    st_sensors_free(s);
}

static void test_modes(void)
{
    st_sensors *s = sensors3();
    st_measured *m = NULL;
    st_error err;
    const char *good = "# measured\nweight,C,freq_hz,A,B,damping_ratio\n"
                       "1,0.5,41.2,1,-0.2,0.02\n2,-1,57.4,0.3,0.1,0.03\n";
    int rc = st_measured_parse(good, strlen(good), "m.csv", s, &m, &err);
    st_test_true(rc == 0 && m && m->n_modes == 2 && m->freq_hz[1] == 57.4 &&
                 m->shape[0] == 1 && m->shape[2] == 0.5 && m->shape[5] == -1 &&
                 m->weight[1] == 2 && m->zeta[0] == 0.02 && m->line[1] == 4,
                 "good modes file, columns in any order, read back");
    st_measured_free(m);
    const char *sm = "mode,freq_hz,modal_mass_kg,label,damping_ratio,"
                     "eta_layer,A,B,C\n1,173.1,3533,roll,0.02,0.1,1,0,-1\n";
    rc = st_measured_parse(sm, strlen(sm), "m.csv", s, &m, &err);
    st_test_true(rc == 0 && m && m->n_modes == 1 && m->shape[2] == -1,
                 "slab-modes --at output reads as a modes file");
    st_measured_free(m);
    st_sensors_free(s);
    static const bad_text bad_modes[] = {
        {"freq_hz,A,B,Z\n1,1,1,1\n", ST_EPARSE, "modes.csv:1:", "unknown sensor 'Z'"},
        {"freq_hz,A,B,C\n10,1,1,1\n20,1,nan,1\n", ST_EINVAL, "modes.csv:3:", "not finite"},
        {"freq_hz,A,B,C\n10,1,1,1\n20,1,x,1\n", ST_EPARSE, "modes.csv:3:", "not a number"},
        {"freq_hz,A,B,C\n10,1,,1\n", ST_EPARSE, "modes.csv:2:", "not a number"},
        {"freq_hz,A,B,C\n0,1,1,1\n", ST_EINVAL, "modes.csv:2:", "> 0"},
        {"freq_hz,A,B,C\n10,0,0,0\n", ST_EINVAL, "modes.csv:2:", "zero"},
        {"freq_hz,A,B,C\n10,1,1\n", ST_EPARSE, "modes.csv:2:", "the header has 4"},
        {"freq_hz,A,B\n10,1,1\n", ST_EPARSE, "modes.csv:1:", "no column for sensor 'C'"},
        {"freq_hz,A,B,C,A\n10,1,1,1,1\n", ST_EPARSE, "modes.csv:1:", "again"},
        {"A,B,C\n1,1,1\n", ST_EPARSE, "modes.csv:1:", "no freq_hz"},
        {"freq_hz,A,B,C,damping_ratio\n10,1,1,1,1.5\n", ST_EINVAL, "modes.csv:2:", "damping ratio"},
        {"freq_hz,A,B,C,weight\n10,1,1,1,0\n", ST_EINVAL, "modes.csv:2:", "weight"},
        {"# nothing\nfreq_hz,A,B,C\n", ST_EPARSE, "modes.csv:2:", "no modes"},
    };
    for (size_t i = 0; i < sizeof bad_modes / sizeof *bad_modes; i++)
        modes_bad(bad_modes[i].text, bad_modes[i].code, bad_modes[i].where,
                  bad_modes[i].what);
    /* too few modes for the keys */
    s = sensors3();
    const char *one = "freq_hz,A,B,C\n150,1,1,1\n";
    rc = st_measured_parse(one, strlen(one), "modes.csv", s, &m, &err);
    st_case c;
    st_case_reference(&c);
    st_calib_key k[2];
    st_calib_key_parse("isolating_layer.k", &c, &k[0], &err);
    st_calib_key_parse("slab.slab_density", &c, &k[1], &err);
    st_calib_opts o;
    st_calib_opts_init(&o);
    st_calib_result *r = NULL;
    if (!rc)
        rc = st_calibrate(&c, s, m, k, 2, &o, &r, &err);
    st_test_true(rc == ST_EINVAL && !r && strstr(err.msg, "modes.csv:2:") &&
                 strstr(err.msg, "at least as many"),
                 "1 mode for 2 keys: %s", err.msg);
    st_measured_free(m);
    st_sensors_free(s);
}

static void test_keys(void)
{
    st_case c;
    st_case_reference(&c);
    st_calib_key k;
    st_error err;
    int rc = st_calib_key_parse("isolating_layer.k:300MPa/m:2000MPa/m", &c, &k,
                                &err);
    st_test_true(rc == 0 && k.lo == 3e8 && k.hi == 2e9, "bounds with units");
    rc = st_calib_key_parse("slab.slab_poisson_ratio", &c, &k, &err);
    st_test_true(rc == 0 && k.lo == 0.02 && k.hi < 0.5 && k.hi > 0.2,
                 "default bounds clipped to the key's range: %g..%g", k.lo, k.hi);
    st_test_true(st_calib_key_parse("slab.model", &c, &k, &err) == ST_EINVAL,
                 "non-numeric key refused: %s", err.msg);
    st_test_true(st_calib_key_parse("slab.nokey", &c, &k, &err) == ST_EINVAL,
                 "unknown key refused: %s", err.msg);
    st_test_true(st_calib_key_parse("isolating_layer.k:1000MPa/m:2000MPa/m", &c, &k,
                                    &err) == ST_EINVAL,
                 "start outside the bounds refused: %s", err.msg);
    st_test_true(st_calib_key_parse("isolating_layer.k:1:2:3", &c, &k, &err) ==
                     ST_EPARSE, "KEY:LO:HI:extra refused: %s", err.msg);
}

static void test_case_update(void)
{
    const char *text = "; my case\n[slab]   ; the unit\nslab_youngs_modulus = "
                       "42.5 GPa     ; concrete\n\n[rail]\nmass = 60 kg/m\n";
    st_calib_key k[3] = {{"slab.slab_youngs_modulus", 1, 1e12},
                         {"slab.slab_density", 1, 1e5},
                         {"isolating_layer.k", 1, 1e12}};
    double v[3] = {38.2512345678e9, 2401.5, 6.3e8};
    char *out = NULL;
    st_error err;
    int rc = st_case_text_update(text, strlen(text), k, v, 3, &out, &err);
    st_test_true(rc == 0 && out && strstr(out, "; my case\n") &&
                 strstr(out, "slab_youngs_modulus = 3.82512346e+10 Pa ; concrete") &&
                 strstr(out, "slab_density = 2401.5 kg/m^3 ; fitted") &&
                 strstr(out, "[isolating_layer]\nk = 6.3e+08 Pa/m") &&
                 strstr(out, "[rail]\nmass = 60 kg/m\n"),
                 "case update: replaced with comment kept, added in its "
                 "section, section appended:\n%s", out ? out : "");
    free(out);
}

/* --------------------------------------------------------- executable */

static char exe[512], dir[64];

static int run(const char *args, char *errbuf, size_t n)
{
    char cmd[4096], ef[128];
    snprintf(ef, sizeof ef, "%s/stderr.txt", dir);
    snprintf(cmd, sizeof cmd, "%s %s > %s/stdout.txt 2> %s", exe, args, dir, ef);
    int st = system(cmd);
    FILE *fp = fopen(ef, "r");
    size_t k = fp ? fread(errbuf, 1, n - 1, fp) : 0;
    errbuf[k] = '\0';
    if (fp)
        fclose(fp);
    return st;
}

static void write_text(const char *name, const char *text)
{
    char p[128];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    FILE *fp = fopen(p, "w");
    if (fp) {
        fputs(text, fp);
        fclose(fp);
    }
}

static int exists(const char *name)
{
    char p[128];
    struct stat st;
    snprintf(p, sizeof p, "%s/%s", dir, name);
    return stat(p, &st) == 0;
}

static void test_cli(void)
{
    const char *build = getenv("ST_TEST_BUILD");
    snprintf(exe, sizeof exe, "%s/slabtrack", build && *build ? build : "build");
    snprintf(dir, sizeof dir, "/tmp/slabtrack-calib-XXXXXX");
    if (!mkdtemp(dir)) {
        st_test_true(0, "temporary folder");
        return;
    }
    const char *cs = "cases/crts3_geotextile.ini";
    char args[2048], e[4096];
    write_text("s.csv", good_sensors);
    /* measured: the model itself at k = 700 MPa/m (an interface test) */
    snprintf(args, sizeof args, "slab-modes %s --set slab.basis_order=14 "
             "--set isolating_layer.k=700MPa/m --at %s/s.csv -o %s/m.csv",
             cs, dir, dir);
    int st = run(args, e, sizeof e);
    st_test_true(st == 0 && exists("m.csv"), "slab-modes --at writes the "
                 "measured file (%s)", e);
    snprintf(args, sizeof args, "calibrate %s --set slab.basis_order=14 "
             "--sensors %s/s.csv --modes %s/m.csv --fit isolating_layer.k "
             "-o %s/fit.ini", cs, dir, dir, dir);
    st = run(args, e, sizeof e);
    st_test_true(st == 0 && exists("fit.ini"), "calibrate -o fit.ini (%s)", e);
    st_test_true(!strstr(e, "calibrate: pass"), "stderr not a terminal, no "
                 "--progress: no progress line (stderr \"%s\")", e);
    /* --progress: lines on stderr, none in the report on stdout */
    strcat(args, " --progress");
    st = run(args, e, sizeof e);
    char out[128];
    snprintf(out, sizeof out, "%s/stdout.txt", dir);
    FILE *so = fopen(out, "r");
    char rep[16384] = "";
    size_t nr = so ? fread(rep, 1, sizeof rep - 1, so) : 0;
    rep[nr] = '\0';
    if (so)
        fclose(so);
    const char *ev = strstr(rep, "model evaluations");
    const char *b = ev;
    while (b && b > rep && (b[-1] == ' ' || (b[-1] >= '0' && b[-1] <= '9')))
        b--;
    int n_eval = b ? atoi(b) : -1;
    /* the first evaluation against the budget, the last against itself */
    char want[96], last[96];
    snprintf(want, sizeof want, "calibrate: pass 1, 1 of at most ");
    snprintf(last, sizeof last, ", %d of at most %d model evaluations (100 %%)",
             n_eval, n_eval);
    st_test_true(st == 0 && n_eval >= 10 && strstr(e, want) &&
                 strstr(e, last) && !strstr(rep, "calibrate: pass"),
                 "--progress: lines on stderr from \"%s\" to \"%s\" (the "
                 "report's %d evaluations), none on stdout", want, last + 2,
                 n_eval);
    char p[128];
    snprintf(p, sizeof p, "%s/fit.ini", dir);
    st_case c;
    st_error err;
    int rc = st_case_load(p, NULL, 0, &c, &err);
    st_test_rel(rc ? 0.0 : c.isolating_layer.k, 7e8, 1e-6,
                "fit.ini reads back, isolating_layer.k fitted to the 700 "
                "MPa/m of the model-made data");
    FILE *fp = fopen(p, "r");
    char buf[8192] = "";
    size_t k = fp ? fread(buf, 1, sizeof buf - 1, fp) : 0;
    buf[k] = '\0';
    if (fp)
        fclose(fp);
    st_test_true(strstr(buf, "; geotextile") && strstr(buf, "; P5600 slab"),
                 "fit.ini keeps the comments of the input");
    /* bad files: message with file:line, exit 1, no output */
    static const struct {
        const char *sensors, *modes, *fit, *where, *what;
    } bad[] = {
        {"name,x_m,y_m\nA,0.3,0.9\nB,2.8,0\nC,6.3,0\n", NULL, "isolating_layer.k",
         "s.csv:4:", "outside the slab"},
        {NULL, "freq_hz,A,B,Q\n150,1,1,1\n", "isolating_layer.k", "m.csv:1:",
         "unknown sensor"},
        {NULL, "freq_hz,A,B,C\n150,1,nan,1\n160,1,2,3\n", "isolating_layer.k",
         "m.csv:2:", "not finite"},
        {NULL, "freq_hz,A,B,C\n150,1,1,1\n",
         "isolating_layer.k,slab.slab_youngs_modulus", "m.csv:2:",
         "at least as many"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        write_text("bs.csv", bad[i].sensors ? bad[i].sensors : good_sensors);
        if (bad[i].modes)
            write_text("bm.csv", bad[i].modes);
        else
            write_text("bm.csv", "freq_hz,A,B,C\n150,1,1,1\n");
        snprintf(args, sizeof args, "calibrate %s --set slab.basis_order=14 "
                 "--sensors %s/bs.csv --modes %s/bm.csv --fit %s -o %s/bad.ini "
                 "--plot %s/bad.png", cs, dir, dir, bad[i].fit, dir, dir);
        st = run(args, e, sizeof e);
        char where[160];
        snprintf(where, sizeof where, "%s/b%s", dir, bad[i].where);
        st_test_true(st != 0 && strstr(e, where) && strstr(e, bad[i].what) &&
                     !exists("bad.ini") && !exists("bad.png"),
                     "calibrate, bad file (%s): exit %d, no output, %s",
                     bad[i].what, st, e);
    }
    snprintf(args, sizeof args, "calibrate %s --sensors %s/s.csv --modes "
             "%s/m.csv --fit slab.model -o %s/bad.ini", cs, dir, dir, dir);
    st = run(args, e, sizeof e);
    st_test_true(st != 0 && strstr(e, "--fit slab.model") && !exists("bad.ini"),
                 "calibrate --fit of a non-numeric key: %s", e);
    snprintf(args, sizeof args, "rm -rf %s", dir);
    if (system(args) != 0)
        st_test_note("could not remove %s", dir);
}

int main(void)
{
    test_sensors();
    test_modes();
    test_keys();
    test_case_update();
    test_cli();
    return st_test_summary();
}
