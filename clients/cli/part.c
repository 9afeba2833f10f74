/*
 * part.c - `medialpart part` in-process: every layer of a whole part (a
 * mesh sliced into layers, or GeoJSON layer files) partitioned on a few
 * threads; one result file per layer, OUTDIR/summary.json and a table.
 */
#define _POSIX_C_SOURCE 200809L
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
#include "incident.h"
#include "layer.h"
#include "medialpart.h"
#include "mesh.h"
#include "part.h"
#include "result.h"
#include "svg.h"
#include "team.h"

#define MAX_LAYERS 10000 /* layers of one part: the daemon's default max_layers */

static double now_ms(void)
{
    return (double)mp_now_ns() / 1e6;
}

/* One layer to partition: a slice of a mesh, or a GeoJSON file. */
typedef struct job {
    char name[64];
    const char *file;     /* GeoJSON source, or NULL for a slice */
    const char *src;      /* its text */
    mp_slice slice;
    mp_proto_layer *pl;
    const mp_layer_in *layer;
    double z, area;
    int has_z;
    size_t regions;
    int code;             /* outcome */
    char msg[512];
    char *text;           /* result JSON */
    int robots;
    double max_over_min;
    int picture;          /* drawn in part.svg */
    int remote;           /* computed by the daemon (--server): text is its answer */
    mp_result *r;         /* owned */
    size_t holes;
    int plan;             /* robots the team plan gives it (0: the geometry's N) */
    int wanted;           /* robots its first partition had (the geometry's N, reach included) */
} job;

/* The team plan of a part (team.h), for summary.json and part.svg. */
typedef struct plan {
    int team, recommended, most; /* the team used, the rule's, the curve's length */
    const char *source;   /* "recommended", "--team" or "bases" */
    double *curve;        /* modelled makespan, s, for 1 .. most robots */
    size_t smoothed;      /* blips smoothed */
} plan;

/* With --coherent, layers are partitioned in runs of this many
 * consecutive layers, each layer of a run warm-started from the one below;
 * the runs go in parallel.  Fixed, so the output does not depend on
 * --jobs. */
#define COHERENT_RUN 16

typedef struct work {
    cli *c;
    job *jobs;
    size_t n, run;       /* layers; layers per task */
    int phase;           /* 0 partition, 1 write the result JSON */
    int team;            /* the plan's team (caps robots added for reach), 0 = none */
    atomic_size_t next, done;
} work;

/* Partitions layer j, warm-started from warm (or not): for its planned
 * robots when it has a plan (robots added for reach up to the team). */
static void partition_one(const cli *c, job *j, const mp_result *warm, int team)
{
    mp_ctx ctx = {0};
    ctx.max_work = c->max_work;
    ctx.warm = warm;
    mp_error err;
    mp_params p = c->p;
    if (j->plan > 0) p.robots = j->plan, p.max_robots = team;
    j->code = mp_partition(j->layer, &p, &ctx, &j->r, &err);
    mp_proto_incident(j->layer, &p, &err);
    if (j->code == MP_OK) j->robots = j->r->robots, j->max_over_min = j->r->imbalance.max_over_min;
    else snprintf(j->msg, sizeof j->msg, "%s", err.msg);
}

static void write_one(job *j)
{
    if (!j->r || j->text) return;
    json_t *doc = mp_proto_result_json(j->r, MP_PROTO_NO_TIMING);
    j->text = doc ? mp_proto_dump(doc) : NULL;
    json_decref(doc);
    if (!j->text) j->code = MP_ENOMEM, snprintf(j->msg, sizeof j->msg, "out of memory writing the result");
}

static int has_result(const job *j)
{
    return j->code == MP_OK && j->r && j->r->robots > 0;
}

static void *worker(void *arg)
{
    work *w = arg;
    size_t t, tasks = (w->n + w->run - 1) / w->run;
    while ((t = atomic_fetch_add(&w->next, 1)) < tasks) {
        for (size_t k = t * w->run; k < w->n && k < (t + 1) * w->run; k++) {
            job *j = &w->jobs[k];
            if (w->phase == 1) {
                write_one(j);
                continue;
            }
            if (j->code == MP_OK && j->layer && j->layer->npolys && !j->remote && !j->r) {
                const job *below = k > t * w->run ? &w->jobs[k - 1] : NULL;
                partition_one(w->c, j, below && has_result(below) ? below->r : NULL, w->team);
            }
            size_t d = atomic_fetch_add(&w->done, 1) + 1;
            if (!w->c->quiet && isatty(2)) fprintf(stderr, "\rlayers %zu / %zu", d, w->n);
        }
    }
    return NULL;
}

/* The corners of ring r (points where it turns by more than eps, an area
 * against the box) into out; returns how many, and in *lo the lowest-
 * then-leftmost one's index, where a comparison starts: the same outline
 * whatever points along its edges the mesh had there. */
static size_t corners(const mp_ring_in *r, double eps, mp_pt *out, size_t *lo)
{
    size_t m = 0, n = r->n;
    if (n > 1 && r->pts[0].x == r->pts[n - 1].x && r->pts[0].y == r->pts[n - 1].y) n--; /* (a closing point) */
    for (size_t i = 0; i < n; i++) {
        mp_pt a = r->pts[(i + n - 1) % n], b = r->pts[i], c = r->pts[(i + 1) % n];
        double cross = (b.x - a.x) * (c.y - b.y) - (b.y - a.y) * (c.x - b.x);
        if (fabs(cross) > eps) out[m++] = b;
    }
    *lo = 0;
    for (size_t i = 1; i < m; i++)
        if (out[i].y < out[*lo].y || (out[i].y == out[*lo].y && out[i].x < out[*lo].x)) *lo = i;
    return m;
}

/* 1 when a and b are the same section: rings of the same corners, within
 * 1e-9 of the box's diagonal (a mesh cut at two heights through the same
 * prism gives the same outline, with other points along its edges). */
static int same_section(const mp_layer_in *a, const mp_layer_in *b)
{
    if (!a || !b || a->npolys != b->npolys || !a->npolys) return 0;
    double x0 = HUGE_VAL, y0 = HUGE_VAL, x1 = -HUGE_VAL, y1 = -HUGE_VAL;
    size_t most = 0;
    for (size_t p = 0; p < a->npolys; p++) {
        if (a->polys[p].nrings != b->polys[p].nrings) return 0;
        for (size_t r = 0; r < a->polys[p].nrings; r++) {
            const mp_ring_in *ra = &a->polys[p].rings[r], *rb = &b->polys[p].rings[r];
            most = ra->n > most ? ra->n : most;
            most = rb->n > most ? rb->n : most;
            for (size_t i = 0; i < ra->n; i++)
                x0 = fmin(x0, ra->pts[i].x), y0 = fmin(y0, ra->pts[i].y), x1 = fmax(x1, ra->pts[i].x), y1 = fmax(y1, ra->pts[i].y);
        }
    }
    double d = hypot(x1 - x0, y1 - y0), tol = 1e-9 * d;
    mp_pt *ca = malloc(sizeof *ca * most), *cb = malloc(sizeof *cb * most);
    int same = ca && cb;
    for (size_t p = 0; same && p < a->npolys; p++)
        for (size_t r = 0; same && r < a->polys[p].nrings; r++) {
            size_t la, lb, na = corners(&a->polys[p].rings[r], tol * d, ca, &la), nb = corners(&b->polys[p].rings[r], tol * d, cb, &lb);
            same = na == nb;
            for (size_t i = 0; same && i < na; i++) {
                mp_pt u = ca[(la + i) % na], v = cb[(lb + i) % nb];
                same = fabs(u.x - v.x) <= tol && fabs(u.y - v.y) <= tol;
            }
        }
    free(ca), free(cb);
    return same;
}

/* Robots keep their cells across the runs' boundaries: a run whose first
 * layer is the same section as the layer below (the last of the run
 * before) is partitioned again, in order, warm-started from that layer,
 * as far as its layers have results.  After the runs went in parallel,
 * one run at a time, so the output does not depend on --jobs. */
static void chain_runs(work *w)
{
    for (size_t k = w->run; w->run > 1 && k < w->n; k += w->run) {
        const job *below = &w->jobs[k - 1];
        if (w->jobs[k].remote || !has_result(&w->jobs[k]) || !has_result(below) ||
            !same_section(w->jobs[k].layer, below->layer))
            continue;
        for (size_t q = k; q < w->n && q < k + w->run && has_result(&w->jobs[q]); q++) {
            job *j = &w->jobs[q];
            mp_result_free(j->r);
            j->r = NULL, j->code = MP_OK;
            partition_one(w->c, j, has_result(&w->jobs[q - 1]) ? w->jobs[q - 1].r : NULL, w->team);
        }
    }
}

/* Runs phase of w on nt threads (phase 0: then the runs chained). */
static void run_phase(work *w, size_t nt, int phase)
{
    pthread_t th[256];
    size_t started = 0;
    w->phase = phase;
    atomic_store(&w->next, 0);
    for (; started < nt; started++)
        if (pthread_create(&th[started], NULL, worker, w)) break;
    if (started == 0) worker(w);
    for (size_t k = 0; k < started; k++) pthread_join(th[k], NULL);
    if (phase == 0) chain_runs(w);
}

/* A daemon's result renumbered as j->r now is (sites moved from before):
 * its sites and cells permuted, "carried" added. */
static void renumber_text(job *j, const mp_site *before)
{
    json_error_t je;
    json_t *doc = json_loads(j->text, JSON_PRESERVE_ORDER, &je), *sites = json_object_get(doc, "sites"),
           *cells = json_object_get(doc, "cells"), *ns = json_array(), *nc = json_array();
    size_t n = (size_t)j->r->robots;
    for (size_t k = 0; k < n && ns && nc; k++) {
        size_t o = 0;
        while (o + 1 < n && (before[o].x != j->r->sites[k].x || before[o].y != j->r->sites[k].y)) o++;
        json_t *cell = json_deep_copy(json_array_get(cells, o));
        json_object_set_new(cell, "robot", json_integer((json_int_t)j->r->cells[k].robot));
        json_array_append(ns, json_array_get(sites, o));
        json_array_append_new(nc, cell);
    }
    json_object_set(doc, "sites", ns);
    json_object_set(doc, "cells", nc);
    json_object_set_new(doc, "carried", json_real(j->r->carried));
    json_object_set_new(doc, "carried_max", json_real(j->r->carried_max));
    char *text = doc ? mp_proto_dump(doc) : NULL;
    if (text) free(j->text), j->text = text;
    json_decref(ns), json_decref(nc), json_decref(doc);
}

/* --coherent: robot ids follow the layer below, in layer order, among
 * the team's ids (0 .. team - 1; team 0: each layer's own count). */
static void follow_all(job *jobs, size_t n, int team)
{
    for (size_t k = 1; k < n; k++) {
        mp_error err;
        if (!has_result(&jobs[k - 1]) || !has_result(&jobs[k])) continue;
        mp_site *before = jobs[k].remote ? malloc(sizeof *before * (size_t)jobs[k].r->robots) : NULL;
        if (before) memcpy(before, jobs[k].r->sites, sizeof *before * (size_t)jobs[k].r->robots);
        int t = team > jobs[k].r->robots ? team : jobs[k].r->robots;
        if (mp_result_follow_team(jobs[k - 1].r, jobs[k].r, t, &err) != MP_OK) {
            jobs[k].code = err.code;
            snprintf(jobs[k].msg, sizeof jobs[k].msg, "%s", err.msg);
        } else if (before) {
            renumber_text(&jobs[k], before);
        }
        free(before);
    }
}

/* The team plan from the layers as first partitioned (team.h); with
 * bases, the team is the bases.  Sets every job's plan.  0, or -1 when
 * memory runs out. */
static int make_plan(const cli *c, job *jobs, size_t n, plan *pl)
{
    mp_proto_team_layer *tl = calloc(n ? n : 1, sizeof *tl);
    int *active = malloc(sizeof *active * (n ? n : 1)), most = 1;
    if (!tl || !active) {
        free(tl), free(active);
        return -1;
    }
    for (size_t k = 0; k < n; k++) {
        const mp_result *r = has_result(&jobs[k]) ? jobs[k].r : NULL;
        tl[k].regions = jobs[k].regions, tl[k].holes = jobs[k].holes;
        if (!r) continue;
        tl[k].robots = jobs[k].wanted = r->robots;
        for (int q = 0; q < r->robots; q++) tl[k].work_s += r->cells[q].time_s;
        tl[k].eff = r->time_s > 0 ? tl[k].work_s / (r->robots * r->time_s) : 1;
        if (r->robots > most) most = r->robots;
    }
    pl->curve = malloc(sizeof *pl->curve * (size_t)(2 * most));
    if (!pl->curve) {
        free(tl), free(active);
        return -1;
    }
    if (mp_proto_team_curve(tl, n, c->p.robot.wait, most, pl->curve)) {
        free(tl), free(active);
        return -1;
    }
    pl->recommended = mp_proto_team_recommend(pl->curve, most);
    pl->most = 2 * pl->recommended > most ? 2 * pl->recommended : most; /* (shown to 2N at least) */
    if (pl->most > MP_MAX_ROBOTS) pl->most = MP_MAX_ROBOTS;
    for (int m = most; m < pl->most; m++) pl->curve[m] = pl->curve[most - 1]; /* (flat past the largest N) */
    pl->team = c->p.nbases ? (int)c->p.nbases : c->team > 0 ? c->team : c->team < 0 ? most : pl->recommended;
    pl->source = c->p.nbases ? "bases" : c->team > 0 ? "--team" : c->team < 0 ? "none (--team 0)" : "recommended";
    pl->smoothed = mp_proto_team_active(tl, n, pl->team, active);
    for (size_t k = 0; k < n; k++) jobs[k].plan = c->p.nbases || jobs[k].remote || c->team < 0 ? 0 : active[k];
    free(tl), free(active);
    return 0;
}

/* The layers whose plan differs from their first partition, back to
 * before it (the others keep it: their selection stays in the result). */
static void unplan(job *jobs, size_t n)
{
    for (size_t k = 0; k < n; k++)
        if (jobs[k].plan > 0 && has_result(&jobs[k]) && jobs[k].plan == jobs[k].r->robots) jobs[k].plan = 0;
        else if (jobs[k].plan > 0 && has_result(&jobs[k])) {
            mp_result_free(jobs[k].r);
            jobs[k].r = NULL;
            jobs[k].robots = 0;
        }
}

/* The code of a wire name (MP_EINTERNAL when unknown). */
static int code_of(const char *name)
{
    int k = mp_proto_code_of(name);
    return k < 0 ? MP_EINTERNAL : k;
}

/* A layer the daemon computed: its result (kept as text, read back for
 * the ids and the table), error, or nothing (empty). */
static void take_remote(job *j, cli_remote_out *o)
{
    j->remote = 1;
    if (o->result) {
        json_error_t je;
        json_t *doc = json_loads(o->result, 0, &je);
        mp_error err;
        j->code = doc ? mp_proto_result_from_json(doc, &j->r, &err) : MP_EJSON;
        json_decref(doc);
        if (j->code == MP_OK) j->robots = j->r->robots, j->max_over_min = j->r->imbalance.max_over_min;
        else snprintf(j->msg, sizeof j->msg, "the daemon's result cannot be read");
        j->text = o->result;
        o->result = NULL;
    } else if (o->code[0]) {
        j->code = code_of(o->code);
        snprintf(j->msg, sizeof j->msg, "%s", o->message);
    }
}

/* The slicing members of a mesh request, from the options. */
static char *slicing_json(const cli *c, int *rc)
{
    json_t *s = json_pack("{s:s}", "axis", c->axis == 0 ? "x" : c->axis == 1 ? "y" : "z");
    if (s && c->layer_height > 0) json_object_set_new(s, "layer_height", json_real(c->layer_height));
    if (s && c->has_first_z) json_object_set_new(s, "first_z", json_real(c->first_z));
    if (s && c->units) json_object_set_new(s, "units", json_string(c->units));
    if (s && c->place.scale != 1) json_object_set_new(s, "scale", json_real(c->place.scale));
    if (s && (c->place.rotate[0] || c->place.rotate[1] || c->place.rotate[2]))
        json_object_set_new(s, "rotate", json_pack("[f,f,f]", c->place.rotate[0], c->place.rotate[1], c->place.rotate[2]));
    if (s && c->place.center) json_object_set_new(s, "center", json_true());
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
    char *text = s && !*rc ? mp_proto_dump(s) : NULL;
    json_decref(s);
    return text;
}

/* Appends the layers of a mesh cut and partitioned by the daemon. */
/* The heights of a mesh as the daemon will cut it (placed as asked), in
 * runs of COHERENT_RUN layers: each run's slicing members (explicit z) and
 * first layer.  0, or the exit status. */
static void placed(cli *c, const mp_mesh *m, const char *file);

static int farm_runs(cli *c, const char *file, const char *text, size_t len, const char *slicing, char ***runs,
                     size_t **first, size_t *nruns, size_t *nz)
{
    mp_error err;
    mp_mesh *m = NULL;
    int rc = mp_mesh_read_soup(text, len, NULL, &m, &err);
    if (rc == MP_OK) rc = mp_mesh_place(m, &c->place, &err);
    if (rc != MP_OK) {
        mp_mesh_free(m);
        return cli_fail(rc, "%s", err.msg);
    }
    placed(c, m, file);
    double lo, hi;
    mp_mesh_range(m, c->axis, &lo, &hi);
    mp_mesh_free(m);
    json_error_t je;
    json_t *doc = json_loads(slicing, 0, &je);
    double *z = doc ? mp_proto_part_heights(doc, lo, hi, MAX_LAYERS, nz, &err) : NULL;
    if (z && *nz == 0) {
        free(z), z = NULL;
        mp_error_set(&err, MP_EMESH, "no layer: the heights miss the mesh (%g .. %g mm along %c)", lo, hi, 'x' + c->axis);
    }
    if (!z) {
        json_decref(doc);
        return doc ? cli_fail(err.code, "%s", err.msg) : cli_fail(MP_ENOMEM, "%s", "out of memory");
    }
    json_object_del(doc, "layer_height"), json_object_del(doc, "first_z");
    *nruns = (*nz + COHERENT_RUN - 1) / COHERENT_RUN;
    *runs = calloc(*nruns ? *nruns : 1, sizeof **runs);
    *first = calloc(*nruns ? *nruns : 1, sizeof **first);
    for (size_t r = 0; *runs && *first && r < *nruns; r++) {
        json_t *zs = json_array();
        for (size_t k = r * COHERENT_RUN; zs && k < *nz && k < (r + 1) * COHERENT_RUN; k++)
            json_array_append_new(zs, json_real(z[k]));
        json_object_set_new(doc, "z", zs);
        (*first)[r] = r * COHERENT_RUN;
        if (!((*runs)[r] = mp_proto_dump(doc))) break;
    }
    int bad = !*runs || !*first || (*nruns && !(*runs)[*nruns - 1]);
    free(z);
    json_decref(doc);
    return bad ? cli_fail(MP_ENOMEM, "%s", "out of memory") : 0;
}

static int add_remote_mesh(cli *c, const char *file, const char *text, size_t len, job **jobs, size_t *n)
{
    int rc = 0;
    char *slicing = slicing_json(c, &rc), **runs = NULL;
    size_t *first = NULL, nruns = 0, nz = 0;
    if (rc) return rc;
    c->mesh = text, c->mesh_len = len, c->slicing = slicing;
    cli_remote_out *out = NULL;
    size_t m = 0;
    rc = farm_runs(c, file, text, len, slicing, &runs, &first, &nruns, &nz);
    if (!rc && nz == 0) rc = cli_fail(MP_EPARAM, "%s", "no layer height falls within the mesh");
    if (!rc) rc = cli_remote_mesh_runs(c, (const char *const *)runs, first, nruns, nz, &out), m = rc ? 0 : nz;
    for (size_t r = 0; runs && r < nruns; r++) free(runs[r]);
    free(runs), free(first);
    free(slicing);
    c->slicing = NULL;
    if (!rc && m == 1 && !out[0].result && out[0].code[0] && !out[0].empty && out[0].regions == 0 && out[0].area == 0) {
        rc = cli_fail(code_of(out[0].code), "%s", out[0].message); /* refused as a whole */
        m = 0;
    }
    job *all = !rc ? realloc(*jobs, sizeof *all * (*n + m + 1)) : NULL;
    if (!rc && !all) rc = cli_fail(MP_ENOMEM, "%s", "out of memory");
    const char *base = strrchr(file, '/') ? strrchr(file, '/') + 1 : file;
    for (size_t k = 0; all && k < m; k++) {
        job *j = &all[(*n)++];
        memset(j, 0, sizeof *j);
        snprintf(j->name, sizeof j->name, "%.40s_%04zu", base, k);
        j->z = out[k].z, j->has_z = 1, j->area = out[k].area, j->regions = out[k].regions;
        take_remote(j, &out[k]);
    }
    if (all) *jobs = all;
    for (size_t k = 0; out && k < m; k++) free(out[k].result);
    free(out);
    return rc;
}

/* --server: the GeoJSON layers among jobs, computed by the daemon. */
static int remote_layers(cli *c, job *jobs, size_t n)
{
    size_t m = 0, *at = malloc(sizeof *at * (n ? n : 1));
    const char **sent = malloc(sizeof *sent * (n ? n : 1));
    int rc = at && sent ? 0 : cli_fail(MP_ENOMEM, "%s", "out of memory");
    for (size_t k = 0; !rc && k < n; k++)
        if (jobs[k].file && !jobs[k].remote) at[m] = k, sent[m++] = jobs[k].src;
    cli_remote_out *out = NULL;
    if (!rc && m) rc = cli_remote_layers(c, sent, m, &out);
    for (size_t q = 0; !rc && q < m; q++) take_remote(&jobs[at[q]], &out[q]);
    for (size_t q = 0; out && q < m; q++) free(out[q].result);
    free(out), free(at), free(sent);
    return rc;
}

/* The mesh's box after its placement, for summary.json; a warning when
 * its size suggests other units. */
static void placed(cli *c, const mp_mesh *m, const char *file)
{
    for (int a = 0; a < 3; a++) mp_mesh_range(m, a, &c->box[a], &c->box[3 + a]);
    c->placed = 1;
    c->file_mm = mp_mesh_file_units(m);
    if (mp_mesh_size_warning(m, c->size_warning, sizeof c->size_warning))
        fprintf(stderr, "medialpart: warning: %s: %s\n", file, c->size_warning);
}

/* summary.json's placement: units, scale, rotation, centring, the box. */
static json_t *placement_json(const cli *c)
{
    const double *b = c->box;
    json_t *p = json_pack("{s:s,s:f,s:f,s:[f,f,f],s:b,s:[f,f,f,f,f,f]}", "units",
                          c->units ? c->units : mp_mesh_units_name(c->file_mm), "mm_per_unit",
                          c->place.units_mm > 0 ? c->place.units_mm : c->file_mm, "scale", c->place.scale, "rotate", c->place.rotate[0],
                          c->place.rotate[1], c->place.rotate[2], "center", c->place.center, "bbox", b[0], b[1], b[2],
                          b[3], b[4], b[5]);
    if (p && c->size_warning[0]) json_object_set_new(p, "warning", json_string(c->size_warning));
    return p;
}

/* Appends the slices of one mesh file to jobs. */
static int add_mesh(cli *c, const char *file, const char *text, size_t len, mp_mesh **keep, job **jobs, size_t *n,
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
    mp_mesh_range(*keep, c->axis, &lo, &hi);
    size_t nz = 0;
    char *slicing = slicing_json(c, &rc);
    json_error_t je;
    json_t *doc = slicing ? json_loads(slicing, 0, &je) : NULL;
    double *z = doc ? mp_proto_part_heights(doc, lo, hi, MAX_LAYERS, &nz, &err) : NULL;
    free(slicing);
    json_decref(doc);
    if (z && nz == 0) { /* (as the daemon says it) */
        free(z), z = NULL;
        mp_error_set(&err, MP_EMESH, "no layer: the heights miss the mesh (%g .. %g mm along %c)", lo, hi, 'x' + c->axis);
    }
    if (!z && !rc) rc = doc ? cli_fail(err.code, "%s", err.msg) : cli_fail(MP_ENOMEM, "%s", "out of memory");
    job *all = z ? realloc(*jobs, sizeof *all * (*n + nz + 1)) : NULL;
    if (!all) {
        free(z);
        return rc ? rc : cli_fail(MP_ENOMEM, "%s", "out of memory");
    }
    *jobs = all;
    const char *base = strrchr(file, '/') ? strrchr(file, '/') + 1 : file;
    for (size_t k = 0; k < nz; k++) {
        job *j = &all[(*n)++];
        memset(j, 0, sizeof *j);
        snprintf(j->name, sizeof j->name, "%.40s_%04zu", base, k);
        j->z = z[k], j->has_z = 1;
        j->code = mp_mesh_slice(*keep, c->axis, z[k], NULL, &j->slice, &err);
        if (j->code != MP_OK) snprintf(j->msg, sizeof j->msg, "%s", err.msg);
        j->layer = &j->slice.layer, j->area = j->slice.area, j->regions = j->slice.layer.npolys, j->holes = j->slice.holes;
    }
    free(z);
    *ms += now_ms() - t0;
    return 0;
}

static int add_layer(const char *file, char *text, size_t len, job **jobs, size_t *n)
{
    job *all = realloc(*jobs, sizeof *all * (*n + 1));
    if (!all) return cli_fail(MP_ENOMEM, "%s", "out of memory");
    *jobs = all;
    job *j = &all[(*n)++];
    memset(j, 0, sizeof *j);
    cli_layer_name(file, j->name, sizeof j->name);
    j->file = file, j->src = text;
    mp_error err;
    j->code = mp_proto_layer_parse(text, len, &j->pl, &err);
    if (j->code != MP_OK) return cli_fail(j->code, "%s", err.msg);
    j->layer = mp_proto_layer_view(j->pl);
    j->z = j->layer->z, j->has_z = j->layer->has_z, j->regions = j->layer->npolys;
    for (size_t p = 0; p < j->layer->npolys; p++) j->holes += j->layer->polys[p].nrings - 1;
    return 0;
}

static int cmp_int(const void *a, const void *b)
{
    return *(const int *)a - *(const int *)b;
}

/* A row's "repaired" (mesh.h, repair.h), or NULL when the section is as cut. */
static json_t *repaired_json(const mp_slice *s)
{
    if (!s->gaps_closed && !s->open_dropped && !s->united) return NULL;
    return json_pack("{s:I,s:I,s:b,s:f}", "gaps_closed", (json_int_t)s->gaps_closed, "open_dropped",
                     (json_int_t)s->open_dropped, "united", s->united, "area_change",
                     s->united && s->area_before > 0 ? s->area / s->area_before - 1 : 0.0);
}

/* summary.json's team, robots and makespan_s (the layers as planned:
 * each layer's slowest robot plus the wait). */
static int team_json(const cli *c, const plan *pl, const job *jobs, size_t n, json_t *sum)
{
    int t = pl->team;
    for (size_t k = 0; k < n; k++)
        if (has_result(&jobs[k]))
            for (int q = 0; q < jobs[k].r->robots; q++)
                if ((int)jobs[k].r->cells[q].robot >= t) t = (int)jobs[k].r->cells[q].robot + 1;
    double *ts = calloc((size_t)t + 1, sizeof *ts), *as = calloc((size_t)t + 1, sizeof *as), makespan = 0;
    long *nl = calloc((size_t)t + 1, sizeof *nl);
    json_t *curve = json_array(), *robots = json_array();
    int *act = malloc(sizeof *act * (n ? n : 1)), na = 0;
    mp_proto_team_layer *tl = calloc(n ? n : 1, sizeof *tl);
    if (!ts || !as || !nl || !act || !tl || !curve || !robots) {
        free(ts), free(as), free(nl), free(act), free(tl);
        json_decref(curve), json_decref(robots);
        return -1;
    }
    for (size_t k = 0; k < n; k++) {
        if (!has_result(&jobs[k])) continue;
        const mp_result *r = jobs[k].r;
        makespan += r->time_s + c->p.robot.wait;
        tl[na] = (mp_proto_team_layer){r->robots, 0, 1, jobs[k].regions, jobs[k].holes};
        act[na++] = r->robots;
        for (int q = 0; q < r->robots; q++) {
            size_t id = r->cells[q].robot;
            ts[id] += r->cells[q].time_s, as[id] += r->cells[q].area, nl[id]++;
        }
    }
    for (int m = 1; m <= pl->most; m++)
        json_array_append_new(curve, json_pack("{s:i,s:f}", "robots", m, "makespan_s", pl->curve[m - 1]));
    for (int id = 0; id < t; id++)
        json_array_append_new(robots, json_pack("{s:i,s:f,s:f,s:I}", "id", id, "time_s", ts[id], "area_mm2", as[id],
                                                "layers", (json_int_t)nl[id]));
    json_object_set_new(sum, "team", json_pack("{s:i,s:i,s:s,s:s,s:o,s:I}", "recommended", pl->recommended, "size",
                                               pl->team, "source", pl->source, "rule", MP_PROTO_TEAM_RULE, "curve", curve,
                                               "blips_smoothed", (json_int_t)pl->smoothed));
    json_object_set_new(sum, "makespan_s", json_real(makespan));
    if (!c->quiet)
        fprintf(stderr, "team: %d robots (%s; the rule recommends %d), makespan %.0f s = %.2f h over %d layers\n",
                pl->team, pl->source, pl->recommended, makespan, makespan / 3600, na);
    json_object_set_new(sum, "wait_s", json_real(c->p.robot.wait));
    json_object_set_new(sum, "robots", robots);
    json_object_set_new(sum, "blips", json_integer((json_int_t)mp_proto_team_blips(tl, act, (size_t)na)));
    free(ts), free(as), free(nl), free(act), free(tl);
    return 0;
}

static int cmp_double(const void *a, const void *b)
{
    double p = *(const double *)a, q = *(const double *)b;
    return (p > q) - (p < q);
}

/* Result files, the table and summary.json. */
static int write_out(const cli *c, const plan *pl, const char *source, job *jobs, size_t n, double read_ms,
                     double run_ms)
{
    const char *dir = c->output ? c->output : ".";
    mkdir(dir, 0777);
    json_t *layers = json_array();
    int bad = 0, *robots = malloc(sizeof *robots * (n ? n : 1)), nr = 0, most = 0;
    double *carried = malloc(sizeof *carried * (n ? n : 1)), *carried_of = malloc(sizeof *carried * (n ? n : 1));
    size_t nc = 0, nco = 0, repaired = 0;
    printf("| layer | z | regions | robots | max/min | efficiency | time s | carried | result |\n"
           "|---|---|---|---|---|---|---|---|---|\n");
    for (size_t k = 0; k < n; k++) {
        job *j = &jobs[k];
        char path[1024], z[32] = "";
        if (j->has_z) snprintf(z, sizeof z, "%g", j->z);
        snprintf(path, sizeof path, "%s/%s.result.json", dir, j->name);
        json_t *row = json_pack("{s:I,s:o,s:f,s:I}", "index", (json_int_t)k, "z", j->has_z ? json_real(j->z) : json_null(),
                                "area", j->area, "parts", (json_int_t)j->regions);
        if (j->code != MP_OK) {
            printf("| %s | %s | %zu | | | | | | %s: %s |\n", j->name, z, j->regions, mp_proto_code_name(j->code), j->msg);
            json_object_set_new(row, "error", json_pack("{s:s,s:s}", "code", mp_proto_code_name(j->code), "message", j->msg));
            bad++;
        } else if (!j->text) {
            printf("| %s | %s | 0 | 0 | | | | | empty: the plane misses the part |\n", j->name, z);
            json_object_set_new(row, "robots", json_integer(0));
            json_object_set_new(row, "empty", json_true());
        } else {
            if (cli_write_atomic(path, NULL, NULL, j->text)) bad++;
            char carried_s[16] = "";
            if (j->r->carried >= 0) snprintf(carried_s, sizeof carried_s, "%.3f", j->r->carried);
            printf("| %s | %s | %zu | %d | %.4f | %.3f | %.1f | %s | %s |\n", j->name, z, j->regions, j->robots,
                   j->max_over_min, j->r->imbalance.efficiency, j->r->time_s, carried_s, path);
            if (carried && j->r->carried >= 0) carried[nc++] = j->r->carried;
            json_object_set_new(row, "time_s", json_real(j->r->time_s));
            json_object_set_new(row, "robots_wanted", json_integer(j->wanted));
            json_t *fix = repaired_json(&j->slice);
            if (fix) json_object_set_new(row, "repaired", fix), repaired++;
            json_object_set_new(row, "robots", json_integer(j->robots));
            json_object_set_new(row, "max_over_min", json_real(j->max_over_min));
            json_object_set_new(row, "efficiency", json_real(j->r->imbalance.efficiency));
            json_object_set_new(row, "carried", j->r->carried >= 0 ? json_real(j->r->carried) : json_null());
            json_object_set_new(row, "carried_max", j->r->carried_max >= 0 ? json_real(j->r->carried_max) : json_null());
            if (carried_of && j->r->carried >= 0 && j->r->carried_max > 0) carried_of[nco++] = j->r->carried / j->r->carried_max;
            json_object_set_new(row, "file", json_string(path));
            if (robots) robots[nr++] = j->robots;
            if (j->robots > most) most = j->robots;
        }
        json_array_append_new(layers, row);
    }
    if (robots && nr) qsort(robots, (size_t)nr, sizeof *robots, cmp_int);
    json_t *sum = json_pack("{s:s,s:o,s:i,s:o,s:{s:f,s:f}}", "source", source, "layers", layers, "robots_max", most,
                            "robots_median", nr && robots ? json_integer(robots[nr / 2]) : json_null(), "timing_ms",
                            "read_and_slice", read_ms, "partition", run_ms);
    if (sum && c->placed) json_object_set_new(sum, "placement", placement_json(c));
    if (sum) json_object_set_new(sum, "repaired_layers", json_integer((json_int_t)repaired));
    if (repaired)
        fprintf(stderr, "medialpart: warning: %zu layers repaired as slicers repair them (gaps closed, crossings united): "
                        "'repaired' in summary.json says how\n", repaired);
    if (sum && team_json(c, pl, jobs, n, sum)) json_decref(sum), sum = NULL; /* no summary rather than a wrong one */
    if (sum && carried && nc) qsort(carried, nc, sizeof *carried, cmp_double);
    if (sum) json_object_set_new(sum, "carried_median", carried && nc ? json_real(carried[nc / 2]) : json_null());
    if (sum && carried_of && nco) qsort(carried_of, nco, sizeof *carried_of, cmp_double);
    if (sum) /* carried over the most the layers' overlap allows */
        json_object_set_new(sum, "carried_of_possible_median", carried_of && nco ? json_real(carried_of[nco / 2]) : json_null());
    free(carried), free(carried_of);
    char *text = sum ? mp_proto_dump(sum) : NULL, path[1024];
    snprintf(path, sizeof path, "%s/summary.json", dir);
    if (!text || cli_write_atomic(path, NULL, NULL, text)) bad++;
    free(text), free(robots);
    json_decref(sum);
    return bad ? 1 : 0;
}

#define PICTURES 4

/* One layer's picture, nested at (x, y) in a w x h box. */
static void nest_picture(FILE *f, const job *j, double x, double y, double w, double h)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *m = open_memstream(&buf, &len);
    if (!m) return;
    int bad = mp_proto_svg_write(m, j->layer, j->r);
    fclose(m);
    const char *root = buf ? strstr(buf, "<svg") : NULL;
    double pw = 0, ph = 0;
    const char *wp = root ? strstr(root, "width=\"") : NULL, *hp = root ? strstr(root, "height=\"") : NULL;
    if (!bad && wp && hp && sscanf(wp, "width=\"%lf", &pw) == 1 && sscanf(hp, "height=\"%lf", &ph) == 1 && pw > 0 && ph > 0) {
        double k = fmin(w / pw, (h - 20) / ph);
        fprintf(f, "<g transform=\"translate(%.1f %.1f) scale(%.5f)\">\n%s</g>\n", x, y, k, root);
        fprintf(f, "<text x=\"%.1f\" y=\"%.1f\" font-size=\"13\">z = %g: %d robots</text>\n", x, y + h - 4, j->z,
                j->robots);
    }
    free(buf);
}

/* part.svg's team panel (below the layers): the makespan curve (team size
 * -> hours, the team marked) and each robot's print time per layer (a row
 * per robot id, darker = longer; blank = idle). */
static void team_svg(FILE *f, const plan *pl, const job *jobs, size_t n)
{
    const double X0 = 60, X1 = 400, Y0 = 640, Y1 = 840, R0 = 480, R1 = 860;
    double top = pl->most ? pl->curve[0] : 1, tmax = 0;
    fprintf(f, "<text x=\"%.0f\" y=\"%.0f\" font-size=\"14\">team: %d robots (%s; the rule recommends %d)</text>\n"
               "<text x=\"%.0f\" y=\"%.0f\" font-size=\"12\">the part's print time by team size (model)</text>\n", X0,
            Y0 - 26, pl->team, pl->source, pl->recommended, X0, Y0 - 8);
    fprintf(f, "<rect x=\"%.0f\" y=\"%.0f\" width=\"%.0f\" height=\"%.0f\" fill=\"none\" stroke=\"#999\"/>\n<polyline "
               "fill=\"none\" stroke=\"#1f5fbf\" stroke-width=\"2\" points=\"", X0, Y0, X1 - X0, Y1 - Y0);
    for (int m = 1; m <= pl->most; m++)
        fprintf(f, "%.1f,%.1f ", X0 + (X1 - X0) * (m - 1) / fmax(1, pl->most - 1), Y1 - (Y1 - Y0) * pl->curve[m - 1] / top);
    fprintf(f, "\"/>\n");
    if (pl->team >= 1 && pl->team <= pl->most) {
        double x = X0 + (X1 - X0) * (pl->team - 1) / fmax(1, pl->most - 1);
        fprintf(f, "<line x1=\"%.1f\" y1=\"%.0f\" x2=\"%.1f\" y2=\"%.0f\" stroke=\"#c0392b\"/>\n<text x=\"%.1f\" y=\"%.0f\" "
                   "font-size=\"12\" fill=\"#c0392b\">%d robots: %.2f h</text>\n", x, Y0, x, Y1, x + 4, Y0 + 14, pl->team,
                pl->curve[pl->team - 1] / 3600);
    }
    fprintf(f, "<text x=\"%.0f\" y=\"%.0f\" font-size=\"12\">1 .. %d robots; 0 .. %.2f h</text>\n", X0, Y1 + 16,
            pl->most, top / 3600);
    for (size_t k = 0; k < n; k++)
        for (int q = 0; has_result(&jobs[k]) && q < jobs[k].r->robots; q++) tmax = fmax(tmax, jobs[k].r->cells[q].time_s);
    int ids = pl->team > 0 ? pl->team : 1;
    fprintf(f, "<text x=\"%.0f\" y=\"%.0f\" font-size=\"14\">each robot's print time per layer</text>\n<text "
               "x=\"%.0f\" y=\"%.0f\" font-size=\"12\">rows: robots 0..%d; columns: layers; darker = longer (up to %.0f "
               "s); blank = idle</text>\n", R0, Y0 - 26, R0, Y0 - 8, ids - 1, tmax);
    double cw = (R1 - R0) / (double)(n ? n : 1), rh = (Y1 - Y0) / ids;
    for (size_t k = 0; tmax > 0 && k < n; k++)
        for (int q = 0; has_result(&jobs[k]) && q < jobs[k].r->robots; q++) {
            const mp_cell *c = &jobs[k].r->cells[q];
            if ((int)c->robot >= ids) continue;
            fprintf(f, "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"#1f5fbf\" fill-opacity=\"%.3f\"/>\n",
                    R0 + cw * (double)k, Y0 + rh * (double)c->robot, cw, rh, 0.1 + 0.9 * c->time_s / tmax);
        }
}

/* --geojson FILE: every layer's cells, sites and selected vertices in one
 * FeatureCollection, each feature with its layer's index and z. */
static int write_geojson(const char *path, const job *jobs, size_t n)
{
    json_t *all = json_array();
    for (size_t k = 0; all && k < n; k++) {
        if (!has_result(&jobs[k])) continue;
        json_t *fc = mp_proto_result_geojson(jobs[k].r), *f;
        size_t i;
        if (!fc) {
            json_decref(all);
            return 1;
        }
        json_array_foreach(json_object_get(fc, "features"), i, f) {
            json_t *pr = json_object_get(f, "properties");
            json_object_set_new(pr, "layer", json_integer((json_int_t)k));
            json_object_set_new(pr, "z", jobs[k].has_z ? json_real(jobs[k].z) : json_null());
            json_array_append(all, f);
        }
        json_decref(fc);
    }
    json_t *doc = all ? json_pack("{s:s,s:o}", "type", "FeatureCollection", "features", all) : NULL;
    char *text = doc ? mp_proto_dump(doc) : NULL;
    int bad = !text || cli_write_atomic(path, NULL, NULL, text);
    free(text);
    json_decref(doc);
    return bad;
}

/* part.svg: robots and area along z, and a few layers. */
static int write_svg(const char *path, const plan *pl, job *jobs, size_t n)
{
    FILE *f = fopen(path, "w");
    if (!f) return 1;
    double zlo = HUGE_VAL, zhi = -HUGE_VAL, amax = 0;
    int rmax = 1;
    for (size_t k = 0; k < n; k++)
        if (jobs[k].has_z) {
            zlo = fmin(zlo, jobs[k].z), zhi = fmax(zhi, jobs[k].z), amax = fmax(amax, jobs[k].area);
            if (jobs[k].robots > rmax) rmax = jobs[k].robots;
        }
    if (!(zhi > zlo)) zlo -= 0.5, zhi += 0.5;
    if (!(amax > 0)) amax = 1;
    const double W = 900, X0 = 60, X1 = 840, Y0 = 40, Y1 = 260;
    fprintf(f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" "
               "height=\"870\" viewBox=\"0 0 %.0f 870\" font-family=\"sans-serif\">\n<rect width=\"100%%\" height=\"100%%\" "
               "fill=\"white\"/>\n", W, W);
    fprintf(f, "<text x=\"%.0f\" y=\"24\" font-size=\"15\">active robots (blue, 0..%d) and layer area (grey, 0..%.4g "
               "mm&#178;) along z (%g..%g mm)</text>\n", X0, rmax, amax, zlo, zhi);
    fprintf(f, "<rect x=\"%.0f\" y=\"%.0f\" width=\"%.0f\" height=\"%.0f\" fill=\"none\" stroke=\"#999\"/>\n", X0, Y0,
            X1 - X0, Y1 - Y0);
    for (int pass = 0; pass < 2; pass++) {
        fprintf(f, "<polyline fill=\"none\" stroke=\"%s\" stroke-width=\"2\" points=\"", pass ? "#1f5fbf" : "#aaa");
        for (size_t k = 0; k < n; k++) {
            if (!jobs[k].has_z) continue;
            double v = pass ? (double)jobs[k].robots / rmax : jobs[k].area / amax;
            fprintf(f, "%.1f,%.1f ", X0 + (X1 - X0) * (jobs[k].z - zlo) / (zhi - zlo), Y1 - (Y1 - Y0) * v);
        }
        fprintf(f, "\"/>\n");
    }
    size_t shown = 0;
    for (size_t k = 0; k < n; k++)
        if (jobs[k].r && jobs[k].picture && jobs[k].layer) nest_picture(f, &jobs[k], 20 + 220 * (double)shown++, 290, 210, 300);
    team_svg(f, pl, jobs, n);
    fprintf(f, "</svg>\n");
    return fclose(f) != 0;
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

int cli_part_local(cli *c, char **files, size_t n)
{
    job *jobs = NULL;
    size_t nj = 0;
    mp_mesh **meshes = calloc(n ? n : 1, sizeof *meshes);
    char **texts = calloc(n ? n : 1, sizeof *texts);
    int rc = meshes && texts ? 0 : cli_fail(MP_ENOMEM, "%s", "out of memory");
    double read_ms = 0, t0;
    if (rc == 0 && n == 0) rc = cli_fail(MP_EPARAM, "%s", "no layer files found");
    if (c->server && c->team > 0 && (c->p.max_robots == 0 || c->p.max_robots > c->team))
        c->p.max_robots = c->team; /* (the daemon partitions each layer once: the team caps them) */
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
        else if (c->server) rc = add_remote_mesh(c, files[k], texts[k], len, &jobs, &nj);
        else rc = add_mesh(c, files[k], texts[k], len, &meshes[k], &jobs, &nj, &read_ms);
    }
    if (rc == 0 && c->server) rc = remote_layers(c, jobs, nj);
    if (rc == 0) {
        long cores = sysconf(_SC_NPROCESSORS_ONLN);
        size_t nt = (size_t)(c->jobs > 0 ? c->jobs : cores > 0 ? cores : 1);
        if (nt > nj) nt = nj ? nj : 1;
        size_t with = 0; /* the pictures: layers with polygons, evenly spaced */
        for (size_t k = 0; k < nj; k++) with += jobs[k].layer && jobs[k].layer->npolys;
        for (size_t q = 0, seen = 0; q < nj; q++)
            if (jobs[q].layer && jobs[q].layer->npolys) {
                for (size_t p = 0; p < PICTURES; p++)
                    if (seen == (with * (2 * p + 1)) / (2 * PICTURES)) jobs[q].picture = 1;
                seen++;
            }
        work w = {c, jobs, nj, c->coherent ? COHERENT_RUN : 1, 0, 0, 0, 0};
        plan pl = {0, 0, 0, NULL, NULL, 0};
        t0 = now_ms();
        run_phase(&w, nt, 0);
        if (make_plan(c, jobs, nj, &pl)) rc = cli_fail(MP_ENOMEM, "%s", "out of memory planning the team");
        if (!rc) { /* the layers again, for the team */
            unplan(jobs, nj);
            w.team = pl.team;
            atomic_store(&w.done, 0);
            run_phase(&w, nt, 0);
        }
        if (c->coherent) follow_all(jobs, nj, pl.team);
        w.run = 1;
        run_phase(&w, nt, 1);
        if (!c->quiet && isatty(2)) fputc('\n', stderr);
        if (!rc) rc = write_out(c, &pl, n == 1 ? files[0] : "layers", jobs, nj, read_ms, now_ms() - t0);
        char svg[1024];
        snprintf(svg, sizeof svg, "%s/part.svg", c->output ? c->output : ".");
        if (write_svg(c->svg ? c->svg : svg, &pl, jobs, nj)) rc = cli_fail(MP_EFILE, "cannot write '%s'", c->svg ? c->svg : svg);
        if (c->geojson && write_geojson(c->geojson, jobs, nj)) rc = cli_fail(MP_EFILE, "cannot write '%s'", c->geojson);
        free(pl.curve);
    }
    for (size_t k = 0; k < nj; k++) {
        mp_result_free(jobs[k].r);
        mp_slice_clear(&jobs[k].slice);
        mp_proto_layer_free(jobs[k].pl);
        free(jobs[k].text);
    }
    for (size_t k = 0; k < n; k++) {
        mp_mesh_free(meshes ? meshes[k] : NULL);
        free(texts ? texts[k] : NULL);
    }
    free(jobs), free(meshes), free(texts);
    return rc;
}
