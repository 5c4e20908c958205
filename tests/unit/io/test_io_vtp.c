/* VTP snapshots and the PVD collection.
 * Facts checked: every array read back is bit-identical to what was written
 * (raw binary Float64/Int32 loses nothing, so the tolerance is zero); 2-comp
 * fields come back with 3 components and z exactly 0; the appended section is
 * laid out exactly as the header offsets say (walked independently of the
 * reader); connectivity/offsets describe one vertex per particle; the XML part
 * and the PVD are well-formed (xmllint, when installed); corrupted or foreign
 * files are refused with MPS_ERR_INPUT. */
#include <inttypes.h>
#include <math.h>

#include "io_test.h"

#define NP 37

static mps_particles *make_store(mps_field f[4])
{
    mps_err e = {0};
    mps_particles *p = NULL;
    if (mps_particles_create(&p, &e) != MPS_OK) {
        fprintf(stderr, "mps_particles_create: %s\n", e.msg);
        exit(2);
    }
    /* Awkward values: repeating fractions, signed zero, subnormal, huge. */
    for (int i = 0; i < NP; i++) {
        mps_real x[2] = {i / 3.0, -0.0 + (i % 5) * 1e-300}, v[2] = {4.9e-324 * i, -1e300 / (i + 1)};
        mps_particles_add(p, (mps_role)(i % MPS_ROLE_COUNT), i % 3, x, v, 0.01, 0.1, &e);
    }
    CHECK_ST(mps_particles_finalize(p, &e), MPS_OK, &e);
    CHECK_ST(mps_field_register(p, "pressure", MPS_FIELD_REAL, 1, MPS_FIELD_DEFAULT, &f[0], &e),
             MPS_OK, &e);
    CHECK_ST(mps_field_register(p, "stress", MPS_FIELD_REAL, 3, MPS_FIELD_DEFAULT, &f[1], &e), MPS_OK, &e);
    CHECK_ST(mps_field_register(p, "a<b&\"c\"", MPS_FIELD_INT, 2, MPS_FIELD_DEFAULT, &f[2], &e),
             MPS_OK, &e);
    f[3] = MPS_F_VEL;
    mps_real *pr = mps_field_real(p, f[0]), *s = mps_field_real(p, f[1]);
    int32_t *q = mps_field_int(p, f[2]);
    for (int i = 0; i < NP; i++) {
        pr[i] = i == 0 ? -0.0 : sin(i) * 1e5; /* -0.0: the sign bit must survive */
        for (int c = 0; c < 3; c++)
            s[3 * i + c] = nextafter(1.0, 2.0) * (i - c);
        q[2 * i] = INT32_MIN + i;
        q[2 * i + 1] = INT32_MAX - i;
    }
    return p;
}

/* Compare a read-back array with the store's data, widening 2 -> 3 comps. */
static void check_array(const char *path, mps_particles *p, const char *name, mps_field f)
{
    mps_err e = {0};
    size_t n = 0;
    int nc = 0;
    double *d = NULL;
    CHECK_ST(mps_vtp_read_array(path, name, &n, &nc, &d, &e), MPS_OK, &e);
    int ncin = mps_field_ncomp(p, f);
    CHECK(n == NP && nc == (ncin == 2 ? 3 : ncin));
    if (!d || n != NP)
        return;
    int bad = 0;
    for (size_t i = 0; i < n; i++)
        for (int c = 0; c < nc; c++) {
            double want = 0.0;
            if (c < ncin)
                want = mps_field_type_of(p, f) == MPS_FIELD_INT
                           ? (double)mps_field_int(p, f)[i * (size_t)ncin + (size_t)c]
                           : mps_field_real(p, f)[i * (size_t)ncin + (size_t)c];
            bad += memcmp(&want, &d[i * (size_t)nc + (size_t)c], sizeof want) != 0; /* bit-exact */
        }
    if (bad)
        fprintf(stderr, "array '%s': %d values differ\n", name, bad);
    CHECK(bad == 0);
    mps_free(d);
}

static void check_verts(const char *path)
{
    mps_err e = {0};
    size_t n;
    int nc;
    double *conn = NULL, *off = NULL;
    CHECK_ST(mps_vtp_read_array(path, "connectivity", &n, &nc, &conn, &e), MPS_OK, &e);
    CHECK_ST(mps_vtp_read_array(path, "offsets", &n, &nc, &off, &e), MPS_OK, &e);
    for (size_t i = 0; conn && off && i < NP; i++)
        CHECK(conn[i] == (double)i && off[i] == (double)(i + 1));
    mps_free(conn);
    mps_free(off);
}

/* Walk the appended section block by block (UInt64 size, then data) and check
 * that it holds exactly the header's offsets and ends with the closing tags. */
static void check_layout(const char *path, int narrays)
{
    void *buf;
    size_t len;
    mps_err e = {0};
    if (mps_read_file(path, &buf, &len, &e) != MPS_OK) {
        CHECK(0);
        return;
    }
    const char *s = buf, *app = strstr(s, "<AppendedData encoding=\"raw\">");
    const char *u = app ? strchr(app, '_') : NULL;
    CHECK(u != NULL);
    if (!u) {
        mps_free(buf);
        return;
    }
    const unsigned char *bin = (const unsigned char *)u + 1;
    size_t at = 0, blocks = 0, binlen = len - (size_t)(bin - (const unsigned char *)buf);
    const char *tail = "\n  </AppendedData>\n</VTKFile>\n";
    while (at + 8 <= binlen - strlen(tail)) {
        char want[64];
        snprintf(want, sizeof want, "offset=\"%zu\"", at);
        CHECK(strstr(s, want) && strstr(s, want) < app); /* the header names this offset */
        uint64_t nb = 0;
        for (int k = 7; k >= 0; k--)
            nb = nb << 8 | bin[at + (size_t)k]; /* little endian */
        at += 8 + nb;
        blocks++;
    }
    CHECK(blocks == (size_t)narrays);
    CHECK(at == binlen - strlen(tail) && memcmp(bin + at, tail, strlen(tail)) == 0);
    mps_free(buf);
}

/* xmllint on the XML part (raw appended bytes are not XML by design). */
static void check_xml(const char *dir, const char *path, bool cut_binary)
{
    if (system("command -v xmllint >/dev/null 2>&1") != 0) {
        printf("SKIP well-formedness of %s: xmllint not installed (apt install libxml2-utils)\n", path);
        return;
    }
    void *buf;
    size_t len;
    mps_err e = {0};
    CHECK_ST(mps_read_file(path, &buf, &len, &e), MPS_OK, &e);
    if (e.status)
        return;
    char xml[4200], cmd[8600];
    snprintf(xml, sizeof xml, "%s/header.xml", dir);
    char *u = cut_binary ? strstr(buf, "encoding=\"raw\">") : NULL;
    FILE *f = fopen(xml, "w");
    if (u)
        fprintf(f, "%.*s</AppendedData></VTKFile>\n", (int)(u + strlen("encoding=\"raw\">") - (char *)buf),
                (char *)buf);
    else
        fwrite(buf, 1, len, f);
    fclose(f);
    mps_free(buf);
    snprintf(cmd, sizeof cmd, "xmllint --noout '%s'", xml);
    CHECK(system(cmd) == 0);
}

static void test_roundtrip(const char *dir)
{
    mps_field f[4];
    mps_particles *p = make_store(f);
    char path[4200];
    snprintf(path, sizeof path, "%s/snap_000001.vtp", dir);
    mps_err e = {0};
    const double t = 0.1 + 0.2; /* not a short decimal: TimeValue must keep all digits */
    CHECK_ST(mps_vtp_write(path, p, f, 4, t, &e), MPS_OK, &e);
    check_array(path, p, "pressure", f[0]);
    check_array(path, p, "stress", f[1]);
    check_array(path, p, "a<b&\"c\"", f[2]);
    check_array(path, p, "vel", f[3]);
    check_array(path, p, "Points", MPS_F_POS);
    check_verts(path);
    double tr = -1;
    CHECK_ST(mps_vtp_read_time(path, &tr, &e), MPS_OK, &e);
    CHECK(tr == t);
    check_layout(path, 4 + 3);
    check_xml(dir, path, true);
    CHECK(io_count_entries(dir, ".tmp.") == 0);
    mps_particles_destroy(&p);
}

static void test_refusals(const char *dir)
{
    mps_field f[4];
    mps_particles *p = make_store(f);
    char path[4200], bad[4300];
    mps_err e = {0};
    snprintf(path, sizeof path, "%s/r.vtp", dir);
    CHECK_ST(mps_vtp_write(path, p, f, 4, 1.0, &e), MPS_OK, &e);
    size_t n;
    int nc;
    double *d = NULL;
    CHECK_ST(mps_vtp_read_array(path, "nosuch", &n, &nc, &d, &e), MPS_ERR_INPUT, &e);
    CHECK_MSG(&e, "nosuch");
    /* Truncate: the last array (offsets) no longer fits. */
    void *buf;
    size_t len;
    mps_read_file(path, &buf, &len, &e);
    snprintf(bad, sizeof bad, "%s/cut.vtp", dir);
    mps_write_file_atomic(bad, buf, len - 60, &e);
    mps_err_clear(&e);
    CHECK_ST(mps_vtp_read_array(bad, "offsets", &n, &nc, &d, &e), MPS_ERR_INPUT, &e);
    CHECK_MSG(&e, "truncated");
    mps_free(buf);
    mps_write_file_atomic(bad, "hello", 5, &e);
    mps_err_clear(&e);
    CHECK_ST(mps_vtp_read_array(bad, "vel", &n, &nc, &d, &e), MPS_ERR_INPUT, &e);
    CHECK_MSG(&e, "not a VTK PolyData");
    /* An invalid handle is a caller bug, and nothing is written. */
    mps_field wrong[1] = {999};
    mps_err_clear(&e);
    snprintf(bad, sizeof bad, "%s/never.vtp", dir);
    CHECK_ST(mps_vtp_write(bad, p, wrong, 1, 0.0, &e), MPS_ERR_INTERNAL, &e);
    CHECK(io_count_entries(dir, "never") == 0);
    mps_particles_destroy(&p);
}

static void test_pvd(const char *dir)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/run.pvd", dir);
    const double times[3] = {0.0, 0.05, 1.0 / 3.0};
    const char *files[3] = {"snap_0.vtp", "snap_1.vtp", "a&b/snap_2.vtp"};
    mps_err e = {0};
    CHECK_ST(mps_pvd_write(path, times, files, 3, &e), MPS_OK, &e);
    void *buf;
    size_t len;
    CHECK_ST(mps_read_file(path, &buf, &len, &e), MPS_OK, &e);
    if (!e.status) {
        const char *s = buf;
        CHECK(strstr(s, "<VTKFile type=\"Collection\""));
        CHECK(strstr(s, "timestep=\"0.050000000000000003\"") || strstr(s, "timestep=\"0.05\""));
        CHECK(strstr(s, "file=\"a&amp;b/snap_2.vtp\""));
        /* Every timestep reads back as the double given. */
        const char *t = s;
        for (int k = 0; k < 3; k++) {
            t = strstr(t, "timestep=\"");
            CHECK(t && strtod(t + 10, NULL) == times[k]);
            if (!t)
                break;
            t += 10;
        }
        mps_free(buf);
    }
    check_xml(dir, path, false);
}

int main(void)
{
    char *dir = io_tmpdir("io_vtp");
    test_roundtrip(dir);
    test_refusals(dir);
    test_pvd(dir);
    return io_finish("test_io_vtp", dir);
}
