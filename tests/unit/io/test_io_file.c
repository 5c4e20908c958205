/* Atomic file writing, mkdir -p, whole-file reading, CRC-32.
 * Facts checked: a written file has exactly the bytes given; no PATH.tmp.* is
 * left behind after success or failure; a write into a missing or read-only
 * folder fails with MPS_ERR_IO naming the file; CRC-32 matches the published
 * check value of the IEEE polynomial. */
#include <sys/stat.h>
#include <unistd.h>

#include "io_test.h"

static void test_mkdir_p(const char *dir)
{
    char path[4200], file[4300];
    mps_err e = {0};
    snprintf(path, sizeof path, "%s/a/b//c/", dir);
    CHECK_ST(mps_mkdir_p(path, &e), MPS_OK, &e);
    struct stat st;
    snprintf(path, sizeof path, "%s/a/b/c", dir);
    CHECK(stat(path, &st) == 0 && S_ISDIR(st.st_mode));
    CHECK_ST(mps_mkdir_p(path, &e), MPS_OK, &e); /* existing folder: fine */
    /* A path through a regular file cannot be created. */
    snprintf(file, sizeof file, "%s/plain", dir);
    CHECK_ST(mps_write_file_atomic(file, "x", 1, &e), MPS_OK, &e);
    snprintf(path, sizeof path, "%s/plain/sub", dir);
    mps_err_clear(&e);
    CHECK_ST(mps_mkdir_p(path, &e), MPS_ERR_IO, &e);
    CHECK_MSG(&e, "plain");
}

static void test_write_read(const char *dir)
{
    char path[4200];
    mps_err e = {0};
    snprintf(path, sizeof path, "%s/data.bin", dir);
    unsigned char bytes[300];
    for (int k = 0; k < 300; k++)
        bytes[k] = (unsigned char)(k * 7 + 3); /* includes 0 bytes and 0xff */
    CHECK_ST(mps_write_file_atomic(path, bytes, sizeof bytes, &e), MPS_OK, &e);
    void *back = NULL;
    size_t n = 0;
    CHECK_ST(mps_read_file(path, &back, &n, &e), MPS_OK, &e);
    CHECK(n == sizeof bytes && back && memcmp(back, bytes, n) == 0);
    mps_free(back);
    /* Overwrite: the new content replaces the old one completely. */
    CHECK_ST(mps_write_file_atomic(path, "ok", 2, &e), MPS_OK, &e);
    CHECK_ST(mps_read_file(path, &back, &n, &e), MPS_OK, &e);
    CHECK(n == 2 && back && memcmp(back, "ok", 2) == 0);
    mps_free(back);
    CHECK(io_count_entries(dir, ".tmp.") == 0);
    snprintf(path, sizeof path, "%s/missing.bin", dir);
    CHECK_ST(mps_read_file(path, &back, &n, &e), MPS_ERR_INPUT, &e);
    CHECK_MSG(&e, "missing.bin");
}

static void test_missing_folder(const char *dir)
{
    char path[4200];
    mps_err e = {0};
    snprintf(path, sizeof path, "%s/no/such/folder/out.vtp", dir);
    CHECK_ST(mps_write_file_atomic(path, "x", 1, &e), MPS_ERR_IO, &e);
    CHECK_MSG(&e, "out.vtp");
    CHECK(io_count_entries(dir, ".tmp.") == 0);
}

/* The temporary is written but the final rename fails (the target is a
 * non-empty folder): the temporary must be removed and the target untouched. */
static void test_rename_failure(const char *dir)
{
    char target[4200], inner[4300];
    mps_err e = {0};
    snprintf(target, sizeof target, "%s/target", dir);
    CHECK_ST(mps_mkdir_p(target, &e), MPS_OK, &e);
    snprintf(inner, sizeof inner, "%s/keep", target);
    CHECK_ST(mps_write_file_atomic(inner, "k", 1, &e), MPS_OK, &e);
    CHECK_ST(mps_write_file_atomic(target, "data", 4, &e), MPS_ERR_IO, &e);
    CHECK_MSG(&e, "target");
    CHECK(io_count_entries(dir, ".tmp.") == 0);
    CHECK(io_count_entries(target, "keep") == 1);
}

static void test_readonly_folder(const char *dir)
{
    /* root ignores permission bits, so this case can only be observed as a
     * normal user; say so instead of passing silently. */
    if (geteuid() == 0) {
        printf("SKIP read-only folder case: running as root (permissions not enforced)\n");
        return;
    }
    char ro[4200], path[4300];
    mps_err e = {0};
    snprintf(ro, sizeof ro, "%s/ro", dir);
    CHECK_ST(mps_mkdir_p(ro, &e), MPS_OK, &e);
    CHECK(chmod(ro, 0555) == 0);
    snprintf(path, sizeof path, "%s/out.json", ro);
    CHECK_ST(mps_write_file_atomic(path, "{}", 2, &e), MPS_ERR_IO, &e);
    CHECK_MSG(&e, "out.json");
    CHECK(io_count_entries(ro, ".tmp.") == 0);
    chmod(ro, 0755);
}

static void test_abort(const char *dir)
{
    char path[4200];
    mps_err e = {0};
    snprintf(path, sizeof path, "%s/aborted.txt", dir);
    mps_afile a;
    CHECK_ST(mps_afile_open(&a, path, &e), MPS_OK, &e);
    if (a.f)
        fputs("half", a.f);
    CHECK(io_count_entries(dir, "aborted.txt.tmp.") == 1); /* the temporary exists while writing */
    mps_afile_abort(&a);
    CHECK(io_count_entries(dir, "aborted") == 0);
    CHECK(a.f == NULL && a.tmp == NULL);
}

static void test_crc(void)
{
    /* Check value of CRC-32/ISO-HDLC from the CRC catalogue (Williams/Cook). */
    CHECK(mps_crc32("123456789", 9) == 0xCBF43926u);
    CHECK(mps_crc32("", 0) == 0u);
    /* Any single bit flip changes the checksum (CRC detects all 1-bit errors). */
    unsigned char buf[64] = {0};
    uint32_t c0 = mps_crc32(buf, sizeof buf);
    int same = 0;
    for (int bit = 0; bit < 64 * 8; bit++) {
        buf[bit / 8] ^= (unsigned char)(1u << (bit % 8));
        same += mps_crc32(buf, sizeof buf) == c0;
        buf[bit / 8] ^= (unsigned char)(1u << (bit % 8));
    }
    CHECK(same == 0);
}

int main(void)
{
    char *dir = io_tmpdir("io_file");
    test_mkdir_p(dir);
    test_write_read(dir);
    test_missing_folder(dir);
    test_rename_failure(dir);
    test_readonly_folder(dir);
    test_abort(dir);
    test_crc();
    return io_finish("test_io_file", dir);
}
