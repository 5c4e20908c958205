/* Status codes, error records and the single allocator. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mpsfsi/types.h"

mps_status mps_err_vset(mps_err *e, mps_status st, const char *fmt, va_list ap)
{
    /* The first failure is the cause; later ones are consequences. */
    if (e && e->status == MPS_OK) {
        e->status = st;
        vsnprintf(e->msg, sizeof e->msg, fmt, ap);
    }
    return st;
}

mps_status mps_err_set(mps_err *e, mps_status st, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    mps_err_vset(e, st, fmt, ap);
    va_end(ap);
    return st;
}

void mps_err_clear(mps_err *e)
{
    if (e) {
        e->status = MPS_OK;
        e->msg[0] = '\0';
    }
}

int mps_status_exit_code(mps_status st)
{
    switch (st) {
    case MPS_OK: return 0;
    case MPS_STOP: return 0;
    case MPS_ERR_NUMERIC: return 1;
    case MPS_ERR_INPUT: return 2;
    case MPS_ERR_IO: return 3;
    case MPS_ERR_INTERNAL: return 3;
    }
    return 3;
}

const char *mps_status_name(mps_status st)
{
    switch (st) {
    case MPS_OK: return "ok";
    case MPS_STOP: return "stopped";
    case MPS_ERR_NUMERIC: return "numerical failure";
    case MPS_ERR_INPUT: return "bad input";
    case MPS_ERR_IO: return "I/O error";
    case MPS_ERR_INTERNAL: return "internal error";
    }
    return "unknown";
}

void *mps_alloc(size_t n) { return calloc(1, n ? n : 1); }
void *mps_realloc(void *p, size_t n) { return realloc(p, n ? n : 1); }
void mps_free(void *p) { free(p); }

char *mps_strdup(const char *s)
{
    if (!s)
        return NULL;
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d)
        memcpy(d, s, n);
    return d;
}
