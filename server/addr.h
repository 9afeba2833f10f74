/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * addr.h - the one HOST:PORT parser of the daemon (server addr).
 *
 * HOST is an IPv4 address in dotted form, an IPv6 address in brackets, or
 * "localhost" (127.0.0.1); no name lookup.  PORT is 0 to 65535 in decimal
 * digits only (0 = any free port where that makes sense).  Anything else
 * is an error that names what is wrong: "127.0.0.1:78x9" is refused, not
 * read as port 78.
 */
#ifndef MP_SRV_ADDR_H
#define MP_SRV_ADDR_H

#include <stddef.h>
#include <sys/socket.h>

typedef struct mp_addr {
    struct sockaddr_storage ss;
    socklen_t len;
    char host[64]; /* the numeric host, without brackets */
    int port;
} mp_addr;

/* Parses hostport into a.  Returns 0, or -1 with msg saying why. */
int mp_addr_parse(const char *hostport, mp_addr *a, char *msg, size_t len);

#endif
