/* src/case/case_impl.h — internals of the case-file reader.
 *
 * A case file is described by one static key table per INI section
 * (case_parse.c).  Each entry names the key, its unit kind, its admissible
 * range, whether it is required and where it lives in st_case (offsetof).
 * The same tables drive the INI parser, the --set overrides, the range
 * checks of st_case_validate() and the error messages, so a key is
 * declared exactly once.
 *
 * Places: every key read keeps its origin (a file line, or the index of the
 * --set that gave it), so that a cross-key error can point at the line of
 * one of the keys involved. */
#ifndef CASE_IMPL_H
#define CASE_IMPL_H

#include <stddef.h>

#include "st_impl.h"

/* What a key's value is, and so which unit suffixes it accepts. */
typedef enum {
    ST_KIND_NONE,      /* dimensionless number, no suffix */
    ST_KIND_STIFFNESS, /* N/m */
    ST_KIND_DAMPING,   /* N s/m */
    ST_KIND_AREA_STIFFNESS, /* Pa/m = N/m^3, stiffness per unit area */
    ST_KIND_MODULUS,   /* Pa */
    ST_KIND_SPEED,     /* m/s */
    ST_KIND_LENGTH,    /* m */
    ST_KIND_FREQUENCY, /* Hz */
    ST_KIND_MASS,      /* kg */
    ST_KIND_MASS_LENGTH, /* kg/m */
    ST_KIND_DENSITY,   /* kg/m^3 */
    ST_KIND_MOMENT2,   /* m^4, second moment of area */
    ST_KIND_INERTIA,   /* kg m^2, mass moment of inertia */
    ST_KIND_INT,       /* integer, stored as int */
    ST_KIND_BOOL,      /* 0|1|true|false|yes|no|on|off, stored as int */
    ST_KIND_ENUM,      /* one of a list of names, stored as its index (int) */
    ST_KIND_STRING,    /* text, stored in a char array */
    ST_KIND_PATH       /* file name, resolved relative to the case file */
} st_kind;

/* Key flags. */
enum {
    ST_KEY_REQ = 1u << 0,      /* required in every case */
    ST_KEY_REQ_BED = 1u << 1,  /* required (and checked) unless slab.model = rigid */
    ST_KEY_BED = 1u << 2,      /* used (and range-checked) only unless rigid */
    ST_KEY_MIN_OPEN = 1u << 3, /* value > min (else >= min) */
    ST_KEY_MAX_OPEN = 1u << 4, /* value < max (else <= max) */
    ST_KEY_ZERO_OK = 1u << 5,  /* 0 means "absent" and skips the range */
    ST_KEY_PLATE = 1u << 6,    /* used (and range-checked) only by the plate */
    ST_KEY_REQ_SECTION = 1u << 7, /* required if its section's header is there */
    ST_KEY_AUTO = 1u << 8 /* absent or "auto": chosen by the program; the
                           * int at auto_offset says so (1) */
};

typedef struct {
    const char *name;
    st_kind kind;
    size_t offset;       /* offsetof(st_case, ...) of the stored value */
    size_t size;         /* size of the char array (string, path) */
    double min, max;     /* admissible range, SI (see the flags) */
    unsigned flags;
    double def;          /* default (numbers, int, bool, enum index) */
    const char *def_str; /* default (string, path); NULL = empty */
    const char *const *names; /* enum: NULL-terminated value names */
    size_t auto_offset;  /* ST_KEY_AUTO: offsetof the int flag "automatic" */
} st_case_key;

/* 1 if key is ST_KEY_AUTO and c holds "automatic" for it. */
int st_case_key_is_auto(const st_case *c, const st_case_key *key);

typedef struct {
    const char *name;
    const st_case_key *keys;
    size_t n_keys;
} st_case_section;

/* The key tables (case_parse.c). */
extern const st_case_section st_case_sections[];
extern const size_t st_case_n_sections;

/* Upper bound on the number of keys of all sections. */
#define ST_CASE_MAX_KEYS 128

/* Where each key's value came from. */
typedef struct {
    const char *path;           /* the case file, as given */
    const char *const *sets;    /* the --set strings */
    int key_line[ST_CASE_MAX_KEYS]; /* > 0 file line, < 0 -(k+1) for sets[k],
                                       0 = default */
    int section_line[16];       /* line of each section's first header, or 0 */
} st_case_origin;

/* Flat index of section s, key k (0 .. total keys - 1). */
size_t st_case_key_index(size_t s, size_t k);
/* Look a key up by "section" and "key" name; returns 0 and fills *s, *k,
 * or -1 if there is no such key. */
int st_case_key_find(const char *section, const char *key, size_t *s,
                     size_t *k);

/* SI name of a unit kind ("N/m", "" for dimensionless) and a phrase for
 * messages ("a length"). */
const char *st_case_kind_si(st_kind kind);
const char *st_case_kind_phrase(st_kind kind);

/* Parse a number with an optional unit suffix of the given kind (numeric
 * kinds only): "30 MN/m", "0.63", "630mm".  On failure returns ST_EPARSE
 * and writes a short reason (without place) to why[0..n-1]. */
int st_case_parse_number(const char *text, st_kind kind, double *out,
                         char *why, size_t n);

/* Range check of one numeric value against its key; writes the reason
 * ("must be > 0 kg/m") on failure and returns ST_EINVAL. */
int st_case_check_range(const st_case_key *key, double v, char *why,
                        size_t n);

/* Cross-key and range checks of a filled case; o may be NULL (then the
 * messages start with the case's path or name). */
int st_case_check(const st_case *c, const st_case_origin *o, st_error *err);

/* case_set.c: the one lookup of a key by its case-file name
 * "section.key" (any kind), for every caller that takes a key by name (the
 * getters of src/api, the study's designs): ST_EINVAL "NAME: need
 * SECTION.KEY, ..." or "NAME: no such case key (docs/CASE_FILES.md)". */
int st_case_key_by_name(const char *name, const st_case_key **key,
                        st_error *err);
/* The numeric key "section.key" (not a
 * string, path, enum or bool); set one to an SI value, range-checked as
 * the parser checks it (the caller runs st_case_validate for the cross-key
 * checks after the last one); read one back. */
int st_case_numeric_key(const char *name, const st_case_key **key,
                        st_error *err);
int st_case_set_number(st_case *c, const char *name, double v, st_error *err);
/* *out = *base with the numeric key name set to v (SI) and the whole case
 * validated (st_case_validate): what re-reading the case file with one more
 * override "name=v" gives, without the file (a sweep, a study design, the
 * coupling map's values).  On error *out is unspecified. */
int st_case_with_number(const st_case *base, const char *name, double v,
                        st_case *out, st_error *err);

#endif /* CASE_IMPL_H */
