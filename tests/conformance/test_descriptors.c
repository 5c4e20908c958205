/* Conformance, part 1: every plugin in the given folder has a valid descriptor.
 * For each one: the loader's ABI checks pass; kind/name/version/summary/license
 * are set; every schema (role section and extra sections) is self-consistent
 * (defaults parse and lie in range, choices non-empty, help text present);
 * hooks name valid stages and functions; field declarations are complete;
 * create and destroy exist. One generic suite for all plugins of all kinds. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cfg.h"
#include "loader.h"

typedef struct tally {
    int plugins, fails;
} tally;

static void fail(tally *t, const char *path, const char *what)
{
    fprintf(stderr, "FAIL %s: %s\n", path, what);
    t->fails++;
}

static void check_schema(tally *t, const char *path, const mps_param *s, const char *owner)
{
    mps_err e = {0};
    if (s && mps_schema_check(s, owner, &e) != MPS_OK)
        fail(t, path, e.msg);
    for (const mps_param *p = s; p && p->key; p++)
        if (!p->help || !*p->help)
            fail(t, path, "a parameter has no help text (docs/config.md is generated from it)");
}

static void check_hooks(tally *t, const char *path, const mps_plugin_desc *d)
{
    int n = 0;
    for (const mps_hook *h = d->hooks; h && h->fn; h++, n++)
        if ((unsigned)h->stage >= MPS_STAGE_COUNT)
            fail(t, path, "hook with an invalid stage");
    if (n == 0)
        fail(t, path, "no hooks: the plugin would never run");
}

static void check_fields(tally *t, const char *path, const mps_plugin_desc *d)
{
    for (const mps_field_decl *f = d->fields; f && f->name; f++) {
        if (f->ncomp < 1 || f->ncomp > 16)
            fail(t, path, "field declaration with ncomp outside 1..16");
        if (!(f->access & (MPS_READ | MPS_WRITE | MPS_CREATE)))
            fail(t, path, "field declaration without access flags");
    }
}

static void visit(void *u, const char *kind, const char *name, const char *path, const mps_plugin_desc *d,
                  const char *problem)
{
    tally *t = u;
    t->plugins++;
    if (!d) {
        fail(t, path, problem ? problem : "cannot be loaded");
        return;
    }
    mps_err e = {0};
    if (mps_desc_check(d, path, &e) != MPS_OK)
        fail(t, path, e.msg);
    if (strcmp(d->kind, kind) || strcmp(d->name, name))
        fail(t, path, "descriptor kind/name differ from the file name");
    if (!d->version || !*d->version || !d->summary || !*d->summary || !d->license || !*d->license)
        fail(t, path, "version, summary and license must be set");
    if (!d->create || !d->destroy)
        fail(t, path, "create and destroy are required");
    char owner[256];
    snprintf(owner, sizeof owner, "%s.%s", kind, name);
    check_schema(t, path, d->params, owner);
    for (const mps_section_decl *s = d->sections; s && s->pattern; s++)
        check_schema(t, path, s->params, owner);
    check_hooks(t, path, d);
    check_fields(t, path, d);
    printf("checked %s.%s %s\n", kind, name, d->version);
}

int main(int argc, char **argv)
{
    if (argc < 2 || argc > 3) {
        fprintf(stderr, "usage: %s PLUGIN_DIR [MIN_PLUGINS]\n", argv[0]);
        return 2;
    }
    int min_plugins = argc == 3 ? atoi(argv[2]) : 1;
    const char *dirs[1] = {argv[1]};
    mps_loader *l = NULL;
    mps_err e = {0};
    tally t = {0};
    if (mps_loader_create(dirs, 1, &l, &e) != MPS_OK || mps_loader_scan(l, visit, &t, &e) != MPS_OK) {
        fprintf(stderr, "FAIL: %s\n", e.msg);
        return 1;
    }
    mps_loader_destroy(&l);
    if (t.plugins < min_plugins)
        fail(&t, argv[1], "fewer plugins found than expected: the scan itself is broken");
    printf("%d plugins, %d failures\n", t.plugins, t.fails);
    return t.fails ? 1 : 0;
}
