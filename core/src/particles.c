/* Structure-of-arrays particle store with named fields. */
#include <string.h>

#include "mpsfsi/particles.h"

typedef struct field {
    char *name;
    mps_field_type type;
    int ncomp;
    unsigned flags;
    void *data;
} field;

struct mps_particles {
    size_t n, cap;
    int nf;
    field *f;
    bool finalized;
    size_t role_begin[MPS_ROLE_COUNT], role_end[MPS_ROLE_COUNT];
    void *scratch;
    size_t scratch_bytes;
};

static const char *const role_names[MPS_ROLE_COUNT] = {"fluid", "wall", "dummy", "solid"};

const char *mps_role_name(mps_role r) { return (unsigned)r < MPS_ROLE_COUNT ? role_names[r] : "?"; }

int mps_role_from_name(const char *name)
{
    for (int r = 0; r < MPS_ROLE_COUNT; r++)
        if (name && strcmp(name, role_names[r]) == 0)
            return r;
    return -1;
}

static size_t elem_size(const field *f)
{
    return (size_t)f->ncomp * (f->type == MPS_FIELD_REAL ? sizeof(mps_real) : sizeof(int32_t));
}

static mps_status grow_field(field *f, size_t old_n, size_t new_cap, mps_err *e)
{
    size_t es = elem_size(f);
    void *d = mps_realloc(f->data, new_cap * es);
    if (!d)
        return mps_err_set(e, MPS_ERR_INTERNAL, "out of memory growing field '%s' to %zu particles",
                           f->name, new_cap);
    memset((char *)d + old_n * es, 0, (new_cap - old_n) * es);
    f->data = d;
    return MPS_OK;
}

mps_status mps_field_register(mps_particles *p, const char *name, mps_field_type type, int ncomp,
                              unsigned flags, mps_field *out, mps_err *e)
{
    mps_field h = mps_field_find(p, name);
    if (h >= 0) {
        if (p->f[h].type != type || p->f[h].ncomp != ncomp)
            return mps_err_set(e, MPS_ERR_INTERNAL,
                               "field '%s' registered twice with different type or components (%d vs %d)",
                               name, p->f[h].ncomp, ncomp);
        p->f[h].flags |= flags;
        if (out)
            *out = h;
        return MPS_OK;
    }
    if (ncomp < 1 || ncomp > 16)
        return mps_err_set(e, MPS_ERR_INTERNAL, "field '%s': %d components (1..16 allowed)", name, ncomp);
    field *nf = mps_realloc(p->f, (size_t)(p->nf + 1) * sizeof *nf);
    if (!nf)
        return mps_err_set(e, MPS_ERR_INTERNAL, "out of memory registering field '%s'", name);
    p->f = nf;
    field *f = &p->f[p->nf];
    *f = (field){.name = mps_strdup(name), .type = type, .ncomp = ncomp, .flags = flags};
    size_t cap = p->cap ? p->cap : 1;
    f->data = mps_alloc(cap * elem_size(f));
    if (!f->name || !f->data)
        return mps_err_set(e, MPS_ERR_INTERNAL, "out of memory registering field '%s'", name);
    if (out)
        *out = p->nf;
    p->nf++;
    return MPS_OK;
}

mps_status mps_particles_create(mps_particles **out, mps_err *e)
{
    mps_particles *p = mps_alloc(sizeof *p);
    if (!p)
        return mps_err_set(e, MPS_ERR_INTERNAL, "out of memory");
    static const struct { const char *n; mps_field_type t; int c; unsigned fl; } b[MPS_F_BUILTIN_COUNT] = {
        {"pos", MPS_FIELD_REAL, 2, MPS_FIELD_CHECKPOINT}, {"vel", MPS_FIELD_REAL, 2, MPS_FIELD_DEFAULT},
        {"acc", MPS_FIELD_REAL, 2, MPS_FIELD_DEFAULT},    {"diam", MPS_FIELD_REAL, 1, MPS_FIELD_DEFAULT},
        {"mass", MPS_FIELD_REAL, 1, MPS_FIELD_DEFAULT},   {"role", MPS_FIELD_INT, 1, MPS_FIELD_DEFAULT},
        {"body", MPS_FIELD_INT, 1, MPS_FIELD_DEFAULT},    {"id", MPS_FIELD_INT, 1, MPS_FIELD_DEFAULT}};
    for (int i = 0; i < MPS_F_BUILTIN_COUNT; i++) {
        mps_status st = mps_field_register(p, b[i].n, b[i].t, b[i].c, b[i].fl, NULL, e);
        if (st != MPS_OK) {
            mps_particles_destroy(&p);
            return st;
        }
    }
    *out = p;
    return MPS_OK;
}

void mps_particles_destroy(mps_particles **pp)
{
    if (!pp || !*pp)
        return;
    mps_particles *p = *pp;
    for (int i = 0; i < p->nf; i++) {
        mps_free(p->f[i].name);
        mps_free(p->f[i].data);
    }
    mps_free(p->f);
    mps_free(p->scratch);
    mps_free(p);
    *pp = NULL;
}

size_t mps_particles_count(const mps_particles *p) { return p->n; }

mps_pview mps_particles_view(mps_particles *p)
{
    mps_pview v = {.n = p->n,
                   .pos = p->f[MPS_F_POS].data,
                   .vel = p->f[MPS_F_VEL].data,
                   .acc = p->f[MPS_F_ACC].data,
                   .diam = p->f[MPS_F_DIAM].data,
                   .mass = p->f[MPS_F_MASS].data,
                   .role = p->f[MPS_F_ROLE].data,
                   .body = p->f[MPS_F_BODY].data,
                   .id = p->f[MPS_F_ID].data};
    memcpy(v.role_begin, p->role_begin, sizeof v.role_begin);
    memcpy(v.role_end, p->role_end, sizeof v.role_end);
    return v;
}

mps_field mps_field_find(const mps_particles *p, const char *name)
{
    for (int i = 0; i < p->nf; i++)
        if (strcmp(p->f[i].name, name) == 0)
            return i;
    return -1;
}

static bool valid(const mps_particles *p, mps_field h) { return h >= 0 && h < p->nf; }

mps_real *mps_field_real(mps_particles *p, mps_field h)
{
    return valid(p, h) && p->f[h].type == MPS_FIELD_REAL ? p->f[h].data : NULL;
}
int32_t *mps_field_int(mps_particles *p, mps_field h)
{
    return valid(p, h) && p->f[h].type == MPS_FIELD_INT ? p->f[h].data : NULL;
}
const char *mps_field_name(const mps_particles *p, mps_field h) { return valid(p, h) ? p->f[h].name : NULL; }
int mps_field_ncomp(const mps_particles *p, mps_field h) { return valid(p, h) ? p->f[h].ncomp : 0; }
mps_field_type mps_field_type_of(const mps_particles *p, mps_field h)
{
    return valid(p, h) ? p->f[h].type : MPS_FIELD_REAL;
}
unsigned mps_field_flags(const mps_particles *p, mps_field h) { return valid(p, h) ? p->f[h].flags : 0; }
int mps_field_count(const mps_particles *p) { return p->nf; }

mps_status mps_particles_add(mps_particles *p, mps_role role, int body, const mps_real x[2],
                             const mps_real v[2], mps_real diam, mps_real mass, mps_err *e)
{
    if (p->finalized)
        return mps_err_set(e, MPS_ERR_INTERNAL, "particles added after the scene was finalised");
    if (p->n == p->cap) {
        size_t nc = p->cap ? 2 * p->cap : 1024;
        for (int i = 0; i < p->nf; i++)
            MPS_TRY(grow_field(&p->f[i], p->n, nc, e));
        p->cap = nc;
    }
    size_t i = p->n++;
    mps_real *pos = p->f[MPS_F_POS].data, *vel = p->f[MPS_F_VEL].data;
    pos[2 * i] = x[0];
    pos[2 * i + 1] = x[1];
    vel[2 * i] = v ? v[0] : 0.0;
    vel[2 * i + 1] = v ? v[1] : 0.0;
    ((mps_real *)p->f[MPS_F_DIAM].data)[i] = diam;
    ((mps_real *)p->f[MPS_F_MASS].data)[i] = mass;
    ((int32_t *)p->f[MPS_F_ROLE].data)[i] = (int32_t)role;
    ((int32_t *)p->f[MPS_F_BODY].data)[i] = body;
    ((int32_t *)p->f[MPS_F_ID].data)[i] = (int32_t)i;
    return MPS_OK;
}

/* Gather every field: new slot k takes old slot perm[k]. */
static mps_status apply_perm(mps_particles *p, const mps_index *perm, mps_err *e)
{
    for (int fi = 0; fi < p->nf; fi++) {
        field *f = &p->f[fi];
        size_t es = elem_size(f), bytes = p->n * es;
        if (bytes > p->scratch_bytes) {
            void *s = mps_realloc(p->scratch, bytes);
            if (!s)
                return mps_err_set(e, MPS_ERR_INTERNAL, "out of memory reordering particles");
            p->scratch = s;
            p->scratch_bytes = bytes;
        }
        memcpy(p->scratch, f->data, bytes);
        char *dst = f->data;
        const char *src = p->scratch;
        for (size_t k = 0; k < p->n; k++)
            memcpy(dst + k * es, src + (size_t)perm[k] * es, es);
    }
    return MPS_OK;
}

mps_status mps_particles_finalize(mps_particles *p, mps_err *e)
{
    mps_index *perm = mps_alloc((p->n ? p->n : 1) * sizeof *perm);
    if (!perm)
        return mps_err_set(e, MPS_ERR_INTERNAL, "out of memory finalising particles");
    const int32_t *role = p->f[MPS_F_ROLE].data;
    size_t k = 0;
    for (int r = 0; r < MPS_ROLE_COUNT; r++) { /* stable counting sort by role */
        p->role_begin[r] = k;
        for (size_t i = 0; i < p->n; i++)
            if (role[i] == r)
                perm[k++] = (mps_index)i;
        p->role_end[r] = k;
    }
    mps_status st = apply_perm(p, perm, e);
    mps_free(perm);
    p->finalized = true;
    return st;
}

mps_status mps_particles_permute(mps_particles *p, const mps_index *perm, mps_err *e)
{
    size_t fb = p->role_begin[MPS_ROLE_FLUID], fe = p->role_end[MPS_ROLE_FLUID];
    for (size_t k = 0; k < p->n; k++) {
        bool in_fluid = k >= fb && k < fe;
        if (in_fluid ? ((size_t)perm[k] < fb || (size_t)perm[k] >= fe) : (size_t)perm[k] != k)
            return mps_err_set(e, MPS_ERR_INTERNAL, "permutation moves particle %zu outside the fluid block", k);
    }
    return apply_perm(p, perm, e);
}
