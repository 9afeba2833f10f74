/*
 * remote.c - `medialpart partition --server` and `medialpart part`: the same
 * work computed by a medialpartd, through the C client library.
 */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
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

typedef cli_remote_out layer_out;

typedef struct remote {
    int bar;
    layer_out *out;
    size_t n;
    int mesh;         /* out grows with the accepted event's layers */
    int lost;         /* out could not grow: layers were lost (out of memory) */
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

/* A mesh's accepted event: room for its layers. */
static void mesh_accepted(remote *r, const char *line)
{
    json_error_t je;
    json_t *e = json_loads(line, 0, &je);
    size_t n = (size_t)json_integer_value(json_object_get(e, "layers"));
    json_decref(e);
    if (n <= r->n) return;
    layer_out *o = realloc(r->out, sizeof *o * n);
    if (o) memset(o + r->n, 0, sizeof *o * (n - r->n)), r->out = o, r->n = n;
    else r->lost = 1;
}

/* A mesh's layer event: where it is, its result or error. */
static void mesh_layer(remote *r, size_t k, const mpc_event *e)
{
    json_error_t je;
    json_t *ev = json_loads(e->line, 0, &je);
    layer_out *o = &r->out[k];
    o->z = json_number_value(json_object_get(ev, "z")), o->area = json_number_value(json_object_get(ev, "area"));
    o->regions = (size_t)json_integer_value(json_object_get(ev, "parts"));
    o->empty = json_is_true(json_object_get(ev, "empty"));
    json_decref(ev);
    if (e->result) keep_result(o, e->result);
    if (e->code) snprintf(o->code, sizeof o->code, "%s", e->code);
    if (e->message) snprintf(o->message, sizeof o->message, "%s", e->message);
    if (r->bar) fprintf(stderr, "\rlayers %zu", k + 1);
}

static void on_event(void *user, const mpc_event *e)
{
    remote *r = user;
    size_t k = e->layer >= 0 ? (size_t)e->layer : 0;
    if (r->mesh && e->kind == MPC_ACCEPTED) mesh_accepted(r, e->line);
    if (r->mesh && e->kind == MPC_ERROR && e->layer < 0) { /* refused as a whole */
        free(r->out), r->n = 0;
        r->out = calloc(1, sizeof *r->out);
        if (r->out) r->n = 1;
    }
    if (k >= r->n) return;
    if (e->kind == MPC_LAYER) { mesh_layer(r, k, e); return; }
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

/* Connects, submits one layer (part = 0) or a whole part, waits for every
 * terminal event; fills r->out.  Returns 0, or 1 when the daemon could not
 * be reached. */
static int run(cli *c, remote *r, const char *const *layers, size_t n, int part)
{
    char err[300], *params = params_json(&c->p);
    r->out = calloc(n ? n : 1, sizeof *r->out);
    r->n = n;
    if (!params || !r->out) return fprintf(stderr, "medialpart: out_of_memory: \n"), 1;
    mpc_client *mc = mpc_connect(c->server, 5000, c->token, on_event, r, err, sizeof err);
    if (!mc) {
        free(params);
        fprintf(stderr, "medialpart: unreachable: %s\n", err);
        return 1;
    }
    static atomic_long requests;
    char id[64];
    snprintf(id, sizeof id, "medialpart-%ld-%ld", (long)getpid(), atomic_fetch_add(&requests, 1));
    int rc = r->mesh ? mpc_submit_mesh(mc, id, c->mesh, c->mesh_len, c->slicing, params)
             : part  ? mpc_submit_part(mc, id, layers, n, params)
                     : mpc_submit(mc, id, layers[0], params, 0);
    mpc_set_silence(mc, (int)(c->server_timeout_s * 1000));
    if (rc == 0) rc = mpc_run(mc, -1);
    if (rc) fprintf(stderr, "medialpart: unreachable: %s\n", mpc_last_error(mc));
    if (r->bar) fputc('\n', stderr);
    if (mpc_silences(mc) > 0)
        fprintf(stderr, "medialpart: %s was silent for %g s with jobs open %ld time(s): taken for hung, its jobs sent again\n",
                c->server, c->server_timeout_s, mpc_silences(mc));
    if (mpc_resubmissions(mc) > 0)
        fprintf(stderr, "medialpart: the connection to %s dropped; reconnected and resubmitted %ld request(s)\n",
                c->server, mpc_resubmissions(mc));
    mpc_close(mc);
    free(params);
    if (!rc && r->lost) return fprintf(stderr, "medialpart: out_of_memory: no room for the part's layers\n"), 1;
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
    const char *one = buf;
    remote r = {!c->quiet && isatty(2), NULL, 0, 0, 0};
    int want_mat = c->p.want_mat;
    if (c->svg) c->p.want_mat = 1; /* the picture draws the MAT */
    int rc = run(c, &r, &one, 1, 0);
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

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* The layer files named by the arguments (folders: their *.json). */
static char **collect(cli *c, size_t *n)
{
    size_t cap = 64, m = 0;
    char **files = malloc(sizeof *files * cap);
    for (size_t k = 0; files && k < c->ninputs; k++) {
        DIR *d = opendir(c->inputs[k]);
        size_t first = m;
        if (!d) {
            files[m++] = strdup(c->inputs[k]);
        } else {
            struct dirent *e;
            while ((e = readdir(d))) {
                size_t l = strlen(e->d_name);
                if (l < 6 || strcmp(e->d_name + l - 5, ".json") || strstr(e->d_name, ".result.json")) continue;
                if (m + 1 >= cap) {
                    char **f = realloc(files, sizeof *files * (cap *= 2));
                    if (!f) break;
                    files = f;
                }
                char *path = malloc(strlen(c->inputs[k]) + l + 2);
                if (path) sprintf(path, "%s/%s", c->inputs[k], e->d_name);
                files[m++] = path;
            }
            closedir(d);
            qsort(files + first, m - first, sizeof *files, cmp_str);
        }
        if (m + 1 >= cap) {
            char **f = realloc(files, sizeof *files * (cap *= 2));
            if (!f) break;
            files = f;
        }
    }
    *n = m;
    return files;
}

int cli_remote_layers(cli *c, const char *const *layers, size_t n, cli_remote_out **out)
{
    remote r = {!c->quiet && isatty(2), NULL, 0, 0, 0};
    int rc = run(c, &r, layers, n, 1);
    *out = r.out;
    return rc;
}

int cli_remote_mesh(cli *c, cli_remote_out **out, size_t *n)
{
    remote r = {!c->quiet && isatty(2), NULL, 0, 1, 0};
    int rc = run(c, &r, NULL, 0, 1);
    *out = r.out, *n = r.n;
    return rc;
}

/* The runs of a part over a farm: what the threads share. */
typedef struct farm {
    cli *c;
    const char *const *slicing; /* per run: its slicing members (explicit z) */
    const size_t *first;        /* per run: its first layer */
    size_t runs, layers;
    cli_remote_out *out;        /* layers entries */
    atomic_size_t next;
    atomic_int failed;
    pthread_mutex_t mu;         /* (the progress line) */
    size_t done;
} farm;

/* One connection (through the load balancer, to some daemon): runs taken
 * one after the other until none is left; a dropped connection is
 * reconnected and the run resubmitted (mpclient), its layers counted once. */
static void *farm_worker(void *arg)
{
    farm *f = arg;
    cli c = *f->c;
    size_t k;
    c.quiet = 1;
    while (!atomic_load(&f->failed) && (k = atomic_fetch_add(&f->next, 1)) < f->runs) {
        remote r = {0, NULL, 0, 1, 0};
        c.slicing = f->slicing[k];
        int rc = run(&c, &r, NULL, 0, 1);
        size_t want = (k + 1 < f->runs ? f->first[k + 1] : f->layers) - f->first[k];
        if (!rc && r.n == 1 && !r.out[0].result && r.out[0].code[0] && want > 1) rc = 1; /* refused as a whole */
        if (!rc && r.n != want) rc = 1, fprintf(stderr, "medialpart: internal: run %zu came back with %zu layers, not %zu\n",
                                             k, r.n, want);
        if (rc && r.n == 1 && r.out[0].code[0])
            fprintf(stderr, "medialpart: %s: %s\n", r.out[0].code, r.out[0].message);
        for (size_t i = 0; !rc && i < r.n; i++) f->out[f->first[k] + i] = r.out[i], r.out[i].result = NULL;
        for (size_t i = 0; i < r.n; i++) free(r.out[i].result);
        free(r.out);
        if (rc) atomic_store(&f->failed, 1);
        pthread_mutex_lock(&f->mu);
        f->done += want;
        if (!f->c->quiet && isatty(2)) fprintf(stderr, "\rlayers %zu / %zu", f->done, f->layers);
        pthread_mutex_unlock(&f->mu);
    }
    return NULL;
}

int cli_remote_mesh_runs(cli *c, const char *const *slicing, const size_t *first, size_t runs, size_t layers,
                         cli_remote_out **out)
{
    farm f = {c, slicing, first, runs, layers, calloc(layers ? layers : 1, sizeof *f.out), 0, 0,
              PTHREAD_MUTEX_INITIALIZER, 0};
    if (!f.out) return fprintf(stderr, "medialpart: out_of_memory: \n"), 1;
    size_t nt = (size_t)(c->jobs > 0 ? c->jobs : CLI_FARM_JOBS), started = 0;
    if (nt > runs) nt = runs ? runs : 1;
    pthread_t th[256];
    for (; started < nt && started < 256; started++)
        if (pthread_create(&th[started], NULL, farm_worker, &f)) break;
    if (started == 0) farm_worker(&f);
    for (size_t k = 0; k < started; k++) pthread_join(th[k], NULL);
    if (!c->quiet && isatty(2)) fputc('\n', stderr);
    if (atomic_load(&f.failed)) {
        for (size_t k = 0; k < layers; k++) free(f.out[k].result);
        free(f.out);
        return 1;
    }
    *out = f.out;
    return 0;
}

int cli_part(int argc, char **argv)
{
    cli c = {0};
    mp_params_init(&c.p);
    c.axis = 2; /* z */
    c.coherent = 1;
    c.place = (mp_mesh_placement){0, 1, {0, 0, 0}, 0, 2}; /* (units 0: the file's, mm but for 3MF) */
    int rc = cli_parse(argc, argv, &c, 1);
    if (rc) return rc;
    c.place.axis = c.axis;
    size_t n = 0;
    char **files = collect(&c, &n);
    if (!files) return cli_fail(MP_ENOMEM, "%s", "out of memory");
    rc = cli_part_local(&c, files, n);
    for (size_t k = 0; k < n; k++) free(files[k]);
    free(files);
    return rc;
}
