/* src/bed/plate_memo.c — the free plate's Ritz solution of basis order
 * slab.basis_order that st_plate_basis_check solved, parked for the bed
 * build of the same slab (issue 15: the check at a plate-bed command's
 * start-up solved p a second time; measured on the reference case, a
 * 10-frequency `receptance` spent 48.6 % of its 2.16 G instructions in the
 * check).  The bed build takes it (the memo then holds nothing again), so
 * the solution is computed once and its numbers are those of a fresh
 * solve: the same function of the same inputs.
 *
 * One entry, process-wide, under a mutex (several threads may build beds
 * at once: a study's designs).  The key is every input of the solve: the
 * bytes of st_slab_params (the only part of the case the Ritz solve
 * reads), k_w and omega2_max.  A parked solution nobody takes stays until
 * the next park replaces it (about 1 MB for the reference slab). */
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "bed_impl.h"

static pthread_mutex_t memo_lock = PTHREAD_MUTEX_INITIALIZER;
static struct {
    st_slab_params slab;
    double k_w, omega2_max;
    st_plate_ritz *r; /* NULL: empty */
} memo;

void st_plate_memo_park(const st_case *c, double k_w, double omega2_max,
                        st_plate_ritz *r)
{
    pthread_mutex_lock(&memo_lock);
    st_plate_ritz *old = memo.r;
    memcpy(&memo.slab, &c->slab, sizeof memo.slab);
    memo.k_w = k_w;
    memo.omega2_max = omega2_max;
    memo.r = r;
    pthread_mutex_unlock(&memo_lock);
    st_plate_ritz_free(old);
}

st_plate_ritz *st_plate_memo_take(const st_case *c, double k_w,
                                  double omega2_max)
{
    st_plate_ritz *r = NULL;
    pthread_mutex_lock(&memo_lock);
    if (memo.r && memo.k_w == k_w && memo.omega2_max == omega2_max &&
        memcmp(&memo.slab, &c->slab, sizeof memo.slab) == 0) {
        r = memo.r;
        memo.r = NULL;
    }
    pthread_mutex_unlock(&memo_lock);
    return r;
}
