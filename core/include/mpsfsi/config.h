/* mpsfsi — parameter schemas and validated configuration sections.
 *
 * Every key of every INI section is declared in a schema (by the core or by a
 * plugin). Validation happens once, before anything runs; afterwards plugins
 * read typed values that are known to be present (defaults filled) and in range.
 * Values are stored as strings exactly as the user wrote them (or the schema
 * default), so the resolved configuration can be printed and saved. */
#ifndef MPSFSI_CONFIG_H
#define MPSFSI_CONFIG_H

#include "mpsfsi/types.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum mps_param_type {
    MPS_PARAM_END = 0, /* terminates a schema ({0}) */
    MPS_PARAM_REAL,    /* one real number */
    MPS_PARAM_INT,     /* one integer */
    MPS_PARAM_BOOL,    /* true/false, yes/no, on/off, 1/0 */
    MPS_PARAM_STRING,  /* free text (names, paths) */
    MPS_PARAM_CHOICE,  /* one of the words in 'choices' ("a|b|c") */
    MPS_PARAM_VEC      /* 'ncomp' reals separated by spaces or commas (ncomp 0: any count >= 1) */
} mps_param_type;

enum mps_param_flags {
    MPS_PARAM_REQUIRED = 1u << 0, /* no default: the user must give it */
    MPS_PARAM_MIN_OPEN = 1u << 1, /* value > min (default: value >= min) */
    MPS_PARAM_MAX_OPEN = 1u << 2, /* value < max (default: value <= max) */
    MPS_PARAM_NO_MIN = 1u << 3,   /* ignore min */
    MPS_PARAM_NO_MAX = 1u << 4    /* ignore max */
};

typedef struct mps_param {
    const char *key;
    mps_param_type type;
    const char *def;     /* default as text; NULL when REQUIRED (or optional with no value) */
    double min, max;     /* bounds for REAL/INT and each VEC component */
    unsigned flags;
    const char *choices; /* CHOICE: "a|b|c" */
    int ncomp;           /* VEC: number of components (0 = any) */
    const char *unit;    /* SI unit, "" for dimensionless, NULL for none */
    const char *help;    /* one sentence, shown by `mpsfsi describe` and in docs/config.md */
} mps_param;

/* A validated section: schema + values. */
typedef struct mps_section mps_section;

const char *mps_section_name(const mps_section *s);   /* e.g. "fluid", "body.tank" */
const char *mps_section_file(const mps_section *s);   /* INI file it came from */
/* Line of a key in the file (0 if unknown / default / --set). */
int mps_section_line(const mps_section *s, const char *key);
bool mps_param_given(const mps_section *s, const char *key); /* given by the user (file or --set) */
const char *mps_param_text(const mps_section *s, const char *key); /* resolved text or NULL */

/* Typed getters. Keys must be in the section's schema (else an internal error is
 * logged and 0/""/false is returned: a plugin bug, caught by conformance tests). */
mps_real mps_param_real(const mps_section *s, const char *key);
long mps_param_int(const mps_section *s, const char *key);
bool mps_param_bool(const mps_section *s, const char *key);
const char *mps_param_str(const mps_section *s, const char *key);
int mps_param_choice(const mps_section *s, const char *key); /* index into choices */
/* Components into out[0..max); returns how many were read. */
int mps_param_vec(const mps_section *s, const char *key, mps_real *out, int max);

/* Format a user-facing error about a key: "FILE:LINE: [section] key: message".
 * key may be NULL for a whole-section problem. Returns st. */
mps_status mps_section_error(mps_err *e, mps_status st, const mps_section *s, const char *key,
                             const char *fmt, ...) __attribute__((format(printf, 5, 6)));

#ifdef __cplusplus
}
#endif
#endif
