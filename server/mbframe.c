/*
 * mbframe.c - the Modbus bridge's frame checks (mbframe.h).
 */
#include "mbframe.h"

enum { FC_READ = 3, FC_WRITE_ONE = 6, FC_WRITE_MANY = 16 };
enum { EXC_FUNCTION = 1, EXC_ADDRESS = 2, EXC_VALUE = 3 };
#define MAX_READ 125  /* registers in one read (Modbus spec) */
#define MAX_WRITE 123 /* registers in one write */

int mp_mb_readable(long rel, long n)
{
    for (long r = rel; r < rel + n; r++)
        if (!(r >= 0 && (r <= MP_MB_LAST || (r >= MP_MB_SITES && r < MP_MB_SITES + 4 * MP_MB_MAX_SITES) ||
                         r == MP_MB_AVAIL)))
            return 0;
    return 1;
}

static mp_mb_request refuse(mp_mb_request r, int exc)
{
    r.action = MP_MB_EXCEPTION;
    r.exception = exc;
    return r;
}

mp_mb_request mp_mb_check(const uint8_t *q, size_t len, int unit, long base)
{
    mp_mb_request r = {MP_MB_GARBAGE, 0, 0, 0, 0, 0};
    const size_t hl = MP_MB_HEADER;
    if (len <= hl) return r;
    unsigned proto = (unsigned)(q[2] << 8 | q[3]), mbap = (unsigned)(q[4] << 8 | q[5]);
    if (proto != 0 || mbap != len - 6 || q[hl] >= 0x80) return r;
    r.function = q[hl];
    if (q[hl - 1] != unit && q[hl - 1] != 0xff) {
        r.action = MP_MB_IGNORE;
        return r;
    }
    int full = len >= hl + 5;
    long addr = full ? q[hl + 1] << 8 | q[hl + 2] : -1, cnt = full ? q[hl + 3] << 8 | q[hl + 4] : 0;
    long rel = addr - base;
    switch (r.function) {
    case FC_READ:
        if (!full || cnt < 1 || cnt > MAX_READ) return refuse(r, EXC_VALUE);
        if (!mp_mb_readable(rel, cnt)) return refuse(r, EXC_ADDRESS);
        r.action = MP_MB_READ, r.rel = rel, r.count = cnt;
        return r;
    case FC_WRITE_ONE:
        if (!full) return refuse(r, EXC_VALUE);
        if (rel != MP_MB_AVAIL) return refuse(r, EXC_ADDRESS);
        r.action = MP_MB_WRITE, r.value = (uint16_t)cnt;
        return r;
    case FC_WRITE_MANY: {
        long bytes = len >= hl + 6 ? q[hl + 5] : -1;
        if (len < hl + 6 || cnt < 1 || cnt > MAX_WRITE || bytes != 2 * cnt || len < hl + 6 + (size_t)bytes)
            return refuse(r, EXC_VALUE);
        if (rel != MP_MB_AVAIL || cnt != 1) return refuse(r, EXC_ADDRESS);
        r.action = MP_MB_WRITE, r.value = (uint16_t)(q[hl + 6] << 8 | q[hl + 7]);
        return r;
    }
    default:
        return refuse(r, EXC_FUNCTION);
    }
}
