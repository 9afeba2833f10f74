/*
 * fuzz_mbframe.c - libFuzzer target: the Modbus bridge's frame check.  The
 * first two bytes choose the unit id and the block's base register; the
 * rest is the frame.  Checks that what it decides is consistent.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "mbframe.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 2) return 0;
    int unit = data[0];
    long base = (long)data[1] * 97;
    size_t n = size - 2;
    uint8_t *q = malloc(n ? n : 1);
    if (!q) return 0;
    memcpy(q, data + 2, n);
    mp_mb_request r = mp_mb_check(q, n, unit, base);
    if (r.action == MP_MB_READ && (r.count < 1 || r.count > 125 || !mp_mb_readable(r.rel, r.count))) abort();
    if (r.action == MP_MB_EXCEPTION && (r.exception < 1 || r.exception > 3)) abort();
    if (r.action != MP_MB_GARBAGE && (n <= MP_MB_HEADER || q[MP_MB_HEADER] >= 0x80)) abort();
    free(q);
    return 0;
}
