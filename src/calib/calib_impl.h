/* src/calib/calib_impl.h — internals of the calibration module. */
#ifndef CALIB_IMPL_H
#define CALIB_IMPL_H

#include "st_impl.h"
#include "slabtrack_calib.h"
#include "../case/case_impl.h"

/* Trim blanks at both ends, in place. */
char *st_calib_trim(char *s);

/* The table entry of "section.key" (numeric keys stored as double), or
 * NULL with the reason in why. */
const st_case_key *st_calib_key_lookup(const char *name, char *why, size_t n);

#endif /* CALIB_IMPL_H */
