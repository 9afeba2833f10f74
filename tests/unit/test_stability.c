/*
 * test_stability.c - the robot count is a property of the layer's shape.
 *
 * For every layer the tests own (tests/data/layers) and every layer of the
 * shared corpus when it is present, N is computed for the same shape
 * presented in other ways: 800 ... 2000 boundary samples, the equivalent
 * spacings, each ring listed from a third of the way round, in the other
 * direction, moved far away, and turned by 37 degrees.  The layers listed
 * in tests/data/stability.txt with a count must give that count every
 * time; at least MIN_STABLE of all layers must be stable; a table of every
 * layer is printed.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "errors.h"
#include "helpers.h"
#include "mat.h"
#include "select.h"

#define MIN_STABLE 0.95
#define EXPECT_FILE "tests/data/stability.txt"

/* MP_STABILITY_PRUNE=DEGREES measures another prune angle (the README's
 * table of candidate rules): the table and the share are printed, nothing
 * is asserted. */
static double prune = 10;
static int measuring;

enum { AS_IS, ROTATE_START, REVERSE, TRANSLATE, TURN };

/* A copy of a layer's input with every ring changed by `how`. */
typedef struct copy {
    mp_pt *pts;
    mp_ring_in *rings;
    mp_polygon_in *polys;
    mp_layer_in in;
} copy;

static copy transform(const mp_layer_in *src, int how)
{
    copy o;
    size_t np = 0, nr = 0;
    for (size_t p = 0; p < src->npolys; p++)
        for (size_t r = 0; r < src->polys[p].nrings; r++) np += src->polys[p].rings[r].n, nr++;
    o.pts = malloc(sizeof *o.pts * np);
    o.rings = malloc(sizeof *o.rings * nr);
    o.polys = malloc(sizeof *o.polys * src->npolys);
    double c = cos(37 * MP_PI / 180), s = sin(37 * MP_PI / 180);
    size_t ip = 0, ir = 0;
    for (size_t p = 0; p < src->npolys; p++) {
        o.polys[p] = (mp_polygon_in){o.rings + ir, src->polys[p].nrings};
        for (size_t r = 0; r < src->polys[p].nrings; r++, ir++) {
            const mp_ring_in *R = &src->polys[p].rings[r];
            size_t n = R->n;
            if (n > 1 && R->pts[0].x == R->pts[n - 1].x && R->pts[0].y == R->pts[n - 1].y) n--;
            for (size_t i = 0; i < n; i++) {
                size_t j = how == ROTATE_START ? (i + n / 3) % n : how == REVERSE ? n - 1 - i : i;
                mp_pt q = R->pts[j];
                if (how == TRANSLATE) q = (mp_pt){q.x + 12345.5, q.y - 9876.25};
                if (how == TURN) q = (mp_pt){c * q.x - s * q.y, s * q.x + c * q.y};
                o.pts[ip + i] = q;
            }
            o.rings[ir] = (mp_ring_in){o.pts + ip, n};
            ip += n;
        }
    }
    o.in = (mp_layer_in){o.polys, src->npolys, 0, 0};
    return o;
}

static void copy_free(copy *o)
{
    free(o->pts);
    free(o->rings);
    free(o->polys);
}

/* N at alpha 0.2 with `samples` samples (or `spacing` mm); -code on error. */
static int robots(const mp_layer_in *in, size_t samples, double spacing)
{
    mp__layer *l;
    mp__bindex *bi = NULL;
    mp__samples *s = NULL;
    mp__mat *m = NULL;
    mp__selection sel;
    mp_error err;
    int n, rc = mp__layer_build(in, &l, &err);
    if (rc != MP_OK) return -rc;
    if ((rc = mp__bindex_build(l, &bi)) == MP_OK && (rc = mp__samples_build(l, samples, spacing, &s, &err)) == MP_OK &&
        (rc = mp__mat_build(l, bi, s, prune, NULL, &m, &err)) == MP_OK &&
        (rc = mp__select(m, l->centroid, 0.2, 0, 1, NULL, &sel, &err)) == MP_OK) {
        n = sel.robots;
        mp__selection_clear(&sel);
    } else {
        n = -rc;
    }
    mp__mat_free(m);
    mp__samples_free(s);
    mp__bindex_free(bi);
    mp__layer_free(l);
    return n;
}

static double perimeter(const mp_layer_in *in)
{
    double P = 0;
    for (size_t p = 0; p < in->npolys; p++)
        for (size_t r = 0; r < in->polys[p].nrings; r++) {
            const mp_ring_in *R = &in->polys[p].rings[r];
            for (size_t i = 0; i < R->n; i++)
                P += hypot(R->pts[(i + 1) % R->n].x - R->pts[i].x, R->pts[(i + 1) % R->n].y - R->pts[i].y);
        }
    return P;
}

#define NVAR 11
static const char *const var_names[NVAR] = {"s1000", "s800",    "s1200",   "s1600",     "s2000", "h1000",
                                            "h1500", "rotated", "reversed", "translated", "turned"};

/* The counts of one layer under every variant. */
static void variants(const mp_layer_in *in, int *n)
{
    const size_t S[] = {1000, 800, 1200, 1600, 2000};
    for (int k = 0; k < 5; k++) n[k] = robots(in, S[k], 0);
    double P = perimeter(in);
    n[5] = robots(in, 1000, P / 1000);
    n[6] = robots(in, 1000, P / 1500);
    for (int how = ROTATE_START; how <= TURN; how++) {
        copy o = transform(in, how);
        n[7 + how - ROTATE_START] = robots(&o.in, 1000, 0);
        copy_free(&o);
    }
}

/* The expected count of a layer from EXPECT_FILE: N, 0 when listed as
 * unstable, -1 when not listed. */
static int expected(const char *name)
{
    FILE *f = fopen(EXPECT_FILE, "r");
    char line[512], key[256], val[64];
    int n = -1;
    if (!f) fail_msg("cannot open %s (run the tests from the repository's top folder)", EXPECT_FILE);
    while (n < 0 && fgets(line, sizeof line, f))
        if (line[0] != '#' && sscanf(line, "%255s %63s", key, val) == 2 && !strcmp(key, name))
            n = strcmp(val, "unstable") ? atoi(val) : 0;
    fclose(f);
    return n;
}

static void one_layer(const char *label, const char *path, int *stable, int *total, int *broken)
{
    mp_proto_layer *pl = th_load(path);
    if (!pl) fail_msg("%s: cannot load", path);
    int n[NVAR], same = 1;
    variants(mp_proto_layer_view(pl), n);
    if (n[0] < 0) { /* an error case (too_thin and the like): other tests check it */
        printf("| %-26s | %s | | |\n", label, mp_code_name(-n[0]));
        mp_proto_layer_free(pl);
        return;
    }
    for (int k = 1; k < NVAR; k++) same &= n[k] == n[0];
    int want = expected(label);
    printf("| %-26s | %4d | %-8s |", label, n[0], same ? "stable" : "UNSTABLE");
    for (int k = 1; k < NVAR; k++)
        if (n[k] != n[0]) printf(" %s %d", var_names[k], n[k]);
    printf(" |\n");
    if (want > 0 && (!same || n[0] != want)) {
        printf("  ^ expected %d on every variant (%s)\n", want, EXPECT_FILE);
        (*broken)++;
    }
    *stable += same;
    (*total)++;
    mp_proto_layer_free(pl);
}

static void counts_do_not_depend_on_presentation(void **state)
{
    (void)state;
    int stable = 0, total = 0, broken = 0;
    printf("| layer | N | | variants that differ |\n|---|---|---|---|\n");
    for (const char *const *f = th_owned_files(); *f; f++) one_layer(*f, th_owned(*f), &stable, &total, &broken);
    for (const char *const *f = th_corpus_files(); *f; f++) {
        char label[300];
        snprintf(label, sizeof label, "corpus/%s", *f);
        one_layer(label, *f, &stable, &total, &broken);
    }
    printf("stable on %d of %d layers (%.1f %%), prune angle %g degrees\n", stable, total, 100.0 * stable / total,
           prune);
    if (measuring) return;
    if (broken) fail_msg("%d layers listed as stable in %s changed", broken, EXPECT_FILE);
    assert_true(stable >= MIN_STABLE * total);
}

int main(void)
{
    const char *angle = getenv("MP_STABILITY_PRUNE");
    if (angle && *angle) prune = atof(angle), measuring = 1;
    const struct CMUnitTest tests[] = {cmocka_unit_test(counts_do_not_depend_on_presentation)};
    return cmocka_run_group_tests_name("stability", tests, NULL, NULL);
}
