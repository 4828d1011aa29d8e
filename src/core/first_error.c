/* src/core/first_error.c — the first error of a parallel loop (see the
 * header).  The index is read without the lock by st_first_error_skip:
 * an atomic read, since it only ever decreases, a stale value merely runs
 * an item that could have been skipped. */
#include <stdint.h>

#include "first_error.h"

void st_first_error_init(st_first_error *fe)
{
    fe->index = SIZE_MAX;
    fe->err.code = ST_OK;
    fe->err.msg[0] = '\0';
    fe->err.src_file = NULL;
    fe->err.src_line = 0;
}

int st_first_error_skip(const st_first_error *fe, size_t i)
{
    size_t at;
#pragma omp atomic read
    at = fe->index;
    return i > at;
}

void st_first_error_set(st_first_error *fe, size_t i, const st_error *e)
{
#pragma omp critical(st_first_error)
    if (i < fe->index) {
        fe->err = *e;
        if (fe->err.code == ST_OK)
            fe->err.code = ST_EINVAL;
#pragma omp atomic write
        fe->index = i;
    }
}

int st_first_error_failed(const st_first_error *fe)
{
    return fe->index != SIZE_MAX;
}

size_t st_first_error_index(const st_first_error *fe)
{
    return fe->index;
}

int st_first_error_raise(const st_first_error *fe, st_error *err)
{
    if (fe->index == SIZE_MAX)
        return ST_OK;
    if (err)
        *err = fe->err;
    return fe->err.code;
}
