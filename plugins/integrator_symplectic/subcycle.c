/* integrator.symplectic — velocity Verlet (kick-drift-kick) or symplectic
 * Euler sub-steps inside the outer step. Both are symplectic: for the elastic
 * model, whose forces derive from a rotation-invariant energy with equal and
 * opposite pair terms, they conserve linear and angular momentum exactly (up to
 * rounding) and keep the energy error bounded (no drift). */
#include "subcycle.h"

#include <math.h>
#include <string.h>

mps_status sy_create(sy_state *s, const mps_solid_model *model, size_t ns, sy_scheme scheme, mps_real safety,
                     mps_err *e)
{
    memset(s, 0, sizeof *s);
    s->model = model, s->ns = ns, s->scheme = scheme, s->safety = safety;
    size_t nb = (2 * ns + 1) * sizeof(mps_real);
    s->a_int = mps_alloc(nb), s->x_cache = mps_alloc(nb), s->v_cache = mps_alloc(nb);
    if (!s->a_int || !s->x_cache || !s->v_cache)
        return mps_err_set(e, MPS_ERR_INTERNAL, "integrator.symplectic: out of memory for %zu particles", ns);
    return MPS_OK;
}

void sy_destroy(sy_state *s)
{
    mps_free(s->a_int), mps_free(s->x_cache), mps_free(s->v_cache);
    s->a_int = s->x_cache = s->v_cache = NULL;
}

long sy_substeps(const sy_state *s, mps_core *core, mps_real dt)
{
    if (!s->model)
        return 1;
    mps_real h = s->safety * s->model->dt_stable(s->model->ctx, core);
    if (!(h > 0) || !isfinite(h))
        return 1;
    double n = ceil(dt / h * (1.0 - 1e-12)); /* no extra sub-step from rounding */
    return n < 1 ? 1 : (long)n;
}

/* The external load of one sub-step: a0 + f (a1 - a0) at the fraction f of
 * the outer step (f is 1 for a held load, a0 == a1). */
typedef struct sy_load {
    const mps_real *a0, *a1;
} sy_load;

static mps_real load_at(sy_load L, size_t d, mps_real f) { return L.a0[d] + f * (L.a1[d] - L.a0[d]); }

/* Free particles: exact for an acceleration linear in time,
 * x(T) = x + T v + T^2 (a0/3 + a1/6), v(T) = v + T (a0 + a1)/2. */
static void advance_free(sy_state *s, mps_real dt, mps_real *x, mps_real *v, sy_load L)
{
    s->substeps = 1;
    if (L.a0 == L.a1) { /* held: the constant-acceleration form, to the last bit as before */
        for (size_t d = 0; d < 2 * s->ns; d++) {
            x[d] += dt * v[d] + 0.5 * dt * dt * L.a1[d];
            v[d] += dt * L.a1[d];
        }
        return;
    }
    for (size_t d = 0; d < 2 * s->ns; d++) {
        x[d] += dt * v[d] + dt * dt * (L.a0[d] / 3.0 + L.a1[d] / 6.0);
        v[d] += 0.5 * dt * (L.a0[d] + L.a1[d]);
    }
}

static mps_status internal_acc(sy_state *s, mps_core *core, mps_real t, const mps_real *x, const mps_real *v)
{
    const mps_solid_model *m = s->model;
    MPS_TRY(m->accel(m->ctx, core, t, x, v, s->a_int));
    size_t nb = 2 * s->ns * sizeof(mps_real);
    memcpy(s->x_cache, x, nb), memcpy(s->v_cache, v, nb);
    s->cache_valid = 1;
    return MPS_OK;
}

static mps_status constrain(sy_state *s, mps_core *core, mps_real t, mps_real *x, mps_real *v)
{
    return s->model->constrain ? s->model->constrain(s->model->ctx, core, t, x, v) : MPS_OK;
}

/* Kick-drift-kick. The acceleration at the start is reused from the end of
 * the previous outer step when the state has not been touched since. */
static mps_status advance_verlet(sy_state *s, mps_core *core, mps_real t, mps_real h, long n, mps_real *x,
                                 mps_real *v, sy_load L)
{
    size_t nd = 2 * s->ns, nb = nd * sizeof(mps_real);
    if (!s->cache_valid || memcmp(x, s->x_cache, nb) != 0 || memcmp(v, s->v_cache, nb) != 0)
        MPS_TRY(internal_acc(s, core, t, x, v));
    for (long k = 0; k < n; k++) {
        mps_real tk = t + (mps_real)(k + 1) * h;
        mps_real f0 = (mps_real)k / (mps_real)n, f1 = (mps_real)(k + 1) / (mps_real)n;
        for (size_t d = 0; d < nd; d++) {
            v[d] += 0.5 * h * (s->a_int[d] + load_at(L, d, f0));
            x[d] += h * v[d];
        }
        MPS_TRY(constrain(s, core, tk, x, v));
        MPS_TRY(internal_acc(s, core, tk, x, v));
        for (size_t d = 0; d < nd; d++)
            v[d] += 0.5 * h * (s->a_int[d] + load_at(L, d, f1));
        MPS_TRY(constrain(s, core, tk, x, v));
        memcpy(s->v_cache, v, nb); /* a_int belongs to x; v enters only through damping */
    }
    return MPS_OK;
}

/* Symplectic Euler: kick with a(x_n), then drift with the new velocity. */
static mps_status advance_euler(sy_state *s, mps_core *core, mps_real t, mps_real h, long n, mps_real *x,
                                mps_real *v, sy_load L)
{
    size_t nd = 2 * s->ns;
    for (long k = 0; k < n; k++) {
        MPS_TRY(s->model->accel(s->model->ctx, core, t + (mps_real)k * h, x, v, s->a_int));
        mps_real fm = ((mps_real)k + 0.5) / (mps_real)n; /* the load at mid-sub-step: exact impulse of a linear load */
        for (size_t d = 0; d < nd; d++) {
            v[d] += h * (s->a_int[d] + load_at(L, d, fm));
            x[d] += h * v[d];
        }
        MPS_TRY(constrain(s, core, t + (mps_real)(k + 1) * h, x, v));
    }
    s->cache_valid = 0;
    return MPS_OK;
}

mps_status sy_advance(sy_state *s, mps_core *core, mps_real t, mps_real dt, mps_real *pos, mps_real *vel,
                      const mps_real *aext0, const mps_real *aext1)
{
    sy_load L = {aext0 ? aext0 : aext1, aext1};
    if (!s->model) {
        advance_free(s, dt, pos, vel, L);
        return MPS_OK;
    }
    long n = sy_substeps(s, core, dt);
    mps_real h = dt / (mps_real)n;
    s->substeps = n;
    return s->scheme == SY_VERLET ? advance_verlet(s, core, t, h, n, pos, vel, L)
                                  : advance_euler(s, core, t, h, n, pos, vel, L);
}
