/*
 * part.c - `medialpart part`: every layer of a whole part (a mesh sliced
 * into layers, or GeoJSON layer files) planned by the one planner
 * (plan/plan.h) - its layers run on a few threads here, or on a farm of
 * daemons (--server, remote.c); one result file per layer,
 * OUTDIR/summary.json, part.svg and a table.
 */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"
#include "codes.h"
#include "layer.h"
#include "medialpart.h"
#include "mesh.h"
#include "part.h"
#include "plan.h"
#include "result.h"
#include "svg.h"

#define MAX_LAYERS 10000 /* layers of one part: the daemon's default max_layers */

static double now_ms(void)
{
    return (double)mp_now_ns() / 1e6;
}

typedef struct threads {
    const cli *c;
    mp_plan *p;
    mp_plan_task *t;
    size_t n;
    cli_plan_progress *g;
    atomic_size_t next, done;
} threads;

static void *thread_main(void *arg)
{
    threads *w = arg;
    size_t i;
    while ((i = atomic_fetch_add(&w->next, 1)) < w->n) {
        mp_ctx ctx = {0};
        ctx.max_work = w->c->max_work;
        mp_plan_task_run(&w->t[i], &ctx);
        if (w->t[i].kind != MP_PLAN_FOLLOW) cli_plan_tick(w->g, w->p, atomic_fetch_add(&w->done, 1) + 1);
    }
    return NULL;
}

typedef struct local {
    const cli *c;
    cli_plan_progress *g;
} local;

static int run_threads(void *user, mp_plan *p, mp_plan_task *t, size_t n)
{
    local *l = user;
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    size_t nt = (size_t)(l->c->jobs > 0 ? l->c->jobs : cores > 0 ? cores : 1), started = 0;
    if (nt > n) nt = n;
    if (nt > 256) nt = 256;
    threads w = {l->c, p, t, n, l->g, 0, 0};
    pthread_t th[256];
    for (; started < nt; started++)
        if (pthread_create(&th[started], NULL, thread_main, &w)) break;
    if (started == 0) thread_main(&w);
    for (size_t k = 0; k < started; k++) pthread_join(th[k], NULL);
    return 0;
}

/* The part's members as a request carries them (members.h: written
 * from the table's fields, with --rotate* and --z), so that placing and
 * slicing read them with the daemon's readers.  NULL with *rc set. */
static json_t *members_doc(const cli *c, int *rc)
{
    json_t *s = mp_proto_members_json(&c->m);
    if (s && (c->rotate[0] || c->rotate[1] || c->rotate[2]))
        json_object_set_new(s, "rotate", json_pack("[f,f,f]", c->rotate[0], c->rotate[1], c->rotate[2]));
    if (s && c->zs) {
        json_t *z = json_array();
        for (const char *p = c->zs; z && *p;) {
            char *end;
            double v = strtod(p, &end);
            if (end == p || (*end && *end != ',')) {
                *rc = cli_fail(MP_EPARAM, "--z expects heights separated by commas, got '%s'", c->zs);
                break;
            }
            json_array_append_new(z, json_real(v));
            p = *end ? end + 1 : end;
        }
        json_object_set_new(s, "z", z);
    }
    if (!s && !*rc) *rc = cli_fail(MP_ENOMEM, "%s", "out of memory");
    if (*rc) json_decref(s), s = NULL;
    return s;
}

/* The placement the members say (the daemon's reader), into c->place. */
static int placement_of(cli *c)
{
    int rc = 0;
    mp_error err;
    json_t *doc = members_doc(c, &rc);
    if (doc && mp_proto_placement_read(doc, (int)c->m.axis, &c->place, c->units, sizeof c->units, &err) != MP_OK)
        rc = cli_fail(err.code, "%s", err.msg);
    json_decref(doc);
    return rc;
}

/* The mesh's placement for summary.json (the daemon's writer: the members
 * as applied, the box after them); a warning when its size suggests other
 * units. */
static void placed(cli *c, const mp_mesh *m, const char *file)
{
    char warn[200];
    const char *w = mp_mesh_size_warning(m, warn, sizeof warn);
    if (w) fprintf(stderr, "medialpart: warning: %s: %s\n", file, w);
    json_decref(c->placement);
    c->placement = mp_proto_placement_json(&c->place, c->units, m, w);
}

/* Appends the slices of one mesh file to jobs. */
static int add_mesh(cli *c, const char *file, const char *text, size_t len, mp_mesh **keep, cli_job **jobs, size_t *n,
                    double *ms)
{
    double t0 = now_ms();
    mp_error err;
    int rc = mp_mesh_read_soup(text, len, NULL, keep, &err);
    if (rc == MP_OK) rc = mp_mesh_place(*keep, &c->place, &err);
    if (rc == MP_OK) rc = mp_mesh_prepare(*keep, &err);
    if (rc != MP_OK) return cli_fail(rc, "%s", err.msg);
    placed(c, *keep, file);
    double lo, hi;
    mp_mesh_range(*keep, (int)c->m.axis, &lo, &hi);
    size_t nz = 0;
    json_t *doc = members_doc(c, &rc);
    double *z = doc ? mp_proto_part_heights(doc, lo, hi, MAX_LAYERS, &nz, &err) : NULL;
    if (z && nz == 0) { /* (as the daemon says it) */
        free(z), z = NULL;
        mp_proto_no_layer(doc, lo, hi, (int)c->m.axis, &err);
    }
    json_decref(doc);
    if (!z && !rc) rc = doc ? cli_fail(err.code, "%s", err.msg) : cli_fail(MP_ENOMEM, "%s", "out of memory");
    cli_job *all = z ? realloc(*jobs, sizeof *all * (*n + nz + 1)) : NULL;
    if (!all) {
        free(z);
        return rc ? rc : cli_fail(MP_ENOMEM, "%s", "out of memory");
    }
    *jobs = all;
    const char *base = strrchr(file, '/') ? strrchr(file, '/') + 1 : file;
    for (size_t k = 0; k < nz; k++) {
        cli_job *j = &all[(*n)++];
        memset(j, 0, sizeof *j);
        snprintf(j->name, sizeof j->name, "%.40s_%04zu", base, k);
        j->z = z[k], j->has_z = 1;
        j->code = mp_mesh_slice(*keep, (int)c->m.axis, z[k], NULL, &j->slice, &err);
        if (j->code != MP_OK) snprintf(j->msg, sizeof j->msg, "%s", err.msg);
        j->layer = &j->slice.layer, j->area = j->slice.area, j->regions = j->slice.layer.npolys, j->holes = j->slice.holes;
    }
    free(z);
    *ms += now_ms() - t0;
    return 0;
}

static int add_layer(const char *file, char *text, size_t len, cli_job **jobs, size_t *n)
{
    cli_job *all = realloc(*jobs, sizeof *all * (*n + 1));
    if (!all) return cli_fail(MP_ENOMEM, "%s", "out of memory");
    *jobs = all;
    cli_job *j = &all[(*n)++];
    memset(j, 0, sizeof *j);
    cli_layer_name(file, j->name, sizeof j->name);
    j->file = file;
    mp_error err;
    j->code = mp_proto_layer_parse(text, len, &j->pl, &err);
    if (j->code != MP_OK) return cli_fail(j->code, "%s", err.msg);
    j->layer = mp_proto_layer_view(j->pl);
    j->z = j->layer->z, j->has_z = j->layer->has_z, j->regions = j->layer->npolys;
    for (size_t p = 0; p < j->layer->npolys; p++) j->holes += j->layer->polys[p].nrings - 1;
    return 0;
}

/* The plan's rows from the jobs (their sections borrowed). */
static mp_plan_layer *plan_layers(const cli_job *jobs, size_t n)
{
    mp_plan_layer *l = calloc(n ? n : 1, sizeof *l);
    for (size_t k = 0; l && k < n; k++) {
        const cli_job *j = &jobs[k];
        l[k] = (mp_plan_layer){j->code == MP_OK ? j->layer : NULL, j->z, j->area, j->has_z, j->regions, j->holes,
                               j->code, "", j->code == MP_OK && (!j->layer || !j->layer->npolys), j->slice.gaps_closed,
                               j->slice.open_dropped, j->slice.united, j->slice.area_before};
        snprintf(l[k].msg, sizeof l[k].msg, "%s", j->msg);
    }
    return l;
}

/* The folder of the results: -o, else NAME.parts beside nothing (the
 * current folder) for the first input. */
static void out_dir(const cli *c, char *dir, size_t n)
{
    if (c->output) {
        snprintf(dir, n, "%s", c->output);
        return;
    }
    const char *in = c->ninputs ? c->inputs[0] : "layers";
    size_t len = strlen(in);
    while (len > 1 && in[len - 1] == '/') len--;
    const char *base = in;
    for (size_t i = 0; i < len; i++)
        if (in[i] == '/') base = in + i + 1;
    size_t bl = (size_t)(in + len - base);
    const char *dot = memchr(base, '.', bl);
    if (dot && dot != base) bl = (size_t)(dot - base);
    snprintf(dir, n, "%.*s.parts", (int)bl, base);
}

/* Results of the same sources left in dir by an earlier run: removed
 * (the folder holds this run's files only). */
static void remove_stale(const char *dir, const cli_job *jobs, size_t n)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    while (d && (e = readdir(d))) {
        size_t l = strlen(e->d_name);
        if (l < 13 || strcmp(e->d_name + l - 12, ".result.json")) continue;
        int ours = 0, same_source = 0;
        for (size_t k = 0; k < n && !ours; k++) {
            size_t nl = strlen(jobs[k].name);
            ours = l == nl + 12 && !strncmp(e->d_name, jobs[k].name, nl);
            const char *u = strrchr(jobs[k].name, '_');
            if (!jobs[k].file && u && !strncmp(e->d_name, jobs[k].name, (size_t)(u - jobs[k].name) + 1)) same_source = 1;
        }
        if (ours || !same_source) continue;
        char path[1300];
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        unlink(path);
    }
    if (d) closedir(d);
}

/* The table's row of layer k (and its result file). */
static int table_row(const mp_plan *p, const cli_job *j, size_t k, const char *dir, json_t *row)
{
    char path[1100], z[32] = "";
    const char *msg;
    int code = mp_plan_outcome(p, k, &msg), bad = 0;
    const mp_result *r = mp_plan_result(p, k);
    if (j->has_z) snprintf(z, sizeof z, "%g", j->z);
    snprintf(path, sizeof path, "%s/%s.result.json", dir, j->name);
    if (code != MP_OK) {
        printf("| %s | %s | %zu | | | | | | %s: %s |\n", j->name, z, j->regions, mp_proto_code_name(code), msg);
        return 1;
    }
    if (!r) {
        printf("| %s | %s | 0 | 0 | | | | | empty: the plane misses the part |\n", j->name, z);
        return 0;
    }
    if (cli_write_atomic(path, NULL, NULL, mp_plan_result_text(p, k))) bad = 1;
    char carried[16] = "";
    if (r->carried >= 0) snprintf(carried, sizeof carried, "%.3f", r->carried);
    printf("| %s | %s | %zu | %d | %.4f | %.3f | %.1f | %s | %s |\n", j->name, z, j->regions, r->robots,
           r->imbalance.max_over_min, r->imbalance.efficiency, r->time_s, carried, path);
    json_object_set_new(row, "file", json_string(path));
    return bad;
}

/* Result files, the table, summary.json (the plan's, with the source,
 * placement and timings); the plan line on stderr and after the table. */
static int write_out(const cli *c, const mp_plan *p, const char *dir, const char *source, cli_job *jobs, size_t n,
                     double read_ms, double run_ms)
{
    mkdir(dir, 0777);
    remove_stale(dir, jobs, n);
    json_t *sum = mp_plan_summary(p), *rows = json_object_get(sum, "layers");
    int bad = sum ? 0 : 1;
    printf("| layer | z | regions | robots | max/min | efficiency | time s | carried | result |\n"
           "|---|---|---|---|---|---|---|---|---|\n");
    for (size_t k = 0; k < n; k++) bad |= table_row(p, &jobs[k], k, dir, json_array_get(rows, k));
    if (sum) {
        json_object_set_new(sum, "source", json_string(source));
        json_object_set_new(sum, "timing_ms", json_pack("{s:f,s:f}", "read_and_slice", read_ms, "partition", run_ms));
        if (c->placement) json_object_set(sum, "placement", c->placement);
    }
    size_t repaired = (size_t)json_integer_value(json_object_get(sum, "repaired_layers"));
    if (repaired)
        fprintf(stderr, "medialpart: warning: %zu layers repaired as slicers repair them (gaps closed, crossings united): "
                        "'repaired' in summary.json says how\n", repaired);
    char line[512], path[1100];
    mp_plan_line(p, line, sizeof line);
    fprintf(stderr, "%s\n", line);
    printf("\n%s\n", line);
    char *text = sum ? mp_proto_dump(sum) : NULL;
    snprintf(path, sizeof path, "%s/summary.json", dir);
    if (!text || cli_write_atomic(path, NULL, NULL, text)) bad = 1;
    free(text);
    json_decref(sum);
    return bad;
}


/* 1 when path's name ends as a mesh's does (.stl, .obj, .off, .3mf, any case). */
static int mesh_named(const char *path)
{
    static const char *const ext[] = {".stl", ".obj", ".off", ".3mf"};
    size_t n = strlen(path);
    for (size_t k = 0; k < 4; k++)
        if (n > 4 && !strcasecmp(path + n - 4, ext[k])) return 1;
    return 0;
}

static int plan_and_write(cli *c, const char *source, cli_job *jobs, size_t n, double read_ms)
{
    mp_error err;
    mp_plan_layer *rows = plan_layers(jobs, n);
    int given = mp_proto_members_given(&c->m, "team"), team = !given ? 0 : c->m.team > 0 ? (int)c->m.team : -1; /* (0: none) */
    mp_plan_options o = {c->p, team, c->coherent, c->gcode != NULL, c->gcode_robot_frame, 0};
    mp_plan *p = rows ? mp_plan_create(rows, n, &o, &err) : NULL;
    free(rows);
    if (!p) return cli_fail(rows ? err.code : MP_ENOMEM, "%s", rows ? err.msg : "out of memory");
    cli_plan_progress *g = cli_plan_progress_new(c);
    double t0 = now_ms();
    local l = {c, g};
    cli_farm f = {c, g, NULL};
    int rc = c->server ? mp_plan_run(p, cli_farm_exec, &f) : mp_plan_run(p, run_threads, &l);
    cli_plan_progress_free(g);
    cli_farm_close(&f);
    const char *why;
    int status = rc ? MP_OK : mp_plan_status(p, &why);
    if (status != MP_OK) rc = cli_fail(status, "%s", why);
    char dir[1024], svg[1100];
    out_dir(c, dir, sizeof dir);
    if (!rc) {
        cli_part_choose_pictures(jobs, n);
        rc = write_out(c, p, dir, source, jobs, n, read_ms, now_ms() - t0);
        snprintf(svg, sizeof svg, "%s/part.svg", dir);
        if (cli_part_svg(c->svg ? c->svg : svg, p, jobs, n)) rc = cli_fail(MP_EFILE, "cannot write '%s'", c->svg ? c->svg : svg);
        if (c->geojson && cli_part_geojson(c->geojson, p, jobs, n)) rc = cli_fail(MP_EFILE, "cannot write '%s'", c->geojson);
        if (!rc && c->gcode) rc = cli_gcode_part(c, p);
        if (!rc && c->csv && cli_part_csv(c->csv, p, jobs, n)) rc = cli_fail(MP_EFILE, "cannot write '%s'", c->csv);
        if (!rc && c->solids) rc = cli_part_3mf(c->solids, p);
    }
    mp_plan_free(p);
    return rc;
}

static int part_local(cli *c, char **files, size_t n)
{
    cli_job *jobs = NULL;
    size_t nj = 0;
    mp_mesh **meshes = calloc(n ? n : 1, sizeof *meshes);
    char **texts = calloc(n ? n : 1, sizeof *texts);
    int rc = meshes && texts ? 0 : cli_fail(MP_ENOMEM, "%s", "out of memory");
    double read_ms = 0;
    if (rc == 0 && n == 0) rc = cli_fail(MP_EPARAM, "%s", "no layer files found");
    for (size_t k = 0; k < n && rc == 0; k++) {
        size_t len;
        int code;
        char why[512];
        if (!(texts[k] = cli_slurp(files[k], &len, &code, why, sizeof why))) {
            rc = cli_fail(code, "%s", why);
            break;
        }
        if (!mp_mesh_sniff(texts[k], len) && mesh_named(files[k]))
            rc = cli_fail(MP_EMESH, "%s: not STL, OBJ, OFF or 3MF, whatever its name says", files[k]);
        else if (!mp_mesh_sniff(texts[k], len)) rc = add_layer(files[k], texts[k], len, &jobs, &nj);
        else rc = add_mesh(c, files[k], texts[k], len, &meshes[k], &jobs, &nj, &read_ms);
    }
    if (rc == 0) rc = plan_and_write(c, n == 1 ? files[0] : "layers", jobs, nj, read_ms);
    for (size_t k = 0; k < nj; k++) {
        mp_slice_clear(&jobs[k].slice);
        mp_proto_layer_free(jobs[k].pl);
    }
    for (size_t k = 0; k < n; k++) {
        mp_mesh_free(meshes ? meshes[k] : NULL);
        free(texts ? texts[k] : NULL);
    }
    free(jobs), free(meshes), free(texts);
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

int cli_part(int argc, char **argv)
{
    cli c = {0};
    mp_params_init(&c.p);
    mp_proto_members_init(&c.m); /* (the table's defaults: axis z, scale 1, ...) */
    c.coherent = 1;
    int rc = cli_parse(argc, argv, &c, 1);
    if (!rc) rc = cli_gcode_check(&c, 1);
    if (!rc) rc = placement_of(&c);
    if (rc) return rc;
    size_t n = 0;
    char **files = collect(&c, &n);
    if (!files) return cli_fail(MP_ENOMEM, "%s", "out of memory");
    rc = part_local(&c, files, n);
    for (size_t k = 0; k < n; k++) free(files[k]);
    free(files);
    json_decref(c.placement);
    return rc;
}
