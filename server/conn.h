/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * conn.h - accepted connections and the daemon's limits on them, shared by
 * the JSON-lines (tcp.c) and HTTP (http.c) front ends (server conn):
 * conn.c runs a connection's life and limits, listener.c accepts, auth.c
 * counts wrong tokens.
 *
 * A listener accepts up to its cap of connections.  When it is full, a new
 * client still gets in if some connection is doing nothing useful (no job,
 * and either idle or trickling a request): the one that made progress
 * longest ago is closed for it (a reserve against slow-connection floods);
 * otherwise the newcomer gets the front end's refusal.  accept() failing
 * for want of file descriptors (EMFILE, ENFILE) pauses the listener for
 * MP_CONN_EMFILE_PAUSE_MS, drops the waiting connection with a spare
 * descriptor kept for that, and logs once a second with a count.
 *
 * Every connection is held to:
 *  - a request deadline: a request (line, HTTP header and body) started at
 *    t must be complete by t + read_timeout_ms + 1 s per MiB received, not
 *    merely keep trickling;
 *  - an idle timeout (no job, no request started, nothing to send);
 *  - a write timeout: unsent output that makes no progress for
 *    write_timeout_ms closes the connection;
 *  - backpressure: with more than MP_CONN_HIGH_WATER bytes unsent, its input
 *    is not read nor parsed until the output is below MP_CONN_LOW_WATER, so
 *    a client that sends requests and never reads the replies stalls
 *    itself; past max_output_bytes it is closed;
 *  - before authentication (a daemon with auth_token): MP_CONN_PREAUTH_BYTES
 *    of input and of output at most;
 *  - a global budget, max_buffered_bytes, over the input and output that
 *    all connections hold, and what their front ends hold for them
 *    (ops->held): past it, the greediest connection is closed;
 *  - wrong tokens: after MP_AUTH_FAILS from one address within
 *    MP_AUTH_WINDOW_MS (auth.h), that address is refused until the window ends
 *    (the front ends ask mp_conn_auth_blocked before checking a token).
 * All of it runs on the I/O thread.
 */
#ifndef MP_SRV_CONN_H
#define MP_SRV_CONN_H

#include <stddef.h>
#include <stdint.h>

#include "srv.h"

#define MP_CONN_HIGH_WATER (1 << 20)
#define MP_CONN_LOW_WATER (256 << 10)
#define MP_CONN_PREAUTH_BYTES 8192
#define MP_CONN_EMFILE_PAUSE_MS 100
#define MP_CONN_LINGER_MS 2000      /* a closing connection drains input this long */

struct evbuffer;
typedef struct mp_conns mp_conns;
typedef struct mp_listener mp_listener;
typedef struct mp_conn mp_conn;

typedef struct mp_conn_ops {
    const char *name; /* "tcp", "http": logs */
    /* A new connection: set up the front end's state (mp_conn_set_user).
     * Returns 0, or -1 to close it. */
    int (*open)(mp_conn *c);
    /* Input arrived (or reading resumed): parse what mp_conn_input holds. */
    void (*data)(mp_conn *c);
    /* The peer shut its side down: no more input will come. */
    void (*eof)(mp_conn *c);
    /* The connection is about to be freed (any reason). */
    void (*close)(mp_conn *c);
    /* 1 while the connection has jobs in flight: never idle nor evicted. */
    int (*busy)(const mp_conn *c);
    /* Its request missed the deadline: say so (then it is closed after the
     * flush).  ms is the time it had. */
    void (*timeout)(mp_conn *c, long ms);
    /* The listener is full: a last word on the raw socket (may be NULL);
     * arg as given to mp_listen. */
    void (*refuse)(int fd, void *arg);
    /* Bytes the front end holds for c outside its socket buffers (a body
     * being read, a request on the parser thread): counted in the budget
     * like them.  May be NULL. */
    size_t (*held)(const mp_conn *c);
    /* Past the daemon's budget, c is the greediest: its jobs and what it
     * holds are dropped and a last word sent (why, with a status), then it
     * is closed after the flush (mp_conn_close_after_flush).  NULL, or a
     * connection already closing: closed at once. */
    void (*shed)(mp_conn *c, const char *why);
} mp_conn_ops;

/* What the front end holds for c grew (a result kept): past the budget,
 * the greediest connection is shed at the next turn of the loop. */
void mp_conn_grew(mp_conn *c);

/* All the daemon's connections, against s->cfg's limits. */
mp_conns *mp_conns_new(mp_srv *s);
void mp_conns_free(mp_conns *g); /* closes every connection */
size_t mp_conns_unsent(const mp_conns *g);

/* Listens on hostport (HOST:PORT, addr.h) with up to max connections for
 * ops; arg is the front end's (mp_conn_arg).  *port gets the bound port.
 * Returns NULL (logged) on failure. */
mp_listener *mp_listen(mp_conns *g, const char *hostport, long max, const mp_conn_ops *ops, void *arg, int *port);
void mp_listener_disable(mp_listener *l);
long mp_listener_open(const mp_listener *l);

struct evbuffer *mp_conn_input(mp_conn *c);
/* Queues n bytes for the peer (ignored once the connection is closing). */
void mp_conn_send(mp_conn *c, const void *p, size_t n);
/* Closes c at the next turn of the loop (safe inside callbacks). */
void mp_conn_close(mp_conn *c);
/* Stops reading; once everything queued is sent, shuts the write side
 * down and closes when the peer does (or after MP_CONN_LINGER_MS). */
void mp_conn_close_after_flush(mp_conn *c);
/* 1 once mp_conn_close or mp_conn_close_after_flush was called. */
int mp_conn_closing(const mp_conn *c);
/* A request started (its deadline runs) / is complete. */
void mp_conn_begin(mp_conn *c);
void mp_conn_end(mp_conn *c);
/* The front end holds its parsing (1) or takes it up again (0). */
void mp_conn_hold(mp_conn *c, int hold);
/* The peer proved who it is: the pre-auth limits no longer apply. */
void mp_conn_authed(mp_conn *c);
/* 1 when c's address sent too many wrong tokens lately; count one more. */
int mp_conn_auth_blocked(mp_conn *c);
void mp_conn_auth_failed(mp_conn *c);
/* 1 when the front end may parse now (not closing, not held back). */
int mp_conn_ready(const mp_conn *c);
int mp_conn_fd(const mp_conn *c);
const char *mp_conn_peer(const mp_conn *c);
void *mp_conn_user(const mp_conn *c);
void mp_conn_set_user(mp_conn *c, void *user);
void *mp_conn_arg(const mp_conn *c);
mp_srv *mp_conn_srv(const mp_conn *c);

#endif
