/* Unit tests of the Newmark kernel against a mock solid.model with
 * closed-form solutions (harmonic oscillator, 2-DOF clamped chain, free fall)
 * and against an independent RK4 reference (Duffing oscillator). */
#include <math.h>
#include <string.h>

#include "check.h"
#include "mock_model.h"
#include "newmark.h"

static const double PI = 3.14159265358979323846;

static nm_params avg_accel(void)
{
    /* tol relative to length: 1e-12 m target, far below every tolerance below */
    return (nm_params){.beta = 0.25, .gamma = 0.5, .tol = 1e-10, .length = 1e-2, .max_iter = 20};
}

/* Least-squares estimate of the discrete angular frequency of a sampled
 * sinusoid: x_{n+1} + x_{n-1} = 2 cos(w dt) x_n holds exactly for
 * x_n = A cos(w n dt + phi). */
static double discrete_omega(const double *x, int n, double dt)
{
    double num = 0.0, den = 0.0;
    for (int k = 1; k < n - 1; ++k) {
        num += x[k] * (x[k + 1] + x[k - 1]);
        den += 2.0 * x[k] * x[k];
    }
    return acos(num / den) / dt;
}

/* Harmonic oscillator x'' = -w^2 x. Average-acceleration Newmark equals the
 * trapezoidal rule on (x, v): a rotation in the (w x, v) plane by
 * 2 atan(w dt / 2) per step, so (i) the numerical period is exactly
 * T_num = pi dt / atan(w dt / 2) (period error ~ (w dt)^2 / 12, second order),
 * (ii) the amplitude / energy w^2 x^2 + v^2 is conserved exactly: no numerical
 * damping. Tolerances: round-off of ~1e3 KLU solves (1e-16 each) -> 1e-11. */
static void test_oscillator(void)
{
    const double w = 2.0 * PI, A = 0.01, dt = 1.0 / 20.0;
    enum { N = 400 };
    mock_model *m = mock_create(1);
    mock_spring(m, 0, -1, w * w);
    mock_spring(m, 1, -1, 4.0 * w * w);
    nm_params p = avg_accel();
    nm_solver *s = NULL;
    mps_err e = {0};
    CHECK(nm_create(&p, 1, &m->iface, &s, &e) == MPS_OK, "create: %s", e.msg);
    double pos[2] = {A, 0.0}, vel[2] = {0.0, 2.0 * w * A}, aext[2] = {0, 0}, xs[N + 1];
    double e0x = w * w * A * A, e0y = vel[1] * vel[1], dex = 0.0, dey = 0.0, ephase = 0.0;
    const double wnum_th = 2.0 * atan(w * dt / 2.0) / dt;
    xs[0] = pos[0];
    int iters = 0;
    for (int n = 1; n <= N; ++n) {
        nm_stats st;
        CHECK(nm_step(s, NULL, (n - 1) * dt, dt, pos, vel, aext, &st, &e) == MPS_OK, "step: %s", e.msg);
        iters += st.newton_iter;
        xs[n] = pos[0];
        dex = fmax(dex, fabs((w * w * pos[0] * pos[0] + vel[0] * vel[0]) / e0x - 1.0));
        dey = fmax(dey, fabs((4 * w * w * pos[1] * pos[1] + vel[1] * vel[1]) / e0y - 1.0));
        ephase = fmax(ephase, fabs(pos[0] - A * cos(wnum_th * n * dt)));
    }
    double T_num = 2.0 * PI / discrete_omega(xs, N + 1, dt), T_th = PI * dt / atan(w * dt / 2.0);
    NOTE("oscillator: w dt = %.3f, T_num = %.12f s, theory %.12f s (exact T = 1 s, elongation %.4f%%), "
         "energy drift x %.2e y %.2e, |x - A cos(w_num t)| = %.2e, Newton iterations/step %.2f",
         w * dt, T_num, T_th, 100 * (T_th - 1.0), dex, dey, ephase, (double)iters / N);
    CHECK(fabs(T_num / T_th - 1.0) < 1e-9, "period %.12g vs Newmark theory %.12g", T_num, T_th);
    CHECK(dex < 1e-11 && dey < 1e-11, "energy not conserved: %.3g %.3g", dex, dey);
    CHECK(ephase < 1e-11 * A * N, "solution differs from the exact discrete rotation by %.3g", ephase);
    /* linear problem, exact Jacobian: Newton converges in one solve */
    CHECK(iters == N, "linear problem needed %d Newton solves in %d steps", iters, N);
    nm_destroy(&s);
    mock_destroy(m);
}

/* Chain: particle 0 clamped, springs 0-1 and 1-2 along x (w0^2), y DOFs free
 * of springs and at rest. Normal modes of K = w0^2 [[2,-1],[-1,1]]:
 * l = (3 -+ sqrt 5)/2. Returns the max error of u2 against the closed form. */
static double chain_error(double dt, double t_end, int *clamp_ok)
{
    const double w0 = 2.0 * PI, U = 0.01;
    mock_model *m = mock_create(3);
    m->X[0] = 0.0, m->X[2] = 0.1, m->X[4] = 0.2;
    mock_spring(m, 0, 2, w0 * w0);
    mock_spring(m, 2, 4, w0 * w0);
    m->mask[0] = m->mask[1] = 1;
    nm_params p = avg_accel();
    nm_solver *s = NULL;
    mps_err e = {0};
    CHECK(nm_create(&p, 3, &m->iface, &s, &e) == MPS_OK, "create: %s", e.msg);
    double pos[6] = {0.0, 0.0, 0.1, 0.0, 0.2 + U, 0.0}, vel[6] = {0}, aext[6] = {0};
    double l1 = (3.0 - sqrt(5.0)) / 2.0, l2 = (3.0 + sqrt(5.0)) / 2.0, c1 = U / (l2 - l1);
    double err = 0.0;
    int nsteps = (int)lround(t_end / dt);
    *clamp_ok = 1;
    for (int n = 1; n <= nsteps; ++n) {
        nm_stats st;
        CHECK(nm_step(s, NULL, (n - 1) * dt, dt, pos, vel, aext, &st, &e) == MPS_OK, "step: %s", e.msg);
        double t = n * dt;
        double u2 = c1 * (2.0 - l1) * cos(sqrt(l1) * w0 * t) - c1 * (2.0 - l2) * cos(sqrt(l2) * w0 * t);
        err = fmax(err, fabs(pos[4] - 0.2 - u2));
        *clamp_ok &= pos[0] == 0.0 && pos[1] == 0.0 && vel[0] == 0.0 && vel[1] == 0.0 &&
                     pos[3] == 0.0 && pos[5] == 0.0;
    }
    nm_destroy(&s);
    mock_destroy(m);
    return err;
}

/* Second order: halving dt divides the (phase-dominated) error by 4; the next
 * term is O((w dt)^2) relative, < 2% at w dt <= 0.1, so [3.7, 4.3]. */
static void test_chain_order(void)
{
    int ok1, ok2;
    double e1 = chain_error(0.01, 2.0, &ok1), e2 = chain_error(0.005, 2.0, &ok2);
    NOTE("chain: max error dt=0.01: %.3e m, dt=0.005: %.3e m, ratio %.3f", e1, e2, e1 / e2);
    CHECK(e1 / e2 > 3.7 && e1 / e2 < 4.3, "convergence ratio %.3f, expected 4 (second order)", e1 / e2);
    /* bound from the relative frequency error (w dt)^2/12 of the fast mode,
     * accumulated over t_end = 2 s, amplitude U = 0.01 m, x2 for both modes */
    double wf = sqrt((3.0 + sqrt(5.0)) / 2.0) * 2.0 * PI;
    double bound = 2.0 * 0.01 * wf * 2.0 * pow(wf * 0.01, 2) / 12.0;
    CHECK(e1 < bound, "error %.3g above the phase-error bound %.3g", e1, bound);
    CHECK(ok1 && ok2, "clamped DOFs moved or untouched y DOFs drifted");
}

/* Free particles (no model), constant load: Newmark is exact for constant
 * acceleration (x = x0 + v0 t + g t^2 / 2): round-off only. */
static void test_free_fall(void)
{
    nm_params p = avg_accel();
    nm_solver *s = NULL;
    mps_err e = {0};
    CHECK(nm_create(&p, 1, NULL, &s, &e) == MPS_OK, "create: %s", e.msg);
    double pos[2] = {0.0, 1.0}, vel[2] = {1.0, 2.0}, aext[2] = {0.0, -9.81}, dt = 0.01;
    for (int n = 0; n < 50; ++n) {
        nm_stats st;
        CHECK(nm_step(s, NULL, n * dt, dt, pos, vel, aext, &st, &e) == MPS_OK, "step: %s", e.msg);
    }
    double t = 0.5, ye = 1.0 + 2.0 * t - 0.5 * 9.81 * t * t;
    NOTE("free fall: x err %.2e, y err %.2e, vy err %.2e", pos[0] - t, pos[1] - ye, vel[1] - (2.0 - 9.81 * t));
    CHECK(fabs(pos[0] - t) < 1e-12 && fabs(pos[1] - ye) < 1e-12 && fabs(vel[1] - (2.0 - 9.81 * t)) < 1e-12,
          "free fall not exact");
    nm_destroy(&s);
}

/* Duffing x'' = -w^2 x - eps x^3 (cubic as strong as the linear term at
 * the amplitude). Reference: classical RK4 with 200x smaller steps (error
 * ~1e-14, far below the Newmark error). */
static void duffing_ref(double w, double eps, double A, double t_end, double *x_out)
{
    int n = 200000;
    double h = t_end / n, x = A, v = 0.0;
    for (int k = 0; k < n; ++k) {
#define ACC(xx) (-w * w * (xx) - eps * (xx) * (xx) * (xx))
        double k1x = v, k1v = ACC(x);
        double k2x = v + 0.5 * h * k1v, k2v = ACC(x + 0.5 * h * k1x);
        double k3x = v + 0.5 * h * k2v, k3v = ACC(x + 0.5 * h * k2x);
        double k4x = v + h * k3v, k4v = ACC(x + h * k3x);
#undef ACC
        x += h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
        v += h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    }
    *x_out = x;
}

static double duffing_run(bool modified, double dt, double t_end, int *max_it, double *mean_it)
{
    const double w = 2.0 * PI, A = 0.1, eps = w * w / (A * A);
    mock_model *m = mock_create(1);
    mock_spring(m, 0, -1, w * w);
    m->eps = eps;
    nm_params p = avg_accel();
    p.modified = modified;
    nm_solver *s = NULL;
    mps_err e = {0};
    CHECK(nm_create(&p, 1, &m->iface, &s, &e) == MPS_OK, "create: %s", e.msg);
    double pos[2] = {A, 0.0}, vel[2] = {0}, aext[2] = {0};
    int n = (int)lround(t_end / dt), total = 0;
    *max_it = 0;
    for (int k = 0; k < n; ++k) {
        nm_stats st;
        CHECK(nm_step(s, NULL, k * dt, dt, pos, vel, aext, &st, &e) == MPS_OK, "step: %s", e.msg);
        total += st.newton_iter;
        *max_it = st.newton_iter > *max_it ? st.newton_iter : *max_it;
    }
    *mean_it = (double)total / n;
    nm_destroy(&s);
    mock_destroy(m);
    return pos[0];
}

static void test_duffing(void)
{
    const double w = 2.0 * PI, A = 0.1, t_end = 1.0;
    double xref;
    duffing_ref(w, w * w / (A * A), A, t_end, &xref);
    int mi1, mi2, mim;
    double it1, it2, itm;
    double x1 = duffing_run(false, 0.01, t_end, &mi1, &it1);
    double x2 = duffing_run(false, 0.005, t_end, &mi2, &it2);
    double xm = duffing_run(true, 0.01, t_end, &mim, &itm);
    double e1 = fabs(x1 - xref), e2 = fabs(x2 - xref);
    NOTE("duffing: err dt=0.01 %.3e, dt=0.005 %.3e (ratio %.2f); Newton iterations/step full %.2f "
         "(max %d), modified %.2f (max %d); full vs modified %.1e m",
         e1, e2, e1 / e2, it1, mi1, itm, mim, fabs(x1 - xm));
    /* second order also for the nonlinear problem; wider band than the
     * linear case since the error at one instant mixes phase and amplitude */
    CHECK(e1 / e2 > 3.5 && e1 / e2 < 4.5, "Duffing convergence ratio %.2f, expected ~4", e1 / e2);
    /* Newton is quadratic from an O(dt^2) predictor: 1e-12 m within a few iterations */
    CHECK(mi1 <= 5 && it1 <= 4.0, "full Newton too slow: mean %.2f max %d", it1, mi1);
    CHECK(itm >= it1, "modified Newton cannot need fewer iterations than full (%.2f < %.2f)", itm, it1);
    /* both converge to the same discrete solution within the Newton target (1e-12 m per step, 100 steps) */
    CHECK(fabs(x1 - xm) < 1e-9, "full and modified Newton disagree by %.3g m", fabs(x1 - xm));
}

/* Non-convergence is a numerical failure with a diagnosis, not a silent step. */
static void test_newton_failure(void)
{
    const double w = 2.0 * PI, A = 0.1;
    mock_model *m = mock_create(1);
    mock_spring(m, 0, -1, w * w);
    m->eps = 100.0 * w * w / (A * A);
    nm_params p = avg_accel();
    p.max_iter = 2;
    p.tol = 1e-14;
    nm_solver *s = NULL;
    mps_err e = {0};
    CHECK(nm_create(&p, 1, &m->iface, &s, &e) == MPS_OK, "create: %s", e.msg);
    double pos[2] = {A, 0.0}, vel[2] = {0}, aext[2] = {0};
    nm_stats st;
    mps_status rc = nm_step(s, NULL, 0.0, 0.2, pos, vel, aext, &st, &e);
    NOTE("newton failure message: %s", e.msg);
    CHECK(rc == MPS_ERR_NUMERIC, "expected MPS_ERR_NUMERIC, got %d", rc);
    CHECK(strstr(e.msg, "Newton did not converge") && strstr(e.msg, "dt_max"), "message lacks diagnosis");
    nm_destroy(&s);
    mock_destroy(m);
}

/* Parameter ranges: unconditional stability iff 2 beta >= gamma >= 1/2. */
static void test_params(void)
{
    char why[512];
    nm_params p = avg_accel();
    CHECK(nm_params_check(&p, why, sizeof why) == MPS_OK, "average acceleration refused: %s", why);
    p.gamma = 0.45;
    CHECK(nm_params_check(&p, why, sizeof why) == MPS_ERR_INPUT, "gamma < 1/2 accepted");
    p.gamma = 0.5, p.beta = 0.2;
    CHECK(nm_params_check(&p, why, sizeof why) == MPS_ERR_INPUT && strstr(why, "2 beta >= gamma"),
          "conditionally stable beta accepted or message unclear: %s", why);
    p.gamma = 0.6, p.beta = 0.3025;
    CHECK(nm_params_check(&p, why, sizeof why) == MPS_OK, "damped Newmark refused: %s", why);
    mock_model *m = mock_create(1);
    mock_without_jacobian(m);
    nm_solver *s = NULL;
    mps_err e = {0};
    p = avg_accel();
    CHECK(nm_create(&p, 1, &m->iface, &s, &e) == MPS_ERR_INPUT && strstr(e.msg, "spgmr"),
          "model without Jacobian: %s", e.msg);
    nm_destroy(&s);
    mock_destroy(m);
}

/* gamma > 1/2 damps: algorithmic damping ratio xi ~ (gamma - 1/2) W / 2 at
 * W = w dt (Hughes 1987, sec. 9.3), so after 5 periods the energy ratio is
 * ~exp(-2 xi w t) = exp(-0.99) = 0.37; accept [0.25, 0.5] (leading-order formula). */
static void test_damped_variant(void)
{
    const double w = 2.0 * PI, dt = 0.05;
    mock_model *m = mock_create(1);
    mock_spring(m, 0, -1, w * w);
    nm_params p = avg_accel();
    p.gamma = 0.6, p.beta = 0.3025;
    nm_solver *s = NULL;
    mps_err e = {0};
    CHECK(nm_create(&p, 1, &m->iface, &s, &e) == MPS_OK, "create: %s", e.msg);
    double pos[2] = {0.01, 0}, vel[2] = {0}, aext[2] = {0}, e0 = w * w * 1e-4, eprev = e0;
    int monotone = 1;
    for (int n = 0; n < 100; ++n) {
        nm_stats st;
        nm_step(s, NULL, n * dt, dt, pos, vel, aext, &st, &e);
        double en = w * w * pos[0] * pos[0] + vel[0] * vel[0];
        monotone &= en <= eprev * (1 + 1e-12);
        eprev = en;
    }
    NOTE("damped Newmark (gamma 0.6): energy ratio after 5 periods %.3f", eprev / e0);
    CHECK(monotone && eprev / e0 > 0.25 && eprev / e0 < 0.5, "energy ratio %.3f", eprev / e0);
    nm_destroy(&s);
    mock_destroy(m);
}

int main(void)
{
    test_oscillator();
    test_chain_order();
    test_free_fall();
    test_duffing();
    test_newton_failure();
    test_params();
    test_damped_variant();
    if (check_failures)
        fprintf(stderr, "%d check(s) failed\n", check_failures);
    return check_failures ? 1 : 0;
}
