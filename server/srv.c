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
#include "jsonmem.h"
#include "layer.h"
#include "log.h"
#include "part.h"
#include "plan.h"
#include "result.h"
#include "svg.h"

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

typedef struct mp_srv_plan mp_srv_plan;

/* A part being planned (see splan_start). */
struct mp_srv_plan {
    mp_plan *plan;
    mp_proto_request *req;     /* the sliced request: its layers and part rows (owned) */
    mp_job_format format;
    size_t refs;               /* its jobs queued or running */
    int alive;                 /* its sink is open */
    int canceled;              /* canceled: the remaining tasks end at once */
    int64_t deadline_ns;
    size_t held;               /* its layers' bytes, in the sink's budget */
};

static void splan_free(mp_srv_plan *sp);

static void free_job(mp_srv *s, mp_job *j)
{
    if (j->splan && --j->splan->refs == 0 && !j->splan->alive) splan_free(j->splan);
    mp_proto_request_free(j->mesh);
    mp_proto_layer_free(j->input);
    free(j->bases);
    mp_result_free(j->warm);
    free(j);
    s->live_jobs--;
}

/* j becomes one of k's live jobs (unlink_job undoes it). */
static void link_job(mp_srv *s, mp_sink *k, mp_job *j)
{
    j->snext = k->jobs;
    if (k->jobs) k->jobs->sprev = j;
    k->jobs = j;
    k->njobs++, k->client->jobs++;
    k->held_bytes += j->held_bytes;
    s->live_jobs++;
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
    for (mp_job *j = k->jobs; j; j = j->snext)
        if (j->splan) j->splan->alive = 0; /* (freed with its last job) */
    for (mp_job *j = k->jobs, *next; j; j = next) {
        next = j->snext;
        j->sprev = j->snext = NULL;
        if (mp_queue_remove(s->queue, j)) {
            mp_log(MP_LOG_INFO, "job job=%s%s peer=%s status=error code=canceled: the client went away before it started",
                   j->id, j->layer >= 0 ? " (a layer)" : "", k->peer[0] ? k->peer : "-");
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

static void splan_advance(mp_srv *s, mp_sink *k, mp_srv_plan *sp);

/* Ends job j (not run, or not to be delivered) with code: its error
 * event, or for a part's task, the task's outcome. */
static void reject_job(mp_srv *s, mp_sink *k, mp_job *j, int code, const char *why)
{
    if (!j->task) {
        mp_srv_reject(s, k, j->format, j->id, j->layer, code, why);
        return;
    }
    j->task->code = code;
    snprintf(j->task->msg, sizeof j->task->msg, "%s", why);
    j->splan->canceled |= code == MP_ECANCELED;
}

/* A job for layer k of r. */
static mp_job *make_job(mp_srv *s, mp_sink *k, mp_proto_request *r, size_t layer, mp_job_format format)
{
    mp_job *j = calloc(1, sizeof *j);
    if (!j) return NULL;
    j->sink = k->id;
    memcpy(j->id, r->id, sizeof j->id);
    j->layer = r->multi ? (long)layer : -1;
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
    if (r->nwarm && !(j->warm = calloc(1, sizeof *j->warm))) { /* (only its sites are read: plan.h) */
        free(j->bases), free(j);
        return NULL;
    }
    if (j->warm && !(j->warm->sites = calloc(r->nwarm, sizeof *j->warm->sites))) {
        free(j->warm), free(j->bases), free(j);
        return NULL;
    }
    for (size_t w = 0; j->warm && w < r->nwarm; w++) j->warm->sites[w] = (mp_site){r->warm[w].x, r->warm[w].y, 0, 0, 0};
    if (j->warm) j->warm->robots = (int)r->nwarm, j->warm->carried = j->warm->carried_max = -1;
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


/* --- a part planned (plan.h) on the workers ---------------------------
 *
 * A mesh read and sliced becomes a plan: its batches of tasks are jobs
 * of the sink, queued fairly with everyone's; when a batch's last job is
 * back (on this thread) the plan steps and queues the next.  When the
 * plan is made, every row's layer event goes out in order, then the
 * summary.  The plan lives as long as its jobs (refs); a sink that
 * closes leaves it to its last job (alive = 0). */

static void splan_free(mp_srv_plan *sp)
{
    mp_plan_free(sp->plan);
    mp_proto_request_free(sp->req);
    free(sp);
}

/* doc gains "svg": the CLI's picture of row k's layer and result.  0, or
 * -1 when memory runs out. */
static int splan_svg(const mp_srv_plan *sp, size_t k, const mp_result *res, json_t *doc)
{
    const mp_layer_in *in = mp_plan_section(sp->plan, k);
    char *buf = NULL;
    size_t len = 0;
    FILE *f = in ? open_memstream(&buf, &len) : NULL;
    if (!f) return -1;
    int bad = mp_proto_svg_write(f, in, res);
    bad |= fclose(f) != 0;
    bad = bad || !buf || json_object_set_new(doc, "svg", json_string(buf));
    free(buf);
    return bad ? -1 : 0;
}

/* A layer event of the plan's row k: its result (as the request asked:
 * the result object or GeoJSON), error or emptiness. */
static char *splan_layer(const mp_srv_plan *sp, size_t k)
{
    mp_proto_row row = sp->req->part->rows[k];
    const char *msg;
    const mp_result *res = mp_plan_result(sp->plan, k);
    row.decided = 1, row.code = mp_plan_outcome(sp->plan, k, &msg);
    snprintf(row.msg, sizeof row.msg, "%s", msg);
    json_t *doc = NULL;
    if (res) {
        json_error_t je;
        int oom = 0;
        const char *text = mp_plan_result_text(sp->plan, k);
        row.robots = res->robots, row.max_over_min = res->imbalance.max_over_min, row.time_s = res->time_s;
        doc = sp->req->geojson ? mp_proto_result_geojson(res)
                               : mp_proto_json_load(text, strlen(text), (size_t)-1, 0, 0, &je, &oom);
        if (doc && sp->req->svg && !sp->req->geojson && splan_svg(sp, k, res, doc)) json_decref(doc), doc = NULL;
        if (!doc) return NULL;
    }
    return mp_proto_event_layer(sp->req->id, k, &row, doc);
}

/* The summary event: the plan's, with the mesh's format, triangles and
 * placement. */
static char *splan_summary(const mp_srv_plan *sp)
{
    unsigned long failures = mp_proto__json_failures();
    json_t *sum = mp_plan_summary(sp->plan);
    const mp_proto_part *p = sp->req->part;
    if (sum) {
        json_object_set_new(sum, "source", json_string(p->format));
        json_object_set_new(sum, "triangles", json_integer((json_int_t)p->triangles));
        if (p->placement) json_object_set(sum, "placement", p->placement);
    }
    json_t *body = sum ? json_pack("{s:o}", "summary", sum) : NULL;
    return body ? mp_proto_event_make(sp->req->id, "summary", -1, body, failures) : NULL;
}

/* Delivers m to k as a message of the part's row (a fake job for its id
 * and row); m's text is freed. */
static void splan_deliver(mp_sink *k, const mp_srv_plan *sp, long row, mp_msg *m)
{
    mp_job j = {0};
    snprintf(j.id, sizeof j.id, "%s", sp->req->id);
    j.layer = row, j.format = sp->format;
    m->job = &j;
    k->ops->deliver(k, &j, m);
    free(m->text);
}

/* Sends what a message of k carries. */
static void splan_send(mp_sink *k, const mp_srv_plan *sp, long row, int terminal, int code, char *text)
{
    mp_msg m = {0};
    m.terminal = terminal, m.code = code, m.text = text;
    splan_deliver(k, sp, row, &m);
}

/* A program piece of robot id for row (-1: its head): as a gcode event
 * for streams, the text alone for bodies.  0, or -1 when memory ran out. */
static int splan_piece(mp_sink *k, const mp_srv_plan *sp, long row, size_t id, const char *program)
{
    mp_msg m = {0};
    m.gcode = 1, m.robot = id, m.program = program;
    if (sp->format == MP_JOB_EVENTS && !(m.text = mp_proto_event_gcode(sp->req->id, row, id, program))) return -1;
    splan_deliver(k, sp, row, &m);
    return 0;
}

/* The programs' heads (before the rows) or row's pieces, when asked and
 * made.  0, or -1 when memory ran out. */
static int splan_programs(mp_sink *k, const mp_srv_plan *sp, long row)
{
    const mp_plan *p = sp->plan;
    if (!sp->req->gcode || mp_plan_gcode_status(p, NULL) != MP_OK) return 0;
    for (size_t id = 0; id < mp_plan_gcode_team(p); id++) {
        const char *text = row < 0 ? mp_plan_gcode_head(p, id) : mp_plan_gcode(p, (size_t)row, id);
        if (text && splan_piece(k, sp, row, id, text)) return -1;
    }
    return 0;
}

/* The plan is made: every row's layer event (and its programs), then
 * the summary. */
static void splan_finish(mp_srv *s, mp_sink *k, mp_srv_plan *sp)
{
    const char *msg;
    const char *why;
    int status = mp_plan_status(sp->plan, &why);
    char *summary = status == MP_OK ? splan_summary(sp) : NULL;
    k->held_bytes -= sp->held;
    if (!summary) { /* (never a plan that is not the plan) */
        mp_srv_reject(s, k, sp->format, sp->req->id, -1, status != MP_OK ? status : MP_ENOMEM,
                      status != MP_OK ? why : "out of memory writing the part's summary");
        splan_free(sp);
        return;
    }
    int lost = splan_programs(k, sp, -1);
    for (size_t row = 0; row < mp_plan_count(sp->plan); row++) {
        int code = mp_plan_outcome(sp->plan, row, &msg);
        const mp_result *res = mp_plan_result(sp->plan, row);
        mp_log(MP_LOG_INFO, "job job=%s (row %zu of a part) peer=%s status=%s code=%s robots=%d", sp->req->id, row,
               k->peer[0] ? k->peer : "-", code == MP_OK ? "ok" : "error", mp_proto_code_name(code), res ? res->robots : 0);
        mp_metrics_job(&s->metrics, code, 0, NULL);
        if (!lost) lost = splan_programs(k, sp, (long)row);
        splan_send(k, sp, (long)row, 1, code, splan_layer(sp, row));
    }
    if (lost) { /* (programs with a piece missing are no programs) */
        free(summary);
        mp_srv_reject(s, k, sp->format, sp->req->id, -1, MP_ENOMEM, "out of memory sending the programs");
    } else {
        splan_send(k, sp, -1, 0, MP_OK, summary);
    }
    splan_free(sp);
}

/* Tasks t[0 .. n) queued as jobs of k: 1, or 0 when they ended here
 * (the part canceled, past its deadline, or the queue full). */
static int splan_queue(mp_srv *s, mp_sink *k, mp_srv_plan *sp, mp_plan_task *t, size_t n)
{
    int late = sp->deadline_ns && mp_now_ns() > sp->deadline_ns;
    mp_job **jobs = sp->canceled || late ? NULL : calloc(n, sizeof *jobs);
    size_t made = 0, ahead;
    for (; jobs && made < n; made++) {
        mp_job *j = jobs[made] = calloc(1, sizeof *j);
        if (!j) break;
        j->sink = k->id, j->layer = (long)t[made].layer, j->format = sp->format, j->task = &t[made], j->splan = sp;
        snprintf(j->id, sizeof j->id, "%s", sp->req->id);
        j->queued_ns = mp_now_ns(), j->deadline_ns = sp->deadline_ns, j->max_work = (double)s->cfg.max_work;
        atomic_init(&j->cancel, 0);
    }
    int queued = jobs && made == n && mp_queue_push(s->queue, jobs, n, &ahead) == 0;
    for (size_t i = 0; i < made; i++) {
        mp_job *j = jobs[i];
        if (!queued) {
            free(j);
            continue;
        }
        link_job(s, k, j);
        sp->refs++;
    }
    free(jobs);
    for (size_t i = 0; !queued && i < n; i++) {
        t[i].code = sp->canceled ? MP_ECANCELED : late ? MP_EDEADLINE : MP_EBUSY;
        snprintf(t[i].msg, sizeof t[i].msg, "%s", sp->canceled ? "canceled by the client"
                 : late ? "the part ran past its deadline" : "the queue was full; retry later");
    }
    return queued;
}

/* From batch t on: queued, or ended here and the plan stepped on, until
 * a batch is queued or the plan is made (then finished). */
static void splan_go(mp_srv *s, mp_sink *k, mp_srv_plan *sp, mp_plan_task *t, size_t n)
{
    for (; t; t = mp_plan_next(sp->plan, &n)) {
        if (splan_queue(s, k, sp, t, n)) return;
        mp_plan_step(sp->plan);
    }
    splan_finish(s, k, sp);
}

/* Where the plan is, as an event (streams only): {"event":"planning",
 * "pass":1,"passes":2,"done":37,"total":536}. */
static void splan_where(mp_sink *k, const mp_srv_plan *sp)
{
    int pass, passes;
    size_t done, total;
    char members[128];
    if (sp->format != MP_JOB_EVENTS) return;
    mp_plan_where(sp->plan, &pass, &passes, &done, &total);
    snprintf(members, sizeof members, "{\"pass\":%d,\"passes\":%d,\"done\":%zu,\"total\":%zu}", pass, passes, done, total);
    splan_send(k, sp, -1, 0, MP_OK, mp_proto_event_reply(sp->req->id, "planning", members));
}

/* A batch is back (every job of it): the plan steps on. */
static void splan_advance(mp_srv *s, mp_sink *k, mp_srv_plan *sp)
{
    size_t n;
    mp_plan_step(sp->plan);
    splan_where(k, sp);
    mp_plan_task *t = mp_plan_next(sp->plan, &n);
    splan_go(s, k, sp, t, n);
}

/* A sliced mesh request r becomes a plan for k (r taken): the accepted
 * event, the rows announced, the first batch queued. */
static void splan_start(mp_srv *s, mp_sink *k, mp_proto_request *r, mp_job_format format)
{
    mp_error err = {0, ""};
    int code = MP_ENOMEM;
    char buf[256];
    size_t bytes = 0;
    for (size_t i = 0; i < r->nlayers; i++) bytes += mp_proto_layer_bytes(r->layers[i]);
    const char *why = refusal(s, k, r->nlayers, bytes, 1, &code, buf, sizeof buf);
    mp_srv_plan *sp = why ? NULL : calloc(1, sizeof *sp);
    mp_plan_layer *rows = sp ? mp_plan_part_layers(r) : NULL;
    mp_plan_options o = {r->params, r->team, 1, r->gcode, r->gcode_robot_frame, (size_t)s->cfg.max_gcode_bytes};
    if (rows && !(sp->plan = mp_plan_create(rows, r->part->nrows, &o, &err))) code = err.code, why = err.msg;
    free(rows);
    if (!why && (!sp || !sp->plan)) why = "out of memory planning the part";
    if (why) {
        mp_srv_reject(s, k, format, r->id, -1, code, why);
        if (sp) free(sp);
        mp_proto_request_free(r);
        return;
    }
    sp->req = r, sp->format = format, sp->alive = 1, sp->held = bytes;
    long dl = r->deadline_ms ? r->deadline_ms : s->cfg.max_deadline_ms;
    sp->deadline_ns = dl > 0 ? mp_now_ns() + (int64_t)dl * 1000000 : 0;
    k->held_bytes += bytes;
    if (k->ops->part) k->ops->part(k, r->part);
    if (format == MP_JOB_EVENTS) {
        char members[160];
        snprintf(members, sizeof members, "{\"queue_position\":%zu,\"layers\":%zu,\"jobs\":%zu,\"triangles\":%zu}",
                 mp_queue_length(s->queue), r->part->nrows, r->nlayers, r->part->triangles);
        splan_send(k, sp, -1, 0, MP_OK, mp_proto_event_reply(r->id, "accepted", members));
    }
    size_t n;
    mp_plan_task *t = mp_plan_next(sp->plan, &n);
    splan_go(s, k, sp, t, n);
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
        j->layer = -1, j->publish = 0, j->held_bytes = r->mesh_len;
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
    link_job(s, k, j);
    return 1;
}

size_t mp_srv_submit(mp_srv *s, mp_sink *k, mp_proto_request *r, mp_job_format format)
{
    if (r->nwarm && (r->mesh || r->multi)) {
        mp_srv_reject(s, k, format, r->id, -1, MP_EPARAM, "warm: a warm start is for one layer (a part's are the "
                      "daemon's own: plan.h)");
        return 0;
    }
    if (r->mesh) return submit_mesh(s, k, r, format);
    size_t n = r->nlayers, ahead = 0, bytes = 0;
    int code = MP_OK;
    char buf[256];
    for (size_t i = 0; i < n; i++) bytes += mp_proto_layer_bytes(r->layers[i]);
    const char *why = refusal(s, k, n, bytes, 0, &code, buf, sizeof buf);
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
                if (jobs[i]) free(jobs[i]->bases), mp_result_free(jobs[i]->warm), free(jobs[i]);
        free(jobs);
        for (size_t i = 0; i < n; i++) mp_srv_reject(s, k, format, r->id, r->multi ? (long)i : -1, code, why);
        return 0;
    }
    for (size_t i = 0; i < n; i++) {
        mp_job *j = jobs[i];
        r->layers[i] = NULL; /* the job owns its layer now */
        link_job(s, k, j);
    }
    for (size_t i = 0; i < n; i++)
        if (jobs[i]->publish && s->publish) s->publish(s->publish_user, jobs[i], NULL);
    /* The queue may already have handed jobs to workers, but their events
     * go through the mailbox, drained on this thread after we return. */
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
            mp_srv_plan *sp = j->splan;
            unlink_job(k, j);
            reject_job(s, k, j, MP_ECANCELED, "canceled by the client before it started");
            free_job(s, j);
            if (sp && sp->refs == 0) splan_advance(s, k, sp);
        } else {
            if (j->splan) j->splan->canceled = 1;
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
        if (j->splan) j->splan->alive = 0; /* (the daemon is stopping: no more batches) */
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
        if (m->sliced) { /* a mesh read and cut: its plan starts */
            if (k) unlink_job(k, j), splan_start(s, k, m->sliced, j->format), m->sliced = NULL;
            free_job(s, j);
            mp_msg_free(m);
            continue;
        }
        if (j->splan) { /* a part's task: the plan goes on when its batch is back */
            mp_srv_plan *sp = j->splan;
            if (!k) sp->alive = 0;
            else unlink_job(k, j);
            free_job(s, j);
            if (k && sp->refs == 0) splan_advance(s, k, sp);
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
