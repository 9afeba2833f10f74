/*
 * test_cells.c - the GA's area-only cells against Sutherland-Hodgman
 * clipping and against the exact CGAL cells.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>
#include <stdlib.h>

#include "cells.h"
#include "helpers.h"
#include "rng.h"
#include "sample.h"

/* n random distinct samples of s. */
static void pick_sites(mp__rng *r, const mp__samples *s, size_t n, mp_pt *out)
{
    size_t idx[64];
    for (size_t k = 0; k < n; k++) {
        int again;
        do {
            idx[k] = mp__rng_below(r, s->n);
            again = 0;
            for (size_t j = 0; j < k; j++) again |= idx[j] == idx[k];
        } while (again);
        out[k] = s->pts[idx[k]];
    }
}

/* Layer, index, 1000 samples and an evaluator for nmax sites. */
typedef struct fixture {
    mp__layer *l;
    mp__bindex *bi;
    mp__samples *s;
    mp__cellarea *c;
} fixture;

static fixture setup(const char *file, size_t nmax)
{
    fixture f = {th_layer(file), NULL, NULL, NULL};
    mp_error err;
    assert_non_null(f.l);
    assert_int_equal(mp__bindex_build(f.l, &f.bi), MP_OK);
    assert_int_equal(mp__samples_build(f.l, 1000, 0, &f.s, &err), MP_OK);
    assert_int_equal(mp__cellarea_create(f.l, f.bi, nmax, &f.c), MP_OK);
    return f;
}

static void teardown(fixture *f)
{
    mp__cellarea_free(f->c);
    mp__samples_free(f->s);
    mp__bindex_free(f->bi);
    mp__layer_free(f->l);
}

static void fast_areas_match_clipping(void **state)
{
    (void)state;
    mp__rng r;
    mp__rng_seed(&r, 42);
    long fallbacks = 0, evals = 0;
    for (const char *const *f = th_corpus_files(); *f; f++) {
        fixture fx = setup(*f, 40);
        mp__layer *l = fx.l;
        mp__samples *s = fx.s;
        mp__cellarea *c = fx.c;
        for (int trial = 0; trial < 30; trial++) {
            size_t n = 2 + mp__rng_below(&r, 38);
            mp_pt sites[64];
            double fast[64], ref[64], sum = 0;
            pick_sites(&r, s, n, sites);
            fallbacks += mp__cellarea_eval(c, sites, n, fast);
            evals++;
            mp__cellarea_clip(c, sites, n, ref);
            for (size_t k = 0; k < n; k++) {
                if (fabs(fast[k] - ref[k]) > 1e-7 * l->area)
                    fail_msg("%s trial %d site %zu: fast %.12g, clipped %.12g", *f, trial, k, fast[k], ref[k]);
                sum += fast[k];
            }
            assert_true(fabs(sum - l->area) < 1e-7 * l->area);
        }
        teardown(&fx);
    }
    /* The fallback exists for rare degenerate cases, not as the main path. */
    assert_true(fallbacks * 20 < evals);
}

static void exact_cells_tile_the_layer(void **state)
{
    (void)state;
    const char *files[] = {"syn_annulus.json", "real_coupling_z050.json", "syn_two_squares.json", "syn_zbeam.json"};
    mp__rng r;
    mp__rng_seed(&r, 3);
    for (int f = 0; f < 4; f++) {
        fixture fx = setup(files[f], 12);
        mp__layer *l = fx.l;
        mp__cellarea *c = fx.c;
        mp_error err;
        mp_pt sites[12];
        double fast[12];
        mp_cell cells[12] = {{0}};
        pick_sites(&r, fx.s, 12, sites);
        mp__cellarea_eval(c, sites, 12, fast);
        assert_int_equal(mp__cells_exact(l, sites, 12, cells, &err), MP_OK);
        double sum = 0;
        for (int k = 0; k < 12; k++) {
            double a = 0; /* area from the returned polygons themselves */
            for (size_t p = 0; p < cells[k].npolys; p++)
                for (size_t q = 0; q < cells[k].polys[p].nrings; q++) {
                    const mp_cell_ring *ring = &cells[k].polys[p].rings[q];
                    for (size_t i = 0; i < ring->n; i++) {
                        const mp_pt *u = &ring->pts[i], *v = &ring->pts[(i + 1) % ring->n];
                        a += (u->x * v->y - v->x * u->y) / 2;
                    }
                }
            assert_true(fabs(a - cells[k].area) < 1e-9 * l->area);
            assert_true(fabs(fast[k] - cells[k].area) < 1e-7 * l->area);
            assert_int_equal(cells[k].connected, cells[k].npolys == 1);
            sum += cells[k].area;
            mp__cell_clear(&cells[k]);
        }
        assert_true(fabs(sum - l->area) < 1e-9 * l->area);
        teardown(&fx);
    }
}

static void disconnected_cell(void **state)
{
    (void)state;
    /* Both sites on the left square: the cell of the right-hand site takes
     * the right half of that square and the whole other square. */
    mp__layer *l = th_layer("syn_two_squares.json");
    mp_pt sites[2] = {{0, 20}, {40, 20}}; /* both on the left square */
    mp_cell cells[2] = {{0}};
    mp_error err;
    assert_int_equal(mp__cells_exact(l, sites, 2, cells, &err), MP_OK);
    assert_false(cells[1].connected); /* right half of the left square + the whole right square */
    assert_int_equal(cells[1].npolys, 2);
    assert_true(cells[0].connected);
    mp__cell_clear(&cells[0]);
    mp__cell_clear(&cells[1]);
    mp__layer_free(l);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(fast_areas_match_clipping),
                                       cmocka_unit_test(exact_cells_tile_the_layer),
                                       cmocka_unit_test(disconnected_cell)};
    return cmocka_run_group_tests_name("cells", tests, NULL, NULL);
}
