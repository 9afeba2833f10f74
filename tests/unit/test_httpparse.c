/*
 * test_httpparse.c - the HTTP/1.1 framing decoder (server/httpparse.h),
 * table-driven: each request, the status it gets (0 = complete and
 * valid) and the body it decodes to.  Every case runs whole and fed one
 * byte at a time, and must give the same answer both ways.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "httpparse.h"

typedef struct outcome {
    int status;          /* 0: DONE; -1: incomplete; else the error status */
    char body[256];
    size_t body_len, rest; /* bytes left after the request */
    mp_httpp h;
} outcome;

/* Feeds bytes[0..n) in pieces of `step` as a connection would (keeping
 * what the decoder did not take). */
static outcome run(const char *bytes, size_t n, size_t max_body, size_t step)
{
    outcome o;
    memset(&o, 0, sizeof o);
    mp_httpp_init(&o.h, max_body);
    char *buf = malloc(n + 1);
    size_t have = 0, given = 0;
    o.status = -1;
    for (;;) {
        size_t used, off, len;
        mp_httpp_step s = mp_httpp_feed(&o.h, buf, have, &used, &off, &len);
        if (s == MP_HTTPP_DATA) {
            assert_true(off + len == used && used <= have);
            assert_true(o.body_len + len <= sizeof o.body);
            memcpy(o.body + o.body_len, buf + off, len);
            o.body_len += len;
        }
        assert_true(used <= have);
        memmove(buf, buf + used, have - used);
        have -= used;
        if (s == MP_HTTPP_DONE) {
            o.status = 0;
            break;
        }
        if (s == MP_HTTPP_ERROR) {
            o.status = o.h.status;
            assert_true(o.status >= 400 && o.status < 600);
            assert_true(strlen(o.h.error) > 0);
            break;
        }
        if (s == MP_HTTPP_MORE) {
            if (given == n) break;
            size_t k = n - given < step ? n - given : step;
            memcpy(buf + have, bytes + given, k);
            have += k, given += k;
        }
    }
    o.rest = have + (n - given);
    free(buf);
    return o;
}

typedef struct hcase {
    const char *name, *bytes;
    size_t len;         /* 0: strlen(bytes) */
    int status;
    const char *body;   /* the decoded body when status is 0 */
} hcase;

#define H "Host: a\r\n"
#define NUL_CASE "POST / HTTP/1.1\r\n" H "X-A: a\0b\r\nContent-Length: 2\r\n\r\nab"
static const hcase cases[] = {
    /* framing the issue found loose */
    {"chunk size -1 after a chunk (wraps)", "POST / HTTP/1.1\r\n" H "Transfer-Encoding: chunked\r\n\r\n1\r\na\r\n-1\r\n", 0, 400, NULL},
    {"chunk size of 16 f (over the body limit)", "POST / HTTP/1.1\r\n" H "Transfer-Encoding: chunked\r\n\r\n1\r\na\r\nffffffffffffffff\r\n", 0, 413, NULL},
    {"chunk size of 17 hex digits", "POST / HTTP/1.1\r\n" H "Transfer-Encoding: chunked\r\n\r\n00000000000000001\r\na\r\n0\r\n\r\n", 0, 400, NULL},
    {"chunk size 0x2", "POST / HTTP/1.1\r\n" H "Transfer-Encoding: chunked\r\n\r\n0x2\r\nab\r\n0\r\n\r\n", 0, 400, NULL},
    {"chunk size +2", "POST / HTTP/1.1\r\n" H "Transfer-Encoding: chunked\r\n\r\n+2\r\nab\r\n0\r\n\r\n", 0, 400, NULL},
    {"chunk size ' 2'", "POST / HTTP/1.1\r\n" H "Transfer-Encoding: chunked\r\n\r\n 2\r\nab\r\n0\r\n\r\n", 0, 400, NULL},
    {"chunk size '2 ' (no extension)", "POST / HTTP/1.1\r\n" H "Transfer-Encoding: chunked\r\n\r\n2 \r\nab\r\n0\r\n\r\n", 0, 400, NULL},
    {"chunk line with a bare LF", "POST / HTTP/1.1\r\n" H "Transfer-Encoding: chunked\r\n\r\n2\nab\r\n0\r\n\r\n", 0, 400, NULL},
    {"chunk data longer than its size", "POST / HTTP/1.1\r\n" H "Transfer-Encoding: chunked\r\n\r\n2\r\nabc\r\n0\r\n\r\n", 0, 400, NULL},
    {"chunk extension with a control byte", "POST / HTTP/1.1\r\n" H "Transfer-Encoding: chunked\r\n\r\n2;a=\x01\r\nab\r\n0\r\n\r\n", 0, 400, NULL},
    {"NUL in a header value", NUL_CASE, sizeof NUL_CASE - 1, 400, NULL},
    {"bare CR in a header value", "GET / HTTP/1.1\r\n" H "X-A: a\rb\r\n\r\n", 0, 400, NULL},
    {"control byte in a header value", "GET / HTTP/1.1\r\n" H "X-A: a\x01" "b\r\n\r\n", 0, 400, NULL},
    {"no Host on HTTP/1.1", "GET / HTTP/1.1\r\n\r\n", 0, 400, NULL},
    {"two Host on HTTP/1.1", "GET / HTTP/1.1\r\n" H H "\r\n", 0, 400, NULL},
    {"two Host on HTTP/1.0", "GET / HTTP/1.0\r\n" H H "\r\n", 0, 400, NULL},
    {"tab in the request line", "GET\t/ HTTP/1.1\r\n" H "\r\n", 0, 400, NULL},
    {"two spaces in the request line", "GET  / HTTP/1.1\r\n" H "\r\n", 0, 400, NULL},
    {"junk after the version", "GET / HTTP/1.1 x\r\n" H "\r\n", 0, 400, NULL},
    {"a head ending in bare LF, then CRLF bytes", "POST / HTTP/1.1\n" H "Content-Length: 3\n\nabc\r\n\r\n", 0, 0, "abc"},
    {"Transfer-Encoding on HTTP/1.0", "POST / HTTP/1.0\r\nTransfer-Encoding: chunked\r\n\r\n2\r\nab\r\n0\r\n\r\n", 0, 400, NULL},
    {"a method of 8 letters", "ABCDEFGH / HTTP/1.1\r\n" H "\r\n", 0, 501, NULL},
    {"an unknown method", "BREW / HTTP/1.1\r\n" H "\r\n", 0, 501, NULL},
    {"a lower-case method", "get / HTTP/1.1\r\n" H "\r\n", 0, 501, NULL},
    {"Expect: foo", "POST / HTTP/1.1\r\n" H "Expect: foo\r\nContent-Length: 1\r\n\r\na", 0, 417, NULL},
    /* the rest of RFC 9112's framing */
    {"HTTP/2.0", "GET / HTTP/2.0\r\n" H "\r\n", 0, 505, NULL},
    {"HTTP/1.1x", "GET / HTTP/1.1x\r\n" H "\r\n", 0, 400, NULL},
    {"a target that is not a path", "GET foo HTTP/1.1\r\n" H "\r\n", 0, 400, NULL},
    {"a fragment in the target", "GET /a#b HTTP/1.1\r\n" H "\r\n", 0, 400, NULL},
    {"obsolete line folding", "GET / HTTP/1.1\r\n" H "X-A: a\r\n b\r\n\r\n", 0, 400, NULL},
    {"white space before a colon", "POST / HTTP/1.1\r\n" H "Content-Length : 2\r\n\r\nab", 0, 400, NULL},
    {"a header without a colon", "GET / HTTP/1.1\r\n" H "X-A\r\n\r\n", 0, 400, NULL},
    {"Content-Length and Transfer-Encoding", "POST / HTTP/1.1\r\n" H "Content-Length: 2\r\nTransfer-Encoding: chunked\r\n\r\n", 0, 400, NULL},
    {"Transfer-Encoding twice", "POST / HTTP/1.1\r\n" H "Transfer-Encoding: chunked\r\nTransfer-Encoding: chunked\r\n\r\n", 0, 400, NULL},
    {"Transfer-Encoding: gzip, chunked", "POST / HTTP/1.1\r\n" H "Transfer-Encoding: gzip, chunked\r\n\r\n", 0, 501, NULL},
    {"Content-Length: +2", "POST / HTTP/1.1\r\n" H "Content-Length: +2\r\n\r\nab", 0, 400, NULL},
    {"Content-Length: 2, 2", "POST / HTTP/1.1\r\n" H "Content-Length: 2, 2\r\n\r\nab", 0, 400, NULL},
    {"two Content-Length that differ", "POST / HTTP/1.1\r\n" H "Content-Length: 2\r\nContent-Length: 3\r\n\r\nabc", 0, 400, NULL},
    {"Content-Length of 16 digits", "POST / HTTP/1.1\r\n" H "Content-Length: 1000000000000000\r\n\r\n", 0, 400, NULL},
    {"a body over the limit", "POST / HTTP/1.1\r\n" H "Content-Length: 101\r\n\r\n", 0, 413, NULL},
    {"a chunked body over the limit", "POST / HTTP/1.1\r\n" H "Transfer-Encoding: chunked\r\n\r\n30\r\n012345678901234567890123456789012345678901234567\r\n40\r\n", 0, 413, NULL},
    {"Authorization twice", "GET / HTTP/1.1\r\n" H "Authorization: a\r\nAuthorization: b\r\n\r\n", 0, 400, NULL},
    /* what it accepts */
    {"a GET", "GET /healthz HTTP/1.1\r\n" H "\r\n", 0, 0, ""},
    {"HTTP/1.0 without Host", "GET / HTTP/1.0\r\n\r\n", 0, 0, ""},
    {"empty lines before the request line", "\r\n\r\nGET / HTTP/1.1\r\n" H "\r\n", 0, 0, ""},
    {"a Content-Length body", "POST /v1/partition HTTP/1.1\r\n" H "Content-Length: 5\r\n\r\nhello", 0, 0, "hello"},
    {"the same Content-Length twice", "POST / HTTP/1.1\r\n" H "Content-Length: 2\r\nContent-Length: 2\r\n\r\nab", 0, 0, "ab"},
    {"a chunked body with extensions and trailers",
     "POST / HTTP/1.1\r\n" H "Transfer-Encoding: Chunked\r\n\r\n3;x=1\r\nabc\r\nA ; y\r\n0123456789\r\n0\r\nX-T: 1\r\n\r\n", 0, 0,
     "abc0123456789"},
    {"a body exactly at the limit", "POST / HTTP/1.1\r\n" H "Transfer-Encoding: chunked\r\n\r\n32\r\n"
     "01234567890123456789012345678901234567890123456789\r\n32\r\n01234567890123456789012345678901234567890123456789\r\n0\r\n\r\n",
     0, 0, "0123456789012345678901234567890123456789012345678901234567890123456789012345678901234567890123456789"},
    {"obs-text in a header value", "GET / HTTP/1.1\r\n" H "X-A: caf\xc3\xa9\r\n\r\n", 0, 0, ""},
};

static void table(void **state)
{
    (void)state;
    for (size_t k = 0; k < sizeof cases / sizeof *cases; k++) {
        const hcase *c = &cases[k];
        size_t n = c->len ? c->len : strlen(c->bytes);
        outcome whole = run(c->bytes, n, 100, n), bytes = run(c->bytes, n, 100, 1);
        if (whole.status != c->status || bytes.status != c->status)
            fail_msg("%s: status %d whole, %d byte by byte; want %d (%s)", c->name, whole.status, bytes.status, c->status,
                     whole.h.error);
        if (c->status == 0) {
            assert_int_equal(whole.body_len, strlen(c->body));
            assert_memory_equal(whole.body, c->body, whole.body_len);
            assert_int_equal(bytes.body_len, whole.body_len);
            assert_memory_equal(bytes.body, c->body, bytes.body_len);
        }
    }
}

static void head_fields(void **state)
{
    (void)state;
    const char *req = "POST http://example.org:80/v1/parts?layer_height=0.5&x=%20 HTTP/1.1\r\nHost: x\r\n"
                      "Content-Type: model/stl\r\nAuthorization: Bearer t0k\r\nAccept: text/plain, application/x-ndjson\r\n"
                      "X-Request-Id: job-17.a_b\r\nExpect: 100-Continue\r\nConnection: close\r\nContent-Length: 0\r\n\r\n";
    outcome o = run(req, strlen(req), 100, strlen(req));
    assert_int_equal(o.status, 0);
    assert_string_equal(o.h.method, "POST");
    assert_string_equal(o.h.path, "/v1/parts");
    assert_string_equal(o.h.query, "layer_height=0.5&x=%20");
    assert_string_equal(o.h.content_type, "model/stl");
    assert_string_equal(o.h.auth, "Bearer t0k");
    assert_string_equal(o.h.request_id, "job-17.a_b");
    assert_true(o.h.http11 && o.h.ndjson && o.h.expect_continue && !o.h.keep_alive && !o.h.chunked);
    assert_int_equal(o.h.length, 0);
    /* an X-Request-Id with other bytes is dropped (the daemon makes one) */
    const char *bad = "GET / HTTP/1.0\r\nX-Request-Id: a b\r\nConnection: keep-alive\r\n\r\n";
    o = run(bad, strlen(bad), 100, 3);
    assert_int_equal(o.status, 0);
    assert_string_equal(o.h.request_id, "");
    assert_true(!o.h.http11 && o.h.keep_alive);
    assert_int_equal(o.h.length, -1);
    /* close, once said, holds: a later keep-alive does not undo it (issue 28, 11) */
    const char *both = "GET / HTTP/1.1\r\nHost: h\r\nConnection: close\r\nConnection: keep-alive\r\n\r\n";
    o = run(both, strlen(both), 100, 7);
    assert_int_equal(o.status, 0);
    assert_false(o.h.keep_alive);
    const char *ten = "GET / HTTP/1.0\r\nConnection: keep-alive\r\nConnection: close\r\n\r\n";
    o = run(ten, strlen(ten), 100, 7);
    assert_false(o.h.keep_alive);
    /* an absolute-form target with only a query */
    const char *abs = "GET HTTPS://h?a=1 HTTP/1.1\r\nHost: h\r\n\r\n";
    o = run(abs, strlen(abs), 100, 5);
    assert_int_equal(o.status, 0);
    assert_string_equal(o.h.path, "/");
    assert_string_equal(o.h.query, "a=1");
}

/* Targets and heads at their limits: 1024 bytes pass, 1025 get 414; a
 * head over 64 KiB gets 431 without the decoder waiting for its end. */
static void limits(void **state)
{
    (void)state;
    char *req = malloc(MP_HTTPP_MAX_HEAD + 4096);
    for (int extra = 0; extra <= 1; extra++) {
        size_t t = MP_HTTPP_MAX_TARGET + (size_t)extra;
        int n = sprintf(req, "GET /");
        memset(req + n, 'a', t - 1);
        n += (int)t - 1;
        n += sprintf(req + n, " HTTP/1.1\r\nHost: a\r\n\r\n");
        outcome o = run(req, (size_t)n, 100, (size_t)n);
        assert_int_equal(o.status, extra ? 414 : 0);
    }
    int n = sprintf(req, "GET / HTTP/1.1\r\nX-Long: ");
    memset(req + n, 'b', MP_HTTPP_MAX_HEAD);
    outcome o = run(req, (size_t)n + MP_HTTPP_MAX_HEAD, 100, 4096);
    assert_int_equal(o.status, 431);
    free(req);
}

/* Two pipelined requests: the first ends where the second begins. */
static void pipelined(void **state)
{
    (void)state;
    const char *two = "POST / HTTP/1.1\r\nHost: a\r\nContent-Length: 2\r\n\r\nabGET / HTTP/1.1\r\nHost: a\r\n\r\n";
    outcome o = run(two, strlen(two), 100, strlen(two));
    assert_int_equal(o.status, 0);
    assert_int_equal(o.rest, strlen("GET / HTTP/1.1\r\nHost: a\r\n\r\n"));
    /* a NUL cannot hide Content-Length and turn the body into a request */
    const char smuggle[] = "POST / HTTP/1.1\r\nHost: a\r\nX-A: \0\r\nContent-Length: 28\r\n\r\nGET / HTTP/1.1\r\nHost: a\r\n\r\n";
    o = run(smuggle, sizeof smuggle - 1, 100, sizeof smuggle - 1);
    assert_int_equal(o.status, 400);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(table), cmocka_unit_test(head_fields), cmocka_unit_test(limits),
                                       cmocka_unit_test(pipelined)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
