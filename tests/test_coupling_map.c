/* tests/test_coupling_map.c — the coupling map (src/modal_coupling/
 * coupling_map.c, mac_track.c; docs/MODES.md "Coupling maps"):
 *  - MAC tracking on a 2-DOF system with a closed-form spectrum: through a
 *    resolved veering a branch stays continuous (MAC ~ 1 step to step)
 *    and exchanges its energy from one DOF to the other; through a
 *    near-crossing (coupling far narrower than the sweep step) the
 *    branches keep their identity and swap frequency order;
 *  - the intermodulation index and the band edges against hand values;
 *  - the re-supported isolating_layer.k sweep against the full rebuild
 *    (the case copied with k = value, plate solved again), identical;
 *  - 1 thread = 2 threads, bit for bit;
 *  - the band to avoid contains the vibration-damping mat (25 MPa/m) and
 *    not the geotextile (900 MPa/m), by the index;
 *  - error paths. */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "../src/modes/modes_impl.h"
#include "st_test.h"

/* ------------------------------------------------------- 2-DOF tracking */

/* M = diag(m1, m2), K = [p + kc, −kc; −kc, k2 + kc]: closed-form ω² and
 * M-weighted vectors, ascending, into w2[2], X[4] (columns). */
static void two_dof(double m1, double m2, double k2, double kc, double p,
                    double w2[2], double X[4])
{
    double a = (p + kc) / m1, d = (k2 + kc) / m2;
    double disc = sqrt(0.25 * (a - d) * (a - d) + kc * kc / (m1 * m2));
    w2[0] = 0.5 * (a + d) - disc;
    w2[1] = 0.5 * (a + d) + disc;
    for (int r = 0; r < 2; r++) {
        /* row 1: (p + kc − ω² m1) x1 = kc x2; pick the better-conditioned
         * row for the vector. */
        double r1 = p + kc - w2[r] * m1, r2 = k2 + kc - w2[r] * m2;
        if (fabs(r1) > fabs(r2)) {
            X[2 * r] = kc;
            X[2 * r + 1] = r1;
        } else {
            X[2 * r] = r2;
            X[2 * r + 1] = kc;
        }
        if (kc == 0.0) { /* uncoupled: unit vectors */
            int first = fabs(w2[r] - a) <= fabs(w2[r] - d);
            X[2 * r] = first;
            X[2 * r + 1] = !first;
        }
    }
}

/* Track a sweep of p over np values; branch[i][r] of mode r (ascending) at
 * value i, e1[i][r] its energy fraction in DOF 1, *mac_lo the smallest MAC
 * accepted. */
enum { NP = 61 };
static void track2(double kc, size_t branch[NP][2], double e1[NP][2],
                   double f2[NP][2], double *mac_lo, double *werr)
{
    const double m1 = 2.385, m2 = 1.17, k2 = 3.3e4;
    const double w[2] = {m1, m2};
    double pstar = m1 * (k2 + kc) / m2 - kc; /* uncoupled crossing */
    double prev[4], X[4], w2[2], mac[2];
    size_t bprev[2], nb = 0;
    long match[2];
    double scratch[64];
    *mac_lo = 1.0;
    *werr = 0.0;
    for (int i = 0; i < NP; i++) {
        double p = pstar * pow(10.0, -0.5 + (double)i / (NP - 1)) * 1.0007;
        two_dof(m1, m2, k2, kc, p, w2, X);
        /* the eigenpairs against the characteristic polynomial */
        for (int r = 0; r < 2; r++) {
            double det = (p + kc - w2[r] * m1) * (k2 + kc - w2[r] * m2) -
                         kc * kc;
            *werr = fmax(*werr, fabs(det) / ((p + kc) * (k2 + kc)));
            double n2 = m1 * X[2 * r] * X[2 * r] + m2 * X[2 * r + 1] * X[2 * r + 1];
            e1[i][r] = m1 * X[2 * r] * X[2 * r] / n2;
            f2[i][r] = w2[r];
        }
        if (i == 0) {
            branch[0][0] = nb++;
            branch[0][1] = nb++;
        } else {
            st_mac_match(2, w, prev, 2, X, 2, ST_CMAP_MAC_MIN, match, mac,
                         scratch);
            for (int r = 0; r < 2; r++) {
                branch[i][r] = match[r] >= 0 ? bprev[match[r]] : nb++;
                if (match[r] >= 0)
                    *mac_lo = fmin(*mac_lo, mac[r]);
            }
        }
        memcpy(prev, X, sizeof prev);
        bprev[0] = branch[i][0];
        bprev[1] = branch[i][1];
    }
}

static void test_two_dof(void)
{
    size_t br[NP][2];
    double e1[NP][2], f2[NP][2], mac_lo, werr;
    st_test_true(st_mac_match_scratch(2, 2) <= 64 * sizeof(double), "MAC scratch for 2 × 2 "
                 "(%zu bytes) fits the test's buffer", st_mac_match_scratch(2, 2));

    /* Resolved veering: kc = 0.08 k2, 61 values over a decade. */
    track2(0.08 * 3.3e4, br, e1, f2, &mac_lo, &werr);
    st_test_le(werr, 1e-12, "2-DOF closed form: |det(K − ω² M)| / scale");
    int same = 1;
    for (int i = 0; i < NP; i++)
        same &= br[i][0] == br[0][0] && br[i][1] == br[0][1];
    st_test_true(same, "veering (kc = 0.08 k2): MAC keeps both branches, the "
                 "lower stays the lower (no new branch, no swap)");
    st_test_le(1.0 - mac_lo, 0.1, "veering: 1 − smallest step-to-step MAC "
               "(%.4f) along the branches", mac_lo);
    st_test_true(e1[0][0] > 0.9 && e1[NP - 1][0] < 0.1,
                 "veering: the lower branch hands its energy from DOF 1 "
                 "(%.3f) to DOF 2 (%.3f)", e1[0][0], e1[NP - 1][0]);

    /* Near-crossing: kc = 1e-7 k2, the veering is far narrower than a
     * step: the branches cross, by MAC. */
    track2(1e-7 * 3.3e4, br, e1, f2, &mac_lo, &werr);
    size_t b1 = br[0][0]; /* DOF-1 mode, lower at the start */
    int ident = 1, swapped = br[NP - 1][1] == b1 && br[NP - 1][0] != b1;
    for (int i = 0; i < NP; i++) {
        int r = br[i][0] == b1 ? 0 : 1;
        ident &= br[i][r] == b1 && e1[i][r] > 0.99;
    }
    st_test_true(e1[0][0] > 0.99, "near-crossing: the lower mode at the "
                 "start is DOF 1 (e1 = %.6f)", e1[0][0]);
    st_test_true(ident, "near-crossing: the DOF-1 branch is DOF 1 (e1 > 0.99) "
                 "at every value");
    st_test_true(swapped, "near-crossing: the DOF-1 branch is the *upper* mode "
                 "at the end (identity by MAC, not by frequency order)");
    st_test_le(1.0 - mac_lo, 1e-6, "near-crossing: 1 − smallest accepted MAC");
}

/* ------------------------------------------------ index and band edges */

static void test_index(void)
{
    double ew[4] = {0.3, 0.0, 0.2, 0.5}, er[4] = {0.06, 0.07, 0.05, 0.4};
    double eb[4] = {0.64, 0.93, 0.75, 0.1};
    char lab[4][40] = {"P2-inphase", "bed-bounce", "P2-antiphase", "P1"};
    st_modes s = {0};
    s.n_modes = 4;
    s.e_wheel = ew;
    s.e_rail = er;
    s.e_bed = eb;
    s.label = lab;
    size_t arg;
    double ix = st_intermod_index(&s, &arg);
    st_test_rel(ix, 4 * 0.36 * 0.64, 1e-15, "index = 4 (0.30 + 0.06) 0.64 "
                "(max over the two P2 modes; bed-bounce and P1 not counted)");
    st_test_true(arg == 0, "index: given by mode 1 (%zu)", arg + 1);
    double ew1[1] = {0.93}, er1[1] = {0.07}, eb1[1] = {0.0};
    char lab1[1][40] = {"P2"};
    st_modes s1 = {0};
    s1.n_modes = 1;
    s1.e_wheel = ew1;
    s1.e_rail = er1;
    s1.e_bed = eb1;
    s1.label = lab1;
    st_test_abs(st_intermod_index(&s1, NULL), 0.0, 0.0,
                "index of an unsplit P2 (e_bed = 0)");
    eb1[0] = 0.5;
    er1[0] = 0.0;
    ew1[0] = 0.5;
    st_test_rel(st_intermod_index(&s1, NULL), 1.0, 1e-15,
                "index of an equal share (0.5 / 0.5)");
    s.n_modes = 2;
    memcpy(lab[0], "bed-bounce", 11);
    st_test_abs(st_intermod_index(&s, &arg), 0.0, 0.0, "index without a P2 "
                "mode");
    st_test_true(arg == 2, "no P2 mode: arg = n_modes");

    const double v[6] = {1, 2, 3, 4, 5, 6};
    const double y[6] = {0.2, 0.6, 0.8, 0.4, 0.7, 0.9};
    double band[3][2];
    int open[3][2];
    size_t nb = st_cmap_bands(6, v, y, 0.5, 0, band, open);
    st_test_true(nb == 2, "bands of a hand series: %zu (2)", nb);
    st_test_rel(band[0][0], 1.75, 1e-15, "band 1 lower edge 1 + 0.3/0.4");
    st_test_rel(band[0][1], 3.75, 1e-15, "band 1 upper edge 3 + 0.3/0.4");
    st_test_rel(band[1][0], 4.0 + 1.0 / 3.0, 1e-15, "band 2 lower edge 4 + 0.1/0.3");
    st_test_true(!open[0][0] && !open[0][1] && !open[1][0] && open[1][1] &&
                 band[1][1] == 6.0, "band 2 open at the sweep end (6)");
    const double vl[2] = {10, 100}, yl[2] = {0.2, 0.8};
    nb = st_cmap_bands(2, vl, yl, 0.5, 1, band, open);
    st_test_rel(band[0][0], pow(10.0, 1.5), 1e-14, "log-spaced edge: "
                "10^1.5 (midway in log)");
    st_test_true(nb == 1 && open[0][1], "log band open at the end");
}

/* ---------------------------------------------------------- model sweeps */

static int load(const char *name, st_case *c)
{
    char path[256];
    st_error e;
    snprintf(path, sizeof path, "cases/%s.ini", name);
    if (st_case_load(path, NULL, 0, c, &e) != ST_OK) {
        st_test_true(0, "load %s: %s", path, e.msg);
        return 1;
    }
    return 0;
}

/* The progress calls of a map: their count, whether "done" rose by at
 * least one each call, the last, and whether every call came from the
 * calling thread. */
typedef struct {
    pthread_t caller;
    int calls, last, ascending, same_thread;
} progress_log;

static void log_progress(int done, int n_values, const char *what, void *ctx)
{
    progress_log *l = ctx;
    (void)what;
    l->ascending = l->ascending && done > l->last && done <= n_values;
    l->same_thread = l->same_thread && pthread_equal(pthread_self(), l->caller);
    l->last = done;
    l->calls++;
}

static st_cmap *sweep_logged(const st_case *c, const double *v, size_t n,
                             int rebuild, int threads, int units,
                             progress_log *log)
{
    st_cmap_opts o;
    st_cmap_opts_init(&o);
    if (log) {
        *log = (progress_log){pthread_self(), 0, 0, 1, 1};
        o.progress = log_progress;
        o.progress_ctx = log;
    }
    o.key = "isolating_layer.k";
    o.values = v;
    o.n_values = n;
    o.log_spacing = 1;
    o.full_rebuild = rebuild;
    o.n_threads = threads;
    o.n_units = units;
    st_cmap *m = NULL;
    st_error e;
    if (st_cmap_solve(c, &o, &m, &e) != ST_OK)
        st_test_true(0, "coupling map of %s: %s", c->name, e.msg);
    return m;
}

static st_cmap *sweep(const st_case *c, const double *v, size_t n, int rebuild,
                      int threads, int units)
{
    return sweep_logged(c, v, n, rebuild, threads, units, NULL);
}

static void test_rebuild(void)
{
    st_case c;
    if (load("crts3_damping", &c))
        return;
    const double v[3] = {25e6, 1.3e8, 9e8};
    st_cmap *fast = sweep(&c, v, 3, 0, 1, 0), *full = sweep(&c, v, 3, 1, 1, 0);
    if (!fast || !full) {
        st_cmap_free(fast);
        st_cmap_free(full);
        return;
    }
    st_test_true(fast->resupported && !full->resupported, "paths: re-supported "
                 "(%d) and rebuilt (%d)", fast->resupported, full->resupported);
    st_test_true(fast->n_points == full->n_points, "same mode count (%zu, %zu)",
                 fast->n_points, full->n_points);
    double df = 0, de = 0, di = 0;
    int lab = 1;
    for (size_t i = 0; i < fast->n_points && i < full->n_points; i++) {
        const st_cmap_point *a = &fast->pt[i], *b = &full->pt[i];
        df = fmax(df, fabs(a->freq_hz - b->freq_hz) / b->freq_hz);
        de = fmax(de, fabs(a->e_wheel - b->e_wheel));
        de = fmax(de, fabs(a->e_rail - b->e_rail));
        de = fmax(de, fabs(a->e_bed - b->e_bed));
        lab &= strcmp(a->label, b->label) == 0 && a->branch == b->branch;
    }
    for (size_t i = 0; i < 3; i++)
        di = fmax(di, fabs(fast->index[i] - full->index[i]));
    st_test_le(df, 1e-9, "re-supported vs rebuilt (--set k): max rel. "
               "frequency difference, 3 values, %zu modes", fast->n_points);
    st_test_le(de, 1e-9, "re-supported vs rebuilt: max energy-fraction "
               "difference");
    st_test_le(di, 1e-9, "re-supported vs rebuilt: index difference");
    st_test_true(lab, "re-supported vs rebuilt: same labels and branches");
    st_cmap_free(fast);
    st_cmap_free(full);
}

static void test_threads(void)
{
    st_case c;
    if (load("crts3_cushion", &c))
        return;
    enum { N = 20 }; /* more than one block of ST_CMAP_CHUNK */
    double v[N];
    for (int i = 0; i < N; i++)
        v[i] = 15e6 * pow(40.0, (double)i / (N - 1));
    progress_log pl;
    st_cmap *a = sweep(&c, v, N, 0, 1, 3),
            *b = sweep_logged(&c, v, N, 0, 2, 3, &pl);
    /* per value, not per block of 16: more calls than the two blocks */
    st_test_true(pl.calls > 2 && pl.ascending && pl.last == N &&
                     pl.same_thread,
                 "progress, 2 threads: %d calls for %d values (blocks of "
                 "%d), ascending %d, last %d, all from the calling thread %d",
                 pl.calls, N, ST_CMAP_CHUNK, pl.ascending, pl.last,
                 pl.same_thread);
    if (!a || !b) {
        st_cmap_free(a);
        st_cmap_free(b);
        return;
    }
    int same = a->n_points == b->n_points && a->n_branches == b->n_branches;
    size_t bad = 0;
    for (size_t i = 0; same && i < a->n_points; i++) {
        const st_cmap_point *p = &a->pt[i], *q = &b->pt[i];
        int eq = p->freq_hz == q->freq_hz && p->e_wheel == q->e_wheel &&
                 p->e_rail == q->e_rail && p->e_bed == q->e_bed &&
                 p->branch == q->branch && strcmp(p->label, q->label) == 0 &&
                 (p->mac == q->mac || (isnan(p->mac) && isnan(q->mac)));
        bad += !eq;
    }
    for (size_t i = 0; same && i < N; i++)
        bad += a->index[i] != b->index[i];
    st_test_true(same && bad == 0, "1 thread = 2 threads bit for bit: %zu "
                 "points, %zu branches, %zu differences", a->n_points,
                 a->n_branches, bad);
    st_cmap_free(a);
    st_cmap_free(b);
}

static void test_band(void)
{
    st_case c;
    if (load("crts3_geotextile", &c))
        return;
    enum { N = 25 };
    double v[N];
    for (int i = 0; i < N; i++)
        v[i] = 10e6 * pow(100.0, (double)i / (N - 1)) * 1.013;
    st_cmap *m = sweep(&c, v, N, 0, 2, 0);
    if (!m)
        return;
    int in25 = 0, in900 = 0;
    for (size_t b = 0; b < m->n_bands; b++) {
        st_test_note("band to avoid (I > %.2f): %.4g .. %.4g MPa/m",
                     ST_CMAP_THRESHOLD, m->band[b][0] / 1e6,
                     m->band[b][1] / 1e6);
        in25 |= m->band[b][0] <= 25e6 && 25e6 <= m->band[b][1];
        in900 |= m->band[b][0] <= 900e6 && 900e6 <= m->band[b][1];
    }
    st_test_true(in25, "the vibration-damping mat (25 MPa/m) lies in the band "
                 "to avoid");
    st_test_true(!in900, "the geotextile (900 MPa/m) lies outside it");
    st_test_note("index at %.4g MPa/m %.3f, at %.4g MPa/m %.3f",
                 v[4] / 1e6, m->index[4], v[N - 2] / 1e6, m->index[N - 2]);
    st_cmap_free(m);
}

static void test_errors(void)
{
    st_case c;
    st_error e;
    st_cmap *m = NULL;
    const double v[2] = {3, 4};
    st_cmap_opts o;
    if (load("rigid_support", &c))
        return;
    st_cmap_opts_init(&o);
    o.key = "isolating_layer.k";
    o.values = v;
    o.n_values = 2;
    st_test_true(st_cmap_solve(&c, &o, &m, &e) == ST_EINVAL && !m,
                 "rigid bed swept in isolating_layer.k: ST_EINVAL (%s)", e.msg);
    o.key = "isolating_layer.nonsense";
    st_test_true(st_cmap_solve(&c, &o, &m, &e) == ST_EINVAL && !m,
                 "unknown key: ST_EINVAL (%s)", e.msg);
    if (load("crts3_damping", &c))
        return;
    o.key = "solver.n_units";
    st_test_true(st_cmap_solve(&c, &o, &m, &e) == ST_EINVAL && !m,
                 "a key that changes the layout: ST_EINVAL (%s)", e.msg);
    const double neg[1] = {-1.0};
    o.key = "isolating_layer.k";
    o.values = neg;
    o.n_values = 1;
    st_test_true(st_cmap_solve(&c, &o, &m, &e) == ST_EINVAL && !m,
                 "negative k_g: ST_EINVAL (%s)", e.msg);
}

int main(void)
{
    gsl_set_error_handler_off();
    test_two_dof();
    test_index();
    test_rebuild();
    test_threads();
    test_band();
    test_errors();
    return st_test_summary();
}
