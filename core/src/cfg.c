/* INI loading, --set overrides and schema validation.
 *
 * iniparser's dictionary holds the values ("section:key" -> text, "section" ->
 * NULL marks a section). iniparser's own file reader is not used: it silently
 * accepts junk lines and duplicates and forgets line numbers, and every error
 * here has to point the user at FILE:LINE. So one light line pass of our own
 * fills the dictionary and remembers where each key was written. */
#include "cfg.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/types.h>

#include <dictionary.h>

/* ------------------------------------------------------------------ */
/* The parsed file                                                    */

typedef struct cfg_key {
    char *key;
    int line;      /* 0: from --set */
    bool from_set;
} cfg_key;

typedef struct cfg_sec {
    char *name;
    int line; /* line of the [header]; 0: created by --set */
    cfg_key *keys;
    size_t nkeys, cap;
} cfg_sec;

struct mps_cfg {
    char *file;
    dictionary *dict;
    cfg_sec *secs;
    size_t nsecs, cap;
};

#define CFG_NAME_MAX 128

static void lower_in_place(char *s)
{
    for (; *s; s++)
        *s = (char)tolower((unsigned char)*s);
}

static char *trim(char *s)
{
    while (isspace((unsigned char)*s))
        s++;
    char *end = s + strlen(s);
    while (end > s && isspace((unsigned char)end[-1]))
        *--end = '\0';
    return s;
}

static bool is_key_name(const char *s)
{
    if (!*s)
        return false;
    for (; *s; s++)
        if (!(islower((unsigned char)*s) || isdigit((unsigned char)*s) || *s == '_'))
            return false;
    return true;
}

/* Section names: words of [a-z0-9_-] joined by single dots ("body.tank"). */
static bool is_section_name(const char *s)
{
    if (!*s || *s == '.')
        return false;
    for (const char *p = s; *p; p++) {
        bool word = islower((unsigned char)*p) || isdigit((unsigned char)*p) || *p == '_' || *p == '-';
        if (!word && !(*p == '.' && p[1] && p[1] != '.'))
            return false;
    }
    return true;
}

static cfg_sec *find_sec(const mps_cfg *c, const char *name)
{
    for (size_t i = 0; i < c->nsecs; i++)
        if (strcmp(c->secs[i].name, name) == 0)
            return &c->secs[i];
    return NULL;
}

static cfg_key *find_key(const cfg_sec *s, const char *key)
{
    if (!s)
        return NULL;
    for (size_t i = 0; i < s->nkeys; i++)
        if (strcmp(s->keys[i].key, key) == 0)
            return &s->keys[i];
    return NULL;
}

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

static mps_status oom(mps_err *e) { return mps_err_set(e, MPS_ERR_INTERNAL, "out of memory while reading the configuration"); }

static mps_status add_sec(mps_cfg *c, const char *name, int line, cfg_sec **out, mps_err *e)
{
    void *p = c->secs;
    if (!grow(&p, &c->cap, c->nsecs, sizeof *c->secs))
        return oom(e);
    c->secs = p;
    cfg_sec *s = &c->secs[c->nsecs];
    memset(s, 0, sizeof *s);
    s->name = mps_strdup(name);
    s->line = line;
    if (!s->name || dictionary_set(c->dict, name, NULL) != 0)
        return oom(e);
    c->nsecs++;
    *out = s;
    return MPS_OK;
}

static void dict_key(char *buf, size_t n, const char *sec, const char *key)
{
    snprintf(buf, n, "%s:%s", sec, key);
}

/* Set sec.key = value; a new key goes last, an existing one keeps its place. */
static mps_status set_key(mps_cfg *c, cfg_sec *s, const char *key, const char *value, int line,
                          bool from_set, mps_err *e)
{
    char dk[2 * CFG_NAME_MAX + 2];
    dict_key(dk, sizeof dk, s->name, key);
    cfg_key *k = find_key(s, key);
    if (!k) {
        void *p = s->keys;
        if (!grow(&p, &s->cap, s->nkeys, sizeof *s->keys))
            return oom(e);
        s->keys = p;
        k = &s->keys[s->nkeys];
        k->key = mps_strdup(key);
        if (!k->key)
            return oom(e);
        s->nkeys++;
    }
    k->line = line;
    k->from_set = from_set;
    if (dictionary_set(c->dict, dk, value) != 0)
        return oom(e);
    return MPS_OK;
}

/* ------------------------------------------------------------------ */
/* The line pass                                                      */

static bool is_comment_or_blank(const char *s) { return !*s || *s == ';' || *s == '#'; }

static const char *clip(const char *s, char *buf, size_t n)
{
    size_t len = strlen(s);
    if (len < n)
        return s;
    snprintf(buf, n, "%.*s...", (int)(n - 4), s);
    return buf;
}

static mps_status malformed(const mps_cfg *c, int line, const char *text, const char *why, mps_err *e)
{
    char b[64];
    return mps_err_set(e, MPS_ERR_INPUT, "%s:%d: malformed line '%s': %s", c->file, line, clip(text, b, sizeof b), why);
}

static mps_status parse_header(mps_cfg *c, char *s, int line, cfg_sec **cur, mps_err *e)
{
    char *close = strchr(s, ']');
    if (!close || !is_comment_or_blank(trim(close + 1)))
        return malformed(c, line, s, "a section header is '[name]' alone on its line", e);
    *close = '\0';
    char *name = trim(s + 1);
    lower_in_place(name);
    if (strlen(name) >= CFG_NAME_MAX || !is_section_name(name))
        return mps_err_set(e, MPS_ERR_INPUT,
                           "%s:%d: bad section name '[%s]': use letters, digits, '_' and '-', words joined by '.' (e.g. [body.tank])",
                           c->file, line, name);
    cfg_sec *old = find_sec(c, name);
    if (old)
        return mps_err_set(e, MPS_ERR_INPUT, "%s:%d: duplicate section [%s] (first at line %d): merge the two into one",
                           c->file, line, name, old->line);
    return add_sec(c, name, line, cur, e);
}

/* Value after '=': "quoted text" verbatim, else up to the first ';' or '#'
 * (iniparser's rule, so files stay readable by other INI tools). */
static bool split_value(char *v, char **out)
{
    v = trim(v);
    if (*v == '"') {
        char *q = strchr(v + 1, '"');
        if (!q || !is_comment_or_blank(trim(q + 1)))
            return false;
        *q = '\0';
        *out = v + 1;
        return true;
    }
    v[strcspn(v, ";#")] = '\0';
    *out = trim(v);
    return true;
}

static mps_status parse_assignment(mps_cfg *c, char *s, int line, cfg_sec *cur, mps_err *e)
{
    char *eq = strchr(s, '=');
    char key[CFG_NAME_MAX];
    size_t klen = (size_t)(eq - s);
    if (klen >= sizeof key)
        return malformed(c, line, s, "key too long", e);
    memcpy(key, s, klen);
    key[klen] = '\0';
    char *k = trim(key), *value = NULL;
    lower_in_place(k);
    if (!*k)
        return malformed(c, line, s, "the key before '=' is missing", e);
    if (!is_key_name(k))
        return mps_err_set(e, MPS_ERR_INPUT, "%s:%d: bad key name '%s': use letters, digits and '_' only",
                           c->file, line, k);
    if (!split_value(eq + 1, &value))
        return malformed(c, line, s, "unterminated quote (a quoted value is \"text\" followed only by a comment)", e);
    if (!cur)
        return mps_err_set(e, MPS_ERR_INPUT, "%s:%d: key '%s' comes before any [section] header", c->file, line, k);
    const cfg_key *old = find_key(cur, k);
    if (old)
        return mps_err_set(e, MPS_ERR_INPUT, "%s:%d: [%s] duplicate key '%s' (first at line %d): keep only one",
                           c->file, line, cur->name, k, old->line);
    return set_key(c, cur, k, value, line, false, e);
}

static mps_status parse_line(mps_cfg *c, char *raw, int line, cfg_sec **cur, mps_err *e)
{
    char *s = trim(raw);
    if (is_comment_or_blank(s))
        return MPS_OK;
    if (*s == '[')
        return parse_header(c, s, line, cur, e);
    if (strchr(s, '='))
        return parse_assignment(c, s, line, *cur, e);
    return malformed(c, line, s, "expected '[section]', 'key = value', a comment (';' or '#') or a blank line", e);
}

static mps_status parse_stream(mps_cfg *c, FILE *f, mps_err *e)
{
    char *buf = NULL;
    size_t cap = 0;
    int line = 0;
    cfg_sec *cur = NULL;
    mps_status st = MPS_OK;
    ssize_t len;
    while (st == MPS_OK && (len = getline(&buf, &cap, f)) >= 0) {
        line++;
        char *s = buf;
        if (strlen(buf) != (size_t)len) {
            st = mps_err_set(e, MPS_ERR_INPUT, "%s:%d: malformed line: it contains a NUL byte (is this a binary file?)",
                             c->file, line);
            break;
        }
        if (line == 1 && (unsigned char)s[0] == 0xEF && (unsigned char)s[1] == 0xBB && (unsigned char)s[2] == 0xBF)
            s += 3; /* UTF-8 byte-order mark */
        st = parse_line(c, s, line, &cur, e);
    }
    free(buf); /* getline allocates with malloc */
    if (st == MPS_OK && ferror(f))
        st = mps_err_set(e, MPS_ERR_INPUT, "%s: read error after line %d", c->file, line);
    return st;
}

/* ------------------------------------------------------------------ */
/* Overrides                                                          */

static mps_status bad_override(const char *o, const char *why, mps_err *e)
{
    return mps_err_set(e, MPS_ERR_INPUT, "--set '%s': %s (expected section.key=value, e.g. --set fluid.beta=0.2)", o, why);
}

static mps_status apply_override(mps_cfg *c, const char *o, mps_err *e)
{
    const char *eq = strchr(o, '=');
    if (!eq)
        return bad_override(o, "no '='", e);
    char lhs[2 * CFG_NAME_MAX];
    if ((size_t)(eq - o) >= sizeof lhs)
        return bad_override(o, "name too long", e);
    memcpy(lhs, o, (size_t)(eq - o));
    lhs[eq - o] = '\0';
    char *name = trim(lhs);
    lower_in_place(name);
    char *dot = strrchr(name, '.');
    if (!dot)
        return bad_override(o, "no '.' between section and key", e);
    *dot = '\0';
    const char *key = dot + 1;
    if (!is_section_name(name))
        return bad_override(o, "bad section name", e);
    if (!is_key_name(key))
        return bad_override(o, "bad key name (letters, digits and '_' only)", e);
    char *val = mps_strdup(eq + 1);
    if (!val)
        return oom(e);
    char *v = trim(val);
    size_t n = strlen(v);
    if (n >= 2 && v[0] == '"' && v[n - 1] == '"') {
        v[n - 1] = '\0';
        v++;
    }
    cfg_sec *s = find_sec(c, name);
    mps_status st = s ? MPS_OK : add_sec(c, name, 0, &s, e);
    if (st == MPS_OK)
        st = set_key(c, s, key, v, 0, true, e);
    mps_free(val);
    return st;
}

/* ------------------------------------------------------------------ */
/* mps_cfg API                                                        */

mps_status mps_cfg_load(const char *path, const char *const *overrides, size_t n_overrides,
                        mps_cfg **out, mps_err *e)
{
    *out = NULL;
    mps_cfg *c = mps_alloc(sizeof *c);
    if (!c)
        return oom(e);
    c->file = mps_strdup(path);
    c->dict = dictionary_new(0);
    if (!c->file || !c->dict) {
        mps_cfg_destroy(&c);
        return oom(e);
    }
    FILE *f = fopen(path, "r");
    if (!f) {
        mps_status st = mps_err_set(e, MPS_ERR_INPUT, "cannot read configuration file '%s': %s", path, strerror(errno));
        mps_cfg_destroy(&c);
        return st;
    }
    mps_status st = parse_stream(c, f, e);
    fclose(f);
    for (size_t i = 0; st == MPS_OK && i < n_overrides; i++)
        st = apply_override(c, overrides[i], e);
    if (st != MPS_OK) {
        mps_cfg_destroy(&c);
        return st;
    }
    *out = c;
    return MPS_OK;
}

void mps_cfg_destroy(mps_cfg **pc)
{
    if (!pc || !*pc)
        return;
    mps_cfg *c = *pc;
    for (size_t i = 0; i < c->nsecs; i++) {
        for (size_t k = 0; k < c->secs[i].nkeys; k++)
            mps_free(c->secs[i].keys[k].key);
        mps_free(c->secs[i].keys);
        mps_free(c->secs[i].name);
    }
    mps_free(c->secs);
    if (c->dict)
        dictionary_del(c->dict);
    mps_free(c->file);
    mps_free(c);
    *pc = NULL;
}

const char *mps_cfg_file(const mps_cfg *c) { return c->file; }
size_t mps_cfg_section_count(const mps_cfg *c) { return c->nsecs; }

const char *mps_cfg_section_name(const mps_cfg *c, size_t i)
{
    return i < c->nsecs ? c->secs[i].name : NULL;
}

bool mps_cfg_has_section(const mps_cfg *c, const char *section) { return find_sec(c, section) != NULL; }

int mps_cfg_section_line(const mps_cfg *c, const char *section)
{
    const cfg_sec *s = find_sec(c, section);
    return s ? s->line : 0;
}

const char *mps_cfg_get(const mps_cfg *c, const char *section, const char *key)
{
    if (!find_key(find_sec(c, section), key))
        return NULL;
    char dk[2 * CFG_NAME_MAX + 2];
    dict_key(dk, sizeof dk, section, key);
    return dictionary_get(c->dict, dk, NULL);
}

int mps_cfg_line(const mps_cfg *c, const char *section, const char *key)
{
    const cfg_key *k = find_key(find_sec(c, section), key);
    return k ? k->line : 0;
}

bool mps_cfg_from_set(const mps_cfg *c, const char *section, const char *key)
{
    const cfg_key *k = find_key(find_sec(c, section), key);
    return k && k->from_set;
}

size_t mps_cfg_key_count(const mps_cfg *c, const char *section)
{
    const cfg_sec *s = find_sec(c, section);
    return s ? s->nkeys : 0;
}

const char *mps_cfg_key_name(const mps_cfg *c, const char *section, size_t i)
{
    const cfg_sec *s = find_sec(c, section);
    return s && i < s->nkeys ? s->keys[i].key : NULL;
}

/* ------------------------------------------------------------------ */
/* Nearest word (Levenshtein)                                         */

#define LEV_MAX 64

static size_t min3(size_t a, size_t b, size_t c)
{
    size_t m = a < b ? a : b;
    return m < c ? m : c;
}

/* Edit distance counting a swap of neighbours as one edit (optimal string
 * alignment): "godo" -> "good" is one typo, as a user sees it. Case-blind. */
static size_t edit_distance(const char *a, const char *b)
{
    size_t na = strlen(a), nb = strlen(b);
    na = na > LEV_MAX ? LEV_MAX : na;
    nb = nb > LEV_MAX ? LEV_MAX : nb;
    size_t buf[3][LEV_MAX + 1];
    size_t *older = buf[0], *prev = buf[1], *cur = buf[2]; /* rows i-2, i-1, i */
    for (size_t j = 0; j <= nb; j++)
        prev[j] = j;
    for (size_t i = 1; i <= na; i++) {
        cur[0] = i;
        int ai = tolower((unsigned char)a[i - 1]);
        for (size_t j = 1; j <= nb; j++) {
            int bj = tolower((unsigned char)b[j - 1]);
            cur[j] = min3(prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (ai != bj));
            bool swapped = i > 1 && j > 1 && ai == tolower((unsigned char)b[j - 2]) &&
                           tolower((unsigned char)a[i - 2]) == bj;
            if (swapped && older[j - 2] + 1 < cur[j])
                cur[j] = older[j - 2] + 1;
        }
        size_t *t = older;
        older = prev;
        prev = cur;
        cur = t;
    }
    return prev[nb];
}

static bool starts_with_ci(const char *s, const char *prefix)
{
    for (; *prefix; s++, prefix++)
        if (tolower((unsigned char)*s) != tolower((unsigned char)*prefix))
            return false;
    return true;
}

const char *mps_nearest_word(const char *word, const char *const *candidates, size_t n)
{
    if (!word || !*word)
        return NULL;
    /* Allow about one typo per four letters: "mbs" -> "mps", "spaceing" -> "spacing",
     * but not "beta" -> "rho". */
    size_t len = strlen(word), limit = len <= 4 ? 1 : (len + 3) / 4;
    const char *best = NULL;
    size_t best_d = limit + 1;
    for (size_t i = 0; i < n; i++) {
        size_t d = edit_distance(word, candidates[i]);
        if (d < best_d) {
            best_d = d;
            best = candidates[i];
        }
    }
    if (best)
        return best;
    /* An abbreviation ("visc" for "viscosity") is also a likely intent. */
    for (size_t i = 0; len >= 3 && i < n; i++)
        if (starts_with_ci(candidates[i], word))
            return candidates[i];
    return NULL;
}

/* ------------------------------------------------------------------ */
/* Describing a parameter's allowed values                            */

static const char *type_word(const mps_param *p)
{
    switch (p->type) {
    case MPS_PARAM_REAL: return "real";
    case MPS_PARAM_INT: return "integer";
    case MPS_PARAM_BOOL: return "bool";
    case MPS_PARAM_STRING: return "string";
    case MPS_PARAM_CHOICE: return "choice";
    case MPS_PARAM_VEC: return "vector";
    case MPS_PARAM_END: break;
    }
    return "?";
}

static bool has_range(const mps_param *p)
{
    bool numeric = p->type == MPS_PARAM_REAL || p->type == MPS_PARAM_INT || p->type == MPS_PARAM_VEC;
    return numeric && (p->flags & (MPS_PARAM_NO_MIN | MPS_PARAM_NO_MAX)) != (MPS_PARAM_NO_MIN | MPS_PARAM_NO_MAX);
}

/* Integers are printed in full ("2000000000", not "2e+09"): users copy them. */
static void format_bound(const mps_param *p, double v, char *buf, size_t n)
{
    if (p->type == MPS_PARAM_INT && v > -1e15 && v < 1e15)
        snprintf(buf, n, "%.0f", v);
    else
        snprintf(buf, n, "%g", v);
}

/* "(0, 1)", "[0, 10]", "(0, +inf)": open/closed as the flags say. */
static void format_interval(const mps_param *p, char *buf, size_t n)
{
    char lo[48], hi[48], v[40];
    if (p->flags & MPS_PARAM_NO_MIN) {
        snprintf(lo, sizeof lo, "(-inf");
    } else {
        format_bound(p, p->min, v, sizeof v);
        snprintf(lo, sizeof lo, "%c%s", (p->flags & MPS_PARAM_MIN_OPEN) ? '(' : '[', v);
    }
    if (p->flags & MPS_PARAM_NO_MAX) {
        snprintf(hi, sizeof hi, "+inf)");
    } else {
        format_bound(p, p->max, v, sizeof v);
        snprintf(hi, sizeof hi, "%s%c", v, (p->flags & MPS_PARAM_MAX_OPEN) ? ')' : ']');
    }
    snprintf(buf, n, "%s, %s", lo, hi);
}

void mps_param_range_text(const mps_param *p, char *buf, size_t n)
{
    if (n == 0)
        return;
    buf[0] = '\0';
    if (has_range(p))
        format_interval(p, buf, n);
}

static void format_choices(const char *choices, char *buf, size_t n)
{
    size_t j = 0;
    for (const char *c = choices ? choices : ""; *c && j + 3 < n; c++) {
        if (*c == '|') {
            buf[j++] = ',';
            buf[j++] = ' ';
        } else {
            buf[j++] = *c;
        }
    }
    buf[j] = '\0';
}

static const char *unit_suffix(const mps_param *p, char *buf, size_t n)
{
    if (p->unit && *p->unit)
        snprintf(buf, n, " %s", p->unit);
    else
        buf[0] = '\0';
    return buf;
}

/* What a valid value looks like: "a real in (0, 1]  m", "one of: a, b". */
static void describe_expected(const mps_param *p, char *buf, size_t n)
{
    char rng[96] = "", u[40], ch[256];
    if (has_range(p))
        format_interval(p, rng, sizeof rng);
    unit_suffix(p, u, sizeof u);
    switch (p->type) {
    case MPS_PARAM_REAL:
        snprintf(buf, n, "a real number%s%s%s", *rng ? " in " : "", rng, u);
        break;
    case MPS_PARAM_INT:
        snprintf(buf, n, "an integer%s%s%s", *rng ? " in " : "", rng, u);
        break;
    case MPS_PARAM_BOOL:
        snprintf(buf, n, "true/false, yes/no, on/off or 1/0");
        break;
    case MPS_PARAM_CHOICE:
        format_choices(p->choices, ch, sizeof ch);
        snprintf(buf, n, "one of: %s", ch);
        break;
    case MPS_PARAM_VEC:
        if (p->ncomp > 0)
            snprintf(buf, n, "%d real numbers separated by spaces or commas%s%s%s", p->ncomp, *rng ? ", each in " : "", rng, u);
        else
            snprintf(buf, n, "one or more real numbers separated by spaces or commas%s%s%s", *rng ? ", each in " : "", rng, u);
        break;
    case MPS_PARAM_STRING:
    case MPS_PARAM_END:
        snprintf(buf, n, "text");
        break;
    }
}

/* ------------------------------------------------------------------ */
/* Parsing one value                                                  */

typedef struct parsed {
    double real;
    long ival;
    bool bval;
    int choice;
    double *vec; /* owned */
    int nvec;
} parsed;

static bool parse_real(const char *s, double *v)
{
    char *end;
    errno = 0;
    *v = strtod(s, &end);
    return end != s && *end == '\0' && errno != ERANGE && isfinite(*v);
}

static bool in_range(const mps_param *p, double v)
{
    unsigned f = p->flags;
    if (!(f & MPS_PARAM_NO_MIN) && ((f & MPS_PARAM_MIN_OPEN) ? !(v > p->min) : !(v >= p->min)))
        return false;
    if (!(f & MPS_PARAM_NO_MAX) && ((f & MPS_PARAM_MAX_OPEN) ? !(v < p->max) : !(v <= p->max)))
        return false;
    return true;
}

static mps_status why_fail(char *why, size_t n, const mps_param *p, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

/* why = "<specific problem>; expected <description>" */
static mps_status why_fail(char *why, size_t n, const mps_param *p, const char *fmt, ...)
{
    char head[256], exp[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(head, sizeof head, fmt, ap);
    va_end(ap);
    describe_expected(p, exp, sizeof exp);
    snprintf(why, n, "%s; expected %s", head, exp);
    return MPS_ERR_INPUT;
}

static mps_status parse_num(const mps_param *p, const char *t, parsed *o, char *why, size_t n)
{
    double v;
    if (p->type == MPS_PARAM_INT) {
        char *end;
        errno = 0;
        long iv = strtol(t, &end, 10);
        if (end == t || *end != '\0' || errno == ERANGE)
            return why_fail(why, n, p, "'%s' is not an integer", t);
        v = (double)iv;
        o->ival = iv;
    } else if (!parse_real(t, &v)) {
        return why_fail(why, n, p, "'%s' is not a real number", t);
    }
    o->real = v;
    if (!in_range(p, v)) {
        char rng[96], u[40];
        format_interval(p, rng, sizeof rng);
        snprintf(why, n, "%s is outside the allowed range %s%s", t, rng, unit_suffix(p, u, sizeof u));
        return MPS_ERR_INPUT;
    }
    return MPS_OK;
}

static mps_status parse_bool(const mps_param *p, const char *t, parsed *o, char *why, size_t n)
{
    static const char *const yes[] = {"true", "yes", "on", "1"}, *const no[] = {"false", "no", "off", "0"};
    for (int i = 0; i < 4; i++) {
        if (strcasecmp(t, yes[i]) == 0) {
            o->bval = true;
            return MPS_OK;
        }
        if (strcasecmp(t, no[i]) == 0) {
            o->bval = false;
            return MPS_OK;
        }
    }
    return why_fail(why, n, p, "'%s' is not a boolean", t);
}

static mps_status parse_choice(const mps_param *p, const char *t, parsed *o, char *why, size_t n)
{
    const char *c = p->choices ? p->choices : "";
    const char *words[64];
    char store[1024];
    snprintf(store, sizeof store, "%s", c);
    int nw = 0;
    char *save = NULL;
    for (char *tok = strtok_r(store, "|", &save); tok && nw < 64; tok = strtok_r(NULL, "|", &save)) {
        if (strcasecmp(tok, t) == 0) {
            o->choice = nw;
            return MPS_OK;
        }
        words[nw++] = tok;
    }
    const char *near = mps_nearest_word(t, words, (size_t)nw);
    if (near)
        return why_fail(why, n, p, "'%s' is not a valid choice (did you mean '%s'?)", t, near);
    return why_fail(why, n, p, "'%s' is not a valid choice", t);
}

/* One component of a VEC: a finite real inside the key's range. */
static mps_status parse_component(const mps_param *p, const char *tok, int idx, double *v, char *why, size_t n)
{
    if (!parse_real(tok, v))
        return why_fail(why, n, p, "component %d '%s' is not a real number", idx, tok);
    if (!in_range(p, *v)) {
        char rng[96], u[40];
        format_interval(p, rng, sizeof rng);
        snprintf(why, n, "component %d (%s) is outside the allowed range %s%s", idx, tok, rng,
                 unit_suffix(p, u, sizeof u));
        return MPS_ERR_INPUT;
    }
    return MPS_OK;
}

static mps_status parse_vec(const mps_param *p, const char *t, parsed *o, char *why, size_t n)
{
    size_t cap = strlen(t) / 2 + 1; /* components need a separator each: never more than this */
    char *copy = mps_strdup(t);
    double *v = mps_alloc(cap * sizeof *v);
    mps_status st = MPS_OK;
    int count = 0;
    if (!copy || !v) {
        snprintf(why, n, "out of memory");
        st = MPS_ERR_INTERNAL;
    }
    char *save = NULL;
    for (char *tok = copy ? strtok_r(copy, " \t,", &save) : NULL; tok && st == MPS_OK;
         tok = strtok_r(NULL, " \t,", &save), count++)
        st = parse_component(p, tok, count + 1, &v[count], why, n);
    if (st == MPS_OK && (count == 0 || (p->ncomp > 0 && count != p->ncomp)))
        st = why_fail(why, n, p, "got %d number%s", count, count == 1 ? "" : "s");
    mps_free(copy);
    if (st != MPS_OK) {
        mps_free(v);
        return st;
    }
    o->vec = v;
    o->nvec = count;
    return MPS_OK;
}

/* Parse text as p says into o (may be NULL). why gets the reason on failure. */
static mps_status parse_value(const mps_param *p, const char *text, parsed *o, char *why, size_t n)
{
    parsed tmp = {0};
    if (!o)
        o = &tmp;
    memset(o, 0, sizeof *o);
    o->choice = -1;
    mps_status st;
    if (p->type != MPS_PARAM_STRING && !*text)
        st = why_fail(why, n, p, "empty value");
    else if (p->type == MPS_PARAM_STRING)
        st = (p->flags & MPS_PARAM_REQUIRED) && !*text ? why_fail(why, n, p, "empty value") : MPS_OK;
    else if (p->type == MPS_PARAM_REAL || p->type == MPS_PARAM_INT)
        st = parse_num(p, text, o, why, n);
    else if (p->type == MPS_PARAM_BOOL)
        st = parse_bool(p, text, o, why, n);
    else if (p->type == MPS_PARAM_CHOICE)
        st = parse_choice(p, text, o, why, n);
    else if (p->type == MPS_PARAM_VEC)
        st = parse_vec(p, text, o, why, n);
    else
        st = why_fail(why, n, p, "unknown parameter type %d (schema bug)", (int)p->type);
    if (o == &tmp)
        mps_free(tmp.vec);
    return st;
}

mps_status mps_param_parse_check(const mps_param *p, const char *text, char *why, size_t why_len)
{
    char dummy[8];
    if (!why || why_len == 0) {
        why = dummy;
        why_len = sizeof dummy;
    }
    why[0] = '\0';
    return parse_value(p, text ? text : "", NULL, why, why_len);
}

/* A default of "" means "no value" for every type but STRING. */
static bool default_is_value(const mps_param *p)
{
    return p->def && (p->type == MPS_PARAM_STRING || *p->def);
}

/* ------------------------------------------------------------------ */
/* Schema self-check                                                  */

static mps_status schema_bug(mps_err *e, const char *owner, const char *key, const char *why)
{
    return mps_err_set(e, MPS_ERR_INTERNAL, "schema of %s: key '%s': %s (a bug in that code, not in your input)",
                       owner, key ? key : "(null)", why);
}

static mps_status check_param(const mps_param *p, const char *owner, mps_err *e)
{
    char why[512];
    if (!p->key || !is_key_name(p->key))
        return schema_bug(e, owner, p->key, "key must be lower-case letters, digits and '_'");
    if (p->type < MPS_PARAM_REAL || p->type > MPS_PARAM_VEC)
        return schema_bug(e, owner, p->key, "unknown type");
    if (!p->help || !*p->help)
        return schema_bug(e, owner, p->key, "help text missing");
    if (p->type == MPS_PARAM_CHOICE && (!p->choices || !*p->choices || strstr(p->choices, "||") ||
                                        *p->choices == '|' || p->choices[strlen(p->choices) - 1] == '|'))
        return schema_bug(e, owner, p->key, "choices must be non-empty words separated by '|'");
    if (p->type == MPS_PARAM_VEC && p->ncomp < 0)
        return schema_bug(e, owner, p->key, "ncomp must be >= 0");
    if (has_range(p) && !(p->flags & (MPS_PARAM_NO_MIN | MPS_PARAM_NO_MAX)) && !(p->min <= p->max))
        return schema_bug(e, owner, p->key, "min > max");
    if ((p->flags & MPS_PARAM_REQUIRED) && p->def)
        return schema_bug(e, owner, p->key, "a REQUIRED key has no default");
    if (default_is_value(p) && parse_value(p, p->def, NULL, why, sizeof why) != MPS_OK) {
        char msg[640];
        snprintf(msg, sizeof msg, "default '%s' is invalid: %s", p->def, why);
        return schema_bug(e, owner, p->key, msg);
    }
    return MPS_OK;
}

mps_status mps_schema_check(const mps_param *schema, const char *owner, mps_err *e)
{
    if (!owner)
        owner = "?";
    for (const mps_param *p = schema; p && p->key; p++) {
        MPS_TRY(check_param(p, owner, e));
        for (const mps_param *q = schema; q < p; q++)
            if (strcmp(q->key, p->key) == 0)
                return schema_bug(e, owner, p->key, "declared twice");
    }
    return MPS_OK;
}

/* ------------------------------------------------------------------ */
/* Validated sections                                                 */

typedef struct sec_val {
    const mps_param *p;
    char *text; /* resolved text (owned), NULL: no value */
    int line;
    bool given, from_set;
    parsed v;
} sec_val;

struct mps_section {
    char *name, *file;
    int line;
    sec_val *vals;
    size_t n;
    char set_aside[512]; /* TYPE_SWAP: the file's keys of another type, "key (line N), ..." */
};

const char *mps_section_name(const mps_section *s) { return s->name; }
const char *mps_section_file(const mps_section *s) { return s->file; }

static const sec_val *find_val(const mps_section *s, const char *key)
{
    for (size_t i = 0; i < s->n; i++)
        if (strcmp(s->vals[i].p->key, key) == 0)
            return &s->vals[i];
    return NULL;
}

int mps_section_line(const mps_section *s, const char *key)
{
    const sec_val *v = find_val(s, key);
    return v ? v->line : 0;
}

bool mps_param_given(const mps_section *s, const char *key)
{
    const sec_val *v = find_val(s, key);
    return v && v->given;
}

const char *mps_param_text(const mps_section *s, const char *key)
{
    const sec_val *v = find_val(s, key);
    return v ? v->text : NULL;
}

/* A getter asked for a key its schema lacks, or with the wrong type: a plugin bug. */
static const sec_val *getter(const mps_section *s, const char *key, mps_param_type want, const char *fn)
{
    const sec_val *v = find_val(s, key);
    if (!v) {
        fprintf(stderr, "mpsfsi: internal error: %s(\"%s\"): key not in the schema of [%s] (plugin bug)\n", fn, key,
                s->name);
        return NULL;
    }
    bool ok = v->p->type == want || (want == MPS_PARAM_REAL && v->p->type == MPS_PARAM_INT) ||
              want == MPS_PARAM_STRING;
    if (!ok) {
        fprintf(stderr, "mpsfsi: internal error: %s(\"%s\"): [%s] %s is a %s (plugin bug)\n", fn, key, s->name, key,
                type_word(v->p));
        return NULL;
    }
    return v->text ? v : NULL;
}

mps_real mps_param_real(const mps_section *s, const char *key)
{
    const sec_val *v = getter(s, key, MPS_PARAM_REAL, "mps_param_real");
    return v ? (mps_real)v->v.real : 0;
}

long mps_param_int(const mps_section *s, const char *key)
{
    const sec_val *v = getter(s, key, MPS_PARAM_INT, "mps_param_int");
    return v ? v->v.ival : 0;
}

bool mps_param_bool(const mps_section *s, const char *key)
{
    const sec_val *v = getter(s, key, MPS_PARAM_BOOL, "mps_param_bool");
    return v ? v->v.bval : false;
}

const char *mps_param_str(const mps_section *s, const char *key)
{
    const sec_val *v = getter(s, key, MPS_PARAM_STRING, "mps_param_str");
    return v ? v->text : "";
}

int mps_param_choice(const mps_section *s, const char *key)
{
    const sec_val *v = getter(s, key, MPS_PARAM_CHOICE, "mps_param_choice");
    return v ? v->v.choice : -1;
}

int mps_param_vec(const mps_section *s, const char *key, mps_real *out, int max)
{
    const sec_val *v = getter(s, key, MPS_PARAM_VEC, "mps_param_vec");
    if (!v)
        return 0;
    int n = v->v.nvec < max ? v->v.nvec : max;
    for (int i = 0; i < n; i++)
        out[i] = (mps_real)v->v.vec[i];
    return n;
}

/* "FILE:LINE: [section] key" (LINE omitted when unknown, "(--set)" when from the command line). */
static void place(char *buf, size_t n, const char *file, const char *sec, int line, const char *key, bool from_set)
{
    char ln[24] = "";
    if (line > 0)
        snprintf(ln, sizeof ln, ":%d", line);
    snprintf(buf, n, "%s%s: [%s]%s%s%s", file, ln, sec, key ? " " : "", key ? key : "", from_set ? " (--set)" : "");
}

mps_status mps_section_error(mps_err *e, mps_status st, const mps_section *s, const char *key, const char *fmt, ...)
{
    char where[512], msg[MPS_ERR_MSG_LEN];
    const sec_val *v = key ? find_val(s, key) : NULL;
    int line = key ? (v ? v->line : 0) : s->line;
    place(where, sizeof where, s->file, s->name, line, key, v && v->from_set);
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return mps_err_set(e, st, "%s: %s", where, msg);
}

/* Several problems of one section are reported together, one per line. */
typedef struct errbuf {
    char text[MPS_ERR_MSG_LEN];
    size_t len;
    int count;
} errbuf;

static void errbuf_add(errbuf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void errbuf_add(errbuf *b, const char *fmt, ...)
{
    size_t room = sizeof b->text - b->len;
    if (room < 2) {
        b->count++;
        return;
    }
    if (b->count > 0) {
        b->text[b->len++] = '\n';
        room--;
    }
    va_list ap;
    va_start(ap, fmt);
    int w = vsnprintf(b->text + b->len, room, fmt, ap);
    va_end(ap);
    b->len += (w < 0) ? 0 : ((size_t)w < room ? (size_t)w : room - 1);
    b->count++;
}

static void join_keys(const mps_param *const *params, size_t n, char *buf, size_t len)
{
    size_t j = 0;
    buf[0] = '\0';
    for (size_t i = 0; i < n && j + 1 < len; i++) {
        int w = snprintf(buf + j, len - j, "%s%s", i ? ", " : "", params[i]->key);
        j += (w < 0) ? 0 : (size_t)w;
    }
    if (j >= len && len > 4)
        strcpy(buf + len - 4, "...");
}

/* Flatten the schema union; a key declared twice is a bug in the schemas. */
static mps_status collect_params(const mps_param *const *schemas, size_t nschemas, const char *sec,
                                 const mps_param ***out, size_t *n, mps_err *e)
{
    size_t total = 0;
    for (size_t s = 0; s < nschemas; s++)
        for (const mps_param *p = schemas[s]; p && p->key; p++)
            total++;
    const mps_param **list = mps_alloc((total + 1) * sizeof *list);
    if (!list)
        return oom(e);
    size_t k = 0;
    for (size_t s = 0; s < nschemas; s++)
        for (const mps_param *p = schemas[s]; p && p->key; p++) {
            for (size_t i = 0; i < k; i++)
                if (strcmp(list[i]->key, p->key) == 0) {
                    mps_free(list);
                    return mps_err_set(e, MPS_ERR_INTERNAL,
                                       "schemas for [%s] declare key '%s' twice (a bug in the core or a plugin)", sec,
                                       p->key);
                }
            list[k++] = p;
        }
    *out = list;
    *n = k;
    return MPS_OK;
}

static void report_unknown(errbuf *b, const mps_cfg *c, const char *sec, const char *key,
                           const mps_param *const *params, size_t n)
{
    char where[512], keys[1024];
    const char **names = mps_alloc((n + 1) * sizeof *names);
    for (size_t i = 0; names && i < n; i++)
        names[i] = params[i]->key;
    const char *near = names ? mps_nearest_word(key, names, n) : NULL;
    join_keys(params, n, keys, sizeof keys);
    place(where, sizeof where, c->file, sec, mps_cfg_line(c, sec, key), NULL, mps_cfg_from_set(c, sec, key));
    if (near)
        errbuf_add(b, "%s unknown key '%s' — did you mean '%s'? Valid keys: %s", where, key, near, keys);
    else
        errbuf_add(b, "%s unknown key '%s'. Valid keys: %s", where, key, n ? keys : "(none)");
    mps_free(names);
}

static void fill_value(sec_val *v, const mps_cfg *c, const char *sec, errbuf *b)
{
    const mps_param *p = v->p;
    const char *text = mps_cfg_get(c, sec, p->key);
    char why[1024], where[512];
    v->given = text != NULL;
    v->line = mps_cfg_line(c, sec, p->key);
    v->from_set = mps_cfg_from_set(c, sec, p->key);
    v->v.choice = -1;
    if (!text && (p->flags & MPS_PARAM_REQUIRED)) {
        char exp[400];
        describe_expected(p, exp, sizeof exp);
        place(where, sizeof where, c->file, sec, mps_cfg_section_line(c, sec), NULL, false);
        errbuf_add(b, "%s missing required key '%s' (%s): %s", where, p->key, exp, p->help);
        return;
    }
    if (!text)
        text = default_is_value(p) ? p->def : NULL;
    if (!text)
        return;
    v->text = mps_strdup(text);
    if (parse_value(p, text, &v->v, why, sizeof why) != MPS_OK) {
        place(where, sizeof where, c->file, sec, v->line, p->key, v->from_set);
        if (v->given)
            errbuf_add(b, "%s = %s: %s", where, text, why);
        else
            errbuf_add(b, "%s: invalid schema default '%s': %s (a bug in the schema)", where, text, why);
    }
}

static void note_set_aside(mps_section *s, const char *key, int line)
{
    size_t len = strlen(s->set_aside);
    snprintf(s->set_aside + len, sizeof s->set_aside - len, "%s%s (line %d)", len ? ", " : "", key, line);
}

const char *mps_section_set_aside(const mps_section *s) { return s->set_aside[0] ? s->set_aside : NULL; }

mps_status mps_section_build(const mps_cfg *c, const char *section_name, const mps_param *const *schemas,
                             size_t nschemas, mps_section **out, mps_err *e)
{
    *out = NULL;
    const mps_param **params = NULL;
    size_t np = 0;
    MPS_TRY(collect_params(schemas, nschemas, section_name, &params, &np, e));
    mps_section *s = mps_alloc(sizeof *s);
    if (s) {
        s->name = mps_strdup(section_name);
        s->file = mps_strdup(c->file);
        s->vals = mps_alloc((np + 1) * sizeof *s->vals);
        s->n = np;
        s->line = mps_cfg_section_line(c, section_name);
    }
    if (!s || !s->name || !s->file || !s->vals) {
        mps_free(params);
        mps_section_destroy(&s);
        return oom(e);
    }
    errbuf b = {.len = 0, .count = 0};
    b.text[0] = '\0';
    /* TYPE_SWAP: with `type` replaced by --set (e.g. solid.integrator.type=newmark on a scene
     * written for symplectic), a key of the file that the new type does not have belongs to the
     * file's type: it is set aside and reported (mps_section_set_aside), not an error, so that
     * a scene runs unchanged apart from its type key. Keys given by --set are always checked. */
    bool type_swapped = mps_cfg_from_set(c, section_name, "type");
    for (size_t i = 0; i < mps_cfg_key_count(c, section_name); i++) {
        const char *key = mps_cfg_key_name(c, section_name, i);
        bool known = false;
        for (size_t k = 0; k < np && !known; k++)
            known = strcmp(params[k]->key, key) == 0;
        if (!known && type_swapped && !mps_cfg_from_set(c, section_name, key))
            note_set_aside(s, key, mps_cfg_line(c, section_name, key));
        else if (!known)
            report_unknown(&b, c, section_name, key, params, np);
    }
    for (size_t k = 0; k < np; k++) {
        s->vals[k].p = params[k];
        fill_value(&s->vals[k], c, section_name, &b);
    }
    mps_free(params);
    if (b.count > 0) {
        mps_section_destroy(&s);
        return mps_err_set(e, MPS_ERR_INPUT, "%s", b.text);
    }
    *out = s;
    return MPS_OK;
}

void mps_section_destroy(mps_section **ps)
{
    if (!ps || !*ps)
        return;
    mps_section *s = *ps;
    for (size_t i = 0; s->vals && i < s->n; i++) {
        mps_free(s->vals[i].text);
        mps_free(s->vals[i].v.vec);
    }
    mps_free(s->vals);
    mps_free(s->name);
    mps_free(s->file);
    mps_free(s);
    *ps = NULL;
}

/* A value the line pass would cut at ';' or '#' (or with outer blanks) is quoted. */
static bool needs_quotes(const char *t)
{
    size_t n = strlen(t);
    return strpbrk(t, ";#") || (n && (isspace((unsigned char)t[0]) || isspace((unsigned char)t[n - 1])));
}

void mps_section_print(const mps_section *s, FILE *f)
{
    fprintf(f, "[%s]\n", s->name);
    for (size_t i = 0; i < s->n; i++) {
        const sec_val *v = &s->vals[i];
        if (!v->text) {
            fprintf(f, "; %s = (not set)\n", v->p->key);
            continue;
        }
        if (!v->given && !*v->text) { /* as a comment, so reading the print back keeps it unset */
            fprintf(f, "; %s = (empty)  ; default\n", v->p->key);
            continue;
        }
        const char *q = needs_quotes(v->text) ? "\"" : "";
        fprintf(f, "%s = %s%s%s%s\n", v->p->key, q, v->text, q, v->given ? (v->from_set ? "  ; --set" : "") : "  ; default");
    }
}

void mps_sections_print(const mps_section *const *secs, size_t n, FILE *f)
{
    for (size_t i = 0; i < n; i++) {
        if (i)
            fputc('\n', f);
        mps_section_print(secs[i], f);
    }
}

/* ------------------------------------------------------------------ */
/* Section names against the known set                                */

static bool matches_pattern(const char *name, const char *pat)
{
    size_t n = strlen(pat);
    if (n >= 2 && pat[n - 1] == '*' && pat[n - 2] == '.')
        return strncmp(name, pat, n - 1) == 0 && name[n - 1] != '\0';
    return strcmp(name, pat) == 0;
}

/* A suggestion for a pattern keeps the user's own suffix: [bodi.tank] -> [body.tank]. */
static void pattern_candidate(const char *pat, const char *name, char *buf, size_t n)
{
    size_t len = strlen(pat);
    const char *dot = strchr(name, '.');
    if (len >= 2 && pat[len - 1] == '*')
        snprintf(buf, n, "%.*s%s", (int)(len - 1), pat, dot ? dot + 1 : "NAME");
    else
        snprintf(buf, n, "%s", pat);
}

static void known_list(const char *const *known, size_t n, char *buf, size_t len)
{
    size_t j = 0;
    buf[0] = '\0';
    for (size_t i = 0; i < n && j + 1 < len; i++) {
        size_t pl = strlen(known[i]);
        bool pat = pl >= 2 && known[i][pl - 1] == '*';
        int w = snprintf(buf + j, len - j, "%s[%.*s%s]", i ? ", " : "", (int)(pat ? pl - 1 : pl), known[i], pat ? "NAME" : "");
        j += (w < 0) ? 0 : (size_t)w;
    }
}

static void report_unknown_section(errbuf *b, const mps_cfg *c, const cfg_sec *s, const char *const *known, size_t n)
{
    char (*cand)[CFG_NAME_MAX * 2] = mps_alloc((n + 1) * sizeof *cand);
    const char **ptrs = mps_alloc((n + 1) * sizeof *ptrs);
    char list[1024], where[256];
    for (size_t i = 0; cand && ptrs && i < n; i++) {
        pattern_candidate(known[i], s->name, cand[i], sizeof cand[i]);
        ptrs[i] = cand[i];
    }
    const char *near = cand && ptrs ? mps_nearest_word(s->name, ptrs, n) : NULL;
    known_list(known, n, list, sizeof list);
    snprintf(where, sizeof where, s->line > 0 ? "%s:%d" : "%s", c->file, s->line);
    if (near)
        errbuf_add(b, "%s: unknown section [%s] — did you mean [%s]? Known sections: %s", where, s->name, near, list);
    else
        errbuf_add(b, "%s: unknown section [%s]. Known sections: %s", where, s->name, list);
    mps_free(cand);
    mps_free(ptrs);
}

mps_status mps_cfg_check_sections(const mps_cfg *c, const char *const *known, size_t nknown, mps_err *e)
{
    errbuf b = {.len = 0, .count = 0};
    b.text[0] = '\0';
    for (size_t i = 0; i < c->nsecs; i++) {
        bool ok = false;
        for (size_t k = 0; k < nknown && !ok; k++)
            ok = matches_pattern(c->secs[i].name, known[k]);
        if (!ok)
            report_unknown_section(&b, c, &c->secs[i], known, nknown);
    }
    return b.count ? mps_err_set(e, MPS_ERR_INPUT, "%s", b.text) : MPS_OK;
}

/* ------------------------------------------------------------------ */
/* Markdown documentation of a schema                                 */

static void md_escaped(FILE *f, const char *s)
{
    for (; s && *s; s++) {
        if (*s == '|')
            fputs("\\|", f);
        else if (*s == '\n')
            fputc(' ', f);
        else
            fputc(*s, f);
    }
}

static void md_type(const mps_param *p, FILE *f)
{
    if (p->type == MPS_PARAM_VEC && p->ncomp > 0)
        fprintf(f, "vector(%d)", p->ncomp);
    else
        fputs(type_word(p), f);
}

void mps_schema_markdown(const char *title, const mps_param *schema, FILE *f)
{
    if (title)
        fprintf(f, "### %s\n\n", title);
    fputs("| key | type | default | range / choices | unit | description |\n", f);
    fputs("|---|---|---|---|---|---|\n", f);
    for (const mps_param *p = schema; p && p->key; p++) {
        char rng[256] = "";
        if (p->type == MPS_PARAM_CHOICE)
            format_choices(p->choices, rng, sizeof rng);
        else if (p->type == MPS_PARAM_BOOL)
            snprintf(rng, sizeof rng, "true, false");
        else if (has_range(p))
            format_interval(p, rng, sizeof rng);
        fprintf(f, "| `%s` | ", p->key);
        md_type(p, f);
        fputs(" | ", f);
        if (p->flags & MPS_PARAM_REQUIRED)
            fputs("**required**", f);
        else if (default_is_value(p) && *p->def)
            fprintf(f, "`%s`", p->def);
        else
            fputs("(none)", f);
        fputs(" | ", f);
        md_escaped(f, rng);
        fprintf(f, " | %s | ", p->unit && *p->unit ? p->unit : (p->unit ? "1" : ""));
        md_escaped(f, p->help);
        fputs(" |\n", f);
    }
    fputc('\n', f);
}
