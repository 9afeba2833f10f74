/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * auth.h - the token compared, and wrong tokens counted per address
 * (server auth).  After MP_AUTH_FAILS wrong ones from one address within
 * MP_AUTH_WINDOW_MS, that address's next wrong one closes its connection
 * at once (HTTP: Connection: close; TCP: closed at the first, not the
 * third) until the window ends.  The right token is never refused, from
 * any address: behind a balancer every client may share its address
 * (unless PROXY v2 says who they are, proxy.h), and one client's wrong
 * tokens must not lock out the rest.  The table holds MP_AUTH_SLOTS
 * addresses; a new one takes a slot whose window ended, else the one with
 * the fewest failures (an address that is blocked keeps its slot while
 * any is not).  I/O thread only.
 */
#ifndef MP_SRV_AUTH_H
#define MP_SRV_AUTH_H

#include <stdint.h>

#define MP_AUTH_FAILS 10        /* wrong tokens per address per window */
#define MP_AUTH_WINDOW_MS 60000
#define MP_AUTH_SLOTS 4096

typedef struct mp_auth mp_auth;

/* A table with no failures; NULL when memory runs out.  Freed with
 * mp_auth_free. */
mp_auth *mp_auth_new(void);
void mp_auth_free(mp_auth *a);

/* peer is "ip:port" or "[ip6]:port" (the port is ignored); now in ns. */
int mp_auth_blocked(mp_auth *a, const char *peer, int64_t now);
void mp_auth_failed(mp_auth *a, const char *peer, int64_t now);

/* Constant-time string equality (the token check). */
int mp_auth_token_equal(const char *a, const char *b);

#endif
