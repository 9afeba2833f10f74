/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * rng.h - a small seeded pseudo-random generator (xoshiro256**, seeded by
 * splitmix64).  Each pipeline run owns its generator, so results depend only
 * on the seed, never on threads or call history.
 */
#ifndef MP_RNG_H
#define MP_RNG_H

#include <stddef.h>
#include <stdint.h>

typedef struct mp__rng {
    uint64_t s[4];
} mp__rng;

void mp__rng_seed(mp__rng *r, uint64_t seed);
uint64_t mp__rng_next(mp__rng *r);
/* Uniform integer in [0, n), n > 0. */
size_t mp__rng_below(mp__rng *r, size_t n);
/* Uniform double in [0, 1). */
double mp__rng_unit(mp__rng *r);

#endif
