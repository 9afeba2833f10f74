/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * http_private.h - what http.c (a request read and answered) and api.c
 * (what the requests ask) share: the connection's and the request's
 * layouts, the routes table by which http.c reaches api.c, and http.c's
 * answers.  No other file includes it.  api.c takes from http.c, never
 * the other way.
 */
#ifndef MP_SRV_HTTP_PRIVATE_H
#define MP_SRV_HTTP_PRIVATE_H

#include <stddef.h>

#include "conn.h"
#include "http.h"
#include "httpparse.h"
#include "parser.h"
#include "srv.h"

enum { READING, BUSY };

typedef struct hreq hreq;

/* One HTTP client connection and its current request. */
typedef struct hconn {
    mp_conn *c;
    mp_http *h;
    int state;
    mp_httpp p;               /* the request being read or answered: its mp__http_head (httpparse.h) */
    char reqid[72];           /* X-Request-Id: the client's (checked) or generated; the job id if it has none */
    const char *allow;        /* the answer's Allow header (405, OPTIONS) */
    int keep_alive, head_only;
    char *body;               /* the request's body as it comes (malloc'ed: Content-Length's size, */
    size_t body_len, body_cap; /* or grown for a chunked one; pages are used only as bytes arrive) */
    size_t handed;            /* body bytes on the parser thread (counted in the budget) */
    hreq *active;             /* a partition in progress */
    mp_parse *parsing;        /* its large body on the parser thread */
    int eof, probed;          /* the client shut its side; it was sent the urgent byte and keepalive (on_eof) */
} hconn;

/* A POST /v1/partition being computed. */
struct hreq {
    mp_sink sink;
    mp_http *h;
    hconn *hc;                /* NULL once the client is gone */
    int stream, started;
    size_t nlayers, ndone;
    int multi;
    char id[MP_PROTO_MAX_ID + 1];
    char **bodies;            /* sync: per-layer body */
    int mesh;                 /* POST /v1/parts */
    char *summary;            /* sync mesh: the summary event */
    int gcode;                /* sync mesh with ?gcode=1: the answer is a zip of the programs */
    struct evbuffer **prog;   /* ... robot id's program so far (nprog entries) */
    size_t nprog;
    int first_code;           /* sync single: outcome */
    int lost;                 /* a result could not be kept (out of memory): 503 */
    struct event *done;       /* finishes the request outside callbacks */
    hreq *prev, *next;
};

struct mp_http {
    mp_srv *s;
    const struct mp__http_routes *routes;
    long long started;        /* start time (s): request ids */
    mp_listener *l;
    struct event *watch;      /* half-closed clients: still there? */
    hreq *active;
    size_t nactive;
};

/* What http.c asks of the API (api.c's, in every mp_http). */
typedef struct mp__http_routes {
    int (*is_post)(const char *path);  /* a path that takes a POST (read its body) */
    int (*authorized)(hconn *hc);      /* the request carries the right token */
    void (*deny)(hconn *hc);           /* answers one that does not */
    void (*route)(hconn *hc);          /* answers a request read */
} mp__http_routes;

/* The next request may be read (or the connection closed). */
void mp__http_done(hconn *hc);

/* Status line and headers; a body of len bytes follows unless streaming. */
void mp__http_head(hconn *hc, int status, const char *type, long long len);

/* A complete response; the request is done. */
void mp__http_respond(hconn *hc, int status, const char *type, const char *body, size_t len);

/* A complete error response: code's HTTP status (the tables' column) and
 * {"error": {"code", "message"}}, logged. */
void mp__http_respond_error(hconn *hc, int code, const char *msg);

/* An answer to a request we cannot read further: then the connection
 * closes (its body, if any, is not read). */
void mp__http_refuse(hconn *hc, int status, const char *msg);

/* n bytes of a streamed answer: one chunk (HTTP/1.0: as they are, the
 * body running to the close). */
void mp__http_chunk(hconn *hc, const char *p, size_t n);

/* A fresh request: the decoder, the request id and an empty body. */
int mp__http_start_request(hconn *hc);

/* What the input holds of the current request, decoded step by step. */
void mp__http_on_data(mp_conn *c);

#endif
