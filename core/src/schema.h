/* Internal: the core's own INI schemas (sections the core owns). */
#ifndef MPS_SCHEMA_H
#define MPS_SCHEMA_H
#include "mpsfsi/config.h"

extern const mps_param mps_schema_simulation[];
extern const mps_param mps_schema_plugins[];
extern const mps_param mps_schema_output[];
extern const mps_param mps_schema_body[];   /* core keys of [body.NAME]; plugins add role keys */
extern const mps_param mps_schema_group[];
extern const mps_param mps_schema_probe[];
extern const mps_param mps_schema_role_type[];
extern const mps_param mps_schema_effect_type[]; /* optional type of [effect.NAME] */ /* the 'type' key of role sections */

/* Role sections and the plugin kind each selects. */
typedef struct mps_role_section {
    const char *section; /* "fluid", "solid", "solid.integrator", "coupling", "refinement", "effect.*" */
    const char *kind;    /* "fluid", "solid", "integrator", "coupling", "refine", "effect" */
} mps_role_section;
extern const mps_role_section mps_role_sections[];
extern const size_t mps_role_section_count;

#endif
