/* src/core/gsl_scope.c — a silent GSL error handler while the library is
 * inside GSL calls (see the header). */
#include <pthread.h>

#include <gsl/gsl_errno.h>

#include "gsl_scope.h"

static pthread_mutex_t scope_lock = PTHREAD_MUTEX_INITIALIZER;
static unsigned long scope_depth;       /* scopes open, all threads */
static gsl_error_handler_t *caller_handler; /* saved by the first */

/* Every GSL call of the library checks the status it returns. */
static void silent(const char *reason, const char *file, int line,
                   int gsl_errno)
{
    (void)reason, (void)file, (void)line, (void)gsl_errno;
}

void st_gsl_scope_enter(void)
{
    pthread_mutex_lock(&scope_lock);
    if (scope_depth++ == 0)
        caller_handler = gsl_set_error_handler(silent);
    pthread_mutex_unlock(&scope_lock);
}

void st_gsl_scope_leave(void)
{
    pthread_mutex_lock(&scope_lock);
    if (scope_depth > 0 && --scope_depth == 0)
        gsl_set_error_handler(caller_handler);
    pthread_mutex_unlock(&scope_lock);
}

gsl_integration_glfixed_table *st_gsl_glfixed_table_alloc(size_t n)
{
    st_gsl_scope_enter();
    gsl_integration_glfixed_table *t = gsl_integration_glfixed_table_alloc(n);
    st_gsl_scope_leave();
    return t;
}

gsl_rng *st_gsl_rng_alloc(const gsl_rng_type *type)
{
    st_gsl_scope_enter();
    gsl_rng *r = gsl_rng_alloc(type);
    st_gsl_scope_leave();
    return r;
}

gsl_qrng *st_gsl_qrng_alloc(const gsl_qrng_type *type, unsigned dim)
{
    st_gsl_scope_enter();
    gsl_qrng *q = gsl_qrng_alloc(type, dim);
    st_gsl_scope_leave();
    return q;
}
