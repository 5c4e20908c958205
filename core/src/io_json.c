/* A minimal JSON writer for summary.json and the resolved configuration.
 * Output is pretty-printed (two spaces per level), strings escaped per
 * RFC 8259, numbers in the shortest of %.15g/%.17g that reads back exactly,
 * NaN and infinities as null (JSON has no such numbers). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io.h"

#define JSON_MAX_DEPTH 64

struct mps_json {
    char *buf;
    size_t len, cap;
    bool failed;               /* an allocation failed: text is NULL from then on */
    int depth;
    bool first[JSON_MAX_DEPTH]; /* no member written yet at this level */
};

mps_json *mps_json_new(void)
{
    mps_json *j = mps_alloc(sizeof *j);
    if (j)
        j->first[0] = true;
    return j;
}

void mps_json_free(mps_json **j)
{
    if (!j || !*j)
        return;
    mps_free((*j)->buf);
    mps_free(*j);
    *j = NULL;
}

static void put(mps_json *j, const char *s, size_t n)
{
    if (j->failed)
        return;
    if (j->len + n + 1 > j->cap) {
        size_t cap = j->cap ? j->cap : 256;
        while (j->len + n + 1 > cap)
            cap *= 2;
        char *nb = mps_realloc(j->buf, cap);
        if (!nb) {
            j->failed = true;
            return;
        }
        j->buf = nb;
        j->cap = cap;
    }
    memcpy(j->buf + j->len, s, n);
    j->len += n;
    j->buf[j->len] = '\0';
}

static void puts_(mps_json *j, const char *s) { put(j, s, strlen(s)); }

static void put_escaped(mps_json *j, const char *s)
{
    puts_(j, "\"");
    for (const unsigned char *c = (const unsigned char *)(s ? s : ""); *c; c++) {
        char esc[8];
        switch (*c) {
        case '"': puts_(j, "\\\""); break;
        case '\\': puts_(j, "\\\\"); break;
        case '\n': puts_(j, "\\n"); break;
        case '\r': puts_(j, "\\r"); break;
        case '\t': puts_(j, "\\t"); break;
        case '\b': puts_(j, "\\b"); break;
        case '\f': puts_(j, "\\f"); break;
        default:
            if (*c < 0x20) { /* other control characters must be \u-escaped */
                snprintf(esc, sizeof esc, "\\u%04x", *c);
                puts_(j, esc);
            } else {
                put(j, (const char *)c, 1); /* UTF-8 bytes pass through */
            }
        }
    }
    puts_(j, "\"");
}

static void indent(mps_json *j)
{
    puts_(j, "\n");
    for (int k = 0; k < j->depth; k++)
        puts_(j, "  ");
}

/* Separator, newline + indent, and "key": before a value. */
static void member(mps_json *j, const char *key)
{
    if (j->depth > 0) {
        if (!j->first[j->depth])
            puts_(j, ",");
        indent(j);
    }
    j->first[j->depth] = false;
    if (key && j->depth > 0) {
        put_escaped(j, key);
        puts_(j, ": ");
    }
}

static void open_(mps_json *j, const char *key, const char *bracket)
{
    member(j, key);
    puts_(j, bracket);
    if (j->depth + 1 >= JSON_MAX_DEPTH) {
        j->failed = true; /* deeper than any document we write: a caller bug */
        return;
    }
    j->depth++;
    j->first[j->depth] = true;
}

static void close_(mps_json *j, const char *bracket)
{
    if (j->depth == 0) {
        j->failed = true; /* unbalanced end */
        return;
    }
    bool empty = j->first[j->depth];
    j->depth--;
    if (!empty)
        indent(j);
    puts_(j, bracket);
    if (j->depth == 0)
        puts_(j, "\n");
}

void mps_json_obj_begin(mps_json *j, const char *key) { open_(j, key, "{"); }
void mps_json_obj_end(mps_json *j) { close_(j, "}"); }
void mps_json_arr_begin(mps_json *j, const char *key) { open_(j, key, "["); }
void mps_json_arr_end(mps_json *j) { close_(j, "]"); }

void mps_json_str(mps_json *j, const char *key, const char *v)
{
    member(j, key);
    if (v)
        put_escaped(j, v);
    else
        puts_(j, "null");
}

void mps_json_num(mps_json *j, const char *key, double v)
{
    member(j, key);
    if (!isfinite(v)) {
        puts_(j, "null");
        return;
    }
    char s[40];
    snprintf(s, sizeof s, "%.15g", v); /* short when exact (0.1 stays "0.1") */
    if (strtod(s, NULL) != v)
        snprintf(s, sizeof s, "%.17g", v); /* 17 digits always round-trip a double */
    puts_(j, s);
}

void mps_json_int(mps_json *j, const char *key, long long v)
{
    char s[32];
    snprintf(s, sizeof s, "%lld", v);
    member(j, key);
    puts_(j, s);
}

void mps_json_bool(mps_json *j, const char *key, bool v)
{
    member(j, key);
    puts_(j, v ? "true" : "false");
}

const char *mps_json_text(const mps_json *j)
{
    if (!j || j->failed)
        return NULL;
    return j->buf ? j->buf : "";
}

mps_status mps_json_write_file(const mps_json *j, const char *path, mps_err *e)
{
    const char *t = mps_json_text(j);
    if (!t)
        return mps_err_set(e, MPS_ERR_INTERNAL,
                           "cannot write '%s': JSON document invalid (out of memory or "
                           "unbalanced begin/end)",
                           path);
    return mps_write_file_atomic(path, t, strlen(t), e);
}
