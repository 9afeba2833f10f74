/*
 * fuzz_http.c - libFuzzer target: the HTTP/1.1 framing decoder
 * (server/httpparse.h).  The first byte sets the piece size the input is
 * fed in (as a connection's reads would cut it); the second, the body
 * limit.  Checks that the decoder never reports bytes it was not given,
 * never decodes more body than the limit, and reaches the same outcome and
 * body whether the input comes whole or in pieces.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "httpparse.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

typedef struct run_out {
    int outcome;        /* 0 done, -1 incomplete, else the status */
    size_t body, rest;
    uint32_t sum;       /* of the body's bytes, position-weighted */
} run_out;

static run_out run(const char *in, size_t n, size_t step, size_t max_body)
{
    run_out o = {-1, 0, 0, 0};
    mp_httpp h;
    mp_httpp_init(&h, max_body);
    char *buf = malloc(n ? n : 1);
    if (!buf) abort();
    size_t have = 0, given = 0;
    for (;;) {
        size_t used, off, len;
        mp_httpp_step s = mp_httpp_feed(&h, buf, have, &used, &off, &len);
        if (used > have) abort();
        if (s == MP_HTTPP_DATA) {
            if (off + len != used) abort();
            for (size_t i = 0; i < len; i++) o.sum += (uint32_t)(unsigned char)buf[off + i] * (uint32_t)(o.body + i + 1);
            o.body += len;
            if (o.body > max_body) abort();
        }
        memmove(buf, buf + used, have - used);
        have -= used;
        if (s == MP_HTTPP_DONE) { o.outcome = 0; break; }
        if (s == MP_HTTPP_ERROR) {
            if (h.status < 400 || h.status > 505 || !h.error[0]) abort();
            o.outcome = h.status;
            break;
        }
        if (s == MP_HTTPP_MORE) {
            if (given == n) break;
            size_t k = n - given < step ? n - given : step;
            memcpy(buf + have, in + given, k);
            have += k, given += k;
        }
    }
    o.rest = have + n - given;
    free(buf);
    return o;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 2) return 0;
    size_t step = (size_t)data[0] % 17 + 1, max_body = (size_t)data[1] * 64;
    const char *in = (const char *)data + 2;
    size_t n = size - 2;
    run_out whole = run(in, n, n ? n : 1, max_body), cut = run(in, n, step, max_body);
    if (whole.outcome != cut.outcome || whole.body != cut.body || whole.sum != cut.sum) abort();
    if (whole.outcome == 0 && whole.rest != cut.rest) abort();
    return 0;
}
