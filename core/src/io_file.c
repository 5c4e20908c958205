/* Atomic file writing and mkdir -p.
 *
 * Every output file is written to PATH.tmp.PID and renamed onto PATH only once
 * it is complete and closed without error: rename(2) within one folder is
 * atomic, so a reader (ParaView, a plotting script, a restart) never sees a
 * half-written file, and a crash or a full disk leaves the previous version
 * intact. On any failure the temporary is removed. */
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "io.h"

static void afile_release(mps_afile *a)
{
    mps_free(a->path);
    mps_free(a->tmp);
    a->path = NULL;
    a->tmp = NULL;
    a->f = NULL;
}

mps_status mps_afile_open(mps_afile *a, const char *path, mps_err *e)
{
    a->f = NULL;
    a->path = NULL;
    a->tmp = NULL;
    if (!path || !*path)
        return mps_err_set(e, MPS_ERR_INTERNAL, "mps_afile_open: empty file name");
    size_t n = strlen(path) + 32;
    a->path = mps_strdup(path);
    a->tmp = mps_alloc(n);
    if (!a->path || !a->tmp) {
        afile_release(a);
        return mps_err_set(e, MPS_ERR_INTERNAL, "out of memory opening '%s'", path);
    }
    snprintf(a->tmp, n, "%s.tmp.%ld", path, (long)getpid());
    a->f = fopen(a->tmp, "wb");
    if (!a->f) {
        int err = errno;
        mps_err_set(e, MPS_ERR_IO,
                    "cannot create '%s': %s (does the folder exist and is it writable?)", a->tmp,
                    strerror(err));
        afile_release(a);
        return MPS_ERR_IO;
    }
    return MPS_OK;
}

void mps_afile_abort(mps_afile *a)
{
    if (!a)
        return;
    if (a->f)
        fclose(a->f);
    if (a->tmp)
        remove(a->tmp);
    afile_release(a);
}

mps_status mps_afile_commit(mps_afile *a, mps_err *e)
{
    if (!a->f)
        return mps_err_set(e, MPS_ERR_INTERNAL, "mps_afile_commit: file not open");
    /* ferror catches failed fwrite/fprintf calls the writer did not check;
     * fclose reports a failed final flush (e.g. disk full). */
    bool bad = fflush(a->f) != 0 || ferror(a->f);
    int err = errno;
    if (fclose(a->f) != 0 && !bad) {
        bad = true;
        err = errno;
    }
    a->f = NULL;
    if (bad) {
        mps_err_set(e, MPS_ERR_IO, "cannot write '%s': %s (disk full?)", a->path,
                    strerror(err ? err : EIO));
        mps_afile_abort(a);
        return MPS_ERR_IO;
    }
    if (rename(a->tmp, a->path) != 0) {
        err = errno;
        mps_err_set(e, MPS_ERR_IO, "cannot rename '%s' to '%s': %s", a->tmp, a->path,
                    strerror(err));
        mps_afile_abort(a);
        return MPS_ERR_IO;
    }
    afile_release(a);
    return MPS_OK;
}

mps_status mps_write_file_atomic(const char *path, const void *data, size_t n, mps_err *e)
{
    mps_afile a;
    MPS_TRY(mps_afile_open(&a, path, e));
    if (n > 0 && fwrite(data, 1, n, a.f) != n) {
        int err = errno;
        mps_err_set(e, MPS_ERR_IO, "cannot write '%s': %s", path, strerror(err));
        mps_afile_abort(&a);
        return MPS_ERR_IO;
    }
    return mps_afile_commit(&a, e);
}

/* Create one folder; an existing folder is fine, an existing file is not. */
static mps_status mkdir_one(const char *dir, const char *full, mps_err *e)
{
    if (mkdir(dir, 0777) == 0)
        return MPS_OK;
    int err = errno;
    struct stat st;
    if (err == EEXIST && stat(dir, &st) == 0) {
        if (S_ISDIR(st.st_mode))
            return MPS_OK;
        return mps_err_set(e, MPS_ERR_IO, "cannot create folder '%s': '%s' exists and is not a folder",
                           full, dir);
    }
    return mps_err_set(e, MPS_ERR_IO, "cannot create folder '%s' (at '%s'): %s", full, dir,
                       strerror(err));
}

mps_status mps_mkdir_p(const char *dir, mps_err *e)
{
    if (!dir || !*dir)
        return mps_err_set(e, MPS_ERR_INTERNAL, "mps_mkdir_p: empty folder name");
    char *buf = mps_strdup(dir);
    if (!buf)
        return mps_err_set(e, MPS_ERR_INTERNAL, "out of memory creating folder '%s'", dir);
    mps_status st = MPS_OK;
    /* Create every prefix ending before a '/', then the whole path. */
    for (char *s = buf + 1; *s && st == MPS_OK; s++) {
        if (*s != '/' || s[-1] == '/')
            continue;
        *s = '\0';
        st = mkdir_one(buf, dir, e);
        *s = '/';
    }
    if (st == MPS_OK)
        st = mkdir_one(buf, dir, e);
    mps_free(buf);
    return st;
}

mps_status mps_read_file(const char *path, void **data, size_t *n, mps_err *e)
{
    *data = NULL;
    *n = 0;
    FILE *f = fopen(path, "rb");
    if (!f) {
        int err = errno;
        return mps_err_set(e, err == ENOENT ? MPS_ERR_INPUT : MPS_ERR_IO, "cannot open '%s': %s",
                           path, strerror(err));
    }
    size_t cap = 1 << 16, len = 0;
    char *buf = mps_alloc(cap + 1);
    while (buf) {
        len += fread(buf + len, 1, cap - len, f);
        if (len < cap)
            break;
        cap *= 2;
        char *nb = mps_realloc(buf, cap + 1);
        if (!nb)
            mps_free(buf);
        buf = nb;
    }
    int err = errno;
    bool oom = !buf, bad = oom || ferror(f);
    fclose(f);
    if (bad) {
        mps_free(buf);
        return mps_err_set(e, oom ? MPS_ERR_INTERNAL : MPS_ERR_IO, "cannot read '%s': %s", path,
                           oom ? "out of memory" : strerror(err));
    }
    buf[len] = '\0'; /* text readers may rely on the terminator */
    *data = buf;
    *n = len;
    return MPS_OK;
}
