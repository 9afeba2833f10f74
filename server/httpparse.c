/*
 * httpparse.c - HTTP/1.1 request framing (httpparse.h).
 */
#include "httpparse.h"

#include <stdio.h>
#include <string.h>
#include <strings.h>

enum { S_HEAD, S_BODY, S_SIZE, S_DATA, S_DATA_END, S_TRAILER, S_DONE, S_ERROR };

void mp_httpp_init(mp_httpp *h, size_t max_body)
{
    memset(h, 0, sizeof *h);
    h->length = -1;
    h->max_body = max_body;
    h->state = S_HEAD;
}

const char *mp_httpp_reason(int status)
{
    switch (status) {
    case 100: return "Continue";
    case 200: return "OK";
    case 204: return "No Content";
    case 400: return "Bad Request";
    case 401: return "Unauthorized";
    case 404: return "Not Found";
    case 405: return "Method Not Allowed";
    case 408: return "Request Timeout";
    case 413: return "Content Too Large";
    case 414: return "URI Too Long";
    case 417: return "Expectation Failed";
    case 429: return "Too Many Requests";
    case 431: return "Request Header Fields Too Large";
    case 500: return "Internal Server Error";
    case 501: return "Not Implemented";
    case 503: return "Service Unavailable";
    case 504: return "Gateway Timeout";
    case 505: return "HTTP Version Not Supported";
    default: return "Unknown";
    }
}

/* Records an error; returns its status. */
static int fail(mp_httpp *h, int status, const char *why)
{
    h->state = S_ERROR;
    h->status = status;
    snprintf(h->error, sizeof h->error, "%s (%d %s)", why, status, mp_httpp_reason(status));
    return status;
}

static int is_tchar(unsigned char c)
{
    return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
           (c && strchr("!#$%&'*+-.^_`|~", c));
}

/* A field value's byte: VCHAR, obs-text, SP or HTAB (RFC 9110 5.5). */
static int is_vbyte(unsigned char c)
{
    return c == ' ' || c == '\t' || (c > 0x20 && c != 0x7f);
}

static int eq_nocase(const char *p, size_t n, const char *s)
{
    return strlen(s) == n && !strncasecmp(p, s, n);
}

/* 1 if the comma-separated list v[0..n) holds token t (any case). */
static int has_token(const char *v, size_t n, const char *t)
{
    size_t i = 0;
    while (i < n) {
        while (i < n && (v[i] == ' ' || v[i] == '\t' || v[i] == ',')) i++;
        size_t k = i;
        while (k < n && v[k] != ',' && v[k] != ' ' && v[k] != '\t') k++;
        if (k > i && eq_nocase(v + i, k - i, t)) return 1;
        i = k;
    }
    return 0;
}

/* Copies v[0..n) into out (size m) as a string; -1 when it does not fit. */
static int copy(char *out, size_t m, const char *v, size_t n)
{
    if (n >= m) return -1;
    memcpy(out, v, n);
    out[n] = 0;
    return 0;
}

/* --- the request line --- */

static int known_method(const char *m)
{
    static const char *const all[] = {"GET", "HEAD", "POST", "PUT", "DELETE", "CONNECT", "OPTIONS", "TRACE", "PATCH"};
    for (size_t k = 0; k < sizeof all / sizeof *all; k++)
        if (!strcmp(m, all[k])) return 1;
    return 0;
}

/* The target t[0..n): origin-form, absolute-form (its path) or "*". */
static int target(mp_httpp *h, const char *t, size_t n)
{
    if (n > MP_HTTPP_MAX_TARGET) return fail(h, 414, "the request target is over 1024 bytes");
    for (size_t i = 0; i < n; i++)
        if (t[i] <= 0x20 || t[i] >= 0x7f || t[i] == '#') return fail(h, 400, "a byte not allowed in the request target");
    const char *path = t;
    size_t plen = n;
    if (n >= 7 && (!strncasecmp(t, "http://", 7) || (n >= 8 && !strncasecmp(t, "https://", 8)))) {
        size_t a = t[4] == ':' ? 7 : 8, e = a; /* absolute-form: the authority is not ours to check */
        while (e < n && t[e] != '/' && t[e] != '?') e++;
        if (e == a) return fail(h, 400, "an absolute-form target without a host");
        path = t + e, plen = n - e;
    } else if (!(n == 1 && t[0] == '*' && !strcmp(h->method, "OPTIONS")) && t[0] != '/') {
        return fail(h, 400, "the request target is neither a path nor an absolute URI");
    }
    size_t q = 0;
    while (q < plen && path[q] != '?') q++;
    if (q == 0) copy(h->path, sizeof h->path, "/", 1);
    else copy(h->path, sizeof h->path, path, q);
    copy(h->query, sizeof h->query, q < plen ? path + q + 1 : "", q < plen ? plen - q - 1 : 0);
    return 0;
}

/* "METHOD SP target SP HTTP/1.x", nothing else. */
static int request_line(mp_httpp *h, const char *p, size_t n)
{
    size_t s1 = 0;
    while (s1 < n && p[s1] != ' ') s1++;
    size_t s2 = s1 + 1;
    while (s2 < n && p[s2] != ' ') s2++;
    if (s1 == 0 || s1 >= n || s2 >= n || s2 == s1 + 1) return fail(h, 400, "the request line is not METHOD SP target SP version");
    for (size_t i = 0; i < s1; i++)
        if (!is_tchar((unsigned char)p[i])) return fail(h, 400, "the method is not a token");
    const char *v = p + s2 + 1;
    size_t vn = n - s2 - 1;
    if (vn == 8 && !memcmp(v, "HTTP/1.", 7) && (v[7] == '0' || v[7] == '1')) {
        h->http11 = v[7] == '1';
    } else if (vn == 8 && !memcmp(v, "HTTP/", 5) && v[5] >= '0' && v[5] <= '9' && v[6] == '.' && v[7] >= '0' && v[7] <= '9') {
        return fail(h, 505, "only HTTP/1.0 and HTTP/1.1 are served");
    } else {
        return fail(h, 400, "the request line's version is not HTTP/x.y");
    }
    if (s1 > MP_HTTPP_MAX_METHOD || copy(h->method, sizeof h->method, p, s1) || !known_method(h->method))
        return fail(h, 501, "the method is not known");
    h->keep_alive = h->http11;
    return target(h, p + s1 + 1, s2 - s1 - 1);
}

/* --- header fields --- */

/* Splits "name: value" (p[0..n)) into name and trimmed value; 0 or 400. */
static int field_split(mp_httpp *h, const char *p, size_t n, size_t *nlen, const char **v, size_t *vlen)
{
    if (p[0] == ' ' || p[0] == '\t') return fail(h, 400, "obsolete line folding");
    size_t c = 0;
    while (c < n && p[c] != ':') c++;
    if (c == 0 || c == n) return fail(h, 400, "a header line without a name and a colon");
    for (size_t i = 0; i < c; i++)
        if (!is_tchar((unsigned char)p[i])) return fail(h, 400, "a header name that is not a token (white space before the colon?)");
    size_t a = c + 1, e = n;
    while (a < e && (p[a] == ' ' || p[a] == '\t')) a++;
    while (e > a && (p[e - 1] == ' ' || p[e - 1] == '\t')) e--;
    for (size_t i = a; i < e; i++)
        if (!is_vbyte((unsigned char)p[i])) return fail(h, 400, "a control byte in a header value");
    *nlen = c, *v = p + a, *vlen = e - a;
    return 0;
}

static int content_length(mp_httpp *h, const char *v, size_t n)
{
    if (n == 0 || n > 15) return fail(h, 400, "Content-Length is not 1-15 digits");
    long long x = 0;
    for (size_t i = 0; i < n; i++) {
        if (v[i] < '0' || v[i] > '9') return fail(h, 400, "Content-Length is not 1-15 digits");
        x = x * 10 + (v[i] - '0');
    }
    if (h->length >= 0 && h->length != x) return fail(h, 400, "two Content-Length values");
    h->length = x;
    return 0;
}

static int field(mp_httpp *h, const char *p, size_t n)
{
    size_t nl, vn;
    const char *v;
    if (field_split(h, p, n, &nl, &v, &vn)) return h->status;
    if (eq_nocase(p, nl, "Host")) {
        h->hosts++;
    } else if (eq_nocase(p, nl, "Content-Length")) {
        return content_length(h, v, vn);
    } else if (eq_nocase(p, nl, "Transfer-Encoding")) {
        if (h->chunked) return fail(h, 400, "Transfer-Encoding twice");
        if (!eq_nocase(v, vn, "chunked")) return fail(h, 501, "a transfer coding other than chunked");
        h->chunked = 1;
    } else if (eq_nocase(p, nl, "Connection")) {
        if (has_token(v, vn, "close")) h->keep_alive = 0, h->close_seen = 1;
        else if (has_token(v, vn, "keep-alive") && !h->close_seen) h->keep_alive = 1; /* (close, once said, holds) */
    } else if (eq_nocase(p, nl, "Expect")) {
        if (!eq_nocase(v, vn, "100-continue")) return fail(h, 417, "an expectation other than 100-continue");
        h->expect_continue = 1;
    } else if (eq_nocase(p, nl, "Accept")) {
        for (size_t i = 0; i + 20 <= vn && !h->ndjson; i++) h->ndjson = !strncasecmp(v + i, "application/x-ndjson", 20);
    } else if (eq_nocase(p, nl, "X-Request-Id")) {
        static const char ok[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789._-";
        size_t k = 0;
        while (k < vn && strchr(ok, v[k])) k++;
        if (vn && vn < 64 && k == vn) copy(h->request_id, sizeof h->request_id, v, vn); /* else one is generated */
    } else if (eq_nocase(p, nl, "Content-Type")) {
        if (h->content_type[0] || copy(h->content_type, sizeof h->content_type, v, vn))
            return fail(h, 400, "Content-Type twice or over 127 bytes");
    } else if (eq_nocase(p, nl, "Authorization")) {
        if (h->auth[0] || copy(h->auth, sizeof h->auth, v, vn)) return fail(h, 400, "Authorization twice or over 299 bytes");
    }
    return 0;
}

/* The head p[0..n) (its blank line included): 0 or a status. */
static int parse_head(mp_httpp *h, const char *p, size_t n)
{
    size_t at = 0;
    for (int first = 1; at < n; first = 0) {
        size_t e = at;
        while (p[e] != '\n') e++; /* the scan saw every line end */
        size_t len = e - at - (e > at && p[e - 1] == '\r');
        if (len == 0 && !first) break;
        int st = first ? request_line(h, p + at, len) : field(h, p + at, len);
        if (st) return st;
        at = e + 1;
    }
    if (h->http11 && h->hosts != 1) return fail(h, 400, "an HTTP/1.1 request needs exactly one Host");
    if (h->hosts > 1) return fail(h, 400, "Host twice");
    if (h->chunked && !h->http11) return fail(h, 400, "Transfer-Encoding on HTTP/1.0");
    if (h->chunked && h->length >= 0) return fail(h, 400, "both Transfer-Encoding and Content-Length");
    if (h->length > (long long)h->max_body) {
        char why[96];
        snprintf(why, sizeof why, "the body is over %zu bytes", h->max_body);
        return fail(h, 413, why);
    }
    return 0;
}

/* Looks for the head's end from h->scanned in one pass: its length, 0
 * while incomplete, -1 on an error. */
static long head_end(mp_httpp *h, const char *p, size_t n)
{
    for (size_t i = h->scanned; i < n; i++) {
        unsigned char c = (unsigned char)p[i];
        if (i >= MP_HTTPP_MAX_HEAD) return fail(h, 431, "request line and headers over 64 KiB"), -1;
        if (c == '\r') {
            if (i + 1 == n) {
                h->scanned = i;
                return 0;
            }
            if (p[i + 1] != '\n') return fail(h, 400, "a bare CR in the head"), -1;
        } else if (c == '\n') {
            size_t len = i - h->line;
            if (len == 0 || (len == 1 && p[h->line] == '\r')) return (long)(i + 1);
            h->line = i + 1;
        } else if ((c < 0x20 && c != '\t') || c == 0x7f) {
            return fail(h, 400, c ? "a control byte in the head" : "a NUL byte in the head"), -1;
        }
    }
    h->scanned = n;
    return 0;
}

/* A CRLF-terminated line at p[0..n): its length without the CRLF, or -1
 * while incomplete, -2 on an error. */
static long crlf_line(mp_httpp *h, const char *p, size_t n, const char *what)
{
    size_t lim = n < MP_HTTPP_MAX_LINE + 2 ? n : MP_HTTPP_MAX_LINE + 2;
    for (size_t i = 0; i < lim; i++) {
        if (p[i] != '\n') continue;
        if (i == 0 || p[i - 1] != '\r') return fail(h, 400, "a bare LF in the chunked body"), -2;
        return (long)(i - 1);
    }
    if (n >= MP_HTTPP_MAX_LINE + 2) {
        char why[64];
        snprintf(why, sizeof why, "%s over %d bytes", what, MP_HTTPP_MAX_LINE);
        return fail(h, 400, why), -2;
    }
    return -1;
}

/* chunk-size [chunk-ext]: 1-16 hex digits, then nothing or BWS ';' ... */
static int chunk_size(mp_httpp *h, const char *p, size_t n)
{
    size_t k = 0;
    uint64_t v = 0;
    for (; k < n; k++) {
        int c = (unsigned char)p[k], d = c >= '0' && c <= '9' ? c - '0' : (c | 0x20) >= 'a' && (c | 0x20) <= 'f' ? (c | 0x20) - 'a' + 10 : -1;
        if (d < 0) break;
        if (k == 16) return fail(h, 400, "a chunk size of more than 16 hex digits");
        v = v << 4 | (uint64_t)d;
    }
    if (k == 0) return fail(h, 400, "a chunk size that is not hex digits");
    size_t i = k;
    while (i < n && (p[i] == ' ' || p[i] == '\t')) i++;
    if (i < n && p[i] != ';') return fail(h, 400, "junk after a chunk size");
    if (i == n && i > k) return fail(h, 400, "white space after a chunk size");
    for (; i < n; i++)
        if (!is_vbyte((unsigned char)p[i])) return fail(h, 400, "a control byte in a chunk extension");
    if (v > (uint64_t)(h->max_body - h->body)) { /* no addition: it cannot wrap */
        char why[96];
        snprintf(why, sizeof why, "the body is over %zu bytes", h->max_body);
        return fail(h, 413, why);
    }
    h->left = v;
    h->state = v ? S_DATA : S_TRAILER;
    return 0;
}

static int trailer_line(mp_httpp *h, const char *p, size_t n)
{
    size_t nl, vn;
    const char *v;
    if ((h->trailer += n + 2) > MP_HTTPP_MAX_TRAILER) return fail(h, 400, "trailer fields over 8 KiB");
    return field_split(h, p, n, &nl, &v, &vn);
}

mp_httpp_step mp_httpp_feed(mp_httpp *h, const char *p, size_t n, size_t *used, size_t *off, size_t *len)
{
    size_t at = 0;
    *off = *len = 0;
    for (;;) {
        const char *q = p + at;
        size_t left = n - at;
        *used = at;
        switch (h->state) {
        case S_HEAD: {
            if (h->scanned == 0 && left && (q[0] == '\n' || (left >= 2 && q[0] == '\r' && q[1] == '\n'))) {
                at += q[0] == '\n' ? 1 : 2; /* empty lines before the request line */
                continue;
            }
            long e = head_end(h, q, left);
            if (e < 0) return MP_HTTPP_ERROR;
            if (e == 0) return MP_HTTPP_MORE;
            if (parse_head(h, q, (size_t)e)) return MP_HTTPP_ERROR;
            h->state = h->chunked ? S_SIZE : h->length > 0 ? S_BODY : S_DONE;
            h->left = h->length > 0 ? (uint64_t)h->length : 0;
            *used = at + (size_t)e;
            return MP_HTTPP_HEAD;
        }
        case S_BODY:
        case S_DATA: {
            if (!left) return MP_HTTPP_MORE;
            size_t take = (uint64_t)left < h->left ? left : (size_t)h->left;
            h->left -= take, h->body += take;
            if (!h->left) h->state = h->state == S_BODY ? S_DONE : S_DATA_END;
            *off = at, *len = take, *used = at + take;
            return MP_HTTPP_DATA;
        }
        case S_DATA_END:
            if (left < 2) {
                if (left == 1 && q[0] != '\r') return fail(h, 400, "chunk data longer than its size"), MP_HTTPP_ERROR;
                return MP_HTTPP_MORE;
            }
            if (q[0] != '\r' || q[1] != '\n') return fail(h, 400, "chunk data longer than its size"), MP_HTTPP_ERROR;
            at += 2;
            h->state = S_SIZE;
            continue;
        case S_SIZE:
        case S_TRAILER: {
            long k = crlf_line(h, q, left, h->state == S_SIZE ? "a chunk size line" : "a trailer field");
            if (k == -1) return MP_HTTPP_MORE;
            if (k == -2) return MP_HTTPP_ERROR;
            if (h->state == S_SIZE ? chunk_size(h, q, (size_t)k) : k ? trailer_line(h, q, (size_t)k) : 0)
                return MP_HTTPP_ERROR;
            if (h->state == S_TRAILER && k == 0) h->state = S_DONE; /* the blank line after the trailers */
            at += (size_t)k + 2;
            continue;
        }
        case S_DONE:
            return MP_HTTPP_DONE;
        default:
            return MP_HTTPP_ERROR;
        }
    }
}
