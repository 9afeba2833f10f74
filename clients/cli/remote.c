/*
 * remote.c - `medialpart partition --server` and `medialpart part`: the same
 * work computed by a medialpartd, through the C client library.
 */
#define _POSIX_C_SOURCE 200809L
#include <jansson.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "layer.h"
#include "mpclient.h"
#include "request.h"
#include "result.h"

/* One layer as the daemon answered it: result JSON text (owned), or an
 * error. */
typedef struct layer_out {
    char *result;
    char code[64];
    char message[512];
} layer_out;

typedef struct remote {
    int bar;
    layer_out *out;
    size_t n;
} remote;

/* The effective parameters as the protocol's params object (the one
 * writer: the daemon reads back what the result would say). */
static char *params_json(const mp_params *p)
{
    json_t *j = mp_proto_params_json(p);
    char *t = j ? json_dumps(j, JSON_COMPACT) : NULL;
    json_decref(j);
    return t;
}

/* A result kept as o's (its code says so when memory runs out: the layer
 * is then an error, never an answer left out). */
static void keep_result(layer_out *o, const char *result)
{
    free(o->result); /* (a job resubmitted after a hang: its layers come again) */
    if ((o->result = strdup(result))) return;
    snprintf(o->code, sizeof o->code, "out_of_memory");
    snprintf(o->message, sizeof o->message, "out of memory keeping the daemon's result");
}

static void on_event(void *user, const mpc_event *e)
{
    remote *r = user;
    size_t k = e->layer >= 0 ? (size_t)e->layer : 0;
    if (k >= r->n) return;
    if (e->kind == MPC_ROBOTS && r->bar) cli_bar_robots(e->robots);
    else if (e->kind == MPC_PROGRESS && r->bar) cli_bar(e->generation, e->generations, e->best);
    else if (e->kind == MPC_RESULT) keep_result(&r->out[k], e->result);
    else if (e->kind == MPC_ERROR) {
        snprintf(r->out[k].code, sizeof r->out[k].code, "%s", e->code ? e->code : "internal");
        snprintf(r->out[k].message, sizeof r->out[k].message, "%s", e->message ? e->message : "");
    }
}

/* Exit status for a wire code: the tables' exit column (1 for a name in
 * neither table). */
static int status_of(const char *code)
{
    int k = mp_proto_code_of(code);
    return k < 0 ? 1 : mp_proto_code_exit(k);
}

static int remote_error(const layer_out *o)
{
    fprintf(stderr, "medialpart: %s: %s\n", o->code[0] ? o->code : "internal", o->message);
    return status_of(o->code);
}

/* Connects, submits one layer, waits for its terminal event; fills
 * r->out.  Returns 0, or 1 when the daemon could not
 * be reached. */
static int run(cli *c, remote *r, const char *layer)
{
    char err[300], *params = params_json(&c->p);
    r->out = calloc(1, sizeof *r->out);
    r->n = 1;
    if (!params || !r->out) return fprintf(stderr, "medialpart: out_of_memory: \n"), 1;
    mpc_client *mc = mpc_connect(c->server, 5000, c->token, on_event, r, err, sizeof err);
    if (!mc) {
        free(params);
        fprintf(stderr, "medialpart: %s: %s\n", mp_proto_code_name(MP_ECONNECT), err);
        return 1;
    }
    static atomic_long requests;
    char id[64];
    snprintf(id, sizeof id, "medialpart-%ld-%ld", (long)getpid(), atomic_fetch_add(&requests, 1));
    int rc = mpc_submit(mc, id, layer, params, 0);
    mpc_set_silence(mc, (int)(c->server_timeout_s * 1000));
    if (rc == 0) rc = mpc_run(mc, -1);
    if (rc) fprintf(stderr, "medialpart: %s: %s\n", mp_proto_code_name(MP_ECONNECT), mpc_last_error(mc));
    if (r->bar) fputc('\n', stderr);
    if (mpc_silences(mc) > 0)
        fprintf(stderr, "medialpart: %s was silent for %g s with jobs open %ld time(s): taken for hung, its jobs sent again\n",
                c->server, c->server_timeout_s, mpc_silences(mc));
    if (mpc_resubmissions(mc) > 0)
        fprintf(stderr, "medialpart: the connection to %s dropped; reconnected and resubmitted %ld request(s)\n",
                c->server, mpc_resubmissions(mc));
    mpc_close(mc);
    free(params);
    return rc ? 1 : 0;
}

/* The daemon's result read back from JSON: the robot-count report, and
 * the SVG (the layer read here, the result asked with the MAT graph). */
static int remote_report(const cli *c, const char *layer_text, size_t len, const char *result_text)
{
    mp_proto_layer *layer = NULL;
    mp_result *res = NULL;
    mp_error err;
    json_error_t je;
    json_t *doc = json_loads(result_text, 0, &je);
    int rc = mp_proto_layer_parse(layer_text, len, &layer, &err);
    if (rc == MP_OK) rc = doc ? mp_proto_result_from_json(doc, &res, &err) : mp_error_set(&err, MP_EJSON, "%s", je.text);
    if (rc == MP_OK) cli_curve(c, res);
    if (rc == MP_OK && c->svg && cli_write_atomic(c->svg, mp_proto_layer_view(layer), res, NULL))
        rc = cli_fail(MP_EPARAM, "cannot write '%s'", c->svg);
    else if (rc == MP_OK && c->geojson)
        rc = cli_write_geojson(c->geojson, res);
    else if (rc != MP_OK)
        rc = cli_fail(rc, "%s", err.msg);
    json_decref(doc);
    mp_result_free(res);
    mp_proto_layer_free(layer);
    return rc;
}

/* The result text as the in-process CLI writes it: the MAT graph (asked
 * for the picture) only with --mat. */
static char *output_text(const cli *c, int want_mat, const char *text)
{
    if (want_mat || !c->svg) return strdup(text);
    json_error_t je;
    json_t *doc = json_loads(text, JSON_PRESERVE_ORDER, &je);
    json_object_del(json_object_get(doc, "mat"), "graph");
    json_object_set_new(json_object_get(doc, "params"), "mat", json_false());
    char *out = doc ? mp_proto_dump(doc) : NULL;
    json_decref(doc);
    return out;
}

int cli_remote_partition(cli *c)
{
    size_t len;
    int code;
    char why[512];
    char *buf = cli_slurp(c->input, &len, &code, why, sizeof why);
    if (!buf) return cli_fail(code, "%s", why);
    remote r = {!c->quiet && isatty(2), NULL, 0};
    int want_mat = c->p.want_mat;
    if (c->svg) c->p.want_mat = 1; /* the picture draws the MAT */
    int rc = run(c, &r, buf);
    char *text = !rc && r.out[0].result ? output_text(c, want_mat, r.out[0].result) : NULL;
    if (!rc && !r.out[0].result) rc = remote_error(&r.out[0]);
    else if (!rc && !text) rc = cli_fail(MP_ENOMEM, "%s", "out of memory writing the result");
    else if (!rc && c->output && strcmp(c->output, "-")) {
        if (cli_write_atomic(c->output, NULL, NULL, text)) rc = cli_fail(MP_EPARAM, "cannot write '%s'", c->output);
    } else if (!rc && !c->alpha_curve && puts(text) < 0) {
        rc = 1;
    }
    if (!rc) rc = remote_report(c, buf, len, r.out[0].result);
    free(text);
    free(buf);
    if (r.out) free(r.out[0].result);
    free(r.out);
    return rc;
}

/* --- the farm: a plan's partitions on daemons --------------------- */

/* One connection's share of a batch: every threads-th task, each a
 * partition request of its own (the task's layer, params and warm
 * sites), through the load balancer to any daemon; a dropped connection
 * is reconnected and the request resubmitted (mpclient).  The
 * connections (cli_farm's slots) last the whole plan. */
typedef struct farm {
    cli_farm *f;
    mp_plan *p;
    mp_plan_task *t;
    size_t n;
    size_t threads;           /* connections in use for the batch */
    atomic_size_t done, slot;
    atomic_int failed;
} farm;

struct cli_farm_slot {
    mpc_client *mc;
    mp_plan_task *t;          /* the task on the wire */
    char *result;
    char code[64], message[512];
};

static void farm_event(void *user, const mpc_event *e)
{
    cli_farm_slot *o = user;
    if (e->kind == MPC_RESULT && e->result) free(o->result), o->result = strdup(e->result), o->code[0] = 0;
    else if (e->kind == MPC_ERROR) {
        snprintf(o->code, sizeof o->code, "%s", e->code ? e->code : "internal");
        snprintf(o->message, sizeof o->message, "%s", e->message ? e->message : "");
    }
}

/* The task's params as the request's, with its warm start's sites. */
static char *task_params(const mp_plan_task *t)
{
    json_t *j = mp_proto_params_json(&t->params), *warm = t->warm ? json_array() : NULL;
    for (int k = 0; warm && k < t->warm->robots; k++)
        json_array_append_new(warm, json_pack("[f,f]", t->warm->sites[k].x, t->warm->sites[k].y));
    if (j && warm) json_object_set_new(j, "warm", warm);
    char *text = j ? json_dumps(j, JSON_COMPACT | JSON_REAL_PRECISION(17)) : NULL;
    json_decref(j);
    return text;
}

/* One partition on o's connection: 0, or -1 when the daemons stayed
 * unreachable (connect_failed). */
static int farm_partition(cli_farm_slot *o, const cli *c)
{
    static atomic_long requests;
    char id[64], *layer = mp_plan_layer_json(o->t->in), *params = task_params(o->t);
    snprintf(id, sizeof id, "medialpart-%ld-%ld", (long)getpid(), atomic_fetch_add(&requests, 1));
    o->code[0] = 0;
    int rc = layer && params ? mpc_submit(o->mc, id, layer, params, 0) : -2;
    if (rc == 0) rc = mpc_run(o->mc, -1);
    free(layer), free(params);
    if (rc == -2) return o->t->code = MP_ENOMEM, snprintf(o->t->msg, sizeof o->t->msg, "out of memory"), 0;
    if (rc) return fprintf(stderr, "medialpart: %s: %s: %s\n", mp_proto_code_name(MP_ECONNECT), c->server, mpc_last_error(o->mc)), -1;
    if (o->result) mp_plan_task_result(o->t, o->result), o->result = NULL;
    else {
        int k = mp_proto_code_of(o->code);
        o->t->code = k < 0 ? MP_EINTERNAL : k;
        snprintf(o->t->msg, sizeof o->t->msg, "%s", o->message);
    }
    return 0;
}

static void *farm_worker(void *arg)
{
    farm *w = arg;
    const cli *c = w->f->c;
    size_t me = atomic_fetch_add(&w->slot, 1), nt = w->threads;
    cli_farm_slot *o = &w->f->slots[me];
    char err[300];
    for (size_t i = me; !atomic_load(&w->failed) && i < w->n; i += nt) { /* (task i on connection i % nt: every one used) */
        mp_plan_task *t = &w->t[i];
        if (t->kind != MP_PLAN_PARTITION) mp_plan_task_run(t, NULL); /* (counting and numbering: here) */
        else {
            o->t = t;
            if (!o->mc && !(o->mc = mpc_connect(c->server, 5000, c->token, farm_event, o, err, sizeof err))) {
                fprintf(stderr, "medialpart: %s: %s\n", mp_proto_code_name(MP_ECONNECT), err);
                atomic_store(&w->failed, 1);
                break;
            }
            mpc_set_silence(o->mc, (int)(c->server_timeout_s * 1000));
            if (farm_partition(o, c)) atomic_store(&w->failed, 1);
        }
        if (t->kind != MP_PLAN_FOLLOW) cli_plan_tick(w->f->g, w->p, atomic_fetch_add(&w->done, 1) + 1);
    }
    return NULL;
}

int cli_farm_exec(void *user, mp_plan *p, mp_plan_task *t, size_t n)
{
    cli_farm *f = user;
    size_t nt = (size_t)(f->c->jobs > 0 ? f->c->jobs : CLI_FARM_JOBS), started = 0;
    if (nt > n) nt = n;
    if (nt > CLI_FARM_MAX) nt = CLI_FARM_MAX;
    farm w = {f, p, t, n, nt, 0, 0, 0};
    if (!f->slots && !(f->slots = calloc(CLI_FARM_MAX, sizeof *f->slots)))
        return fprintf(stderr, "medialpart: out_of_memory: \n"), 1;
    pthread_t th[CLI_FARM_MAX];
    for (; started < nt; started++)
        if (pthread_create(&th[started], NULL, farm_worker, &w)) break;
    for (size_t k = started; k < nt; k++) farm_worker(&w); /* (threads that could not start: their tasks here) */
    for (size_t k = 0; k < started; k++) pthread_join(th[k], NULL);
    return atomic_load(&w.failed);
}

void cli_farm_close(cli_farm *f)
{
    for (size_t k = 0; f->slots && k < CLI_FARM_MAX; k++) {
        cli_farm_slot *o = &f->slots[k];
        if (o->mc && mpc_silences(o->mc) > 0)
            fprintf(stderr, "medialpart: %s was silent for %g s with jobs open %ld time(s): taken for hung, its jobs sent "
                            "again\n", f->c->server, f->c->server_timeout_s, mpc_silences(o->mc));
        if (o->mc && mpc_resubmissions(o->mc) > 0)
            fprintf(stderr, "medialpart: the connection to %s dropped; reconnected and resubmitted %ld request(s)\n",
                    f->c->server, mpc_resubmissions(o->mc));
        mpc_close(o->mc);
        free(o->result);
    }
    free(f->slots);
    f->slots = NULL;
}
