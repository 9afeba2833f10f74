/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * metrics.h - counters of medialpartd, rendered in the Prometheus text
 * format for GET /metrics (server metrics).  Every counter is atomic, so
 * workers and the I/O thread update them without a lock.
 */
#ifndef MP_SRV_METRICS_H
#define MP_SRV_METRICS_H

#include <stdatomic.h>
#include <stddef.h>

#include "config.h"
#include "medialpart.h"

#define MP_METRICS_CODES 128   /* job outcome codes are < this (core and proto) */
#define MP_METRICS_BUCKETS 14  /* job latency histogram */
#define MP_METRICS_STATUSES 15 /* HTTP statuses counted */
#define MP_METRICS_ROBOT_BUCKETS 10 /* robots per job: 1 2 4 ... 256, +Inf */

typedef struct mp_metrics {
    atomic_long requests_tcp, requests_http;
    atomic_long jobs[MP_METRICS_CODES];     /* finished jobs by outcome code (0 = ok) */
    atomic_long running;                    /* jobs a worker is on */
    atomic_long latency[MP_METRICS_BUCKETS];/* job latency (queue + run), cumulative at render */
    atomic_long latency_sum_us;
    atomic_long stage_us[5];                /* validate, mat, select, place, cells */
    atomic_long tcp_open, tcp_total, tcp_refused;
    atomic_long http_status[MP_METRICS_STATUSES];
    atomic_long events_dropped;             /* events for a client already gone */
    atomic_long conn_evicted, conn_shed, conn_timeouts, accept_emfile; /* conn.c */
    atomic_long modbus_plcs, modbus_reads, modbus_writes, modbus_errors, modbus_reconnects;
    atomic_long robots[MP_METRICS_ROBOT_BUCKETS]; /* robots per successful job */
    atomic_long robots_sum;
    double start_time;                      /* the process's start, Unix seconds (set once) */
} mp_metrics;

/* Records a finished job: outcome code, latency, stage times (r may be NULL). */
void mp_metrics_job(mp_metrics *m, int code, double latency_ms, const mp_result *r);

/* Counts an HTTP response status. */
void mp_metrics_http(mp_metrics *m, int status);

/* The exposition text (malloc'ed); NULL when memory runs out (never a
 * page with lines missing: GET /metrics answers 503 then). */
char *mp_metrics_render(mp_metrics *m, const mp_srv_config *cfg, size_t queue_len, size_t queue_cap, int draining);

#endif
