/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * proxy.h - the PROXY protocol version 2 header (HAProxy's send-proxy-v2)
 * that a balancer puts before a connection's bytes to say who the client
 * is (server proxy; pure: no I/O).
 *
 * The daemon reads it only on connections from the addresses of option
 * proxy_from (conn.c): there the client's address replaces the balancer's
 * for the logs, the wrong-token lockout and the client's share of the
 * queue.  A connection from such an address that does not start with the
 * header is an ordinary one (a check, a local tool).
 */
#ifndef MP_SRV_PROXY_H
#define MP_SRV_PROXY_H

#include <stddef.h>

#define MP_PROXY_MAX 536 /* 16 + the largest address block we read (216) + TLVs we skip, capped */

/* Reads a header at the start of p[0..n): the bytes it takes (> 0) with
 * peer set to the client's "ip:port" (or left as it is for a LOCAL
 * command, the balancer's own check, or an address family other than
 * TCP over IPv4/IPv6); 0 when more bytes are needed to tell; -1 when p
 * does not start with the header's signature; -2 when it does but the
 * header is malformed or longer than MP_PROXY_MAX. */
int mp_proxy_parse(const unsigned char *p, size_t n, char *peer, size_t cap);

/* 1 when ip ("ip:port" or "[ip6]:port": the port is ignored) is one of
 * list's comma-separated addresses. */
int mp_proxy_trusted(const char *list, const char *peer);

#endif
