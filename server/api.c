/*
 * api.c - the HTTP API on http.c's requests (http.h): its routes, the
 * partition and part requests (their jobs' sink, the answers: a body, a
 * stream of events, or ?gcode=1's zip), the probes and the metrics, and
 * the front end's connection hooks and life (mp_http_start ...).
 */
#define _DEFAULT_SOURCE
#include "http.h"
#include "http_private.h"

#include <errno.h>
#include <event2/buffer.h>
#include <event2/event.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <time.h>

#include "conn.h"
#include "httpparse.h"
#include "events.h"
#include "archive.h"
#include "auth.h"
#include "log.h"
#include "query.h"
#include "parser.h"
#include "web.h"
#include "part.h"
#include "result.h"
#include "tcp.h"


static void finish(hreq *q);

static void on_done(evutil_socket_t fd, short what, void *arg)
{
    (void)fd, (void)what;
    finish(arg);
}

/* Answers 200 with prefix, the bodies joined by commas, then suffix; 503
 * out_of_memory when any piece cannot be added or a body is missing (its
 * text could not be kept). */
static struct evbuffer *list_body(const char *prefix, char *const *bodies, size_t n, const char *suffix)
{
    struct evbuffer *b = evbuffer_new();
    int bad = !b || evbuffer_add(b, prefix, strlen(prefix));
    for (size_t k = 0; !bad && k < n; k++)
        bad = !bodies[k] || (k && evbuffer_add(b, ",", 1)) || evbuffer_add(b, bodies[k], strlen(bodies[k]));
    bad = bad || evbuffer_add(b, suffix, strlen(suffix)) || !evbuffer_pullup(b, -1);
    if (bad && b) evbuffer_free(b), b = NULL;
    return b;
}

static void respond_list(hconn *hc, const char *prefix, char *const *bodies, size_t n, const char *suffix)
{
    struct evbuffer *b = list_body(prefix, bodies, n, suffix);
    if (b) mp__http_respond(hc, 200, "application/json", (const char *)evbuffer_pullup(b, -1), evbuffer_get_length(b));
    else mp__http_respond_error(hc, MP_ENOMEM, "out of memory writing the results");
    if (b) evbuffer_free(b);
}

/* The code of a wire name (MP_EINTERNAL for none). */
static int code_of(const char *name)
{
    int c = name ? mp_proto_code_of(name) : -1;
    return c < 0 ? MP_EINTERNAL : c;
}

/* ?gcode=1: a zip of plan.json (the JSON answer) and robot_K.gcode per
 * robot; the summary's error when there are no programs. */
static void respond_zip(hconn *hc, hreq *q, const json_t *gcode, const char *prefix, const char *suffix)
{
    const json_t *why = json_object_get(gcode, "code");
    if (why || !gcode) {
        mp__http_respond_error(hc, gcode ? code_of(json_string_value(why)) : MP_EINTERNAL,
                      gcode ? json_string_value(json_object_get(gcode, "message")) : "the summary has no programs");
        return;
    }
    struct evbuffer *b = list_body(prefix, q->bodies, q->nlayers, suffix);
    mp_proto_file *f = b ? calloc(q->nprog + 1, sizeof *f) : NULL;
    char (*names)[40] = f ? calloc(q->nprog + 1, sizeof *names) : NULL;
    char *zip = NULL;
    size_t len = 0;
    mp_error err = {MP_ENOMEM, "out of memory writing the programs"};
    if (names) {
        f[0] = (mp_proto_file){"plan.json", (const char *)evbuffer_pullup(b, -1), evbuffer_get_length(b)};
        for (size_t k = 0; k < q->nprog; k++) {
            snprintf(names[k], sizeof names[k], "robot_%zu.gcode", k);
            f[k + 1].name = names[k];
            f[k + 1].len = q->prog[k] ? evbuffer_get_length(q->prog[k]) : 0;
            f[k + 1].data = q->prog[k] ? (const char *)evbuffer_pullup(q->prog[k], -1) : "";
        }
        mp_proto_archive(f, q->nprog + 1, &zip, &len, &err);
    }
    if (zip) mp__http_respond(hc, 200, "application/zip", zip, len);
    else mp__http_respond_error(hc, err.code, err.msg);
    free(zip), free(names), free(f);
    if (b) evbuffer_free(b);
}

/* The body of a synchronous POST /v1/parts: {"v","id","layers":[layer
 * events],"summary"}. */
static void finish_mesh(hconn *hc, hreq *q)
{
    json_error_t je;
    json_t *ev = q->summary ? json_loads(q->summary, 0, &je) : NULL, *summary = json_object_get(ev, "summary");
    char *sum = summary ? mp_proto_dump(summary) : NULL;
    char prefix[64 + MP_PROTO_MAX_ID], *suffix = sum ? malloc(strlen(sum) + 16) : NULL;
    snprintf(prefix, sizeof prefix, "{\"v\":%d,\"id\":%s,\"layers\":[", MP_PROTO_VERSION, q->id);
    if (suffix) sprintf(suffix, "],\"summary\":%s}", sum);
    if (suffix && q->gcode) {
        respond_zip(hc, q, json_object_get(summary, "gcode"), prefix, suffix);
    } else if (suffix) {
        respond_list(hc, prefix, q->bodies, q->nlayers, suffix);
    } else {
        mp__http_respond_error(hc, MP_ENOMEM, "out of memory writing the summary");
    }
    json_decref(ev);
    free(sum), free(suffix);
}

/* Ends q: answers if the client is still there, cancels leftover jobs,
 * frees it. */
static void finish(hreq *q)
{
    mp_http *h = q->h;
    hconn *hc = q->hc;
    if (hc) {
        hc->active = NULL;
        if (q->stream) {
            if (hc->p.http11) mp_conn_send(hc->c, "0\r\n\r\n", 5);
            else hc->keep_alive = 0;
            mp__http_done(hc);
        } else if (q->lost) {
            mp__http_respond_error(hc, MP_ENOMEM, "out of memory keeping the results");
        } else if (q->mesh) {
            finish_mesh(hc, q);
        } else if (!q->multi && !q->bodies[0]) {
            mp__http_respond_error(hc, MP_ENOMEM, "out of memory writing the result");
        } else if (!q->multi) {
            mp__http_respond(hc, mp_http_status(q->first_code), "application/json", q->bodies[0], strlen(q->bodies[0]));
        } else {
            char prefix[64 + MP_PROTO_MAX_ID];
            snprintf(prefix, sizeof prefix, "{\"v\":%d,\"id\":%s,\"results\":[", MP_PROTO_VERSION, q->id);
            respond_list(hc, prefix, q->bodies, q->nlayers, "]}");
        }
    }
    mp_sink_close(h->s, &q->sink);
    event_free(q->done);
    for (size_t k = 0; q->bodies && k < q->nlayers; k++) free(q->bodies[k]);
    free(q->bodies);
    free(q->summary);
    for (size_t k = 0; k < q->nprog; k++)
        if (q->prog[k]) evbuffer_free(q->prog[k]);
    free(q->prog);
    if (q->prev) q->prev->next = q->next;
    else h->active = q->next;
    if (q->next) q->next->prev = q->prev;
    h->nactive--;
    free(q);
}

/* A program piece of a sync ?gcode=1 answer, kept in its robot's text
 * (in the budget until the answer). */
static void keep_program(hreq *q, const mp_msg *m)
{
    if (m->robot >= q->nprog) {
        struct evbuffer **p = m->robot < MP_MAX_ROBOTS ? realloc(q->prog, sizeof *p * (m->robot + 1)) : NULL;
        if (!p) {
            q->lost = 1;
            return;
        }
        for (size_t k = q->nprog; k <= m->robot; k++) p[k] = NULL;
        q->prog = p, q->nprog = m->robot + 1;
    }
    size_t n = strlen(m->program);
    if (!q->prog[m->robot] && !(q->prog[m->robot] = evbuffer_new())) q->lost = 1;
    if (q->prog[m->robot] && evbuffer_add(q->prog[m->robot], m->program, n)) q->lost = 1;
    q->sink.held_bytes += n;
    mp_conn_grew(q->hc->c);
}

static void deliver(mp_sink *k, mp_job *j, const mp_msg *m)
{
    hreq *q = k->owner;
    hconn *hc = q->hc;
    if (!hc) return;
    if (m->gcode && !q->stream) {
        if (q->gcode) keep_program(q, m);
        return;
    }
    if (q->mesh && m->terminal && j->layer < 0) { /* a mesh refused as a whole: its status */
        q->ndone = q->nlayers;
        q->hc = NULL;
        hc->active = NULL;
        const char *t = m->text ? m->text : "";
        mp__http_respond(hc, mp_http_status(m->code), q->stream ? "application/x-ndjson" : "application/json", t, strlen(t));
        event_active(q->done, EV_READ, 0);
        return;
    }
    if (q->mesh && !m->terminal && j->layer < 0 && !q->stream) { /* the summary */
        if (!q->summary && m->text && !(q->summary = strdup(m->text))) q->lost = 1;
        if (q->summary) q->sink.held_bytes += strlen(q->summary);
        return;
    }
    if (q->stream) {
        if (!q->started) {
            if (m->terminal && m->code != MP_OK && q->nlayers == 1 && !q->mesh) { /* refused outright: a real status */
                q->ndone = 1;
                q->hc = NULL;
                hc->active = NULL;
                const char *t = m->text ? m->text : "";
                mp__http_respond(hc, mp_http_status(m->code), "application/x-ndjson", t, strlen(t));
                event_active(q->done, EV_READ, 0);
                return;
            }
            mp__http_head(hc, 200, "application/x-ndjson", -1);
            q->started = 1;
        }
        if (m->text && !hc->head_only) mp__http_chunk(hc, m->text, strlen(m->text));
    } else if (m->terminal) {
        size_t at = j->layer >= 0 ? (size_t)j->layer : 0;
        if (at < q->nlayers && q->bodies && !q->bodies[at] && m->text && (q->bodies[at] = strdup(m->text)))
            q->sink.held_bytes += strlen(q->bodies[at]), mp_conn_grew(hc->c); /* kept until the answer: in the budget */
        if (!q->multi) q->first_code = m->code;
    }
    if (m->terminal && ++q->ndone == q->nlayers) event_active(q->done, EV_READ, 0);
}

/* A mesh request was sliced: room for its rows' bodies. */
static void on_part(mp_sink *k, const mp_proto_part *p)
{
    hreq *q = k->owner;
    q->nlayers = p->nrows;
    if (!q->stream && p->nrows && !(q->bodies = calloc(p->nrows, sizeof *q->bodies))) q->lost = 1;
}

static const mp_sink_ops http_sink = {deliver, on_part};

/* 1 when the request carries the right token; a wrong one counts against
 * the client's address. */
static int authorized(hconn *hc)
{
    const char *want = hc->h->s->cfg.auth_token;
    if (!want[0]) return 1;
    int ok = !strncasecmp(hc->p.auth, "Bearer ", 7) && mp_auth_token_equal(hc->p.auth + 7, want); /* (never refused) */
    if (!ok) mp_conn_auth_failed(hc->c);
    return ok;
}

static void start_partition(hconn *hc, int rc, mp_proto_request *r, const mp_error *err);

/* A large body comes back from the parser thread. */
static void on_parsed(void *user, int rc, mp_proto_request *r, const char *id, const mp_error *err)
{
    (void)id;
    hconn *hc = user;
    hc->parsing = NULL;
    hc->handed = 0;
    start_partition(hc, rc, r, err);
}

/* The body, taken from hc (malloc'ed, *len bytes); NULL only when it was
 * empty and one byte cannot be had. */
static char *take_body(hconn *hc, size_t *len)
{
    char *b = hc->body ? hc->body : malloc(1);
    *len = hc->body_len;
    hc->body = NULL, hc->body_len = hc->body_cap = 0;
    return b;
}

static void partition(hconn *hc)
{
    mp_http *h = hc->h;
    mp_srv *s = h->s;
    atomic_fetch_add(&s->metrics.requests_http, 1);
    if (s->draining) { mp__http_respond_error(hc, MP_EDRAIN, "the daemon is shutting down; send this to another instance"); return; }
    size_t len = hc->body_len;
    mp_proto_limits lim = mp_srv_limits(s);
    if (len >= MP_PARSER_ASYNC_BYTES) { /* parsed on the parser thread: the others go on meanwhile */
        char *text = take_body(hc, &len);
        if ((hc->parsing = mp_parser_submit(s->parser, text, len, &lim, on_parsed, hc))) {
            hc->handed = len;
            return;
        }
        hc->body = text, hc->body_len = hc->body_cap = len; /* the parser is full: here then */
    }
    const char *body = hc->body ? hc->body : "";
    mp_proto_request *r;
    mp_error err;
    char id[MP_PROTO_MAX_ID + 1];
    int rc = mp_proto_request_parse(body, len, &lim, &r, id, &err);
    start_partition(hc, rc, r, &err);
}

/* The parsed request of a POST /v1/partition: its jobs are submitted. */
static void start_partition(hconn *hc, int rc, mp_proto_request *r, const mp_error *err)
{
    mp_http *h = hc->h;
    mp_srv *s = h->s;
    if (rc != MP_OK) { mp__http_respond_error(hc, rc, err->msg); return; }
    if (r->op != MP_OP_PARTITION) {
        mp_proto_request_free(r);
        { mp__http_respond_error(hc, MP_EOP, "only \"op\": \"partition\" is served over HTTP; use the TCP protocol for the rest"); return; }
    }
    if (!strcmp(r->id, "null")) snprintf(r->id, sizeof r->id, "\"%s\"", hc->reqid); /* the job's id */
    hreq *q = calloc(1, sizeof *q);
    if (q && !r->mesh) q->bodies = calloc(r->nlayers, sizeof *q->bodies); /* a mesh's: once sliced (on_part) */
    if (q) q->done = event_new(s->base, -1, 0, on_done, q);
    if (!q || (!q->bodies && !r->mesh) || !q->done) {
        if (q) free(q->bodies);
        if (q && q->done) event_free(q->done);
        free(q);
        mp_proto_request_free(r);
        { mp__http_respond_error(hc, MP_ENOMEM, "out of memory"); return; }
    }
    q->h = h, q->hc = hc, q->nlayers = r->nlayers, q->multi = r->multi, q->stream = hc->p.ndjson;
    if (r->mesh) q->mesh = 1, q->multi = 1, q->gcode = r->gcode;
    memcpy(q->id, r->id, sizeof q->id);
    q->next = h->active;
    if (h->active) h->active->prev = q;
    h->active = q;
    h->nactive++;
    hc->active = q;
    char addr[64]; /* one client per address (its port cut) */
    snprintf(addr, sizeof addr, "%s", mp_conn_peer(hc->c));
    char *colon = strrchr(addr, ':');
    if (colon && colon != addr) *colon = 0;
    mp_sink_open(s, &q->sink, &http_sink, q, addr);
    snprintf(q->sink.peer, sizeof q->sink.peer, "%s", mp_conn_peer(hc->c));
    mp_srv_submit(s, &q->sink, r, q->stream ? MP_JOB_EVENTS : MP_JOB_BODY);
    mp_proto_request_free(r);
}

static void parts(hconn *hc)
{
    mp_http *h = hc->h;
    mp_srv *s = h->s;
    atomic_fetch_add(&s->metrics.requests_http, 1);
    if (s->draining) { mp__http_respond_error(hc, MP_EDRAIN, "the daemon is shutting down; send this to another instance"); return; }
    char why[256];
    json_t *args = mp_query_mesh_args(hc->p.query, hc->p.content_type, why, sizeof why);
    if (!args) { mp__http_respond_error(hc, MP_EREQUEST, why); return; }
    size_t len;
    char *mesh = take_body(hc, &len);
    if (!mesh) {
        json_decref(args);
        { mp__http_respond_error(hc, MP_ENOMEM, "out of memory reading the mesh"); return; }
    }
    mp_proto_limits lim = mp_srv_limits(s);
    mp_proto_request *r;
    mp_error err;
    char id[MP_PROTO_MAX_ID + 1];
    int rc = mp_proto_part_request(args, (unsigned char *)mesh, len, &lim, &r, id, &err); /* quick: read by a worker */
    json_decref(args);
    start_partition(hc, rc, r, &err);
}

/* The methods each path allows. */
static const char *const post_paths[] = {"/v1/partition", "/v1/parts"};

static const char *const get_paths[] = {"/healthz", "/readyz", "/metrics", "/v1/version"};

static int is_post_path(const char *path)
{
    for (size_t k = 0; k < 2; k++)
        if (!strcmp(path, post_paths[k])) return 1;
    return 0;
}

/* A POST without the right token (checked when its head came). */
static void deny(hconn *hc)
{
    hc->keep_alive = hc->keep_alive && !mp_conn_auth_blocked(hc->c);
    mp__http_respond_error(hc, MP_EAUTH, mp_conn_auth_blocked(hc->c) ? "wrong token; too many from this address lately: closing"
                                                            : "missing or wrong 'Authorization: Bearer' token");
}

/* GET of a probe, the metrics or the version. */
static void get_resource(hconn *hc)
{
    mp_http *h = hc->h;
    const char *path = hc->p.path;
    if (!strcmp(path, "/healthz")) { mp__http_respond(hc, 200, "text/plain", "ok\n", 3); return; }
    if (!strcmp(path, "/readyz")) {
        int ready = !h->s->draining && mp_queue_length(h->s->queue) < mp_queue_capacity(h->s->queue);
        const char *t = ready ? "ready\n" : h->s->draining ? "draining\n" : "queue full\n";
        { mp__http_respond(hc, ready ? 200 : 503, "text/plain", t, strlen(t)); return; }
    }
    if (!strcmp(path, "/metrics")) {
        char *text = mp_metrics_render(&h->s->metrics, &h->s->cfg, mp_queue_length(h->s->queue),
                                       mp_queue_capacity(h->s->queue), h->s->draining);
        mp__http_respond(hc, text ? 200 : 503, "text/plain; version=0.0.4", text ? text : "", text ? strlen(text) : 0);
        free(text);
        return;
    }
    char v[96];
    snprintf(v, sizeof v, "{\"version\":\"%s\",\"protocol\":%d}", MP_VERSION, MP_PROTO_VERSION);
    mp__http_respond(hc, 200, "application/json", v, strlen(v));
}

static void route(hconn *hc)
{
    const char *m = hc->p.method, *path = hc->p.path;
    const mp_web_file *page = mp_web_find(path);
    int is_post = is_post_path(path), known = page != NULL, cors = hc->h->s->cfg.cors_origin[0] != 0;
    for (size_t k = 0; k < 4; k++) known |= !strcmp(path, get_paths[k]);
    if (!known && !is_post)
        { mp__http_respond_error(hc, MP_ENOTFOUND, "no such resource (GET / for the page; POST /v1/partition /v1/parts; "
                                               "GET /healthz /readyz /metrics /v1/version)"); return; }
    /* OPTIONS is a method here only when other origins may call (CORS) */
    hc->allow = is_post ? (cors ? "POST, OPTIONS" : "POST") : cors ? "GET, HEAD, OPTIONS" : "GET, HEAD";
    if (!strcmp(m, "OPTIONS") && cors) { mp__http_respond(hc, 204, "text/plain", "", 0); return; } /* a preflight */
    int get = !strcmp(m, "GET") || !strcmp(m, "HEAD");
    if (is_post ? strcmp(m, "POST") : !get) {
        char why[200];
        snprintf(why, sizeof why, "%s is not allowed on %.100s: use %s", m, path, hc->allow);
        { mp__http_respond_error(hc, MP_EMETHOD, why); return; }
    }
    hc->allow = NULL;
    if (page) { mp__http_respond(hc, 200, page->type, (const char *)page->data, page->len); return; }
    if (is_post) {
        if (!strcmp(path, "/v1/parts")) parts(hc);
        else partition(hc);
        return;
    }
    get_resource(hc);
}

static int on_open(mp_conn *c)
{
    hconn *hc = calloc(1, sizeof *hc);
    if (!hc) return -1;
    hc->c = c;
    hc->h = mp_conn_arg(c);
    if (mp__http_start_request(hc)) {
        free(hc);
        return -1;
    }
    mp_conn_set_user(c, hc);
    mp_conn_authed(c); /* HTTP checks the token per request, before reading a body */
    return 0;
}

/* The client shut down its side.  A request being answered still gets its
 * answer (a half-closed client is there).  To tell that from a client gone
 * for good without sending it anything it would read, the socket gets one
 * byte of TCP urgent data: an application reading normally never sees it
 * (it is out of band unless the client asked for SO_OOBINLINE; Linux, the
 * BSDs and Windows alike), while a closed socket answers it with a reset,
 * which the watch sees.  TCP keepalive probes (MP_HTTP_KEEPALIVE_S apart)
 * are the backstop should the byte be lost on the way. */
static void on_eof(mp_conn *c)
{
    hconn *hc = mp_conn_user(c);
    hc->eof = 1;
    if (hc->state != BUSY) {
        mp__http_on_data(c);
        if (hc->state != BUSY) {
            mp_conn_close_after_flush(c);
            return;
        }
    }
    if (hc->active && !hc->probed) {
        int fd = mp_conn_fd(c), on = 1, idle = MP_HTTP_KEEPALIVE_S, count = 3;
        if (send(fd, "", 1, MSG_OOB | MSG_NOSIGNAL) != 1 && errno != EAGAIN)
            mp_log(MP_LOG_DEBUG, "http %s: urgent probe not sent: %s", mp_conn_peer(c), strerror(errno));
        if (setsockopt(fd, SOL_SOCKET, SO_KEEPALIVE, &on, sizeof on) || setsockopt(fd, IPPROTO_TCP, TCP_KEEPIDLE, &idle, sizeof idle) ||
            setsockopt(fd, IPPROTO_TCP, TCP_KEEPINTVL, &idle, sizeof idle) || setsockopt(fd, IPPROTO_TCP, TCP_KEEPCNT, &count, sizeof count))
            mp_log(MP_LOG_WARN, "http %s: cannot set TCP keepalive: %s", mp_conn_peer(c), strerror(errno));
        hc->probed = 1;
    }
}

static void on_close(mp_conn *c)
{
    hconn *hc = mp_conn_user(c);
    if (!hc) return;
    if (hc->active) {
        hreq *q = hc->active;
        q->hc = NULL;
        hc->active = NULL;
        mp_log(MP_LOG_INFO, "http: client of request %s went away; canceling its jobs", q->id);
        finish(q);
    }
    if (hc->parsing) mp_parse_abandon(hc->parsing);
    free(hc->body);
    free(hc);
}

static void shed(mp_conn *c, const char *why)
{
    hconn *hc = mp_conn_user(c);
    hreq *q = hc->active;
    if ((q && q->started) || (!q && !hc->parsing && hc->state == READING && !hc->body_len)) { /* an answer under way, or none asked */
        mp_conn_close(c);
        return;
    }
    if (q) q->hc = NULL, hc->active = NULL, finish(q); /* its jobs and results go */
    if (hc->parsing) mp_parse_abandon(hc->parsing), hc->parsing = NULL, hc->handed = 0;
    hc->state = BUSY, hc->keep_alive = 0;
    mp__http_respond_error(hc, MP_EBUSY, why);
}

static int busy(const mp_conn *c)
{
    const hconn *hc = mp_conn_user(c);
    return hc && hc->state == BUSY;
}

static void on_timeout(mp_conn *c, long ms)
{
    hconn *hc = mp_conn_user(c);
    char msg[96];
    snprintf(msg, sizeof msg, "request incomplete after %ld ms", ms);
    hc->state = BUSY; /* nothing more is read */
    mp__http_refuse(hc, 408, msg);
}

static void refuse(int fd, void *arg)
{
    mp_http *h = arg;
    char *text = mp_proto_error_body(MP_ETOOLARGE, "too many HTTP connections; try later");
    char buf[512];
    size_t blen = text ? strlen(text) : 0;
    int n = snprintf(buf, sizeof buf,
                     "HTTP/1.1 503 Service Unavailable\r\nContent-Type: application/json\r\nContent-Length: %zu\r\n"
                     "Retry-After: 1\r\nConnection: close\r\n\r\n%s",
                     blen, text ? text : "");
    free(text);
    if (n > 0) {
        ssize_t w = send(fd, buf, (size_t)n < sizeof buf ? (size_t)n : sizeof buf - 1, MSG_NOSIGNAL);
        (void)w;
    }
    mp_metrics_http(&h->s->metrics, 503);
}

static size_t held(const mp_conn *c)
{
    const hconn *hc = mp_conn_user(c);
    return hc->body_len + hc->handed + (hc->active ? hc->active->sink.held_bytes : 0);
}

static const mp__http_routes routes = {is_post_path, authorized, deny, route};

static const mp_conn_ops http_ops = {"http", on_open, mp__http_on_data, on_eof, on_close, busy, on_timeout, refuse, held, shed};

/* Every 250 ms: a half-closed client that was sent the probe and answered
 * it with a reset is gone: its connection closes (and its jobs end). */
static void on_watch(evutil_socket_t fd, short what, void *arg)
{
    (void)fd, (void)what;
    mp_http *h = arg;
    for (hreq *q = h->active, *next; q; q = next) {
        next = q->next;
        hconn *hc = q->hc;
        if (!hc || !hc->eof) continue;
        int e = 0; /* after the FIN, recv() says 0 whatever came next: the reset shows in SO_ERROR */
        socklen_t el = sizeof e;
        if (getsockopt(mp_conn_fd(hc->c), SOL_SOCKET, SO_ERROR, &e, &el) == 0 && e) mp_conn_close(hc->c);
    }
}

mp_http *mp_http_start(mp_srv *s, mp_conns *g, const char *hostport, int *port)
{
    mp_http *h = calloc(1, sizeof *h);
    if (!h) return NULL;
    h->s = s, h->routes = &routes;
    h->started = (long long)time(NULL);
    h->l = mp_listen(g, hostport, s->cfg.max_http_connections, &http_ops, h, port);
    h->watch = h->l ? event_new(s->base, -1, EV_PERSIST, on_watch, h) : NULL;
    if (!h->l || !h->watch) {
        free(h);
        return NULL;
    }
    struct timeval tv = {0, 250000};
    if (event_add(h->watch, &tv) != 0) {
        event_free(h->watch);
        free(h);
        return NULL;
    }
    return h;
}

void mp_http_stop_accepting(mp_http *h)
{
    if (h) mp_listener_disable(h->l);
}

size_t mp_http_active(mp_http *h)
{
    return h ? h->nactive : 0;
}

void mp_http_free(mp_http *h)
{
    if (!h) return;
    while (h->active) {
        h->active->hc = NULL;
        finish(h->active);
    }
    if (h->watch) event_free(h->watch);
    free(h);
}
