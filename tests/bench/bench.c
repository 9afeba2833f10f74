/*
 * bench.c - `make bench`: every corpus layer with the default parameters,
 * five runs each; prints the median time of each stage and the result
 * (a Markdown table, pasted into README.md).  Then the robot count alone
 * (MAT, graph and selection) at 2000 samples on the corpus and the tests'
 * own layers: the stage that decides N, timed on its own.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "helpers.h"
#include "medialpart.h"

#define RUNS 5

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
            printf("| %s | %s | | | | |\n", label, mp_code_name(err.code));
            mp_proto_layer_free(l);
            return 0;
        }
        mat[r] = res->timing_ms.mat, sel[r] = res->timing_ms.select, both[r] = mat[r] + sel[r];
        if (keep) mp_result_free(keep);
        keep = res;
    }
    char margin[32] = "none";
    if (isfinite(keep->stop_margin)) snprintf(margin, sizeof margin, "%.4f", keep->stop_margin);
    printf("| %s | %zu | %d | %.2f | %.2f | %.2f | %s |%s\n", label, keep->mat_vertices, keep->robots, median(mat),
           median(sel), median(both), margin, keep->slender ? " slender" : "");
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

int main(int argc, char **argv)
{
    mp_params p;
    mp_params_init(&p);
    int runs = argc > 1 ? atoi(argv[1]) : RUNS;
    if (runs != RUNS) runs = RUNS;
    printf("| layer | vertices | samples | MAT V | N | validate ms | MAT ms | select ms | place ms | cells ms | total ms | max/min | cv |\n");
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
        printf("| %s | %zu | %zu | %zu | %d | %.2f | %.2f | %.2f | %.1f | %.1f | %.1f | %.4f | %.4f |\n", name,
               keep->vertices, keep->samples, keep->mat_vertices, keep->robots, median(t[0]), median(t[1]),
               median(t[2]), median(t[3]), median(t[4]), median(t[5]), keep->imbalance.max_over_min,
               keep->imbalance.cv);
        fflush(stdout);
        mp_result_free(keep);
        mp_proto_layer_free(l);
    }
    count_table();
    return 0;
}
