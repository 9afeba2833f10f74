/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * budget.h - the daemon's memory budget (max_buffered_bytes), shared by
 * the I/O thread and the workers (server budget).
 *
 * The I/O thread counts what the connections hold (their buffers, their
 * jobs' inputs, the results kept: conn.c) and stores it here after each
 * count; a worker charges what a job is about to build beyond that (a
 * mesh's slicer, its sections) before building it, and gives it back when
 * the job's output is handed over.  A charge that would take the two past
 * the cap is refused: MP_ETOOLARGE when it is larger than the cap itself,
 * else MP_EBUSY (retry later).  Ownership: embedded in mp_srv.
 */
#ifndef MP_SRV_BUDGET_H
#define MP_SRV_BUDGET_H

#include <stdatomic.h>
#include <stddef.h>

#include "codes.h"

typedef struct mp_budget {
    size_t cap;
    atomic_size_t held;     /* the connections', as last counted */
    atomic_size_t working;  /* the workers' charges */
} mp_budget;

void mp_budget_init(mp_budget *b, size_t cap);
/* MP_OK (charged), or MP_EBUSY / MP_ETOOLARGE with err saying what for. */
int mp_budget_charge(mp_budget *b, size_t bytes, const char *what, mp_error *err);
void mp_budget_release(mp_budget *b, size_t bytes);

#endif
