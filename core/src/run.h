/* Internal: the driver used by the CLI (and by tests). */
#ifndef MPS_RUN_H
#define MPS_RUN_H

#include "mpsfsi/types.h"

typedef struct mps_run_opts {
    const char *ini;
    const char *outdir;        /* NULL: [output] dir or out/SCENE */
    const char *const *sets;   /* "section.key=value" */
    size_t nsets;
    const char *restart;       /* checkpoint file or NULL */
    bool quiet;
    bool check_only;           /* `mpsfsi check`: validate, build, create, print; no steps */
} mps_run_opts;

/* Runs (or checks) a scene. Messages go to stderr; the return value maps to
 * the exit code with mps_status_exit_code. */
mps_status mps_run(const mps_run_opts *o, mps_err *e);

/* Search path for plugins: dirs from MPSFSI_PLUGIN_PATH and the built-in one.
 * Fills up to max entries (strings owned by the caller, free with mps_free). */
size_t mps_default_plugin_dirs(char **out, size_t max);

#endif
