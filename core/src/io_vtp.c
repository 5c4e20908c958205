/* VTK XML PolyData snapshots (.vtp), their reader, and the .pvd collection.
 *
 * Layout (VTK XML file format, "appended raw" encoding): an XML header that
 * describes every array by type, components and byte offset into the
 * <AppendedData> section, then '_' followed by the raw arrays, each preceded
 * by its byte count as a UInt64. Raw binary keeps snapshots small and exact
 * (a Float64 written is the double read back, bit for bit). */
#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io.h"

/* ---- little-endian binary output ------------------------------------------ */

static bool host_is_little_endian(void)
{
    const uint16_t one = 1;
    unsigned char b;
    memcpy(&b, &one, 1);
    return b == 1;
}

/* Write count elements of elsize bytes in little-endian order (byte_order
 * attribute), swapping through a small buffer on big-endian hosts. */
static bool put_le(FILE *f, const void *data, size_t elsize, size_t count)
{
    if (host_is_little_endian() || elsize == 1)
        return fwrite(data, elsize, count, f) == count;
    unsigned char buf[4096];
    const unsigned char *src = data;
    size_t per = sizeof buf / elsize;
    for (size_t done = 0; done < count;) {
        size_t m = count - done < per ? count - done : per;
        for (size_t k = 0; k < m; k++)
            for (size_t b = 0; b < elsize; b++)
                buf[k * elsize + b] = src[(done + k) * elsize + elsize - 1 - b];
        if (fwrite(buf, elsize, m, f) != m)
            return false;
        done += m;
    }
    return true;
}

static bool put_u64(FILE *f, uint64_t v) { return put_le(f, &v, sizeof v, 1); }

/* ---- the arrays of one snapshot ------------------------------------------ */

typedef enum arr_kind { ARR_FIELD, ARR_POINTS, ARR_CONN, ARR_OFFSETS } arr_kind;

typedef struct vtp_array {
    arr_kind kind;
    mps_field field;
    const char *name;
    bool is_int;  /* Int32 field (else Float64) */
    int ncomp_in; /* components in the store */
    int ncomp;    /* components written (2 -> 3, z = 0) */
    uint64_t nbytes;
} vtp_array;

static size_t elsize_of(const vtp_array *a)
{
    if (a->kind == ARR_CONN || a->kind == ARR_OFFSETS)
        return sizeof(int64_t);
    return a->is_int ? sizeof(int32_t) : sizeof(double);
}

static const char *vtk_type(const vtp_array *a)
{
    if (a->kind == ARR_CONN || a->kind == ARR_OFFSETS)
        return "Int64";
    return a->is_int ? "Int32" : "Float64";
}

/* 2-component vectors become 3-component with z = 0, so ParaView treats them
 * as vectors (glyphs, stream tracers); other counts are written as they are. */
static int written_ncomp(int ncomp) { return ncomp == 2 ? 3 : ncomp; }

static void xml_escape(FILE *f, const char *s)
{
    for (; *s; s++) {
        switch (*s) {
        case '&': fputs("&amp;", f); break;
        case '<': fputs("&lt;", f); break;
        case '>': fputs("&gt;", f); break;
        case '"': fputs("&quot;", f); break;
        case '\'': fputs("&apos;", f); break;
        default: fputc(*s, f);
        }
    }
}

static mps_status plan_arrays(mps_particles *p, const mps_field *fields, int nfields,
                              vtp_array *arr, mps_err *e)
{
    uint64_t n = mps_particles_count(p);
    for (int k = 0; k < nfields; k++) {
        mps_field f = fields[k];
        if (f < 0 || f >= mps_field_count(p))
            return mps_err_set(e, MPS_ERR_INTERNAL, "mps_vtp_write: invalid field handle %d", f);
        vtp_array *a = &arr[k];
        a->kind = ARR_FIELD;
        a->field = f;
        a->name = mps_field_name(p, f);
        a->is_int = mps_field_type_of(p, f) == MPS_FIELD_INT;
        a->ncomp_in = mps_field_ncomp(p, f);
        a->ncomp = written_ncomp(a->ncomp_in);
        a->nbytes = n * (uint64_t)a->ncomp * elsize_of(a);
    }
    arr[nfields] = (vtp_array){ARR_POINTS, MPS_F_POS, "Points", false, 2, 3, n * 3 * sizeof(double)};
    arr[nfields + 1] = (vtp_array){ARR_CONN, -1, "connectivity", false, 1, 1, n * sizeof(int64_t)};
    arr[nfields + 2] = (vtp_array){ARR_OFFSETS, -1, "offsets", false, 1, 1, n * sizeof(int64_t)};
    return MPS_OK;
}

static void header_array(FILE *f, const vtp_array *a, uint64_t offset, const char *indent)
{
    fprintf(f, "%s<DataArray type=\"%s\" Name=\"", indent, vtk_type(a));
    xml_escape(f, a->name);
    fprintf(f, "\" NumberOfComponents=\"%d\" format=\"appended\" offset=\"%" PRIu64 "\"/>\n",
            a->ncomp, offset);
}

static void write_header(FILE *f, const vtp_array *arr, int nfields, size_t n, double time)
{
    fputs("<?xml version=\"1.0\"?>\n"
          "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
          "header_type=\"UInt64\">\n  <PolyData>\n",
          f);
    /* TimeValue as ASCII %.17g: exact, and readable without the binary part. */
    fprintf(f,
            "    <FieldData>\n      <DataArray type=\"Float64\" Name=\"TimeValue\" "
            "NumberOfTuples=\"1\" format=\"ascii\">%.17g</DataArray>\n    </FieldData>\n",
            time);
    fprintf(f,
            "    <Piece NumberOfPoints=\"%zu\" NumberOfVerts=\"%zu\" NumberOfLines=\"0\" "
            "NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n",
            n, n);
    uint64_t o = 0; /* offset of each array: the sizes of all before it, headers included */
    fputs("      <PointData>\n", f);
    for (int k = 0; k < nfields; k++) {
        header_array(f, &arr[k], o, "        ");
        o += sizeof(uint64_t) + arr[k].nbytes;
    }
    fputs("      </PointData>\n      <Points>\n", f);
    header_array(f, &arr[nfields], o, "        ");
    o += sizeof(uint64_t) + arr[nfields].nbytes;
    fputs("      </Points>\n      <Verts>\n", f);
    for (int k = nfields + 1; k < nfields + 3; k++) {
        header_array(f, &arr[k], o, "        ");
        o += sizeof(uint64_t) + arr[k].nbytes;
    }
    fputs("      </Verts>\n    </Piece>\n  </PolyData>\n  <AppendedData encoding=\"raw\">\n   _", f);
}

/* A 2-component array of n elements of es bytes, written as 3 components
 * with a zero third one (all-zero bytes are 0.0 and 0 alike). */
static bool put_widened(FILE *f, const void *data, size_t es, size_t n)
{
    unsigned char buf[3 * 256 * sizeof(double)];
    const unsigned char *src = data;
    for (size_t i = 0; i < n;) {
        size_t m = 0;
        memset(buf, 0, sizeof buf);
        for (; m < 256 && i < n; m++, i++)
            memcpy(buf + 3 * m * es, src + 2 * i * es, 2 * es);
        if (!put_le(f, buf, es, 3 * m))
            return false;
    }
    return true;
}

/* Vertex cells: connectivity 0..n-1 and offsets 1..n (one point per cell). */
static bool put_verts(FILE *f, size_t n, int64_t first)
{
    int64_t buf[512];
    for (size_t i = 0; i < n;) {
        size_t m = 0;
        for (; m < 512 && i < n; m++, i++)
            buf[m] = (int64_t)i + first;
        if (!put_le(f, buf, sizeof buf[0], m))
            return false;
    }
    return true;
}

static bool write_array(FILE *f, mps_particles *p, const vtp_array *a)
{
    size_t n = mps_particles_count(p);
    if (!put_u64(f, a->nbytes))
        return false;
    if (a->kind == ARR_CONN || a->kind == ARR_OFFSETS)
        return put_verts(f, n, a->kind == ARR_CONN ? 0 : 1);
    const void *d = a->is_int ? (const void *)mps_field_int(p, a->field)
                              : (const void *)mps_field_real(p, a->field);
    size_t es = elsize_of(a);
    if (a->ncomp == a->ncomp_in)
        return put_le(f, d, es, n * (size_t)a->ncomp);
    return put_widened(f, d, es, n);
}

mps_status mps_vtp_write(const char *path, mps_particles *p, const mps_field *fields, int nfields,
                         double time, mps_err *e)
{
    if (nfields < 0 || (nfields > 0 && !fields))
        return mps_err_set(e, MPS_ERR_INTERNAL, "mps_vtp_write: bad field list");
    vtp_array *arr = mps_alloc(sizeof *arr * (size_t)(nfields + 3));
    if (!arr)
        return mps_err_set(e, MPS_ERR_INTERNAL, "out of memory writing '%s'", path);
    mps_status st = plan_arrays(p, fields, nfields, arr, e);
    mps_afile af = {0};
    if (st == MPS_OK)
        st = mps_afile_open(&af, path, e);
    if (st == MPS_OK) {
        write_header(af.f, arr, nfields, mps_particles_count(p), time);
        bool ok = true;
        for (int k = 0; k < nfields + 3 && ok; k++)
            ok = write_array(af.f, p, &arr[k]);
        fputs("\n  </AppendedData>\n</VTKFile>\n", af.f);
        if (!ok) {
            int err = errno;
            mps_afile_abort(&af);
            st = mps_err_set(e, MPS_ERR_IO, "cannot write '%s': %s", path, strerror(err));
        } else {
            st = mps_afile_commit(&af, e); /* also catches a failed fputs */
        }
    }
    mps_free(arr);
    return st;
}

/* ---- reader (our own files only) ---------------------------------------- */

/* Value of attribute NAME="..." in the tag text [tag, end); false if absent. */
static bool tag_attr(const char *tag, const char *end, const char *name, char *out, size_t outlen)
{
    size_t nl = strlen(name);
    for (const char *s = tag + 1; s + nl + 2 < end; s++) {
        if (s[-1] != ' ' || strncmp(s, name, nl) != 0 || s[nl] != '=' || s[nl + 1] != '"')
            continue;
        const char *v = s + nl + 2, *q = memchr(v, '"', (size_t)(end - v));
        if (!q || (size_t)(q - v) >= outlen)
            return false;
        memcpy(out, v, (size_t)(q - v));
        out[q - v] = '\0';
        return true;
    }
    return false;
}

/* The XML text "&amp;" etc. of a Name attribute back to characters. */
static void xml_unescape(char *s)
{
    static const char *const ent[][2] = {
        {"&amp;", "&"}, {"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""}, {"&apos;", "'"}};
    char *w = s;
    for (const char *r = s; *r;) {
        size_t k = 0;
        for (; k < 5; k++)
            if (strncmp(r, ent[k][0], strlen(ent[k][0])) == 0)
                break;
        if (k < 5) {
            *w++ = ent[k][1][0];
            r += strlen(ent[k][0]);
        } else {
            *w++ = *r++;
        }
    }
    *w = '\0';
}

typedef struct vtp_file {
    const char *path;
    char *buf;
    size_t len;
    const char *xml_end;     /* start of "<AppendedData" */
    const unsigned char *bin; /* byte after '_' */
    size_t binlen;
} vtp_file;

static mps_status vtp_open(vtp_file *v, const char *path, mps_err *e)
{
    void *data;
    v->path = path;
    MPS_TRY(mps_read_file(path, &data, &v->len, e));
    v->buf = data;
    if (strncmp(v->buf, "<?xml", 5) != 0 || !strstr(v->buf, "<VTKFile type=\"PolyData\""))
        return mps_err_set(e, MPS_ERR_INPUT, "'%s' is not a VTK PolyData (.vtp) file", path);
    v->xml_end = strstr(v->buf, "<AppendedData");
    const char *u = v->xml_end ? strchr(v->xml_end, '_') : NULL;
    if (!u || !strstr(v->buf, "header_type=\"UInt64\"") ||
        !strstr(v->buf, "byte_order=\"LittleEndian\""))
        return mps_err_set(e, MPS_ERR_INPUT,
                           "'%s': no raw appended data with UInt64 little-endian headers "
                           "(only files written by mpsfsi can be read)",
                           path);
    v->bin = (const unsigned char *)u + 1;
    v->binlen = v->len - (size_t)(v->bin - (const unsigned char *)v->buf);
    return MPS_OK;
}

static uint64_t get_le(const unsigned char *b, size_t n)
{
    uint64_t v = 0;
    for (size_t k = n; k-- > 0;)
        v = (v << 8) | b[k];
    return v;
}

static double decode(const unsigned char *b, const char *type)
{
    if (strcmp(type, "Float64") == 0) {
        uint64_t u = get_le(b, 8);
        double d;
        memcpy(&d, &u, sizeof d);
        return d;
    }
    if (strcmp(type, "Int32") == 0)
        return (double)(int32_t)(uint32_t)get_le(b, 4);
    return (double)(int64_t)get_le(b, 8);
}

static size_t type_size(const char *type)
{
    if (strcmp(type, "Float64") == 0 || strcmp(type, "Int64") == 0)
        return 8;
    return strcmp(type, "Int32") == 0 ? 4 : 0;
}

/* Find the DataArray tag named name; copies type, ncomp, offset. */
static bool find_array(const vtp_file *v, const char *name, char *type, int *ncomp, uint64_t *off)
{
    for (const char *t = strstr(v->buf, "<DataArray"); t && t < v->xml_end;
         t = strstr(t + 1, "<DataArray")) {
        const char *end = strchr(t, '>');
        char nm[256], nc[32] = "1", of[32];
        if (!end || !tag_attr(t, end, "Name", nm, sizeof nm))
            continue;
        xml_unescape(nm);
        if (strcmp(nm, name) != 0 || !tag_attr(t, end, "type", type, 16) ||
            !tag_attr(t, end, "offset", of, sizeof of))
            continue;
        tag_attr(t, end, "NumberOfComponents", nc, sizeof nc);
        *ncomp = atoi(nc);
        *off = strtoull(of, NULL, 10);
        return true;
    }
    return false;
}

static mps_status decode_array(const vtp_file *v, const char *name, uint64_t npts, double **data,
                               int *ncomp, mps_err *e)
{
    char type[16];
    uint64_t off;
    if (!find_array(v, name, type, ncomp, &off))
        return mps_err_set(e, MPS_ERR_INPUT, "'%s' has no array named '%s'", v->path, name);
    size_t es = type_size(type);
    uint64_t want = npts * (uint64_t)(*ncomp) * es;
    if (es == 0 || *ncomp < 1)
        return mps_err_set(e, MPS_ERR_INPUT, "'%s': array '%s' has unsupported type '%s'", v->path,
                           name, type);
    if (off > v->binlen || v->binlen - off < 8 || get_le(v->bin + off, 8) != want ||
        v->binlen - off - 8 < want)
        return mps_err_set(e, MPS_ERR_INPUT,
                           "'%s': array '%s' is truncated or its size does not match "
                           "%" PRIu64 " points x %d components (corrupted file?)",
                           v->path, name, npts, *ncomp);
    size_t cnt = (size_t)(npts * (uint64_t)*ncomp);
    *data = mps_alloc(sizeof **data * cnt);
    if (!*data)
        return mps_err_set(e, MPS_ERR_INTERNAL, "out of memory reading '%s'", v->path);
    const unsigned char *src = v->bin + off + 8;
    for (size_t k = 0; k < cnt; k++)
        (*data)[k] = decode(src + k * es, type);
    return MPS_OK;
}

mps_status mps_vtp_read_array(const char *path, const char *name, size_t *npoints, int *ncomp,
                              double **data, mps_err *e)
{
    *data = NULL;
    *npoints = 0;
    *ncomp = 0;
    vtp_file v = {0};
    mps_status st = vtp_open(&v, path, e);
    if (st == MPS_OK) {
        const char *piece = strstr(v.buf, "<Piece");
        const char *end = piece ? strchr(piece, '>') : NULL;
        char np[32];
        if (!end || !tag_attr(piece, end, "NumberOfPoints", np, sizeof np))
            st = mps_err_set(e, MPS_ERR_INPUT, "'%s': no <Piece NumberOfPoints=...>", path);
        else
            *npoints = (size_t)strtoull(np, NULL, 10);
    }
    if (st == MPS_OK)
        st = decode_array(&v, name, *npoints, data, ncomp, e);
    mps_free(v.buf);
    return st;
}

mps_status mps_vtp_read_time(const char *path, double *time, mps_err *e)
{
    vtp_file v = {0};
    mps_status st = vtp_open(&v, path, e);
    const char *t = st == MPS_OK ? strstr(v.buf, "Name=\"TimeValue\"") : NULL;
    const char *gt = t ? strchr(t, '>') : NULL;
    if (st == MPS_OK && (!gt || gt > v.xml_end))
        st = mps_err_set(e, MPS_ERR_INPUT, "'%s' has no FieldData TimeValue", path);
    if (st == MPS_OK) {
        char *endp;
        *time = strtod(gt + 1, &endp);
        if (endp == gt + 1)
            st = mps_err_set(e, MPS_ERR_INPUT, "'%s': TimeValue is not a number", path);
    }
    mps_free(v.buf);
    return st;
}

/* ---- .pvd collection ------------------------------------------------------- */

mps_status mps_pvd_write(const char *path, const double *times, const char *const *files, size_t n,
                         mps_err *e)
{
    mps_afile af;
    MPS_TRY(mps_afile_open(&af, path, e));
    fputs("<?xml version=\"1.0\"?>\n"
          "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
          "  <Collection>\n",
          af.f);
    for (size_t k = 0; k < n; k++) {
        fprintf(af.f, "    <DataSet timestep=\"%.17g\" group=\"\" part=\"0\" file=\"", times[k]);
        xml_escape(af.f, files[k]);
        fputs("\"/>\n", af.f);
    }
    fputs("  </Collection>\n</VTKFile>\n", af.f);
    return mps_afile_commit(&af, e);
}
