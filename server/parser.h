/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * parser.h - large requests parsed off the I/O thread (server parser).
 *
 * jansson needs about 0.3 s for a 15 MiB request; parsed on the I/O thread
 * that would stall every other connection.  A request line or HTTP body
 * of MP_PARSER_ASYNC_BYTES or more is handed to the parser's own thread
 * instead; the front end holds that connection's input meanwhile, so its
 * requests are still handled in order, and gets the parsed request back
 * on the I/O thread.  Smaller requests are parsed in place.  At most
 * MP_PARSER_MAX_PENDING bytes wait in the parser; past that (or when
 * memory runs out) mp_parser_submit returns NULL and the caller parses in
 * place, which is slower for the others but bounded.  (A mesh is not read
 * here: its request parses quickly, and the reading and slicing is a job
 * for the workers, srv.h.)
 */
#ifndef MP_SRV_PARSER_H
#define MP_SRV_PARSER_H

#include <stddef.h>

#include "request.h"

#define MP_PARSER_ASYNC_BYTES (256 << 10)
#define MP_PARSER_MAX_PENDING (256u << 20)

struct event_base;
typedef struct mp_parser mp_parser;
typedef struct mp_parse mp_parse;

/* What a parse gives: the code, the request (owned by the callee) or the
 * error, and the request's id as far as it could be read. */
typedef void (*mp_parse_done)(void *user, int rc, mp_proto_request *r, const char *id, const mp_error *err);

/* Starts the parser thread; done callbacks run on base's thread. */
mp_parser *mp_parser_new(struct event_base *base);
/* Stops and joins the thread; pending parses are dropped, their callbacks
 * never run. */
void mp_parser_free(mp_parser *p);

/* Parses text[0..len) (taken: freed by the parser) under lim; done(user,
 * ...) runs later on the I/O thread.  NULL when it cannot be queued (text
 * is then still the caller's). */
mp_parse *mp_parser_submit(mp_parser *p, char *text, size_t len, const mp_proto_limits *lim, mp_parse_done done,
                           void *user);
/* The requester is gone: done will not run for t (I/O thread only). */
void mp_parse_abandon(mp_parse *t);

#endif
