/* Internal: files. Everything is written to PATH.tmp.PID then renamed, so a
 * reader never sees a half-written file and an interrupted run loses nothing
 * already written. */
#ifndef MPS_IO_H
#define MPS_IO_H

#include <stdio.h>

#include "mpsfsi/particles.h"
#include "mpsfsi/plugin.h"

typedef struct mps_afile {
    FILE *f;
    char *path, *tmp;
} mps_afile;
mps_status mps_afile_open(mps_afile *a, const char *path, mps_err *e);
mps_status mps_afile_commit(mps_afile *a, mps_err *e); /* fflush+fsync-free close, rename */
void mps_afile_abort(mps_afile *a);                   /* remove the temporary */
mps_status mps_write_file_atomic(const char *path, const void *data, size_t n, mps_err *e);
mps_status mps_mkdir_p(const char *dir, mps_err *e);
/* Whole file into a new buffer (NUL-terminated, *n excludes the NUL); free
 * with mps_free. A missing file is MPS_ERR_INPUT, a read failure MPS_ERR_IO. */
mps_status mps_read_file(const char *path, void **data, size_t *n, mps_err *e);
/* CRC-32 (IEEE 802.3, as zlib/PNG; crc32("123456789") = 0xCBF43926). */
uint32_t mps_crc32(const void *data, size_t n);

/* VTK XML PolyData, binary appended (raw, UInt64 headers), one vertex per
 * particle. fields: handles to write (built-in or registered); 2-comp fields are
 * written as 3-comp vectors (z = 0) so ParaView shows glyphs. The time goes in
 * FieldData TimeValue. */
mps_status mps_vtp_write(const char *path, mps_particles *p, const mps_field *fields, int nfields,
                         double time, mps_err *e);
/* Read back a file written by mps_vtp_write (for tests and restart tools):
 * returns number of points and the named array (ncomp comps, as Float64 or Int32
 * converted to double) in a newly allocated buffer. */
mps_status mps_vtp_read_array(const char *path, const char *name, size_t *npoints, int *ncomp,
                              double **data, mps_err *e);
/* FieldData TimeValue of such a file. */
mps_status mps_vtp_read_time(const char *path, double *time, mps_err *e);

/* The .pvd collection: rewritten atomically with all entries so far. */
mps_status mps_pvd_write(const char *path, const double *times, const char *const *files, size_t n,
                         mps_err *e);

/* Minimal JSON writer (objects, arrays, strings escaped, numbers as %.17g; NaN/Inf as null). */
typedef struct mps_json mps_json;
mps_json *mps_json_new(void);
void mps_json_free(mps_json **j);
void mps_json_obj_begin(mps_json *j, const char *key); /* key NULL inside arrays / at top */
void mps_json_obj_end(mps_json *j);
void mps_json_arr_begin(mps_json *j, const char *key);
void mps_json_arr_end(mps_json *j);
void mps_json_str(mps_json *j, const char *key, const char *v);
void mps_json_num(mps_json *j, const char *key, double v);
void mps_json_int(mps_json *j, const char *key, long long v);
void mps_json_bool(mps_json *j, const char *key, bool v);
const char *mps_json_text(const mps_json *j); /* NULL after an allocation failure */
/* Atomically write the text (closing any open object/array first is the caller's job). */
mps_status mps_json_write_file(const mps_json *j, const char *path, mps_err *e);

/* Blob (checkpoint record stream) — in-memory, tagged. mps_blob_put/get are in plugin.h. */
mps_blob *mps_blob_new(void);                 /* for writing */
mps_blob *mps_blob_from(const void *data, size_t n); /* for reading (copies) */
void mps_blob_free(mps_blob **b);
const void *mps_blob_data(const mps_blob *b, size_t *n);
/* Read side: is there a record with this tag (for optional records)? */
bool mps_blob_has(const mps_blob *b, const char *tag);
/* Read side for records of variable size (e.g. a plugin's sub-blob): points
 * into the blob, valid until it is freed. Missing tag: MPS_ERR_INPUT naming it. */
mps_status mps_blob_find(mps_blob *b, const char *tag, const void **data, size_t *n);
/* Message of the last failed put/get/find (naming the tag), "" if none. The
 * core copies it into its mps_err when a plugin's load() fails. */
const char *mps_blob_error(const mps_blob *b);

/* Checkpoint file: magic "MPSFSICK", format version, then one blob. The core
 * puts into the blob: time, step, dt, every MPS_FIELD_CHECKPOINT field, and one
 * sub-record per plugin (tag "plugin:KIND.NAME"). */
mps_status mps_checkpoint_write(const char *path, const mps_blob *b, mps_err *e);
mps_status mps_checkpoint_read(const char *path, mps_blob **b, mps_err *e);

/* Write all fields of a particle store into a blob, and restore them (same
 * count, same names/types/ncomp, else MPS_ERR_INPUT naming the field). */
mps_status mps_particles_save(mps_particles *p, mps_blob *b, mps_err *e);
mps_status mps_particles_load(mps_particles *p, mps_blob *b, mps_err *e);

#endif
