/*
 * conn.c - a connection's life under the daemon's limits (conn.h): opening,
 * reading and writing with backpressure, requests and their deadlines,
 * the periodic sweep, the global budget, closing.  listener.c accepts.
 */
#define _POSIX_C_SOURCE 200809L
#include "conn_private.h"

#include <event2/buffer.h>
#include <event2/bufferevent.h>
#include <event2/event.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "log.h"
#include "proxy.h"

/* --- closing --- */

void mp__conn_free(mp_conn *c)
{
    mp_listener *l = c->l;
    if (l->ops->close) l->ops->close(c);
    if (c->prev) c->prev->next = c->next;
    else l->conns = c->next;
    if (c->next) c->next->prev = c->prev;
    l->open--;
    bufferevent_free(c->bev);
    event_free(c->reaper);
    event_free(c->kick);
    mp_log(MP_LOG_INFO, "%s %s closed after %.1f s: %llu bytes in, %llu out", l->ops->name, c->peer,
           (double)(mp_now_ns() - c->opened) / 1e9, (unsigned long long)c->in_total, (unsigned long long)c->out_queued);
    free(c);
}

static void on_reap(evutil_socket_t fd, short what, void *arg)
{
    (void)fd, (void)what;
    mp__conn_free(arg);
}

void mp_conn_close(mp_conn *c)
{
    if (c->doomed) return;
    c->doomed = c->closing = 1;
    bufferevent_disable(c->bev, EV_READ);
    event_active(c->reaper, EV_READ, 0);
}

size_t mp__conn_unsent(const mp_conn *c)
{
    return evbuffer_get_length(bufferevent_get_output(c->bev));
}

size_t mp__conn_held(const mp_conn *c)
{
    size_t front = c->l->ops->held && c->user ? c->l->ops->held(c) : 0;
    return mp__conn_unsent(c) + evbuffer_get_length(bufferevent_get_input(c->bev)) + front;
}

/* Everything queued is sent: a lingering close (as nginx's) rather than
 * close(), which would answer input still unread with a reset that can
 * destroy the replies on their way.  The write side is shut down, input is
 * read and thrown away until the peer closes or MP_CONN_LINGER_MS pass. */
static void linger(mp_conn *c)
{
    if (c->doomed || c->lingering) return;
    if (c->eof) {
        mp_conn_close(c);
        return;
    }
    c->lingering = 1;
    c->linger_until = mp_now_ns() + (int64_t)MP_CONN_LINGER_MS * 1000000;
    struct evbuffer *in = bufferevent_get_input(c->bev);
    evbuffer_drain(in, evbuffer_get_length(in));
    shutdown(bufferevent_getfd(c->bev), SHUT_WR);
    bufferevent_setwatermark(c->bev, EV_READ, 0, 0);
    bufferevent_enable(c->bev, EV_READ);
}

void mp_conn_close_after_flush(mp_conn *c)
{
    if (c->closing) return;
    c->closing = 1;
    bufferevent_disable(c->bev, EV_READ);
    bufferevent_setwatermark(c->bev, EV_WRITE, 0, 0);
    if (mp__conn_unsent(c) == 0) linger(c);
}

int mp_conn_closing(const mp_conn *c)
{
    return c->closing;
}

int mp_conn_ready(const mp_conn *c)
{
    return !c->closing && !c->paused && !c->held;
}

/* --- limits --- */

static int preauth(const mp_conn *c)
{
    return !c->authed && c->g->s->cfg.auth_token[0];
}

void mp_conn_send(mp_conn *c, const void *p, size_t n)
{
    if (c->doomed) return;
    struct evbuffer *out = bufferevent_get_output(c->bev);
    if (evbuffer_add(out, p, n) != 0) { /* the peer would get a stream with a hole: better none */
        mp_log(MP_LOG_ERROR, "%s %s: out of memory queueing %zu bytes: closing", c->l->ops->name, c->peer, n);
        atomic_fetch_add(&c->g->s->metrics.conn_shed, 1);
        mp_conn_close(c);
        return;
    }
    c->out_queued += n;
    size_t len = evbuffer_get_length(out);
    size_t cap = preauth(c) ? MP_CONN_PREAUTH_BYTES : (size_t)c->g->s->cfg.max_output_bytes;
    if (len > cap) {
        mp_log(MP_LOG_WARN, "%s %s: %zu bytes unsent (limit %zu%s): dropping the connection", c->l->ops->name,
               c->peer, len, cap, preauth(c) ? ", not authenticated" : "");
        atomic_fetch_add(&c->g->s->metrics.conn_shed, 1);
        mp_conn_close(c);
        return;
    }
    if (len > MP_CONN_HIGH_WATER && !c->paused && !c->closing) { /* stop reading until it drains */
        c->paused = 1;
        bufferevent_disable(c->bev, EV_READ);
        bufferevent_setwatermark(c->bev, EV_WRITE, MP_CONN_LOW_WATER, 0);
        c->g->enforce(c->g); /* (the registry's budget: listener.c) */
    }
}

/* --- reading and writing --- */

static void parse(mp_conn *c)
{
    if (c->closing || c->paused || c->held) return;
    c->l->ops->data(c);
    if (!c->doomed) c->in_seen = evbuffer_get_length(bufferevent_get_input(c->bev));
}

static void on_kick(evutil_socket_t fd, short what, void *arg)
{
    (void)fd, (void)what;
    parse(arg);
}

/* A PROXY v2 header at the start of c's input (proxy.h): read, and the
 * client's address becomes c's peer.  1 when the input is c's own now, 0
 * while the header is incomplete, -1 when c was closed (malformed). */
static int proxy_header(mp_conn *c)
{
    struct evbuffer *in = bufferevent_get_input(c->bev);
    size_t n = evbuffer_get_length(in);
    unsigned char buf[MP_PROXY_MAX];
    char was[64];
    size_t k = evbuffer_copyout(in, buf, n < sizeof buf ? n : sizeof buf) < 0 ? 0 : (n < sizeof buf ? n : sizeof buf);
    snprintf(was, sizeof was, "%s", c->peer);
    int got = mp_proxy_parse(buf, k, c->peer, sizeof c->peer);
    if (got == 0) return 0;
    c->proxy = 0;
    if (got == -2) {
        mp_log(MP_LOG_WARN, "%s %s: a malformed PROXY protocol header; closing", c->l->ops->name, c->peer);
        mp_conn_close(c);
        return -1;
    }
    if (got > 0) {
        evbuffer_drain(in, (size_t)got);
        c->in_seen = evbuffer_get_length(in);
        mp_log(MP_LOG_DEBUG, "%s %s: PROXY header from %s", c->l->ops->name, c->peer, was);
    }
    return 1;
}

static void on_read(struct bufferevent *bev, void *arg)
{
    mp_conn *c = arg;
    size_t len = evbuffer_get_length(bufferevent_get_input(bev));
    int64_t now = mp_now_ns();
    if (c->lingering) {
        evbuffer_drain(bufferevent_get_input(bev), len);
        return;
    }
    if (len > c->in_seen) c->in_total += len - c->in_seen, c->last_progress = now;
    c->in_seen = len;
    c->last_active = now;
    if (c->proxy && proxy_header(c) <= 0) return; /* (waiting for it, or closed) */
    if (preauth(c) && len > MP_CONN_PREAUTH_BYTES) {
        mp_log(MP_LOG_INFO, "%s %s: %zu bytes before authenticating; closing", c->l->ops->name, c->peer, len);
        mp_conn_close(c);
        return;
    }
    parse(c);
    if (!c->doomed && mp__conn_held(c) > MP_CONN_HIGH_WATER) c->g->enforce(c->g); /* (the registry's budget: listener.c) */
}

static void on_write(struct bufferevent *bev, void *arg)
{
    (void)bev;
    mp_conn *c = arg;
    c->last_active = c->write_progress = mp_now_ns();
    if (c->closing) {
        if (mp__conn_unsent(c) == 0) linger(c);
        return;
    }
    if (c->paused && mp__conn_unsent(c) <= MP_CONN_LOW_WATER) {
        c->paused = 0;
        bufferevent_setwatermark(c->bev, EV_WRITE, 0, 0);
        if (!c->eof) bufferevent_enable(c->bev, EV_READ);
        event_active(c->kick, EV_READ, 0); /* what is already buffered */
    }
}

static void on_event(struct bufferevent *bev, short what, void *arg)
{
    (void)bev;
    mp_conn *c = arg;
    if (what & BEV_EVENT_ERROR) {
        mp_log(MP_LOG_DEBUG, "%s %s: socket error", c->l->ops->name, c->peer);
        mp_conn_close(c);
    } else if ((what & BEV_EVENT_EOF) && c->lingering) {
        mp_conn_close(c);
    } else if (what & BEV_EVENT_EOF) {
        mp_log(MP_LOG_DEBUG, "%s %s: the client shut down its side", c->l->ops->name, c->peer);
        c->eof = 1;
        if (c->l->ops->eof) c->l->ops->eof(c);
        else mp_conn_close(c);
    }
}

/* --- requests --- */

void mp_conn_begin(mp_conn *c)
{
    if (c->since) return;
    c->since = mp_now_ns();
    c->in_at_begin = c->in_total - evbuffer_get_length(bufferevent_get_input(c->bev));
}

void mp_conn_end(mp_conn *c)
{
    c->since = 0;
    c->last_active = c->last_progress = mp_now_ns();
}

void mp_conn_hold(mp_conn *c, int hold)
{
    c->held = hold;
    if (!hold && !c->doomed) event_active(c->kick, EV_READ, 0);
}

void mp_conn_authed(mp_conn *c)
{
    c->authed = 1;
}

int mp_conn_auth_blocked(mp_conn *c)
{
    return mp_auth_blocked(c->g->auth, c->peer, mp_now_ns());
}

void mp_conn_auth_failed(mp_conn *c)
{
    mp_auth_failed(c->g->auth, c->peer, mp_now_ns());
}

/* --- the periodic sweep: deadlines, idle and stuck connections --- */

void mp__conn_sweep(mp_conn *c, int64_t now)
{
    const mp_srv_config *cfg = &c->g->s->cfg;
    size_t out = mp__conn_unsent(c);
    uint64_t written = c->out_queued - out;
    if (out == 0 || written > c->out_written) c->write_progress = now, c->out_written = written;
    if (out && now - c->write_progress > (int64_t)cfg->write_timeout_ms * 1000000) {
        mp_log(MP_LOG_INFO, "%s %s: %zu bytes unsent and none taken for %ld ms; closing", c->l->ops->name, c->peer,
               out, cfg->write_timeout_ms);
        atomic_fetch_add(&c->g->s->metrics.conn_timeouts, 1);
        mp_conn_close(c);
        return;
    }
    if (c->lingering && now > c->linger_until) mp_conn_close(c);
    if (c->closing) return;
    if (c->since) {
        uint64_t got = c->in_total - c->in_at_begin;
        long allowed = cfg->read_timeout_ms + (long)(got >> 20) * 1000;
        if (now - c->since > (int64_t)allowed * 1000000) {
            c->since = 0;
            atomic_fetch_add(&c->g->s->metrics.conn_timeouts, 1);
            mp_log(MP_LOG_INFO, "%s %s: request incomplete after %ld ms; closing", c->l->ops->name, c->peer,
                   allowed);
            if (c->l->ops->timeout) c->l->ops->timeout(c, allowed);
            mp_conn_close_after_flush(c);
        }
        return;
    }
    int busy = c->l->ops->busy && c->l->ops->busy(c);
    if (!busy && out == 0 && now - c->last_active > (int64_t)cfg->idle_timeout_ms * 1000000) {
        mp_log(MP_LOG_INFO, "%s %s: idle for %ld ms; closing", c->l->ops->name, c->peer, cfg->idle_timeout_ms);
        mp_conn_close(c);
    }
}

/* --- opening --- */

mp_conn *mp__conn_new(mp_listener *l, evutil_socket_t fd, const char *peer)
{
    mp_srv *s = l->g->s;
    mp_conn *c = calloc(1, sizeof *c);
    struct bufferevent *bev = c ? bufferevent_socket_new(s->base, fd, BEV_OPT_CLOSE_ON_FREE) : NULL;
    if (c) c->reaper = event_new(s->base, -1, 0, on_reap, c), c->kick = event_new(s->base, -1, 0, on_kick, c);
    if (!c || !bev || !c->reaper || !c->kick) {
        if (bev) bufferevent_free(bev);
        else evutil_closesocket(fd);
        if (c && c->reaper) event_free(c->reaper);
        if (c && c->kick) event_free(c->kick);
        free(c);
        mp_log(MP_LOG_ERROR, "out of memory accepting a connection");
        return NULL;
    }
    c->g = l->g, c->l = l, c->bev = bev;
    c->opened = c->last_active = c->last_progress = c->write_progress = mp_now_ns();
    c->authed = !s->cfg.auth_token[0];
    snprintf(c->peer, sizeof c->peer, "%s", peer);
    c->proxy = s->cfg.proxy_from[0] && mp_proxy_trusted(s->cfg.proxy_from, peer);
    c->next = l->conns;
    if (l->conns) l->conns->prev = c;
    l->conns = c;
    l->open++;
    bufferevent_setcb(bev, on_read, on_write, on_event, c);
    int bad = bufferevent_enable(bev, EV_READ | EV_WRITE) != 0;
    mp_log(MP_LOG_INFO, "%s %s connected", l->ops->name, c->peer);
    if (bad || l->ops->open(c) != 0) mp_conn_close(c);
    return c;
}


struct evbuffer *mp_conn_input(mp_conn *c)
{
    return bufferevent_get_input(c->bev);
}

int mp_conn_fd(const mp_conn *c)
{
    return (int)bufferevent_getfd(c->bev);
}

const char *mp_conn_peer(const mp_conn *c)
{
    return c->peer;
}

void *mp_conn_user(const mp_conn *c)
{
    return c->user;
}

void mp_conn_set_user(mp_conn *c, void *user)
{
    c->user = user;
}

void *mp_conn_arg(const mp_conn *c)
{
    return c->l->arg;
}

mp_srv *mp_conn_srv(const mp_conn *c)
{
    return c->g->s;
}
