/*
 * archive.c - files as one zip archive (archive.h).
 *
 * libzip writes into a buffer source kept past zip_close; the archive is
 * then read back out of that source.  Any libzip failure is MP_ENOMEM
 * when it says so (ZIP_ER_MEMORY), else MP_EINTERNAL with its text.
 */
#include "archive.h"

#include <stdio.h>
#include <stdlib.h>
#include <zip.h>

static int failed(zip_error_t *ze, const char *what, mp_error *err)
{
    int mem = zip_error_code_zip(ze) == ZIP_ER_MEMORY;
    int rc = mp_error_set(err, mem ? MP_ENOMEM : MP_EINTERNAL, "%s the zip archive: %s", what, zip_error_strerror(ze));
    zip_error_fini(ze);
    return rc;
}

/* The entries added to za: 0, or -1 (za's error says why). */
static int add_files(zip_t *za, const mp_proto_file *files, size_t n)
{
    for (size_t k = 0; k < n; k++) {
        zip_source_t *s = zip_source_buffer(za, files[k].data, files[k].len, 0);
        zip_int64_t at = s ? zip_file_add(za, files[k].name, s, ZIP_FL_ENC_UTF_8) : -1;
        if (at < 0) {
            zip_source_free(s);
            return -1;
        }
        if (zip_set_file_compression(za, (zip_uint64_t)at, ZIP_CM_DEFLATE, 6) ||
            zip_file_set_mtime(za, (zip_uint64_t)at, (time_t)MP_PROTO_ARCHIVE_TIME, 0))
            return -1;
    }
    return 0;
}

/* The bytes of src (a buffer source written and closed), malloc'd. */
static int read_back(zip_source_t *src, char **out, size_t *len, mp_error *err)
{
    zip_stat_t st;
    zip_stat_init(&st);
    if (zip_source_stat(src, &st) || !(st.valid & ZIP_STAT_SIZE) || zip_source_open(src))
        return mp_error_set(err, MP_EINTERNAL, "reading the zip archive back: %s",
                            zip_error_strerror(zip_source_error(src)));
    char *buf = malloc(st.size ? (size_t)st.size : 1);
    zip_int64_t got = buf ? zip_source_read(src, buf, st.size) : -1;
    zip_source_close(src);
    if (!buf || got != (zip_int64_t)st.size) {
        free(buf);
        return mp_error_set(err, buf ? MP_EINTERNAL : MP_ENOMEM, "%s the zip archive back",
                            buf ? "reading" : "out of memory reading");
    }
    *out = buf, *len = (size_t)st.size;
    return MP_OK;
}

int mp_proto_archive(const mp_proto_file *files, size_t n, char **out, size_t *len, mp_error *err)
{
    zip_error_t ze;
    zip_error_init(&ze);
    *out = NULL, *len = 0;
    zip_source_t *src = zip_source_buffer_create(NULL, 0, 0, &ze);
    if (!src) return failed(&ze, "creating", err);
    zip_t *za = zip_open_from_source(src, ZIP_TRUNCATE, &ze);
    if (!za) {
        zip_source_free(src);
        return failed(&ze, "opening", err);
    }
    zip_source_keep(src);
    if (add_files(za, files, n) || zip_close(za)) {
        zip_error_set(&ze, zip_error_code_zip(zip_get_error(za)), zip_error_code_system(zip_get_error(za)));
        zip_discard(za);
        zip_source_free(src);
        return failed(&ze, "writing", err);
    }
    zip_error_fini(&ze);
    int rc = read_back(src, out, len, err);
    zip_source_free(src);
    return rc;
}
