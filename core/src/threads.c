/* The thread guard (threads.h): fewer OpenMP threads while other jobs compete for the cores. */
#include "threads.h"

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>
#ifdef _OPENMP
#include <omp.h>
#endif

/* A reduction when the process's threads waited for a core for more than this many threads'
 * worth of the window: two spinning threads beside one busy job wait ~2/3 (3 runnable tasks
 * on 2 cores; measured 0.5-0.7), an idle machine ~0.01 (wake-ups). */
#define DROP_DELAY 0.25
/* An increase when at least this many cores were idle over the window (/proc/stat): a free
 * core reads 0.9-1.0, a core shared by short-lived jobs (a test suite) less. */
#define RAISE_IDLE 0.6
/* Wall time at a reduced count before the first try with more threads; doubled (to at most
 * BACKOFF_MAX) each time a reduction follows an increase within PREMATURE seconds. */
#define BACKOFF_MIN 1.0
#define BACKOFF_MAX 64.0
#define PREMATURE 1.0

static bool read_delay(double *s);
static bool read_idle(double *s);

void mps_thread_guard_start(mps_thread_guard *g, bool on, int threads, double t)
{
    *g = (mps_thread_guard){.on = on && threads > 1,
                            .full = threads,
                            .current = threads,
                            .fewest = threads,
                            .mark_wall = t,
                            .changed_at = t,
                            .raised_at = -INFINITY,
                            .backoff = BACKOFF_MIN};
    if (g->on && (!read_delay(&g->mark_delay) || !read_idle(&g->mark_idle)))
        g->on = false; /* no counters (not Linux): keep the count */
}

int mps_thread_guard_decide(const mps_thread_guard *g, const mps_guard_reading *r, double t)
{
    if (!g->on || !(r->wall > 0.0))
        return g->current;
    double delay = r->delay / r->wall, idle = r->idle / r->wall;
    if (delay > DROP_DELAY && g->current > 1) {
        int n = g->current - (int)ceil(delay); /* one thread less per thread's worth of waiting */
        return n < 1 ? 1 : n;
    }
    if (g->current < g->full && t - g->changed_at >= g->backoff && idle >= RAISE_IDLE) {
        int n = g->current + (int)floor(idle + (1.0 - RAISE_IDLE));
        return n > g->full ? g->full : n;
    }
    return g->current;
}

void mps_thread_guard_apply(mps_thread_guard *g, int n, double t)
{
    if (n == g->current)
        return;
    if (n < g->current) {
        g->reductions++;
        bool premature = t - g->raised_at < PREMATURE;
        g->backoff = premature ? fmin(2.0 * g->backoff, BACKOFF_MAX) : BACKOFF_MIN;
    } else {
        g->increases++;
        g->raised_at = t;
    }
    g->current = n;
    g->changed_at = t;
    if (n < g->fewest)
        g->fewest = n;
#ifdef _OPENMP
    omp_set_num_threads(n);
#endif
}

/* Summed run-queue delay of this process's threads [s] (/proc/self/task/TID/schedstat: cpu
 * time, run-queue wait, time slices, in ns). */
static bool read_delay(double *s)
{
    DIR *d = opendir("/proc/self/task");
    if (!d)
        return false;
    double sum = 0.0;
    int files = 0;
    for (struct dirent *de = readdir(d); de; de = readdir(d)) {
        if (de->d_name[0] == '.')
            continue;
        char path[64];
        snprintf(path, sizeof path, "/proc/self/task/%.20s/schedstat", de->d_name);
        FILE *f = fopen(path, "r");
        if (!f)
            continue; /* a thread that ended meanwhile */
        unsigned long long wait = 0;
        if (fscanf(f, "%*s %llu", &wait) == 1) {
            sum += 1e-9 * (double)wait;
            files++;
        }
        fclose(f);
    }
    closedir(d);
    *s = sum;
    return files > 0;
}

/* Idle time of the machine summed over its cores [s] (/proc/stat, first line: idle and iowait
 * ticks). */
static bool read_idle(double *s)
{
    FILE *f = fopen("/proc/stat", "r");
    if (!f)
        return false;
    unsigned long long idle, iowait; /* after user, nice and system */
    int got = fscanf(f, "cpu %*s %*s %*s %llu %llu", &idle, &iowait);
    fclose(f);
    long hz = sysconf(_SC_CLK_TCK);
    if (got != 2 || hz <= 0)
        return false;
    *s = (double)(idle + iowait) / (double)hz;
    return true;
}

int mps_thread_guard_after_step(mps_thread_guard *g, double t)
{
    if (!g->on || t - g->mark_wall < MPS_GUARD_WINDOW)
        return 0;
    double delay, idle;
    if (!read_delay(&delay) || !read_idle(&idle)) {
        g->on = false; /* no counters (not Linux): keep the count */
        return 0;
    }
    mps_guard_reading r = {t - g->mark_wall, delay - g->mark_delay, idle - g->mark_idle};
    if (g->current < g->full)
        g->reduced_seconds += r.wall;
    g->mark_wall = t;
    g->mark_delay = delay;
    g->mark_idle = idle;
    int before = g->current;
    mps_thread_guard_apply(g, mps_thread_guard_decide(g, &r, t), t);
    return g->current - before;
}

bool mps_openmp_waits_spin(void)
{
    const char *policy = getenv("OMP_WAIT_POLICY");
    if (policy && strcasecmp(policy, "passive") == 0)
        return false;
    const char *spin = getenv("GOMP_SPINCOUNT");
    return !(spin && strtoll(spin, NULL, 10) == 0);
}
