/*
 * tcp.c - the JSON-lines front end on conn.c's connections (tcp.h).
 */
#define _POSIX_C_SOURCE 200809L
#include "tcp.h"

#include <event2/buffer.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>

#include "conn.h"
#include "events.h"
#include "auth.h"
#include "log.h"
#include "parser.h"

/* One JSON-lines client. */
typedef struct tconn {
    mp_sink sink;            /* first: the sink's owner is the tconn */
    mp_conn *c;
    int discarding;          /* skipping the rest of a too-long line */
    int authed, auth_failures;
    int eof;                 /* the client shut its side: close when its jobs are done */
    size_t scanned;          /* input bytes already searched for a newline */
    mp_parse *parsing;       /* a large line on the parser thread: input held */
    size_t handed;           /* its bytes (counted in the budget) */
} tconn;

struct mp_tcp {
    mp_srv *s;
    mp_listener *l;
};

static void send_text(tconn *t, const char *text)
{
    if (text) mp_conn_send(t->c, text, strlen(text));
}

static void send_error(tconn *t, const char *id, int code, const char *msg)
{
    mp_log(MP_LOG_INFO, "tcp peer=%s job=%s status=rejected code=%s: %s", mp_conn_peer(t->c), id, mp_proto_code_name(code),
           msg);
    char *e = mp_proto_event_error(id, -1, code, msg);
    send_text(t, e);
    free(e);
}

/* A client that shut its side is closed once nothing of it is pending. */
static void close_if_done(tconn *t)
{
    if (t->eof && t->sink.njobs == 0 && !t->parsing) mp_conn_close_after_flush(t->c);
}

static void deliver(mp_sink *k, mp_job *j, const mp_msg *m)
{
    tconn *t = k->owner;
    if (m->text) send_text(t, m->text);
    else send_error(t, j->id, MP_ENOMEM, "out of memory writing the result");
    if (m->terminal) close_if_done(t);
}

static const mp_sink_ops tcp_sink = {deliver, NULL};

static void reply(tconn *t, const char *id, const char *event, const char *members)
{
    char *e = mp_proto_event_reply(id, event, members);
    send_text(t, e);
    free(e);
}

/* {"op":"hello"}: the right token is always taken; three wrong ones close
 * the connection, whatever else it has sent, and an address with too many
 * lately has its connection closed at the first. */
static void handle_hello(tconn *t, const mp_proto_request *r)
{
    const char *want = mp_conn_srv(t->c)->cfg.auth_token;
    if (!want[0] || mp_auth_token_equal(r->token, want)) {
        t->authed = 1;
        mp_conn_authed(t->c);
        reply(t, r->id, "hello", "{\"ok\":true}");
        return;
    }
    int blocked = mp_conn_auth_blocked(t->c);
    mp_conn_auth_failed(t->c);
    send_error(t, r->id, MP_EAUTH, blocked ? "wrong token; too many from this address: closing" : "wrong token");
    if (blocked || ++t->auth_failures >= 3) mp_conn_close_after_flush(t->c);
}

/* A parsed request line (rc, and r or the error). */
static void handle_request(tconn *t, int rc, mp_proto_request *r, const char *id, const mp_error *err)
{
    mp_srv *s = mp_conn_srv(t->c);
    if (rc != MP_OK) {
        send_error(t, id, rc, err->msg);
        return;
    }
    if (r->op == MP_OP_HELLO) {
        handle_hello(t, r);
    } else if (r->op == MP_OP_PING) { /* (before the token too: a balancer's health check, which says nothing) */
        reply(t, r->id, "pong", "{}");
    } else if (s->cfg.auth_token[0] && !t->authed) {
        send_error(t, r->id, MP_EAUTH, "send {\"op\":\"hello\",\"token\":...} first");
    } else if (r->op == MP_OP_STATS) {
        char *st = mp_srv_stats_json(s);
        reply(t, r->id, "stats", st);
        free(st);
    } else if (r->op == MP_OP_CANCEL) {
        size_t n = mp_srv_cancel(s, &t->sink, r->target);
        char members[MP_PROTO_MAX_ID + 64];
        snprintf(members, sizeof members, "{\"target\":%s,\"jobs\":%zu}", r->target, n);
        if (n) reply(t, r->id, "canceled", members);
        else send_error(t, r->id, MP_ENOTFOUND, "no job of this connection has that id");
    } else {
        mp_srv_submit(s, &t->sink, r, MP_JOB_EVENTS);
    }
    mp_proto_request_free(r);
}

/* A large line comes back from the parser thread: handled, then the rest
 * of the input is. */
static void on_parsed(void *user, int rc, mp_proto_request *r, const char *id, const mp_error *err)
{
    tconn *t = user;
    t->parsing = NULL;
    t->handed = 0;
    handle_request(t, rc, r, id, err);
    close_if_done(t);
    mp_conn_hold(t->c, 0);
}

/* Takes line (n bytes, malloc'd): parsed here, or on the parser thread
 * when large (the connection's input is then held until it is back). */
static void handle_line(tconn *t, char *line, size_t n)
{
    mp_srv *s = mp_conn_srv(t->c);
    mp_proto_limits lim = mp_srv_limits(s);
    atomic_fetch_add(&s->metrics.requests_tcp, 1);
    snprintf(t->sink.peer, sizeof t->sink.peer, "%s", mp_conn_peer(t->c)); /* (a PROXY header may have named it) */
    if (n >= MP_PARSER_ASYNC_BYTES && (t->parsing = mp_parser_submit(s->parser, line, n, &lim, on_parsed, t))) {
        t->handed = n;
        mp_conn_hold(t->c, 1);
        return;
    }
    mp_proto_request *r;
    mp_error err;
    char id[MP_PROTO_MAX_ID + 1];
    int rc = mp_proto_request_parse(line, n, &lim, &r, id, &err);
    free(line);
    handle_request(t, rc, r, id, &err);
}

static void too_long(tconn *t, size_t max)
{
    char msg[128];
    snprintf(msg, sizeof msg, "request line longer than %zu bytes; skipped", max);
    send_error(t, "null", MP_ETOOLARGE, msg);
}

/* The complete lines in the input, one by one, while the connection may
 * parse (not closing, not stalled by unread output).  The search for a
 * newline resumes where the last one stopped: a long line costs one pass. */
static void on_data(mp_conn *c)
{
    tconn *t = mp_conn_user(c);
    struct evbuffer *in = mp_conn_input(c);
    size_t max = (size_t)mp_conn_srv(c)->cfg.max_request_bytes;
    while (mp_conn_ready(c)) {
        size_t have = evbuffer_get_length(in), eol = 0;
        if (have == 0) break;
        struct evbuffer_ptr from;
        evbuffer_ptr_set(in, &from, t->scanned < have ? t->scanned : 0, EVBUFFER_PTR_SET);
        struct evbuffer_ptr p = evbuffer_search_eol(in, &from, &eol, EVBUFFER_EOL_LF);
        if (p.pos < 0) { /* no full line yet */
            if (t->discarding || have > max) {
                if (!t->discarding) too_long(t, max);
                t->discarding = 1;
                evbuffer_drain(in, have);
                t->scanned = 0;
                mp_conn_end(c);
            } else {
                t->scanned = have;
                mp_conn_begin(c); /* a started line: its deadline runs */
            }
            break;
        }
        size_t n = (size_t)p.pos;
        t->scanned = 0;
        if (t->discarding || n > max) {
            if (!t->discarding) too_long(t, max);
            evbuffer_drain(in, n + eol);
            t->discarding = 0;
            mp_conn_end(c);
            continue;
        }
        char *line = malloc(n + 1);
        if (!line || evbuffer_remove(in, line, n) != (int)n) {
            free(line);
            send_error(t, "null", MP_ENOMEM, "out of memory reading the request");
            mp_conn_close_after_flush(c); /* the stream's framing is lost */
            return;
        }
        evbuffer_drain(in, eol);
        line[n] = 0;
        while (n && line[n - 1] == '\r') line[--n] = 0;
        mp_conn_end(c);
        if (n) handle_line(t, line, n); /* takes line */
        else free(line);
    }
}

static int on_open(mp_conn *c)
{
    mp_tcp *tcp = mp_conn_arg(c);
    tconn *t = calloc(1, sizeof *t);
    if (!t) return -1;
    t->c = c;
    mp_conn_set_user(c, t);
    mp_sink_open(tcp->s, &t->sink, &tcp_sink, t, NULL);
    snprintf(t->sink.peer, sizeof t->sink.peer, "%s", mp_conn_peer(c));
    atomic_fetch_add(&tcp->s->metrics.tcp_open, 1);
    atomic_fetch_add(&tcp->s->metrics.tcp_total, 1);
    return 0;
}

/* A half-closed client still gets the results of the jobs it sent. */
static void on_eof(mp_conn *c)
{
    tconn *t = mp_conn_user(c);
    t->eof = 1;
    on_data(c); /* a last line without its newline is not a request */
    close_if_done(t);
}

static void on_close(mp_conn *c)
{
    tconn *t = mp_conn_user(c);
    mp_tcp *tcp = mp_conn_arg(c);
    if (!t) return;
    if (t->parsing) mp_parse_abandon(t->parsing);
    mp_sink_close(tcp->s, &t->sink);
    atomic_fetch_sub(&tcp->s->metrics.tcp_open, 1);
    free(t);
}

static void shed(mp_conn *c, const char *why)
{
    tconn *t = mp_conn_user(c);
    mp_tcp *tcp = mp_conn_arg(c);
    if (t->parsing) mp_parse_abandon(t->parsing), t->parsing = NULL, t->handed = 0, mp_conn_hold(c, 0);
    mp_sink_close(tcp->s, &t->sink); /* (again at on_close: a closed sink is closed) */
    send_error(t, "null", MP_EBUSY, why);
    mp_conn_close_after_flush(c);
}

static int busy(const mp_conn *c)
{
    const tconn *t = mp_conn_user(c);
    return t && (t->sink.njobs > 0 || t->parsing);
}

static void on_timeout(mp_conn *c, long ms)
{
    char msg[128];
    snprintf(msg, sizeof msg, "request line incomplete after %ld ms; closing", ms);
    send_error(mp_conn_user(c), "null", MP_ETIMEOUT, msg);
}

static void refuse(int fd, void *arg)
{
    mp_tcp *tcp = arg;
    atomic_fetch_add(&tcp->s->metrics.tcp_refused, 1);
    char *e = mp_proto_event_error("null", -1, MP_ETOOLARGE, "too many connections; try later");
    if (e) {
        ssize_t w = send(fd, e, strlen(e), MSG_NOSIGNAL);
        (void)w;
    }
    free(e);
}

static size_t held(const mp_conn *c)
{
    const tconn *t = mp_conn_user(c);
    return t->handed + t->sink.held_bytes;
}

static const mp_conn_ops tcp_ops = {"tcp", on_open, on_data, on_eof, on_close, busy, on_timeout, refuse, held, shed};

mp_tcp *mp_tcp_start(mp_srv *s, mp_conns *g, const char *hostport, int *port)
{
    mp_tcp *t = calloc(1, sizeof *t);
    if (!t) return NULL;
    t->s = s;
    t->l = mp_listen(g, hostport, s->cfg.max_connections, &tcp_ops, t, port);
    if (!t->l) {
        free(t);
        return NULL;
    }
    return t;
}

void mp_tcp_stop_accepting(mp_tcp *t)
{
    if (t) mp_listener_disable(t->l);
}

void mp_tcp_free(mp_tcp *t)
{
    free(t);
}
