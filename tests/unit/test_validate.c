/*
 * test_validate.c - every bad-input case gets its own code and a message
 * naming where; good input is normalised.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>
#include <string.h>

#include "helpers.h"
#include "validate.h"

/* Builds a layer from rings given as flat coordinate lists. */
static int build(const double *const *rings, const size_t *n, size_t nrings, const size_t *poly_rings,
                 size_t npolys, mp__layer **out, mp_error *err)
{
    mp_pt pts[64][64];
    mp_ring_in r[16];
    mp_polygon_in p[8];
    for (size_t k = 0; k < nrings; k++) {
        for (size_t i = 0; i < n[k]; i++) pts[k][i] = (mp_pt){rings[k][2 * i], rings[k][2 * i + 1]};
        r[k] = (mp_ring_in){pts[k], n[k]};
    }
    size_t at = 0;
    for (size_t q = 0; q < npolys; q++) {
        p[q] = (mp_polygon_in){r + at, poly_rings[q]};
        at += poly_rings[q];
    }
    mp_layer_in in = {p, npolys, 0, 0};
    return mp__layer_build(&in, out, err);
}

static int one_ring(const double *xy, size_t n, mp_error *err)
{
    mp__layer *l = NULL;
    size_t one = 1;
    int rc = build(&xy, &n, 1, &one, 1, &l, err);
    mp__layer_free(l);
    return rc;
}

static void square_is_normalised(void **state)
{
    (void)state;
    const double cw[] = {0, 0, 0, 10, 10, 10, 10, 0, 0, 0}; /* clockwise, closed */
    const double *r = cw;
    size_t n = 5, one = 1;
    mp__layer *l = NULL;
    mp_error err;
    assert_int_equal(build(&r, &n, 1, &one, 1, &l, &err), MP_OK);
    assert_int_equal(l->npts, 4);                      /* closing point dropped */
    assert_true(mp__ring_area(l, 0) > 0);              /* now counter-clockwise */
    assert_true(fabs(l->area - 100) < 1e-12);
    mp__layer_free(l);
    const double open[] = {0, 0, 10, 0, 10, 10, 10, 10, 0, 10}; /* repeated vertex, not closed */
    r = open;
    assert_int_equal(build(&r, &n, 1, &one, 1, &l, &err), MP_OK);
    assert_int_equal(l->npts, 4);
    mp__layer_free(l);
}

static void non_finite(void **state)
{
    (void)state;
    const double xy[] = {0, 0, 10, 0, NAN, 10, 0, 10};
    mp_error err;
    assert_int_equal(one_ring(xy, 4, &err), MP_ENONFINITE);
    assert_non_null(strstr(err.msg, "ring 0 vertex 2"));
    const double inf[] = {0, 0, 10, 0, 10, INFINITY, 0, 10};
    assert_int_equal(one_ring(inf, 4, &err), MP_ENONFINITE);
}

static void out_of_range(void **state)
{
    (void)state;
    const double xy[] = {0, 0, 1e8, 0, 10, 10};
    mp_error err;
    assert_int_equal(one_ring(xy, 3, &err), MP_ERANGE);
    assert_non_null(strstr(err.msg, "vertex 1"));
}

static void too_few_vertices(void **state)
{
    (void)state;
    const double xy[] = {0, 0, 10, 0, 10, 0, 0, 0};
    mp_error err;
    assert_int_equal(one_ring(xy, 4, &err), MP_EFEWVERTS);
    assert_non_null(strstr(err.msg, "ring 0 has 2 distinct vertices"));
}

static void zero_area(void **state)
{
    (void)state;
    const double xy[] = {0, 0, 5, 5, 10, 10};
    mp_error err;
    assert_int_equal(one_ring(xy, 3, &err), MP_EZEROAREA);
    assert_non_null(strstr(err.msg, "ring 0"));
}

static void self_intersection(void **state)
{
    (void)state;
    const double bowtie[] = {0, 0, 10, 10, 10, 0, 0, 10};
    mp_error err;
    assert_int_equal(one_ring(bowtie, 4, &err), MP_ESELFX);
    assert_non_null(strstr(err.msg, "ring 0 self-intersects near (5, 5)"));
    const double spike[] = {0, 0, 10, 0, 10, 10, 10, 20, 10, 5, 0, 10}; /* folds back along x = 10 */
    assert_int_equal(one_ring(spike, 6, &err), MP_ESELFX);
    const double touch[] = {0, 0, 10, 0, 5, 5, 10, 10, 0, 10, 5, 5}; /* touches itself at (5, 5) */
    assert_int_equal(one_ring(touch, 6, &err), MP_ESELFX);
}

static void holes(void **state)
{
    (void)state;
    const double outer[] = {0, 0, 100, 0, 100, 100, 0, 100};
    const double inside[] = {10, 10, 20, 10, 20, 20, 10, 20};
    const double outside[] = {110, 10, 120, 10, 120, 20, 110, 20};
    const double crossing[] = {90, 10, 110, 10, 110, 20, 90, 20};
    const double in_hole[] = {12, 12, 18, 12, 18, 18, 12, 18};
    const double touching[] = {0, 50, 10, 40, 10, 60};
    size_t n[] = {4, 4, 4}, two = 2, three = 3;
    mp__layer *l = NULL;
    mp_error err;
    const double *ok[] = {outer, inside};
    assert_int_equal(build(ok, n, 2, &two, 1, &l, &err), MP_OK);
    assert_true(fabs(l->area - 9900) < 1e-9);
    assert_true(mp__ring_area(l, 1) < 0); /* hole clockwise */
    mp__layer_free(l);
    const double *out[] = {outer, outside};
    assert_int_equal(build(out, n, 2, &two, 1, &l, &err), MP_EHOLEOUT);
    assert_non_null(strstr(err.msg, "hole ring 1"));
    const double *cross[] = {outer, crossing};
    assert_int_equal(build(cross, n, 2, &two, 1, &l, &err), MP_ECROSS);
    assert_non_null(strstr(err.msg, "ring 0"));
    assert_non_null(strstr(err.msg, "ring 1"));
    const double *nested[] = {outer, inside, in_hole};
    assert_int_equal(build(nested, n, 3, &three, 1, &l, &err), MP_EHOLES);
    size_t nt[] = {4, 3};
    const double *touch[] = {outer, touching};
    assert_int_equal(build(touch, nt, 2, &two, 1, &l, &err), MP_ECROSS);
}

static void multipolygon(void **state)
{
    (void)state;
    const double a[] = {0, 0, 40, 0, 40, 40, 0, 40};
    const double b[] = {60, 0, 100, 0, 100, 40, 60, 40};
    const double c[] = {20, 20, 50, 20, 50, 30, 20, 30}; /* overlaps a */
    const double big[] = {-10, -10, 50, -10, 50, 50, -10, 50};
    const double hole[] = {-5, -5, 45, -5, 45, 45, -5, 45};
    size_t n[] = {4, 4, 4}, ones[] = {1, 1}, island[] = {2, 1};
    mp__layer *l = NULL;
    mp_error err;
    const double *ok[] = {a, b};
    assert_int_equal(build(ok, n, 2, ones, 2, &l, &err), MP_OK);
    assert_int_equal(l->npolys, 2);
    mp__layer_free(l);
    const double *bad[] = {a, c};
    int rc = build(bad, n, 2, ones, 2, &l, &err);
    assert_true(rc == MP_ECROSS); /* edges cross: reported as crossing rings */
    const double *inside[] = {big, a};
    assert_int_equal(build(inside, n, 2, ones, 2, &l, &err), MP_EOVERLAP);
    assert_non_null(strstr(err.msg, "overlaps polygon"));
    const double *isl[] = {big, hole, a}; /* a part inside the other's hole is fine */
    assert_int_equal(build(isl, n, 3, island, 2, &l, &err), MP_OK);
    mp__layer_free(l);
}

static void too_large(void **state)
{
    (void)state;
    static mp_pt pts[MP_MAX_VERTICES + 1];
    for (size_t i = 0; i <= MP_MAX_VERTICES; i++) {
        double t = 2 * 3.14159265358979 * (double)i / (MP_MAX_VERTICES + 1);
        pts[i] = (mp_pt){cos(t), sin(t)};
    }
    mp_ring_in r = {pts, MP_MAX_VERTICES + 1};
    mp_polygon_in p = {&r, 1};
    mp_layer_in in = {&p, 1, 0, 0};
    mp__layer *l = NULL;
    mp_error err;
    assert_int_equal(mp__layer_build(&in, &l, &err), MP_ETOOLARGE);
    assert_null(l);
    r.n = MP_MAX_VERTICES; /* at the limit: accepted */
    assert_int_equal(mp__layer_build(&in, &l, &err), MP_OK);
    mp__layer_free(l);
}

static void corpus_is_valid(void **state)
{
    (void)state;
    for (const char *const *f = th_corpus_files(); *f; f++) {
        mp__layer *l = th_layer(*f);
        if (!l) fail_msg("%s did not validate", *f);
        assert_true(l->area > 0);
        mp__layer_free(l);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(square_is_normalised), cmocka_unit_test(non_finite),     cmocka_unit_test(out_of_range),
        cmocka_unit_test(too_few_vertices),     cmocka_unit_test(zero_area),      cmocka_unit_test(self_intersection),
        cmocka_unit_test(holes),                cmocka_unit_test(multipolygon),   cmocka_unit_test(too_large),
        cmocka_unit_test(corpus_is_valid),
    };
    return cmocka_run_group_tests_name("validate", tests, NULL, NULL);
}
