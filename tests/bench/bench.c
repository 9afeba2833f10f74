/*
 * bench.c - `make bench`: every corpus layer with the default parameters,
 * five runs each; prints the median time of each stage and the result
 * (a Markdown table, pasted into README.md).  Then the compact layers at
 * the settings of the Python reference (2000 samples, population 60, 50
 * generations), and the robot count alone (MAT, graph and selection) at
 * 2000 samples on the corpus and the tests' own layers: the stage that
 * decides N, timed on its own.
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
                if (res->robots > 15 || res->nparts > 1) break; /* not compact: skipped */
            }
            if (keep && keep->robots <= 15 && keep->nparts == 1) {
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

int main(int argc, char **argv)
{
    mp_params p;
    mp_params_init(&p);
    int runs = argc > 1 ? atoi(argv[1]) : RUNS;
    if (runs != RUNS) runs = RUNS;
    printf("| layer | vertices | N | robots by part | validate ms | MAT ms | select ms | place ms | cells ms | total ms | max/min | within parts | split cells |\n");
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
        for (size_t q = 0; q < keep->nparts && strlen(parts) < 50; q++)
            snprintf(parts + strlen(parts), sizeof parts - strlen(parts), "%s%d", q ? "+" : "", keep->robots_by_part[q]);
        int split = 0;
        for (int k = 0; k < keep->robots; k++) split += !keep->cells[k].connected || keep->cells[k].npolys != 1;
        printf("| %s | %zu | %d | %s | %.2f | %.2f | %.2f | %.1f | %.1f | %.1f | %.4f | %.4f | %d |\n", name,
               keep->vertices, keep->robots, parts, median(t[0]), median(t[1]), median(t[2]), median(t[3]),
               median(t[4]), median(t[5]), keep->imbalance.max_over_min, keep->imbalance.within_parts, split);
        fflush(stdout);
        mp_result_free(keep);
        mp_proto_layer_free(l);
    }
    speed_table();
    count_table();
    return 0;
}
