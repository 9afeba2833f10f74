/*
 * jsonmem.h - jansson's allocations through a wrapper that counts failures
 * (proto jsonmem).
 *
 * jansson's reader reports some allocation failures as syntax errors (its
 * lexer does not pass them on).  Once mp_proto_json_install() has run -
 * medialpartd and the medialpart CLI call it first thing - the readers of
 * this library (layer.h, request.h) tell the two apart and answer
 * out_of_memory.  Without it they still work; such a failure then reads as
 * invalid_json.  The result and event writers (result.h, event.h) use
 * the same count to return NULL rather than a document with a member
 * missing (jansson's setters fail silently).
 */
#ifndef MP_PROTO_JSONMEM_H
#define MP_PROTO_JSONMEM_H

/* Makes jansson allocate through the wrapper (process-wide, call once
 * before any thread uses jansson). */
void mp_proto_json_install(void);

/* Allocations that failed on this thread so far: a reader or writer takes
 * the count before and compares after (nesting is fine). */
unsigned long mp_proto__json_failures(void);

#endif
