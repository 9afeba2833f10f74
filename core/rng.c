/*
 * rng.c - xoshiro256** (Blackman and Vigna), seeded with splitmix64.
 */
#include "rng.h"

static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

static uint64_t rotl(uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

void mp__rng_seed(mp__rng *r, uint64_t seed)
{
    for (int i = 0; i < 4; i++) r->s[i] = splitmix64(&seed);
}

uint64_t mp__rng_next(mp__rng *r)
{
    uint64_t *s = r->s;
    uint64_t result = rotl(s[1] * 5, 7) * 9, t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
}

size_t mp__rng_below(mp__rng *r, size_t n)
{
    /* Lemire's nearly divisionless method would do; the modulo bias of a
     * 64-bit draw over n <= 2^32 is below 2^-32, irrelevant here. */
    return (size_t)(mp__rng_next(r) % (uint64_t)n);
}

double mp__rng_unit(mp__rng *r)
{
    return (double)(mp__rng_next(r) >> 11) * 0x1.0p-53;
}
