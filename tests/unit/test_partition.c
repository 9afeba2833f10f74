/*
 * test_partition.c - the whole pipeline through the public API: result
 * invariants, determinism, robot-centric mode, cancel, deadline, progress.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bindex.h"
#include "helpers.h"
#include "medialpart.h"
#include "result.h"

static mp_result *run(const char *file, const mp_params *p, const mp_ctx *ctx, int *rc, mp_error *err)
{
    mp_proto_layer *l = th_load(file);
    assert_non_null(l);
    mp_result *r = NULL;
    *rc = mp_partition(mp_proto_layer_view(l), p, ctx, &r, err);
    mp_proto_layer_free(l);
    return r;
}

static char *dump(const mp_result *r)
{
    json_t *j = mp_proto_result_json(r, MP_PROTO_NO_TIMING);
    char *s = mp_proto_dump(j);
    json_decref(j);
    return s;
}

static void invariants(void **state)
{
    (void)state;
    const char *files[] = {"syn_L.json", "real_bunny_z045.json", "real_coupling_z050.json", "syn_star5.json"};
    mp_params p;
    mp_params_init(&p);
    p.generations = 40;
    for (int f = 0; f < 4; f++) {
        int rc;
        mp_error err;
        mp_result *r = run(files[f], &p, NULL, &rc, &err);
        assert_int_equal(rc, MP_OK);
        mp__layer *l = th_layer(files[f]);
        mp__bindex *bi;
        assert_int_equal(mp__bindex_build(l, &bi), MP_OK);
        double sum = 0, share = 0;
        int n = 0;
        for (size_t k = 0; k < r->nselection; k++) n += r->selection[k].degree;
        assert_int_equal(n, r->robots);
        for (int k = 0; k < r->robots; k++) {
            assert_true(mp__bindex_dist(bi, (mp_pt){r->sites[k].x, r->sites[k].y}) < 1e-9); /* on the boundary */
            assert_true(r->sites[k].s >= 0);
            sum += r->cells[k].area;
            share += r->cells[k].share;
            assert_int_equal(r->cells[k].robot, k);
        }
        assert_true(fabs(sum - r->area) <= 1e-9 * r->area);
        assert_true(fabs(share - 1) <= 1e-9);
        assert_true(fabs(r->area - l->area) < 1e-9 * l->area);
        assert_true(r->imbalance.max_over_min >= 1);
        assert_true(r->timing_ms.total >= r->timing_ms.place);
        mp__bindex_free(bi);
        mp__layer_free(l);
        mp_result_free(r);
    }
}

static void deterministic(void **state)
{
    (void)state;
    mp_params p;
    mp_params_init(&p);
    p.generations = 30;
    int rc;
    mp_error err;
    mp_result *a = run("real_dragon_x050.json", &p, NULL, &rc, &err), *b = run("real_dragon_x050.json", &p, NULL, &rc, &err);
    char *sa = dump(a), *sb = dump(b);
    assert_string_equal(sa, sb);
    p.seed = 2;
    mp_result *c = run("real_dragon_x050.json", &p, NULL, &rc, &err);
    char *sc = dump(c);
    assert_string_not_equal(sa, sc); /* the seed matters to the GA */
    free(sa), free(sb), free(sc);
    mp_result_free(a), mp_result_free(b), mp_result_free(c);
}

static void robot_centric(void **state)
{
    (void)state;
    mp_params p;
    mp_params_init(&p);
    p.robots = 4;
    p.generations = 20;
    int rc;
    mp_error err;
    mp_result *r = run("syn_H.json", &p, NULL, &rc, &err);
    assert_int_equal(rc, MP_OK);
    assert_int_equal(r->robots, 4);
    assert_int_equal(r->nselection, 0);
    assert_string_equal(r->stop_reason, "robots_given");
    mp_result_free(r);
}

static void bad_params(void **state)
{
    (void)state;
    mp_params p;
    int rc;
    mp_error err;
    mp_params_init(&p), p.alpha = 1.5;
    assert_null(run("syn_L.json", &p, NULL, &rc, &err));
    assert_int_equal(rc, MP_EPARAM);
    assert_non_null(strstr(err.msg, "alpha"));
    mp_params_init(&p), p.population = 1;
    run("syn_L.json", &p, NULL, &rc, &err);
    assert_int_equal(rc, MP_EPARAM);
    mp_params_init(&p), p.samples = 3;
    run("syn_L.json", &p, NULL, &rc, &err);
    assert_int_equal(rc, MP_EPARAM);
    mp_params_init(&p), p.spacing = NAN;
    run("syn_L.json", &p, NULL, &rc, &err);
    assert_int_equal(rc, MP_EPARAM);
    mp_params_init(&p), p.robots = MP_MAX_ROBOTS + 1;
    run("syn_L.json", &p, NULL, &rc, &err);
    assert_int_equal(rc, MP_EPARAM);
    mp_params_init(&p), p.robots = 200, p.samples = 100; /* more robots than samples */
    assert_null(run("syn_L.json", &p, NULL, &rc, &err));
    assert_int_equal(rc, MP_EPARAM);
}

typedef struct seen {
    int select_at, first_place, places, cancel_after;
    atomic_int *flag;
} seen;

static void on_progress(void *user, const mp_progress *p)
{
    seen *s = user;
    if (p->stage == MP_STAGE_SELECT && s->select_at < 0) {
        s->select_at = s->places;
        assert_true(p->partial->robots > 0); /* N is known before the cells */
    }
    if (p->stage == MP_STAGE_PLACE) {
        s->places++;
        if (s->flag && s->places == s->cancel_after) atomic_store(s->flag, 1);
    }
}

static void progress_cancel_deadline(void **state)
{
    (void)state;
    mp_params p;
    mp_params_init(&p);
    p.generations = 50;
    p.stall = 1000;
    seen s = {-1, 0, 0, 0, NULL};
    mp_ctx ctx = {on_progress, &s, NULL, 0};
    int rc;
    mp_error err;
    mp_result *r = run("syn_T.json", &p, &ctx, &rc, &err);
    assert_int_equal(rc, MP_OK);
    assert_int_equal(s.select_at, 0); /* selection reported before any generation */
    assert_int_equal(s.places, 50);
    mp_result_free(r);
    atomic_int flag = 0;
    seen c = {-1, 0, 0, 5, &flag};
    ctx = (mp_ctx){on_progress, &c, &flag, 0};
    assert_null(run("syn_T.json", &p, &ctx, &rc, &err));
    assert_int_equal(rc, MP_ECANCELED);
    assert_int_equal(c.places, 5); /* stopped at the next check */
    ctx = (mp_ctx){NULL, NULL, NULL, 1}; /* a deadline long past */
    assert_null(run("syn_T.json", &p, &ctx, &rc, &err));
    assert_int_equal(rc, MP_EDEADLINE);
}

static void bad_geometry_gives_no_result(void **state)
{
    (void)state;
    mp_pt pts[] = {{0, 0}, {10, 10}, {10, 0}, {0, 10}};
    mp_ring_in ring = {pts, 4};
    mp_polygon_in poly = {&ring, 1};
    mp_layer_in in = {&poly, 1, 0, 0};
    mp_result *r = (mp_result *)&ring; /* must be overwritten with NULL */
    mp_error err;
    assert_int_equal(mp_partition(&in, NULL, NULL, &r, &err), MP_ESELFX);
    assert_null(r);
    assert_string_equal(mp_code_name(err.code), "self_intersection");
}

static void codes_have_names(void **state)
{
    (void)state;
    for (int c = 0; c < MP__NCODES; c++) {
        assert_true(strlen(mp_code_name(c)) > 1);
        assert_true(strlen(mp_strerror(c)) > 1);
        for (int d = 0; d < c; d++) assert_string_not_equal(mp_code_name(c), mp_code_name(d));
    }
    assert_string_equal(mp_code_name(-1), "unknown");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(invariants),    cmocka_unit_test(deterministic),
        cmocka_unit_test(robot_centric), cmocka_unit_test(bad_params),
        cmocka_unit_test(progress_cancel_deadline), cmocka_unit_test(bad_geometry_gives_no_result),
        cmocka_unit_test(codes_have_names),
    };
    return cmocka_run_group_tests_name("partition", tests, NULL, NULL);
}
