/*
 * jsonmem.c - jansson's allocations, with a per-thread failure count, a
 * reserve, and a reader that stops at the first failure (jsonmem.h).
 */
#define _POSIX_C_SOURCE 200809L
#include "jsonmem.h"

#include <jansson.h>
#include <pthread.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static _Thread_local unsigned long failures;
static _Thread_local int loading; /* inside mp_proto_json_load: the reserve may serve */

/* The reserve: a bump allocator over a static block, reset when every
 * block from it is back.  Used only once malloc has failed, and only
 * while loading: a load that used it always drops its document, so no
 * block of it leaves through anything but json_free. */
static _Alignas(16) unsigned char reserve[MP_PROTO_JSON_RESERVE];
static pthread_mutex_t reserve_mu = PTHREAD_MUTEX_INITIALIZER;
static size_t reserve_top, reserve_live;

static void *from_reserve(size_t n)
{
    void *p = NULL;
    n = (n + 15) & ~(size_t)15;
    pthread_mutex_lock(&reserve_mu);
    if (n && n <= sizeof reserve - reserve_top) {
        p = reserve + reserve_top;
        reserve_top += n, reserve_live++;
    }
    pthread_mutex_unlock(&reserve_mu);
    return p;
}

static void *json_alloc(size_t n)
{
    void *p = malloc(n);
    if (p) return p;
    failures++;
    return loading ? from_reserve(n) : NULL;
}

static void json_free(void *p)
{
    uintptr_t a = (uintptr_t)p, lo = (uintptr_t)reserve;
    if (a < lo || a >= lo + sizeof reserve) {
        free(p);
        return;
    }
    pthread_mutex_lock(&reserve_mu);
    if (--reserve_live == 0) reserve_top = 0;
    pthread_mutex_unlock(&reserve_mu);
}

void mp_proto_json_install(void)
{
    json_set_alloc_funcs(json_alloc, json_free);
}

unsigned long mp_proto__json_failures(void)
{
    return failures;
}

/* json_load_callback's reader: the text without [cut, cut + cut_len),
 * and nothing more once an allocation has failed. */
typedef struct reader {
    const char *text;
    size_t len, pos, cut, cut_len;
    unsigned long failures;
} reader;

static size_t read_some(void *buffer, size_t n, void *arg)
{
    reader *r = arg;
    if (failures != r->failures) return (size_t)-1; /* jansson stops: "read error" */
    if (r->pos == r->cut && r->cut_len) r->pos += r->cut_len;
    size_t end = r->pos < r->cut ? r->cut : r->len, k = end - r->pos < n ? end - r->pos : n;
    memcpy(buffer, r->text + r->pos, k);
    r->pos += k;
    return k;
}

json_t *mp_proto_json_load(const char *text, size_t len, size_t cut, size_t cut_len, size_t flags, json_error_t *je,
                           int *oom)
{
    reader r = {text, len, 0, cut < len ? cut : len, cut < len ? cut_len : 0, failures};
    loading++;
    json_t *doc = json_load_callback(read_some, &r, flags, je);
    loading--;
    *oom = failures != r.failures || (!doc && json_error_code(je) == json_error_out_of_memory);
    if (*oom) json_decref(doc); /* its reserve blocks go back */
    return *oom ? NULL : doc;
}
