/*
 * http.c - HTTP front end (http.h).
 */
#define _POSIX_C_SOURCE 200809L
#include "http.h"

#include <errno.h>
#include <event2/buffer.h>
#include <event2/bufferevent.h>
#include <sys/socket.h>
#include <event2/event.h>
#include <event2/http.h>
#include <event2/keyvalq_struct.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "event.h"
#include "log.h"
#include "tcp.h"

/* One POST /v1/partition in progress. */
typedef struct hreq {
    mp_sink sink;
    struct mp_http *h;
    struct evhttp_request *req; /* NULL once the client is gone */
    int stream, started;
    size_t nlayers, ndone;
    int multi;
    char id[MP_PROTO_MAX_ID + 1];
    char **bodies;              /* sync: per-layer body */
    int first_code;             /* sync single: outcome */
    struct event *done;         /* finishes the request outside callbacks */
    struct hreq *prev, *next;
} hreq;

struct mp_http {
    mp_srv *s;
    struct evhttp *http;
    struct event *watch;   /* looks for clients that left while we compute */
    hreq *active;
    size_t nactive;
};

int mp_http_status(int code)
{
    switch (code) {
    case MP_OK: return 200;
    case MP_EBUSY: return 429;
    case MP_ETOOLARGE: return 413;
    case MP_EDRAIN: case MP_ENOMEM: case MP_ECANCELED: return 503;
    case MP_EDEADLINE: return 504;
    case MP_EAUTH: return 401;
    case MP_ENOTFOUND: return 404;
    case MP_EINTERNAL: case MP_EGEOM: return 500;
    default: return 400;
    }
}

static const char *reason(int status)
{
    switch (status) {
    case 200: return "OK";
    case 400: return "Bad Request";
    case 401: return "Unauthorized";
    case 404: return "Not Found";
    case 405: return "Method Not Allowed";
    case 413: return "Payload Too Large";
    case 429: return "Too Many Requests";
    case 500: return "Internal Server Error";
    case 503: return "Service Unavailable";
    case 504: return "Gateway Timeout";
    default: return "Error";
    }
}

/* Sends a complete reply with a text body. */
static void respond(mp_http *h, struct evhttp_request *req, int status, const char *type, const char *body,
                    size_t len)
{
    struct evkeyvalq *hd = evhttp_request_get_output_headers(req);
    evhttp_add_header(hd, "Content-Type", type);
    if (status == 429 || status == 503) evhttp_add_header(hd, "Retry-After", "1");
    struct evbuffer *b = evbuffer_new();
    if (b && body) evbuffer_add(b, body, len);
    evhttp_send_reply(req, status, reason(status), b);
    if (b) evbuffer_free(b);
    mp_metrics_http(&h->s->metrics, status);
}

static void respond_error(mp_http *h, struct evhttp_request *req, int code, const char *msg)
{
    char *text = mp_proto_error_body(code, msg);
    int status = mp_http_status(code);
    respond(h, req, status, "application/json", text ? text : "{}", text ? strlen(text) : 2);
    free(text);
}

static void on_close(struct evhttp_connection *evcon, void *arg)
{
    (void)evcon;
    hreq *q = arg;
    mp_log(MP_LOG_DEBUG, "http: client of request %s went away", q->id);
    q->req = NULL; /* libevent frees it */
    event_active(q->done, EV_READ, 0); /* finish() cancels what is left */
}

/* Ends q: replies if the client is still there, cancels leftover jobs,
 * frees it. */
static void finish(hreq *q)
{
    mp_http *h = q->h;
    if (q->req) {
        struct evhttp_connection *evcon = evhttp_request_get_connection(q->req);
        if (evcon) evhttp_connection_set_closecb(evcon, NULL, NULL);
        if (q->stream) {
            evhttp_send_reply_end(q->req);
            mp_metrics_http(&h->s->metrics, 200);
        } else if (!q->multi) {
            const char *b = q->bodies[0] ? q->bodies[0] : "{\"error\":{\"code\":\"out_of_memory\",\"message\":\"\"}}";
            respond(h, q->req, mp_http_status(q->first_code), "application/json", b, strlen(b));
        } else {
            struct evbuffer *b = evbuffer_new();
            evbuffer_add_printf(b, "{\"v\":%d,\"id\":%s,\"results\":[", MP_PROTO_VERSION, q->id);
            for (size_t k = 0; k < q->nlayers; k++)
                evbuffer_add_printf(b, "%s%s", k ? "," : "", q->bodies[k] ? q->bodies[k] : "null");
            evbuffer_add(b, "]}", 2);
            evhttp_add_header(evhttp_request_get_output_headers(q->req), "Content-Type", "application/json");
            evhttp_send_reply(q->req, 200, "OK", b);
            evbuffer_free(b);
            mp_metrics_http(&h->s->metrics, 200);
        }
        q->req = NULL;
    }
    mp_sink_close(h->s, &q->sink);
    event_free(q->done);
    for (size_t k = 0; k < q->nlayers; k++) free(q->bodies[k]);
    free(q->bodies);
    if (q->prev) q->prev->next = q->next;
    else h->active = q->next;
    if (q->next) q->next->prev = q->prev;
    h->nactive--;
    free(q);
}

static void on_done(evutil_socket_t fd, short what, void *arg)
{
    (void)fd, (void)what;
    finish(arg);
}

static void deliver(mp_sink *k, mp_job *j, const mp_msg *m)
{
    hreq *q = k->owner;
    if (!q->req) return;
    if (q->stream) {
        if (!q->started) {
            if (m->terminal && m->code != MP_OK && q->nlayers == 1) { /* refused outright: a real status */
                q->ndone = 1;
                const char *t = m->text ? m->text : "";
                struct evhttp_connection *evcon = evhttp_request_get_connection(q->req);
                if (evcon) evhttp_connection_set_closecb(evcon, NULL, NULL);
                respond(q->h, q->req, mp_http_status(m->code), "application/x-ndjson", t, strlen(t));
                q->req = NULL;
                event_active(q->done, EV_READ, 0);
                return;
            }
            evhttp_add_header(evhttp_request_get_output_headers(q->req), "Content-Type", "application/x-ndjson");
            evhttp_send_reply_start(q->req, 200, "OK");
            q->started = 1;
        }
        if (m->text) {
            struct evbuffer *b = evbuffer_new();
            evbuffer_add(b, m->text, strlen(m->text));
            evhttp_send_reply_chunk(q->req, b);
            evbuffer_free(b);
        }
    } else if (m->terminal) {
        size_t at = j->layer >= 0 ? (size_t)j->layer : 0;
        if (at < q->nlayers && !q->bodies[at] && m->text) q->bodies[at] = strdup(m->text);
        if (!q->multi) q->first_code = m->code;
    }
    if (m->terminal && ++q->ndone == q->nlayers) event_active(q->done, EV_READ, 0);
}

static const mp_sink_ops http_sink = {deliver};

static int authorized(mp_http *h, struct evhttp_request *req)
{
    const char *want = h->s->cfg.auth_token;
    if (!want[0]) return 1;
    const char *a = evhttp_find_header(evhttp_request_get_input_headers(req), "Authorization");
    return a && !strncasecmp(a, "Bearer ", 7) && mp_tcp_token_equal(a + 7, want);
}

static void partition(mp_http *h, struct evhttp_request *req)
{
    mp_srv *s = h->s;
    atomic_fetch_add(&s->metrics.requests_http, 1);
    if (!authorized(h, req)) return respond_error(h, req, MP_EAUTH, "missing or wrong 'Authorization: Bearer' token");
    if (s->draining) return respond_error(h, req, MP_EDRAIN, "the daemon is shutting down; send this to another instance");
    struct evbuffer *in = evhttp_request_get_input_buffer(req);
    size_t len = evbuffer_get_length(in);
    const char *body = (const char *)evbuffer_pullup(in, -1);
    mp_proto_limits lim = {(size_t)s->cfg.max_layers, s->cfg.max_deadline_ms};
    mp_proto_request *r;
    mp_error err;
    char id[MP_PROTO_MAX_ID + 1];
    int rc = mp_proto_request_parse(body ? body : "", len, &lim, &r, id, &err);
    if (rc != MP_OK) return respond_error(h, req, rc, err.msg);
    if (r->op != MP_OP_PARTITION) {
        mp_proto_request_free(r);
        return respond_error(h, req, MP_EOP, "only \"op\": \"partition\" is served over HTTP; use the TCP protocol for the rest");
    }
    const char *acc = evhttp_find_header(evhttp_request_get_input_headers(req), "Accept");
    hreq *q = calloc(1, sizeof *q);
    if (q) q->bodies = calloc(r->nlayers, sizeof *q->bodies);
    if (q) q->done = event_new(s->base, -1, 0, on_done, q);
    if (!q || !q->bodies || !q->done) {
        if (q) free(q->bodies);
        if (q && q->done) event_free(q->done);
        free(q);
        mp_proto_request_free(r);
        return respond_error(h, req, MP_ENOMEM, "out of memory");
    }
    q->h = h, q->req = req, q->nlayers = r->nlayers, q->multi = r->multi;
    q->stream = acc && strstr(acc, "application/x-ndjson") != NULL;
    memcpy(q->id, r->id, sizeof q->id);
    q->next = h->active;
    if (h->active) h->active->prev = q;
    h->active = q;
    h->nactive++;
    mp_sink_open(s, &q->sink, &http_sink, q);
    struct evhttp_connection *evcon = evhttp_request_get_connection(req);
    if (evcon) evhttp_connection_set_closecb(evcon, on_close, q);
    mp_srv_submit(s, &q->sink, r, q->stream ? MP_JOB_EVENTS : MP_JOB_BODY);
    mp_proto_request_free(r);
}

static void on_request(struct evhttp_request *req, void *arg)
{
    mp_http *h = arg;
    const char *uri = evhttp_request_get_uri(req);
    enum evhttp_cmd_type cmd = evhttp_request_get_command(req);
    char path[64];
    size_t n = strcspn(uri, "?");
    snprintf(path, sizeof path, "%.*s", (int)(n < sizeof path ? n : sizeof path - 1), uri);
    int get = cmd == EVHTTP_REQ_GET || cmd == EVHTTP_REQ_HEAD;
    if (!strcmp(path, "/v1/partition")) {
        if (cmd != EVHTTP_REQ_POST) return respond_error(h, req, MP_EREQUEST, "use POST"), (void)0;
        return partition(h, req);
    }
    if (!get && (!strcmp(path, "/healthz") || !strcmp(path, "/readyz") || !strcmp(path, "/metrics") ||
                 !strcmp(path, "/v1/version"))) {
        respond(h, req, 405, "text/plain", "use GET\n", 8);
        return;
    }
    if (!strcmp(path, "/healthz")) return respond(h, req, 200, "text/plain", "ok\n", 3);
    if (!strcmp(path, "/readyz")) {
        int ready = !h->s->draining && mp_queue_length(h->s->queue) < mp_queue_capacity(h->s->queue);
        const char *t = ready ? "ready\n" : h->s->draining ? "draining\n" : "queue full\n";
        return respond(h, req, ready ? 200 : 503, "text/plain", t, strlen(t));
    }
    if (!strcmp(path, "/metrics")) {
        char *m = mp_metrics_render(&h->s->metrics, mp_queue_length(h->s->queue), mp_queue_capacity(h->s->queue),
                                    h->s->draining);
        respond(h, req, m ? 200 : 503, "text/plain; version=0.0.4", m ? m : "", m ? strlen(m) : 0);
        free(m);
        return;
    }
    if (!strcmp(path, "/v1/version")) {
        char v[96];
        snprintf(v, sizeof v, "{\"version\":\"%s\",\"protocol\":%d}", MP_VERSION, MP_PROTO_VERSION);
        return respond(h, req, 200, "application/json", v, strlen(v));
    }
    respond_error(h, req, MP_ENOTFOUND, "no such resource (POST /v1/partition, GET /healthz /readyz /metrics /v1/version)");
}


/* 1 if the client of req has closed its side: evhttp does not read from a
 * connection while its request is being answered, so it would not notice. */
static int client_left(struct evhttp_request *req)
{
    struct evhttp_connection *evcon = evhttp_request_get_connection(req);
    struct bufferevent *bev = evcon ? evhttp_connection_get_bufferevent(evcon) : NULL;
    evutil_socket_t fd = bev ? bufferevent_getfd(bev) : -1;
    char c;
    if (fd < 0) return 0;
    ssize_t n = recv(fd, &c, 1, MSG_PEEK | MSG_DONTWAIT);
    return n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR);
}

/* Every 250 ms: requests whose client has gone are canceled. */
static void on_watch(evutil_socket_t fd, short what, void *arg)
{
    (void)fd, (void)what;
    mp_http *h = arg;
    for (hreq *q = h->active; q; q = q->next) {
        if (!q->req || !client_left(q->req)) continue;
        mp_log(MP_LOG_INFO, "http: client of request %s went away; canceling its jobs", q->id);
        struct evhttp_connection *evcon = evhttp_request_get_connection(q->req);
        if (evcon) evhttp_connection_set_closecb(evcon, NULL, NULL);
        if (q->started) evhttp_send_reply_end(q->req); /* lets libevent tear the connection down */
        else respond_error(h, q->req, MP_ECANCELED, "the client went away");
        q->req = NULL;
        event_active(q->done, EV_READ, 0);
    }
}

mp_http *mp_http_start(mp_srv *s, const char *hostport, int *port)
{
    char host[128];
    const char *colon = strrchr(hostport, ':');
    if (!colon || colon == hostport) {
        mp_log(MP_LOG_ERROR, "http: cannot parse address '%s' (HOST:PORT)", hostport);
        return NULL;
    }
    snprintf(host, sizeof host, "%.*s", (int)(colon - hostport), hostport);
    if (host[0] == '[') { /* [v6] */
        memmove(host, host + 1, strlen(host));
        host[strcspn(host, "]")] = 0;
    }
    mp_http *h = calloc(1, sizeof *h);
    if (!h) return NULL;
    h->s = s;
    h->http = evhttp_new(s->base);
    if (!h->http) {
        free(h);
        return NULL;
    }
    evhttp_set_max_body_size(h->http, s->cfg.max_request_bytes);
    evhttp_set_max_headers_size(h->http, 64 * 1024);
    evhttp_set_timeout(h->http, (int)((s->cfg.read_timeout_ms + 999) / 1000));
    evhttp_set_allowed_methods(h->http, EVHTTP_REQ_GET | EVHTTP_REQ_POST | EVHTTP_REQ_HEAD | EVHTTP_REQ_PUT |
                                            EVHTTP_REQ_DELETE);
    evhttp_set_gencb(h->http, on_request, h);
    struct evhttp_bound_socket *bs = evhttp_bind_socket_with_handle(h->http, host, (ev_uint16_t)atoi(colon + 1));
    if (!bs) {
        mp_log(MP_LOG_ERROR, "http: cannot listen on %s", hostport);
        evhttp_free(h->http);
        free(h);
        return NULL;
    }
    struct sockaddr_storage got;
    socklen_t gl = sizeof got;
    getsockname(evhttp_bound_socket_get_fd(bs), (struct sockaddr *)&got, &gl);
    *port = ntohs(got.ss_family == AF_INET6 ? ((struct sockaddr_in6 *)&got)->sin6_port
                                            : ((struct sockaddr_in *)&got)->sin_port);
    h->watch = event_new(s->base, -1, EV_PERSIST, on_watch, h);
    struct timeval tv = {0, 250000};
    if (h->watch) event_add(h->watch, &tv);
    return h;
}

size_t mp_http_active(mp_http *h)
{
    return h ? h->nactive : 0;
}

void mp_http_free(mp_http *h)
{
    if (!h) return;
    while (h->active) {
        h->active->req = NULL;
        finish(h->active);
    }
    if (h->watch) event_free(h->watch);
    evhttp_free(h->http);
    free(h);
}
