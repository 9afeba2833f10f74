/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * codes.h - the protocol's version and the codes of the protocol and the
 * daemon, after the core's (proto codes): their wire names, texts, the
 * CLI's exit status and the Modbus register of every code, core or
 * protocol.
 */
#ifndef MP_PROTO_CODES_H
#define MP_PROTO_CODES_H

#include "medialpart.h"

#define MP_PROTO_VERSION 1 /* the "v" of every request and event */

/* Codes of the protocol and the daemon, after the core's, one row each:
 * X(enum, name, exit status, Modbus register, HTTP status, text), as
 * MP_ERRORS (medialpart.h); expanded once, into one array (codes.c). */
#define MP_PROTO_ERRORS(X) \
    X(MP_EREQUEST, "invalid_request", 2, 101, 400, "the request is not a valid request object") \
    X(MP_EOP, "unknown_op", 2, 102, 400, "the op is not known") \
    X(MP_EVERSION, "unsupported_version", 2, 103, 400, "the protocol version is not supported") \
    X(MP_EBUSY, "busy", 1, 104, 429, "the job queue is full; retry later") \
    X(MP_EDRAIN, "shutting_down", 1, 105, 503, "the daemon is shutting down") \
    X(MP_EAUTH, "unauthorized", 1, 106, 401, "authentication is required or failed") \
    X(MP_ENOTFOUND, "not_found", 2, 107, 404, "no such job") \
    X(MP_ETIMEOUT, "timeout", 1, 108, 408, "the client was too slow") \
    X(MP_EFILE, "cannot_read", 2, 109, 400, "a file cannot be opened, read or written (command line)") \
    X(MP_EMETHOD, "method_not_allowed", 2, 110, 405, "the HTTP method is not allowed on this path") \
    X(MP_ECONNECT, "connect_failed", 1, 111, 502, "the daemon cannot be reached (connecting, or the connection lost) (command line, clients)")

enum {
    MP_PROTO_FIRST = 100,
#define MP__PENUM(e, name, exit, reg, http, text) e,
    MP_PROTO_ERRORS(MP__PENUM)
#undef MP__PENUM
        MP_PROTO_LAST
};

/* Wire name of any code, core or protocol ("self_intersection", "busy"). */
const char *mp_proto_code_name(int code);
const char *mp_proto_strerror(int code);
/* Exit status, Modbus register and HTTP status of any code, core or
 * protocol (the tables' columns; 1, 255 and 500 for a code in neither). */
int mp_proto_code_exit(int code);
int mp_proto_code_register(int code);
int mp_proto_code_http(int code);
/* The code of a wire name, core or protocol; -1 when it is neither's. */
int mp_proto_code_of(const char *name);

#endif
