#include "mock_model.h"

#include <string.h>

static mps_status mock_accel(void *ctx, mps_core *core, mps_real t, const mps_real *pos,
                             const mps_real *vel, mps_real *acc)
{
    mock_model *m = ctx;
    (void)core, (void)t, (void)vel;
    m->accel_calls++;
    for (size_t i = 0; i < m->n; ++i) {
        double a = 0.0;
        for (size_t j = 0; j < m->n; ++j)
            a -= m->K[i * m->n + j] * (pos[j] - m->X[j]);
        double u = pos[i] - m->X[i];
        acc[i] = a - m->eps * u * u * u;
    }
    return MPS_OK;
}

/* CSC of d acc / d pos: the nonzeros of -K plus the cubic term's diagonal. */
static mps_status mock_jacobian(void *ctx, mps_core *core, mps_real t, const mps_real *pos,
                                mps_index **colptr, mps_index **rowidx, mps_real **values)
{
    mock_model *m = ctx;
    (void)core, (void)t;
    m->jac_calls++;
    size_t n = m->n, q = 0;
    mps_index *cp = mps_alloc((n + 1) * sizeof *cp);
    mps_index *ri = mps_alloc(n * n * sizeof *ri);
    mps_real *v = mps_alloc(n * n * sizeof *v);
    if (!cp || !ri || !v)
        return MPS_ERR_INTERNAL;
    for (size_t c = 0; c < n; ++c) {
        cp[c] = (mps_index)q;
        for (size_t r = 0; r < n; ++r) {
            double u = pos[r] - m->X[r];
            double a = -m->K[r * n + c] - (r == c ? 3.0 * m->eps * u * u : 0.0);
            if (a != 0.0) {
                ri[q] = (mps_index)r;
                v[q++] = a;
            }
        }
    }
    cp[n] = (mps_index)q;
    *colptr = cp;
    *rowidx = ri;
    *values = v;
    return MPS_OK;
}

static mps_status mock_constrain(void *ctx, mps_core *core, mps_real t, mps_real *pos, mps_real *vel)
{
    mock_model *m = ctx;
    (void)core, (void)t;
    for (size_t i = 0; i < m->n; ++i)
        if (m->mask[i]) {
            pos[i] = m->X[i];
            vel[i] = 0.0;
        }
    return MPS_OK;
}

static const uint8_t *mock_mask(void *ctx) { return ((mock_model *)ctx)->mask; }

mock_model *mock_create(size_t ns)
{
    mock_model *m = mps_alloc(sizeof *m);
    m->n = 2 * ns;
    m->X = mps_alloc(m->n * sizeof *m->X);
    m->K = mps_alloc(m->n * m->n * sizeof *m->K);
    m->mask = mps_alloc(m->n);
    m->iface = (mps_solid_model){.ctx = m, .ns = ns, .accel = mock_accel, .jacobian = mock_jacobian,
                                 .constrain = mock_constrain, .constrained_mask = mock_mask};
    return m;
}

void mock_destroy(mock_model *m)
{
    mps_free(m->X);
    mps_free(m->K);
    mps_free(m->mask);
    mps_free(m);
}

void mock_spring(mock_model *m, int a, int b, double w2)
{
    size_t n = m->n;
    m->K[(size_t)a * n + (size_t)a] += w2;
    if (b >= 0) {
        m->K[(size_t)b * n + (size_t)b] += w2;
        m->K[(size_t)a * n + (size_t)b] -= w2;
        m->K[(size_t)b * n + (size_t)a] -= w2;
    }
}

void mock_without_jacobian(mock_model *m) { m->iface.jacobian = NULL; }
