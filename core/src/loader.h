/* Internal: plugin discovery and loading (dlopen), ABI checks. */
#ifndef MPS_LOADER_H
#define MPS_LOADER_H

#include <stdio.h>

#include "mpsfsi/plugin.h"

typedef struct mps_loader mps_loader;

/* dirs: search path in priority order (INI [plugins] path entries, then
 * MPSFSI_PLUGIN_PATH entries, then the build's or installed plugin dir). Never
 * the current directory unless named. */
mps_status mps_loader_create(const char *const *dirs, size_t ndirs, mps_loader **out, mps_err *e);
/* Unloads everything: call only after the run is over. */
void mps_loader_destroy(mps_loader **l);

/* Find and load KIND_NAME.so. Errors (MPS_ERR_INPUT): unknown name -> message
 * with the sorted list of available names of that kind (and the dirs searched);
 * wrong ABI major / newer minor / size mismatch / missing symbol -> message
 * naming file, plugin and both versions; the same kind.name in two dirs ->
 * both paths. 'where' names the INI place asking ("FILE: [fluid] type") for
 * the message. */
mps_status mps_loader_load(mps_loader *l, const char *kind, const char *name, const char *where,
                           const mps_plugin_desc **desc, const char **path, mps_err *e);

/* ABI and descriptor sanity (also used by conformance tests). */
mps_status mps_desc_check(const mps_plugin_desc *d, const char *path, mps_err *e);

/* Every loadable plugin in the search path (for `mpsfsi plugins` and
 * conformance): calls fn for each, sorted by kind then name. Broken files are
 * reported through fn with desc == NULL and a message. */
typedef void (*mps_loader_visit_fn)(void *u, const char *kind, const char *name, const char *path,
                                    const mps_plugin_desc *desc, const char *problem);
mps_status mps_loader_scan(mps_loader *l, mps_loader_visit_fn fn, void *u, mps_err *e);

/* Print a plugin's schema with help, like PETSc's -help (`mpsfsi describe`). */
void mps_desc_describe(const mps_plugin_desc *d, const char *path, FILE *f);

#endif
