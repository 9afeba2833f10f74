/*
 * test_oom.c - allocation-failure injection over the whole pipeline: the
 * request is parsed, the layer partitioned and the result written while
 * the n-th allocation fails, for every n until a run makes no more
 * allocations than that.  Every run must end in MP_OK with the very same
 * result text as without failure, or in a clean MP_ENOMEM (a message, no
 * result) - never another code, never a different answer - and hold no
 * more blocks afterwards than before (counted by the wrappers; under ASan,
 * LeakSanitizer checks the same at exit).
 *
 * The C allocators of the core and proto objects (zlib's included: the
 * core hands it its own) are wrapped at link time (-Wl,--wrap= malloc,
 * calloc, realloc, free), operator new and delete are replaced for the
 * whole process (oom_new.cpp: std::bad_alloc, as the real one), and
 * jansson allocates through them (mp_proto_json_install, as the daemon
 * and the CLI do).
 * Two modes: the n-th allocation alone fails (transient), and it and all
 * after it fail (exhausted).
 *
 * One exception, counted and printed, not failed: CGAL's containers are
 * not exception-safe under std::bad_alloc (Compact_container's
 * allocate_new_block loses the block it just made when recording it
 * throws; Surface_mesh's constructor loses its property maps when a later
 * one throws), so a failed operator new inside CGAL may leak a block; so
 * may Clipper's (its AddPath and CreateOutRec lose what they made; under
 * LeakSanitizer, __lsan_default_suppressions below names them).  The
 * code and the answer are still checked there.
 */
#define _GNU_SOURCE /* dladdr */
#include <dlfcn.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <execinfo.h>
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "jsonmem.h"
#include "medialpart.h"
#include "part.h"
#include "slice.h"
#include "request.h"
#include "plan.h"
#include "result.h"

/* --- the failing allocator --- */

static long oom_count;    /* allocations since armed */
static long oom_fail_at;  /* 0 = never */
static int oom_sticky;    /* fail every allocation from oom_fail_at on */

static long oom_live;      /* blocks allocated through the wrappers, not freed */

void *__real_malloc(size_t n);
void *__real_calloc(size_t m, size_t n);
void *__real_realloc(void *p, size_t n);
void __real_free(void *p);
void *__wrap_malloc(size_t n);
void *__wrap_calloc(size_t m, size_t n);
void *__wrap_realloc(void *p, size_t n);
void __wrap_free(void *p);
int mp_oom_fail_now(int cxx);
void mp_oom_count(long delta);

static void *oom_where[16]; /* the call stack of the first failed allocation */
static int oom_depth;
static int oom_cxx;         /* ... which was an operator new (in CGAL) */

static long oom_spared;      /* failures not made: inside Clipper's ProcessIntersectList */

/* 1 when the allocation being made is inside Clipper's ProcessIntersectList
 * (see the file's comment): its name in the call stack, by dladdr. */
static int in_clipper_intersections(void)
{
    void *at[48];
    long keep = oom_fail_at;
    oom_fail_at = 0; /* backtrace() and dladdr() may allocate */
    int n = backtrace(at, 48), hit = 0;
    for (int i = 0; i < n && !hit; i++) {
        Dl_info d;
        hit = dladdr(at[i], &d) && d.dli_sname && strstr(d.dli_sname, "ClipperLib7Clipper20ProcessIntersectList");
    }
    oom_fail_at = keep;
    return hit;
}

int mp_oom_fail_now(int cxx)
{
    if (!oom_fail_at) return 0;
    long k = ++oom_count;
    int fail = k == oom_fail_at || (oom_sticky && k > oom_fail_at);
    if (fail && cxx && in_clipper_intersections()) {
        oom_spared++;
        return 0;
    }
    if (k == oom_fail_at) {
        long keep = oom_fail_at;
        oom_cxx = cxx;
        oom_fail_at = 0; /* backtrace() may allocate */
        oom_depth = backtrace(oom_where, 16);
        oom_fail_at = keep;
    }
    return fail;
}

void mp_oom_count(long delta)
{
    oom_live += delta;
}

/* Prints where the failed allocation was made (addr2line -e BINARY turns
 * the addresses into lines). */
static void where(void)
{
    backtrace_symbols_fd(oom_where, oom_depth, 2);
}

void *__wrap_malloc(size_t n)
{
    void *p = mp_oom_fail_now(0) ? NULL : __real_malloc(n);
    oom_live += p != NULL;
    return p;
}

void *__wrap_calloc(size_t m, size_t n)
{
    void *p = mp_oom_fail_now(0) ? NULL : __real_calloc(m, n);
    oom_live += p != NULL;
    return p;
}

void *__wrap_realloc(void *p, size_t n)
{
    if (mp_oom_fail_now(0)) return NULL;
    void *q = __real_realloc(p, n);
    oom_live += (q != NULL) - (p != NULL && (q != NULL || n == 0));
    return q;
}

void __wrap_free(void *p)
{
    oom_live -= p != NULL;
    __real_free(p);
}

/* --- one run of the pipeline --- */

/* Appends s to *text (freeing s); -1 when memory runs out. */
static int append(char **text, char *s)
{
    size_t a = *text ? strlen(*text) : 0, b = s ? strlen(s) : 0;
    char *t = s ? realloc(*text, a + b + 1) : NULL;
    if (t) memcpy(t + a, s, b + 1), *text = t;
    free(s);
    return t ? 0 : -1;
}

/* A scenario whose request's id starts so: its layer partitioned twice,
 * the second's robots reversed, then matched with the first's. */
#define FOLLOW "{\"id\":\"follow"

static int append(char **text, char *s);

/* Reverses r's robots (sites and cells, cells keeping their ids wrong). */
static void reverse_robots(mp_result *r)
{
    for (size_t a = 0, b = (size_t)r->robots - 1; r->robots > 0 && a < b; a++, b--) {
        mp_site s = r->sites[a];
        r->sites[a] = r->sites[b], r->sites[b] = s;
        mp_cell c = r->cells[a];
        r->cells[a] = r->cells[b], r->cells[b] = c;
    }
}

/* The FOLLOW scenario: matching must give the robots back their ids (the
 * text is the matched result) or fail with out_of_memory, never leave
 * them as they were.  Only the request's parse, the matching and the
 * writing see failures (the partitions run with injection off). */
static int permuted_follow(const mp_proto_request *req, char **text, mp_error *err)
{
    mp_result *a = NULL, *b = NULL;
    mp_ctx ctx = {0};
    long armed = oom_fail_at; /* the partitions are the other scenarios': no failure in them here */
    oom_fail_at = 0;
    int rc = mp_partition(mp_proto_layer_view(req->layers[0]), &req->params, &ctx, &a, err);
    if (rc == MP_OK) rc = mp_partition(mp_proto_layer_view(req->layers[0]), &req->params, &ctx, &b, err);
    oom_fail_at = armed;
    if (rc == MP_OK) {
        reverse_robots(b);
        rc = mp_result_follow(a, b, err);
    }
    for (int k = 0; rc == MP_OK && k < b->robots; k++) { /* ids, sites, cells: what the matching moves */
        char one[160];
        snprintf(one, sizeof one, "%d %zu %.9g %.9g %.9g\n", k, b->cells[k].robot, b->sites[k].x, b->sites[k].y,
                 b->cells[k].area);
        char *copy = malloc(strlen(one) + 1);
        if (copy) memcpy(copy, one, strlen(one) + 1);
        if (append(text, copy)) rc = mp_error_set(err, MP_ENOMEM, "out of memory writing the result");
    }
    if (rc != MP_OK) free(*text), *text = NULL;
    mp_result_free(a), mp_result_free(b);
    return rc;
}

/* Parses line, partitions its layers in order with its params (a mesh's:
 * each warm-started from the one below, robot ids following it, and its
 * layer events and summary written too) and writes the results (no
 * timings) into *text; the first failing code, MP_OK with *text. */
static int planned(mp_proto_request *req, const char *id, char **text, mp_error *err);

static int pipeline(const char *line, char **text, mp_error *err)
{
    mp_proto_limits lim = {16, 0, 0};
    mp_proto_request *req = NULL;
    char id[MP_PROTO_MAX_ID + 1];
    *text = NULL;
    const char *mesh = strstr(line, "\nOFF"); /* a mesh after its request's members (as POST /v1/parts) */
    int rc;
    if (mesh) {
        json_error_t je;
        json_t *args = json_loadb(line, (size_t)(mesh - line), 0, &je);
        size_t n = strlen(mesh + 1);
        unsigned char *bytes = malloc(n + 1);
        if (bytes) memcpy(bytes, mesh + 1, n);
        rc = args && bytes ? mp_proto_part_request(args, bytes, n, &lim, &req, id, err)
                           : mp_error_set(err, MP_ENOMEM, "out of memory reading the arguments");
        if (!args) free(bytes);
        json_decref(args);
    } else {
        rc = mp_proto_request_parse(line, strlen(line), &lim, &req, id, err);
    }
    if (rc == MP_OK && req->mesh) rc = mp_proto_request_slice(req, &lim, NULL, err);
    if (rc != MP_OK) {
        mp_proto_request_free(req);
        return rc;
    }
    if (!strncmp(line, FOLLOW, strlen(FOLLOW))) {
        rc = permuted_follow(req, text, err);
        mp_proto_request_free(req);
        return rc;
    }
    if (req->part) { /* a mesh: planned as every front end plans it */
        rc = planned(req, id, text, err);
        mp_proto_request_free(req);
        return rc;
    }
    mp_result *prev = NULL;
    for (size_t k = 0; rc == MP_OK && k < req->nlayers; k++) {
        mp_result *r = NULL;
        rc = mp_partition(mp_proto_layer_view(req->layers[k]), &req->params, NULL, &r, err);
        if (rc == MP_OK) {
            json_t *j = mp_proto_result_json(r, MP_PROTO_NO_TIMING);
            char *one = j ? mp_proto_dump(j) : NULL;
            json_decref(j);
            if (append(text, one)) rc = mp_error_set(err, MP_ENOMEM, "out of memory writing the result");
        }
        mp_result_free(prev);
        prev = r;
    }
    if (rc != MP_OK) free(*text), *text = NULL;
    mp_result_free(prev);
    mp_proto_request_free(req);
    return rc;
}

/* An executor that runs each task here, in order. */
static int run_here(void *user, mp_plan *p, mp_plan_task *t, size_t n)
{
    (void)user, (void)p;
    for (size_t k = 0; k < n; k++) mp_plan_task_run(&t[k], NULL);
    return 0;
}

/* With "gcode": every robot's program (the plan's GCODE stage: the core's
 * writer), then the 3MF of the cells (lib3mf, CGAL's triangulation) in
 * hex.  MP_OK or MP_ENOMEM. */
static int programs_and_solids(const mp_plan *p, char **text)
{
    const char *why;
    int rc = mp_plan_gcode_status(p, &why);
    if (rc != MP_OK) return rc;
    for (size_t id = 0; rc == MP_OK && id < mp_plan_gcode_team(p); id++) {
        const char *h = mp_plan_gcode_head(p, id);
        char *head = h ? malloc(strlen(h) + 1) : NULL; /* (a copy through the wrapped malloc) */
        if (head) memcpy(head, h, strlen(h) + 1);
        if (append(text, head)) rc = MP_ENOMEM;
        for (size_t k = 0; rc == MP_OK && k < mp_plan_count(p); k++) {
            const char *g = mp_plan_gcode(p, k, id);
            char *copy = g ? malloc(strlen(g) + 1) : NULL;
            if (g && copy) memcpy(copy, g, strlen(g) + 1);
            if (g && append(text, copy)) rc = MP_ENOMEM;
        }
    }
    unsigned char *bytes = NULL;
    size_t len = 0;
    mp_error e;
    if (rc == MP_OK) rc = mp_plan_3mf(p, &bytes, &len, &e);

    char *hex = rc == MP_OK ? malloc(2 * len + 1) : NULL;
    for (size_t k = 0; hex && k < len; k++) snprintf(hex + 2 * k, 3, "%02x", bytes[k]);
    if (rc == MP_OK && append(text, hex)) rc = MP_ENOMEM;
    free(bytes);
    return rc;
}

/* A sliced mesh request planned (plan.h): its layers' results and the
 * summary as text, or MP_ENOMEM when memory ran out anywhere (the plan,
 * a layer's partition, the text). */
static int planned(mp_proto_request *req, const char *id, char **text, mp_error *err)
{
    mp_plan_layer *rows = mp_plan_part_layers(req);
    if (!rows) return mp_error_set(err, MP_ENOMEM, "out of memory");
    mp_plan_options o = {req->params, req->team, 1, req->gcode, req->gcode_robot_frame, 0};
    mp_plan *p = mp_plan_create(rows, req->part->nrows, &o, err);
    free(rows);
    if (!p) return err->code;
    int rc = mp_plan_run(p, run_here, NULL) ? MP_EINTERNAL : mp_plan_status(p, NULL);
    for (size_t k = 0; rc == MP_OK && k < mp_plan_count(p); k++) {
        const char *msg;
        if (mp_plan_outcome(p, k, &msg) == MP_ENOMEM) rc = MP_ENOMEM;
        else if (mp_plan_result_text(p, k)) { /* (a copy through the wrapped malloc: strdup's is libc's own) */
            const char *t = mp_plan_result_text(p, k);
            char *copy = malloc(strlen(t) + 1);
            if (copy) memcpy(copy, t, strlen(t) + 1);
            if (append(text, copy)) rc = MP_ENOMEM;
        }
    }
    json_t *sum = rc == MP_OK ? mp_plan_summary(p) : NULL;
    if (rc == MP_OK && (!sum || append(text, mp_proto_dump(sum)))) rc = MP_ENOMEM;
    if (rc == MP_OK && req->gcode) rc = programs_and_solids(p, text);
    (void)id;
    json_decref(sum);
    mp_plan_free(p);
    if (rc != MP_OK) free(*text), *text = NULL;
    return rc == MP_OK ? MP_OK : mp_error_set(err, rc, "out of memory planning the part");
}

/* The failure points tried: every n up to MP_OOM_HEAD, then every stride-th
 * n so that about MP_OOM_RUNS are tried per mode (the stride is odd and
 * the points shift with it, so every region is hit); MP_OOM_FULL=1 in the
 * environment (make oom) tries every n. */
#define MP_OOM_HEAD 300
#define MP_OOM_RUNS 900

static long next_point(long n, long stride)
{
    return n < MP_OOM_HEAD ? n + 1 : n + stride;
}

/* Both modes at the failure points; returns the allocations of one clean
 * run.  MP_OOM_ONLY=TEXT runs only the scenarios whose name has TEXT. */
static long sweep_at(const char *name, const char *line, int every);

static long sweep(const char *name, const char *line)
{
    const char *full = getenv("MP_OOM_FULL");
    return sweep_at(name, line, full && *full == '1');
}

/* sweep at every n, whatever MP_OOM_FULL says. */
static long sweep_at(const char *name, const char *line, int every)
{
    const char *only = getenv("MP_OOM_ONLY");
    if (only && !strstr(name, only)) return 0;
    char *want;
    mp_error err;
    oom_fail_at = 0, oom_sticky = 0;
    if (pipeline(line, &want, &err) != MP_OK) fail_msg("%s: %s without any failure", name, err.msg);
    free(want);
    assert_int_equal(pipeline(line, &want, &err), MP_OK); /* warm: lazily built tables */
    oom_fail_at = -1, oom_count = 0, oom_sticky = 0;       /* count, never fail */
    char *again;
    assert_int_equal(pipeline(line, &again, &err), MP_OK);
    long total = oom_count;
    oom_fail_at = 0;
    assert_string_equal(again, want);
    free(again);
    long ok = 0, nomem = 0, cgal_leaks = 0, tried = 0;
    oom_spared = 0;
    long stride = every ? 1 : (total - MP_OOM_HEAD) / (MP_OOM_RUNS - MP_OOM_HEAD) | 1;
    for (int sticky = 0; sticky <= 1; sticky++) {
        for (long n = 1; n <= total; n = next_point(n, stride)) {
            tried++;
            long before = oom_live;
            oom_count = 0, oom_fail_at = n, oom_sticky = sticky;
            char *got = NULL;
            mp_error e = {0, ""};
            int rc = pipeline(line, &got, &e);
            oom_fail_at = 0;
            if (rc == MP_OK) {
                if (strcmp(got, want) != 0) {
                    size_t d = 0;
                    while (got[d] && got[d] == want[d]) d++;
                    fprintf(stderr, "differs at byte %zu: got ...%.60s... want ...%.60s...\n", d, got + (d > 20 ? d - 20 : 0),
                            want + (d > 20 ? d - 20 : 0));
                    where();
                }
                if (strcmp(got, want) != 0)
                    fail_msg("%s: allocation %ld of %ld failed (%s) and the result changed", name, n, total,
                             sticky ? "and all after" : "alone");
                ok++;
            } else {
                if (rc != MP_ENOMEM || !e.msg[0]) where();
                if (rc != MP_ENOMEM || !e.msg[0])
                    fail_msg("%s: allocation %ld of %ld failed (%s): %s (%s) instead of out_of_memory", name, n,
                             total, sticky ? "and all after" : "alone", mp_code_name(rc), e.msg);
                if (got) fail_msg("%s: a result text with an error", name);
                nomem++;
            }
            free(got);
            long after = oom_live;
            if (after != before && oom_cxx) { /* CGAL is not exception-safe there: counted, see above */
                cgal_leaks++;
                continue;
            }
            if (after != before) where();
            if (after != before)
                fail_msg("%s: allocation %ld of %ld failed (%s): %ld blocks still held", name, n, total,
                         sticky ? "and all after" : "alone", after - before);
        }
    }
    free(want);
    fprintf(stderr, "  %s: %ld allocations; %ld failure points (alone, and with all after; every %s): %ld "
                    "out_of_memory, %ld same result, %ld leaks in CGAL or Clipper, %ld failures spared in Clipper's "
                    "ProcessIntersectList\n", name, total, tried, stride == 1 ? "n" : "n to 300, then every stride-th",
            nomem, ok, cgal_leaks, oom_spared);
    return total;
}

#define L_SHAPE "[[0,0],[60,0],[60,20],[20,20],[20,50],[0,50],[0,0]]"

static void one_part_ga_refine_exact(void **state)
{
    (void)state;
    sweep("L-shape, GA + refine + exact balance",
          "{\"op\":\"partition\",\"layer\":{\"type\":\"Polygon\",\"coordinates\":[" L_SHAPE "]},"
          "\"params\":{\"samples\":160,\"population\":6,\"generations\":2,\"robots\":4}}");
}

static void parts_holes_islands_and_mat(void **state)
{
    (void)state;
    sweep("two parts, a hole, an island, the MAT",
          "{\"op\":\"partition\",\"layer\":{\"type\":\"MultiPolygon\",\"coordinates\":["
          "[[[0,0],[40,0],[40,30],[0,30],[0,0]],[[10,10],[10,20],[20,20],[20,10],[10,10]]],"
          "[[[50,0],[80,0],[80,25],[50,25],[50,0]]],[[[90,0],[92,0],[92,2],[90,2],[90,0]]]]},"
          "\"params\":{\"samples\":200,\"population\":4,\"generations\":1,\"refine\":false,\"mat\":true,"
          "\"balance\":\"ga\"}}");
}

static void selection_by_the_medial_axis(void **state)
{
    (void)state;
    sweep("selection, the alpha curve, a plus shape",
          "{\"op\":\"partition\",\"layer\":{\"type\":\"Polygon\",\"coordinates\":[[[10,0],[20,0],[20,10],[30,10],"
          "[30,20],[20,20],[20,30],[10,30],[10,20],[0,20],[0,10],[10,10],[10,0]]]},"
          "\"params\":{\"samples\":120,\"population\":4,\"generations\":1,\"refine\":false}}");
}

/* A box cut into two layers (OFF, given as POST /v1/parts gives it: the
 * members, then the mesh): the mesh reader, the slicer, the warm start,
 * the robot ids that follow, the layer and summary events. */
static void a_whole_part(void **state)
{
    (void)state;
    sweep("a mesh: two layers, warm start, ids followed, events",
          "{\"layer_height\":1.5,\"params\":{\"samples\":120,\"population\":4,\"generations\":2,\"robots\":3}}\n"
          "OFF\n8 12 0\n0 0 0\n40 0 0\n0 20 0\n40 20 0\n0 0 3\n40 0 3\n0 20 3\n40 20 3\n"
          "3 0 2 3\n3 0 3 1\n3 4 5 7\n3 4 7 6\n3 0 1 5\n3 0 5 4\n3 2 6 7\n3 2 7 3\n3 0 4 6\n3 0 6 2\n3 1 3 7\n3 1 7 5\n");
}

/* The same box's programs (two robots standing on their bases, the
 * schedule with a clearance, each layer's G-code) and its cells as a 3MF:
 * the G-code writer, the toolpaths, CGAL's triangulation, lib3mf. */
static void programs_and_a_3mf(void **state)
{
    (void)state;
    sweep("a mesh's programs and its 3MF",
          "{\"layer_height\":0.3,\"z\":[0.5,2.5],\"gcode\":true,\"team\":2,\"robot\":{\"clearance\":10,\"base_spacing\":20,"
          "\"standoff\":20},\"params\":{\"samples\":120,\"population\":4,\"generations\":2}}\n"
          "OFF\n8 12 0\n0 0 0\n40 0 0\n0 20 0\n40 20 0\n0 0 3\n40 0 3\n0 20 3\n40 20 3\n"
          "3 0 2 3\n3 0 3 1\n3 4 5 7\n3 4 7 6\n3 0 1 5\n3 0 5 4\n3 2 6 7\n3 2 7 3\n3 0 4 6\n3 0 6 2\n3 1 3 7\n3 1 7 5\n");
}

/* Meshes repaired as they are cut (repair.h): a box with a triangle
 * missing (a gap closed) and two boxes that overlap (crossing rings
 * united). */
static void repaired_parts(void **state)
{
    (void)state;
    sweep("a mesh with a hole: its gaps closed",
          "{\"layer_height\":1.5,\"params\":{\"samples\":120,\"population\":4,\"generations\":2,\"robots\":3}}\n"
          "OFF\n8 11 0\n0 0 0\n40 0 0\n0 20 0\n40 20 0\n0 0 3\n40 0 3\n0 20 3\n40 20 3\n"
          "3 0 2 3\n3 0 3 1\n3 4 5 7\n3 4 7 6\n3 0 1 5\n3 0 5 4\n3 2 6 7\n3 2 7 3\n3 0 4 6\n3 0 6 2\n3 1 3 7\n");
    sweep("two boxes that overlap: their rings united",
          "{\"layer_height\":1.5,\"params\":{\"samples\":120,\"population\":4,\"generations\":2,\"robots\":3}}\n"
          "OFF\n16 24 0\n0 0 0\n40 0 0\n0 20 0\n40 20 0\n0 0 3\n40 0 3\n0 20 3\n40 20 3\n"
          "20 10 0\n60 10 0\n20 30 0\n60 30 0\n20 10 3\n60 10 3\n20 30 3\n60 30 3\n"
          "3 0 2 3\n3 0 3 1\n3 4 5 7\n3 4 7 6\n3 0 1 5\n3 0 5 4\n3 2 6 7\n3 2 7 3\n3 0 4 6\n3 0 6 2\n3 1 3 7\n3 1 7 5\n"
          "3 8 10 11\n3 8 11 9\n3 12 13 15\n3 12 15 14\n3 8 9 13\n3 8 13 12\n3 10 14 15\n3 10 15 11\n3 8 12 14\n"
          "3 8 14 10\n3 9 11 15\n3 9 15 13\n");
}

/* Robot ids matched by overlap (mp_result_follow) after the robots were
 * reversed: every failure point, in make test too. */
static void robot_ids_after_a_permutation(void **state)
{
    (void)state;
    long n = sweep_at("robot ids matched after a permutation", FOLLOW "\",\"op\":\"partition\",\"layer\":{\"type\":"
                      "\"Polygon\",\"coordinates\":[" L_SHAPE "]},\"params\":{\"samples\":100,\"population\":4,"
                      "\"generations\":1,\"robots\":4,\"refine\":false}}", 1);
    if (getenv("MP_OOM_ONLY") == NULL) assert_true(n > 0);
}

/* The same box as a partition_mesh request over TCP: its mesh_base64 is
 * decoded from the raw text, never lexed by jansson (request.h). */
static void a_whole_part_in_base64(void **state)
{
    (void)state;
    sweep("a mesh in mesh_base64: two layers, warm start, ids followed, events",
          "{\"op\":\"partition_mesh\",\"layer_height\":1.5,\"mesh_base64\":\"T0ZGCjggMTIgMAowIDAgMAo0MCAwIDAKMCAyMCAw"
          "CjQwIDIwIDAKMCAwIDMKNDAgMCAzCjAgMjAgMwo0MCAyMCAzCjMgMCAyIDMKMyAwIDMgMQozIDQgNSA3CjMgNCA3IDYKMyAwIDEgNQozIDAgNSA0"
          "CjMgMiA2IDcKMyAyIDcgMwozIDAgNCA2CjMgMCA2IDIKMyAxIDMgNwozIDEgNyA1Cg==\",\"params\":{\"samples\":120,"
          "\"population\":4,\"generations\":2,\"robots\":3}}");
}

/* The same box as a 3MF (deflated, a component moving it 5 mm): the zip
 * reader, zlib through the core's allocator, the XML and the expansion. */
static void a_whole_part_in_3mf(void **state)
{
    (void)state;
    sweep("a 3MF box (zip, deflate, a component): two layers",
          "{\"op\":\"partition_mesh\",\"layer_height\":1.5,\"mesh_format\":\"3mf\",\"mesh_base64\":\""
          "UEsDBBQAAAAIAAIwll2xSd6BcwAAAJQAAAALAAAAX3JlbHMvLnJlbHNVjkEKwyAQRa8icwAnqbuiWXXTbckFBjVRiI7oZNHblxYK7ebD"
          "W7zHt494kGSuI+U2FvuLaqW+R3GA5oYmFA7x0J8FdQ8OOqj12aKDJNKuiMOnWGjokn3nwZtoz+UtUj038nL2XHe8TLPBaf4GAReL/yde"
          "UEsDBBQAAAAIAAIwll0VXeLPOwEAANEDAAAQAAAAM0QvM2Rtb2RlbC5tb2RlbIWTAY6DIBBFr0I4QEdQ22Sj9iwWactGoAE07Z5+EcwW"
          "Y3Vjwox5zP+MDtX5KXs0cmOFVjUmhwyfm0rqjvdoUMLVWIq+F5I7bjDye5Wt8d25xxeAZXcuW3uQghlt9dUdmJaQd7JVw7VlbjBC3YBp"
          "w4FmpISM4qYy3OrBMG6bSl++OXNIdN7XE8ntvan8UZwIeMr4Ez1rnGH0CuvPtEKKih0WEd2r+wxTzXzHL9/x+1yXQni36oxo1a1PUzSS"
          "oDhSX+VDPld94nnkZMWLyMvIT1v8FPlxS59EXm7xWb9YcRr5ccufLvw3+yv+Od+sT1ecLL7P2p8s/EN/kPwLiCMJcVAXAzuNsp/2h1Zc"
          "OZvkKG6KQ42caZW9aiP9G8rC847lFINnqvTnBslVuQyi75pKOC4Tg9AwzAzCpW1+AVBLAQIUAxQAAAAIAAIwll2xSd6BcwAAAJQAAAAL"
          "AAAAAAAAAAAAAACAAQAAAABfcmVscy8ucmVsc1BLAQIUAxQAAAAIAAIwll0VXeLPOwEAANEDAAAQAAAAAAAAAAAAAACAAZwAAAAzRC8z"
          "ZG1vZGVsLm1vZGVsUEsFBgAAAAACAAIAdwAAAAUCAAAAAA=="
          "\",\"params\":{\"samples\":120,\"population\":4,\"generations\":2,\"robots\":3}}");
}

/* Under ASan: LeakSanitizer is told about the C++ libraries' leaks
 * described above (and only those). */
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void)
{
    return "leak:CGAL::Compact_container\n"
           "leak:CGAL::Properties::Property_container\n" /* a Surface_mesh whose constructor's new threw */
           "leak:libpolyclipping.so\n";                    /* Clipper's blocks lost under bad_alloc */
}

int main(void)
{
    mp_proto_json_install(); /* its malloc is wrapped too */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(one_part_ga_refine_exact),
        cmocka_unit_test(parts_holes_islands_and_mat),
        cmocka_unit_test(selection_by_the_medial_axis),
        cmocka_unit_test(a_whole_part),
        cmocka_unit_test(a_whole_part_in_base64),
        cmocka_unit_test(a_whole_part_in_3mf),
        cmocka_unit_test(robot_ids_after_a_permutation),
        cmocka_unit_test(repaired_parts),
        cmocka_unit_test(programs_and_a_3mf),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
