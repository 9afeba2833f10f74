/*
 * http.h - the HTTP front end on libevent's evhttp (server http).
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
 * Errors carry {"error": {"code", "message"}} and a status that means
 * what it says: 400 bad input, 401 unauthorized, 404, 405, 413 too large,
 * 429 busy (with Retry-After), 503 shutting down, 504 deadline exceeded.
 */
#ifndef MP_SRV_HTTP_H
#define MP_SRV_HTTP_H

#include <stddef.h>

#include "srv.h"

typedef struct mp_http mp_http;

mp_http *mp_http_start(mp_srv *s, const char *hostport, int *port);
/* Requests still being answered. */
size_t mp_http_active(mp_http *h);
void mp_http_free(mp_http *h);

/* HTTP status for an outcome code. */
int mp_http_status(int code);

#endif
