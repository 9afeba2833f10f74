/*
 * srv.c - sinks, submission, cancellation and the mailbox drain (srv.h).
 */
#define _POSIX_C_SOURCE 200809L
#include "srv.h"
#include "parser.h"

#include <event2/event.h>
#include <event2/thread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "events.h"
#include "layer.h"
#include "log.h"
#include "part.h"
#include "result.h"

mp_proto_limits mp_srv_limits(const mp_srv *s)
{
    return (mp_proto_limits){(size_t)s->cfg.max_layers, s->cfg.max_deadline_ms, (size_t)s->cfg.max_mesh_triangles};
}

static size_t slot(uint64_t id)
{
    return (size_t)(id * 0x9e3779b97f4a7c15ULL >> 54); /* 1024 buckets */
}

static mp_sink *lookup(mp_srv *s, uint64_t id)
{
    for (mp_sink *k = s->reg[slot(id)]; k; k = k->hnext)
        if (k->id == id) return k;
    return NULL;
}

size_t mp_srv_share(const mp_srv *s)
{
    return (size_t)s->cfg.max_inflight; /* (0 was made the default share at init) */
}

/* The shared client called key (made when new; NULL when memory runs out). */
static mp_client *client_get(mp_srv *s, const char *key)
{
    for (mp_client *c = s->clients; c; c = c->next)
        if (!strcmp(c->key, key)) return c->refs++, c;
    mp_client *c = calloc(1, sizeof *c);
    if (!c) return NULL;
    snprintf(c->key, sizeof c->key, "%s", key);
    c->refs = 1, c->next = s->clients, s->clients = c;
    return c;
}

static void client_put(mp_srv *s, mp_client *c)
{
    if (--c->refs) return;
    for (mp_client **p = &s->clients; *p; p = &(*p)->next)
        if (*p == c) {
            *p = c->next;
            break;
        }
    free(c);
}

void mp_sink_open(mp_srv *s, mp_sink *k, const mp_sink_ops *ops, void *owner, const char *client)
{
    memset(k, 0, sizeof *k);
    k->id = ++s->next_sink;
    k->ops = ops;
    k->owner = owner;
    k->client = client ? client_get(s, client) : NULL;
    if (!k->client) k->client = &k->own, k->own.refs = 1; /* (a shared one that could not be made: its own) */
    size_t b = slot(k->id);
    k->hnext = s->reg[b];
    s->reg[b] = k;
}

static void free_job(mp_srv *s, mp_job *j)
{
    if (j->part && --j->part->refs == 0) mp_proto_part_free(j->part);
    mp_proto_request_free(j->mesh);
    mp_proto_layer_free(j->input);
    free(j->bases);
    free(j);
    s->live_jobs--;
}

static void unlink_job(mp_sink *k, mp_job *j)
{
    if (j->sprev) j->sprev->snext = j->snext;
    else k->jobs = j->snext;
    if (j->snext) j->snext->sprev = j->sprev;
    j->sprev = j->snext = NULL;
    k->njobs--, k->client->jobs--;
    k->held_bytes -= j->held_bytes;
}

void mp_sink_close(mp_srv *s, mp_sink *k)
{
    for (mp_sink **p = &s->reg[slot(k->id)]; *p; p = &(*p)->hnext)
        if (*p == k) {
            *p = k->hnext;
            break;
        }
    for (mp_job *j = k->jobs, *next; j; j = next) {
        next = j->snext;
        j->sprev = j->snext = NULL;
        if (mp_queue_remove(s->queue, j)) {
            mp_metrics_job(&s->metrics, MP_ECANCELED, (double)(mp_now_ns() - j->queued_ns) / 1e6, NULL);
            free_job(s, j);
        } else {
            atomic_store(&j->cancel, 1); /* its terminal message frees it */
        }
    }
    k->jobs = NULL;
    k->client->jobs -= k->njobs;
    k->njobs = 0;
    k->held_bytes = 0;
    if (k->client != &k->own) client_put(s, k->client);
    k->client = &k->own;
}

void mp_srv_reject(mp_srv *s, mp_sink *k, mp_job_format format, const char *id, long layer, int code,
                   const char *message)
{
    mp_job j = {0};
    mp_msg m = {0};
    mp_log(MP_LOG_INFO, "job job=%s%s peer=%s status=rejected code=%s: %s", id, layer >= 0 ? " (a layer)" : "",
           k && k->peer[0] ? k->peer : "-", mp_proto_code_name(code), message);
    snprintf(j.id, sizeof j.id, "%s", id);
    j.layer = layer;
    j.format = format;
    m.job = &j;
    m.terminal = 1;
    m.code = code;
    if (format == MP_JOB_EVENTS) {
        m.text = mp_proto_event_error(id, layer, code, message);
    } else {
        m.text = mp_proto_error_body(code, message);
    }
    mp_metrics_job(&s->metrics, code, 0, NULL);
    k->ops->deliver(k, &j, &m);
    free(m.text);
}

static void row_decided(mp_sink *k, const char *id, mp_proto_part *p, size_t row, const mp_msg *m);

/* Ends job j (not run, or not to be delivered) with code: its error
 * event, or for a mesh request's layer, that layer's event. */
static void reject_job(mp_srv *s, mp_sink *k, mp_job *j, int code, const char *why)
{
    if (!j->part) {
        mp_srv_reject(s, k, j->format, j->id, j->layer, code, why);
        return;
    }
    mp_proto_row *w = &j->part->rows[j->layer];
    w->decided = 1, w->code = code;
    snprintf(w->msg, sizeof w->msg, "%s", why);
    mp_metrics_job(&s->metrics, code, 0, NULL);
    row_decided(k, j->id, j->part, (size_t)j->layer, NULL);
}

/* A job for layer k of r. */
static mp_job *make_job(mp_srv *s, mp_sink *k, mp_proto_request *r, size_t layer, mp_job_format format)
{
    mp_job *j = calloc(1, sizeof *j);
    if (!j) return NULL;
    j->sink = k->id;
    memcpy(j->id, r->id, sizeof j->id);
    j->layer = r->part ? (long)r->part->job_row[layer] : r->multi ? (long)layer : -1;
    j->params = r->params;
    if (r->params.nbases) { /* (the request goes before its jobs do) */
        if (!(j->bases = malloc(sizeof *j->bases * r->params.nbases))) {
            free(j);
            return NULL;
        }
        memcpy(j->bases, r->params.bases, sizeof *j->bases * r->params.nbases);
        j->params.bases = j->bases;
    }
    j->team = r->team;
    j->part = r->part; /* before a worker can see the job (its events depend on it) */
    j->geojson = r->geojson;
    j->svg = r->svg && !r->geojson;
    j->publish = r->publish || s->publish_all;
    int cap = atomic_load(&s->max_robots_override);
    if (j->publish && cap > 0 && r->params.robots == 0 && (j->params.max_robots == 0 || j->params.max_robots > cap))
        j->params.max_robots = cap;
    long dl = r->deadline_ms ? r->deadline_ms : s->cfg.max_deadline_ms;
    j->queued_ns = mp_now_ns();
    j->deadline_ns = dl > 0 ? j->queued_ns + (int64_t)dl * 1000000 : 0;
    j->max_work = (double)s->cfg.max_work;
    j->progress_ns = (int64_t)s->cfg.progress_ms * 1000000;
    j->format = format;
    atomic_init(&j->cancel, 0);
    return j;
}

/* A row of a mesh request is decided: its layer event (rows decided by the
 * slicing: empty, or the cut did not close), and the summary after the
 * last one. */
static void row_decided(mp_sink *k, const char *id, mp_proto_part *p, size_t row, const mp_msg *m)
{
    mp_proto_row *w = &p->rows[row];
    if (m) {
        w->decided = 1, w->code = m->code;
        w->robots = m->robots, w->max_over_min = m->max_over_min;
        w->time_s = m->time_s, w->work_s = m->work_s;
        if (m->code != MP_OK) snprintf(w->msg, sizeof w->msg, "%s", m->error);
    }
    if (!m && k) { /* decided by the slicing: a message of its own */
        mp_job j = {0};
        mp_msg fake = {0};
        snprintf(j.id, sizeof j.id, "%s", id);
        j.layer = (long)row;
        j.format = MP_JOB_EVENTS;
        fake.job = &j, fake.terminal = 1, fake.code = w->code;
        fake.text = mp_proto_event_layer(id, row, w, NULL);
        k->ops->deliver(k, &j, &fake);
        free(fake.text);
    }
    if (++p->ndecided == p->nrows && k) {
        mp_job j = {0};
        mp_msg sum = {0};
        snprintf(j.id, sizeof j.id, "%s", id);
        j.layer = -1;
        sum.job = &j;
        sum.text = mp_proto_event_summary(id, p);
        k->ops->deliver(k, &j, &sum);
        free(sum.text);
    }
}

/* The mesh part of a submission: one accepted event, the rows the slicing
 * decided; the part then lives as long as its jobs (refs). */
static void submit_part(mp_sink *k, mp_proto_request *r, mp_job **jobs, size_t ahead, mp_job_format format)
{
    mp_proto_part *p = r->part;
    r->part = NULL;
    p->refs = (long)r->nlayers; /* (each job's part was set before it was queued) */
    if (k->ops->part) k->ops->part(k, p);
    if (format == MP_JOB_EVENTS) {
        char members[160];
        snprintf(members, sizeof members, "{\"queue_position\":%zu,\"layers\":%zu,\"jobs\":%zu,\"triangles\":%zu}", ahead,
                 p->nrows, r->nlayers, p->triangles);
        mp_job whole = {0}; /* the part as a whole: no layer */
        mp_msg m = {0};
        snprintf(whole.id, sizeof whole.id, "%s", r->id);
        whole.layer = -1;
        whole.format = format;
        m.job = r->nlayers ? jobs[0] : &whole;
        m.text = mp_proto_event_reply(r->id, "accepted", members);
        if (m.text) k->ops->deliver(k, m.job, &m);
        free(m.text);
    }
    p->ndecided = 0; /* counted again as they are sent */
    for (size_t row = 0; row < p->nrows; row++)
        if (p->rows[row].decided) row_decided(k, r->id, p, row, NULL);
    if (r->nlayers == 0) mp_proto_part_free(p);
}

/* Why n jobs holding bytes may not be queued for k now (NULL: they may),
 * with *code: the daemon draining, the queue or the client's share too
 * small ever (too_large) or now (busy), the memory budget likewise. */
static const char *refusal(mp_srv *s, const mp_sink *k, size_t n, size_t bytes, int part, int *code, char *buf,
                           size_t cap)
{
    size_t q = mp_queue_capacity(s->queue), share = mp_srv_share(s), budget = (size_t)s->cfg.max_buffered_bytes;
    size_t used = (s->held ? s->held(s->held_user) : 0) + atomic_load(&s->budget.working);
    const char *hint = part ? ": use a larger layer_height" : "";
    *code = MP_ETOOLARGE;
    if (s->draining) return *code = MP_EDRAIN, "the daemon is shutting down; send this to another instance";
    if (n > q) snprintf(buf, cap, "%zu layers; the queue holds %zu jobs (option queue)%s", n, q, hint);
    else if (n > share) snprintf(buf, cap, "%zu layers; a client's share of the queue is %zu jobs (option max_inflight)%s", n, share, hint);
    else if (bytes > budget) snprintf(buf, cap, "%zu bytes of layers; the daemon's budget is %zu (option max_buffered_bytes)", bytes, budget);
    else if (k->client->jobs + n > share)
        *code = MP_EBUSY, snprintf(buf, cap, "this client has %zu jobs queued or running and its share is %zu (option "
                                   "max_inflight); retry when some are done", k->client->jobs, share);
    else if (used + bytes > budget - budget / 4) /* (a quarter stays the buffers') */
        *code = MP_EBUSY, snprintf(buf, cap, "the daemon holds %zu of its %zu-byte budget (max_buffered_bytes; jobs may "
                                   "hold three quarters); these %zu bytes do not fit now; retry later", used, budget, bytes);
    else return NULL;
    return buf;
}

/* A mesh to read and slice: one job of its own (mp_srv_submit). */
static size_t submit_mesh(mp_srv *s, mp_sink *k, mp_proto_request *r, mp_job_format format)
{
    size_t ahead = 0;
    int code = MP_ENOMEM;
    char buf[256];
    const char *why = refusal(s, k, 1, r->mesh_len, 0, &code, buf, sizeof buf);
    mp_job *j = why ? NULL : make_job(s, k, r, 0, format);
    if (!why) why = "out of memory queueing the mesh";
    if (j && !(j->mesh = malloc(sizeof *j->mesh))) free(j->bases), free(j), j = NULL;
    if (j) { /* the job takes what r owns: r is left empty for its caller to free */
        j->layer = -1, j->publish = 0, j->part = NULL, j->held_bytes = r->mesh_len;
        j->lim = mp_srv_limits(s);
        *j->mesh = *r;
        r->mesh = NULL, r->slicing = NULL, r->layers = NULL, r->nlayers = 0, r->part = NULL, r->bases = NULL;
    }
    if (j && mp_queue_push(s->queue, &j, 1, &ahead) != 0) {
        *r = *j->mesh; /* back to the caller */
        free(j->mesh), free(j->bases), free(j);
        j = NULL, code = MP_EBUSY, why = "the queue is full; retry later";
    }
    if (!j) {
        mp_srv_reject(s, k, format, r->id, -1, code, why);
        return 0;
    }
    k->held_bytes += j->held_bytes;
    j->snext = k->jobs;
    if (k->jobs) k->jobs->sprev = j;
    k->jobs = j;
    k->njobs++, k->client->jobs++;
    s->live_jobs++;
    return 1;
}

size_t mp_srv_submit(mp_srv *s, mp_sink *k, mp_proto_request *r, mp_job_format format)
{
    if (r->mesh) return submit_mesh(s, k, r, format);
    size_t n = r->nlayers, ahead = 0, bytes = 0;
    int code = MP_OK;
    char buf[256];
    for (size_t i = 0; i < n; i++) bytes += mp_proto_layer_bytes(r->layers[i]);
    const char *why = refusal(s, k, n, bytes, r->part != NULL, &code, buf, sizeof buf);
    if (!why) code = MP_OK;
    mp_job **jobs = code == MP_OK ? calloc(n ? n : 1, sizeof *jobs) : NULL;
    if (code == MP_OK && !jobs) code = MP_ENOMEM, why = "out of memory queueing the job";
    for (size_t i = 0; code == MP_OK && i < n; i++) {
        if (!(jobs[i] = make_job(s, k, r, i, format))) code = MP_ENOMEM, why = "out of memory queueing the job";
        else jobs[i]->input = r->layers[i], jobs[i]->held_bytes = mp_proto_layer_bytes(r->layers[i]); /* (before a worker sees it) */
    }
    if (code == MP_OK && mp_queue_push(s->queue, jobs, n, &ahead) != 0) {
        snprintf(buf, sizeof buf, "the queue is full (%zu jobs); retry later", mp_queue_capacity(s->queue));
        code = MP_EBUSY, why = buf;
    }
    if (code != MP_OK) { /* the layers stay with the request, which frees them */
        if (jobs)
            for (size_t i = 0; i < n; i++)
                if (jobs[i]) free(jobs[i]->bases), free(jobs[i]);
        free(jobs);
        if (r->part) mp_srv_reject(s, k, format, r->id, -1, code, why); /* a mesh: refused as a whole */
        else
            for (size_t i = 0; i < n; i++) mp_srv_reject(s, k, format, r->id, r->multi ? (long)i : -1, code, why);
        return 0;
    }
    for (size_t i = 0; i < n; i++) {
        mp_job *j = jobs[i];
        r->layers[i] = NULL; /* the job owns its layer now */
        j->snext = k->jobs;
        if (k->jobs) k->jobs->sprev = j;
        k->jobs = j;
        k->njobs++, k->client->jobs++;
        k->held_bytes += j->held_bytes;
        s->live_jobs++;
    }
    for (size_t i = 0; i < n; i++)
        if (jobs[i]->publish && s->publish) s->publish(s->publish_user, jobs[i], NULL);
    /* The queue may already have handed jobs to workers, but their events
     * go through the mailbox, drained on this thread after we return. */
    if (r->part) {
        submit_part(k, r, jobs, ahead, format);
        free(jobs);
        return n;
    }
    for (size_t i = 0; i < n && format == MP_JOB_EVENTS; i++) {
        mp_msg m = {0};
        m.job = jobs[i];
        m.text = mp_proto_event_accepted(r->id, jobs[i]->layer, ahead + i);
        if (m.text) k->ops->deliver(k, jobs[i], &m);
        free(m.text);
    }
    free(jobs);
    return n;
}

size_t mp_srv_cancel(mp_srv *s, mp_sink *k, const char *target)
{
    size_t found = 0;
    for (mp_job *j = k->jobs, *next; j; j = next) {
        next = j->snext;
        if (strcmp(j->id, target)) continue;
        found++;
        if (mp_queue_remove(s->queue, j)) {
            unlink_job(k, j);
            reject_job(s, k, j, MP_ECANCELED, "canceled by the client before it started");
            free_job(s, j);
        } else {
            atomic_store(&j->cancel, 1);
        }
    }
    return found;
}

void mp_srv_cancel_all(mp_srv *s)
{
    for (mp_job *j = mp_queue_take_all(s->queue), *next; j; j = next) {
        next = j->qnext;
        mp_sink *k = lookup(s, j->sink);
        if (k) {
            unlink_job(k, j);
            reject_job(s, k, j, MP_EDRAIN, "the daemon stopped before this job ran");
        }
        free_job(s, j);
    }
    for (size_t b = 0; b < 1024; b++)
        for (mp_sink *k = s->reg[b]; k; k = k->hnext)
            for (mp_job *j = k->jobs; j; j = j->snext) atomic_store(&j->cancel, 1);
}

/* One line per job, its fields key=value (the JSON log's fields too). */
static void log_job(const mp_sink *k, const mp_job *j, const mp_msg *m)
{
    char layer[32] = "";
    const char *peer = k && k->peer[0] ? k->peer : "-";
    if (j->layer >= 0) snprintf(layer, sizeof layer, " layer=%ld", j->layer);
    if (m->code == MP_OK)
        mp_log(MP_LOG_INFO, "job job=%s%s peer=%s status=ok code=ok robots=%d ms=%.1f queued_ms=%.1f", j->id, layer, peer,
               m->robots, m->run_ms, (double)(j->started_ns - j->queued_ns) / 1e6);
    else
        mp_log(MP_LOG_INFO, "job job=%s%s peer=%s status=error code=%s ms=%.1f", j->id, layer, peer,
               mp_proto_code_name(m->code), m->run_ms);
}

/* The wake event: drains the mailbox in order. */
static void on_wake(evutil_socket_t fd, short what, void *arg)
{
    (void)fd, (void)what;
    mp_srv *s = arg;
    for (mp_msg *m = mp_pool_take(s->pool), *next; m; m = next) {
        next = m->next;
        mp_job *j = m->job;
        mp_sink *k = lookup(s, j->sink);
        if (m->sliced) { /* a mesh read and cut: its layers are the jobs now */
            if (k) unlink_job(k, j), mp_srv_submit(s, k, m->sliced, j->format);
            free_job(s, j);
            mp_msg_free(m);
            continue;
        }
        if (m->terminal) {
            log_job(k, j, m);
            if (j->publish && s->publish) s->publish(s->publish_user, j, m);
        }
        if (k) {
            if (m->terminal) unlink_job(k, j);
            k->ops->deliver(k, j, m);
        } else {
            atomic_fetch_add(&s->metrics.events_dropped, 1);
        }
        if (m->terminal && j->part) row_decided(k, j->id, j->part, (size_t)j->layer, m);
        if (m->terminal) free_job(s, j);
        mp_msg_free(m);
    }
}

static void wake(void *arg)
{
    event_active(((mp_srv *)arg)->wake, EV_READ, 0);
}

int mp_srv_init(mp_srv *s, const mp_srv_config *cfg, struct event_base *base)
{
    memset(s, 0, sizeof *s);
    struct timespec now;
    clock_gettime(CLOCK_REALTIME, &now);
    s->metrics.start_time = (double)now.tv_sec + (double)now.tv_nsec / 1e9;
    s->cfg = *cfg;
    s->base = base;
    long workers = cfg->workers > 0 ? cfg->workers : sysconf(_SC_NPROCESSORS_ONLN);
    if (workers < 1) workers = 1;
    s->cfg.workers = workers;
    if (s->cfg.max_inflight <= 0) s->cfg.max_inflight = cfg->queue - cfg->queue / 4 + workers; /* (the share: /metrics shows it) */
    s->queue = mp_queue_create((size_t)cfg->queue);
    s->wake = event_new(base, -1, EV_PERSIST, on_wake, s);
    if (!s->queue || !s->wake) {
        mp_log(MP_LOG_ERROR, "out of memory starting up");
        return -1;
    }
    mp_budget_init(&s->budget, (size_t)cfg->max_buffered_bytes);
    s->pool = mp_pool_create((size_t)workers, s->queue, &s->budget, &s->metrics, wake, s);
    if (!s->pool) {
        mp_log(MP_LOG_ERROR, "cannot start %ld worker threads", workers);
        return -1;
    }
    if (!(s->parser = mp_parser_new(base))) {
        mp_log(MP_LOG_ERROR, "cannot start the parser thread");
        return -1;
    }
    return 0;
}

void mp_srv_fini(mp_srv *s)
{
    if (s->queue) mp_queue_close(s->queue);
    mp_pool_free(s->pool); /* joins the workers */
    s->pool = NULL;
    mp_parser_free(s->parser);
    s->parser = NULL;
    if (s->wake) event_free(s->wake);
    mp_queue_free(s->queue);
}

char *mp_srv_stats_json(mp_srv *s)
{
    long ok = atomic_load(&s->metrics.jobs[0]), failed = 0;
    for (int c = 1; c < MP_METRICS_CODES; c++) failed += atomic_load(&s->metrics.jobs[c]);
    json_t *j = json_pack("{s:{s:I,s:I,s:I,s:I,s:I,s:I,s:b,s:s}}", "stats", "queue_depth",
                          (json_int_t)mp_queue_length(s->queue), "queue_capacity",
                          (json_int_t)mp_queue_capacity(s->queue), "workers", (json_int_t)s->cfg.workers, "running",
                          (json_int_t)atomic_load(&s->metrics.running), "jobs_ok", (json_int_t)ok, "jobs_failed",
                          (json_int_t)failed, "draining", s->draining, "version", MP_VERSION);
    char *text = j ? json_dumps(j, JSON_COMPACT) : NULL;
    json_decref(j);
    return text;
}
