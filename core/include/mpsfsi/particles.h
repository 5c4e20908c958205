/* mpsfsi — structure-of-arrays particle store with fields registered by name.
 *
 * Ordering: particles are stored in role blocks, fluid | wall | dummy | solid,
 * each contiguous (role_begin/role_end). The core may reorder the FLUID block by
 * cell for locality (every [simulation] reorder_every steps, right after the
 * neighbour stage's list is rebuilt); wall, dummy and solid blocks never move
 * in memory, so total-Lagrangian solid plugins may keep reference neighbour
 * lists by index. Plugins must keep per-fluid-particle state in registered
 * fields (which are permuted), never in private arrays.
 * Field data pointers stay valid for the whole run (the particle count is fixed
 * after the scene is built). */
#ifndef MPSFSI_PARTICLES_H
#define MPSFSI_PARTICLES_H

#include "mpsfsi/types.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum mps_role {
    MPS_ROLE_FLUID = 0,
    MPS_ROLE_WALL = 1,  /* wall particles: carry pressure unknowns */
    MPS_ROLE_DUMMY = 2, /* dummy layers behind walls: complete number density only */
    MPS_ROLE_SOLID = 3, /* elastic structure particles */
    MPS_ROLE_COUNT = 4
} mps_role;

const char *mps_role_name(mps_role r);      /* "fluid", "wall", "dummy", "solid" */
int mps_role_from_name(const char *name);   /* -1 for unknown */

typedef enum mps_field_type { MPS_FIELD_REAL = 0, MPS_FIELD_INT = 1 } mps_field_type;

enum mps_field_flags {
    MPS_FIELD_OUTPUT = 1u << 0,     /* offered to snapshot output (selected in [output] fields) */
    MPS_FIELD_CHECKPOINT = 1u << 1, /* saved in checkpoints (needed for bit-identical restart) */
    MPS_FIELD_DEFAULT = MPS_FIELD_OUTPUT | MPS_FIELD_CHECKPOINT
};

typedef int mps_field; /* handle; -1 = none */

typedef struct mps_particles mps_particles;

/* Built-in fields every store has (handles fixed). pos/vel/acc have 2 components
 * interleaved: x of particle i at [2i], y at [2i+1]. */
enum mps_builtin_field {
    MPS_F_POS = 0,   /* position [m] */
    MPS_F_VEL = 1,   /* velocity [m/s] */
    MPS_F_ACC = 2,   /* external acceleration [m/s^2], zeroed by the core at PRE_STEP; effects add to it */
    MPS_F_DIAM = 3,  /* particle diameter d_i [m] */
    MPS_F_MASS = 4,  /* mass per unit width [kg/m] = rho d_i^2 */
    MPS_F_ROLE = 5,  /* int: mps_role */
    MPS_F_BODY = 6,  /* int: body index (order of [body.*] sections) */
    MPS_F_ID = 7,    /* int: persistent particle id (creation order), survives reordering */
    MPS_F_BUILTIN_COUNT = 8
};

/* A convenience view of the built-ins, refreshed by mps_particles_view(). */
typedef struct mps_pview {
    size_t n;
    mps_real *pos, *vel, *acc, *diam, *mass;
    int32_t *role, *body, *id;
    size_t role_begin[MPS_ROLE_COUNT], role_end[MPS_ROLE_COUNT];
} mps_pview;

mps_status mps_particles_create(mps_particles **out, mps_err *e);
void mps_particles_destroy(mps_particles **p); /* nulls *p */

size_t mps_particles_count(const mps_particles *p);
mps_pview mps_particles_view(mps_particles *p);

/* Register a field (zero-filled). Registering an existing name with the same
 * type and ncomp returns the existing handle; a mismatch is MPS_ERR_INTERNAL. */
mps_status mps_field_register(mps_particles *p, const char *name, mps_field_type type,
                              int ncomp, unsigned flags, mps_field *out, mps_err *e);
mps_field mps_field_find(const mps_particles *p, const char *name);
mps_real *mps_field_real(mps_particles *p, mps_field f); /* NULL if not a real field */
int32_t *mps_field_int(mps_particles *p, mps_field f);   /* NULL if not an int field */
const char *mps_field_name(const mps_particles *p, mps_field f);
int mps_field_ncomp(const mps_particles *p, mps_field f);
mps_field_type mps_field_type_of(const mps_particles *p, mps_field f);
unsigned mps_field_flags(const mps_particles *p, mps_field f);
int mps_field_count(const mps_particles *p);

/* Scene building (before the run starts): append one particle of a role; the
 * store keeps role blocks contiguous. Returns its index via *out (may be NULL).
 * Indices returned during building are invalidated by mps_particles_finalize. */
mps_status mps_particles_add(mps_particles *p, mps_role role, int body, const mps_real x[2],
                             const mps_real v[2], mps_real diam, mps_real mass, mps_err *e);
/* Sort into role blocks and fix the count; ids are the creation order. */
mps_status mps_particles_finalize(mps_particles *p, mps_err *e);

/* Apply a permutation to the fluid block: new position k holds old perm[k]
 * (perm indexes the whole store but must be the identity outside the fluid block). */
mps_status mps_particles_permute(mps_particles *p, const mps_index *perm, mps_err *e);

#ifdef __cplusplus
}
#endif
#endif
