/* Checkpoint blobs, checkpoint files and particle save/load.
 * Facts checked: records come back bit-identical by tag in any order; a
 * missing tag or a size mismatch is MPS_ERR_INPUT naming the tag; a duplicate
 * tag is refused; a checkpoint file with one flipped byte, a cut tail, a
 * foreign header or another format version is refused with MPS_ERR_INPUT and a
 * message saying which; particle fields flagged CHECKPOINT are restored
 * bit-identically, unflagged ones are not saved, and a store that differs in
 * count, fields, type or components is refused without being modified. */
#include "io_test.h"

static void test_records(void)
{
    mps_blob *b = mps_blob_new();
    const double x[3] = {1.0 / 3.0, -0.0, 1e-310};
    const int32_t k = -7;
    CHECK(mps_blob_put(b, "x", x, sizeof x) == MPS_OK);
    CHECK(mps_blob_put(b, "plugin:effect.template", &k, sizeof k) == MPS_OK);
    CHECK(mps_blob_put(b, "empty", NULL, 0) == MPS_OK);
    CHECK(mps_blob_put(b, "x", x, sizeof x) == MPS_ERR_INTERNAL); /* duplicate */
    CHECK(strstr(mps_blob_error(b), "'x'"));
    CHECK(mps_blob_put(b, "", x, 1) != MPS_OK);
    /* Read through a copy, as a restart does, in a different order. */
    size_t n;
    const void *d = mps_blob_data(b, &n);
    mps_blob *r = mps_blob_from(d, n);
    CHECK(r != NULL);
    if (!r) {
        mps_blob_free(&b);
        return;
    }
    int32_t k2 = 0;
    double x2[3] = {0};
    CHECK(mps_blob_get(r, "plugin:effect.template", &k2, sizeof k2) == MPS_OK && k2 == k);
    CHECK(mps_blob_get(r, "x", x2, sizeof x2) == MPS_OK && memcmp(x, x2, sizeof x) == 0);
    CHECK(mps_blob_get(r, "empty", NULL, 0) == MPS_OK);
    CHECK(mps_blob_has(r, "x") && !mps_blob_has(r, "y"));
    CHECK(mps_blob_get(r, "y", x2, sizeof x2) == MPS_ERR_INPUT);
    CHECK(strstr(mps_blob_error(r), "'y'"));
    CHECK(mps_blob_get(r, "x", x2, sizeof x2 - 8) == MPS_ERR_INPUT); /* size mismatch */
    CHECK(strstr(mps_blob_error(r), "'x'") && strstr(mps_blob_error(r), "24 bytes"));
    const void *p;
    size_t pn;
    CHECK(mps_blob_find(r, "x", &p, &pn) == MPS_OK && pn == sizeof x);
    /* A stream cut inside a record is not a blob. */
    CHECK(mps_blob_from(d, n - 1) == NULL);
    mps_blob_free(&r);
    mps_blob_free(&b);
    CHECK(b == NULL && r == NULL);
}

static mps_blob *sample_blob(void)
{
    mps_blob *b = mps_blob_new();
    double v[100];
    for (int k = 0; k < 100; k++)
        v[k] = k * 0.01;
    mps_blob_put(b, "time", &v[3], sizeof v[3]);
    mps_blob_put(b, "data", v, sizeof v);
    return b;
}

/* Write a checkpoint, alter its bytes with fn, expect refusal naming why. */
static void expect_refusal(const char *dir, const char *name, void (*alter)(unsigned char *, size_t *),
                           const char *fragment)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/%s.ck", dir, name);
    mps_blob *b = sample_blob();
    mps_err e = {0};
    CHECK_ST(mps_checkpoint_write(path, b, &e), MPS_OK, &e);
    mps_blob_free(&b);
    void *buf;
    size_t n;
    CHECK_ST(mps_read_file(path, &buf, &n, &e), MPS_OK, &e);
    alter(buf, &n);
    mps_write_file_atomic(path, buf, n, &e);
    mps_free(buf);
    mps_blob *r = (mps_blob *)1;
    CHECK_ST(mps_checkpoint_read(path, &r, &e), MPS_ERR_INPUT, &e);
    CHECK(r == NULL);
    CHECK_MSG(&e, fragment);
    CHECK_MSG(&e, name);
}

static void flip_payload_byte(unsigned char *d, size_t *n) { d[*n - 100] ^= 0x10; }
static void cut_tail(unsigned char *d, size_t *n) { (void)d; *n -= 8; }
static void bad_magic(unsigned char *d, size_t *n) { (void)n; d[0] = 'X'; }
static void new_version(unsigned char *d, size_t *n) { (void)n; d[8] = 99; }

static void test_checkpoint_file(const char *dir)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/good.ck", dir);
    mps_blob *b = sample_blob();
    mps_err e = {0};
    CHECK_ST(mps_checkpoint_write(path, b, &e), MPS_OK, &e);
    mps_blob *r = NULL;
    CHECK_ST(mps_checkpoint_read(path, &r, &e), MPS_OK, &e);
    double t = 0, v[100];
    CHECK(r && mps_blob_get(r, "time", &t, sizeof t) == MPS_OK && t == 3 * 0.01);
    CHECK(r && mps_blob_get(r, "data", v, sizeof v) == MPS_OK && v[99] == 99 * 0.01);
    mps_blob_free(&r);
    mps_blob_free(&b);
    expect_refusal(dir, "flipped", flip_payload_byte, "corrupted");
    expect_refusal(dir, "cut", cut_tail, "truncated");
    expect_refusal(dir, "foreign", bad_magic, "not an mpsfsi checkpoint");
    expect_refusal(dir, "future", new_version, "version 99");
    snprintf(path, sizeof path, "%s/none.ck", dir);
    mps_err_clear(&e);
    CHECK_ST(mps_checkpoint_read(path, &r, &e), MPS_ERR_INPUT, &e);
    CHECK_MSG(&e, "none.ck");
    CHECK(io_count_entries(dir, ".tmp.") == 0);
}

/* A store of n particles with an extra checkpointed field and an output-only one. */
static mps_particles *store(size_t n, double seed, const char *extra, int ncomp)
{
    mps_err e = {0};
    mps_particles *p = NULL;
    mps_particles_create(&p, &e);
    for (size_t i = 0; i < n; i++) {
        mps_real x[2] = {seed + (double)i, seed - (double)i}, v[2] = {seed * (double)i, 1.0 / 3.0};
        mps_particles_add(p, (mps_role)(i % 4), (int)(i % 2), x, v, 0.01, seed, &e);
    }
    mps_particles_finalize(p, &e);
    mps_field f;
    mps_field_register(p, extra, MPS_FIELD_REAL, ncomp, MPS_FIELD_CHECKPOINT, &f, &e);
    for (size_t i = 0; i < n * (size_t)ncomp; i++)
        mps_field_real(p, f)[i] = seed / (double)(i + 1);
    mps_field_register(p, "view_only", MPS_FIELD_REAL, 1, MPS_FIELD_OUTPUT, &f, &e);
    for (size_t i = 0; i < n; i++)
        mps_field_real(p, f)[i] = seed;
    CHECK_ST(e.status, MPS_OK, &e);
    return p;
}

static bool same_field(mps_particles *a, mps_particles *b, const char *name)
{
    mps_field fa = mps_field_find(a, name), fb = mps_field_find(b, name);
    size_t el = mps_field_type_of(a, fa) == MPS_FIELD_INT ? 4 : 8;
    size_t bytes = mps_particles_count(a) * (size_t)mps_field_ncomp(a, fa) * el;
    const void *da = el == 4 ? (void *)mps_field_int(a, fa) : (void *)mps_field_real(a, fa);
    const void *db = el == 4 ? (void *)mps_field_int(b, fb) : (void *)mps_field_real(b, fb);
    return fa >= 0 && fb >= 0 && memcmp(da, db, bytes) == 0;
}

static void test_particles(void)
{
    mps_err e = {0};
    mps_particles *a = store(50, 2.5, "strain", 3), *b = store(50, 7.0, "strain", 3);
    mps_blob *blob = mps_blob_new();
    CHECK_ST(mps_particles_save(a, blob, &e), MPS_OK, &e);
    CHECK(mps_blob_has(blob, "field:pos") && mps_blob_has(blob, "field:strain"));
    CHECK(!mps_blob_has(blob, "field:view_only")); /* OUTPUT only: not checkpointed */
    CHECK_ST(mps_particles_load(b, blob, &e), MPS_OK, &e);
    const char *names[] = {"pos", "vel", "acc", "diam", "mass", "role", "body", "id", "strain"};
    for (size_t k = 0; k < sizeof names / sizeof names[0]; k++)
        CHECK(same_field(a, b, names[k]));
    CHECK(!same_field(a, b, "view_only"));
    mps_particles_destroy(&b);

    /* Refusals, each leaving the store untouched. */
    struct { size_t n; const char *extra; int ncomp; const char *frag; } bad[] = {
        {49, "strain", 3, "has 50 particles, this scene has 49"},
        {50, "strain", 2, "'strain' is real with 3 components, this run has real with 2"},
        {50, "other", 1, "'strain' that this run does not register"},
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        mps_particles *c = store(bad[k].n, 9.0, bad[k].extra, bad[k].ncomp);
        mps_particles *ref = store(bad[k].n, 9.0, bad[k].extra, bad[k].ncomp);
        mps_err_clear(&e);
        CHECK_ST(mps_particles_load(c, blob, &e), MPS_ERR_INPUT, &e);
        CHECK_MSG(&e, bad[k].frag);
        CHECK(same_field(c, ref, "pos") && same_field(c, ref, bad[k].extra));
        mps_particles_destroy(&c);
        mps_particles_destroy(&ref);
    }
    /* This run checkpoints a field the checkpoint lacks. */
    mps_particles *d = store(50, 1.0, "strain", 3);
    mps_field f;
    mps_field_register(d, "plastic", MPS_FIELD_INT, 1, MPS_FIELD_CHECKPOINT, &f, &e);
    mps_err_clear(&e);
    CHECK_ST(mps_particles_load(d, blob, &e), MPS_ERR_INPUT, &e);
    CHECK_MSG(&e, "no field 'plastic'");
    mps_particles_destroy(&d);
    mps_particles_destroy(&a);
    mps_blob_free(&blob);
}

int main(void)
{
    char *dir = io_tmpdir("io_blob");
    test_records();
    test_checkpoint_file(dir);
    test_particles();
    return io_finish("test_io_blob", dir);
}
