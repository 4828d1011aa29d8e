/* tests/test_rail_memo.c — the rail memo (st_rail_memo, receptance_eval.c):
 * the point shape functions kept by frequency from track to track.  A
 * track that takes them from a memo filled by another track (another
 * isolating layer) gives the receptances of a track without one, bit for
 * bit; a memo filled on another rail is emptied, not used (the result is
 * again the memo-less one, and not the other rail's); frequencies outside
 * the memo's grid are computed as without one.  A workspace that keeps
 * the located points of a position sweep from frequency to frequency
 * (st_rec_prepare_points) gives a fresh workspace's receptances bit for
 * bit, also after another track or other points.  The receptances
 * themselves are checked against closed forms in test_receptance. */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "slabtrack.h"
#include "st_test.h"
#include "../src/track/track_impl.h"

#define PATH "cases/crts3_geotextile.ini"
#define NF 5
#define NP 4

static const double freqs[NF] = {5.0, 63.0, 250.0, 800.0, 1999.0};
/* three points off the rail's nodes (as wheels are), one given twice */
static const st_point pts[NP] = {{0.137, ST_RAIL_LEFT}, {2.9031, ST_RAIL_LEFT},
                                 {0.137, ST_RAIL_LEFT}, {4.41, ST_RAIL_LEFT}};

/* alpha (NF × NP × NP) of case c, optionally through memo m. */
static int eval(const st_case *c, st_rail_memo *m, const double *f, size_t nf,
                double complex *alpha)
{
    st_track *t = NULL;
    st_error e;
    if (st_track_alloc(c, &t, &e) != ST_OK) {
        st_test_true(0, "track: %s", e.msg);
        return 1;
    }
    st_track_lend_rail_memo(t, m);
    st_rec_ws *ws = st_rec_ws_alloc(t, NP);
    int rc = ws ? ST_OK : ST_ENOMEM;
    for (size_t i = 0; rc == ST_OK && i < nf; i++)
        rc = st_receptance_eval(t, f[i], ST_LOAD_SYMMETRIC, pts, NP, pts, NP,
                                ws, alpha + i * NP * NP, &e);
    if (rc != ST_OK)
        st_test_true(0, "receptance: %s", ws ? e.msg : "out of memory");
    st_rec_ws_free(ws);
    st_track_free(t);
    return rc != ST_OK;
}

static int load(const char *set, st_case *c)
{
    st_error e;
    const char *sets[1] = {set};
    if (st_case_load(PATH, set ? sets : NULL, set ? 1 : 0, c, &e) != ST_OK) {
        st_test_true(0, "load %s: %s", PATH, e.msg);
        return 1;
    }
    return 0;
}

/* A position sweep (as the moving formulation's: fans of a force and its
 * separations over a period, one of them on a fastener) at fs on track t
 * with workspace ws (NULL: a fresh one for the call). */
#define NQ 24
#define NU 4
static int fans(const st_track *t, st_rec_ws *ws, double f, double shift,
                double complex *alpha)
{
    double L = st_case_period(st_track_case(t));
    double d = st_track_case(t)->fastener.spacing;
    static const double sep[NU] = {0.0, 2.5, 0.61, 17.5};
    st_point force[NQ], resp[NQ * NU];
    for (int q = 0; q < NQ; q++) {
        double x = shift + L * q / NQ;
        force[q] = (st_point){q == 5 ? 3.0 * d : x, ST_RAIL_LEFT};
        for (int u = 0; u < NU; u++)
            resp[q * NU + u] = (st_point){force[q].x + sep[u], ST_RAIL_LEFT};
    }
    st_rec_ws *own = ws ? NULL : st_rec_ws_alloc_groups(t, NU, NQ);
    st_error e;
    int rc = (ws || own) ? st_receptance_eval_fans(t, f, ST_LOAD_SYMMETRIC,
                                                   force, resp, NU, NQ,
                                                   ws ? ws : own, alpha, &e)
                         : ST_ENOMEM;
    if (rc != ST_OK)
        st_test_true(0, "fans at %g Hz: %s", f, rc == ST_ENOMEM ? "out of "
                     "memory" : e.msg);
    st_rec_ws_free(own);
    return rc != ST_OK;
}

static void test_kept_locations(const st_case *c1, const st_case *c2)
{
    st_track *t1 = NULL, *t2 = NULL;
    st_error e;
    if (st_track_alloc(c1, &t1, &e) != ST_OK ||
        st_track_alloc(c2, &t2, &e) != ST_OK) {
        st_test_true(0, "track: %s", e.msg);
        st_track_free(t1);
        return;
    }
    /* the one workspace's calls: frequencies in a row, another track,
     * the first again, other points, the first points again */
    static const struct { int track; double f, shift; } run[] = {
        {1, 7.5, 0.3}, {1, 88.5, 0.3}, {1, 431.5, 0.3}, {2, 431.5, 0.3},
        {1, 1250.5, 0.3}, {1, 1250.5, 0.71}, {1, 88.5, 0.3}, {1, 88.5, 0.3}};
    size_t n_run = sizeof run / sizeof run[0];
    st_rec_ws *ws = st_rec_ws_alloc_groups(t1, NU, NQ);
    int same = ws != NULL, bad = ws == NULL, differs = 0;
    double complex a[NQ * NU], b[NQ * NU], first[NQ * NU];
    for (size_t k = 0; !bad && k < n_run; k++) {
        const st_track *t = run[k].track == 1 ? t1 : t2;
        bad = fans(t, ws, run[k].f, run[k].shift, a) ||
              fans(t, NULL, run[k].f, run[k].shift, b);
        same = same && memcmp(a, b, sizeof a) == 0;
        if (k == 0)
            memcpy(first, a, sizeof a);
        else if (memcmp(first, a, sizeof a) != 0)
            differs++;
    }
    st_test_true(!bad && same && differs == (int)n_run - 1, "a position "
                 "sweep (%d fans of %d separations, a force on a fastener) "
                 "through one workspace over %zu calls (4 frequencies, "
                 "another track, other points, repeats) equals a fresh "
                 "workspace's bit for bit (and every call's answer differs "
                 "from the first: %d of %zu)", NQ, NU, n_run, differs,
                 n_run - 1);
    st_rec_ws_free(ws);
    st_track_free(t1);
    st_track_free(t2);
}

int main(void)
{
    st_case soft, stiff, other_rail;
    if (load("isolating_layer.k=25MPa/m", &soft) ||
        load("isolating_layer.k=900MPa/m", &stiff) ||
        load("rail.loss_factor=0.05", &other_rail))
        return st_test_summary();
    test_kept_locations(&stiff, &soft);
    double complex ref[NF * NP * NP], got[NF * NP * NP], tmp[NF * NP * NP];
    st_rail_memo *m = st_rail_memo_alloc(freqs, NF, 16);
    st_test_true(m != NULL, "memo of %d frequencies allocated", NF);
    if (!m || eval(&stiff, NULL, freqs, NF, ref) ||
        eval(&soft, m, freqs, NF, tmp))
        goto done;
    size_t kept = st_rail_memo_entries(m);
    if (eval(&stiff, m, freqs, NF, got))
        goto done;
    st_test_true(kept == 3 * NF && st_rail_memo_entries(m) == kept,
                 "the memo holds the 3 distinct points at each of "
                 "the %d frequencies (%zu entries), and the second track "
                 "took them without adding any (%zu)", NF, kept,
                 st_rail_memo_entries(m));
    st_test_true(memcmp(ref, got, sizeof ref) == 0, "k_g = 900 MPa/m through "
                 "the memo filled at 25 MPa/m: %d x %d receptances at %d "
                 "frequencies identical bit for bit (|alpha_00(63 Hz)| = "
                 "%.6e m/N)", NP, NP, NF, cabs(got[NP * NP]));
    st_test_true(memcmp(ref, tmp, sizeof ref) != 0, "... and the layer "
                 "matters (25 MPa/m differs): the check can fail");
    /* the memo now holds the reference rail: another rail empties it */
    double complex other[NF * NP * NP];
    if (eval(&other_rail, NULL, freqs, NF, other) ||
        eval(&other_rail, m, freqs, NF, got))
        goto done;
    st_test_true(memcmp(other, got, sizeof other) == 0 &&
                 memcmp(other, ref, sizeof ref) != 0, "rail loss factor 0.05 "
                 "through a memo of the reference rail: its own receptances "
                 "bit for bit, not the reference rail's");
    double off[2] = {64.5, 1000.25}; /* not in the memo's grid */
    if (eval(&stiff, NULL, off, 2, ref) || eval(&stiff, m, off, 2, got))
        goto done;
    st_test_true(memcmp(ref, got, 2 * NP * NP * sizeof *ref) == 0,
                 "frequencies outside the memo's grid: the same bits as "
                 "without a memo");
    double desc[2] = {10.0, 5.0};
    st_test_true(st_rail_memo_alloc(desc, 2, 4) == NULL, "a descending grid "
                 "refused (NULL)");
done:
    st_rail_memo_free(m);
    return st_test_summary();
}
