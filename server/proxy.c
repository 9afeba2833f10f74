/*
 * proxy.c - PROXY protocol v2 headers (proxy.h), as HAProxy's
 * doc/proxy-protocol.txt section 2.2 has them: a 12-byte signature, the
 * version and command, the family, a big-endian length, the addresses.
 */
#include "proxy.h"

#include <arpa/inet.h>
#include <stdio.h>
#include <string.h>

static const unsigned char sig[12] = {0x0d, 0x0a, 0x0d, 0x0a, 0x00, 0x0d, 0x0a, 0x51, 0x55, 0x49, 0x54, 0x0a};

int mp_proxy_parse(const unsigned char *p, size_t n, char *peer, size_t cap)
{
    if (memcmp(p, sig, n < 12 ? n : 12)) return -1;
    if (n < 16) return 0;
    size_t len = (size_t)p[14] << 8 | p[15];
    if ((p[12] & 0xf0) != 0x20 || (p[12] & 0x0f) > 1 || 16 + len > MP_PROXY_MAX) return -2;
    if (n < 16 + len) return 0;
    if ((p[12] & 0x0f) == 0) return (int)(16 + len); /* LOCAL: the balancer's own connection */
    char ip[64];
    unsigned port;
    if (p[13] == 0x11 && len >= 12) { /* TCP over IPv4: src, dst, sport, dport */
        if (!inet_ntop(AF_INET, p + 16, ip, sizeof ip)) return -2;
        port = (unsigned)p[24] << 8 | p[25];
        snprintf(peer, cap, "%s:%u", ip, port);
    } else if (p[13] == 0x21 && len >= 36) { /* TCP over IPv6 */
        if (!inet_ntop(AF_INET6, p + 16, ip, sizeof ip)) return -2;
        port = (unsigned)p[48] << 8 | p[49];
        snprintf(peer, cap, "[%s]:%u", ip, port);
    }
    return (int)(16 + len); /* (UNSPEC and other families: the connection's own address stays) */
}

int mp_proxy_trusted(const char *list, const char *peer)
{
    char ip[64];
    snprintf(ip, sizeof ip, "%s", peer[0] == '[' ? peer + 1 : peer);
    char *end = peer[0] == '[' ? strchr(ip, ']') : strrchr(ip, ':');
    if (end) *end = 0;
    size_t n = strlen(ip);
    for (const char *s = list; *s;) {
        while (*s == ' ' || *s == ',') s++;
        size_t k = strcspn(s, ", ");
        if (k && k == n && !memcmp(s, ip, n)) return 1;
        s += k;
    }
    return 0;
}
