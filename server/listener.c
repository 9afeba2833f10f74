/*
 * listener.c - accepting connections under the listener's cap (conn.h):
 * a newcomer to a full listener takes the slot of the connection that
 * made progress longest ago and does nothing useful, or gets the front
 * end's refusal; running out of descriptors pauses the listener.  And the
 * registry of every listener's connections: the periodic sweep and the
 * budget across them (conn.c reaches it through mp_conns.enforce, so the
 * files do not take from each other both ways).
 */
#define _POSIX_C_SOURCE 200809L
#include "conn_private.h"

#include <arpa/inet.h>
#include <errno.h>
#include <event2/event.h>
#include <event2/listener.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "addr.h"
#include "log.h"

/* The connection to close for a newcomer when l is full: no job, not
 * already closing, the one that made progress longest ago. */
static mp_conn *victim(mp_listener *l)
{
    mp_conn *v = NULL;
    for (mp_conn *c = l->conns; c; c = c->next) {
        if (c->lingering && !c->doomed) return c;
        if (c->closing || (l->ops->busy && l->ops->busy(c))) continue;
        if (!v || c->last_progress < v->last_progress) v = c;
    }
    return v;
}

static void peer_name(const struct sockaddr *sa, int fd, char *out, size_t n)
{
    char ip[INET6_ADDRSTRLEN];
    if (sa->sa_family == AF_INET) {
        const struct sockaddr_in *in = (const struct sockaddr_in *)sa;
        inet_ntop(AF_INET, &in->sin_addr, ip, sizeof ip);
        snprintf(out, n, "%s:%d", ip, ntohs(in->sin_port));
    } else if (sa->sa_family == AF_INET6) {
        const struct sockaddr_in6 *in = (const struct sockaddr_in6 *)sa;
        inet_ntop(AF_INET6, &in->sin6_addr, ip, sizeof ip);
        snprintf(out, n, "[%s]:%d", ip, ntohs(in->sin6_port));
    } else {
        snprintf(out, n, "fd%d", fd);
    }
}

static void on_accept(struct evconnlistener *lis, evutil_socket_t fd, struct sockaddr *sa, int salen, void *arg)
{
    (void)lis, (void)salen;
    mp_listener *l = arg;
    mp_srv *s = l->g->s;
    int one = 1; /* events are small lines: each goes out at once, not after the ACK of the one before (Nagle) */
    if (sa && sa->sa_family != AF_UNIX) setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    if (l->open >= l->max) {
        mp_conn *v = victim(l);
        if (!v) {
            if (l->ops->refuse) l->ops->refuse(fd, l->arg);
            evutil_closesocket(fd);
            return;
        }
        mp_log(MP_LOG_INFO, "%s %s: closed to let a new client in (%ld connections, the most)", l->ops->name, v->peer,
               l->open);
        atomic_fetch_add(&s->metrics.conn_evicted, 1);
        mp__conn_free(v); /* now: its slot is needed */
    }
    char peer[64];
    peer_name(sa, fd, peer, sizeof peer);
    mp__conn_new(l, fd, peer);
}

static void on_resume(evutil_socket_t fd, short what, void *arg)
{
    (void)fd, (void)what;
    mp_listener *l = arg;
    evconnlistener_enable(l->lis);
}

/* accept() failed: out of descriptors pauses the listener and drops the
 * connection waiting (with the spare descriptor), so that the loop does
 * not spin on a listener that stays readable. */
static void on_accept_error(struct evconnlistener *lis, void *arg)
{
    mp_listener *l = arg;
    int e = EVUTIL_SOCKET_ERROR();
    if (e != EMFILE && e != ENFILE) {
        mp_log(MP_LOG_WARN, "%s: accept failed: %s", l->ops->name, strerror(e));
        return;
    }
    mp_conns *g = l->g;
    if (g->spare >= 0) {
        close(g->spare);
        int fd = accept(evconnlistener_get_fd(lis), NULL, NULL);
        if (fd >= 0) close(fd);
        g->spare = open("/dev/null", O_RDONLY | O_CLOEXEC);
    }
    if (!l->dropped) l->last_report = mp_now_ns();
    l->dropped++;
    atomic_fetch_add(&g->s->metrics.accept_emfile, 1);
    evconnlistener_disable(lis);
    struct timeval tv = {0, MP_CONN_EMFILE_PAUSE_MS * 1000};
    event_add(l->resume, &tv);
}

mp_listener *mp_listen(mp_conns *g, const char *hostport, long max, const mp_conn_ops *ops, void *arg, int *port)
{
    mp_addr a;
    char msg[256];
    if (mp_addr_parse(hostport, &a, msg, sizeof msg)) {
        mp_log(MP_LOG_ERROR, "%s: %s", ops->name, msg);
        return NULL;
    }
    mp_listener *l = calloc(1, sizeof *l);
    if (!l) return NULL;
    l->g = g, l->ops = ops, l->arg = arg, l->max = max;
    l->lis = evconnlistener_new_bind(g->s->base, on_accept, l, LEV_OPT_REUSEABLE | LEV_OPT_CLOSE_ON_FREE, 512,
                                     (struct sockaddr *)&a.ss, (int)a.len);
    l->resume = event_new(g->s->base, -1, 0, on_resume, l);
    if (!l->lis || !l->resume) {
        mp_log(MP_LOG_ERROR, "%s: cannot listen on %s: %s", ops->name, hostport, strerror(errno));
        if (l->lis) evconnlistener_free(l->lis);
        if (l->resume) event_free(l->resume);
        free(l);
        return NULL;
    }
    evconnlistener_set_error_cb(l->lis, on_accept_error);
    struct sockaddr_storage got;
    socklen_t gl = sizeof got;
    getsockname(evconnlistener_get_fd(l->lis), (struct sockaddr *)&got, &gl);
    *port = ntohs(got.ss_family == AF_INET6 ? ((struct sockaddr_in6 *)&got)->sin6_port
                                            : ((struct sockaddr_in *)&got)->sin_port);
    l->next = g->ls;
    g->ls = l;
    return l;
}

void mp_listener_disable(mp_listener *l)
{
    if (l && l->lis) evconnlistener_disable(l->lis), event_del(l->resume);
}

long mp_listener_open(const mp_listener *l)
{
    return l ? l->open : 0;
}

static void listener_free(mp_listener *l)
{
    while (l->conns) mp__conn_free(l->conns);
    evconnlistener_free(l->lis);
    event_free(l->resume);
    free(l);
}

/* --- the registry: every listener's connections, their sweep and the
 * budget (max_buffered_bytes) across them --- */

/* What every connection holds (srv.h's held hook). */
static size_t held_total(void *user)
{
    mp_conns *g = user;
    size_t total = 0;
    for (mp_listener *l = g->ls; l; l = l->next)
        for (mp_conn *c = l->conns; c; c = c->next)
            if (!c->doomed) total += mp__conn_held(c);
    atomic_store(&g->s->budget.held, total);
    return total;
}

/* Past the global budget: the connections holding the most go first. */
static void enforce_budget(mp_conns *g)
{
    size_t total = held_total(g), budget = (size_t)g->s->cfg.max_buffered_bytes;
    while (total > budget) {
        mp_conn *worst = NULL;
        for (mp_listener *l = g->ls; l; l = l->next)
            for (mp_conn *c = l->conns; c; c = c->next)
                if (!c->doomed && (!worst || mp__conn_held(c) > mp__conn_held(worst))) worst = c;
        if (!worst) break;
        size_t b = mp__conn_held(worst);
        mp_log(MP_LOG_WARN, "%s %s: %zu bytes buffered, all connections %zu (budget %zu): dropping it",
               worst->l->ops->name, worst->peer, b, total, budget);
        atomic_fetch_add(&g->s->metrics.conn_shed, 1);
        char why[200];
        snprintf(why, sizeof why, "shed: this connection held %zu MB of the daemon's %zu MB budget (max_buffered_bytes), "
                 "all connections %zu MB; retry with less at once", b >> 20, budget >> 20, total >> 20);
        if (worst->l->ops->shed && !worst->closing) worst->l->ops->shed(worst, why);
        else mp_conn_close(worst);
        if (!worst->doomed && mp__conn_held(worst) >= b) mp_conn_close(worst); /* (it still holds it all) */
        total -= b;
    }
}

static void on_sweep(evutil_socket_t fd, short what, void *arg)
{
    (void)fd, (void)what;
    mp_conns *g = arg;
    int64_t now = mp_now_ns();
    for (mp_listener *l = g->ls; l; l = l->next) {
        for (mp_conn *c = l->conns; c; c = c->next)
            if (!c->doomed) mp__conn_sweep(c, now);
        if (l->dropped && now - l->last_report > 1000000000LL) {
            mp_log(MP_LOG_WARN, "%s: out of file descriptors: %ld connections dropped in the last %.1f s",
                   l->ops->name, l->dropped, (double)(now - l->last_report) / 1e9);
            l->dropped = 0, l->last_report = now;
        }
    }
    enforce_budget(g);
}

void mp_conn_grew(mp_conn *c)
{
    if (!c->doomed && held_total(c->g) > (size_t)c->g->s->cfg.max_buffered_bytes)
        event_active(c->g->sweep, EV_TIMEOUT, 0); /* (shed at the next turn, outside the caller's callbacks) */
}

mp_conns *mp_conns_new(mp_srv *s)
{
    mp_conns *g = calloc(1, sizeof *g);
    if (!g) return NULL;
    g->s = s, g->enforce = enforce_budget;
    g->auth = mp_auth_new();
    g->spare = open("/dev/null", O_RDONLY | O_CLOEXEC);
    g->sweep = event_new(s->base, -1, EV_PERSIST, on_sweep, g);
    if (!g->sweep || !g->auth) {
        if (g->sweep) event_free(g->sweep);
        mp_auth_free(g->auth);
        free(g);
        return NULL;
    }
    struct timeval tv = {0, 250000};
    if (event_add(g->sweep, &tv) != 0) {
        event_free(g->sweep);
        mp_auth_free(g->auth);
        free(g);
        return NULL;
    }
    s->held = held_total, s->held_user = g;
    return g;
}

size_t mp_conns_unsent(const mp_conns *g)
{
    size_t n = 0;
    for (const mp_listener *l = g ? g->ls : NULL; l; l = l->next)
        for (const mp_conn *c = l->conns; c; c = c->next) n += mp__conn_unsent(c);
    return n;
}

void mp_conns_free(mp_conns *g)
{
    if (!g) return;
    g->s->held = NULL, g->s->held_user = NULL;
    while (g->ls) {
        mp_listener *l = g->ls;
        g->ls = l->next;
        listener_free(l);
    }
    mp_auth_free(g->auth);
    event_free(g->sweep);
    if (g->spare >= 0) close(g->spare);
    free(g);
}
