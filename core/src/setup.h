/* Internal: setup steps shared by `run` and `check`. */
#ifndef MPS_SETUP_H
#define MPS_SETUP_H
#include <stdio.h>

#include "core_internal.h"
#include "run.h"

mps_status mps_setup(mps_core *c, const mps_run_opts *o);
void mps_print_resolved(mps_core *c, FILE *f);
/* run.c: the core's own stage hooks (zero acc, neighbours, checks). */
mps_status mps_core_install_core_hooks(mps_core *c);
#endif
