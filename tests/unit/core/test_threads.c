/* The thread guard's rule (core/src/threads.h): fewer threads while the process's threads wait
 * for a core, the configured count again once cores are idle, with a back-off that doubles when
 * a try with more threads meets the other jobs again. The readings are those measured on the
 * project's 2-core machine (threads.c): two spinning threads beside one busy job wait 0.5-0.7
 * threads' worth of a window, an idle machine ~0.01; a free core reads 0.9-1.0 idle. */
#include <math.h>
#include <stdio.h>

#include "threads.h"

#include "check.h"

static int decide(const mps_thread_guard *g, double delay, double idle, double t)
{
    mps_guard_reading r = {MPS_GUARD_WINDOW, delay * MPS_GUARD_WINDOW, idle * MPS_GUARD_WINDOW};
    return mps_thread_guard_decide(g, &r, t);
}

static void two_threads_beside_a_job(void)
{
    mps_thread_guard g;
    mps_thread_guard_start(&g, true, 2, 0.0);
    g.on = true; /* the rule alone, whatever this machine's counters */
    CHECK(decide(&g, 0.01, 0.0, 0.1) == 2, "idle machine: keep 2");
    CHECK(decide(&g, 0.6, 0.0, 0.1) == 1, "2 threads waiting 0.6: 1 thread");
    mps_thread_guard_apply(&g, 1, 0.1);
    CHECK(g.reductions == 1 && g.fewest == 1, "reduction booked");
    CHECK(decide(&g, 0.0, 1.0, 0.5) == 1, "a free core before the back-off (%g s): keep 1", g.backoff);
    CHECK(decide(&g, 0.0, 0.3, 1.2) == 1, "0.3 idle cores: keep 1");
    CHECK(decide(&g, 0.0, 0.95, 1.2) == 2, "a free core after the back-off: 2 again");
    mps_thread_guard_apply(&g, 2, 1.2);
    /* the job is still there: back within PREMATURE of the increase, the back-off doubles */
    double b0 = g.backoff;
    mps_thread_guard_apply(&g, 1, 1.4);
    CHECK(fabs(g.backoff - 2.0 * b0) < 1e-12, "premature increase: back-off %g, expected %g", g.backoff, 2 * b0);
    CHECK(decide(&g, 0.0, 1.0, 1.4 + b0 + 0.1) == 1, "doubled back-off not over: keep 1");
    CHECK(decide(&g, 0.0, 1.0, 1.4 + 2 * b0 + 0.1) == 2, "doubled back-off over: 2");
    for (int k = 0; k < 20; k++) { /* the back-off is bounded */
        mps_thread_guard_apply(&g, 2, 10.0 * k);
        mps_thread_guard_apply(&g, 1, 10.0 * k + 0.1);
    }
    CHECK(g.backoff <= 64.0, "back-off bounded: %g", g.backoff);
    mps_thread_guard_apply(&g, 2, 1000.0);
    mps_thread_guard_apply(&g, 1, 1100.0); /* long after the increase: the short back-off again */
    CHECK(fabs(g.backoff - b0) < 1e-12, "late reduction: back-off %g, expected %g", g.backoff, b0);
}

static void many_threads(void)
{
    mps_thread_guard g;
    mps_thread_guard_start(&g, true, 8, 0.0);
    g.on = true;
    /* 8 threads and one busy job on 8 cores: each waits ~1/9, 0.9 threads' worth: one less */
    CHECK(decide(&g, 0.9, 0.0, 0.1) == 7, "8 threads, 0.9 waiting: %d, expected 7", decide(&g, 0.9, 0.0, 0.1));
    CHECK(decide(&g, 20.0, 0.0, 0.1) == 1, "never below 1");
    mps_thread_guard_apply(&g, 5, 0.1);
    CHECK(decide(&g, 0.0, 2.5, 5.0) == 7, "2.5 idle cores: +2 -> %d", decide(&g, 0.0, 2.5, 5.0));
    CHECK(decide(&g, 0.0, 2.7, 5.0) == 8, "2.7 idle cores (the third at 0.7 >= 0.6): +3");
    CHECK(decide(&g, 0.0, 7.0, 5.0) == 8, "never above the configured count");
}

static void off_keeps_the_count(void)
{
    mps_thread_guard g;
    mps_thread_guard_start(&g, false, 2, 0.0);
    CHECK(!g.on && decide(&g, 5.0, 0.0, 0.1) == 2, "adapt off: keep 2");
    mps_thread_guard_start(&g, true, 1, 0.0);
    CHECK(!g.on, "one thread: nothing to adapt");
    CHECK(mps_thread_guard_after_step(&g, 10.0) == 0, "one thread: no change");
}

int main(void)
{
    two_threads_beside_a_job();
    many_threads();
    off_keeps_the_count();
    if (check_failures)
        fprintf(stderr, "%d failure(s)\n", check_failures);
    return check_failures ? 1 : 0;
}
