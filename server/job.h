/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * job.h - one layer to partition, as the daemon tracks it (server job).
 *
 * A job is created and freed by the I/O thread; between those it is owned
 * by the queue, then by one worker.  The fields a worker reads are set
 * before it is queued and not changed after, except `cancel` (atomic).
 */
#ifndef MP_SRV_JOB_H
#define MP_SRV_JOB_H

#include <stdatomic.h>
#include <stdint.h>

#include "layer.h"
#include "medialpart.h"
#include "request.h"

typedef enum mp_job_format {
    MP_JOB_EVENTS, /* stream every event as a JSON line (TCP, HTTP ndjson) */
    MP_JOB_BODY    /* only the terminal result/error, as a JSON body (HTTP) */
} mp_job_format;

typedef struct mp_job {
    uint64_t sink;                 /* destination (srv.h); may be gone by the end */
    char id[MP_PROTO_MAX_ID + 1];  /* the request's id, JSON text */
    long layer;                    /* index in a multi-layer request, -1 otherwise */
    mp_proto_layer *input;         /* owned */
    mp_params params;
    mp_pt *bases;                  /* params.bases (owned copy) */
    int team;                      /* the request's team (0 = none) */
    mp_result *warm;               /* the request's warm start: its sites alone (owned), or NULL */
    int64_t deadline_ns;           /* CLOCK_MONOTONIC, 0 = none */
    double max_work;               /* cost model limit (config max_work) */
    int64_t progress_ns;           /* minimum gap between progress events */
    mp_job_format format;
    int publish;
    int geojson;                   /* results as GeoJSON FeatureCollections */
    int svg;                       /* the result object gains "svg" (the CLI's picture) */
    struct mp_plan_task *task;     /* a part's task (plan.h): run by the worker, its outcome in the task */
    struct mp_srv_plan *splan;     /* ... of this part being planned (srv.c) */
    mp_proto_request *mesh;        /* a mesh to read and slice (owned), instead of a layer */
    mp_proto_limits lim;           /* ... under these limits */
    size_t held_bytes;             /* what its sink counts in the budget: a mesh's file while it waits, a layer's
                                      points while it is queued or running */
    atomic_int cancel;
    int64_t queued_ns, started_ns;
    struct mp_job *qnext;          /* queue link (under the queue's lock) */
    struct mp_job *sprev, *snext;  /* the sink's job list (I/O thread only) */
    int64_t last_progress_ns;      /* worker only */
} mp_job;

#endif
