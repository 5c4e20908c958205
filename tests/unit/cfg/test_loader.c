/* Unit tests of the plugin loader (loader.c): it loads a sound plugin once, and
 * refuses each kind of broken or ambiguous plugin with a message that names
 * the file, the plugin and both ABI versions (plugin.h's ABI rules).
 * argv[1]: folder of the cfgtest_*.so test plugins; argv[2]: folder holding a
 * second cfgtest_good.so. */
#include <stdlib.h>

#include "check.h"
#include "loader.h"

static const char *dir, *dup_dir;
static char abi_now[32], abi_major_next[32], abi_minor_next[32];

static mps_loader *make(const char *const *dirs, size_t n)
{
    mps_loader *l = NULL;
    mps_err e = {0};
    CHECK(mps_loader_create(dirs, n, &l, &e) == MPS_OK);
    return l;
}

/* Loading cfgtest.NAME from the main folder must fail with st; returns the message in e. */
static void refused(const char *name, mps_status st, mps_err *e)
{
    mps_loader *l = make(&dir, 1);
    const mps_plugin_desc *d = (const mps_plugin_desc *)1;
    const char *path = "x";
    mps_err_clear(e);
    CHECK(mps_loader_load(l, "cfgtest", name, NULL, &d, &path, e) == st);
    CHECK(d == NULL && path == NULL);
    char file[512];
    snprintf(file, sizeof file, "%s/cfgtest_%s.so", dir, name);
    if (st != MPS_OK)
        CHECK_HAS(e->msg, file); /* every refusal names the file */
    mps_loader_destroy(&l);
    CHECK(l == NULL);
}

static void test_good(void)
{
    mps_loader *l = make(&dir, 1);
    mps_err e = {0};
    const mps_plugin_desc *d = NULL, *d2 = NULL;
    const char *path = NULL, *path2 = NULL;
    CHECK(mps_loader_load(l, "cfgtest", "good", "scene.ini: [x] type", &d, &path, &e) == MPS_OK);
    if (e.status)
        fprintf(stderr, "%s\n", e.msg);
    CHECK(d != NULL);
    if (!d) {
        mps_loader_destroy(&l);
        return;
    }
    CHECK(strcmp(d->kind, "cfgtest") == 0 && strcmp(d->name, "good") == 0);
    CHECK(d->abi_major == MPS_ABI_MAJOR && d->desc_size == sizeof(mps_plugin_desc));
    CHECK_HAS(path, "/cfgtest_good.so");
    /* A second request returns the same, already loaded descriptor. */
    CHECK(mps_loader_load(l, "cfgtest", "good", NULL, &d2, &path2, &e) == MPS_OK);
    CHECK(d2 == d && path2 == path);
    CHECK(mps_desc_check(d, path, &e) == MPS_OK);

    char out[8192];
    FILE *f = fmemopen(out, sizeof out, "w");
    mps_desc_describe(d, path, f);
    fclose(f);
    CHECK_HAS(out, "cfgtest.good 0.0.1 (MIT) — loader unit-test plugin");
    CHECK_HAS(out, "gain <1> real [0, 10]");
    CHECK_HAS(out, "A test gain.");
    CHECK_HAS(out, "mode <fast> choice {fast|slow}");
    mps_loader_destroy(&l);
}

static void test_unknown(void)
{
    /* The folder is named twice and a missing one is added: neither may confuse the search. */
    const char *dirs[] = {dir, "/nonexistent/plugins", dir};
    mps_loader *l = make(dirs, 3);
    mps_err e = {0};
    const mps_plugin_desc *d = NULL;
    CHECK(mps_loader_load(l, "cfgtest", "godo", "scene.ini: [x] type", &d, NULL, &e) == MPS_ERR_INPUT);
    CHECK_HAS(e.msg, "scene.ini: [x] type: no cfgtest plugin named 'godo' — did you mean 'good'?");
    /* Sorted, each once, every file of the kind (loadable or not). */
    CHECK_HAS(e.msg, "Available cfgtest plugins: abimajor, abiminor, badschema, descsize, good, liar, nosym, other, realsize.");
    CHECK_HAS(e.msg, "Searched: ");
    CHECK_HAS(e.msg, "/nonexistent/plugins (missing)");
    mps_err_clear(&e);
    CHECK(mps_loader_load(l, "nokind", "x", NULL, &d, NULL, &e) == MPS_ERR_INPUT);
    CHECK_HAS(e.msg, "Available nokind plugins: (none)");
    mps_err_clear(&e);
    /* A name cannot smuggle a path in. */
    CHECK(mps_loader_load(l, "cfgtest", "../cfgtest_good", NULL, &d, NULL, &e) == MPS_ERR_INPUT);
    CHECK_HAS(e.msg, "not a valid cfgtest plugin name");
    mps_loader_destroy(&l);
}

static void test_refusals(void)
{
    mps_err e = {0};
    refused("abimajor", MPS_ERR_INPUT, &e);
    CHECK_HAS(e.msg, "plugin cfgtest.abimajor");
    CHECK_HAS(e.msg, abi_major_next);
    CHECK_HAS(e.msg, abi_now);
    CHECK_HAS(e.msg, "major versions must match");

    refused("abiminor", MPS_ERR_INPUT, &e);
    CHECK_HAS(e.msg, abi_minor_next);
    CHECK_HAS(e.msg, abi_now);
    CHECK_HAS(e.msg, "newer than this mpsfsi's");

    refused("realsize", MPS_ERR_INPUT, &e);
    CHECK_HAS(e.msg, "real size (sizeof(mps_real)) 4 bytes, this mpsfsi");
    CHECK_HAS(e.msg, "uses 8");
    CHECK_HAS(e.msg, abi_now);

    refused("descsize", MPS_ERR_INPUT, &e);
    CHECK_HAS(e.msg, "descriptor size");

    refused("nosym", MPS_ERR_INPUT, &e);
    CHECK_HAS(e.msg, "does not export 'mps_plugin_cfgtest_nosym_desc'");
    CHECK_HAS(e.msg, abi_now);

    refused("liar", MPS_ERR_INPUT, &e);
    CHECK_HAS(e.msg, "the file name says plugin cfgtest.liar but its descriptor says cfgtest.good");

    /* A plugin whose own default breaks its schema is a plugin bug, not bad input. */
    refused("badschema", MPS_ERR_INTERNAL, &e);
    CHECK_HAS(e.msg, "key 'gain': default '99' is invalid");
}

static void test_duplicate(void)
{
    const char *dirs[] = {dir, dup_dir};
    mps_loader *l = make(dirs, 2);
    mps_err e = {0};
    const mps_plugin_desc *d = NULL;
    CHECK(mps_loader_load(l, "cfgtest", "good", NULL, &d, NULL, &e) == MPS_ERR_INPUT);
    CHECK_HAS(e.msg, "plugin cfgtest.good is found twice");
    char a[512], b[512];
    snprintf(a, sizeof a, "%s/cfgtest_good.so", dir);
    snprintf(b, sizeof b, "%s/cfgtest_good.so", dup_dir);
    CHECK_HAS(e.msg, a);
    CHECK_HAS(e.msg, b);
    /* A plugin found once is still fine in the same search path. */
    mps_err_clear(&e);
    CHECK(mps_loader_load(l, "cfgtest", "other", NULL, &d, NULL, &e) == MPS_OK);
    mps_loader_destroy(&l);
}

typedef struct visits {
    int n, ok, broken;
    char order[1024];
} visits;

static void visit(void *u, const char *kind, const char *name, const char *path, const mps_plugin_desc *d,
                  const char *problem)
{
    visits *v = u;
    v->n++;
    if (d) {
        v->ok++;
        CHECK(problem == NULL && path != NULL);
    } else {
        v->broken++;
        CHECK(problem != NULL && *problem);
    }
    size_t len = strlen(v->order);
    snprintf(v->order + len, sizeof v->order - len, "%s.%s%s ", kind ? kind : "?", name ? name : "?", d ? "" : "!");
}

static void test_scan(void)
{
    mps_loader *l = make(&dir, 1);
    mps_err e = {0};
    visits v = {0};
    CHECK(mps_loader_scan(l, visit, &v, &e) == MPS_OK);
    CHECK(v.n == 9);
    CHECK(v.ok == 2);     /* good, other */
    CHECK(v.broken == 7); /* each refusal is reported, not fatal to the scan */
    CHECK_HAS(v.order, "cfgtest.abimajor! cfgtest.abiminor! cfgtest.badschema! cfgtest.descsize! cfgtest.good "
                       "cfgtest.liar! cfgtest.nosym! cfgtest.other cfgtest.realsize! ");
    mps_loader_destroy(&l);
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: %s PLUGIN_DIR DUP_DIR\n", argv[0]);
        return 2;
    }
    dir = argv[1];
    dup_dir = argv[2];
    snprintf(abi_now, sizeof abi_now, "ABI %u.%u", MPS_ABI_MAJOR, MPS_ABI_MINOR);
    snprintf(abi_major_next, sizeof abi_major_next, "ABI %u.%u", MPS_ABI_MAJOR + 1, MPS_ABI_MINOR);
    snprintf(abi_minor_next, sizeof abi_minor_next, "ABI %u.%u", MPS_ABI_MAJOR, MPS_ABI_MINOR + 1);
    test_good();
    test_unknown();
    test_refusals();
    test_duplicate();
    test_scan();
    return CHECK_DONE();
}
