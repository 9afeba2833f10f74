/*
 * test_sample.c - boundary sampling: counts, spacing, positions.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>

#include "bindex.h"
#include "helpers.h"
#include "sample.h"

static void count_and_positions(void **state)
{
    (void)state;
    const char *files[] = {"syn_rect_100x20.json", "syn_annulus.json", "real_coupling_z050.json", "syn_two_squares.json"};
    for (size_t f = 0; f < 4; f++) {
        mp__layer *l = th_layer(files[f]);
        assert_non_null(l);
        mp__bindex *bi;
        assert_int_equal(mp__bindex_build(l, &bi), MP_OK);
        mp__samples *s;
        mp_error err;
        assert_int_equal(mp__samples_build(l, 1000, 0, &s, &err), MP_OK);
        assert_int_equal(s->n, 1000);
        for (size_t k = 0; k < l->nrings; k++) {
            size_t m = s->ring_off[k + 1] - s->ring_off[k];
            assert_true(m >= MP_MIN_RING_SAMPLES);
            for (size_t i = s->ring_off[k]; i < s->ring_off[k + 1]; i++) {
                assert_int_equal(s->ring[i], k);
                assert_true(mp__bindex_dist(bi, s->pts[i]) < 1e-9);   /* on the boundary */
                if (i > s->ring_off[k]) /* equal arc-length steps */
                    assert_true(fabs(s->s[i] - s->s[i - 1] - s->perim[k] / (double)m) < 1e-9 * s->perim[k]);
            }
        }
        mp__samples_free(s);
        mp__bindex_free(bi);
        mp__layer_free(l);
    }
}

static void spacing_and_minimum(void **state)
{
    (void)state;
    mp__layer *l = th_layer("syn_rect_100x20.json"); /* perimeter 240 mm */
    mp__samples *s;
    mp_error err;
    assert_int_equal(mp__samples_build(l, 0, 0.5, &s, &err), MP_OK);
    assert_int_equal(s->n, 480);
    mp__samples_free(s);
    assert_int_equal(mp__samples_build(l, 0, 1000, &s, &err), MP_OK);
    assert_int_equal(s->n, MP_MIN_RING_SAMPLES);
    mp__samples_free(s);
    assert_int_equal(mp__samples_build(l, 0, 1e-6, &s, &err), MP_ETOOLARGE);
    mp__layer_free(l);
    /* coupling: 10 rings, small holes still get 8 samples each */
    l = th_layer("real_coupling_z050.json");
    assert_int_equal(mp__samples_build(l, 16, 0, &s, &err), MP_OK);
    assert_int_equal(s->n, 8 * l->nrings);
    mp__samples_free(s);
    mp__layer_free(l);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(count_and_positions), cmocka_unit_test(spacing_and_minimum)};
    return cmocka_run_group_tests_name("sample", tests, NULL, NULL);
}
