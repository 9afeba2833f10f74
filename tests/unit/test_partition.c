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

/* Shoelace area of a polygon's rings (holes clockwise: negative). */
static double poly_area(const mp_cell_poly *p)
{
    double a = 0;
    for (size_t r = 0; r < p->nrings; r++)
        for (size_t i = 0; i < p->rings[r].n; i++) {
            mp_pt u = p->rings[r].pts[i], v = p->rings[r].pts[(i + 1) % p->rings[r].n];
            a += u.x * v.y - v.x * u.y;
        }
    return a / 2;
}

/* A cell's area as its polygons and islands draw it. */
static double cell_drawn_area(const mp_cell *c)
{
    double a = 0;
    for (size_t q = 0; q < c->npolys; q++) a += poly_area(&c->polys[q]);
    for (size_t q = 0; q < c->nislands; q++) a += poly_area(&c->islands[q].poly);
    return a;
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
            double drawn = cell_drawn_area(&r->cells[k]); /* (from the cell's rings, not its area field) */
            assert_true(fabs(drawn - r->cells[k].area) <= 1e-6 * r->cells[k].area);
            sum += drawn;
            share += r->cells[k].share;
            assert_int_equal(r->cells[k].robot, k);
        }
        assert_true(fabs(sum - l->area) <= 1e-6 * l->area); /* the cells tile the input's own area */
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
    mp_params_init(&p), p.balance = 7;
    assert_null(run("syn_L.json", &p, NULL, &rc, &err));
    assert_int_equal(rc, MP_EPARAM);
    assert_non_null(strstr(err.msg, "balance"));
    mp_params_init(&p), p.min_region_area = 1.5;
    assert_null(run("syn_L.json", &p, NULL, &rc, &err));
    assert_int_equal(rc, MP_EPARAM);
    assert_non_null(strstr(err.msg, "min_part_area"));
    mp_params_init(&p), p.robots = 120, p.samples = 100, p.generations = 2, p.population = 4;
    mp_result *r = run("syn_L.json", &p, NULL, &rc, &err); /* the sites have samples of their own */
    assert_int_equal(rc, MP_OK);
    assert_int_equal(r->robots, 120);
    mp_result_free(r);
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

static void on_cells_cancel(void *user, const mp_progress *p)
{
    if (p->stage == MP_STAGE_CELLS) atomic_store((atomic_int *)user, 1);
}

static void progress_cancel_deadline(void **state)
{
    (void)state;
    mp_params p;
    mp_params_init(&p);
    p.generations = 50;
    p.stall = 1000;
    seen s = {-1, 0, 0, 0, NULL};
    mp_ctx ctx = {.progress = on_progress, .user = &s};
    int rc;
    mp_error err;
    mp_result *r = run("syn_T.json", &p, &ctx, &rc, &err);
    assert_int_equal(rc, MP_OK);
    assert_int_equal(s.select_at, 0); /* selection reported before any generation */
    assert_int_equal(s.places, 50);
    mp_result_free(r);
    atomic_int flag = 0;
    seen c = {-1, 0, 0, 5, &flag};
    ctx = (mp_ctx){.progress = on_progress, .user = &c, .cancel = &flag};
    assert_null(run("syn_T.json", &p, &ctx, &rc, &err));
    assert_int_equal(rc, MP_ECANCELED);
    assert_int_equal(c.places, 5); /* stopped at the next check */
    ctx = (mp_ctx){.deadline_ns = 1}; /* a deadline long past */
    assert_null(run("syn_T.json", &p, &ctx, &rc, &err));
    assert_int_equal(rc, MP_EDEADLINE);
    atomic_store(&flag, 0); /* canceled once the cells are made: the schedule (schedule.h) stops at its first check */
    ctx = (mp_ctx){.progress = on_cells_cancel, .user = &flag, .cancel = &flag};
    assert_null(run("syn_T.json", &p, &ctx, &rc, &err));
    assert_int_equal(rc, MP_ECANCELED);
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

/* Light GA settings: these tests are about the robot count. */
static void light(mp_params *p)
{
    mp_params_init(p);
    p->population = 8;
    p->generations = 4;
    p->refine = 0;
}

/* The seed drives the placement only: N, the selection and the alpha
 * curve are the same for every seed. */
static void seed_does_not_change_the_count(void **state)
{
    (void)state;
    const char *files[] = {"syn_L.json", "syn_T.json", "syn_H.json", "syn_zbeam.json", "real_dragon_x050.json"};
    const uint64_t seeds[] = {1, 2, 3, 7, 123456789};
    for (int f = 0; f < 5; f++) {
        mp_result *ref = NULL;
        for (int k = 0; k < 5; k++) {
            mp_params p;
            light(&p);
            p.seed = seeds[k];
            int rc;
            mp_error err;
            mp_result *r = run(files[f], &p, NULL, &rc, &err);
            assert_int_equal(rc, MP_OK);
            if (!ref) {
                ref = r;
                continue;
            }
            if (r->robots != ref->robots) fail_msg("%s: seed %llu gives %d robots, seed 1 %d", files[f],
                                                   (unsigned long long)seeds[k], r->robots, ref->robots);
            assert_int_equal(r->nselection, ref->nselection);
            for (size_t j = 0; j < r->nselection; j++) {
                const mp_pick *a = &r->selection[j], *b = &ref->selection[j];
                assert_true(a->x == b->x && a->y == b->y && a->r == b->r && a->f == b->f && a->degree == b->degree);
            }
            assert_int_equal(r->nalpha, ref->nalpha);
            for (size_t j = 0; j < r->nalpha; j++) {
                const mp_alpha_step *a = &r->alpha_curve[j], *b = &ref->alpha_curve[j];
                assert_true(a->from == b->from && a->to == b->to && a->robots == b->robots && a->selected == b->selected);
            }
            mp_result_free(r);
        }
        mp_result_free(ref);
    }
}

/* The same layer listed from another vertex or the other way round is
 * the same layer: identical sites and cells; only s, measured from the
 * file's vertex 0, moves with it. */
static void listing_does_not_matter(void **state)
{
    (void)state;
    mp_proto_layer *pl = th_load("real_dragon_x050.json");
    const mp_layer_in *in = mp_proto_layer_view(pl);
    const mp_ring_in *ring = &in->polys[0].rings[0];
    size_t n = ring->n - (ring->pts[0].x == ring->pts[ring->n - 1].x && ring->pts[0].y == ring->pts[ring->n - 1].y);
    mp_pt *rot = malloc(sizeof *rot * n), *rev = malloc(sizeof *rev * n);
    for (size_t i = 0; i < n; i++) rot[i] = ring->pts[(i + n / 3) % n], rev[i] = ring->pts[n - 1 - i];
    mp_params p;
    light(&p);
    mp_result *r[3];
    for (int k = 0; k < 3; k++) {
        mp_ring_in ri = k == 0 ? *ring : (mp_ring_in){k == 1 ? rot : rev, n};
        mp_polygon_in poly = {&ri, 1};
        mp_layer_in li = {&poly, 1, 0, 0};
        mp_error err;
        assert_int_equal(mp_partition(&li, &p, NULL, &r[k], &err), MP_OK);
    }
    double perim = 0;
    for (size_t i = 0; i < n; i++) perim += hypot(rot[(i + 1) % n].x - rot[i].x, rot[(i + 1) % n].y - rot[i].y);
    for (int k = 1; k < 3; k++) {
        assert_int_equal(r[k]->robots, r[0]->robots);
        for (int j = 0; j < r[0]->robots; j++) {
            assert_true(r[k]->sites[j].x == r[0]->sites[j].x && r[k]->sites[j].y == r[0]->sites[j].y);
            assert_true(r[k]->cells[j].area == r[0]->cells[j].area);
            assert_true(r[k]->sites[j].s >= 0 && r[k]->sites[j].s < perim * (1 + 1e-12));
        }
    }
    for (int j = 0; j < r[0]->robots; j++) { /* s moves with vertex 0: a third of the way round, along the ring */
        double want = fmod(r[0]->sites[j].s - r[1]->sites[j].s + perim, perim), step = 0;
        for (size_t i = 0; i < n / 3; i++)
            step += hypot(ring->pts[i + 1].x - ring->pts[i].x, ring->pts[i + 1].y - ring->pts[i].y);
        assert_true(fabs(want - step) < 1e-6 || fabs(want - step - perim) < 1e-6 || fabs(want - step + perim) < 1e-6);
    }
    for (int k = 0; k < 3; k++) mp_result_free(r[k]);
    free(rot);
    free(rev);
    mp_proto_layer_free(pl);
}

/* alpha_curve covers (0, 1]; its step at alpha is the result; the margin
 * is the distance to that step's ends. */
static void alpha_curve_and_margin(void **state)
{
    (void)state;
    const char *files[] = {"real_dragon_x050.json", "syn_plus.json", "real_coupling_z050.json"};
    for (int f = 0; f < 3; f++) {
        mp_params p;
        light(&p);
        int rc;
        mp_error err;
        mp_result *r = run(files[f], &p, NULL, &rc, &err);
        assert_int_equal(rc, MP_OK);
        assert_true(r->nalpha >= 1);
        assert_true(r->alpha_curve[0].from == 0 && r->alpha_curve[r->nalpha - 1].to == 1);
        int found = 0;
        for (size_t k = 0; k < r->nalpha; k++) {
            const mp_alpha_step *c = &r->alpha_curve[k];
            if (k) assert_true(c->from == r->alpha_curve[k - 1].to);
            if (c->from < p.alpha && p.alpha <= c->to) {
                found = 1;
                assert_int_equal(c->robots, r->robots);
                assert_int_equal(c->selected, r->nselection);
                double m = fmin(c->from > 0 ? p.alpha - c->from : HUGE_VAL, c->to < 1 ? c->to - p.alpha : HUGE_VAL);
                assert_true(fabs(r->stop_margin - m) < 1e-12 || (isinf(m) && isinf(r->stop_margin)));
            }
            mp_params q = p; /* and a run at the step's middle agrees */
            q.alpha = (c->from + c->to) / 2;
            mp_result *s = run(files[f], &q, NULL, &rc, &err);
            assert_int_equal(rc, MP_OK);
            assert_int_equal(s->robots, c->robots);
            mp_result_free(s);
        }
        assert_true(found);
        mp_result_free(r);
    }
}

/* Slender layers are flagged; the hull mode counts robots on the convex
 * hull and keeps the cells on the layer. */
static void slender_and_hull(void **state)
{
    (void)state;
    mp_params p;
    light(&p);
    int rc;
    mp_error err;
    mp_result *beam = run("syn_zbeam.json", &p, NULL, &rc, &err), *dragon = run("real_dragon_x050.json", &p, NULL, &rc, &err);
    assert_true(beam->slender && beam->thinness > MP_SLENDER_THINNESS);
    assert_true(!dragon->slender && dragon->thinness < MP_SLENDER_THINNESS);
    p.select_hull = 1;
    mp_result *hull = run("syn_zbeam.json", &p, NULL, &rc, &err);
    assert_int_equal(rc, MP_OK);
    assert_true(hull->robots < beam->robots / 4);
    assert_true(hull->slender); /* still the layer's property */
    double sum = 0;
    for (int k = 0; k < hull->robots; k++) sum += hull->cells[k].area;
    assert_true(fabs(sum - beam->area) < 1e-9 * beam->area); /* cells tile the layer, not the hull */
    assert_true(hull->params.select_hull);
    mp_result_free(beam);
    mp_result_free(dragon);
    mp_result_free(hull);
}

/* A layer too thin for any sampling: its own code, a message naming the
 * width, the spacing it would need and the limit. */
static void too_thin(void **state)
{
    (void)state;
    mp_params p;
    light(&p);
    int rc;
    mp_error err;
    mp_result *r = run(th_owned("long_thin_rect.json"), &p, NULL, &rc, &err);
    assert_null(r);
    assert_int_equal(rc, MP_ETHIN);
    assert_string_equal(mp_code_name(rc), "too_thin");
    assert_non_null(strstr(err.msg, "0.001 mm wide"));
    assert_non_null(strstr(err.msg, "more than the limit"));
}

/* Circles and ellipses of 64 to 3000 vertices, anywhere: one N each
 * whatever the sample count (a circle's maximal disk touches one piece). */
static void smooth_shapes(void **state)
{
    (void)state;
    const char *files[] = {"circle_64.json", "circle_200.json", "circle_1000.json", "circle_3000.json",
                           "ellipse_2to1.json", "ellipse_near_circle.json"};
    const int want[] = {1, 1, 1, 1, 6, 2};
    const int samples[] = {200, 1000, 3000};
    for (int f = 0; f < 6; f++)
        for (int k = 0; k < 3; k++) {
            mp_params p;
            light(&p);
            p.samples = samples[k];
            int rc;
            mp_error err;
            mp_result *r = run(th_owned(files[f]), &p, NULL, &rc, &err);
            if (rc != MP_OK) fail_msg("%s, %d samples: %s", files[f], samples[k], err.msg);
            if (r->robots != want[f]) fail_msg("%s, %d samples: %d robots, want %d", files[f], samples[k], r->robots, want[f]);
            mp_result_free(r);
        }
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

/* Warm start and robot ids that follow the layer below (owned layer). */
static void warm_start_and_follow(void **state)
{
    (void)state;
    mp_params p;
    mp_params_init(&p);
    int rc;
    mp_error err;
    const char *file = th_owned("plate_4holes.json");
    mp_result *a = run(file, &p, NULL, &rc, &err), *b = run(file, &p, NULL, &rc, &err);
    assert_int_equal(rc, MP_OK);
    assert_true(a->robots >= 4 && a->carried == -1);
    /* b is a with its robots listed backwards: following a puts them back */
    for (int k = 0; k < b->robots / 2; k++) {
        mp_site ts = b->sites[k];
        mp_cell tc = b->cells[k];
        b->sites[k] = b->sites[b->robots - 1 - k], b->cells[k] = b->cells[b->robots - 1 - k];
        b->sites[b->robots - 1 - k] = ts, b->cells[b->robots - 1 - k] = tc;
    }
    assert_int_equal(mp_result_follow(a, b, &err), MP_OK);
    for (int k = 0; k < a->robots; k++) {
        assert_true(a->sites[k].x == b->sites[k].x && a->sites[k].y == b->sites[k].y);
        assert_int_equal(b->cells[k].robot, k);
    }
    assert_true(b->carried > 0.995 && b->carried <= 1);
    char *tb = dump(b);
    assert_non_null(strstr(tb, "\"carried\""));
    /* warm-started from a: the same layer keeps its robots, and the same
     * warm start gives the same answer */
    mp_ctx ctx = {0};
    ctx.warm = a;
    mp_result *w1 = run(file, &p, &ctx, &rc, &err), *w2 = run(file, &p, &ctx, &rc, &err);
    assert_int_equal(rc, MP_OK);
    char *t1 = dump(w1), *t2 = dump(w2);
    assert_string_equal(t1, t2);
    assert_int_equal(mp_result_follow(a, w1, &err), MP_OK);
    assert_true(w1->carried > 0.9);
    assert_true(w1->imbalance.max_over_min < 1.02);
    free(tb), free(t1), free(t2);
    mp_result_free(a), mp_result_free(b), mp_result_free(w1), mp_result_free(w2);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(invariants),    cmocka_unit_test(deterministic),
        cmocka_unit_test(robot_centric), cmocka_unit_test(bad_params),
        cmocka_unit_test(progress_cancel_deadline), cmocka_unit_test(bad_geometry_gives_no_result),
        cmocka_unit_test(codes_have_names),          cmocka_unit_test(seed_does_not_change_the_count),
        cmocka_unit_test(listing_does_not_matter),   cmocka_unit_test(alpha_curve_and_margin),
        cmocka_unit_test(slender_and_hull),          cmocka_unit_test(too_thin),
        cmocka_unit_test(smooth_shapes),             cmocka_unit_test(warm_start_and_follow),
    };
    return cmocka_run_group_tests_name("partition", tests, NULL, NULL);
}
