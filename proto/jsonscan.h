/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * jsonscan.h - a look at raw JSON text before it is parsed (proto
 * jsonscan): where a top-level string member's value lies, and how long
 * the longest other string is, without building anything.
 *
 * The wire protocol uses it to take a mesh's base64 out of a request
 * before jansson reads the rest (request.h says why).  The scan is one
 * pass over the bytes and never reads past len; it does not validate: a
 * text it cannot follow is left to the parser, which says what is wrong.
 */
#ifndef MP_PROTO_JSONSCAN_H
#define MP_PROTO_JSONSCAN_H

#include <stddef.h>

typedef struct mp_proto_scan {
    int found;          /* the member was found, its value a string */
    size_t at, len;     /* its value's bytes, between the quotes */
    size_t longest;     /* the longest other token (a string, a number, a
                           literal), in bytes of text: jansson keeps each whole */
    size_t longest_at;  /* where it starts */
} mp_proto_scan;

/* Scans text[0..len) for the top-level member key (spelled without
 * escapes), measuring every token.  Returns 0, or -1 when the text is not
 * a JSON object (then only longest and longest_at are meaningful). */
int mp_proto_scan_member(const char *text, size_t len, const char *key, mp_proto_scan *out);

#endif
