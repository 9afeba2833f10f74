/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * srv.h - the daemon's shared state and the job life cycle on the I/O
 * thread (server srv).
 *
 * Front ends (tcp.c, http.c) register a sink per client, hand parsed
 * requests to mp_srv_submit, and receive their jobs' events through the
 * sink's deliver hook.  Everything here runs on the I/O thread except the
 * workers (pool.c), which reach it only through the mailbox.  A sink that
 * closes drops its queued jobs and cancels its running ones; their late
 * events are counted and dropped.
 */
#ifndef MP_SRV_SRV_H
#define MP_SRV_SRV_H

#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>

#include "config.h"
#include "job.h"
#include "metrics.h"
#include "pool.h"
#include "queue.h"
#include "request.h"

struct event_base;
struct event;
struct mp_proto_part;

typedef struct mp_sink mp_sink;

/* Who jobs count against for the share of the queue (max_inflight): a
 * TCP connection is a client of its own, HTTP connections from one
 * address are one client. */
typedef struct mp_client {
    char key[64];
    size_t jobs;               /* queued or running */
    size_t refs;               /* sinks on it (a shared one) */
    struct mp_client *next;
} mp_client;

typedef struct mp_sink_ops {
    /* A job's event (text, newline-terminated for MP_JOB_EVENTS) or, when
     * m->terminal, its result/error; text may be NULL only for a terminal
     * message that could not be serialised (out of memory). */
    void (*deliver)(mp_sink *s, mp_job *j, const mp_msg *m);
    /* A mesh request was sliced: its rows (p->nrows of them, each to get
     * its layer event, then the summary), before any of its events.  May
     * be NULL. */
    void (*part)(mp_sink *s, const struct mp_proto_part *p);
} mp_sink_ops;

struct mp_sink {
    uint64_t id;
    const mp_sink_ops *ops;
    void *owner;
    mp_job *jobs;     /* this sink's live jobs (queued or running) */
    size_t njobs;
    size_t held_bytes; /* its jobs' inputs (counted in the connection's budget) and, for HTTP, the results kept */
    mp_client *client; /* its own, or a shared one */
    mp_client own;
    mp_sink *hnext;   /* registry chain */
    char peer[64];    /* the client's address (the log's peer field), set by the front end */
};

/* Called on the I/O thread for each published job (the Modbus bridge):
 * with m == NULL when it is accepted, with its terminal message at the
 * end.  May be NULL. */
typedef void (*mp_srv_publish_fn)(void *user, const mp_job *j, const mp_msg *m);

typedef struct mp_srv {
    mp_srv_config cfg;
    struct event_base *base;
    mp_queue *queue;
    mp_pool *pool;
    struct mp_parser *parser; /* large requests, off the I/O thread (parser.h) */
    mp_metrics metrics;
    struct event *wake;          /* activated by workers: the mailbox has mail */
    mp_sink *reg[1024];          /* sinks by id */
    uint64_t next_sink;
    long live_jobs;              /* created and not yet freed */
    int tcp_port;                /* the JSON-lines listener's port (0 = off): told to clients on the HTTP one */
    int draining;
    mp_srv_publish_fn publish;
    void *publish_user;
    int publish_all;             /* publish every job, not only "publish": true */
    atomic_int max_robots_override; /* > 0: max_robots for published jobs (PLC register 200) */
    mp_client *clients;          /* the shared ones */
    mp_budget budget;            /* max_buffered_bytes, with the workers' charges */
    /* The bytes every connection holds now, against max_buffered_bytes
     * (set by conn.c; NULL: none counted). */
    size_t (*held)(void *user);
    void *held_user;
} mp_srv;

/* Sets up the queue, the workers and the wake event on base.  Returns 0 or
 * -1 (logged). */
int mp_srv_init(mp_srv *s, const mp_srv_config *cfg, struct event_base *base);
/* Stops the workers (after the queue is empty) and frees everything. */
void mp_srv_fini(mp_srv *s);

/* Opens k; client names the shared client it counts against (an HTTP
 * address), NULL for one of its own (a TCP connection). */
void mp_sink_open(mp_srv *s, mp_sink *k, const mp_sink_ops *ops, void *owner, const char *client);
/* Unregisters k: queued jobs are dropped, running ones canceled. */
void mp_sink_close(mp_srv *s, mp_sink *k);

/* Queues every layer of a partition request (taking them out of r) for
 * sink k, all or none.  Errors (busy, shutting down, too many in flight)
 * are delivered to k as terminal events, one per layer.  A mesh request
 * not yet sliced (r->mesh) becomes one job that a worker reads and slices
 * (taking r's mesh and slicing members); its layers are then submitted
 * as here, or its error delivered as the mesh's.  Returns the number of
 * jobs queued. */
size_t mp_srv_submit(mp_srv *s, mp_sink *k, mp_proto_request *r, mp_job_format format);

/* Cancels the jobs of k whose id is target (JSON text): a queued one ends
 * at once with "canceled", a running one at its next check.  Returns how
 * many were found. */
size_t mp_srv_cancel(mp_srv *s, mp_sink *k, const char *target);

/* Delivers a terminal error for a job that never got queued. */
void mp_srv_reject(mp_srv *s, mp_sink *k, mp_job_format format, const char *id, long layer, int code,
                   const char *message);

/* Cancels every job (queued ones end with "shutting_down"). */
void mp_srv_cancel_all(mp_srv *s);

/* The stats reply members as JSON text (malloc'ed). */
char *mp_srv_stats_json(mp_srv *s);

/* The jobs one client may have queued or running: max_inflight, or (0)
 * three quarters of the queue plus the workers, so that one client never
 * fills the queue. */
size_t mp_srv_share(const mp_srv *s);

/* The limits a request is read and a mesh sliced under: the config's
 * max_layers, max_deadline_ms and max_mesh_triangles. */
mp_proto_limits mp_srv_limits(const mp_srv *s);


#endif
