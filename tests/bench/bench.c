/*
 * bench.c - `make bench`: every corpus layer with the default parameters,
 * five runs each; prints the median time of each stage and the result
 * (a Markdown table, pasted into README.md).
 */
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
    return 0;
}
