/* Plugin discovery and loading (dlopen) with ABI checks.
 *
 * A plugin is KIND_NAME.so exporting mps_plugin_KIND_NAME_desc (plugin.h).
 * Every handle stays open until mps_loader_destroy: hooks, schemas and
 * strings of a descriptor point into the object, and a run may still hold
 * them (the architecture's "never dlclose during a run"). */
#include "loader.h"

#include <dirent.h>
#include <dlfcn.h>
#include <errno.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cfg.h"

typedef struct loaded {
    char *kind, *name, *path;
    const mps_plugin_desc *desc;
} loaded;

struct mps_loader {
    char **dirs;
    size_t ndirs;
    void **handles; /* every dlopen'ed handle, also those refused */
    size_t nhandles, caphandles;
    loaded *plugins;
    size_t nplugins, capplugins;
};

static mps_status oom(mps_err *e) { return mps_err_set(e, MPS_ERR_INTERNAL, "out of memory in the plugin loader"); }

static bool grow(void **p, size_t *cap, size_t n, size_t elem)
{
    if (n < *cap)
        return true;
    size_t nc = *cap ? 2 * *cap : 8;
    void *q = mps_realloc(*p, nc * elem);
    if (!q)
        return false;
    *p = q;
    *cap = nc;
    return true;
}

mps_status mps_loader_create(const char *const *dirs, size_t ndirs, mps_loader **out, mps_err *e)
{
    *out = NULL;
    mps_loader *l = mps_alloc(sizeof *l);
    if (!l)
        return oom(e);
    l->dirs = mps_alloc((ndirs + 1) * sizeof *l->dirs);
    if (!l->dirs) {
        mps_free(l);
        return oom(e);
    }
    for (size_t i = 0; i < ndirs; i++) {
        bool seen = false;
        for (size_t k = 0; dirs[i] && k < l->ndirs && !seen; k++)
            seen = strcmp(l->dirs[k], dirs[i]) == 0;
        if (!dirs[i] || !*dirs[i] || seen)
            continue; /* an empty entry of a ':' list, or a folder named twice */
        l->dirs[l->ndirs] = mps_strdup(dirs[i]);
        if (!l->dirs[l->ndirs++]) {
            mps_loader_destroy(&l);
            return oom(e);
        }
    }
    *out = l;
    return MPS_OK;
}

void mps_loader_destroy(mps_loader **pl)
{
    if (!pl || !*pl)
        return;
    mps_loader *l = *pl;
    for (size_t i = l->nhandles; i-- > 0;)
        dlclose(l->handles[i]);
    mps_free(l->handles);
    for (size_t i = 0; i < l->nplugins; i++) {
        mps_free(l->plugins[i].kind);
        mps_free(l->plugins[i].name);
        mps_free(l->plugins[i].path);
    }
    mps_free(l->plugins);
    for (size_t i = 0; i < l->ndirs; i++)
        mps_free(l->dirs[i]);
    mps_free(l->dirs);
    mps_free(l);
    *pl = NULL;
}

/* ------------------------------------------------------------------ */
/* Descriptor checks                                                  */

/* "fluid.mps" from ".../fluid_mps.so": the only trustworthy name when the
 * descriptor's layout itself is in doubt. */
static void label_from_path(const char *path, char *buf, size_t n)
{
    const char *base = strrchr(path, '/');
    base = base ? base + 1 : path;
    snprintf(buf, n, "%s", base);
    char *dot = strstr(buf, ".so");
    if (dot)
        *dot = '\0';
    char *us = strchr(buf, '_');
    if (us)
        *us = '.';
}

mps_status mps_desc_check(const mps_plugin_desc *d, const char *path, mps_err *e)
{
    char label[256];
    label_from_path(path ? path : "?", label, sizeof label);
    if (!d)
        return mps_err_set(e, MPS_ERR_INPUT, "%s: plugin %s returned no descriptor (NULL)", path, label);
    /* abi_major/minor are the first fields in every ABI version, so they can be read first. */
    if (d->abi_major != MPS_ABI_MAJOR)
        return mps_err_set(e, MPS_ERR_INPUT,
                           "%s: plugin %s was built for mpsfsi plugin ABI %u.%u, but this mpsfsi has ABI %u.%u "
                           "(major versions must match): rebuild the plugin against this mpsfsi",
                           path, label, d->abi_major, d->abi_minor, MPS_ABI_MAJOR, MPS_ABI_MINOR);
    if (d->abi_minor > MPS_ABI_MINOR)
        return mps_err_set(e, MPS_ERR_INPUT,
                           "%s: plugin %s needs mpsfsi plugin ABI %u.%u, newer than this mpsfsi's ABI %u.%u: "
                           "upgrade mpsfsi or rebuild the plugin against this version",
                           path, label, d->abi_major, d->abi_minor, MPS_ABI_MAJOR, MPS_ABI_MINOR);
    struct {
        const char *what;
        uint32_t got, want;
    } sizes[] = {{"descriptor size (sizeof(mps_plugin_desc))", d->desc_size, (uint32_t)sizeof(mps_plugin_desc)},
                 {"real size (sizeof(mps_real))", d->real_size, (uint32_t)sizeof(mps_real)},
                 {"index size (sizeof(mps_index))", d->index_size, (uint32_t)sizeof(mps_index)}};
    for (size_t i = 0; i < sizeof sizes / sizeof sizes[0]; i++)
        if (sizes[i].got != sizes[i].want)
            return mps_err_set(e, MPS_ERR_INPUT,
                               "%s: plugin %s (ABI %u.%u) has %s %u bytes, this mpsfsi (ABI %u.%u) uses %u: "
                               "rebuild the plugin with the same mpsfsi headers and build options",
                               path, label, d->abi_major, d->abi_minor, sizes[i].what, sizes[i].got, MPS_ABI_MAJOR,
                               MPS_ABI_MINOR, sizes[i].want);
    if (!d->kind || !d->name || !*d->kind || !*d->name)
        return mps_err_set(e, MPS_ERR_INPUT, "%s: plugin %s: descriptor has no kind or name", path, label);
    if (!d->version || !d->summary)
        return mps_err_set(e, MPS_ERR_INPUT, "%s: plugin %s.%s: descriptor has no version or summary", path, d->kind,
                           d->name);
    for (const mps_hook *h = d->hooks; h && h->fn; h++)
        if ((int)h->stage < 0 || h->stage >= MPS_STAGE_COUNT)
            return mps_err_set(e, MPS_ERR_INPUT, "%s: plugin %s.%s: hook '%s' has an unknown stage %d", path, d->kind,
                               d->name, h->name ? h->name : "?", (int)h->stage);
    return MPS_OK;
}

/* The descriptor must name the plugin its file name promises, and its schemas must be sound. */
static mps_status check_identity(const mps_plugin_desc *d, const char *kind, const char *name, const char *path,
                                 mps_err *e)
{
    if (strcmp(d->kind, kind) != 0 || strcmp(d->name, name) != 0)
        return mps_err_set(e, MPS_ERR_INPUT,
                           "%s: the file name says plugin %s.%s but its descriptor says %s.%s (version %s): "
                           "rename the file to %s_%s.so or fix the descriptor",
                           path, kind, name, d->kind, d->name, d->version, d->kind, d->name);
    char owner[256];
    snprintf(owner, sizeof owner, "plugin %s.%s (%s)", kind, name, path);
    MPS_TRY(mps_schema_check(d->params, owner, e));
    for (const mps_section_decl *s = d->sections; s && s->pattern; s++)
        MPS_TRY(mps_schema_check(s->params, owner, e));
    return MPS_OK;
}

/* ------------------------------------------------------------------ */
/* Search                                                             */

static bool is_dir(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0 && S_ISDIR(st.st_mode);
}

static bool is_file(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0 && S_ISREG(st.st_mode);
}

/* Kinds have no '_' and names are [a-z0-9_]: nothing a path could be smuggled through. */
static bool valid_part(const char *s, bool allow_underscore)
{
    if (!s || !*s)
        return false;
    for (; *s; s++) {
        bool ok = (*s >= 'a' && *s <= 'z') || (*s >= '0' && *s <= '9') || (allow_underscore && *s == '_');
        if (!ok)
            return false;
    }
    return true;
}

/* Split "KIND_NAME.so" at the first '_'. */
static bool split_file_name(const char *file, char *kind, char *name, size_t n)
{
    size_t len = strlen(file);
    if (len < 4 || strcmp(file + len - 3, ".so") != 0 || len - 3 >= n)
        return false;
    const char *us = strchr(file, '_');
    if (!us || us - file >= (ptrdiff_t)(len - 3))
        return false;
    snprintf(kind, n, "%.*s", (int)(us - file), file);
    snprintf(name, n, "%.*s", (int)(len - 3 - (size_t)(us - file) - 1), us + 1);
    return valid_part(kind, false) && valid_part(name, true);
}

static int cmp_str(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }

typedef struct strlist {
    char **v;
    size_t n, cap;
} strlist;

static void strlist_free(strlist *s)
{
    for (size_t i = 0; i < s->n; i++)
        mps_free(s->v[i]);
    mps_free(s->v);
    memset(s, 0, sizeof *s);
}

static bool strlist_add_unique(strlist *s, const char *x)
{
    for (size_t i = 0; i < s->n; i++)
        if (strcmp(s->v[i], x) == 0)
            return true;
    void *p = s->v;
    if (!grow(&p, &s->cap, s->n, sizeof *s->v))
        return false;
    s->v = p;
    s->v[s->n] = mps_strdup(x);
    return s->v[s->n++] != NULL;
}

/* Names of every KIND_*.so in the search path, sorted. */
static bool names_of_kind(const mps_loader *l, const char *kind, strlist *out)
{
    for (size_t i = 0; i < l->ndirs; i++) {
        DIR *d = opendir(l->dirs[i]);
        if (!d)
            continue;
        for (struct dirent *de; (de = readdir(d));) {
            char k[256], n[256];
            if (split_file_name(de->d_name, k, n, sizeof k) && strcmp(k, kind) == 0 && !strlist_add_unique(out, n)) {
                closedir(d);
                return false;
            }
        }
        closedir(d);
    }
    if (out->n > 1)
        qsort(out->v, out->n, sizeof *out->v, cmp_str);
    return true;
}

static void join(char *buf, size_t len, char *const *v, size_t n, const char *sep)
{
    size_t j = 0;
    buf[0] = '\0';
    for (size_t i = 0; i < n && j + 1 < len; i++) {
        int w = snprintf(buf + j, len - j, "%s%s", i ? sep : "", v[i]);
        j += w < 0 ? 0 : (size_t)w;
    }
    if (j >= len && len > 4)
        strcpy(buf + len - 4, "...");
}

static void dirs_searched(const mps_loader *l, char *buf, size_t len)
{
    size_t j = 0;
    buf[0] = '\0';
    for (size_t i = 0; i < l->ndirs && j + 1 < len; i++) {
        int w = snprintf(buf + j, len - j, "%s%s%s", i ? ", " : "", l->dirs[i], is_dir(l->dirs[i]) ? "" : " (missing)");
        j += w < 0 ? 0 : (size_t)w;
    }
    if (!l->ndirs)
        snprintf(buf, len, "(no plugin folder configured)");
}

static mps_status unknown_plugin(const mps_loader *l, const char *kind, const char *name, const char *where,
                                 mps_err *e)
{
    strlist names = {0};
    if (!names_of_kind(l, kind, &names)) {
        strlist_free(&names);
        return oom(e);
    }
    char avail[1024], dirs[1024], hint[300] = "";
    join(avail, sizeof avail, names.v, names.n, ", ");
    dirs_searched(l, dirs, sizeof dirs);
    const char *near = mps_nearest_word(name, (const char *const *)names.v, names.n);
    if (near)
        snprintf(hint, sizeof hint, " — did you mean '%s'?", near);
    mps_status st = mps_err_set(e, MPS_ERR_INPUT, "%s%sno %s plugin named '%s'%s Available %s plugins: %s. Searched: %s",
                                where ? where : "", where ? ": " : "", kind, name, near ? hint : ".", kind,
                                names.n ? avail : "(none)", dirs);
    strlist_free(&names);
    return st;
}

/* Every distinct file KIND_NAME.so in the search path (a folder named twice counts once). */
static mps_status find_files(const mps_loader *l, const char *file, strlist *found, mps_err *e)
{
    strlist real = {0};
    for (size_t i = 0; i < l->ndirs; i++) {
        char p[PATH_MAX], rp[PATH_MAX];
        snprintf(p, sizeof p, "%s/%s", l->dirs[i], file);
        if (!is_file(p) || !realpath(p, rp))
            continue;
        size_t before = real.n;
        if (!strlist_add_unique(&real, rp) || (real.n > before && !strlist_add_unique(found, p))) {
            strlist_free(&real);
            return oom(e);
        }
    }
    strlist_free(&real);
    return MPS_OK;
}

static const loaded *find_loaded(const mps_loader *l, const char *kind, const char *name)
{
    for (size_t i = 0; i < l->nplugins; i++)
        if (strcmp(l->plugins[i].kind, kind) == 0 && strcmp(l->plugins[i].name, name) == 0)
            return &l->plugins[i];
    return NULL;
}

static mps_status keep_handle(mps_loader *l, void *h, mps_err *e)
{
    void *p = l->handles;
    if (!grow(&p, &l->caphandles, l->nhandles, sizeof *l->handles)) {
        dlclose(h);
        return oom(e);
    }
    l->handles = p;
    l->handles[l->nhandles++] = h;
    return MPS_OK;
}

static mps_status open_plugin(mps_loader *l, const char *kind, const char *name, const char *path,
                              const mps_plugin_desc **out, mps_err *e)
{
    dlerror();
    void *h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!h)
        return mps_err_set(e, MPS_ERR_INPUT, "%s: cannot load plugin %s.%s: %s", path, kind, name, dlerror());
    MPS_TRY(keep_handle(l, h, e));
    char sym[300];
    snprintf(sym, sizeof sym, "mps_plugin_%s_%s_desc", kind, name);
    dlerror();
    void *fp = dlsym(h, sym);
    if (!fp)
        return mps_err_set(e, MPS_ERR_INPUT,
                           "%s: plugin %s.%s does not export '%s' (this mpsfsi has plugin ABI %u.%u; "
                           "the plugin's version is unknown): is it an mpsfsi plugin built with MPS_PLUGIN_DEFINE?",
                           path, kind, name, sym, MPS_ABI_MAJOR, MPS_ABI_MINOR);
    const mps_plugin_desc *(*get)(void);
    /* POSIX guarantees a dlsym'ed function pointer round-trips through void *. */
    memcpy(&get, &fp, sizeof get);
    const mps_plugin_desc *d = get();
    MPS_TRY(mps_desc_check(d, path, e));
    MPS_TRY(check_identity(d, kind, name, path, e));
    *out = d;
    return MPS_OK;
}

static mps_status remember(mps_loader *l, const char *kind, const char *name, const char *path,
                           const mps_plugin_desc *d, const loaded **out, mps_err *e)
{
    void *p = l->plugins;
    if (!grow(&p, &l->capplugins, l->nplugins, sizeof *l->plugins))
        return oom(e);
    l->plugins = p;
    loaded *x = &l->plugins[l->nplugins];
    x->kind = mps_strdup(kind);
    x->name = mps_strdup(name);
    x->path = mps_strdup(path);
    x->desc = d;
    if (!x->kind || !x->name || !x->path) {
        mps_free(x->kind);
        mps_free(x->name);
        mps_free(x->path);
        return oom(e);
    }
    l->nplugins++;
    *out = x;
    return MPS_OK;
}

mps_status mps_loader_load(mps_loader *l, const char *kind, const char *name, const char *where,
                           const mps_plugin_desc **desc, const char **path, mps_err *e)
{
    if (desc)
        *desc = NULL;
    if (path)
        *path = NULL;
    const char *pre = where ? where : "", *sep = where ? ": " : "";
    if (!valid_part(kind, false))
        return mps_err_set(e, MPS_ERR_INTERNAL, "%s%splugin kind '%s' is not a lower-case word", pre, sep, kind ? kind : "");
    if (!valid_part(name, true))
        return mps_err_set(e, MPS_ERR_INPUT,
                           "%s%s'%s' is not a valid %s plugin name (lower-case letters, digits and '_'; "
                           "`mpsfsi plugins` lists them)", pre, sep, name ? name : "", kind);
    const loaded *x = find_loaded(l, kind, name);
    if (!x) {
        char file[600];
        snprintf(file, sizeof file, "%s_%s.so", kind, name);
        strlist found = {0};
        mps_status st = find_files(l, file, &found, e);
        const mps_plugin_desc *d = NULL;
        if (st == MPS_OK && found.n == 0)
            st = unknown_plugin(l, kind, name, where, e);
        else if (st == MPS_OK && found.n > 1)
            st = mps_err_set(e, MPS_ERR_INPUT,
                             "%s%splugin %s.%s is found twice: %s and %s; remove one or drop one folder from the "
                             "search path", pre, sep, kind, name, found.v[0], found.v[1]);
        if (st == MPS_OK)
            st = open_plugin(l, kind, name, found.v[0], &d, e);
        if (st == MPS_OK)
            st = remember(l, kind, name, found.v[0], d, &x, e);
        strlist_free(&found);
        MPS_TRY(st);
    }
    if (desc)
        *desc = x->desc;
    if (path)
        *path = x->path;
    return MPS_OK;
}

/* ------------------------------------------------------------------ */
/* Scan                                                               */

typedef struct entry {
    char *kind, *name;
} entry;

static int cmp_entry(const void *a, const void *b)
{
    const entry *x = a, *y = b;
    int c = strcmp(x->kind, y->kind);
    return c ? c : strcmp(x->name, y->name);
}

static void visit_dir_entry(void *u, mps_loader_visit_fn fn, const char *dir, const char *file)
{
    char p[PATH_MAX];
    snprintf(p, sizeof p, "%s/%s", dir, file);
    fn(u, NULL, NULL, p, NULL, "not named KIND_NAME.so (kind: lower-case letters; name: lower-case letters, digits, '_')");
}

typedef struct entries {
    entry *v;
    size_t n, cap;
} entries;

/* Add kind.name once (the first folder wins, as in mps_loader_load's search order). */
static bool entries_add(entries *es, const char *kind, const char *name)
{
    for (size_t j = 0; j < es->n; j++)
        if (strcmp(es->v[j].kind, kind) == 0 && strcmp(es->v[j].name, name) == 0)
            return true;
    void *p = es->v;
    if (!grow(&p, &es->cap, es->n, sizeof *es->v))
        return false;
    es->v = p;
    es->v[es->n].kind = mps_strdup(kind);
    es->v[es->n].name = mps_strdup(name);
    es->n++;
    return es->v[es->n - 1].kind && es->v[es->n - 1].name;
}

/* Plugins found in the folders, unique by kind.name. Oddly named .so files are reported at once. */
static mps_status collect_entries(const mps_loader *l, mps_loader_visit_fn fn, void *u, entries *es, mps_err *e)
{
    for (size_t i = 0; i < l->ndirs; i++) {
        DIR *d = opendir(l->dirs[i]);
        if (!d)
            continue;
        bool ok = true;
        for (struct dirent *de; ok && (de = readdir(d));) {
            char k[256], nm[256];
            size_t len = strlen(de->d_name);
            if (len < 4 || strcmp(de->d_name + len - 3, ".so") != 0)
                continue;
            if (split_file_name(de->d_name, k, nm, sizeof k))
                ok = entries_add(es, k, nm);
            else
                visit_dir_entry(u, fn, l->dirs[i], de->d_name);
        }
        closedir(d);
        if (!ok)
            return oom(e);
    }
    if (es->n > 1)
        qsort(es->v, es->n, sizeof *es->v, cmp_entry);
    return MPS_OK;
}

mps_status mps_loader_scan(mps_loader *l, mps_loader_visit_fn fn, void *u, mps_err *e)
{
    entries es = {0};
    mps_status st = collect_entries(l, fn, u, &es, e);
    for (size_t i = 0; st == MPS_OK && i < es.n; i++) {
        mps_err pe = {0};
        const mps_plugin_desc *d = NULL;
        const char *path = NULL;
        if (mps_loader_load(l, es.v[i].kind, es.v[i].name, NULL, &d, &path, &pe) == MPS_OK)
            fn(u, es.v[i].kind, es.v[i].name, path, d, NULL);
        else
            fn(u, es.v[i].kind, es.v[i].name, NULL, NULL, pe.msg);
    }
    for (size_t i = 0; i < es.n; i++) {
        mps_free(es.v[i].kind);
        mps_free(es.v[i].name);
    }
    mps_free(es.v);
    return st;
}

/* ------------------------------------------------------------------ */
/* describe                                                           */

static const char *type_name(mps_param_type t)
{
    static const char *const names[] = {"end", "real", "int", "bool", "string", "choice", "vec"};
    return (unsigned)t < sizeof names / sizeof names[0] ? names[t] : "?";
}

static void describe_range(const mps_param *p, FILE *f)
{
    char rng[128];
    if (p->type == MPS_PARAM_CHOICE) {
        fprintf(f, " {%s}", p->choices ? p->choices : "");
        return;
    }
    mps_param_range_text(p, rng, sizeof rng);
    if (*rng)
        fprintf(f, " %s", rng);
}

static void describe_params(const mps_param *params, const char *indent, FILE *f)
{
    if (!params || !params->key) {
        fprintf(f, "%s(no keys)\n", indent);
        return;
    }
    for (const mps_param *p = params; p->key; p++) {
        fprintf(f, "%s%s <", indent, p->key);
        if (p->flags & MPS_PARAM_REQUIRED)
            fputs("required", f);
        else
            fputs(p->def && *p->def ? p->def : "unset", f);
        fprintf(f, "> %s", type_name(p->type));
        if (p->type == MPS_PARAM_VEC && p->ncomp > 0)
            fprintf(f, "(%d)", p->ncomp);
        describe_range(p, f);
        if (p->unit && *p->unit)
            fprintf(f, " [%s]", p->unit);
        fprintf(f, "\n%s    %s\n", indent, p->help ? p->help : "");
    }
}

static void describe_access(unsigned a, FILE *f)
{
    fprintf(f, "%s%s%s", (a & MPS_READ) ? "r" : "-", (a & MPS_WRITE) ? "w" : "-", (a & MPS_CREATE) ? "c" : "-");
}

void mps_desc_describe(const mps_plugin_desc *d, const char *path, FILE *f)
{
    fprintf(f, "%s.%s %s (%s) — %s\n", d->kind, d->name, d->version ? d->version : "?", d->license ? d->license : "?",
            d->summary ? d->summary : "");
    fprintf(f, "  file: %s\n  plugin ABI %u.%u\n\n", path ? path : "?", d->abi_major, d->abi_minor);
    fprintf(f, "Keys of its role section (besides type = %s):\n", d->name);
    describe_params(d->params, "  ", f);
    for (const mps_section_decl *s = d->sections; s && s->pattern; s++) {
        fprintf(f, "\nSections [%s]%s%s: %s\n", s->pattern, s->role ? " with role = " : "", s->role ? s->role : "",
                s->help ? s->help : "");
        describe_params(s->params, "  ", f);
    }
    if (d->fields && d->fields->name) {
        fputs("\nParticle fields (r read, w write, c create):\n", f);
        for (const mps_field_decl *x = d->fields; x->name; x++) {
            fprintf(f, "  %-20s ", x->name);
            describe_access(x->access, f);
            fprintf(f, " x%d  %s\n", x->ncomp, x->help ? x->help : "");
        }
    }
    if (d->hooks && d->hooks->fn) {
        fputs("\nStage hooks:\n", f);
        for (const mps_hook *h = d->hooks; h->fn; h++)
            fprintf(f, "  %-12s priority %4d  %s\n", mps_stage_name(h->stage), h->priority, h->name ? h->name : "");
    }
}
