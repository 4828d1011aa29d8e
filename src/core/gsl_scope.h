/* src/core/gsl_scope.h — GSL calls that cannot abort the caller's program.
 *
 * GSL reports an error by calling the process-wide handler of
 * gsl_set_error_handler, and its default handler aborts.  The library
 * checks the preconditions of every GSL call it makes (brackets, domains,
 * sizes) and every returned status, but some GSL errors no precondition
 * rules out: an allocation inside gsl_*_alloc that fails, an iteration
 * that meets a non-finite value or does not converge (the SVD).  So each
 * library function that calls GSL runs those calls inside a scope:
 *
 *     st_gsl_scope_enter();
 *     ... GSL calls, their status checked ...
 *     st_gsl_scope_leave();
 *
 * The first thread to enter saves the caller's handler and installs a
 * silent one (the status is then returned, as with
 * gsl_set_error_handler_off); the last to leave restores the caller's.
 * Scopes nest and may run in several threads at once (a counter under a
 * mutex).  Because the handler is process-wide, GSL calls that the
 * caller's OTHER threads make while a library call is inside a scope
 * also see the silent handler, and a handler the caller installs in that
 * time is replaced when the last scope ends (docs/LIBRARY.md).  Hot
 * paths whose GSL calls cannot fail (fixed-table quadrature, J1 of a
 * finite argument) stay outside a scope. */
#ifndef ST_GSL_SCOPE_H
#define ST_GSL_SCOPE_H

#include <gsl/gsl_integration.h>
#include <gsl/gsl_qrng.h>
#include <gsl/gsl_rng.h>

void st_gsl_scope_enter(void);
void st_gsl_scope_leave(void);

/* GSL's allocators inside a scope: NULL when out of memory (GSL would
 * have called the handler), for the places whose other GSL calls cannot
 * fail (table lookups, generators). */
gsl_integration_glfixed_table *st_gsl_glfixed_table_alloc(size_t n);
gsl_rng *st_gsl_rng_alloc(const gsl_rng_type *type);
gsl_qrng *st_gsl_qrng_alloc(const gsl_qrng_type *type, unsigned dim);

#endif /* ST_GSL_SCOPE_H */
