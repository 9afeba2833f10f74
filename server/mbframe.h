/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * mbframe.h - what the Modbus bridge does with one request frame (server
 * mbframe): the block's register layout and the checks of a Modbus TCP
 * frame, as pure functions (no sockets, no libmodbus), so that they can be
 * fuzzed alone.
 *
 * A frame is the MBAP header (transaction id, protocol id, length, unit)
 * followed by the PDU (function code and data).  It is garbage (close the
 * connection) unless the protocol id is 0, the MBAP length matches the
 * bytes received and the function code is below 0x80.  Then it is for
 * another unit (ignored), or a request that is answered or refused with a
 * Modbus exception, decided here before libmodbus builds any reply.
 */
#ifndef MP_SRV_MBFRAME_H
#define MP_SRV_MBFRAME_H

#include <stddef.h>
#include <stdint.h>

/* The block: offsets from modbus_base (modbus.h has the meaning); 13-15
 * are reserved and read as zeros, so that 0-19 is one block read. */
enum { MP_MB_N = 0, MP_MB_STATUS = 1, MP_MB_SEQ = 2, MP_MB_Z = 4, MP_MB_HEART = 6, MP_MB_ERROR = 7,
       MP_MB_NSITES = 8, MP_MB_TEAM = 9, MP_MB_TIME = 10, MP_MB_BASES = 12, MP_MB_LAST = 15, MP_MB_SITES = 16,
       MP_MB_AVAIL = 200, MP_MB_SIZE = 201 };
#define MP_MB_MAX_SITES 46   /* 16 + 4 * 46 = 200: sites stop before register 200 */
#define MP_MB_HEADER 7       /* MBAP header bytes, the unit id included */

typedef enum mp_mb_action {
    MP_MB_GARBAGE,   /* not a Modbus TCP request: close the connection */
    MP_MB_IGNORE,    /* for another unit id */
    MP_MB_READ,      /* function 3 on mapped registers: answer */
    MP_MB_WRITE,     /* function 6 or 16 to register 200: value */
    MP_MB_EXCEPTION  /* refuse with exception code `exception` */
} mp_mb_action;

typedef struct mp_mb_request {
    mp_mb_action action;
    int function;       /* the PDU's function code */
    int exception;      /* MP_MB_EXCEPTION: 1 illegal function, 2 address, 3 value */
    long rel, count;    /* MP_MB_READ: first register (relative) and count */
    uint16_t value;     /* MP_MB_WRITE: the value for register 200 */
} mp_mb_request;

/* Decides what to do with frame q[0..len) for a bridge of unit id `unit`
 * whose block starts at register `base`.  Never reads past q + len. */
mp_mb_request mp_mb_check(const uint8_t *q, size_t len, int unit, long base);

/* 1 if every register of [rel, rel + n) is mapped. */
int mp_mb_readable(long rel, long n);

#endif
