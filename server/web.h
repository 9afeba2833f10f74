/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * web.h - the operator's web page, compiled into medialpartd (server web).
 *
 * The files of web/ are embedded at build time (tools/embed.py writes
 * webfiles.c); GET / serves index.html, GET /web/NAME the others.  Nothing
 * is fetched from elsewhere at run time.
 */
#ifndef MP_SRV_WEB_H
#define MP_SRV_WEB_H

#include <stddef.h>

typedef struct mp_web_file {
    const char *path;   /* "/", "/web/app.js", ... */
    const char *type;   /* Content-Type */
    const unsigned char *data;
    size_t len;
} mp_web_file;

/* The file served at path (without the query), or NULL. */
const mp_web_file *mp_web_find(const char *path);

#endif
