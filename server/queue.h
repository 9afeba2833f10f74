/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * queue.h - the bounded job queue between the I/O thread and the workers
 * (server queue).  A mutex and a condition variable; never grows past its
 * capacity: mp_queue_push fails instead and the caller answers "busy".
 *
 * Fair between clients: a worker takes the first job of the client
 * (sink) served longest ago, so a one-layer request does not wait behind
 * the hundreds of layers another client's mesh queued first; one
 * client's jobs run in the order they came.  The choice looks at the
 * first MP_QUEUE_LOOK jobs and remembers the last MP_QUEUE_CLIENTS
 * clients served (a client forgotten counts as not served lately).
 */
#ifndef MP_SRV_QUEUE_H
#define MP_SRV_QUEUE_H

#include <stddef.h>

#include "job.h"

#define MP_QUEUE_LOOK 4096
#define MP_QUEUE_CLIENTS 64

typedef struct mp_queue mp_queue;

mp_queue *mp_queue_create(size_t capacity);
/* Frees the queue; jobs still in it are not freed (drain it first). */
void mp_queue_free(mp_queue *q);

/* Appends n jobs all or none: returns 0 and the number of jobs queued
 * before them in *ahead (the jobs that may run first), or -1 when they do
 * not fit. */
int mp_queue_push(mp_queue *q, mp_job **jobs, size_t n, size_t *ahead);

/* Blocks for the next job; NULL once the queue is closed and empty. */
mp_job *mp_queue_pop(mp_queue *q);

/* Removes j if it is still queued: 1 if removed, 0 if a worker has it. */
int mp_queue_remove(mp_queue *q, mp_job *j);

/* Takes every queued job out (for shutdown); returns the list via qnext. */
mp_job *mp_queue_take_all(mp_queue *q);

/* Wakes the workers and makes pop return NULL when empty. */
void mp_queue_close(mp_queue *q);

size_t mp_queue_length(mp_queue *q);
size_t mp_queue_capacity(const mp_queue *q);

#endif
