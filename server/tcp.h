/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * tcp.h - the JSON-lines TCP front end (server tcp).
 *
 * Newline-delimited requests, many in flight per connection, every event
 * tagged with the request's id.  Lines longer than max_request_bytes are
 * answered with too_large and skipped.  The connection limits (request
 * deadline, idle and write timeouts, backpressure, budgets, the reserve
 * for new clients) are conn.h's.  With auth_token set, nothing but
 * {"op":"hello"} is served before the right token; the third wrong one
 * closes the connection, whatever else it has already sent.  A client that
 * shuts down its side still gets the results of its jobs; closing a
 * connection drops its queued jobs and cancels its running ones.
 */
#ifndef MP_SRV_TCP_H
#define MP_SRV_TCP_H

#include <stddef.h>

#include "conn.h"
#include "srv.h"

typedef struct mp_tcp mp_tcp;

/* Listens on hostport ("127.0.0.1:7878"; port 0 picks one, written to
 * *port) with connections from g.  NULL on failure (logged). */
mp_tcp *mp_tcp_start(mp_srv *s, mp_conns *g, const char *hostport, int *port);
/* Stops accepting new connections (draining). */
void mp_tcp_stop_accepting(mp_tcp *t);
/* Frees the front end (after mp_conns_free closed its connections). */
void mp_tcp_free(mp_tcp *t);


#endif
