/*
 * addr.c - HOST:PORT parsing (addr.h).
 */
#define _POSIX_C_SOURCE 200809L
#include "addr.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <stdio.h>
#include <string.h>

int mp_addr_parse(const char *hostport, mp_addr *a, char *msg, size_t len)
{
    memset(a, 0, sizeof *a);
    const char *colon = strrchr(hostport, ':'), *host = hostport;
    size_t hl = colon ? (size_t)(colon - hostport) : 0;
    if (!colon || hl == 0) return snprintf(msg, len, "'%s' is not HOST:PORT", hostport), -1;
    const char *p = colon + 1;
    size_t digits = strspn(p, "0123456789");
    if (digits == 0 || p[digits] || digits > 5)
        return snprintf(msg, len, "'%s': the port '%s' is not a number from 0 to 65535", hostport, p), -1;
    long port = 0;
    for (size_t k = 0; k < digits; k++) port = port * 10 + (p[k] - '0');
    if (port > 65535) return snprintf(msg, len, "'%s': the port %ld is above 65535", hostport, port), -1;
    int v6 = host[0] == '[';
    if (v6 && (hl < 3 || host[hl - 1] != ']')) return snprintf(msg, len, "'%s': unclosed '[' in the host", hostport), -1;
    if (v6) host++, hl -= 2;
    if (hl >= sizeof a->host) return snprintf(msg, len, "'%s': the host is too long", hostport), -1;
    memcpy(a->host, host, hl);
    a->host[hl] = 0;
    if (!v6 && !strcmp(a->host, "localhost")) snprintf(a->host, sizeof a->host, "127.0.0.1");
    a->port = (int)port;
    if (v6) {
        struct sockaddr_in6 *s6 = (struct sockaddr_in6 *)&a->ss;
        if (inet_pton(AF_INET6, a->host, &s6->sin6_addr) != 1)
            return snprintf(msg, len, "'%s': '%s' is not an IPv6 address", hostport, a->host), -1;
        s6->sin6_family = AF_INET6;
        s6->sin6_port = htons((uint16_t)port);
        a->len = sizeof *s6;
    } else {
        struct sockaddr_in *s4 = (struct sockaddr_in *)&a->ss;
        if (inet_pton(AF_INET, a->host, &s4->sin_addr) != 1)
            return snprintf(msg, len, "'%s': '%s' is not an IPv4 address (no names but localhost)", hostport, a->host),
                   -1;
        s4->sin_family = AF_INET;
        s4->sin_port = htons((uint16_t)port);
        a->len = sizeof *s4;
    }
    return 0;
}
