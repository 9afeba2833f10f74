/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * conn_private.h - the layouts of connections, listeners and their
 * registry (conn.h), shared by conn.c (a connection's life and limits)
 * and listener.c (accepting, and the registry); no other file includes
 * it.  listener.c takes from conn.c, never the other way.
 */
#ifndef MP_SRV_CONN_PRIVATE_H
#define MP_SRV_CONN_PRIVATE_H

#include <event2/util.h>

#include "auth.h"
#include "conn.h"

struct bufferevent;
struct event;
struct evconnlistener;

struct mp_conn {
    mp_conns *g;
    mp_listener *l;
    struct bufferevent *bev;
    struct event *reaper, *kick; /* close / parse again, at the next turn of the loop */
    void *user;
    int closing, doomed, authed, held, paused, eof;
    int lingering;               /* output sent and shut down; input discarded */
    int proxy;                   /* from a proxy_from address: a PROXY v2 header may come first */
    int64_t linger_until;
    int64_t since;               /* the current request's start, 0 = none */
    uint64_t in_total, in_at_begin;
    size_t in_seen;              /* input length after the last parse */
    uint64_t out_queued, out_written; /* bytes queued in all; written as of the last sweep */
    int64_t write_progress;      /* last time output moved (or there was none) */
    int64_t last_active;         /* last byte either way, or end of a request */
    int64_t last_progress;       /* last input byte or completed request: eviction order */
    char peer[64];
    int64_t opened;              /* accept time */
    mp_conn *prev, *next;
};

struct mp_listener {
    mp_conns *g;
    struct evconnlistener *lis;
    struct event *resume;        /* after an EMFILE pause */
    const mp_conn_ops *ops;
    void *arg;
    long max, open, dropped;
    int64_t last_report;
    mp_conn *conns;
    mp_listener *next;
};

struct mp_conns {
    mp_srv *s;
    mp_listener *ls;
    struct event *sweep;
    int spare;                   /* a descriptor held for EMFILE */
    mp_auth *auth;               /* wrong tokens per address */
    void (*enforce)(mp_conns *g); /* sheds past max_buffered_bytes (listener.c's, for conn.c) */
};

/* A new connection of l on socket fd from peer, registered and reading;
 * NULL (fd closed) when memory runs out.  conn.c. */
mp_conn *mp__conn_new(mp_listener *l, evutil_socket_t fd, const char *peer);
/* Frees c now, whatever it was doing (its front end told).  conn.c. */
void mp__conn_free(mp_conn *c);
/* What c has unsent, and all it holds (output, input, its front end's);
 * its deadlines, idle and stuck checks at time now.  conn.c. */
size_t mp__conn_unsent(const mp_conn *c);
size_t mp__conn_held(const mp_conn *c);
void mp__conn_sweep(mp_conn *c, int64_t now);

#endif
