/*
 * tcp.h - the JSON-lines TCP front end (server tcp).
 *
 * Newline-delimited requests, many in flight per connection, every event
 * tagged with the request's id.  Lines longer than max_request_bytes are
 * answered with too_large and skipped; a line left incomplete for
 * read_timeout_ms, a connection idle for idle_timeout_ms, or one whose
 * unsent output passes max_output_bytes is closed.  Closing a connection
 * drops its queued jobs and cancels its running ones.
 */
#ifndef MP_SRV_TCP_H
#define MP_SRV_TCP_H

#include <stddef.h>

#include "srv.h"

typedef struct mp_tcp mp_tcp;

/* Listens on hostport ("127.0.0.1:7878"; port 0 picks one, written to
 * *port).  NULL on failure (logged). */
mp_tcp *mp_tcp_start(mp_srv *s, const char *hostport, int *port);
/* Stops accepting new connections (draining). */
void mp_tcp_stop_accepting(mp_tcp *t);
/* Bytes written but not yet sent, over all connections. */
size_t mp_tcp_pending(mp_tcp *t);
/* Closes every connection and the listener. */
void mp_tcp_free(mp_tcp *t);

/* Splits "host:port" (or "[v6]:port") into a socket address.  0 or -1. */
int mp_tcp_parse_addr(const char *hostport, void *sockaddr_storage, int *len);

/* Constant-time string equality (token checks). */
int mp_tcp_token_equal(const char *a, const char *b);

#endif
