/* A tiny plugin built several times with -D options, each a way a plugin can be
 * wrong (or right), for the loader's refusal tests. */
#include "mpsfsi/plugin.h"

#ifndef TP_MAJOR
#define TP_MAJOR MPS_ABI_MAJOR
#endif
#ifndef TP_MINOR
#define TP_MINOR MPS_ABI_MINOR
#endif
#ifndef TP_REAL_SIZE
#define TP_REAL_SIZE sizeof(mps_real)
#endif
#ifndef TP_DESC_DELTA
#define TP_DESC_DELTA 0
#endif
#ifndef TP_DEFAULT
#define TP_DEFAULT "1"
#endif
#define TP_STR2(x) #x
#define TP_STR(x) TP_STR2(x)
#ifndef TP_DESC_NAME
#define TP_DESC_NAME TP_NAME
#endif

static const mps_param tp_params[] = {
    {"gain", MPS_PARAM_REAL, TP_DEFAULT, 0, 10, 0, NULL, 0, "", "A test gain."},
    {"mode", MPS_PARAM_CHOICE, "fast", 0, 0, 0, "fast|slow", 0, NULL, "A test mode."},
    {0}};

static const mps_plugin_desc tp_desc = {
    .abi_major = TP_MAJOR,
    .abi_minor = TP_MINOR,
    .desc_size = (uint32_t)(sizeof(mps_plugin_desc) + TP_DESC_DELTA),
    .real_size = (uint32_t)TP_REAL_SIZE,
    .index_size = (uint32_t)sizeof(mps_index),
    .kind = TP_STR(TP_KIND),
    .name = TP_STR(TP_DESC_NAME),
    .version = "0.0.1",
    .license = "MIT",
    .summary = "loader unit-test plugin",
    .params = tp_params,
};

#ifdef TP_NO_SYMBOL
/* Exports something, but not the descriptor function. */
MPS_PLUGIN_EXPORT const mps_plugin_desc *not_the_descriptor(void);
const mps_plugin_desc *not_the_descriptor(void) { return &tp_desc; }
#else
#define TP_DEFINE(kn, d) MPS_PLUGIN_DEFINE(kn, d)
TP_DEFINE(TP_KIND_NAME, tp_desc)
#endif
