/*
 * http.c - the HTTP/1.1 front end on conn.c's connections (http.h).
 *
 * A small HTTP/1.1 server for this API only: one request at a time per
 * connection (pipelined ones wait their turn), keep-alive, Content-Length
 * or chunked request bodies, "Expect: 100-continue", chunked streaming of
 * events.  Header names are checked strictly (RFC 9112 5.1: no white space
 * before the colon, no line folding); a Transfer-Encoding other than
 * chunked is refused, never ignored.
 */
#define _POSIX_C_SOURCE 200809L
#include "http.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <event2/buffer.h>
#include <event2/event.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/socket.h>
#include <time.h>

#include "conn.h"
#include "event.h"
#include "log.h"
#include "parser.h"
#include "web.h"
#include "part.h"
#include "result.h"
#include "tcp.h"

#define MAX_HEAD (64 << 10)   /* request line and headers */
#define MAX_CHUNK_LINE 256

enum { HEAD, BODY, CHUNK_SIZE, CHUNK_DATA, CHUNK_END, TRAILER, BUSY };

typedef struct hreq hreq;

/* One HTTP client connection and its current request. */
typedef struct hconn {
    mp_conn *c;
    mp_http *h;
    int state;
    size_t scanned;           /* head bytes already searched for its end */
    /* the request being read or answered */
    char method[8], path[128];
    char query[1024];         /* after '?', undecoded */
    char ctype[128];          /* Content-Type */
    char reqid[72];           /* X-Request-Id: the client's (checked) or generated; the job id if it has none */
    const char *allow;        /* the answer's Allow header (405, OPTIONS) */
    int http11, keep_alive, head_only, ndjson, expect, chunked;
    char auth[300];
    long long length;         /* Content-Length, -1 = none */
    size_t left;              /* body or chunk bytes still to read */
    struct evbuffer *body;
    hreq *active;             /* a partition in progress */
    mp_parse *parsing;        /* its large body on the parser thread */
    int eof, probed;          /* the client shut its side; we sent 102 to see if it is there */
} hconn;

/* A POST /v1/partition being computed. */
struct hreq {
    mp_sink sink;
    mp_http *h;
    hconn *hc;                /* NULL once the client is gone */
    int stream, started;
    size_t nlayers, ndone;
    int multi;
    char id[MP_PROTO_MAX_ID + 1];
    char **bodies;            /* sync: per-layer body */
    int mesh;                 /* POST /v1/parts */
    char *summary;            /* sync mesh: the summary event */
    int first_code;           /* sync single: outcome */
    struct event *done;       /* finishes the request outside callbacks */
    hreq *prev, *next;
};

struct mp_http {
    mp_srv *s;
    long long started;        /* start time (s): request ids */
    mp_listener *l;
    struct event *watch;      /* half-closed clients: still there? */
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
    case MP_EMETHOD: return 405;
    case MP_EINTERNAL: case MP_EGEOM: return 500;
    default: return 400;
    }
}

static const char *reason(int status)
{
    switch (status) {
    case 100: return "Continue";
    case 102: return "Processing";
    case 200: return "OK";
    case 204: return "No Content";
    case 400: return "Bad Request";
    case 401: return "Unauthorized";
    case 404: return "Not Found";
    case 405: return "Method Not Allowed";
    case 408: return "Request Timeout";
    case 413: return "Payload Too Large";
    case 429: return "Too Many Requests";
    case 431: return "Request Header Fields Too Large";
    case 500: return "Internal Server Error";
    case 501: return "Not Implemented";
    case 503: return "Service Unavailable";
    case 504: return "Gateway Timeout";
    case 505: return "HTTP Version Not Supported";
    default: return "Error";
    }
}

/* --- responses --- */

/* The next request may be read (or the connection closed). */
static void request_done(hconn *hc)
{
    if (hc->body) evbuffer_free(hc->body);
    hc->body = NULL;
    hc->active = NULL;
    hc->state = HEAD;
    if (!hc->keep_alive || hc->eof) mp_conn_close_after_flush(hc->c);
    else mp_conn_hold(hc->c, 0);
}

/* Status line and headers; a body of len bytes follows unless streaming. */
static void head(hconn *hc, int status, const char *type, long long len)
{
    char buf[512];
    int n = snprintf(buf, sizeof buf, "HTTP/1.1 %d %s\r\nContent-Type: %s\r\n", status, reason(status), type);
    if (len >= 0) n += snprintf(buf + n, sizeof buf - (size_t)n, "Content-Length: %lld\r\n", len);
    else if (hc->http11) n += snprintf(buf + n, sizeof buf - (size_t)n, "Transfer-Encoding: chunked\r\n");
    if (status == 429 || status == 503) n += snprintf(buf + n, sizeof buf - (size_t)n, "Retry-After: 1\r\n");
    if (hc->reqid[0]) n += snprintf(buf + n, sizeof buf - (size_t)n, "X-Request-Id: %s\r\n", hc->reqid);
    if (hc->allow) n += snprintf(buf + n, sizeof buf - (size_t)n, "Allow: %s\r\n", hc->allow);
    const char *origin = hc->h->s->cfg.cors_origin;
    if (origin[0]) /* only when the operator allows other origins */
        n += snprintf(buf + n, sizeof buf - (size_t)n,
                      "Access-Control-Allow-Origin: %.200s\r\nAccess-Control-Expose-Headers: X-Request-Id, Retry-After\r\n"
                      "Vary: Origin\r\n", origin);
    if (origin[0] && hc->allow && !strcmp(hc->method, "OPTIONS"))
        n += snprintf(buf + n, sizeof buf - (size_t)n,
                      "Access-Control-Allow-Methods: %s\r\nAccess-Control-Allow-Headers: Authorization, Content-Type, "
                      "Accept, X-Request-Id\r\nAccess-Control-Max-Age: 600\r\n", hc->allow);
    if (!hc->keep_alive || (len < 0 && !hc->http11)) n += snprintf(buf + n, sizeof buf - (size_t)n, "Connection: close\r\n");
    n += snprintf(buf + n, sizeof buf - (size_t)n, "\r\n");
    mp_conn_send(hc->c, buf, (size_t)n);
    mp_metrics_http(&hc->h->s->metrics, status);
}

/* A complete response; the request is done. */
static void respond(hconn *hc, int status, const char *type, const char *body, size_t len)
{
    head(hc, status, type, (long long)len);
    if (!hc->head_only && len) mp_conn_send(hc->c, body, len);
    request_done(hc);
}

static void respond_error(hconn *hc, int code, const char *msg)
{
    mp_log(MP_LOG_INFO, "http %s %s %s rejected request_id=%s status=%d %s: %s", mp_conn_peer(hc->c), hc->method,
           hc->path, hc->reqid, mp_http_status(code), mp_proto_code_name(code), msg);
    char *text = mp_proto_error_body(code, msg);
    respond(hc, mp_http_status(code), "application/json", text ? text : "{}", text ? strlen(text) : 2);
    free(text);
}

/* An answer to a request we cannot read further: then the connection
 * closes (its body, if any, is not read). */
static void refuse_request(hconn *hc, int status, const char *msg)
{
    char *text = mp_proto_error_body(status == 413 ? MP_ETOOLARGE : MP_EREQUEST, msg);
    hc->keep_alive = 0;
    respond(hc, status, "application/json", text ? text : "{}", text ? strlen(text) : 2);
    free(text);
}

static void chunk(hconn *hc, const char *p, size_t n)
{
    if (!hc->http11) { /* HTTP/1.0: the body runs to the close */
        mp_conn_send(hc->c, p, n);
        return;
    }
    char size[32];
    int k = snprintf(size, sizeof size, "%zx\r\n", n);
    mp_conn_send(hc->c, size, (size_t)k);
    mp_conn_send(hc->c, p, n);
    mp_conn_send(hc->c, "\r\n", 2);
}

/* --- partition requests --- */

static void finish(hreq *q);

static void on_done(evutil_socket_t fd, short what, void *arg)
{
    (void)fd, (void)what;
    finish(arg);
}

/* The body of a synchronous POST /v1/parts: {"v","id","layers":[layer
 * events],"summary"}. */
static void finish_mesh(hconn *hc, hreq *q)
{
    struct evbuffer *b = evbuffer_new();
    if (!b) return respond_error(hc, MP_ENOMEM, "out of memory writing the results");
    evbuffer_add_printf(b, "{\"v\":%d,\"id\":%s,\"layers\":[", MP_PROTO_VERSION, q->id);
    for (size_t k = 0; k < q->nlayers; k++)
        evbuffer_add_printf(b, "%s%s", k ? "," : "", q->bodies[k] ? q->bodies[k] : "null");
    json_error_t je;
    json_t *ev = q->summary ? json_loads(q->summary, 0, &je) : NULL;
    char *sum = ev ? mp_proto_dump(json_object_get(ev, "summary")) : NULL;
    evbuffer_add_printf(b, "],\"summary\":%s}", sum ? sum : "null");
    free(sum);
    json_decref(ev);
    size_t len = evbuffer_get_length(b);
    respond(hc, 200, "application/json", (const char *)evbuffer_pullup(b, -1), len);
    evbuffer_free(b);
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
            if (hc->http11) mp_conn_send(hc->c, "0\r\n\r\n", 5);
            else hc->keep_alive = 0;
            request_done(hc);
        } else if (q->mesh) {
            finish_mesh(hc, q);
        } else if (!q->multi) {
            const char *b = q->bodies[0] ? q->bodies[0] : "{\"error\":{\"code\":\"out_of_memory\",\"message\":\"\"}}";
            respond(hc, mp_http_status(q->first_code), "application/json", b, strlen(b));
        } else {
            struct evbuffer *b = evbuffer_new();
            if (b) {
                evbuffer_add_printf(b, "{\"v\":%d,\"id\":%s,\"results\":[", MP_PROTO_VERSION, q->id);
                for (size_t k = 0; k < q->nlayers; k++)
                    evbuffer_add_printf(b, "%s%s", k ? "," : "", q->bodies[k] ? q->bodies[k] : "null");
                evbuffer_add(b, "]}", 2);
                size_t n = evbuffer_get_length(b);
                respond(hc, 200, "application/json", (const char *)evbuffer_pullup(b, -1), n);
                evbuffer_free(b);
            } else {
                respond_error(hc, MP_ENOMEM, "out of memory writing the results");
            }
        }
    }
    mp_sink_close(h->s, &q->sink);
    event_free(q->done);
    for (size_t k = 0; k < q->nlayers; k++) free(q->bodies[k]);
    free(q->bodies);
    free(q->summary);
    if (q->prev) q->prev->next = q->next;
    else h->active = q->next;
    if (q->next) q->next->prev = q->prev;
    h->nactive--;
    free(q);
}

static void deliver(mp_sink *k, mp_job *j, const mp_msg *m)
{
    hreq *q = k->owner;
    hconn *hc = q->hc;
    if (!hc) return;
    if (q->mesh && m->terminal && j->layer < 0) { /* a mesh refused as a whole: its status */
        q->ndone = q->nlayers;
        q->hc = NULL;
        hc->active = NULL;
        const char *t = m->text ? m->text : "";
        respond(hc, mp_http_status(m->code), q->stream ? "application/x-ndjson" : "application/json", t, strlen(t));
        event_active(q->done, EV_READ, 0);
        return;
    }
    if (q->mesh && !m->terminal && j->layer < 0 && !q->stream) { /* the summary */
        if (!q->summary && m->text) q->summary = strdup(m->text);
        return;
    }
    if (q->stream) {
        if (!q->started) {
            if (m->terminal && m->code != MP_OK && q->nlayers == 1 && !q->mesh) { /* refused outright: a real status */
                q->ndone = 1;
                q->hc = NULL;
                hc->active = NULL;
                const char *t = m->text ? m->text : "";
                respond(hc, mp_http_status(m->code), "application/x-ndjson", t, strlen(t));
                event_active(q->done, EV_READ, 0);
                return;
            }
            head(hc, 200, "application/x-ndjson", -1);
            q->started = 1;
        }
        if (m->text && !hc->head_only) chunk(hc, m->text, strlen(m->text));
    } else if (m->terminal) {
        size_t at = j->layer >= 0 ? (size_t)j->layer : 0;
        if (at < q->nlayers && !q->bodies[at] && m->text) q->bodies[at] = strdup(m->text);
        if (!q->multi) q->first_code = m->code;
    }
    if (m->terminal && ++q->ndone == q->nlayers) event_active(q->done, EV_READ, 0);
}

static const mp_sink_ops http_sink = {deliver};

/* 1 when the request carries the right token; a wrong one counts against
 * the client's address. */
static int authorized(hconn *hc)
{
    const char *want = hc->h->s->cfg.auth_token;
    if (!want[0]) return 1;
    if (mp_conn_auth_blocked(hc->c)) return 0;
    int ok = !strncasecmp(hc->auth, "Bearer ", 7) && mp_tcp_token_equal(hc->auth + 7, want);
    if (!ok) mp_conn_auth_failed(hc->c);
    return ok;
}

static void start_partition(hconn *hc, int rc, mp_proto_request *r, const mp_error *err);

/* A large body, or a mesh, comes back from the parser thread. */
static void on_parsed(void *user, int rc, mp_proto_request *r, const char *id, const mp_error *err)
{
    (void)id;
    hconn *hc = user;
    hc->parsing = NULL;
    start_partition(hc, rc, r, err);
}

static void partition(hconn *hc)
{
    mp_http *h = hc->h;
    mp_srv *s = h->s;
    atomic_fetch_add(&s->metrics.requests_http, 1);
    if (s->draining) return respond_error(hc, MP_EDRAIN, "the daemon is shutting down; send this to another instance");
    size_t len = evbuffer_get_length(hc->body);
    mp_proto_limits lim = {(size_t)s->cfg.max_layers, s->cfg.max_deadline_ms, (size_t)s->cfg.max_mesh_triangles};
    if (len >= MP_PARSER_ASYNC_BYTES) { /* parsed on the parser thread: the others go on meanwhile */
        char *copy = malloc(len);
        if (copy) evbuffer_remove(hc->body, copy, len);
        if (copy && (hc->parsing = mp_parser_submit(s->parser, copy, len, &lim, on_parsed, hc))) return;
        if (copy) evbuffer_add(hc->body, copy, len);
        free(copy);
    }
    const char *body = (const char *)evbuffer_pullup(hc->body, -1);
    mp_proto_request *r;
    mp_error err;
    char id[MP_PROTO_MAX_ID + 1];
    int rc = mp_proto_request_parse(body ? body : "", len, &lim, &r, id, &err);
    start_partition(hc, rc, r, &err);
}

/* The parsed request of a POST /v1/partition: its jobs are submitted. */
static void start_partition(hconn *hc, int rc, mp_proto_request *r, const mp_error *err)
{
    mp_http *h = hc->h;
    mp_srv *s = h->s;
    if (rc != MP_OK) return respond_error(hc, rc, err->msg);
    if (r->op != MP_OP_PARTITION) {
        mp_proto_request_free(r);
        return respond_error(hc, MP_EOP, "only \"op\": \"partition\" is served over HTTP; use the TCP protocol for the rest");
    }
    if (!strcmp(r->id, "null")) snprintf(r->id, sizeof r->id, "\"%s\"", hc->reqid); /* the job's id */
    hreq *q = calloc(1, sizeof *q);
    if (q) q->bodies = calloc(r->part ? r->part->nrows : r->nlayers, sizeof *q->bodies);
    if (q) q->done = event_new(s->base, -1, 0, on_done, q);
    if (!q || !q->bodies || !q->done) {
        if (q) free(q->bodies);
        if (q && q->done) event_free(q->done);
        free(q);
        mp_proto_request_free(r);
        return respond_error(hc, MP_ENOMEM, "out of memory");
    }
    q->h = h, q->hc = hc, q->nlayers = r->nlayers, q->multi = r->multi, q->stream = hc->ndjson;
    if (r->part) q->mesh = 1, q->nlayers = r->part->nrows;
    memcpy(q->id, r->id, sizeof q->id);
    q->next = h->active;
    if (h->active) h->active->prev = q;
    h->active = q;
    h->nactive++;
    hc->active = q;
    mp_sink_open(s, &q->sink, &http_sink, q);
    mp_srv_submit(s, &q->sink, r, q->stream ? MP_JOB_EVENTS : MP_JOB_BODY);
    mp_proto_request_free(r);
}

/* --- POST /v1/parts --- */

static int hexval(int c)
{
    return c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1;
}

/* Percent-decodes s[0..n) ('+' is a space) into out (size m); -1 if bad. */
static int unescape(const char *s, size_t n, char *out, size_t m)
{
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        int c = (unsigned char)s[i];
        if (c == '%') {
            if (i + 2 >= n || hexval(s[i + 1]) < 0 || hexval(s[i + 2]) < 0) return -1;
            c = hexval(s[i + 1]) * 16 + hexval(s[i + 2]), i += 2;
        } else if (c == '+') {
            c = ' ';
        }
        if (k + 1 >= m || c == 0) return -1;
        out[k++] = (char)c;
    }
    out[k] = 0;
    return 0;
}

/* A query value as JSON: a number, true/false/null, else a string. */
static json_t *query_value(const char *v)
{
    char *end;
    double d = strtod(v, &end);
    if (*v && !*end && end != v) return d == (double)(long long)d && fabs(d) < 9e15 ? json_integer((json_int_t)d) : json_real(d);
    if (!strcmp(v, "true") || !strcmp(v, "false")) return json_boolean(!strcmp(v, "true"));
    if (!strcmp(v, "null")) return json_null();
    return json_string(v);
}

/* The request's members from the query and Content-Type: slicing and id
 * at the top, everything else into params.  NULL with *why on error. */
static json_t *mesh_args(const hconn *hc, char *why, size_t n)
{
    static const char *const top[] = {"id", "layer_height", "first_z", "axis", "publish", "output", "format", "z", "svg"};
    json_t *args = json_pack("{s:s,s:{}}", "op", "partition_mesh", "params");
    const char *ct = hc->ctype;
    const char *fmt = !strncasecmp(ct, "model/stl", 9) ? "stl" : !strncasecmp(ct, "model/obj", 9) ? "obj"
                    : !strncasecmp(ct, "model/off", 9) || !strncasecmp(ct, "model/x-off", 11) ? "off" : NULL;
    if (args && fmt) json_object_set_new(args, "mesh_format", json_string(fmt));
    for (const char *q = hc->query; args && *q;) {
        size_t len = strcspn(q, "&"), eq = strcspn(q, "=");
        char key[64], val[512];
        if (eq > len) eq = len;
        if (unescape(q, eq, key, sizeof key) || unescape(q + (eq < len ? eq + 1 : eq), eq < len ? len - eq - 1 : 0, val, sizeof val)) {
            snprintf(why, n, "query: '%.*s' is not a valid key=value", (int)(len < 60 ? len : 60), q);
            json_decref(args);
            return NULL;
        }
        size_t t = 0;
        while (t < sizeof top / sizeof *top && strcmp(key, top[t])) t++;
        json_t *v = query_value(val);
        if (!strcmp(key, "z")) { /* z=0.1,0.3,... */
            json_decref(v);
            v = json_array();
            for (char *p = val, *e; v && *p; p = *e ? e + 1 : e) {
                e = p + strcspn(p, ",");
                char c = *e;
                *e = 0;
                json_array_append_new(v, query_value(p));
                *e = c;
            }
        }
        if (!strcmp(key, "format")) json_object_set_new(args, "mesh_format", v); /* ?format= names the mesh's */
        else if (!strcmp(key, "output")) json_object_set_new(args, "format", v);
        else if (t < sizeof top / sizeof *top) json_object_set_new(args, key, v);
        else json_object_set_new(json_object_get(args, "params"), key, v);
        q += len + (q[len] == '&');
    }
    if (!args) snprintf(why, n, "out of memory");
    return args;
}

static void parts(hconn *hc)
{
    mp_http *h = hc->h;
    mp_srv *s = h->s;
    atomic_fetch_add(&s->metrics.requests_http, 1);
    if (s->draining) return respond_error(hc, MP_EDRAIN, "the daemon is shutting down; send this to another instance");
    char why[160];
    json_t *args = mesh_args(hc, why, sizeof why);
    if (!args) return respond_error(hc, MP_EREQUEST, why);
    char *text = mp_proto_dump(args);
    json_decref(args);
    size_t len = evbuffer_get_length(hc->body);
    char *mesh = malloc(len ? len : 1);
    mp_proto_limits lim = {(size_t)s->cfg.max_layers, s->cfg.max_deadline_ms, (size_t)s->cfg.max_mesh_triangles};
    if (text && mesh) {
        evbuffer_remove(hc->body, mesh, len);
        if ((hc->parsing = mp_parser_submit_mesh(s->parser, mesh, len, text, &lim, on_parsed, hc))) return;
    }
    free(text), free(mesh);
    respond_error(hc, MP_ENOMEM, "out of memory reading the mesh (or the parser is full: retry)");
}

/* --- routing --- */

/* The methods each path allows. */
static const char *const post_paths[] = {"/v1/partition", "/v1/parts"};
static const char *const get_paths[] = {"/healthz", "/readyz", "/metrics", "/v1/version"};

/* The POST endpoints: authorized, then run. */
static void post(hconn *hc, void (*run)(hconn *))
{
    if (!authorized(hc)) {
        hc->keep_alive = 0;
        return respond_error(hc, MP_EAUTH, mp_conn_auth_blocked(hc->c)
                                               ? "too many wrong tokens from this address; try again in a minute"
                                               : "missing or wrong 'Authorization: Bearer' token");
    }
    run(hc);
}

/* GET of a probe, the metrics or the version. */
static void get_resource(hconn *hc)
{
    mp_http *h = hc->h;
    const char *path = hc->path;
    if (!strcmp(path, "/healthz")) return respond(hc, 200, "text/plain", "ok\n", 3);
    if (!strcmp(path, "/readyz")) {
        int ready = !h->s->draining && mp_queue_length(h->s->queue) < mp_queue_capacity(h->s->queue);
        const char *t = ready ? "ready\n" : h->s->draining ? "draining\n" : "queue full\n";
        return respond(hc, ready ? 200 : 503, "text/plain", t, strlen(t));
    }
    if (!strcmp(path, "/metrics")) {
        char *text = mp_metrics_render(&h->s->metrics, &h->s->cfg, mp_queue_length(h->s->queue),
                                       mp_queue_capacity(h->s->queue), h->s->draining);
        respond(hc, text ? 200 : 503, "text/plain; version=0.0.4", text ? text : "", text ? strlen(text) : 0);
        free(text);
        return;
    }
    char v[96];
    snprintf(v, sizeof v, "{\"version\":\"%s\",\"protocol\":%d}", MP_VERSION, MP_PROTO_VERSION);
    respond(hc, 200, "application/json", v, strlen(v));
}

static void route(hconn *hc)
{
    const char *m = hc->method, *path = hc->path;
    const mp_web_file *page = mp_web_find(path);
    int is_post = 0, known = page != NULL, cors = hc->h->s->cfg.cors_origin[0] != 0;
    for (size_t k = 0; k < 2; k++) is_post |= !strcmp(path, post_paths[k]);
    for (size_t k = 0; k < 4; k++) known |= !strcmp(path, get_paths[k]);
    if (!known && !is_post)
        return respond_error(hc, MP_ENOTFOUND, "no such resource (GET / for the page; POST /v1/partition /v1/parts; "
                                               "GET /healthz /readyz /metrics /v1/version)");
    /* OPTIONS is a method here only when other origins may call (CORS) */
    hc->allow = is_post ? (cors ? "POST, OPTIONS" : "POST") : cors ? "GET, HEAD, OPTIONS" : "GET, HEAD";
    if (!strcmp(m, "OPTIONS") && cors) return respond(hc, 204, "text/plain", "", 0); /* a preflight */
    int get = !strcmp(m, "GET") || !strcmp(m, "HEAD");
    if (is_post ? strcmp(m, "POST") : !get) {
        char why[200];
        snprintf(why, sizeof why, "%s is not allowed on %s: use %s", m, path, hc->allow);
        return respond_error(hc, MP_EMETHOD, why);
    }
    hc->allow = NULL;
    if (page) return respond(hc, 200, page->type, (const char *)page->data, page->len);
    if (is_post) return post(hc, !strcmp(path, "/v1/parts") ? parts : partition);
    get_resource(hc);
}

/* The request is read: answer it, reading nothing more until then. */
static void dispatch(hconn *hc)
{
    static unsigned long long counter;
    if (!hc->reqid[0]) /* unique in this process, distinct across restarts */
        snprintf(hc->reqid, sizeof hc->reqid, "mp-%llx-%llu", (unsigned long long)hc->h->started, ++counter);
    hc->state = BUSY;
    mp_conn_end(hc->c);
    mp_conn_hold(hc->c, 1);
    route(hc);
}

/* --- parsing --- */

static int is_tchar(int ch)
{
    return isalnum(ch) || (ch && strchr("!#$%&'*+-.^_`|~", ch));
}

/* 1 if the comma-separated list v holds token t (any case). */
static int has_token(const char *v, const char *t)
{
    size_t n = strlen(t);
    while (*v) {
        while (*v == ' ' || *v == '\t' || *v == ',') v++;
        size_t k = strcspn(v, ", \t");
        if (k == n && !strncasecmp(v, t, n)) return 1;
        v += k;
    }
    return 0;
}

/* One header line "Name: value" (no CRLF); 0, or an HTTP status. */
static int header(hconn *hc, char *line)
{
    char *colon = strchr(line, ':');
    if (!colon || colon == line) return 400;
    for (char *p = line; p < colon; p++)
        if (!is_tchar((unsigned char)*p)) return 400; /* "Transfer-Encoding : chunked" is not a header */
    *colon = 0;
    char *v = colon + 1, *e = v + strlen(v);
    while (*v == ' ' || *v == '\t') v++;
    while (e > v && (e[-1] == ' ' || e[-1] == '\t')) *--e = 0;
    if (!strcasecmp(line, "Content-Length")) {
        if (!*v || strspn(v, "0123456789") != strlen(v) || strlen(v) > 15) return 400;
        long long n = atoll(v);
        if (hc->length >= 0 && hc->length != n) return 400;
        hc->length = n;
    } else if (!strcasecmp(line, "Transfer-Encoding")) {
        if (strcasecmp(v, "chunked")) return 501;
        if (hc->chunked) return 400;
        hc->chunked = 1;
    } else if (!strcasecmp(line, "Connection")) {
        if (has_token(v, "close")) hc->keep_alive = 0;
        else if (has_token(v, "keep-alive")) hc->keep_alive = 1;
    } else if (!strcasecmp(line, "Expect")) {
        if (strcasecmp(v, "100-continue")) return 417;
        hc->expect = 1;
    } else if (!strcasecmp(line, "Accept")) {
        hc->ndjson = strstr(v, "application/x-ndjson") != NULL;
    } else if (!strcasecmp(line, "X-Request-Id")) {
        size_t n = strlen(v);
        if (n && n < 64 && strspn(v, "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789._-") == n)
            snprintf(hc->reqid, sizeof hc->reqid, "%s", v); /* anything else is replaced by a generated one */
    } else if (!strcasecmp(line, "Content-Type")) {
        snprintf(hc->ctype, sizeof hc->ctype, "%s", v);
    } else if (!strcasecmp(line, "Authorization")) {
        snprintf(hc->auth, sizeof hc->auth, "%s", v);
    }
    return 0;
}

/* The request line and headers in text (NUL-terminated, CRLF or LF line
 * ends, without the blank line): 0, or an HTTP status. */
static int parse_head(hconn *hc, char *text)
{
    char *save = NULL, *line = strtok_r(text, "\n", &save);
    if (!line) return 400;
    size_t n = strlen(line);
    if (n && line[n - 1] == '\r') line[--n] = 0;
    char target[1024], version[16];
    if (sscanf(line, "%7s %1023s %15s", hc->method, target, version) != 3) return 400;
    if (strncmp(version, "HTTP/1.", 7) || (version[7] != '0' && version[7] != '1') || version[8]) return 505;
    hc->http11 = version[7] == '1';
    hc->keep_alive = hc->http11;
    for (const char *p = hc->method; *p; p++)
        if (!isupper((unsigned char)*p)) return 400;
    size_t plen = strcspn(target, "?");
    snprintf(hc->path, sizeof hc->path, "%.*s", (int)(plen < sizeof hc->path ? plen : sizeof hc->path - 1), target);
    snprintf(hc->query, sizeof hc->query, "%s", target[plen] ? target + plen + 1 : "");
    hc->head_only = !strcmp(hc->method, "HEAD");
    while ((line = strtok_r(NULL, "\n", &save))) {
        n = strlen(line);
        if (n && line[n - 1] == '\r') line[--n] = 0;
        if (!n) break;
        if (line[0] == ' ' || line[0] == '\t') return 400; /* obsolete line folding */
        int st = header(hc, line);
        if (st) return st;
    }
    if (hc->chunked && hc->length >= 0) return 400;
    return 0;
}

static void start_request(hconn *hc)
{
    hc->method[0] = hc->path[0] = hc->auth[0] = hc->query[0] = hc->ctype[0] = hc->reqid[0] = 0;
    hc->allow = NULL;
    hc->http11 = hc->keep_alive = hc->head_only = hc->ndjson = hc->expect = hc->chunked = 0;
    hc->length = -1;
    hc->left = 0;
    hc->scanned = 0;
    hc->body = evbuffer_new();
}

/* Reads the head when it is complete; 1 when it is. */
static int read_head(hconn *hc, struct evbuffer *in)
{
    size_t have = evbuffer_get_length(in);
    struct evbuffer_ptr from;
    evbuffer_ptr_set(in, &from, hc->scanned > 3 ? hc->scanned - 3 : 0, EVBUFFER_PTR_SET);
    struct evbuffer_ptr end = evbuffer_search(in, "\r\n\r\n", 4, &from);
    size_t skip = 4;
    if (end.pos < 0) { /* bare LF line ends, which RFC 9112 lets a server accept */
        end = evbuffer_search(in, "\n\n", 2, &from);
        skip = 2;
    }
    if (end.pos < 0) {
        if (have > MAX_HEAD) return refuse_request(hc, 431, "request line and headers over 64 KiB"), 0;
        hc->scanned = have;
        if (have) mp_conn_begin(hc->c);
        return 0;
    }
    size_t n = (size_t)end.pos;
    if (n > MAX_HEAD) return refuse_request(hc, 431, "request line and headers over 64 KiB"), 0;
    char *text = malloc(n + 1);
    if (!text) return refuse_request(hc, 503, "out of memory reading the request"), 0;
    evbuffer_remove(in, text, n);
    evbuffer_drain(in, skip);
    text[n] = 0;
    if (!hc->body) start_request(hc);
    int st = hc->body ? parse_head(hc, text) : 503;
    free(text);
    if (st) {
        char msg[96];
        snprintf(msg, sizeof msg, "malformed request (%d %s)", st, reason(st));
        return refuse_request(hc, st, msg), 0;
    }
    long max = hc->h->s->cfg.max_request_bytes;
    if (hc->length > max) {
        char msg[96];
        snprintf(msg, sizeof msg, "the body is over %ld bytes", max);
        return refuse_request(hc, 413, msg), 0;
    }
    if (hc->expect && (hc->length > 0 || hc->chunked)) {
        char cont[64];
        int k = snprintf(cont, sizeof cont, "HTTP/1.1 100 Continue\r\n\r\n");
        mp_conn_send(hc->c, cont, (size_t)k);
    }
    hc->state = hc->chunked ? CHUNK_SIZE : BODY;
    hc->left = hc->length > 0 ? (size_t)hc->length : 0;
    return 1;
}

/* One chunk-size line; 1 when read. */
static int read_chunk_size(hconn *hc, struct evbuffer *in)
{
    size_t eol = 0;
    struct evbuffer_ptr p = evbuffer_search_eol(in, NULL, &eol, EVBUFFER_EOL_CRLF);
    if (p.pos < 0) {
        if (evbuffer_get_length(in) > MAX_CHUNK_LINE) refuse_request(hc, 400, "chunk size line too long");
        return 0;
    }
    char line[MAX_CHUNK_LINE + 1];
    size_t n = (size_t)p.pos;
    if (n > MAX_CHUNK_LINE) return refuse_request(hc, 400, "chunk size line too long"), 0;
    evbuffer_remove(in, line, n);
    evbuffer_drain(in, eol);
    line[n] = 0;
    char *end;
    errno = 0;
    unsigned long long size = strtoull(line, &end, 16);
    if (end == line || errno || (*end && *end != ';' && *end != ' ' && *end != '\t'))
        return refuse_request(hc, 400, "malformed chunk size"), 0;
    if (size + evbuffer_get_length(hc->body) > (unsigned long long)hc->h->s->cfg.max_request_bytes) {
        char msg[96];
        snprintf(msg, sizeof msg, "the body is over %ld bytes", hc->h->s->cfg.max_request_bytes);
        return refuse_request(hc, 413, msg), 0;
    }
    hc->left = (size_t)size;
    hc->state = size ? CHUNK_DATA : TRAILER;
    return 1;
}

/* What the input holds of the current request, state by state. */
static void on_data(mp_conn *c)
{
    hconn *hc = mp_conn_user(c);
    struct evbuffer *in = mp_conn_input(c);
    while (mp_conn_ready(c) && hc->state != BUSY) {
        size_t have = evbuffer_get_length(in);
        if (hc->state == HEAD) {
            if (!read_head(hc, in)) return;
        } else if (hc->state == BODY || hc->state == CHUNK_DATA) {
            size_t take = have < hc->left ? have : hc->left;
            if (take) evbuffer_remove_buffer(in, hc->body, take), hc->left -= take;
            if (hc->left) {
                mp_conn_begin(c);
                return;
            }
            if (hc->state == BODY) dispatch(hc);
            else hc->state = CHUNK_END;
        } else if (hc->state == CHUNK_SIZE) {
            if (!read_chunk_size(hc, in)) return mp_conn_begin(c);
        } else if (hc->state == CHUNK_END || hc->state == TRAILER) {
            size_t eol = 0;
            struct evbuffer_ptr p = evbuffer_search_eol(in, NULL, &eol, EVBUFFER_EOL_CRLF);
            if (p.pos < 0) {
                if (have > MAX_CHUNK_LINE) refuse_request(hc, 400, "malformed chunked body");
                return mp_conn_begin(c);
            }
            size_t n = (size_t)p.pos;
            evbuffer_drain(in, n + eol);
            if (hc->state == CHUNK_END) {
                if (n) return refuse_request(hc, 400, "chunk data longer than its size");
                hc->state = CHUNK_SIZE;
            } else if (n == 0) {
                dispatch(hc); /* trailer fields (n > 0) are skipped */
            }
        }
    }
}

/* --- connection hooks --- */

static int on_open(mp_conn *c)
{
    hconn *hc = calloc(1, sizeof *hc);
    if (!hc) return -1;
    hc->c = c;
    hc->h = mp_conn_arg(c);
    hc->state = HEAD;
    mp_conn_set_user(c, hc);
    mp_conn_authed(c); /* HTTP checks the token per request, before reading a body */
    return 0;
}

/* The client shut down its side.  A request being answered still gets its
 * answer (a half-closed client is there); to tell that from a client gone
 * for good, a sync request gets a "102 Processing": a closed socket
 * answers it with a reset, which the watch sees. */
static void on_eof(mp_conn *c)
{
    hconn *hc = mp_conn_user(c);
    hc->eof = 1;
    if (hc->state != BUSY) {
        on_data(c);
        if (hc->state != BUSY) {
            mp_conn_close_after_flush(c);
            return;
        }
    }
    if (hc->active && !hc->active->stream && hc->http11 && !hc->probed) {
        static const char probe[] = "HTTP/1.1 102 Processing\r\n\r\n";
        mp_conn_send(c, probe, sizeof probe - 1);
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
    if (hc->body) evbuffer_free(hc->body);
    free(hc);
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
    refuse_request(hc, 408, msg);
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

static const mp_conn_ops http_ops = {"http", on_open, on_data, on_eof, on_close, busy, on_timeout, refuse};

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
    h->s = s;
    h->started = (long long)time(NULL);
    h->l = mp_listen(g, hostport, s->cfg.max_http_connections, &http_ops, h, port);
    h->watch = h->l ? event_new(s->base, -1, EV_PERSIST, on_watch, h) : NULL;
    if (!h->l || !h->watch) {
        free(h);
        return NULL;
    }
    struct timeval tv = {0, 250000};
    event_add(h->watch, &tv);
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
