/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * archive.h - files as one zip archive (proto archive), for answers that
 * are several files: POST /v1/parts?gcode=1's robot programs.
 *
 * Written with libzip, every entry deflated, dated MP_PROTO_ARCHIVE_TIME
 * (so the same files give the same bytes).  Ownership: the caller keeps
 * the names and data; the archive is malloc'd and the caller frees it.
 */
#ifndef MP_PROTO_ARCHIVE_H
#define MP_PROTO_ARCHIVE_H

#include <stddef.h>

#include "medialpart.h"

#define MP_PROTO_ARCHIVE_TIME 1577836800 /* 2020-01-01 00:00 UTC: every entry's date */

typedef struct mp_proto_file {
    const char *name;   /* the entry's name, e.g. "robot_0.gcode" */
    const char *data;
    size_t len;
} mp_proto_file;

/* The n files as a zip archive, into *out (*len bytes).  MP_OK, or
 * MP_ENOMEM / MP_EINTERNAL (libzip's message in err). */
int mp_proto_archive(const mp_proto_file *files, size_t n, char **out, size_t *len, mp_error *err);

#endif
