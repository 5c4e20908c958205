/* integrator.arkode kernel: the solid equation of motion (paper Eq. 8, load
 * held constant over the outer step) as y' = F(t, y), y = (x, v):
 *   x' = v,   v' = f(x, v) + aext,   f = model's internal acceleration,
 * integrated by ARKStep up to the outer step with adaptive internal steps.
 * Constrained DOFs (model's mask) keep v' = 0, i.e. move with the velocity the
 * model prescribed at the start of the step; the model's constrain() then snaps
 * them at the end of the step.
 *
 * State layout. ERK and DIRK+SPGMR: a ManyVector of two serial vectors made
 * with N_VMake_Serial on the solid block of the pos and vel arrays, so ARKODE
 * integrates the particle arrays in place (no copies). DIRK+KLU: SUNLinSol_KLU
 * accepts only serial/OpenMP/Pthreads vectors (it needs one contiguous array),
 * and pos and vel are two separate arrays, so one serial buffer of 4 ns holds
 * (x, v); it is copied in and out once per outer step (4 ns doubles, negligible
 * next to one sparse factorisation). */
#include "arkode_solver.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_butcher_dirk.h>
#include <arkode/arkode_butcher_erk.h>
#include <nvector/nvector_manyvector.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunlinsol/sunlinsol_spgmr.h>
#include <sunmatrix/sunmatrix_sparse.h>

struct ak_solver {
    ak_params p;
    char table[96];
    size_t ns, n; /* particles, DOFs of x (= 2 ns) */
    const mps_solid_model *model;
    mps_real *pos, *vel; /* solid block of the particle arrays */
    bool packed;         /* one serial buffer (DIRK + KLU) */
    SUNContext sun;
    N_Vector y, yx, yv;
    void *mem;
    SUNMatrix A;
    SUNLinearSolver LS;
    sunindextype jac_nnz; /* pattern size the KLU analysis was made for */
    /* per outer step, for the callbacks */
    mps_core *core;
    const mps_real *aext;
    const uint8_t *mask;
    mps_err cb_err;
    char ark_msg[512];
    double h;
    /* start time and step-size hint of the last outer step: a step repeated
     * from the same start (the coupling's interface sub-iterations) takes the
     * same hint, so every pass is the same map of the load (NaN: no step yet) */
    double t_start, h_start;
};

static const char erk_examples[] =
    "ARKODE_HEUN_EULER_2_1_2, ARKODE_BOGACKI_SHAMPINE_4_2_3, ARKODE_ZONNEVELD_5_3_4, "
    "ARKODE_DORMAND_PRINCE_7_4_5, ARKODE_CASH_KARP_6_4_5, ARKODE_VERNER_8_5_6, ARKODE_FEHLBERG_13_7_8";
static const char dirk_examples[] =
    "ARKODE_SDIRK_2_1_2, ARKODE_BILLINGTON_3_3_2, ARKODE_TRBDF2_3_3_2, ARKODE_KVAERNO_4_2_3, "
    "ARKODE_SDIRK_5_3_4, ARKODE_KVAERNO_5_3_4, ARKODE_KVAERNO_7_4_5, ARKODE_ARK548L2SA_DIRK_8_4_5";

/* The table names of SUNDIALS 6.4 (arkode_butcher_erk.h, arkode_butcher_dirk.h).
 * Checked here first because ARKODE's own lookup prints to stderr for an
 * unknown name before our message. */
static const char *const erk_names[] = {
    "ARKODE_HEUN_EULER_2_1_2", "ARKODE_BOGACKI_SHAMPINE_4_2_3", "ARKODE_ARK324L2SA_ERK_4_2_3",
    "ARKODE_ZONNEVELD_5_3_4", "ARKODE_ARK436L2SA_ERK_6_3_4", "ARKODE_SAYFY_ABURUB_6_3_4",
    "ARKODE_CASH_KARP_6_4_5", "ARKODE_FEHLBERG_6_4_5", "ARKODE_DORMAND_PRINCE_7_4_5",
    "ARKODE_ARK548L2SA_ERK_8_4_5", "ARKODE_VERNER_8_5_6", "ARKODE_FEHLBERG_13_7_8",
    "ARKODE_KNOTH_WOLKE_3_3", "ARKODE_ARK437L2SA_ERK_7_3_4", "ARKODE_ARK548L2SAb_ERK_8_4_5", NULL};
static const char *const dirk_names[] = {
    "ARKODE_SDIRK_2_1_2", "ARKODE_BILLINGTON_3_3_2", "ARKODE_TRBDF2_3_3_2", "ARKODE_KVAERNO_4_2_3",
    "ARKODE_ARK324L2SA_DIRK_4_2_3", "ARKODE_CASH_5_2_4", "ARKODE_CASH_5_3_4", "ARKODE_SDIRK_5_3_4",
    "ARKODE_KVAERNO_5_3_4", "ARKODE_ARK436L2SA_DIRK_6_3_4", "ARKODE_KVAERNO_7_4_5",
    "ARKODE_ARK548L2SA_DIRK_8_4_5", "ARKODE_ARK437L2SA_DIRK_7_3_4", "ARKODE_ARK548L2SAb_DIRK_8_4_5",
    "ARKODE_ESDIRK324L2SA_4_2_3", "ARKODE_ESDIRK325L2SA_5_2_3", "ARKODE_ESDIRK32I5L2SA_5_2_3",
    "ARKODE_ESDIRK436L2SA_6_3_4", "ARKODE_ESDIRK43I6L2SA_6_3_4", "ARKODE_QESDIRK436L2SA_6_3_4",
    "ARKODE_ESDIRK437L2SA_7_3_4", "ARKODE_ESDIRK547L2SA_7_4_5", "ARKODE_ESDIRK547L2SA2_7_4_5", NULL};

static bool table_exists(ak_method m, const char *name)
{
    bool listed = false;
    for (const char *const *n = m == AK_ERK ? erk_names : dirk_names; *n && !listed; ++n)
        listed = strcmp(*n, name) == 0;
    if (!listed)
        return false;
    ARKodeButcherTable B = m == AK_ERK ? ARKodeButcherTable_LoadERKByName(name)
                                       : ARKodeButcherTable_LoadDIRKByName(name);
    if (!B)
        return false;
    ARKodeButcherTable_Free(B);
    return true;
}

static bool order_available(ak_method m, int q)
{
    /* ARKStep's default tables exist for these orders only (arkode_arkstep.h). */
    if (m == AK_ERK)
        return (q >= 2 && q <= 6) || q == 8;
    return q >= 2 && q <= 5;
}

mps_status ak_params_check(const ak_params *p, const char **which, char *why, size_t why_len)
{
    const char *kind = p->method == AK_ERK ? "ERK" : "DIRK";
    if (!(p->rtol > 0.0) || !(p->atol > 0.0)) {
        *which = p->rtol > 0.0 ? "atol" : "rtol";
        snprintf(why, why_len, "rtol and atol must be > 0 (got rtol = %g, atol = %g)", p->rtol, p->atol);
        return MPS_ERR_INPUT;
    }
    if (p->table && p->table[0]) {
        if (strlen(p->table) >= 96 || !table_exists(p->method, p->table)) {
            *which = "table";
            snprintf(why, why_len, "'%s' is not an ARKODE %s Butcher table name; %s tables include %s",
                     p->table, kind, kind, p->method == AK_ERK ? erk_examples : dirk_examples);
            return MPS_ERR_INPUT;
        }
    } else if (p->order != 0 && !order_available(p->method, p->order)) {
        *which = "order";
        snprintf(why, why_len, "ARKODE has no default %s table of order %d; allowed: %s (0: default)",
                 kind, p->order, p->method == AK_ERK ? "2, 3, 4, 5, 6, 8" : "2, 3, 4, 5");
        return MPS_ERR_INPUT;
    }
    return MPS_OK;
}

/* ---- callbacks ----------------------------------------------------------- */

static void parts(const ak_solver *s, N_Vector y, mps_real **x, mps_real **v)
{
    if (s->packed) {
        *x = N_VGetArrayPointer(y);
        *v = *x + s->n;
    } else {
        *x = N_VGetSubvectorArrayPointer_ManyVector(y, 0);
        *v = N_VGetSubvectorArrayPointer_ManyVector(y, 1);
    }
}

static int ak_rhs(realtype t, N_Vector y, N_Vector ydot, void *ud)
{
    ak_solver *s = ud;
    mps_real *x, *v, *dx, *dv;
    parts(s, y, &x, &v);
    parts(s, ydot, &dx, &dv);
    memcpy(dx, v, s->n * sizeof *dx);
    if (s->model) {
        mps_status st = s->model->accel(s->model->ctx, s->core, t, x, v, dv);
        if (st != MPS_OK) {
            mps_err_set(&s->cb_err, st, "the solid model's accel failed at t = %g s", (double)t);
            return -1; /* unrecoverable */
        }
    } else {
        memset(dv, 0, s->n * sizeof *dv);
    }
    bool finite = true;
    for (size_t k = 0; k < s->n; ++k) {
        dv[k] = (s->mask && s->mask[k]) ? 0.0 : dv[k] + s->aext[k];
        finite = finite && isfinite(dv[k]);
    }
    return finite ? 0 : 1; /* non-finite: recoverable, ARKODE retries with a smaller step */
}

static void sort_column(sunindextype *ri, realtype *rx, sunindextype len)
{
    for (sunindextype a = 1; a < len; ++a)
        for (sunindextype b = a; b > 0 && ri[b - 1] > ri[b]; --b) {
            sunindextype ti = ri[b]; ri[b] = ri[b - 1]; ri[b - 1] = ti;
            realtype tx = rx[b]; rx[b] = rx[b - 1]; rx[b - 1] = tx;
        }
}

/* dF/dy = [[0, I], [K, D]] with K = df/dx and D = df/dv (the model's
 * Jacobians; D from its numerical damping, same pattern as K, or none). Rows
 * of constrained DOFs are zero since their v' = 0. Explicit zero diagonals
 * keep the pattern of I - gamma J fixed. */
static int fill_jacobian(ak_solver *s, SUNMatrix J, const mps_index *kp, const mps_index *ki,
                         const mps_real *kx, const mps_real *dx)
{
    const sunindextype n = (sunindextype)s->n;
    sunindextype need = 3 * n + (kp ? (sunindextype)(dx ? 2 : 1) * kp[n] : 0);
    if (SUNSparseMatrix_NNZ(J) < need && SUNSparseMatrix_Reallocate(J, need) != 0)
        return -1;
    sunindextype *cp = SUNSparseMatrix_IndexPointers(J), *ri = SUNSparseMatrix_IndexValues(J);
    realtype *val = SUNSparseMatrix_Data(J);
    sunindextype q = 0;
    for (sunindextype c = 0; c < n; ++c) { /* columns of x */
        cp[c] = q;
        ri[q] = c;
        val[q++] = 0.0;
        for (mps_index k = kp ? kp[c] : 0; kp && k < kp[c + 1]; ++k) {
            if (s->mask && s->mask[ki[k]])
                continue;
            ri[q] = n + ki[k];
            val[q++] = kx[k];
        }
        sort_column(ri + cp[c], val + cp[c], q - cp[c]);
    }
    for (sunindextype c = 0; c < n; ++c) { /* columns of v */
        cp[n + c] = q;
        ri[q] = c;
        val[q++] = 1.0;
        if (!dx) {
            ri[q] = n + c;
            val[q++] = 0.0;
            continue;
        }
        for (mps_index k = kp[c]; k < kp[c + 1]; ++k) /* the pattern holds the diagonal */
            if (!(s->mask && s->mask[ki[k]]) || ki[k] == (mps_index)c) {
                ri[q] = n + ki[k];
                val[q++] = (s->mask && s->mask[ki[k]]) ? 0.0 : dx[k];
            }
        sort_column(ri + cp[n + c], val + cp[n + c], q - cp[n + c]);
    }
    cp[2 * n] = q;
    if (s->jac_nnz != 0 && q != s->jac_nnz) /* pattern changed: redo KLU's analysis */
        SUNLinSol_KLUReInit(s->LS, J, SUNSparseMatrix_NNZ(J), SUNKLU_REINIT_PARTIAL);
    s->jac_nnz = q;
    return 0;
}

/* The model's df/dv in K's pattern, or NULL (no damping). -1 on failure. */
static int damping_jacobian(ak_solver *s, realtype t, const mps_real *x, const mps_index *kp,
                            const mps_index *ki, mps_real **dx)
{
    *dx = NULL;
    if (!s->model || !s->model->jacobian_vel || !kp)
        return 0;
    mps_index *vp = NULL, *vi = NULL;
    mps_status st = s->model->jacobian_vel(s->model->ctx, s->core, t, x, &vp, &vi, dx);
    int bad = st != MPS_OK || (*dx && (memcmp(vp, kp, (s->n + 1) * sizeof *vp) ||
                                        memcmp(vi, ki, (size_t)kp[s->n] * sizeof *vi)));
    mps_free(vp);
    mps_free(vi);
    if (bad) {
        mps_err_set(&s->cb_err, st != MPS_OK ? st : MPS_ERR_INTERNAL,
                    "the solid model's damping Jacobian failed (or has another pattern than its Jacobian) at t = %g s",
                    (double)t);
        mps_free(*dx);
        *dx = NULL;
        return -1;
    }
    return 0;
}

static int ak_jac(realtype t, N_Vector y, N_Vector fy, SUNMatrix J, void *ud, N_Vector t1,
                  N_Vector t2, N_Vector t3)
{
    (void)fy, (void)t1, (void)t2, (void)t3;
    ak_solver *s = ud;
    mps_real *x, *v;
    parts(s, y, &x, &v);
    mps_index *kp = NULL, *ki = NULL;
    mps_real *kx = NULL;
    if (s->model) {
        mps_status st = s->model->jacobian(s->model->ctx, s->core, t, x, &kp, &ki, &kx);
        if (st != MPS_OK) {
            mps_err_set(&s->cb_err, st, "the solid model's Jacobian failed at t = %g s", (double)t);
            return -1;
        }
    }
    mps_real *dx = NULL;
    int rc = damping_jacobian(s, t, x, kp, ki, &dx);
    if (rc == 0)
        rc = fill_jacobian(s, J, kp, ki, kx, dx);
    mps_free(kp);
    mps_free(ki);
    mps_free(kx);
    mps_free(dx);
    return rc;
}

static void ak_errh(int code, const char *module, const char *function, char *msg, void *ud)
{
    ak_solver *s = ud;
    snprintf(s->ark_msg, sizeof s->ark_msg, "%s (%s, code %d)", msg, function, code);
    (void)module;
}

/* ---- creation ------------------------------------------------------------ */

static mps_status make_state(ak_solver *s, mps_err *e)
{
    sunindextype n = (sunindextype)s->n;
    if (s->packed) {
        s->y = N_VNew_Serial(2 * n, s->sun);
    } else {
        s->yx = N_VMake_Serial(n, s->pos, s->sun);
        s->yv = N_VMake_Serial(n, s->vel, s->sun);
        N_Vector parts_[2] = {s->yx, s->yv};
        s->y = (s->yx && s->yv) ? N_VNew_ManyVector(2, parts_, s->sun) : NULL;
    }
    if (!s->y)
        return mps_err_set(e, MPS_ERR_INTERNAL, "integrator.arkode: cannot create the state vector");
    if (s->packed) {
        memcpy(N_VGetArrayPointer(s->y), s->pos, s->n * sizeof(mps_real));
        memcpy(N_VGetArrayPointer(s->y) + s->n, s->vel, s->n * sizeof(mps_real));
    }
    return MPS_OK;
}

static mps_status set_method(ak_solver *s, mps_err *e)
{
    int rc = 0;
    if (s->table[0])
        rc = ARKStepSetTableName(s->mem, s->p.method == AK_DIRK ? s->table : "ARKODE_DIRK_NONE",
                                 s->p.method == AK_ERK ? s->table : "ARKODE_ERK_NONE");
    else if (s->p.order)
        rc = ARKStepSetOrder(s->mem, s->p.order);
    if (rc != ARK_SUCCESS)
        return mps_err_set(e, MPS_ERR_INPUT, "integrator.arkode: cannot select the method: %s", s->ark_msg);
    return MPS_OK;
}

static mps_status set_linear_solver(ak_solver *s, mps_err *e)
{
    if (s->p.linsol == AK_SPGMR) {
        s->LS = SUNLinSol_SPGMR(s->y, SUN_PREC_NONE, s->p.krylov_dim, s->sun);
        if (!s->LS || ARKStepSetLinearSolver(s->mem, s->LS, NULL) != ARK_SUCCESS)
            return mps_err_set(e, MPS_ERR_INTERNAL, "integrator.arkode: SPGMR setup failed: %s", s->ark_msg);
        return MPS_OK;
    }
    if (s->model && !s->model->jacobian)
        return mps_err_set(e, MPS_ERR_INPUT,
                           "[solid.integrator] linear_solver = klu needs the solid model's Jacobian "
                           "(solid.model offers none); use linear_solver = spgmr (matrix-free)");
    sunindextype N = 2 * (sunindextype)s->n;
    s->A = SUNSparseMatrix(N, N, 3 * (sunindextype)s->n + 1, CSC_MAT, s->sun);
    s->LS = s->A ? SUNLinSol_KLU(s->y, s->A, s->sun) : NULL;
    if (!s->LS || ARKStepSetLinearSolver(s->mem, s->LS, s->A) != ARK_SUCCESS ||
        ARKStepSetJacFn(s->mem, ak_jac) != ARK_SUCCESS)
        return mps_err_set(e, MPS_ERR_INTERNAL, "integrator.arkode: KLU setup failed: %s", s->ark_msg);
    /* ARKODE lags the Newton matrix I - gamma J (a new one every 20 steps, when
     * gamma h changes by 20% or Newton struggles). Its convergence test trusts
     * a rate estimate 'crate' carried over from earlier iterations: it stops as
     * soon as del * min(1, crate) is below the tolerance, and crate only
     * decays by 'crdown' (0.3) per iteration. A step solved with a fresh
     * matrix on a (nearly) linear solid converges in one iteration and leaves
     * crate ~ 0; on the next steps, whose lagged matrix only contracts by
     * ~ |d(gamma h)| / (gamma h), the first iterate then passes the test
     * unconverged. Measured (unit test integrators_arkode, oscillator): errors
     * of 2.1e-6 m at rtol 1e-6 and 1.3e-7 m at rtol 1e-9 (1e-9 and 1e-12 m
     * with a new matrix every step); a tighter ARKStepSetNonlinConvCoef (1e-3)
     * or a Jacobian at every setup (ARKStepSetJacEvalFrequency 1) did not
     * help, a setup at every gamma change did. With crdown = 1 crate never
     * drops below its value after the last setup (1), so every iteration is
     * judged on its own correction: the lagged matrix gives the same errors as
     * a fresh one (1.0e-9 / 1.0e-12 m) without refactorising KLU every step
     * (Gray plate, H/d0 = 6, 0.05 s: 12.9 s CPU against 20.1 s). */
    ARKStepSetNonlinCRDown(s->mem, 1.0);
    return MPS_OK;
}

static mps_status make_integrator(ak_solver *s, mps_real t0, mps_err *e)
{
    bool erk = s->p.method == AK_ERK;
    s->mem = ARKStepCreate(erk ? ak_rhs : NULL, erk ? NULL : ak_rhs, t0, s->y, s->sun);
    if (!s->mem)
        return mps_err_set(e, MPS_ERR_INTERNAL, "integrator.arkode: ARKStepCreate failed");
    ARKStepSetErrHandlerFn(s->mem, ak_errh, s);
    ARKStepSetUserData(s->mem, s);
    if (ARKStepSStolerances(s->mem, s->p.rtol, s->p.atol) != ARK_SUCCESS ||
        ARKStepSetMaxNumSteps(s->mem, s->p.max_steps) != ARK_SUCCESS)
        return mps_err_set(e, MPS_ERR_INPUT, "integrator.arkode: %s", s->ark_msg);
    MPS_TRY(set_method(s, e));
    return erk ? MPS_OK : set_linear_solver(s, e);
}

mps_status ak_create(const ak_params *p, size_t ns, const mps_solid_model *model, mps_real *pos,
                     mps_real *vel, mps_real t0, ak_solver **out, mps_err *e)
{
    const char *which = NULL;
    char why[1024];
    *out = NULL;
    if (ak_params_check(p, &which, why, sizeof why) != MPS_OK)
        return mps_err_set(e, MPS_ERR_INPUT, "[solid.integrator] %s: %s", which, why);
    if (model && model->ns != ns)
        return mps_err_set(e, MPS_ERR_INTERNAL,
                           "integrator.arkode: solid.model covers %zu particles, the solid block has %zu",
                           model->ns, ns);
    ak_solver *s = mps_alloc(sizeof *s);
    if (!s)
        return mps_err_set(e, MPS_ERR_INTERNAL, "integrator.arkode: out of memory");
    *out = s;
    s->p = *p;
    snprintf(s->table, sizeof s->table, "%s", p->table ? p->table : "");
    s->p.table = s->table;
    s->ns = ns;
    s->n = 2 * ns;
    s->model = model;
    s->t_start = NAN;
    s->pos = pos;
    s->vel = vel;
    s->packed = p->method == AK_DIRK && p->linsol == AK_KLU;
    if (SUNContext_Create(NULL, &s->sun) != 0)
        return mps_err_set(e, MPS_ERR_INTERNAL, "integrator.arkode: SUNContext_Create failed");
    MPS_TRY(make_state(s, e));
    return make_integrator(s, t0, e);
}

void ak_destroy(ak_solver **ps)
{
    if (!ps || !*ps)
        return;
    ak_solver *s = *ps;
    if (s->mem)
        ARKStepFree(&s->mem);
    if (s->LS)
        SUNLinSolFree(s->LS);
    if (s->A)
        SUNMatDestroy(s->A);
    if (s->y)
        N_VDestroy(s->y);
    if (s->yx)
        N_VDestroy(s->yx);
    if (s->yv)
        N_VDestroy(s->yv);
    if (s->sun)
        SUNContext_Free(&s->sun);
    mps_free(s);
    *ps = NULL;
}

double ak_get_h(const ak_solver *s) { return s->h; }
void ak_set_h(ak_solver *s, double h) { s->h = h; }

/* ---- stepping ------------------------------------------------------------ */

typedef struct ak_counts {
    long nst, nfe, nfi, netf, nni, nncf, nli, nje, nls;
} ak_counts;

static ak_counts read_counts(const ak_solver *s)
{
    ak_counts c = {0};
    ARKStepGetNumSteps(s->mem, &c.nst);
    ARKStepGetNumRhsEvals(s->mem, &c.nfe, &c.nfi);
    ARKStepGetNumErrTestFails(s->mem, &c.netf);
    if (s->p.method == AK_DIRK) {
        ARKStepGetNumNonlinSolvIters(s->mem, &c.nni);
        ARKStepGetNumNonlinSolvConvFails(s->mem, &c.nncf);
        ARKStepGetNumLinIters(s->mem, &c.nli);
        ARKStepGetNumJacEvals(s->mem, &c.nje);
        ARKStepGetNumLinSolvSetups(s->mem, &c.nls);
    }
    return c;
}

static void fill_stats(const ak_solver *s, ak_counts a, ak_counts b, ak_stats *st)
{
    st->steps = b.nst - a.nst;
    st->rhs_evals = (b.nfe - a.nfe) + (b.nfi - a.nfi);
    st->err_fails = b.netf - a.netf;
    st->newton_iter = b.nni - a.nni;
    st->newton_fails = b.nncf - a.nncf;
    st->lin_iter = b.nli - a.nli;
    st->jac_evals = b.nje - a.nje;
    st->lin_setups = b.nls - a.nls;
    st->hlast = s->h;
}

static mps_status evolve_failure(ak_solver *s, mps_real t, mps_real dt, int flag, mps_err *e)
{
    if (s->cb_err.status != MPS_OK && s->cb_err.status != MPS_ERR_NUMERIC)
        return mps_err_set(e, s->cb_err.status, "integrator.arkode: %s", s->cb_err.msg);
    const char *hint =
        flag == ARK_TOO_MUCH_WORK
            ? "more internal steps than max_steps: the solid is stiff for an explicit method "
              "(use method = dirk) or raise max_steps"
        : flag == ARK_CONV_FAILURE || flag == ARK_LSETUP_FAIL || flag == ARK_LSOLVE_FAIL
            ? "the Newton iteration failed repeatedly: check the model's Jacobian, try "
              "linear_solver = klu, or a smaller outer step"
        : flag == ARK_ERR_FAILURE
            ? "error test failed repeatedly: the motion is not smooth (impact, NaN) or the "
              "tolerances are too tight for double precision"
            : "see the ARKODE message";
    return mps_err_set(e, MPS_ERR_NUMERIC,
                       "integrator.arkode: ARKStepEvolve failed from t = %g s over dt = %g s with %s: "
                       "%s%s%s. Hint: %s",
                       t, dt, ARKStepGetReturnFlagName(flag), s->ark_msg,
                       s->cb_err.status ? "; " : "", s->cb_err.msg, hint);
}

mps_status ak_step(ak_solver *s, mps_core *core, mps_real t, mps_real dt, const mps_real *aext,
                   ak_stats *st, mps_err *e)
{
    s->core = core;
    s->aext = aext;
    s->mask = s->model && s->model->constrained_mask ? s->model->constrained_mask(s->model->ctx) : NULL;
    mps_err_clear(&s->cb_err);
    s->ark_msg[0] = '\0';
    mps_real *yd = s->packed ? N_VGetArrayPointer(s->y) : NULL;
    if (yd) {
        memcpy(yd, s->pos, s->n * sizeof *yd);
        memcpy(yd + s->n, s->vel, s->n * sizeof *yd);
    }
    /* The load and the constrained values jump between outer steps: restart
     * the method there, keeping the last internal step size as the first guess. */
    ARKStepReset(s->mem, t, s->y);
    if (t == s->t_start)
        s->h = s->h_start;
    s->t_start = t, s->h_start = s->h;
    ARKStepSetInitStep(s->mem, s->h > 0.0 ? fmin(s->h, dt) : 0.0);
    ARKStepSetStopTime(s->mem, t + dt);
    ak_counts c0 = read_counts(s);
    realtype tret = t;
    int flag = ARKStepEvolve(s->mem, t + dt, s->y, &tret, ARK_NORMAL);
    if (flag < 0)
        return evolve_failure(s, t, dt, flag, e);
    if (yd) {
        memcpy(s->pos, yd, s->n * sizeof *yd);
        memcpy(s->vel, yd + s->n, s->n * sizeof *yd);
    }
    realtype h = 0.0;
    ARKStepGetCurrentStep(s->mem, &h);
    s->h = h;
    fill_stats(s, c0, read_counts(s), st);
    if (s->model && s->model->constrain)
        MPS_TRY(s->model->constrain(s->model->ctx, core, t + dt, s->pos, s->vel));
    return MPS_OK;
}
