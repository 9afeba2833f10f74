/*
 * bench.c - `make bench`: every corpus layer with the default parameters,
 * five runs each; prints the median time of each stage and the result
 * (a Markdown table, pasted into README.md).  Then the compact layers at
 * the settings of the Python reference (2000 samples, population 60, 50
 * generations), and the robot count alone (MAT, graph and selection) at
 * 2000 samples on the corpus and the tests' own layers: the stage that
 * decides N, timed on its own.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "helpers.h"
#include "httpparse.h"
#include "medialpart.h"
#include "mesh.h"

#define RUNS 5
#ifndef RUN
#define RUN 16 /* --coherent: layers per warm-started run (part.c) */
#endif

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double median(double *v)
{
    qsort(v, RUNS, sizeof *v, cmp_double);
    return v[RUNS / 2];
}

/* One row of the robot-count table: median MAT and selection times at
 * 2000 samples (the placement is cut to nothing). */
static int count_row(const char *label, const char *file)
{
    mp_proto_layer *l = th_load(file);
    if (!l) return 1;
    mp_params p;
    mp_params_init(&p);
    p.samples = 2000;
    p.population = 2;
    p.generations = 0;
    p.refine = 0;
    double mat[RUNS], sel[RUNS], both[RUNS];
    mp_result *keep = NULL;
    for (int r = 0; r < RUNS; r++) {
        mp_result *res;
        mp_error err;
        if (mp_partition(mp_proto_layer_view(l), &p, NULL, &res, &err) != MP_OK) {
            printf("| %s | %s | | | | | | |\n", label, mp_code_name(err.code));
            mp_proto_layer_free(l);
            return 0;
        }
        mat[r] = res->timing_ms.mat, sel[r] = res->timing_ms.select, both[r] = mat[r] + sel[r];
        if (keep) mp_result_free(keep);
        keep = res;
    }
    char margin[32] = "none";
    if (isfinite(keep->stop_margin)) snprintf(margin, sizeof margin, "%.4f", keep->stop_margin);
    printf("| %s | %zu | %d | %.2f | %.2f | %.2f | %s | %s |\n", label, keep->mat_vertices, keep->robots, median(mat),
           median(sel), median(both), margin, keep->slender ? "slender" : "");
    fflush(stdout);
    mp_result_free(keep);
    mp_proto_layer_free(l);
    return 0;
}

static void count_table(void)
{
    printf("\nrobot count at 2000 samples (MAT + graph + selection, whole alpha curve), median of %d:\n\n", RUNS);
    printf("| layer | MAT V | N | MAT ms | select ms | MAT + select ms | stop margin | |\n|---|---|---|---|---|---|---|---|\n");
    for (const char *const *f = th_corpus_files(); *f; f++) count_row(*f, *f);
    for (const char *const *f = th_owned_files(); *f; f++) count_row(*f, th_owned(*f));
}

/* The compact layers (N <= 15) at the Python reference's settings: its
 * 2.3 - 15 s per layer on this machine are the figures. */
static void speed_table(void)
{
    printf("\ncompact layers at 2000 samples, population 60, 50 generations, median of %d:\n\n", RUNS);
    printf("| layer | N | balance | max/min | total ms | x vs 2.3 s |\n|---|---|---|---|---|---|\n");
    for (const char *const *f = th_corpus_files(); *f; f++) {
        mp_proto_layer *l = th_load(*f);
        if (!l) continue;
        for (int mode = 0; mode < 2; mode++) {
            mp_params p;
            mp_params_init(&p);
            p.samples = 2000, p.population = 60, p.generations = 50;
            p.balance = mode ? MP_BALANCE_GA : MP_BALANCE_EXACT;
            double t[RUNS];
            mp_result *keep = NULL;
            for (int r = 0; r < RUNS; r++) {
                mp_result *res;
                mp_error err;
                if (mp_partition(mp_proto_layer_view(l), &p, NULL, &res, &err) != MP_OK) break;
                t[r] = res->timing_ms.total;
                if (keep) mp_result_free(keep);
                keep = res;
                if (res->robots > 15 || res->nregions > 1) break; /* not compact: skipped */
            }
            if (keep && keep->robots <= 15 && keep->nregions == 1) {
                double m = median(t);
                printf("| %s | %d | %s | %.4f | %.1f | %.0f |\n", *f, keep->robots, mode ? "ga" : "exact",
                       keep->imbalance.max_over_min, m, 2300 / m);
                fflush(stdout);
            }
            mp_result_free(keep);
        }
        mp_proto_layer_free(l);
    }
}

/* Every corpus layer with 256 robots (the limit), defaults otherwise, one
 * run each: the target is under 5 s. */
static void robots256_table(void)
{
    printf("\nevery corpus layer with --robots 256 (defaults otherwise, one run each):\n\n");
    printf("| layer | place ms | cells ms | total ms | within parts | efficiency |\n|---|---|---|---|---|---|\n");
    for (const char *const *f = th_corpus_files(); *f; f++) {
        mp_proto_layer *l = th_load(*f);
        if (!l) continue;
        mp_params p;
        mp_params_init(&p);
        p.robots = 256;
        mp_result *res;
        mp_error err;
        if (mp_partition(mp_proto_layer_view(l), &p, NULL, &res, &err) != MP_OK) {
            printf("| %s | %s | | | | |\n", *f, mp_code_name(err.code));
        } else {
            printf("| %s | %.0f | %.0f | %.0f | %.4g | %.3f |\n", *f, res->timing_ms.place, res->timing_ms.cells,
                   res->timing_ms.total, res->imbalance.within_regions, res->imbalance.efficiency);
            mp_result_free(res);
        }
        fflush(stdout);
        mp_proto_layer_free(l);
    }
}

static double now_ms(void)
{
    return (double)mp_now_ns() / 1e6;
}

/* A whole part: MESH sliced every 1/150 of its height; reading and
 * slicing (median of RUNS), then the layers partitioned one after the
 * other on one thread, three ways: each on its own, each on its own with
 * the robot ids matched afterwards, and --coherent (warm start in runs
 * of 16, ids matched). */
static void mesh_table(const char *path)
{
    FILE *f = path ? fopen(path, "rb") : NULL;
    if (!f) {
        printf("\n(no MESH file: the whole-part table is skipped)\n");
        return;
    }
    static char buf[64 << 20];
    size_t len = fread(buf, 1, sizeof buf, f);
    fclose(f);
    enum { LAYERS = 150 };
    double t[RUNS], lo, hi;
    mp_slice *sl = calloc(LAYERS, sizeof *sl);
    mp_mesh *m = NULL;
    for (int r = 0; r < RUNS; r++) {
        double t0 = now_ms();
        mp_error err;
        if (m) mp_mesh_free(m);
        if (mp_mesh_read(buf, len, NULL, &m, &err) != MP_OK) {
            printf("%s: %s\n", path, err.msg);
            free(sl);
            return;
        }
        mp_mesh_range(m, MP_AXIS_Z, &lo, &hi);
        for (int k = 0; k < LAYERS; k++) {
            mp_slice_clear(&sl[k]);
            mp_mesh_slice(m, MP_AXIS_Z, lo + (hi - lo) * (k + 0.5) / LAYERS, NULL, &sl[k], &err);
        }
        t[r] = now_ms() - t0;
    }
    printf("\n%s: %zu triangles, %d layers: read and slice %.1f ms (median of %d)\n\n", path,
           mp_mesh_triangles(m), LAYERS, median(t), RUNS);
    printf("| mode | layers partitioned | per layer ms (median) | total ms | max/min (median) | carried (median) |\n");
    printf("|---|---|---|---|---|---|\n");
    const char *modes[] = {"each layer alone", "alone, ids matched", "coherent (warm, ids matched)"};
    mp_params p;
    mp_params_init(&p);
    for (int mode = 0; mode < 3; mode++) {
        mp_result **res = calloc(LAYERS, sizeof *res);
        double ms[LAYERS], mm[LAYERS], car[LAYERS], total = 0;
        int n = 0, nc = 0;
        for (int k = 0; k < LAYERS; k++) {
            mp_ctx ctx = {0};
            ctx.warm = mode == 2 && k % RUN && res[k - 1] ? res[k - 1] : NULL;
            mp_error err;
            double t0 = now_ms();
            if (!sl[k].layer.npolys || mp_partition(&sl[k].layer, &p, &ctx, &res[k], &err) != MP_OK) continue;
            if (mode && k && res[k - 1]) mp_result_follow(res[k - 1], res[k], &err);
            ms[n] = now_ms() - t0, total += ms[n], mm[n++] = res[k]->imbalance.max_over_min;
            if (res[k]->carried >= 0) car[nc++] = res[k]->carried;
        }
        qsort(ms, (size_t)n, sizeof *ms, cmp_double);
        qsort(mm, (size_t)n, sizeof *mm, cmp_double);
        qsort(car, (size_t)nc, sizeof *car, cmp_double);
        char c[16] = "-";
        if (nc) snprintf(c, sizeof c, "%.3f", car[nc / 2]);
        printf("| %s | %d | %.1f | %.0f | %.4f | %s |\n", modes[mode], n, n ? ms[n / 2] : 0, total, n ? mm[n / 2] : 0, c);
        fflush(stdout);
        for (int k = 0; k < LAYERS; k++) mp_result_free(res[k]);
        free(res);
    }
    for (int k = 0; k < LAYERS; k++) mp_slice_clear(&sl[k]);
    free(sl);
    mp_mesh_free(m);
}

/* The HTTP decoder on a typical POST head and a chunked body: median ns
 * per request over 7 rounds of 20,000. */
static void http_table(void)
{
    static const char req[] = "POST /v1/partition HTTP/1.1\r\nHost: medialpart:7879\r\nUser-Agent: curl/7.88.1\r\n"
                              "Accept: application/x-ndjson\r\nAuthorization: Bearer 0123456789abcdef\r\n"
                              "Content-Type: application/json\r\nX-Request-Id: slicer-42\r\nTransfer-Encoding: chunked\r\n\r\n"
                              "1a\r\n{\"layer\":{\"type\":\"Polygon\"\r\n3\r\n}}\n\r\n0\r\n\r\n";
    double ns[7];
    size_t body = 0;
    for (int r = 0; r < 7; r++) {
        double t0 = now_ms();
        for (int k = 0; k < 20000; k++) {
            mp_httpp h;
            mp_httpp_init(&h, 1 << 20);
            size_t at = 0, used, off, len;
            mp_httpp_step st;
            while ((st = mp_httpp_feed(&h, req + at, sizeof req - 1 - at, &used, &off, &len)) != MP_HTTPP_DONE &&
                   st != MP_HTTPP_ERROR && st != MP_HTTPP_MORE)
                body += len, at += used;
        }
        ns[r] = (now_ms() - t0) * 1e6 / 20000;
    }
    qsort(ns, 7, sizeof *ns, cmp_double);
    printf("\n| HTTP decoder | bytes | ns per request (median of 7) |\n|---|---|---|\n");
    printf("| a POST head with 7 fields, a chunked body | %zu | %.0f |\n", sizeof req - 1, ns[3]);
    if (!body) printf("(no body decoded)\n");
}

int main(int argc, char **argv)
{
    mp_params p;
    mp_params_init(&p);
    int runs = argc > 1 ? atoi(argv[1]) : RUNS;
    if (runs != RUNS) runs = RUNS;
    if (getenv("MESH_ONLY")) return mesh_table(getenv("MESH")), 0;
    if (getenv("HTTP_ONLY")) return http_table(), 0;
    printf("| layer | vertices | N | robots by part | validate ms | MAT ms | select ms | place ms | cells ms | total ms | max/min | within parts | efficiency |\n");
    printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (const char *const *f = th_corpus_files(); *f; f++) {
        mp_proto_layer *l = th_load(*f);
        if (!l) return 1;
        double t[6][RUNS];
        mp_result *keep = NULL;
        for (int r = 0; r < RUNS; r++) {
            mp_result *res;
            mp_error err;
            if (mp_partition(mp_proto_layer_view(l), &p, NULL, &res, &err) != MP_OK) {
                fprintf(stderr, "%s: %s: %s\n", *f, mp_code_name(err.code), err.msg);
                return 1;
            }
            t[0][r] = res->timing_ms.validate, t[1][r] = res->timing_ms.mat, t[2][r] = res->timing_ms.select;
            t[3][r] = res->timing_ms.place, t[4][r] = res->timing_ms.cells, t[5][r] = res->timing_ms.total;
            if (keep) mp_result_free(keep);
            keep = res;
        }
        char name[64];
        snprintf(name, sizeof name, "%s", *f);
        char *dot = strrchr(name, '.');
        if (dot) *dot = 0;
        char parts[64] = "";
        for (size_t q = 0; q < keep->nregions && strlen(parts) < 50; q++)
            snprintf(parts + strlen(parts), sizeof parts - strlen(parts), "%s%d", q ? "+" : "", keep->robots_by_region[q]);
        printf("| %s | %zu | %d | %s | %.2f | %.2f | %.2f | %.1f | %.1f | %.1f | %.4f | %.4f | %.3f |\n", name,
               keep->vertices, keep->robots, parts, median(t[0]), median(t[1]), median(t[2]), median(t[3]),
               median(t[4]), median(t[5]), keep->imbalance.max_over_min, keep->imbalance.within_regions,
               keep->imbalance.efficiency);
        fflush(stdout);
        mp_result_free(keep);
        mp_proto_layer_free(l);
    }
    if (!getenv("MESH_ONLY")) speed_table(), robots256_table(), count_table(), http_table();
    mesh_table(getenv("MESH"));
    return 0;
}
