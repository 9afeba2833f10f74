/*
 * auth.c - wrong tokens counted per address (auth.h).
 */
#include "auth.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Wrong tokens from one address in the current window. */
typedef struct slot {
    char ip[64];
    int64_t window; /* start, ns */
    int failures;
} slot;

struct mp_auth {
    slot s[MP_AUTH_SLOTS];
};

mp_auth *mp_auth_new(void)
{
    return calloc(1, sizeof(mp_auth));
}

void mp_auth_free(mp_auth *a)
{
    free(a);
}

/* The address without the port. */
static void peer_ip(const char *peer, char *ip, size_t n)
{
    snprintf(ip, n, "%s", peer);
    char *colon = strrchr(ip, ':');
    if (colon && colon != ip) *colon = 0;
}

static int expired(const slot *t, int64_t now)
{
    return !t->ip[0] || now - t->window > (int64_t)MP_AUTH_WINDOW_MS * 1000000;
}

/* The slot of peer's address; when absent, an expired one, else the one
 * with the fewest failures (the stalest of those). */
static slot *slot_of(mp_auth *a, const char *peer, int64_t now)
{
    char ip[64];
    peer_ip(peer, ip, sizeof ip);
    slot *old = &a->s[0];
    for (int k = 0; k < MP_AUTH_SLOTS; k++) {
        slot *t = &a->s[k];
        if (!strcmp(t->ip, ip)) {
            if (expired(t, now)) t->window = now, t->failures = 0;
            return t;
        }
        int te = expired(t, now), oe = expired(old, now);
        if (te != oe ? te : t->failures != old->failures ? t->failures < old->failures : t->window < old->window) old = t;
    }
    snprintf(old->ip, sizeof old->ip, "%s", ip);
    old->window = now, old->failures = 0;
    return old;
}

int mp_auth_blocked(mp_auth *a, const char *peer, int64_t now)
{
    return slot_of(a, peer, now)->failures >= MP_AUTH_FAILS;
}

void mp_auth_failed(mp_auth *a, const char *peer, int64_t now)
{
    slot_of(a, peer, now)->failures++;
}

int mp_auth_token_equal(const char *a, const char *b)
{
    size_t la = strlen(a), lb = strlen(b), n = la > lb ? la : lb;
    unsigned char diff = (unsigned char)(la != lb);
    for (size_t i = 0; i < n; i++) diff |= (unsigned char)((i < la ? a[i] : 0) ^ (i < lb ? b[i] : 0));
    return diff == 0;
}
