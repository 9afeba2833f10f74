/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * array.h - room in a growable array (core array): the one doubling
 * helper of the core's arrays of structs and numbers.
 */
#ifndef MP_ARRAY_H
#define MP_ARRAY_H

#include <stdlib.h>

/* *p (of *cap items of size bytes) made to hold need items: doubled from
 * first (or *cap) as needed.  0, or -1 when memory runs out (*p and *cap
 * untouched). */
static inline int mp__array_room(void **p, size_t *cap, size_t need, size_t size, size_t first)
{
    if (need <= *cap) return 0;
    size_t c = *cap ? *cap : first;
    while (c < need) c *= 2;
    void *q = realloc(*p, c * size);
    if (!q) return -1;
    *p = q, *cap = c;
    return 0;
}

#endif
