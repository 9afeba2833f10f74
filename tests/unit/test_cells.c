/*
 * test_cells.c - the robots' cells: faces that tile the layer, one
 * connected cell per robot inside one part, a robot for every part, the
 * islands, the exact balance, and the objective being the cells returned.
 * Runs on every layer the tests own and, when it is there, on every layer
 * of the shared corpus.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bindex.h"
#include "check.h"
#include "faces.h"
#include "incident.h"
#include "helpers.h"
#include "medialpart.h"
#include "sample.h"

/* Every layer: the owned ones (paths), then the corpus ones (names). */
static const char **all_layers(size_t *n)
{
    static const char *list[256];
    static char owned[128][300];
    size_t k = 0;
    for (const char *const *f = th_owned_files(); *f && k < 128; f++) {
        snprintf(owned[k], sizeof owned[k], "%s", th_owned(*f));
        list[k] = owned[k];
        k++;
    }
    for (const char *const *f = th_corpus_files(); *f && k < 255; f++) list[k++] = *f;
    list[k] = NULL;
    *n = k;
    return list;
}

static int present(const char *file)
{
    return th_exists(file);
}

/* The result for a layer; NULL for one too thin for the robots it asks
 * (MP_ETHIN, or MP_EGEOM saying so: documented answers). */
static mp_result *run(const char *file, const mp_params *p)
{
    mp_proto_layer *pl = th_load(file);
    assert_non_null(pl);
    mp_result *r = NULL;
    mp_error err;
    int rc = mp_partition(mp_proto_layer_view(pl), p, NULL, &r, &err);
    mp_proto_layer_free(pl);
    if (rc == MP_ETHIN || (rc == MP_EGEOM && strstr(err.msg, "too thin"))) {
        fprintf(stderr, "  %s: %s (%s)\n", file, mp_code_name(rc), err.msg);
        return NULL;
    }
    if (rc != MP_OK) fail_msg("%s: %s", file, err.msg);
    return r;
}

/* Light search: the cells' guarantees do not depend on it. */
static void light(mp_params *p)
{
    mp_params_init(p);
    p->population = 16;
    p->generations = 8;
    p->refine = 0;
}

static void faces_tile_the_layer(void **state)
{
    (void)state;
    size_t n;
    const char **files = all_layers(&n);
    for (size_t f = 0; f < n; f++) {
        mp__layer *l = th_layer(files[f]);
        assert_non_null(l);
        mp__bindex *bi;
        mp__samples *s;
        mp__faces *fc;
        mp_error err;
        assert_int_equal(mp__bindex_build(l, &bi), MP_OK);
        assert_int_equal(mp__samples_build(l, 400, 0, &s, &err), MP_OK);
        int rc = mp__faces_build(l, bi, s, l->area / 500, &fc, &err);
        if (rc != MP_OK) fail_msg("%s: %s", files[f], err.msg);
        double sum = 0;
        for (size_t i = 0; i < mp__faces_count(fc); i++) {
            assert_true(mp__faces_area(fc, i) > 0);
            sum += mp__faces_area(fc, i);
        }
        if (!(fabs(sum - l->area) <= 1e-9 * l->area)) fail_msg("%s: faces %.9g, layer %.9g", files[f], sum, l->area);
        mp__faces_free(fc);
        mp__samples_free(s);
        mp__bindex_free(bi);
        mp__layer_free(l);
    }
}

/* Samples evenly spaced about a corner put the bisector of the two beside
 * it exactly through the corner; rounding must not let that ridge slip
 * between the two edges (seen on a grid of 1000 squares: a face with no
 * boundary and a negative area; a 10 mm square at (20, 20) with 38
 * samples does it too).  Squares on a grid, many counts. */
static void ridges_through_corners(void **state)
{
    (void)state;
    int bad = 0, runs = 0;
    for (int gx = 0; gx < 4; gx++)
        for (int gy = 0; gy < 4; gy++)
            for (size_t per = 8; per <= 60; per += 2) {
                double x = 20.0 * gx, y = 20.0 * gy;
                double xy[8] = {x, y, x + 10, y, x + 10, y + 10, x, y + 10};
                mp__layer *l = th_ring_layer(xy, 4);
                assert_non_null(l);
                mp__bindex *bi;
                mp__samples *s;
                mp__faces *fc = NULL;
                mp_error err;
                assert_int_equal(mp__bindex_build(l, &bi), MP_OK);
                assert_int_equal(mp__samples_build(l, per, 0, &s, &err), MP_OK);
                if (mp__faces_build(l, bi, s, l->area / 40, &fc, &err) != MP_OK) {
                    fprintf(stderr, "  square at (%g, %g), %zu samples: %s\n", x, y, per, err.msg);
                    bad++;
                } else {
                    double sum = 0;
                    for (size_t i = 0; i < mp__faces_count(fc); i++) sum += mp__faces_area(fc, i);
                    if (!(fabs(sum - 100) <= 1e-9 * 100)) bad++;
                }
                runs++;
                mp__faces_free(fc);
                mp__samples_free(s);
                mp__bindex_free(bi);
                mp__layer_free(l);
            }
    if (bad) fail_msg("%d of %d squares", bad, runs);
}

/* The part (polygon index) that holds boundary point p of l. */
static size_t part_of_site(const mp__layer *l, const mp_site *s)
{
    return l->ring_poly[s->ring];
}

static void one_connected_cell_per_robot_and_a_robot_per_part(void **state)
{
    (void)state;
    size_t n, split = 0, cells = 0;
    const char **files = all_layers(&n);
    mp_params p;
    light(&p);
    for (size_t f = 0; f < n; f++) {
        mp_result *r = run(files[f], &p);
        if (!r) continue;
        mp__layer *l = th_layer(files[f]);
        double sum = 0;
        assert_int_equal(r->nregions, l->npolys);
        if (!(r->imbalance.efficiency > 0 && r->imbalance.efficiency <= 1 + 1e-12)) /* (the corpus targets: cells_test.py) */
            fail_msg("%s: efficiency %.3f", files[f], r->imbalance.efficiency);
        int total = 0;
        for (size_t q = 0; q < r->nregions; q++) total += r->robots_by_region[q];
        assert_int_equal(total, r->robots);
        for (int k = 0; k < r->robots; k++) {
            const mp_cell *c = &r->cells[k];
            cells++;
            if (c->npolys != 1 || !c->connected) {
                split++;
                fprintf(stderr, "  %s: cell %d in %zu pieces\n", files[f], k, c->npolys);
            }
            assert_int_equal(c->region, part_of_site(l, &r->sites[k]));
            assert_true(r->robots_by_region[c->region] >= 1);
            double own = c->area;
            for (size_t i = 0; i < c->nislands; i++) {
                assert_int_equal(r->robots_by_region[c->islands[i].region], 0); /* islands: parts with no robot */
                own -= c->islands[i].area;
            }
            if (!(own > 0)) fail_msg("%s: cell %d has area %g", files[f], k, own);
            sum += c->area;
        }
        if (!(fabs(sum - r->area) <= 1e-7 * r->area)) fail_msg("%s: cells %.9g, layer %.9g", files[f], sum, r->area);
        mp__layer_free(l);
        mp_result_free(r);
    }
    fprintf(stderr, "  %zu layers, %zu cells, %zu split\n", n, cells, split);
    assert_int_equal(split, 0);
}

/* Three squares: 60 %, 39.5 % and 0.5 % of the area, 5 robots: the first
 * two get 3 and 2, the third rides as an island with a robot of the part
 * whose robots have room for it (by load: the middle square's, although
 * the big one is nearer), and every robot then prints 1/5 of the layer. */
static void small_parts_are_islands(void **state)
{
    (void)state;
    static const double big[] = {0, 0, 60, 0, 60, 50, 0, 50};
    static const double mid[] = {80, 0, 127.4, 0, 127.4, 41.6, 80, 41.6};
    static const double tiny[] = {0, 70, 5, 70, 5, 75, 0, 75};
    mp_pt pts[3][4];
    const double *xy[] = {big, mid, tiny};
    mp_ring_in ring[3];
    mp_polygon_in poly[3];
    for (int q = 0; q < 3; q++) {
        for (int i = 0; i < 4; i++) pts[q][i] = (mp_pt){xy[q][2 * i], xy[q][2 * i + 1]};
        ring[q] = (mp_ring_in){pts[q], 4};
        poly[q] = (mp_polygon_in){&ring[q], 1};
    }
    mp_layer_in in = {poly, 3, 0, 0};
    mp_params p;
    light(&p);
    p.robots = 5;
    mp_result *r = NULL;
    mp_error err;
    assert_int_equal(mp_partition(&in, &p, NULL, &r, &err), MP_OK);
    assert_int_equal(r->robots, 5);
    assert_int_equal(r->robots_from_selection, 5);
    assert_int_equal(r->robots_by_region[0], 3);
    assert_int_equal(r->robots_by_region[1], 2);
    assert_int_equal(r->robots_by_region[2], 0);
    size_t islands = 0;
    for (int k = 0; k < r->robots; k++) {
        const mp_cell *c = &r->cells[k];
        for (size_t i = 0; i < c->nislands; i++) {
            islands++;
            assert_int_equal(c->islands[i].region, 2);
            assert_true(fabs(c->islands[i].area - 25) < 1e-9);
            assert_int_equal(c->region, 1);
        }
    }
    assert_int_equal(islands, 1);
    if (!(r->imbalance.efficiency >= 0.99)) fail_msg("efficiency %.4f", r->imbalance.efficiency);
    mp_result_free(r);

    p.robots = 1; /* fewer robots than parts: N is kept, the other parts ride */
    assert_int_equal(mp_partition(&in, &p, NULL, &r, &err), MP_OK);
    assert_int_equal(r->robots, 1);
    assert_int_equal(r->robots_by_region[0], 1);
    assert_int_equal(r->cells[0].nislands, 2);
    assert_true(fabs(r->imbalance.efficiency - 1) < 1e-9);
    mp_result_free(r);

    p.robots = 2; /* two similar parts get a robot each (the paper's example) */
    mp_pt twin[4] = {{80, 0}, {140, 0}, {140, 50}, {80, 50}};
    ring[1] = (mp_ring_in){twin, 4};
    in.npolys = 2;
    assert_int_equal(mp_partition(&in, &p, NULL, &r, &err), MP_OK);
    assert_int_equal(r->robots_by_region[0], 1);
    assert_int_equal(r->robots_by_region[1], 1);
    mp_result_free(r);
}

/* The exact mode: within a part, max/min <= 1.01 (the figure, for
 * layers with up to 64 robots), the weights and iterations reported,
 * cells still connected. */
static void exact_balance(void **state)
{
    (void)state;
    const char *owned[] = {"letter_E.json", "gear20.json", "plate_4holes.json", "crescent.json", "hex_nut.json"};
    const char *corpus[] = {"real_dragon_x050.json", "paper/horse.json", "paper/benchy.json", "syn_plus.json"};
    mp_params p;
    mp_params_init(&p);
    p.balance = MP_BALANCE_EXACT;
    for (size_t f = 0; f < 9; f++) {
        const char *file = f < 5 ? th_owned(owned[f]) : corpus[f - 5];
        if (f >= 5 && !present(file)) continue;
        mp_result *r = run(file, &p);
        if (r->robots > 1) {
            if (!(r->imbalance.within_regions <= 1.01))
                fail_msg("%s: %d robots, max/min %.4f", file, r->robots, r->imbalance.within_regions);
            int weighted = 0;
            for (int k = 0; k < r->robots; k++) {
                assert_int_equal(r->cells[k].npolys, 1);
                weighted |= r->cells[k].weight != 0;
            }
            assert_true(weighted || r->balance_iterations == 0);
        }
        fprintf(stderr, "  %s: %d robots, max/min %.4f, %d iterations\n", file, r->robots, r->imbalance.max_over_min,
                r->balance_iterations);
        mp_result_free(r);
    }
}

/* In ga mode the cells returned are the plain Voronoi cells of the sites
 * (weights 0) and the reported objective is theirs. */
static void objective_is_the_cells_returned(void **state)
{
    (void)state;
    const char *owned[] = {"letter_E.json", "bean.json", "plate_hole.json"};
    mp_params p;
    light(&p);
    p.balance = MP_BALANCE_GA;
    for (size_t f = 0; f < 3; f++) {
        mp_result *r = run(th_owned(owned[f]), &p);
        double mean = 0, v = 0;
        for (int k = 0; k < r->robots; k++) mean += r->cells[k].area / r->robots;
        for (int k = 0; k < r->robots; k++) v += (r->cells[k].area - mean) * (r->cells[k].area - mean);
        double cells = r->robots * v;
        for (int k = 0; k < r->robots; k++) assert_true(r->cells[k].weight == 0);
        assert_true(fabs(r->imbalance.objective - cells) <= 1e-9 * fmax(cells, 1) + 1e-9);
        mp_result_free(r);
    }
}

/* A right isosceles triangle (the section of CGAL's tetrahedron.off that
 * once failed with faces of negative area): answered, with exact cells,
 * whether the GA's faces could be built on it or the placement fell back
 * to even sites (search.placement). */
static void right_triangle_is_answered(void **state)
{
    (void)state;
    mp_pt pts[3] = {{0, 0}, {75, 0}, {0, 75}};
    mp_ring_in ring = {pts, 3};
    mp_polygon_in poly = {&ring, 1};
    mp_layer_in in = {&poly, 1, 0, 0};
    for (int robots = 0; robots <= 5; robots += 5) {
        mp_params p;
        mp_params_init(&p);
        p.robots = robots;
        mp_result *r = NULL;
        mp_error err;
        if (mp_partition(&in, &p, NULL, &r, &err) != MP_OK) fail_msg("%d robots: %s", robots, err.msg);
        assert_true(r->search.placement && (!strcmp(r->search.placement, "ga") || !strcmp(r->search.placement, "even")));
        assert_true(fabs(r->area - 2812.5) < 1e-9);
        if (!(r->imbalance.within_regions <= 1.01)) fail_msg("%d robots: max/min %.4f", r->robots, r->imbalance.within_regions);
        mp_result_free(r);
    }
}

/* The invariants check passes a real result and fails each kind of
 * broken one with MP_EINTERNAL; the incident file holds the layer. */
static void invariants_are_checked(void **state)
{
    (void)state;
    const char *file = th_owned("plate_hole.json");
    mp_params p;
    light(&p);
    mp_result *r = run(file, &p);
    mp__layer *l = th_layer(file);
    mp_error err;
    assert_int_equal(mp__check_result(l, &p, r, &err), MP_OK);
    int n = r->robots;
    r->robots_by_region[0]++; /* robots by part do not add up */
    assert_int_equal(mp__check_result(l, &p, r, &err), MP_EINTERNAL);
    assert_non_null(strstr(err.msg, "robots by region"));
    r->robots_by_region[0]--;
    double a = r->cells[0].area; /* a cell's work is not its polygons' */
    r->cells[0].area *= 1.01;
    assert_int_equal(mp__check_result(l, &p, r, &err), MP_EINTERNAL);
    r->cells[0].area = a;
    mp_site s = r->sites[1]; /* a site far from its cell that says it holds it */
    r->sites[1] = r->sites[n - 1];
    r->cells[1].site_inside = 1;
    if (mp__check_result(l, &p, r, &err) != MP_EINTERNAL || !strstr(err.msg, "site"))
        fail_msg("a misplaced site passed: %s", err.msg);
    r->sites[1] = s;
    mp_params q = p; /* --robots N not kept */
    q.robots = n + 1;
    assert_int_equal(mp__check_result(l, &q, r, &err), MP_EINTERNAL);
    assert_int_equal(mp__check_result(l, &p, r, &err), MP_OK);

    mp_proto_layer *pl = th_load(file); /* the incident file */
    err.code = MP_EINTERNAL;
    snprintf(err.msg, sizeof err.msg, "a test");
    mp_proto_incident(mp_proto_layer_view(pl), &p, &err);
    const char *at = strstr(err.msg, "saved to ");
    assert_non_null(at);
    char path[256];
    assert_int_equal(sscanf(at + 9, "%255s", path), 1);
    mp_proto_layer *back = th_load(path);
    assert_non_null(back);
    assert_int_equal(mp_proto_layer_view(back)->polys[0].nrings, mp_proto_layer_view(pl)->polys[0].nrings);
    remove(path);
    err.code = MP_EGEOM; /* other codes: nothing saved, message unchanged */
    snprintf(err.msg, sizeof err.msg, "unchanged");
    mp_proto_incident(mp_proto_layer_view(pl), &p, &err);
    assert_string_equal(err.msg, "unchanged");
    mp_proto_layer_free(back), mp_proto_layer_free(pl);
    mp__layer_free(l);
    mp_result_free(r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(faces_tile_the_layer),
        cmocka_unit_test(ridges_through_corners),
        cmocka_unit_test(one_connected_cell_per_robot_and_a_robot_per_part),
        cmocka_unit_test(small_parts_are_islands),
        cmocka_unit_test(exact_balance),
        cmocka_unit_test(objective_is_the_cells_returned),
        cmocka_unit_test(invariants_are_checked),
        cmocka_unit_test(right_triangle_is_answered),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
