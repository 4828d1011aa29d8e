/* src/core/version.c — the library's version, for programs that check at
 * run time which libslabtrack they were linked with. */
#include "slabtrack.h"

#define ST_STR_(x) #x
#define ST_STR(x) ST_STR_(x)

const char *st_version(void)
{
    return ST_STR(ST_VERSION_MAJOR) "." ST_STR(ST_VERSION_MINOR) "." ST_STR(
        ST_VERSION_PATCH);
}

int st_version_number(void)
{
    return ST_VERSION_NUMBER;
}
