/* Internal: the thread guard. With spinning OpenMP waits (the mpsfsi program's default since
 * 2026-12-15), two threads are 1.15x faster than passive waits on an idle 2-core machine and
 * 9x slower than one thread as soon as another job shares the cores: a waiting thread then
 * spins on a core the job needs, and every barrier costs a scheduler time slice
 * (docs/performance-fluid.md, "Eleventh session"). The guard watches the run-queue delay of the
 * process's threads and uses fewer threads while other jobs compete, the configured count
 * again once cores are idle. Results do not depend on the thread count, so neither do they on
 * the guard. */
#ifndef MPS_THREADS_H
#define MPS_THREADS_H

#include <stdbool.h>

typedef struct mps_thread_guard {
    bool on;
    int full;         /* the configured count */
    int current;      /* in use now */
    double mark_wall; /* start of the current window: wall time [s] */
    double mark_delay; /* ... the threads' summed run-queue delay [s] */
    double mark_idle;  /* ... the machine's idle time, summed over its cores [s] */
    double changed_at; /* wall time of the last change of the count */
    double raised_at;  /* wall time of the last increase (-inf: none) */
    double backoff;    /* wall seconds at a reduced count before trying more threads */
    long reductions, increases;
    double reduced_seconds; /* wall time run with fewer than full threads */
    int fewest;
} mps_thread_guard;

/* One window's readings [s]: its wall time, the summed run-queue delay of this process's
 * threads over it, and the machine's idle time summed over its cores (the rule divides both by
 * the wall time: threads' worth of waiting for a core, idle cores). */
typedef struct mps_guard_reading {
    double wall, delay, idle;
} mps_guard_reading;

/* The length of a window [s]; the rule's thresholds are in threads.c. */
#define MPS_GUARD_WINDOW 0.1

/* Starts the guard for `threads` (> 1 to do anything) at wall time t; on = false keeps the count. */
void mps_thread_guard_start(mps_thread_guard *g, bool on, int threads, double t);

/* The count the guard moves to after a window with reading r ending at wall time t (the
 * current count when nothing changes). Pure: the rule, for tests. */
int mps_thread_guard_decide(const mps_thread_guard *g, const mps_guard_reading *r, double t);

/* After a step: at the end of a window, read the counters, decide, and apply the count
 * (omp_set_num_threads). Returns the change (0: none) for the caller's message. */
int mps_thread_guard_after_step(mps_thread_guard *g, double t);

/* Books a change to count n at wall time t (used by after_step; exposed for tests). */
void mps_thread_guard_apply(mps_thread_guard *g, int n, double t);

/* Whether the OpenMP waits spin: OMP_WAIT_POLICY is not "passive" (the mpsfsi program bounds
 * the spin with GOMP_SPINCOUNT unless the user chose a policy). */
bool mps_openmp_waits_spin(void);

#endif
