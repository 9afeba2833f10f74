/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * jsonmem.h - jansson's allocations through a wrapper that counts failures
 * and a reader safe when memory runs out (proto jsonmem).
 *
 * jansson's reader reports some allocation failures as syntax errors (its
 * lexer does not pass them on).  Once mp_proto_json_install() has run -
 * medialpartd and the medialpart CLI call it first thing - the readers of
 * this library (layer.h, request.h) tell the two apart and answer
 * out_of_memory.  Without it they still work; such a failure then reads as
 * invalid_json.  The result and event writers (result.h, events.h) use
 * the same count to return NULL rather than a document with a member
 * missing (jansson's setters fail silently).
 */
#ifndef MP_PROTO_JSONMEM_H
#define MP_PROTO_JSONMEM_H

#include <jansson.h>
#include <stddef.h>

/* jansson 2.14's lexer drops a failed allocation and then walks past its
 * buffer or asserts (jansson #362, fixed upstream, not in Debian 12): any
 * string of 15 bytes or more can meet it.  So the wrapper never hands
 * jansson a NULL while this reserve lasts: a failed malloc is counted and
 * served from it, and mp_proto_json_load stops feeding text at the first
 * failure, so that the lexer only finishes the bytes it holds (1 KiB) and
 * the token it is in (strings are capped, request.h).  The caller then
 * reports out_of_memory, as the count moved. */
#define MP_PROTO_JSON_RESERVE (1 << 20)

/* Makes jansson allocate through the wrapper (process-wide, call once
 * before any thread uses jansson). */
void mp_proto_json_install(void);

/* Allocations that failed on this thread so far: a reader or writer takes
 * the count before and compares after (nesting is fine). */
unsigned long mp_proto__json_failures(void);

/* json_loadb's equal for text[0..len), leaving out [cut, cut + cut_len)
 * (cut >= len: nothing), that stops reading at the first allocation
 * failure: NULL with *oom set then (je is not meaningful), NULL with je on
 * a syntax error, else the document. */
json_t *mp_proto_json_load(const char *text, size_t len, size_t cut, size_t cut_len, size_t flags, json_error_t *je,
                           int *oom);

#endif
