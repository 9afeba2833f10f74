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
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"
#include "layer.h"
#include "medialpart.h"
#include "mesh.h"
#include "result.h"
#include "svg.h"

#define MAX_LAYERS 100000 /* layers of one part */

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec / 1e6;
}

/* One layer to partition: a slice of a mesh, or a GeoJSON file. */
typedef struct job {
    char name[64];
    const char *file;     /* GeoJSON source, or NULL for a slice */
    mp_slice slice;
    mp_proto_layer *pl;
    const mp_layer_in *layer;
    double z, area;
    int has_z;
    size_t parts;
    int code;             /* outcome */
    char msg[256];
    char *text;           /* result JSON */
    int robots;
    double max_over_min;
    int picture;          /* keep the result for part.svg */
    mp_result *r;
} job;

typedef struct work {
    cli *c;
    job *jobs;
    size_t n;
    atomic_size_t next, done;
} work;

static void *worker(void *arg)
{
    work *w = arg;
    size_t k;
    while ((k = atomic_fetch_add(&w->next, 1)) < w->n) {
        job *j = &w->jobs[k];
        if (j->code == MP_OK && j->layer && j->layer->npolys) {
            mp_ctx ctx = {0};
            ctx.max_work = w->c->max_work;
            mp_result *r = NULL;
            mp_error err;
            j->code = mp_partition(j->layer, &w->c->p, &ctx, &r, &err);
            if (j->code == MP_OK) {
                json_t *doc = mp_proto_result_json(r, MP_PROTO_NO_TIMING);
                j->text = doc ? mp_proto_dump(doc) : NULL;
                json_decref(doc);
                if (!j->text) j->code = MP_ENOMEM, snprintf(j->msg, sizeof j->msg, "out of memory writing the result");
                j->robots = r->robots, j->max_over_min = r->imbalance.max_over_min;
            } else {
                snprintf(j->msg, sizeof j->msg, "%s", err.msg);
            }
            if (j->picture && j->code == MP_OK) j->r = r;
            else mp_result_free(r);
        }
        size_t d = atomic_fetch_add(&w->done, 1) + 1;
        if (!w->c->quiet && isatty(2)) fprintf(stderr, "\rlayers %zu / %zu", d, w->n);
    }
    return NULL;
}

/* The heights to slice at: --z, else every H from first-z (H/2) to the top. */
static double *heights(const cli *c, double lo, double hi, size_t *n, int *rc)
{
    *n = 0, *rc = 0;
    double *z = malloc(sizeof *z * MAX_LAYERS);
    if (!z) return NULL;
    if (c->zs) {
        const char *p = c->zs;
        while (*p && *n < MAX_LAYERS) {
            char *end;
            errno = 0;
            double v = strtod(p, &end);
            if (end == p || errno || !isfinite(v) || (*end && *end != ',')) {
                *rc = cli_fail(MP_EPARAM, "--z expects heights separated by commas, got '%s'", c->zs);
                break;
            }
            z[(*n)++] = v;
            p = *end ? end + 1 : end;
        }
        return z;
    }
    double h = c->layer_height > 0 ? c->layer_height : 1.0, z0 = c->has_first_z ? c->first_z : lo + h / 2;
    for (double v = z0; v < hi && *n < MAX_LAYERS; v = z0 + h * (double)*n) z[(*n)++] = v;
    if (*n == MAX_LAYERS) *rc = cli_fail(MP_ETOOLARGE, "%s", "more than 100000 layers: use a larger --layer-height");
    return z;
}

/* Appends the slices of one mesh file to jobs. */
static int add_mesh(cli *c, const char *file, const char *text, size_t len, mp_mesh **keep, job **jobs, size_t *n,
                    double *ms)
{
    double t0 = now_ms();
    mp_error err;
    int rc = mp_mesh_read(text, len, NULL, keep, &err);
    if (rc != MP_OK) return cli_fail(rc, "%s", err.msg);
    double lo, hi;
    mp_mesh_range(*keep, c->axis, &lo, &hi);
    size_t nz;
    double *z = heights(c, lo, hi, &nz, &rc);
    job *all = z && !rc ? realloc(*jobs, sizeof *all * (*n + nz + 1)) : NULL;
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
        j->code = mp_mesh_slice(*keep, c->axis, z[k], &j->slice, &err);
        if (j->code != MP_OK) snprintf(j->msg, sizeof j->msg, "%s", err.msg);
        j->layer = &j->slice.layer, j->area = j->slice.area, j->parts = j->slice.layer.npolys;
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
    j->file = file;
    mp_error err;
    j->code = mp_proto_layer_parse(text, len, &j->pl, &err);
    if (j->code != MP_OK) return cli_fail(j->code, "%s", err.msg);
    j->layer = mp_proto_layer_view(j->pl);
    j->z = j->layer->z, j->has_z = j->layer->has_z, j->parts = j->layer->npolys;
    return 0;
}

static int cmp_int(const void *a, const void *b)
{
    return *(const int *)a - *(const int *)b;
}

/* Result files, the table and summary.json. */
static int write_out(const cli *c, const char *source, job *jobs, size_t n, double read_ms, double run_ms)
{
    const char *dir = c->output ? c->output : ".";
    mkdir(dir, 0777);
    json_t *layers = json_array();
    int bad = 0, *robots = malloc(sizeof *robots * (n ? n : 1)), nr = 0, most = 0;
    printf("| layer | z | parts | robots | max/min | result |\n|---|---|---|---|---|---|\n");
    for (size_t k = 0; k < n; k++) {
        job *j = &jobs[k];
        char path[1024], z[32] = "";
        if (j->has_z) snprintf(z, sizeof z, "%g", j->z);
        snprintf(path, sizeof path, "%s/%s.result.json", dir, j->name);
        json_t *row = json_pack("{s:I,s:o,s:f,s:I}", "index", (json_int_t)k, "z", j->has_z ? json_real(j->z) : json_null(),
                                "area", j->area, "parts", (json_int_t)j->parts);
        if (j->code != MP_OK) {
            printf("| %s | %s | %zu | | | %s: %s |\n", j->name, z, j->parts, mp_code_name(j->code), j->msg);
            json_object_set_new(row, "error", json_pack("{s:s,s:s}", "code", mp_code_name(j->code), "message", j->msg));
            bad++;
        } else if (!j->text) {
            printf("| %s | %s | 0 | 0 | | empty: the plane misses the part |\n", j->name, z);
            json_object_set_new(row, "robots", json_integer(0));
            json_object_set_new(row, "empty", json_true());
        } else {
            if (cli_write_atomic(path, NULL, NULL, j->text)) bad++;
            printf("| %s | %s | %zu | %d | %.4f | %s |\n", j->name, z, j->parts, j->robots, j->max_over_min, path);
            json_object_set_new(row, "robots", json_integer(j->robots));
            json_object_set_new(row, "max_over_min", json_real(j->max_over_min));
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

/* OUTDIR/part.svg: robots and area along z, and a few layers. */
static int write_svg(const char *dir, job *jobs, size_t n)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/part.svg", dir);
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
               "height=\"600\" viewBox=\"0 0 %.0f 600\" font-family=\"sans-serif\">\n<rect width=\"100%%\" height=\"100%%\" "
               "fill=\"white\"/>\n", W, W);
    fprintf(f, "<text x=\"%.0f\" y=\"24\" font-size=\"15\">robots (blue, 0..%d) and layer area (grey, 0..%.4g mm&#178;) "
               "along z (%g..%g mm)</text>\n", X0, rmax, amax, zlo, zhi);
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
        if (jobs[k].r) nest_picture(f, &jobs[k], 20 + 220 * (double)shown++, 290, 210, 300);
    fprintf(f, "</svg>\n");
    return fclose(f) != 0;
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
    for (size_t k = 0; k < n && rc == 0; k++) {
        size_t len;
        int code;
        char why[512];
        if (!(texts[k] = cli_slurp(files[k], &len, &code, why, sizeof why))) {
            rc = cli_fail(code, "%s", why);
            break;
        }
        rc = mp_mesh_sniff(texts[k], len) ? add_mesh(c, files[k], texts[k], len, &meshes[k], &jobs, &nj, &read_ms)
                                          : add_layer(files[k], texts[k], len, &jobs, &nj);
    }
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
        work w = {c, jobs, nj, 0, 0};
        t0 = now_ms();
        pthread_t th[256];
        size_t started = 0;
        for (; started < nt; started++)
            if (pthread_create(&th[started], NULL, worker, &w)) break;
        if (started == 0) worker(&w);
        for (size_t k = 0; k < started; k++) pthread_join(th[k], NULL);
        if (!c->quiet && isatty(2)) fputc('\n', stderr);
        rc = write_out(c, n == 1 ? files[0] : "layers", jobs, nj, read_ms, now_ms() - t0);
        if (write_svg(c->output ? c->output : ".", jobs, nj)) rc = cli_fail(MP_EPARAM, "cannot write '%s'", "part.svg");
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
