/* Checkpoint blobs (tagged records), checkpoint files, particle save/load.
 *
 * A blob is a byte stream of records: uint32 tag length, tag bytes, uint64
 * data length, data bytes (host byte order; the file header records it). Records
 * are found by tag, so the order of saves and loads need not match and an
 * optional record can be tested with mps_blob_has.
 *
 * Checkpoint file: 32-byte header, then the blob.
 *   0  "MPSFSICK"            magic
 *   8  uint32 version        MPS_CHECKPOINT_VERSION
 *   12 uint32 0x01020304     byte-order mark (host order)
 *   16 uint64 payload bytes
 *   24 uint32 CRC-32 of the payload
 *   28 uint32 sizeof(mps_real) | sizeof(mps_index) << 8
 * Any mismatch is MPS_ERR_INPUT with a message saying what is wrong. */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "io.h"

#define MPS_CHECKPOINT_VERSION 1u
#define MPS_CK_MAGIC "MPSFSICK"
#define MPS_CK_HEADER 32u
#define MPS_BOM 0x01020304u
#define MPS_TAG_MAX 255u

typedef struct blob_rec {
    size_t tag_off, tag_len, data_off, data_len;
} blob_rec;

struct mps_blob {
    unsigned char *buf;
    size_t len, cap;
    blob_rec *rec;
    size_t nrec, rec_cap;
    char err[512];
};

/* ---- CRC-32 ------------------------------------------------------------- */

uint32_t mps_crc32(const void *data, size_t n)
{
    /* Reflected polynomial 0xEDB88320, four bits at a time: a 16-entry table
     * needs no initialisation and is fast enough for checkpoint sizes. */
    static const uint32_t nib[16] = {
        0x00000000u, 0x1DB71064u, 0x3B6E20C8u, 0x26D930ACu, 0x76DC4190u, 0x6B6B51F4u,
        0x4DB26158u, 0x5005713Cu, 0xEDB88320u, 0xF00F9344u, 0xD6D6A3E8u, 0xCB61B38Cu,
        0x9B64C2B0u, 0x86D3D2D4u, 0xA00AE278u, 0xBDBDF21Cu};
    const unsigned char *p = data;
    uint32_t c = 0xFFFFFFFFu;
    for (size_t k = 0; k < n; k++) {
        c ^= p[k];
        c = (c >> 4) ^ nib[c & 15u];
        c = (c >> 4) ^ nib[c & 15u];
    }
    return c ^ 0xFFFFFFFFu;
}

/* ---- blob ---------------------------------------------------------------- */

mps_blob *mps_blob_new(void) { return mps_alloc(sizeof(mps_blob)); }

void mps_blob_free(mps_blob **b)
{
    if (!b || !*b)
        return;
    mps_free((*b)->buf);
    mps_free((*b)->rec);
    mps_free(*b);
    *b = NULL;
}

const void *mps_blob_data(const mps_blob *b, size_t *n)
{
    *n = b->len;
    return b->buf;
}

const char *mps_blob_error(const mps_blob *b) { return b ? b->err : "no blob"; }

static mps_status blob_fail(mps_blob *b, mps_status st, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static mps_status blob_fail(mps_blob *b, mps_status st, const char *fmt, ...)
{
    if (b) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(b->err, sizeof b->err, fmt, ap);
        va_end(ap);
    }
    return st;
}

static bool reserve(mps_blob *b, size_t extra)
{
    if (b->len + extra <= b->cap)
        return true;
    size_t cap = b->cap ? b->cap : 1024;
    while (cap < b->len + extra)
        cap *= 2;
    unsigned char *nb = mps_realloc(b->buf, cap);
    if (!nb)
        return false;
    b->buf = nb;
    b->cap = cap;
    return true;
}

static bool add_rec(mps_blob *b, blob_rec r)
{
    if (b->nrec == b->rec_cap) {
        size_t cap = b->rec_cap ? 2 * b->rec_cap : 32;
        blob_rec *nr = mps_realloc(b->rec, cap * sizeof *nr);
        if (!nr)
            return false;
        b->rec = nr;
        b->rec_cap = cap;
    }
    b->rec[b->nrec++] = r;
    return true;
}

static const blob_rec *lookup(const mps_blob *b, const char *tag)
{
    size_t tl = strlen(tag);
    for (size_t k = 0; k < b->nrec; k++)
        if (b->rec[k].tag_len == tl && memcmp(b->buf + b->rec[k].tag_off, tag, tl) == 0)
            return &b->rec[k];
    return NULL;
}

mps_status mps_blob_put(mps_blob *b, const char *tag, const void *data, size_t nbytes)
{
    if (!b || !tag || !*tag || strlen(tag) > MPS_TAG_MAX || (nbytes && !data))
        return blob_fail(b, MPS_ERR_INTERNAL,
                         "checkpoint record '%s': empty tag, tag longer than %u characters, or "
                         "no data for %zu bytes",
                         tag ? tag : "(null)", MPS_TAG_MAX, nbytes);
    if (lookup(b, tag))
        return blob_fail(b, MPS_ERR_INTERNAL,
                         "checkpoint record '%s' written twice (tags must be unique)",
                         tag);
    uint32_t tl = (uint32_t)strlen(tag);
    uint64_t dl = nbytes;
    size_t need = sizeof tl + tl + sizeof dl + nbytes;
    if (!reserve(b, need))
        return blob_fail(b, MPS_ERR_INTERNAL, "out of memory writing checkpoint record '%s'",
                         tag);
    blob_rec r = {b->len + sizeof tl, tl, b->len + sizeof tl + tl + sizeof dl, nbytes};
    if (!add_rec(b, r))
        return blob_fail(b, MPS_ERR_INTERNAL, "out of memory writing checkpoint record '%s'",
                         tag);
    unsigned char *w = b->buf + b->len;
    memcpy(w, &tl, sizeof tl);
    memcpy(w + sizeof tl, tag, tl);
    memcpy(w + sizeof tl + tl, &dl, sizeof dl);
    if (nbytes)
        memcpy(w + sizeof tl + tl + sizeof dl, data, nbytes);
    b->len += need;
    return MPS_OK;
}

bool mps_blob_has(const mps_blob *b, const char *tag) { return b && tag && lookup(b, tag); }

mps_status mps_blob_find(mps_blob *b, const char *tag, const void **data, size_t *n)
{
    const blob_rec *r = b && tag ? lookup(b, tag) : NULL;
    if (!r)
        return blob_fail(b, MPS_ERR_INPUT,
                         "checkpoint has no record '%s' (written by a different scene or "
                         "plugin version?)",
                         tag ? tag : "(null)");
    *data = b->buf + r->data_off;
    *n = r->data_len;
    return MPS_OK;
}

mps_status mps_blob_get(mps_blob *b, const char *tag, void *data, size_t nbytes)
{
    const void *src;
    size_t n;
    MPS_TRY(mps_blob_find(b, tag, &src, &n));
    if (n != nbytes)
        return blob_fail(b, MPS_ERR_INPUT,
                         "checkpoint record '%s' has %zu bytes, %zu expected (written by a "
                         "different scene or plugin version?)",
                         tag, n, nbytes);
    if (n)
        memcpy(data, src, n);
    return MPS_OK;
}

/* Index the records of a byte stream; false if they do not tile it exactly. */
static bool blob_index(mps_blob *b)
{
    size_t at = 0;
    while (at < b->len) {
        uint32_t tl;
        uint64_t dl;
        if (b->len - at < sizeof tl)
            return false;
        memcpy(&tl, b->buf + at, sizeof tl);
        if (tl == 0 || tl > MPS_TAG_MAX || b->len - at - sizeof tl < (size_t)tl + sizeof dl)
            return false;
        memcpy(&dl, b->buf + at + sizeof tl + tl, sizeof dl);
        size_t data_off = at + sizeof tl + tl + sizeof dl;
        if (dl > b->len - data_off)
            return false;
        if (!add_rec(b, (blob_rec){at + sizeof tl, tl, data_off, (size_t)dl}))
            return false;
        at = data_off + (size_t)dl;
    }
    return true;
}

mps_blob *mps_blob_from(const void *data, size_t n)
{
    mps_blob *b = mps_blob_new();
    if (!b)
        return NULL;
    if (n && (!reserve(b, n) || !data)) {
        mps_blob_free(&b);
        return NULL;
    }
    if (n)
        memcpy(b->buf, data, n);
    b->len = n;
    if (!blob_index(b))
        mps_blob_free(&b); /* malformed stream */
    return b;
}

/* ---- checkpoint files ----------------------------------------------------- */

static void put32(unsigned char *w, uint32_t v) { memcpy(w, &v, sizeof v); }
static void put64(unsigned char *w, uint64_t v) { memcpy(w, &v, sizeof v); }
static uint32_t get32(const unsigned char *r)
{
    uint32_t v;
    memcpy(&v, r, sizeof v);
    return v;
}
static uint64_t get64(const unsigned char *r)
{
    uint64_t v;
    memcpy(&v, r, sizeof v);
    return v;
}

static uint32_t type_sizes(void) { return (uint32_t)(sizeof(mps_real) | sizeof(mps_index) << 8); }

mps_status mps_checkpoint_write(const char *path, const mps_blob *b, mps_err *e)
{
    unsigned char h[MPS_CK_HEADER];
    memcpy(h, MPS_CK_MAGIC, 8);
    put32(h + 8, MPS_CHECKPOINT_VERSION);
    put32(h + 12, MPS_BOM);
    put64(h + 16, b->len);
    put32(h + 24, mps_crc32(b->buf, b->len));
    put32(h + 28, type_sizes());
    mps_afile af;
    MPS_TRY(mps_afile_open(&af, path, e));
    if (fwrite(h, 1, sizeof h, af.f) != sizeof h ||
        (b->len && fwrite(b->buf, 1, b->len, af.f) != b->len)) {
        mps_afile_abort(&af);
        return mps_err_set(e, MPS_ERR_IO, "cannot write checkpoint '%s' (disk full?)", path);
    }
    return mps_afile_commit(&af, e);
}

static mps_status check_header(const char *path, const unsigned char *d, size_t n, mps_err *e)
{
    if (n < MPS_CK_HEADER || memcmp(d, MPS_CK_MAGIC, 8) != 0)
        return mps_err_set(e, MPS_ERR_INPUT,
                           "'%s' is not an mpsfsi checkpoint (no MPSFSICK header): pass a "
                           "checkpoint file written by a run to --restart",
                           path);
    if (get32(d + 8) != MPS_CHECKPOINT_VERSION)
        return mps_err_set(e, MPS_ERR_INPUT,
                           "checkpoint '%s' has format version %u; this build reads version %u",
                           path, (unsigned)get32(d + 8), MPS_CHECKPOINT_VERSION);
    if (get32(d + 12) != MPS_BOM || get32(d + 28) != type_sizes())
        return mps_err_set(e, MPS_ERR_INPUT,
                           "checkpoint '%s' was written on a machine with another byte order or "
                           "real/index size; restart on the same kind of machine",
                           path);
    if (get64(d + 16) != n - MPS_CK_HEADER)
        return mps_err_set(e, MPS_ERR_INPUT,
                           "checkpoint '%s' is truncated or corrupted: header says %llu data "
                           "bytes, the file holds %zu",
                           path, (unsigned long long)get64(d + 16), n - MPS_CK_HEADER);
    if (get32(d + 24) != mps_crc32(d + MPS_CK_HEADER, n - MPS_CK_HEADER))
        return mps_err_set(e, MPS_ERR_INPUT,
                           "checkpoint '%s' is corrupted (CRC-32 checksum mismatch): use an "
                           "earlier checkpoint or restart from t = 0",
                           path);
    return MPS_OK;
}

mps_status mps_checkpoint_read(const char *path, mps_blob **b, mps_err *e)
{
    *b = NULL;
    void *data;
    size_t n;
    MPS_TRY(mps_read_file(path, &data, &n, e));
    mps_status st = check_header(path, data, n, e);
    if (st == MPS_OK) {
        *b = mps_blob_from((unsigned char *)data + MPS_CK_HEADER, n - MPS_CK_HEADER);
        if (!*b)
            st = mps_err_set(e, MPS_ERR_INPUT,
                             "checkpoint '%s': records are malformed although the checksum "
                             "matches (written by an incompatible build?)",
                             path);
    }
    mps_free(data);
    return st;
}

/* ---- particles ------------------------------------------------------------ */

/* Each checkpointed field is one record "field:NAME": this header, then the data. */
typedef struct field_meta {
    int32_t type, ncomp;
    uint64_t count;
} field_meta;

#define FIELD_LIST_TAG "particles:fields"

static size_t field_bytes(mps_particles *p, mps_field f)
{
    size_t el = mps_field_type_of(p, f) == MPS_FIELD_INT ? sizeof(int32_t) : sizeof(mps_real);
    return mps_particles_count(p) * (size_t)mps_field_ncomp(p, f) * el;
}

static void *field_data(mps_particles *p, mps_field f)
{
    if (mps_field_type_of(p, f) == MPS_FIELD_INT)
        return mps_field_int(p, f);
    return mps_field_real(p, f);
}

static bool is_ck(mps_particles *p, mps_field f) { return mps_field_flags(p, f) & MPS_FIELD_CHECKPOINT; }

static mps_status blob_to_err(mps_blob *b, mps_status st, mps_err *e)
{
    return mps_err_set(e, st, "%s", mps_blob_error(b));
}

/* The names of the checkpointed fields, NUL-separated, so a load can tell a
 * field the checkpoint has and this run lacks. */
static mps_status save_field_list(mps_particles *p, mps_blob *b, mps_err *e)
{
    size_t len = 0;
    for (mps_field f = 0; f < mps_field_count(p); f++)
        if (is_ck(p, f))
            len += strlen(mps_field_name(p, f)) + 1;
    char *list = mps_alloc(len + 1), *w = list;
    if (!list)
        return mps_err_set(e, MPS_ERR_INTERNAL, "out of memory writing the checkpoint");
    for (mps_field f = 0; f < mps_field_count(p); f++)
        if (is_ck(p, f)) {
            size_t l = strlen(mps_field_name(p, f)) + 1;
            memcpy(w, mps_field_name(p, f), l);
            w += l;
        }
    mps_status st = mps_blob_put(b, FIELD_LIST_TAG, list, len);
    mps_free(list);
    return st == MPS_OK ? MPS_OK : blob_to_err(b, st, e);
}

mps_status mps_particles_save(mps_particles *p, mps_blob *b, mps_err *e)
{
    MPS_TRY(save_field_list(p, b, e));
    for (mps_field f = 0; f < mps_field_count(p); f++) {
        if (!is_ck(p, f))
            continue;
        field_meta m = {(int32_t)mps_field_type_of(p, f), mps_field_ncomp(p, f),
                        mps_particles_count(p)};
        size_t nb = field_bytes(p, f);
        unsigned char *rec = mps_alloc(sizeof m + nb);
        if (!rec)
            return mps_err_set(e, MPS_ERR_INTERNAL, "out of memory saving field '%s'",
                               mps_field_name(p, f));
        memcpy(rec, &m, sizeof m);
        if (nb)
            memcpy(rec + sizeof m, field_data(p, f), nb);
        char tag[MPS_TAG_MAX + 1];
        snprintf(tag, sizeof tag, "field:%s", mps_field_name(p, f));
        mps_status st = mps_blob_put(b, tag, rec, sizeof m + nb);
        mps_free(rec);
        if (st != MPS_OK)
            return blob_to_err(b, st, e);
    }
    return MPS_OK;
}

/* Every field named in the checkpoint must be a checkpointed field of this run. */
static mps_status check_field_list(mps_particles *p, mps_blob *b, mps_err *e)
{
    const void *d;
    size_t n;
    if (mps_blob_find(b, FIELD_LIST_TAG, &d, &n) != MPS_OK)
        return blob_to_err(b, MPS_ERR_INPUT, e);
    const char *s = d, *end = s + n;
    if (n > 0 && s[n - 1] != '\0')
        return mps_err_set(e, MPS_ERR_INPUT, "checkpoint field list is malformed");
    for (; s < end; s += strlen(s) + 1) {
        mps_field f = mps_field_find(p, s);
        if (f < 0 || !is_ck(p, f))
            return mps_err_set(e, MPS_ERR_INPUT,
                               "checkpoint has field '%s' that this run does not %s (is a plugin "
                               "of the checkpointed run missing from the INI?)",
                               s, f < 0 ? "register" : "checkpoint");
    }
    return MPS_OK;
}

/* Check the record of field f against the store; copy it in when copy is set. */
static mps_status load_field(mps_particles *p, mps_field f, mps_blob *b, bool copy, mps_err *e)
{
    const char *name = mps_field_name(p, f);
    char tag[MPS_TAG_MAX + 1];
    snprintf(tag, sizeof tag, "field:%s", name);
    const void *d;
    size_t n;
    if (mps_blob_find(b, tag, &d, &n) != MPS_OK)
        return mps_err_set(e, MPS_ERR_INPUT,
                           "checkpoint has no field '%s' (a plugin of this run was not in the "
                           "checkpointed run?)",
                           name);
    field_meta m;
    size_t nb = field_bytes(p, f);
    if (n < sizeof m)
        return mps_err_set(e, MPS_ERR_INPUT, "checkpoint field '%s' is malformed", name);
    memcpy(&m, d, sizeof m);
    if (m.count != mps_particles_count(p))
        return mps_err_set(e, MPS_ERR_INPUT,
                           "checkpoint field '%s' has %llu particles, this scene has %zu (did the "
                           "INI or its spacing change since the checkpoint?)",
                           name, (unsigned long long)m.count, mps_particles_count(p));
    if (m.type != (int32_t)mps_field_type_of(p, f) || m.ncomp != mps_field_ncomp(p, f) ||
        n != sizeof m + nb)
        return mps_err_set(e, MPS_ERR_INPUT,
                           "checkpoint field '%s' is %s with %d components, this run has %s "
                           "with %d (plugin version changed?)",
                           name, m.type == MPS_FIELD_INT ? "int" : "real", (int)m.ncomp,
                           mps_field_type_of(p, f) == MPS_FIELD_INT ? "int" : "real",
                           mps_field_ncomp(p, f));
    if (copy && nb)
        memcpy(field_data(p, f), (const unsigned char *)d + sizeof m, nb);
    return MPS_OK;
}

mps_status mps_particles_load(mps_particles *p, mps_blob *b, mps_err *e)
{
    MPS_TRY(check_field_list(p, b, e));
    /* Check every field before overwriting any, so a refused restart leaves
     * the store as it was. */
    for (int copy = 0; copy < 2; copy++)
        for (mps_field f = 0; f < mps_field_count(p); f++)
            if (is_ck(p, f))
                MPS_TRY(load_field(p, f, b, copy == 1, e));
    return MPS_OK;
}
