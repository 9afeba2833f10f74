/*
 * metrics.c - Prometheus text exposition (metrics.h).
 */
#define _POSIX_C_SOURCE 200809L
#include "metrics.h"

#include <dirent.h>
#include <stdarg.h>
#include <sys/resource.h>
#include <unistd.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "request.h"

static const double bounds_ms[MP_METRICS_BUCKETS - 1] = {5, 10, 25, 50, 100, 250, 500, 1000, 2500, 5000, 10000, 30000, 60000};
static const int statuses[MP_METRICS_STATUSES] = {200, 204, 400, 401, 404, 405, 408, 413, 429, 431, 500, 501, 503, 504, 505};
static const char *const stages[5] = {"validate", "mat", "select", "place", "cells"};

void mp_metrics_job(mp_metrics *m, int code, double latency_ms, const mp_result *r)
{
    atomic_fetch_add(&m->jobs[code >= 0 && code < MP_METRICS_CODES ? code : MP_EINTERNAL], 1);
    int b = 0;
    while (b < MP_METRICS_BUCKETS - 1 && latency_ms > bounds_ms[b]) b++;
    atomic_fetch_add(&m->latency[b], 1);
    atomic_fetch_add(&m->latency_sum_us, (long)(latency_ms * 1000));
    if (r && code == 0) {
        int rb = 0;
        while (rb < MP_METRICS_ROBOT_BUCKETS - 1 && r->robots > (1 << rb)) rb++;
        atomic_fetch_add(&m->robots[rb], 1);
        atomic_fetch_add(&m->robots_sum, r->robots);
    }
    if (r) {
        const double t[5] = {r->timing_ms.validate, r->timing_ms.mat, r->timing_ms.select, r->timing_ms.place,
                             r->timing_ms.cells};
        for (int k = 0; k < 5; k++) atomic_fetch_add(&m->stage_us[k], (long)(t[k] * 1000));
    }
}

void mp_metrics_http(mp_metrics *m, int status)
{
    for (int k = 0; k < MP_METRICS_STATUSES; k++)
        if (statuses[k] == status) atomic_fetch_add(&m->http_status[k], 1);
}

typedef struct text {
    char *buf;
    size_t len, cap;
    int lost;  /* a line could not be added: the page is not answered */
} text;

static void put(text *t, const char *fmt, ...)
{
    va_list ap;
    for (;;) {
        va_start(ap, fmt);
        int n = vsnprintf(t->buf ? t->buf + t->len : NULL, t->buf ? t->cap - t->len : 0, fmt, ap);
        va_end(ap);
        if (n < 0) {
            t->lost = 1;
            return;
        }
        if (t->buf && t->len + (size_t)n < t->cap) {
            t->len += (size_t)n;
            return;
        }
        size_t cap = (t->cap + (size_t)n + 1) * 2;
        char *b = realloc(t->buf, cap);
        if (!b) {
            t->lost = 1;
            return;
        }
        t->buf = b;
        t->cap = cap;
    }
}

/* The standard process_* metrics, from getrusage and /proc/self. */
static void process_metrics(text *t, const mp_metrics *m)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    double cpu = (double)ru.ru_utime.tv_sec + (double)ru.ru_utime.tv_usec / 1e6 + (double)ru.ru_stime.tv_sec +
                 (double)ru.ru_stime.tv_usec / 1e6;
    long pages = 0, rss = 0, fds = 0;
    FILE *f = fopen("/proc/self/statm", "r");
    if (f) {
        if (fscanf(f, "%ld %ld", &pages, &rss) != 2) rss = 0;
        fclose(f);
    }
    DIR *d = opendir("/proc/self/fd");
    for (struct dirent *e; d && (e = readdir(d));) fds += e->d_name[0] != '.';
    if (d) closedir(d), fds--; /* the directory's own descriptor */
    struct rlimit nofile;
    getrlimit(RLIMIT_NOFILE, &nofile);
    put(t, "# HELP process_cpu_seconds_total User and system CPU time.\n# TYPE process_cpu_seconds_total counter\n"
           "process_cpu_seconds_total %.3f\n", cpu);
    put(t, "# HELP process_resident_memory_bytes Resident memory.\n# TYPE process_resident_memory_bytes gauge\n"
           "process_resident_memory_bytes %ld\n", rss * sysconf(_SC_PAGESIZE));
    put(t, "# HELP process_virtual_memory_bytes Virtual memory.\n# TYPE process_virtual_memory_bytes gauge\n"
           "process_virtual_memory_bytes %ld\n", pages * sysconf(_SC_PAGESIZE));
    put(t, "# HELP process_open_fds Open file descriptors.\n# TYPE process_open_fds gauge\nprocess_open_fds %ld\n", fds);
    put(t, "# HELP process_max_fds The file descriptor limit.\n# TYPE process_max_fds gauge\nprocess_max_fds %ld\n",
        (long)nofile.rlim_cur);
    put(t, "# HELP process_start_time_seconds Start time, Unix seconds.\n# TYPE process_start_time_seconds gauge\n"
           "process_start_time_seconds %.3f\n", m->start_time);
}

char *mp_metrics_render(mp_metrics *m, const mp_srv_config *cfg, size_t queue_len, size_t queue_cap, int draining)
{
    text t = {0};
    /* The daemon's limits (PROTOCOL.md, Limits), one metric per unit. */
    const struct { const char *unit, *name; double v; } lim[] = {
        {"bytes", "max_request_bytes", (double)cfg->max_request_bytes}, {"count", "max_layers", (double)cfg->max_layers},
        {"count", "max_mesh_triangles", (double)cfg->max_mesh_triangles}, {"count", "max_work", (double)cfg->max_work},
        {"count", "max_connections", (double)cfg->max_connections},
        {"count", "max_http_connections", (double)cfg->max_http_connections},
        {"count", "max_inflight", (double)cfg->max_inflight},
        {"seconds", "max_deadline", (double)cfg->max_deadline_ms / 1000}};
    static const char *const units[] = {"bytes", "count", "seconds"};
    for (size_t u = 0; u < 3; u++) {
        put(&t, "# HELP medialpart_limit_%s The daemon's limits in %s (PROTOCOL.md, Limits).\n# TYPE medialpart_limit_%s gauge\n",
            units[u], units[u], units[u]);
        for (size_t k = 0; k < sizeof lim / sizeof *lim; k++)
            if (!strcmp(lim[k].unit, units[u])) put(&t, "medialpart_limit_%s{name=\"%s\"} %.15g\n", units[u], lim[k].name, lim[k].v);
    }
    put(&t, "# HELP medialpart_build_info The running version.\n# TYPE medialpart_build_info gauge\n"
            "medialpart_build_info{version=\"%s\"} 1\n", MP_VERSION);
    process_metrics(&t, m);
    put(&t, "# HELP medialpart_job_robots Robots per successful job.\n# TYPE medialpart_job_robots histogram\n");
    long acc = 0, total = 0;
    for (int b = 0; b < MP_METRICS_ROBOT_BUCKETS; b++) total += atomic_load(&m->robots[b]);
    for (int b = 0; b < MP_METRICS_ROBOT_BUCKETS - 1; b++) {
        acc += atomic_load(&m->robots[b]);
        put(&t, "medialpart_job_robots_bucket{le=\"%d\"} %ld\n", 1 << b, acc);
    }
    put(&t, "medialpart_job_robots_bucket{le=\"+Inf\"} %ld\nmedialpart_job_robots_sum %ld\nmedialpart_job_robots_count %ld\n",
        total, atomic_load(&m->robots_sum), total);
    put(&t, "# HELP medialpart_requests_total Requests received, by front end.\n# TYPE medialpart_requests_total counter\n");
    put(&t, "medialpart_requests_total{proto=\"tcp\"} %ld\nmedialpart_requests_total{proto=\"http\"} %ld\n",
        atomic_load(&m->requests_tcp), atomic_load(&m->requests_http));
    put(&t, "# HELP medialpart_jobs_total Finished jobs (one layer each), by outcome.\n# TYPE medialpart_jobs_total counter\n");
    for (int c = 0; c < MP_METRICS_CODES; c++) {
        long v = atomic_load(&m->jobs[c]);
        if (v || c == 0) put(&t, "medialpart_jobs_total{outcome=\"%s\"} %ld\n", c == 0 ? "ok" : mp_proto_code_name(c), v);
    }
    put(&t, "# HELP medialpart_queue_depth Jobs waiting for a worker.\n# TYPE medialpart_queue_depth gauge\nmedialpart_queue_depth %zu\n", queue_len);
    put(&t, "# HELP medialpart_queue_capacity Queue size limit.\n# TYPE medialpart_queue_capacity gauge\nmedialpart_queue_capacity %zu\n", queue_cap);
    put(&t, "# HELP medialpart_jobs_in_flight Jobs a worker is running.\n# TYPE medialpart_jobs_in_flight gauge\nmedialpart_jobs_in_flight %ld\n",
        atomic_load(&m->running));
    put(&t, "# HELP medialpart_draining 1 while shutting down.\n# TYPE medialpart_draining gauge\nmedialpart_draining %d\n", draining);
    put(&t, "# HELP medialpart_job_latency_seconds Time from acceptance to the terminal event.\n# TYPE medialpart_job_latency_seconds histogram\n");
    long cum = 0;
    for (int b = 0; b < MP_METRICS_BUCKETS; b++) {
        cum += atomic_load(&m->latency[b]);
        if (b < MP_METRICS_BUCKETS - 1) put(&t, "medialpart_job_latency_seconds_bucket{le=\"%g\"} %ld\n", bounds_ms[b] / 1000, cum);
        else put(&t, "medialpart_job_latency_seconds_bucket{le=\"+Inf\"} %ld\n", cum);
    }
    put(&t, "medialpart_job_latency_seconds_sum %.6f\nmedialpart_job_latency_seconds_count %ld\n",
        (double)atomic_load(&m->latency_sum_us) / 1e6, cum);
    put(&t, "# HELP medialpart_stage_seconds_total Time spent in each pipeline stage.\n# TYPE medialpart_stage_seconds_total counter\n");
    for (int k = 0; k < 5; k++)
        put(&t, "medialpart_stage_seconds_total{stage=\"%s\"} %.6f\n", stages[k], (double)atomic_load(&m->stage_us[k]) / 1e6);
    put(&t, "# HELP medialpart_tcp_connections Open TCP connections.\n# TYPE medialpart_tcp_connections gauge\nmedialpart_tcp_connections %ld\n",
        atomic_load(&m->tcp_open));
    put(&t, "# HELP medialpart_tcp_connections_total TCP connections accepted, and refused over the limit.\n# TYPE medialpart_tcp_connections_total counter\n");
    put(&t, "medialpart_tcp_connections_total{result=\"accepted\"} %ld\nmedialpart_tcp_connections_total{result=\"refused\"} %ld\n",
        atomic_load(&m->tcp_total), atomic_load(&m->tcp_refused));
    put(&t, "# HELP medialpart_http_responses_total HTTP responses by status.\n# TYPE medialpart_http_responses_total counter\n");
    for (int k = 0; k < MP_METRICS_STATUSES; k++)
        put(&t, "medialpart_http_responses_total{status=\"%d\"} %ld\n", statuses[k], atomic_load(&m->http_status[k]));
    put(&t, "# HELP medialpart_connections_closed_total Connections the daemon closed to protect itself: evicted for a "
            "newcomer when full, shed over a buffer budget, timed out; and accepts dropped for want of descriptors.\n"
            "# TYPE medialpart_connections_closed_total counter\n");
    put(&t, "medialpart_connections_closed_total{why=\"evicted\"} %ld\nmedialpart_connections_closed_total{why=\"shed\"} %ld\n"
            "medialpart_connections_closed_total{why=\"timeout\"} %ld\nmedialpart_connections_closed_total{why=\"emfile\"} %ld\n",
        atomic_load(&m->conn_evicted), atomic_load(&m->conn_shed), atomic_load(&m->conn_timeouts),
        atomic_load(&m->accept_emfile));
    put(&t, "# HELP medialpart_events_dropped_total Events for clients already gone.\n# TYPE medialpart_events_dropped_total counter\nmedialpart_events_dropped_total %ld\n",
        atomic_load(&m->events_dropped));
    put(&t, "# HELP medialpart_modbus_plcs Connected PLCs (Modbus bridge).\n# TYPE medialpart_modbus_plcs gauge\nmedialpart_modbus_plcs %ld\n",
        atomic_load(&m->modbus_plcs));
    put(&t, "# HELP medialpart_modbus_total Modbus bridge operations.\n# TYPE medialpart_modbus_total counter\n");
    put(&t, "medialpart_modbus_total{op=\"read\"} %ld\nmedialpart_modbus_total{op=\"write\"} %ld\nmedialpart_modbus_total{op=\"error\"} %ld\nmedialpart_modbus_total{op=\"reconnect\"} %ld\n",
        atomic_load(&m->modbus_reads), atomic_load(&m->modbus_writes), atomic_load(&m->modbus_errors),
        atomic_load(&m->modbus_reconnects));
    if (t.lost) free(t.buf), t.buf = NULL; /* never a page with lines missing */
    return t.buf;
}
