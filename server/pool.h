/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * pool.h - the worker threads and their mailbox to the I/O thread (server
 * pool).
 *
 * Each worker takes a job from the queue, runs the core on it, and posts
 * its events - already serialised, so the I/O thread only copies bytes - to
 * a mailbox.  Posting never blocks on the network: the mailbox is a list
 * under a mutex, and the first message into an empty mailbox calls the
 * notify hook (which wakes the event loop).
 */
#ifndef MP_SRV_POOL_H
#define MP_SRV_POOL_H

#include <stddef.h>

#include "budget.h"
#include "job.h"
#include "metrics.h"
#include "queue.h"

#define MP_MSG_MAX_SITES 64

typedef struct mp_msg {
    mp_job *job;
    char *text;      /* event line or body, owned */
    int terminal;    /* the job's last message: the I/O thread frees the job */
    int code;        /* terminal: outcome (MP_OK or an error code) */
    int robots;      /* terminal, ok: N */
    int team;        /* terminal, ok: the request's team (0 = none) */
    int nbases;      /* terminal, ok: the bases its robots stand on (0 = none) */
    double time_s;   /* terminal, ok: the layer's print time (slowest robot) */
    double work_s;   /* terminal, ok: its robots' print times added up */
    double max_over_min; /* terminal, ok: the cells' balance */
    char error[256];  /* terminal, failed: the message */
    double z;        /* terminal, ok: layer z (has_z) */
    int has_z;
    size_t nsites;   /* terminal, ok: up to MP_MSG_MAX_SITES sites */
    double sites[2 * MP_MSG_MAX_SITES];
    double run_ms;   /* terminal: time in the core */
    mp_proto_request *sliced; /* terminal, ok, a mesh job: its request sliced (owned) */
    int gcode;       /* a part's program piece (not terminal): robot's, for the job's layer (-1: the head) */
    size_t robot;
    const char *program; /* ... its G-code (borrowed for the call; text is its gcode event, or NULL for a body) */
    struct mp_msg *next;
} mp_msg;

typedef struct mp_pool mp_pool;

/* Starts n workers on q; a mesh job charges b (may be NULL) for what it
 * builds.  notify(user) runs on a worker thread whenever the mailbox goes
 * from empty to non-empty.  NULL on failure. */
mp_pool *mp_pool_create(size_t n, mp_queue *q, mp_budget *b, mp_metrics *m, void (*notify)(void *), void *user);

/* Takes every message, oldest first (a list through next). */
mp_msg *mp_pool_take(mp_pool *p);
void mp_msg_free(mp_msg *m);

/* Waits for the workers to exit (close the queue first), then frees. */
void mp_pool_free(mp_pool *p);

#endif
