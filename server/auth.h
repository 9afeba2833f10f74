/*
 * auth.h - wrong tokens counted per address (server auth): after
 * MP_AUTH_FAILS from one address within MP_AUTH_WINDOW_MS, that address
 * is refused until its window ends.  The table holds MP_AUTH_SLOTS
 * addresses; a new one takes the stalest slot.  I/O thread only.
 */
#ifndef MP_SRV_AUTH_H
#define MP_SRV_AUTH_H

#include <stdint.h>

#define MP_AUTH_FAILS 10        /* wrong tokens per address per window */
#define MP_AUTH_WINDOW_MS 60000
#define MP_AUTH_SLOTS 256

typedef struct mp_auth mp_auth;

/* A table with no failures; NULL when memory runs out.  Freed with
 * mp_auth_free. */
mp_auth *mp_auth_new(void);
void mp_auth_free(mp_auth *a);

/* peer is "ip:port" or "[ip6]:port" (the port is ignored); now in ns. */
int mp_auth_blocked(mp_auth *a, const char *peer, int64_t now);
void mp_auth_failed(mp_auth *a, const char *peer, int64_t now);

#endif
