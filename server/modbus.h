/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * modbus.h - the Modbus TCP bridge to the cell's PLC (server modbus), on
 * libmodbus.  Off by default.
 *
 * Register map (holding registers, offsets from modbus_base):
 *   0      robot count N of the latest published layer
 *   1      status: 0 idle, 1 computing, 2 result ready, 3 last job failed
 *   2-3    result sequence number (uint32, high word first)
 *   4-5    layer z in um (int32, high word first; 0 without z)
 *   6      heartbeat, +1 every second
 *   7      error of the last failed job (0 none): a fixed number per error
 *          code, see mp_modbus_error_register (docs/modbus.md)
 *   8      sites published (<= MP_MB_MAX_SITES)
 *   9      the request's team size ("team"; 0 = none): register 0 is the
 *          layer's active robots, at most this many
 *   10-11  the layer's print time in ms (uint32, high word first): its
 *          schedule's makespan (robot.clearance kept between the heads)
 *   12     the bases the layer's robots stand on (0 = none: they stand
 *          on the boundary); the sites' robots stand at them, in order
 *   16...  site k: x at 16+4k (int32 um), y at 18+4k
 *   200    written by the PLC: robots available (0 = no limit), used as
 *          max_robots for published jobs
 * Every other address, and every write but to 200, gets the exception
 * "illegal data address".  The block changes under one lock, so a read
 * never mixes two results.
 *
 * server mode: listens (default 127.0.0.1:1502); one thread and one
 * libmodbus context per PLC connection, so a slow or half-open PLC stalls
 * only itself.  A frame must be well formed (protocol id 0, an MBAP length
 * that matches, a function code below 0x80) or the connection closes;
 * requests are validated (function, address range, counts, byte count
 * against the frame; mbframe.h) before libmodbus builds any reply.  A PLC silent for
 * modbus_idle_timeout_ms is closed, and when all MP_MODBUS_MAX_PLCS slots
 * are taken a newcomer replaces the connection idle longest.
 * client mode: one thread connects to the PLC and writes the block
 * (function 16) after each published result and the heartbeat each
 * second, reading back register 200; it reconnects with capped
 * exponential backoff.  Publishing only copies into the block under a
 * mutex: no PLC can block a worker or the I/O thread.
 */
#ifndef MP_SRV_MODBUS_H
#define MP_SRV_MODBUS_H

#include "mbframe.h"
#include "srv.h"

#define MP_MODBUS_MAX_PLCS 16 /* PLC connections at once in server mode */

typedef struct mp_modbus mp_modbus;

/* The register-7 number of an error code (core or protocol): a fixed table
 * by wire name, 255 for a code it does not list. */
uint16_t mp_modbus_error_register(int code);

/* Starts the bridge described by s->cfg (NULL without error when the mode
 * is off).  *port gets the bound port in server mode.  On failure returns
 * NULL and sets *failed. */
mp_modbus *mp_modbus_start(mp_srv *s, int *port, int *failed);

/* Publishes a job's state: m == NULL when it was accepted (computing),
 * else its terminal message.  I/O thread; never blocks on the network. */
void mp_modbus_publish(void *bridge, const mp_job *j, const mp_msg *m);

void mp_modbus_stop(mp_modbus *b);

#endif
