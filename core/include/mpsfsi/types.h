/* mpsfsi — basic types, status codes and error records.
 * Library code never exits: every fallible call returns an mps_status and,
 * on failure, fills an mps_err with a message a user can act on. */
#ifndef MPSFSI_TYPES_H
#define MPSFSI_TYPES_H

#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define MPS_DIM 2          /* the framework is 2D (plane strain); quantities are per unit width */

typedef double mps_real;   /* every floating-point particle quantity */
typedef int32_t mps_index; /* particle and neighbour indices */

/* Status values double as CLI exit codes where it makes sense:
 * 0 ok, 1 numerical failure, 2 bad input, 3 I/O or internal. */
typedef enum mps_status {
    MPS_OK = 0,
    MPS_ERR_NUMERIC = 1,  /* NaN, particle through a wall, solver divergence */
    MPS_ERR_INPUT = 2,    /* bad configuration, unknown plugin, out-of-range value */
    MPS_ERR_IO = 3,       /* file cannot be read or written */
    MPS_ERR_INTERNAL = 4, /* bug or allocation failure (exit 3) */
    MPS_STOP = 5          /* a stop was requested (signal): checkpoint and exit 0 */
} mps_status;

#define MPS_ERR_MSG_LEN 2048

typedef struct mps_err {
    mps_status status;
    char msg[MPS_ERR_MSG_LEN];
} mps_err;

/* Record a failure (first one wins unless the record is clear) and return st. */
mps_status mps_err_set(mps_err *e, mps_status st, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
mps_status mps_err_vset(mps_err *e, mps_status st, const char *fmt, va_list ap);
void mps_err_clear(mps_err *e);
/* Exit code the CLI uses for a status. */
int mps_status_exit_code(mps_status st);
const char *mps_status_name(mps_status st);

/* Propagate a failing status to the caller. */
#define MPS_TRY(expr)                           \
    do {                                        \
        mps_status mps_try_st_ = (expr);        \
        if (mps_try_st_ != MPS_OK)              \
            return mps_try_st_;                 \
    } while (0)

/* One allocator for the whole framework (and its plugins). Never returns NULL
 * silently: callers check and report MPS_ERR_INTERNAL. */
void *mps_alloc(size_t n);               /* zeroed */
void *mps_realloc(void *p, size_t n);
void mps_free(void *p);
char *mps_strdup(const char *s);

#ifdef __cplusplus
}
#endif
#endif
