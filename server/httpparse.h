/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * httpparse.h - one HTTP/1.1 request's framing as RFC 9112 says, as a pure
 * decoder (server httpparse): no sockets, no libevent, so that it can be
 * fuzzed and tested alone (in the shape of mbframe.h).
 *
 * The decoder reads a request line and its header fields, decides the
 * body's framing (Content-Length, chunked or none) and decodes a chunked
 * body, byte-exact.  What it refuses, with the status to answer:
 *  - any NUL or other control byte in the head (HTAB only inside field
 *    values), a bare CR, obsolete line folding, white space before a
 *    field's colon, a request line that is not exactly three parts
 *    separated by single spaces: 400;
 *  - a method of other than MP_HTTPP_MAX_METHOD token characters or one
 *    not known to HTTP: 501; a target over MP_HTTPP_MAX_TARGET bytes: 414;
 *    a version other than HTTP/1.0 or HTTP/1.1: 505;
 *  - on HTTP/1.1 no Host or more than one; Host twice on 1.0: 400;
 *  - Content-Length that is not 1-15 digits, or two that differ;
 *    Transfer-Encoding with Content-Length, twice, or on HTTP/1.0: 400; a
 *    Transfer-Encoding other than "chunked": 501;
 *  - Expect other than 100-continue: 417;
 *  - a head over MP_HTTPP_MAX_HEAD bytes: 431; a body over max_body: 413;
 *  - a chunk size that is not 1-16 hex digits (no sign, no "0x", no white
 *    space before it) followed by CRLF or a chunk extension, chunk data
 *    not followed by CRLF, a chunk line or trailer over MP_HTTPP_MAX_LINE:
 *    400.
 * Lines of the head may end in CRLF or a bare LF (RFC 9112 2.2); the lines
 * of a chunked body end in CRLF only.  Empty lines before the request line
 * are skipped.  The end of the head is found in a single pass.
 *
 * Ownership: the caller owns the mp_httpp; it holds no pointers.
 */
#ifndef MP_SRV_HTTPPARSE_H
#define MP_SRV_HTTPPARSE_H

#include <stddef.h>
#include <stdint.h>

#define MP_HTTPP_MAX_HEAD (64 << 10) /* request line and fields, the blank line included */
#define MP_HTTPP_MAX_TARGET 1024
#define MP_HTTPP_MAX_METHOD 7        /* OPTIONS, CONNECT */
#define MP_HTTPP_MAX_LINE 256        /* a chunk-size line or trailer field */
#define MP_HTTPP_MAX_TRAILER (8 << 10)

typedef enum mp_httpp_step {
    MP_HTTPP_MORE,   /* every byte given was taken; send more */
    MP_HTTPP_HEAD,   /* the head is complete and valid: fields below */
    MP_HTTPP_DATA,   /* body bytes: p[*off, *off + *len) */
    MP_HTTPP_DONE,   /* the request is complete (init again for the next) */
    MP_HTTPP_ERROR   /* status and error say why; the connection must close */
} mp_httpp_step;

typedef struct mp_httpp {
    /* the head, from MP_HTTPP_HEAD on */
    char method[MP_HTTPP_MAX_METHOD + 1];
    char path[MP_HTTPP_MAX_TARGET + 1];   /* origin-form path (absolute-form: its path), undecoded */
    char query[MP_HTTPP_MAX_TARGET + 1];  /* after '?', undecoded */
    int http11;
    int keep_alive;        /* 1.1 unless "Connection: close"; 1.0 only with keep-alive */
    int chunked;
    long long length;      /* Content-Length, -1 when none */
    int expect_continue;
    int close_seen;        /* a Connection: close came: a later keep-alive does not undo it */
    int ndjson;            /* Accept names application/x-ndjson */
    char content_type[128];
    char auth[300];        /* Authorization, "" when none (longer ones are refused: 400) */
    char request_id[72];   /* X-Request-Id when it is 1-63 of [A-Za-z0-9._-], else "" */
    /* the outcome of MP_HTTPP_ERROR */
    int status;
    char error[160];
    /* the decoder's own */
    int state, hosts;
    size_t scanned, line, max_body, body;
    uint64_t left;         /* bytes of the current chunk or body */
    size_t trailer;
} mp_httpp;

/* A fresh decoder for one request whose body may hold max_body bytes. */
void mp_httpp_init(mp_httpp *h, size_t max_body);

/* Decodes what it can of p[0..n), the bytes not yet taken (the caller
 * drops the *used it reports and keeps the rest for the next call).  Stops
 * at each step the caller must see: the head complete, body data (not
 * copied: at p + *off, *len bytes; *used covers them), the end of the
 * request, or an error.  Returns MP_HTTPP_MORE when it needs more bytes
 * than p holds: it may then take none of them (a line not yet complete),
 * and needs at most MP_HTTPP_MAX_HEAD + 2 contiguous bytes to go on. */
mp_httpp_step mp_httpp_feed(mp_httpp *h, const char *p, size_t n, size_t *used, size_t *off, size_t *len);

/* The reason phrase of an HTTP status ("Bad Request"), "Unknown" if none. */
const char *mp_httpp_reason(int status);

#endif
