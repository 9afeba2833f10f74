/*
 * http.c - HTTP/1.1 on conn.c's connections (http.h, http_private.h): a
 * request read (framed by httpparse.h) and answered.
 *
 * A small HTTP/1.1 server for this API only: one request at a time per
 * connection (pipelined ones wait their turn), keep-alive, Content-Length
 * or chunked request bodies, "Expect: 100-continue", chunked streaming of
 * events.  Header names are checked strictly (RFC 9112 5.1: no white space
 * before the colon, no line folding); a Transfer-Encoding other than
 * chunked is refused, never ignored.  What a request asks is the API's
 * (api.c), reached through the routes table it gives (h->routes), so this
 * file takes nothing from that one.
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


int mp_http_status(int code)
{
    return mp_proto_code_http(code); /* (the error tables' HTTP column) */
}

/* The next request may be read (or the connection closed). */
void mp__http_done(hconn *hc)
{
    hc->active = NULL;
    free(hc->body);
    hc->body = NULL, hc->body_len = hc->body_cap = 0;
    if (!hc->keep_alive || hc->eof || mp__http_start_request(hc)) mp_conn_close_after_flush(hc->c);
    else mp_conn_hold(hc->c, 0);
}

/* Status line and headers; a body of len bytes follows unless streaming. */
void mp__http_head(hconn *hc, int status, const char *type, long long len)
{
    char buf[512];
    int n = snprintf(buf, sizeof buf, "HTTP/1.1 %d %s\r\nContent-Type: %s\r\n", status, mp_httpp_reason(status), type);
    if (len >= 0) n += snprintf(buf + n, sizeof buf - (size_t)n, "Content-Length: %lld\r\n", len);
    else if (hc->p.http11) n += snprintf(buf + n, sizeof buf - (size_t)n, "Transfer-Encoding: chunked\r\n");
    if (status == 429 || status == 503) n += snprintf(buf + n, sizeof buf - (size_t)n, "Retry-After: 1\r\n");
    if (hc->reqid[0]) n += snprintf(buf + n, sizeof buf - (size_t)n, "X-Request-Id: %s\r\n", hc->reqid);
    if (hc->allow) n += snprintf(buf + n, sizeof buf - (size_t)n, "Allow: %s\r\n", hc->allow);
    const char *origin = hc->h->s->cfg.cors_origin;
    if (origin[0]) /* only when the operator allows other origins */
        n += snprintf(buf + n, sizeof buf - (size_t)n,
                      "Access-Control-Allow-Origin: %.200s\r\nAccess-Control-Expose-Headers: X-Request-Id, Retry-After\r\n"
                      "Vary: Origin\r\n", origin);
    if (origin[0] && hc->allow && !strcmp(hc->p.method, "OPTIONS"))
        n += snprintf(buf + n, sizeof buf - (size_t)n,
                      "Access-Control-Allow-Methods: %s\r\nAccess-Control-Allow-Headers: Authorization, Content-Type, "
                      "Accept, X-Request-Id\r\nAccess-Control-Max-Age: 600\r\n", hc->allow);
    if (!hc->keep_alive || (len < 0 && !hc->p.http11)) n += snprintf(buf + n, sizeof buf - (size_t)n, "Connection: close\r\n");
    n += snprintf(buf + n, sizeof buf - (size_t)n, "\r\n");
    mp_conn_send(hc->c, buf, (size_t)n);
    mp_metrics_http(&hc->h->s->metrics, status);
}

/* A complete response; the request is done. */
void mp__http_respond(hconn *hc, int status, const char *type, const char *body, size_t len)
{
    mp__http_head(hc, status, type, (long long)len);
    if (!hc->head_only && len) mp_conn_send(hc->c, body, len);
    mp__http_done(hc);
}

void mp__http_respond_error(hconn *hc, int code, const char *msg)
{
    mp_log(MP_LOG_INFO, "http %s %s %s rejected request_id=%s status=%d %s: %s", mp_conn_peer(hc->c), hc->p.method,
           hc->p.path, hc->reqid, mp_http_status(code), mp_proto_code_name(code), msg);
    char *text = mp_proto_error_body(code, msg);
    mp__http_respond(hc, mp_http_status(code), "application/json", text ? text : "{}", text ? strlen(text) : 2);
    free(text);
}

/* An answer to a request we cannot read further: then the connection
 * closes (its body, if any, is not read). */
void mp__http_refuse(hconn *hc, int status, const char *msg)
{
    char *text = mp_proto_error_body(status == 413 ? MP_ETOOLARGE : MP_EREQUEST, msg);
    hc->keep_alive = 0;
    mp__http_respond(hc, status, "application/json", text ? text : "{}", text ? strlen(text) : 2);
    free(text);
}

void mp__http_chunk(hconn *hc, const char *p, size_t n)
{
    if (!hc->p.http11) { /* HTTP/1.0: the body runs to the close */
        mp_conn_send(hc->c, p, n);
        return;
    }
    char size[32];
    int k = snprintf(size, sizeof size, "%zx\r\n", n);
    mp_conn_send(hc->c, size, (size_t)k);
    mp_conn_send(hc->c, p, n);
    mp_conn_send(hc->c, "\r\n", 2);
}

/* The request is read (or refused from its head): answer it with run,
 * reading nothing more until then. */
static void dispatch(hconn *hc, void (*run)(hconn *))
{
    static unsigned long long counter;
    if (!hc->reqid[0]) /* unique in this process, distinct across restarts */
        snprintf(hc->reqid, sizeof hc->reqid, "mp-%llx-%llu", (unsigned long long)hc->h->started, ++counter);
    hc->state = BUSY;
    mp_conn_end(hc->c);
    mp_conn_hold(hc->c, 1);
    run(hc);
}

/* A fresh request: the decoder, the request id and an empty body. */
int mp__http_start_request(hconn *hc)
{
    mp_httpp_init(&hc->p, (size_t)hc->h->s->cfg.max_request_bytes);
    hc->reqid[0] = 0;
    hc->allow = NULL;
    hc->keep_alive = hc->head_only = 0;
    hc->state = READING;
    return 0;
}

/* The head is complete, no body byte read yet: a POST is authorized now
 * (401 and close otherwise), and only then is 100 Continue sent.  A
 * request that is refused whatever its body (no such path, wrong method)
 * is answered at once and the connection closes rather than read a body
 * for nothing.  Returns 1 when the body may be read. */
static int on_head(hconn *hc)
{
    mp_httpp *p = &hc->p;
    hc->keep_alive = p->keep_alive;
    hc->head_only = !strcmp(p->method, "HEAD");
    if (p->request_id[0]) snprintf(hc->reqid, sizeof hc->reqid, "%s", p->request_id);
    int body = p->chunked || p->length > 0, post = !strcmp(p->method, "POST") && hc->h->routes->is_post(p->path);
    if (post && !hc->h->routes->authorized(hc)) {
        hc->keep_alive = 0;
        dispatch(hc, hc->h->routes->deny);
        return 0;
    }
    if (body && !post) {
        hc->keep_alive = 0;
        dispatch(hc, hc->h->routes->route);
        return 0;
    }
    if (body && p->expect_continue && p->http11) { /* (an HTTP/1.0 client's expectation is ignored: RFC 9110 10.1.1) */
        static const char cont[] = "HTTP/1.1 100 Continue\r\n\r\n";
        mp_conn_send(hc->c, cont, sizeof cont - 1);
    }
    return 1;
}

/* Room for n more body bytes: the announced length at once (untouched
 * pages cost nothing), a chunked body doubling from 64 KiB.  0 or -1. */
static int body_room(hconn *hc, size_t n)
{
    if (hc->body_len + n <= hc->body_cap) return 0;
    size_t want = hc->p.length > 0 ? (size_t)hc->p.length : 0, cap = hc->body_cap ? 2 * hc->body_cap : 64 << 10;
    if (want < hc->body_len + n) want = cap > hc->body_len + n ? cap : hc->body_len + n;
    char *b = realloc(hc->body, want);
    if (!b) return -1;
    hc->body = b, hc->body_cap = want;
    return 0;
}

/* What the input holds of the current request, decoded step by step. */
void mp__http_on_data(mp_conn *c)
{
    hconn *hc = mp_conn_user(c);
    struct evbuffer *in = mp_conn_input(c);
    while (mp_conn_ready(c) && hc->state == READING) {
        size_t have = evbuffer_get_length(in), win = have < MP_HTTPP_MAX_HEAD + 2 ? have : MP_HTTPP_MAX_HEAD + 2;
        if (have) mp_conn_begin(c);
        const char *p = win ? (const char *)evbuffer_pullup(in, (ssize_t)win) : "";
        if (!p) { mp__http_refuse(hc, 503, "out of memory reading the request"); return; }
        if (win && p[0] == '{' && hc->p.state == 0 && hc->p.scanned == 0) { /* a JSON line: a medialpart TCP client on the wrong port */
            char why[160];
            if (hc->h->s->tcp_port)
                snprintf(why, sizeof why, "this is medialpartd's HTTP port: its JSON-lines TCP protocol is on port %d",
                         hc->h->s->tcp_port);
            else snprintf(why, sizeof why, "this is medialpartd's HTTP port, and its JSON-lines TCP protocol is off");
            { mp__http_refuse(hc, 400, why); return; }
        }
        size_t used, off, len;
        mp_httpp_step st = mp_httpp_feed(&hc->p, p, win, &used, &off, &len);
        if (st == MP_HTTPP_ERROR) { mp__http_refuse(hc, hc->p.status, hc->p.error); return; }
        if (st == MP_HTTPP_DATA) {
            if (evbuffer_drain(in, off) || body_room(hc, len) || evbuffer_remove(in, hc->body + hc->body_len, len) != (int)len)
                { mp__http_refuse(hc, 503, "out of memory reading the body"); return; }
            hc->body_len += len;
            continue;
        }
        if (evbuffer_drain(in, used)) { mp__http_refuse(hc, 503, "out of memory reading the request"); return; }
        if (st == MP_HTTPP_MORE) return;
        if (st == MP_HTTPP_HEAD && !on_head(hc)) return;
        if (st == MP_HTTPP_DONE) dispatch(hc, hc->h->routes->route);
    }
}
