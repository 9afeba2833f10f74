/*
 * tcp.c - JSON-lines connections on libevent bufferevents (tcp.h).
 */
#define _POSIX_C_SOURCE 200809L
#include "tcp.h"

#include <arpa/inet.h>
#include <event2/buffer.h>
#include <event2/bufferevent.h>
#include <event2/event.h>
#include <event2/listener.h>
#include <netinet/in.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "event.h"
#include "log.h"

typedef struct conn {
    mp_sink sink;            /* first: the sink's owner is the conn */
    mp_tcp *t;
    struct bufferevent *bev;
    struct event *reaper;    /* closes a doomed connection outside callbacks */
    int discarding;          /* skipping the rest of a too-long line */
    int doomed;
    int authed, auth_failures;
    int64_t partial_since;   /* last progress of an incomplete line, 0 = none */
    int64_t last_active;
    char peer[64];
    struct conn *prev, *next;
} conn;

struct mp_tcp {
    mp_srv *s;
    struct evconnlistener *lis;
    struct event *sweep;
    conn *conns;
};

int mp_tcp_token_equal(const char *a, const char *b)
{
    size_t la = strlen(a), lb = strlen(b), n = la > lb ? la : lb;
    unsigned char diff = (unsigned char)(la != lb);
    for (size_t i = 0; i < n; i++) diff |= (unsigned char)((i < la ? a[i] : 0) ^ (i < lb ? b[i] : 0));
    return diff == 0;
}

int mp_tcp_parse_addr(const char *hostport, void *ss, int *len)
{
    /* libevent refuses port 0, which we allow (any free port): parse with
     * port 1, then set the real one. */
    const char *colon = strrchr(hostport, ':');
    char *end, buf[160];
    if (!colon || strlen(hostport) >= sizeof buf - 2) return -1;
    long port = strtol(colon + 1, &end, 10);
    if (end == colon + 1 || *end || port < 0 || port > 65535) return -1;
    snprintf(buf, sizeof buf, "%.*s:1", (int)(colon - hostport), hostport);
    *len = (int)sizeof(struct sockaddr_storage);
    if (evutil_parse_sockaddr_port(buf, ss, len) != 0) return -1;
    struct sockaddr *sa = ss;
    if (sa->sa_family == AF_INET6) ((struct sockaddr_in6 *)ss)->sin6_port = htons((uint16_t)port);
    else ((struct sockaddr_in *)ss)->sin_port = htons((uint16_t)port);
    return 0;
}

static void close_conn(conn *c)
{
    mp_tcp *t = c->t;
    mp_sink_close(t->s, &c->sink);
    if (c->prev) c->prev->next = c->next;
    else t->conns = c->next;
    if (c->next) c->next->prev = c->prev;
    bufferevent_free(c->bev);
    event_free(c->reaper);
    atomic_fetch_sub(&t->s->metrics.tcp_open, 1);
    mp_log(MP_LOG_DEBUG, "tcp %s closed", c->peer);
    free(c);
}

static void on_reap(evutil_socket_t fd, short what, void *arg)
{
    (void)fd, (void)what;
    close_conn(arg);
}

/* Marks c to be closed as soon as control returns to the loop. */
static void doom(conn *c)
{
    if (c->doomed) return;
    c->doomed = 1;
    event_active(c->reaper, EV_READ, 0);
}

static void on_event(struct bufferevent *bev, short what, void *arg);

static void on_flushed(struct bufferevent *bev, void *arg)
{
    (void)bev;
    doom(arg);
}

/* Stops reading from c and closes it once its output is sent (so a last
 * error event reaches the client). */
static void close_after_flush(conn *c)
{
    bufferevent_disable(c->bev, EV_READ);
    if (evbuffer_get_length(bufferevent_get_output(c->bev)) == 0) doom(c);
    else bufferevent_setcb(c->bev, NULL, on_flushed, on_event, c); /* write cb: output empty */
}

static void send_text(conn *c, const char *text)
{
    if (c->doomed || !text) return;
    struct evbuffer *out = bufferevent_get_output(c->bev);
    evbuffer_add(out, text, strlen(text));
    if (evbuffer_get_length(out) > (size_t)c->t->s->cfg.max_output_bytes) {
        mp_log(MP_LOG_WARN, "tcp %s: %zu bytes unsent (limit %ld): dropping the connection", c->peer,
               evbuffer_get_length(out), c->t->s->cfg.max_output_bytes);
        doom(c);
    }
}

static void send_error(conn *c, const char *id, int code, const char *msg)
{
    char *e = mp_proto_event_error(id, -1, code, msg);
    send_text(c, e);
    free(e);
}

static void deliver(mp_sink *k, mp_job *j, const mp_msg *m)
{
    conn *c = k->owner;
    if (m->text) send_text(c, m->text);
    else send_error(c, j->id, MP_ENOMEM, "out of memory writing the result");
}

static const mp_sink_ops tcp_sink = {deliver};

static void reply(conn *c, const char *id, const char *event, const char *members)
{
    char *e = mp_proto_event_reply(id, event, members);
    send_text(c, e);
    free(e);
}

static void handle_hello(conn *c, const mp_proto_request *r)
{
    const char *want = c->t->s->cfg.auth_token;
    if (!want[0] || mp_tcp_token_equal(r->token, want)) {
        c->authed = 1;
        reply(c, r->id, "hello", "{\"ok\":true}");
        return;
    }
    send_error(c, r->id, MP_EAUTH, "wrong token");
    if (++c->auth_failures >= 3) close_after_flush(c);
}

static void handle_line(conn *c, const char *line, size_t len)
{
    mp_srv *s = c->t->s;
    mp_proto_limits lim = {(size_t)s->cfg.max_layers, s->cfg.max_deadline_ms};
    mp_proto_request *r;
    mp_error err;
    char id[MP_PROTO_MAX_ID + 1];
    atomic_fetch_add(&s->metrics.requests_tcp, 1);
    int rc = mp_proto_request_parse(line, len, &lim, &r, id, &err);
    if (rc != MP_OK) {
        send_error(c, id, rc, err.msg);
        return;
    }
    if (s->cfg.auth_token[0] && !c->authed && r->op != MP_OP_HELLO) {
        send_error(c, r->id, MP_EAUTH, "send {\"op\":\"hello\",\"token\":...} first");
    } else if (r->op == MP_OP_HELLO) {
        handle_hello(c, r);
    } else if (r->op == MP_OP_PING) {
        reply(c, r->id, "pong", "{}");
    } else if (r->op == MP_OP_STATS) {
        char *st = mp_srv_stats_json(s);
        reply(c, r->id, "stats", st);
        free(st);
    } else if (r->op == MP_OP_CANCEL) {
        size_t n = mp_srv_cancel(s, &c->sink, r->target);
        char members[MP_PROTO_MAX_ID + 64];
        snprintf(members, sizeof members, "{\"target\":%s,\"jobs\":%zu}", r->target, n);
        if (n) reply(c, r->id, "canceled", members);
        else send_error(c, r->id, MP_ENOTFOUND, "no job of this connection has that id");
    } else {
        mp_srv_submit(s, &c->sink, r, MP_JOB_EVENTS);
    }
    mp_proto_request_free(r);
}

static void on_read(struct bufferevent *bev, void *arg)
{
    conn *c = arg;
    struct evbuffer *in = bufferevent_get_input(bev);
    size_t max = (size_t)c->t->s->cfg.max_request_bytes;
    c->last_active = mp_srv_now_ns();
    while (!c->doomed) {
        size_t have = evbuffer_get_length(in), eol = 0;
        if (have == 0) {
            c->partial_since = 0;
            break;
        }
        struct evbuffer_ptr p = evbuffer_search_eol(in, NULL, &eol, EVBUFFER_EOL_LF);
        if (p.pos < 0) { /* no full line yet */
            if (c->discarding || have > max) {
                if (!c->discarding) {
                    char msg[128];
                    snprintf(msg, sizeof msg, "request line longer than %zu bytes; skipped", max);
                    send_error(c, "null", MP_ETOOLARGE, msg);
                }
                c->discarding = 1;
                evbuffer_drain(in, have);
                c->partial_since = 0;
            } else {
                c->partial_since = c->last_active; /* a started line: progress now */
            }
            break;
        }
        size_t n = (size_t)p.pos;
        if (c->discarding || n > max) {
            if (!c->discarding) {
                char msg[128];
                snprintf(msg, sizeof msg, "request line longer than %zu bytes; skipped", max);
                send_error(c, "null", MP_ETOOLARGE, msg);
            }
            evbuffer_drain(in, n + eol);
            c->discarding = 0;
            continue;
        }
        char *line = malloc(n + 1);
        if (!line) {
            send_error(c, "null", MP_ENOMEM, "out of memory reading the request");
            evbuffer_drain(in, n + eol);
            continue;
        }
        evbuffer_remove(in, line, n);
        evbuffer_drain(in, eol);
        line[n] = 0;
        while (n && line[n - 1] == '\r') line[--n] = 0;
        if (n) handle_line(c, line, n);
        free(line);
        c->partial_since = 0;
    }
}

static void on_event(struct bufferevent *bev, short what, void *arg)
{
    (void)bev;
    conn *c = arg;
    if (what & (BEV_EVENT_EOF | BEV_EVENT_ERROR)) {
        mp_log(MP_LOG_DEBUG, "tcp %s: %s", c->peer, what & BEV_EVENT_EOF ? "client closed" : "socket error");
        close_conn(c);
    }
}

static void on_accept(struct evconnlistener *lis, evutil_socket_t fd, struct sockaddr *sa, int salen, void *arg)
{
    (void)lis, (void)salen;
    mp_tcp *t = arg;
    mp_srv *s = t->s;
    if (atomic_load(&s->metrics.tcp_open) >= s->cfg.max_connections) {
        char *e = mp_proto_event_error("null", -1, MP_ETOOLARGE, "too many connections; try later");
        if (e) {
            ssize_t w = send(fd, e, strlen(e), MSG_NOSIGNAL);
            (void)w;
        }
        free(e);
        evutil_closesocket(fd);
        atomic_fetch_add(&s->metrics.tcp_refused, 1);
        return;
    }
    conn *c = calloc(1, sizeof *c);
    struct bufferevent *bev = c ? bufferevent_socket_new(s->base, fd, BEV_OPT_CLOSE_ON_FREE) : NULL;
    struct event *reaper = c ? event_new(s->base, -1, 0, on_reap, c) : NULL;
    if (!c || !bev || !reaper) {
        if (bev) bufferevent_free(bev);
        else evutil_closesocket(fd);
        if (reaper) event_free(reaper);
        free(c);
        mp_log(MP_LOG_ERROR, "out of memory accepting a connection");
        return;
    }
    c->t = t, c->bev = bev, c->reaper = reaper;
    c->last_active = mp_srv_now_ns();
    if (sa->sa_family == AF_INET) {
        struct sockaddr_in *in = (struct sockaddr_in *)sa;
        char ip[INET_ADDRSTRLEN];
        inet_ntop(AF_INET, &in->sin_addr, ip, sizeof ip);
        snprintf(c->peer, sizeof c->peer, "%s:%d", ip, ntohs(in->sin_port));
    } else {
        snprintf(c->peer, sizeof c->peer, "fd%d", (int)fd);
    }
    mp_sink_open(s, &c->sink, &tcp_sink, c);
    c->next = t->conns;
    if (t->conns) t->conns->prev = c;
    t->conns = c;
    atomic_fetch_add(&s->metrics.tcp_open, 1);
    atomic_fetch_add(&s->metrics.tcp_total, 1);
    bufferevent_setcb(bev, on_read, NULL, on_event, c);
    bufferevent_enable(bev, EV_READ | EV_WRITE);
    mp_log(MP_LOG_DEBUG, "tcp %s connected", c->peer);
}

/* Every 250 ms: stalled lines and idle connections. */
static void on_sweep(evutil_socket_t fd, short what, void *arg)
{
    (void)fd, (void)what;
    mp_tcp *t = arg;
    int64_t now = mp_srv_now_ns(), rt = (int64_t)t->s->cfg.read_timeout_ms * 1000000,
            it = (int64_t)t->s->cfg.idle_timeout_ms * 1000000;
    for (conn *c = t->conns; c; c = c->next) {
        if (c->doomed) continue;
        if (c->partial_since && now - c->partial_since > rt) {
            char msg[128];
            snprintf(msg, sizeof msg, "request line incomplete, no data for %ld ms; closing", t->s->cfg.read_timeout_ms);
            send_error(c, "null", MP_ETIMEOUT, msg);
            mp_log(MP_LOG_INFO, "tcp %s: %s", c->peer, msg);
            c->partial_since = 0;
            close_after_flush(c);
        } else if (c->sink.njobs == 0 && now - c->last_active > it &&
                   evbuffer_get_length(bufferevent_get_output(c->bev)) == 0) {
            mp_log(MP_LOG_INFO, "tcp %s: idle for %ld ms; closing", c->peer, t->s->cfg.idle_timeout_ms);
            doom(c);
        }
    }
}

mp_tcp *mp_tcp_start(mp_srv *s, const char *hostport, int *port)
{
    struct sockaddr_storage ss;
    int len;
    if (mp_tcp_parse_addr(hostport, &ss, &len)) {
        mp_log(MP_LOG_ERROR, "tcp: cannot parse address '%s' (HOST:PORT)", hostport);
        return NULL;
    }
    mp_tcp *t = calloc(1, sizeof *t);
    if (!t) return NULL;
    t->s = s;
    t->lis = evconnlistener_new_bind(s->base, on_accept, t, LEV_OPT_REUSEABLE | LEV_OPT_CLOSE_ON_FREE, 512,
                                     (struct sockaddr *)&ss, len);
    if (!t->lis) {
        mp_log(MP_LOG_ERROR, "tcp: cannot listen on %s", hostport);
        free(t);
        return NULL;
    }
    struct sockaddr_storage got;
    socklen_t gl = sizeof got;
    getsockname(evconnlistener_get_fd(t->lis), (struct sockaddr *)&got, &gl);
    *port = ntohs(got.ss_family == AF_INET6 ? ((struct sockaddr_in6 *)&got)->sin6_port
                                            : ((struct sockaddr_in *)&got)->sin_port);
    t->sweep = event_new(s->base, -1, EV_PERSIST, on_sweep, t);
    struct timeval tv = {0, 250000};
    event_add(t->sweep, &tv);
    return t;
}

void mp_tcp_stop_accepting(mp_tcp *t)
{
    if (t && t->lis) evconnlistener_disable(t->lis);
}

size_t mp_tcp_pending(mp_tcp *t)
{
    size_t n = 0;
    for (conn *c = t ? t->conns : NULL; c; c = c->next) n += evbuffer_get_length(bufferevent_get_output(c->bev));
    return n;
}

void mp_tcp_free(mp_tcp *t)
{
    if (!t) return;
    while (t->conns) close_conn(t->conns);
    if (t->sweep) event_free(t->sweep);
    if (t->lis) evconnlistener_free(t->lis);
    free(t);
}
