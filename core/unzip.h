/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * unzip.h - one entry of a zip archive read in place, inflated as a stream
 * (core unzip; internal to the core: the 3MF reader's).
 *
 * The archive is a borrowed view of the whole file.  Entries are found
 * through the central directory (the end record in the last 64 KiB); an
 * entry's bytes are stored (method 0) or deflated (method 8, zlib's raw
 * inflate) and come to a callback in chunks, so that memory does not grow
 * with what the entry inflates to.  Every count is checked against the
 * file: an offset or size that points outside it is MP_EMESH, and the
 * inflated total is capped by the caller (MP_ETOOLARGE the moment it is
 * crossed, whatever the entry's header claims).  zlib allocates through
 * the core's malloc (so that allocation-failure injection reaches it).
 */
#ifndef MP_UNZIP_H
#define MP_UNZIP_H

#include <stddef.h>

#include "medialpart.h"

typedef struct mp__zip_entry {
    size_t data;   /* offset of its first byte of data */
    size_t csize;  /* its bytes in the archive */
    size_t usize;  /* what its header says it inflates to (not trusted) */
    int method;    /* 0 stored, 8 deflated */
} mp__zip_entry;

/* 1 when data starts like a zip (a local file header). */
int mp__zip_is(const void *data, size_t len);

/* Finds the entry called name (ASCII case-insensitive, a leading '/'
 * ignored on both sides).  MP_OK, with *found 1 when the archive has it
 * (0: no such entry); MP_EMESH when the archive is not a zip one can read
 * (err says where). */
int mp__zip_find(const void *data, size_t len, const char *name, mp__zip_entry *e, int *found, mp_error *err);

/* Calls fn(user, chunk, n) for the entry's bytes, in order, at most max
 * of them in all; fn returns MP_OK to go on, else a code that stops the
 * read and is returned.  MP_OK, MP_EMESH (corrupt data: err names the
 * entry), MP_ETOOLARGE (more than max bytes), MP_ENOMEM, or fn's code. */
int mp__zip_read(const void *data, size_t len, const mp__zip_entry *e, size_t max,
                 int (*fn)(void *user, const char *chunk, size_t n, mp_error *err), void *user, mp_error *err);

#endif
