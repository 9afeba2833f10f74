/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * http.h - the HTTP/1.1 front end (server http).
 *
 *   POST /v1/partition   the request object of the TCP protocol; 200 with
 *                        the result (or {"v","id","results":[...]} for
 *                        "layers"), or with Accept: application/x-ndjson
 *                        the same events as TCP, streamed chunked
 *   GET /healthz         200 while the process runs
 *   GET /readyz          200 when accepting work (not draining, queue not full), else 503
 *   GET /metrics         Prometheus text
 *   GET /v1/version      {"version": ..., "protocol": 1}
 *
 * Requests are framed by httpparse.h (RFC 9112, strictly).  A POST's token
 * is checked as soon as its head is complete, before any byte of its body
 * is read (and before "100 Continue"); a request refused from its head
 * alone is answered at once and its connection closed unread.  Errors
 * carry {"error": {"code", "message"}} and a status that means what it
 * says: 400 bad input or framing, 401 unauthorized, 404, 405, 408 request
 * timeout, 413 too large, 414 target too long, 417 an Expect other than
 * 100-continue, 429 busy (with Retry-After), 431 headers too large, 501
 * an unknown method or a Transfer-Encoding other than chunked, 503
 * shutting down or full, 504 deadline exceeded, 505 not HTTP/1.x.  At most
 * max_http_connections at once (the connection limits are conn.h's); a
 * client that shuts down its side after its request still gets the
 * answer, and one gone for good is found by a byte of TCP urgent data
 * (out of band: a client reading normally never sees it; a closed socket
 * resets), with TCP keepalive probes every MP_HTTP_KEEPALIVE_S s as the
 * backstop - never by bytes in the response stream.
 */
#ifndef MP_SRV_HTTP_H
#define MP_SRV_HTTP_H

#include <stddef.h>

#include "conn.h"
#include "srv.h"

#define MP_HTTP_KEEPALIVE_S 1

typedef struct mp_http mp_http;

/* Listens on hostport with connections from g; NULL on failure (logged). */
mp_http *mp_http_start(mp_srv *s, mp_conns *g, const char *hostport, int *port);
void mp_http_stop_accepting(mp_http *h);
/* Requests still being answered. */
size_t mp_http_active(mp_http *h);
/* Frees the front end (after mp_conns_free closed its connections). */
void mp_http_free(mp_http *h);

/* HTTP status for an outcome code. */
int mp_http_status(int code);

#endif
