/* mpsfsi — command-line interface. The only place that decides exit codes:
 * 0 ok (also after a clean stop on SIGINT/SIGTERM, with a checkpoint written),
 * 1 numerical failure, 2 bad input, 3 I/O or internal error. */
#include <malloc.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cfg.h"
#include "loader.h"
#include "mps_build_config.h"
#include "mpsfsi/mpsfsi.h"
#include "run.h"
#include "schema.h"

static const char usage[] =
    "usage:\n"
    "  mpsfsi run SCENE.ini [--out DIR] [--set section.key=value ...] [--restart FILE] [--quiet]\n"
    "  mpsfsi check SCENE.ini [--set section.key=value ...]   validate, build the scene, print the resolved config\n"
    "  mpsfsi plugins                                          list the plugins found\n"
    "  mpsfsi describe KIND.NAME | core | --markdown           parameter schemas with help\n"
    "  mpsfsi --version | --help\n"
    "exit codes: 0 ok, 1 numerical failure, 2 bad input, 3 I/O or internal error\n";

static int bad_usage(const char *msg, const char *arg)
{
    fprintf(stderr, "mpsfsi: %s%s%s\n%s", msg, arg ? ": " : "", arg ? arg : "", usage);
    return 2;
}

static int cmd_run(int argc, char **argv, bool check_only)
{
    mps_run_opts o = {.check_only = check_only};
    const char **sets = calloc((size_t)argc + 1, sizeof *sets);
    if (!sets)
        return 3;
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        bool has_next = i + 1 < argc;
        if (strcmp(a, "--out") == 0 && has_next)
            o.outdir = argv[++i];
        else if (strcmp(a, "--set") == 0 && has_next)
            sets[o.nsets++] = argv[++i];
        else if (strcmp(a, "--restart") == 0 && has_next)
            o.restart = argv[++i];
        else if (strcmp(a, "--quiet") == 0)
            o.quiet = true;
        else if (a[0] == '-' ) {
            free(sets);
            return bad_usage("unknown option or missing value", a);
        } else if (!o.ini)
            o.ini = a;
        else {
            free(sets);
            return bad_usage("more than one scene file given", a);
        }
    }
    if (!o.ini) {
        free(sets);
        return bad_usage("no scene file given", NULL);
    }
    o.sets = sets;
    mps_err e = {0};
    mps_status st = mps_run(&o, &e);
    free(sets);
    if (st == MPS_STOP)
        fprintf(stderr, "mpsfsi: %s\n", e.msg);
    else if (st != MPS_OK)
        fprintf(stderr, "mpsfsi: %s: %s\n", mps_status_name(st), e.msg);
    return mps_status_exit_code(st);
}

static mps_status make_loader(mps_loader **l, mps_err *e)
{
    char *dirs[64];
    size_t n = mps_default_plugin_dirs(dirs, 64);
    mps_status st = mps_loader_create((const char *const *)dirs, n, l, e);
    for (size_t i = 0; i < n; i++)
        free(dirs[i]);
    return st;
}

static void print_plugin(void *u, const char *kind, const char *name, const char *path, const mps_plugin_desc *d,
                         const char *problem)
{
    (void)u;
    if (d)
        printf("%-12s %-24s %-8s %s\n%-12s %-24s %-8s   (%s)\n", kind, name, d->version, d->summary, "", "", "", path);
    else
        printf("%-12s %-24s BROKEN   %s\n", kind, name, problem ? problem : "");
}

static int cmd_plugins(void)
{
    mps_loader *l = NULL;
    mps_err e = {0};
    mps_status st = make_loader(&l, &e);
    if (st == MPS_OK) {
        printf("%-12s %-24s %-8s %s\n", "KIND", "NAME", "VERSION", "SUMMARY");
        st = mps_loader_scan(l, print_plugin, NULL, &e);
    }
    mps_loader_destroy(&l);
    if (st != MPS_OK)
        fprintf(stderr, "mpsfsi: %s\n", e.msg);
    return mps_status_exit_code(st);
}

static void describe_core_markdown(FILE *f)
{
    static const struct { const char *title; const mps_param *s; } core[] = {
        {"[simulation]", mps_schema_simulation}, {"[output]", mps_schema_output},
        {"[plugins]", mps_schema_plugins},       {"[body.NAME] (core keys)", mps_schema_body},
        {"[group.NAME]", mps_schema_group},      {"[probe.NAME]", mps_schema_probe}};
    for (size_t i = 0; i < sizeof core / sizeof core[0]; i++)
        mps_schema_markdown(core[i].title, core[i].s, f);
}

static void md_plugin(void *u, const char *kind, const char *name, const char *path, const mps_plugin_desc *d,
                      const char *problem)
{
    (void)path;
    (void)problem;
    if (!d)
        return;
    FILE *f = u;
    char title[256];
    fprintf(f, "\n## Plugin %s.%s (%s)\n\n%s\n\n", kind, name, d->version, d->summary);
    snprintf(title, sizeof title, "%s.%s: its role section", kind, name);
    if (d->params)
        mps_schema_markdown(title, d->params, f);
    for (const mps_section_decl *s = d->sections; s && s->pattern; s++) {
        snprintf(title, sizeof title, "%s.%s: [%s]%s%s", kind, name, s->pattern, s->role ? " of role " : "",
                 s->role ? s->role : "");
        mps_schema_markdown(title, s->params, f);
    }
}

static int cmd_describe(const char *what)
{
    if (strcmp(what, "core") == 0 || strcmp(what, "--markdown") == 0) {
        if (strcmp(what, "--markdown") == 0)
            printf("# mpsfsi configuration reference\n\nGenerated by `mpsfsi describe --markdown` from the "
                   "schemas in the code; do not edit by hand.\n\n## Core sections\n\n");
        describe_core_markdown(stdout);
        if (strcmp(what, "core") == 0)
            return 0;
    }
    mps_loader *l = NULL;
    mps_err e = {0};
    mps_status st = make_loader(&l, &e);
    if (st == MPS_OK && strcmp(what, "--markdown") == 0) {
        st = mps_loader_scan(l, md_plugin, stdout, &e);
    } else if (st == MPS_OK) {
        char kind[64];
        const char *dot = strchr(what, '.');
        if (!dot || dot == what || (size_t)(dot - what) >= sizeof kind) {
            mps_loader_destroy(&l);
            return bad_usage("describe takes KIND.NAME (e.g. fluid.mps), core, or --markdown", what);
        }
        memcpy(kind, what, (size_t)(dot - what));
        kind[dot - what] = '\0';
        const mps_plugin_desc *d = NULL;
        const char *path = NULL;
        st = mps_loader_load(l, kind, dot + 1, "mpsfsi describe", &d, &path, &e);
        if (st == MPS_OK)
            mps_desc_describe(d, path, stdout);
    }
    mps_loader_destroy(&l);
    if (st != MPS_OK)
        fprintf(stderr, "mpsfsi: %s\n", e.msg);
    return mps_status_exit_code(st);
}

/* BOUNDED_SPIN: how a thread of the PPE's many short parallel regions waits for the next.
 * libgomp reads its wait settings when it is loaded, before main(), so the only way to change
 * the default is to set them and start the program again; a user's own OMP_WAIT_POLICY or
 * GOMP_SPINCOUNT is left alone. Measured on the 2-core machine (docs/performance-fluid.md,
 * "Eleventh session"): libgomp's default spin (~300,000 turns) made a 0.1 s Lobovsky run 60 s
 * instead of 2.8 s as soon as another job shared the cores; passive waits (the program's
 * choice until 2026-12-15) are safe there but pay a futex sleep and wake-up at every barrier,
 * 13 % of the two-thread run on an idle machine; a spin of 100,000 turns keeps the threads
 * awake between the regions of one step. The spinning is safe only with the thread guard of
 * the run loop (core/src/threads.h), which uses fewer threads while other jobs compete for
 * the cores. */
static void prefer_bounded_openmp_spin(char **argv)
{
    if (getenv("OMP_WAIT_POLICY") || getenv("GOMP_SPINCOUNT"))
        return;
    /* Under valgrind /proc/self/exe is the valgrind tool, not this program. */
    const char *preload = getenv("LD_PRELOAD");
    if (preload && strstr(preload, "vgpreload"))
        return;
    if (setenv("GOMP_SPINCOUNT", "100000", 1) != 0)
        return;
    execv("/proc/self/exe", argv); /* returns only on failure: run with the default policy */
}

/* KEEP_FREED_MEMORY: glibc returns freed memory at the top of the heap to the kernel (and
 * serves blocks over its mmap threshold by mmap/munmap), so memory that is freed and taken
 * again every step -- CHOLMOD's factor and workspace are, as the analysis is redone for each
 * step's new pattern -- is faulted in page by page every step. On this project's machine (a
 * virtual machine, where a page fault is dear) the hydrostatic scene took 126 faults per step
 * and 0.82 s of system time per simulated second; keeping up to 256 MB of freed memory in the
 * process: 1.2 faults per step, 30 % less wall time (docs/performance-fluid.md, "CHOLMOD"). */
static void keep_freed_memory(void)
{
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
    mallopt(M_TOP_PAD, 16 << 20);
}

int main(int argc, char **argv)
{
    prefer_bounded_openmp_spin(argv);
    keep_freed_memory();
    if (argc < 2)
        return bad_usage("no command given", NULL);
    const char *cmd = argv[1];
    if (strcmp(cmd, "--version") == 0) {
        printf("mpsfsi %s (plugin ABI %u.%u)\n", MPS_VERSION, MPS_ABI_MAJOR, MPS_ABI_MINOR);
        return 0;
    }
    if (strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0) {
        fputs(usage, stdout);
        return 0;
    }
    if (strcmp(cmd, "run") == 0)
        return cmd_run(argc - 2, argv + 2, false);
    if (strcmp(cmd, "check") == 0)
        return cmd_run(argc - 2, argv + 2, true);
    if (strcmp(cmd, "plugins") == 0)
        return cmd_plugins();
    if (strcmp(cmd, "describe") == 0)
        return argc > 2 ? cmd_describe(argv[2]) : bad_usage("describe needs KIND.NAME", NULL);
    return bad_usage("unknown command", cmd);
}
