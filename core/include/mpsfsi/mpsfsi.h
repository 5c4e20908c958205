/* mpsfsi — umbrella header for plugin authors. */
#ifndef MPSFSI_H
#define MPSFSI_H
#include "mpsfsi/types.h"
#include "mpsfsi/config.h"
#include "mpsfsi/particles.h"
#include "mpsfsi/neighbours.h"
#include "mpsfsi/kernels.h"
#include "mpsfsi/plugin.h"
#include "mpsfsi/core.h"
#include "mpsfsi/solid.h"
#include "mpsfsi/fluid.h"
#define MPSFSI_VERSION "0.1.0"
#endif
