/* Particle store: role blocks, field registration, permutation of the fluid
 * block only, ids surviving reordering. */
#include <stdio.h>

#include "mpsfsi/particles.h"

#include "check.h"

int main(void)
{
    mps_particles *p = NULL;
    mps_err e = {0};
    CHECK(mps_particles_create(&p, &e) == MPS_OK, "%s", e.msg);
    mps_field fp = -1;
    CHECK(mps_field_register(p, "pressure", MPS_FIELD_REAL, 1, MPS_FIELD_DEFAULT, &fp, &e) == MPS_OK, "%s", e.msg);
    const mps_role order[] = {MPS_ROLE_SOLID, MPS_ROLE_FLUID, MPS_ROLE_WALL, MPS_ROLE_FLUID, MPS_ROLE_DUMMY, MPS_ROLE_FLUID};
    for (int i = 0; i < 6; i++) {
        mps_real x[2] = {i, 0}, v[2] = {0, i};
        CHECK(mps_particles_add(p, order[i], i, x, v, 0.01, 0.1, &e) == MPS_OK, "%s", e.msg);
        mps_field_real(p, fp)[i] = 100.0 * i;
    }
    CHECK(mps_particles_finalize(p, &e) == MPS_OK, "%s", e.msg);
    mps_pview v = mps_particles_view(p);
    CHECK(v.role_begin[MPS_ROLE_FLUID] == 0 && v.role_end[MPS_ROLE_FLUID] == 3, "fluid block");
    CHECK(v.role_begin[MPS_ROLE_SOLID] == 5 && v.role_end[MPS_ROLE_SOLID] == 6, "solid block");
    for (size_t i = 0; i < v.n; i++) /* each field moved with its particle */
        CHECK(mps_field_real(p, fp)[i] == 100.0 * v.id[i] && v.pos[2 * i] == v.id[i], "field follows particle %zu", i);
    mps_field again = -1;
    CHECK(mps_field_register(p, "pressure", MPS_FIELD_REAL, 1, 0, &again, &e) == MPS_OK && again == fp, "re-register");
    mps_err e2 = {0};
    CHECK(mps_field_register(p, "pressure", MPS_FIELD_REAL, 2, 0, &again, &e2) == MPS_ERR_INTERNAL, "mismatch refused");
    mps_index perm[6] = {2, 0, 1, 3, 4, 5};
    int32_t id_before[6];
    for (int i = 0; i < 6; i++)
        id_before[i] = v.id[i];
    CHECK(mps_particles_permute(p, perm, &e) == MPS_OK, "%s", e.msg);
    v = mps_particles_view(p);
    CHECK(v.id[0] == id_before[2] && v.id[1] == id_before[0] && v.id[2] == id_before[1], "fluid permuted");
    mps_index bad[6] = {0, 1, 2, 4, 3, 5};
    mps_err e3 = {0};
    CHECK(mps_particles_permute(p, bad, &e3) == MPS_ERR_INTERNAL, "moving non-fluid particles is refused");
    mps_particles_destroy(&p);
    CHECK(p == NULL, "destroy nulls the handle");
    printf("%s\n", check_failures ? "FAILED" : "ok");
    return check_failures ? 1 : 0;
}
