/*
 * test_mat.c - the MAT graph on shapes whose medial axis is known by hand.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>
#include <stdlib.h>

#include "errors.h"
#include "helpers.h"
#include "mat.h"


/* Connected components of the graph. */
static size_t components(const mp__mat *m)
{
    size_t *stack = malloc(sizeof *stack * m->nv), n = 0;
    char *seen = calloc(m->nv, 1);
    for (size_t v = 0; v < m->nv; v++) {
        if (seen[v]) continue;
        n++;
        size_t top = 0;
        stack[top++] = v;
        seen[v] = 1;
        while (top) {
            size_t u = stack[--top];
            for (size_t k = m->adj_off[u]; k < m->adj_off[u + 1]; k++)
                if (!seen[m->adj[k]]) seen[m->adj[k]] = 1, stack[top++] = m->adj[k];
        }
    }
    free(stack);
    free(seen);
    return n;
}

/* Vertices with `links` graph edges. */
static size_t count_links(const mp__mat *m, size_t links)
{
    size_t n = 0;
    for (size_t v = 0; v < m->nv; v++) n += m->adj_off[v + 1] - m->adj_off[v] == links;
    return n;
}

/* Vertices of degree deg (pieces of boundary their disk touches). */
static size_t count_degree(mp__mat *m, int deg)
{
    size_t n = 0;
    for (size_t v = 0; v < m->nv; v++) n += mp__mat_degree(m, v) == deg;
    return n;
}

static void rectangle(void **state)
{
    (void)state;
    th_built b = th_build("syn_rect_100x20.json", 1000, 10);
    mp__mat *m = b.m;
    /* A tree: one central segment and two V-shaped ends. */
    assert_int_equal(components(m), 1);
    assert_int_equal(m->ne, m->nv - 1);
    assert_int_equal(m->branch_points, 2);
    assert_int_equal(count_links(m, 1), 4);
    double rmax = 0;
    size_t junctions = 0;
    for (size_t v = 0; v < m->nv; v++) {
        const mp_mat_vertex *p = &m->v[v];
        rmax = fmax(rmax, p->r);
        if (mp__mat_degree(m, v) == 3) { /* the ends: moved onto the exact junctions */
            assert_true(hypot(p->x - 10, p->y - 10) < 1e-9 || hypot(p->x - 90, p->y - 10) < 1e-9);
            assert_true(fabs(p->r - 10) < 1e-9);
            junctions++;
        }
        /* the central segment (zig-zags by ~spacing^2 / width: top and bottom samples are offset) */
        if (p->x > 11 && p->x < 89) assert_true(fabs(p->y - 10) < 0.01);
        if (p->x > 11 && p->x < 89) assert_int_equal(mp__mat_degree(m, v), 2);
    }
    assert_true(junctions >= 2);
    assert_true(fabs(rmax - 10) < 1e-9);
    th_release(&b);
}

static void plus_has_degree_four_centre(void **state)
{
    (void)state;
    th_built b = th_build("syn_plus.json", 1000, 10);
    int found = 0;
    for (size_t v = 0; v < b.m->nv; v++) {
        const mp_mat_vertex *p = &b.m->v[v];
        if (hypot(p->x - 50, p->y - 50) < 1e-9) { /* exact: moved onto the four corners' centre */
            assert_int_equal(mp__mat_degree(b.m, v), 4);
            assert_true(fabs(p->r - sqrt(200)) < 1e-9);
            found = 1;
        }
    }
    assert_true(found);
    for (size_t v = 0; v < b.m->nv; v++) /* only the centre touches four pieces */
        if (mp__mat_degree(b.m, v) == 4) assert_true(hypot(b.m->v[v].x - 50, b.m->v[v].y - 50) < 1e-9);
    th_release(&b);
}

static void triangle_centre(void **state)
{
    (void)state;
    th_built b = th_build("syn_triangle.json", 1000, 10);
    double h = 86.60254; /* the file's apex height (100 sqrt(3) / 2, rounded) */
    double inradius = 100 * h / (100 + 2 * hypot(50, h));
    assert_int_equal(b.m->branch_points, 1);
    size_t centres = 0;
    for (size_t v = 0; v < b.m->nv; v++)
        if (mp__mat_degree(b.m, v) == 3) {
            assert_true(fabs(b.m->v[v].r - inradius) < 1e-9 * inradius); /* the exact incircle */
            assert_true(fabs(b.m->v[v].x - 50) < 1e-9 && fabs(b.m->v[v].y - inradius) < 1e-9);
            centres++;
        }
    assert_true(centres >= 1);
    th_release(&b);
}

static void annulus_is_a_loop(void **state)
{
    (void)state;
    th_built b = th_build("syn_annulus.json", 1000, 10);
    assert_int_equal(b.m->branch_points, 0);
    assert_int_equal(count_links(b.m, 2), b.m->nv);  /* every vertex on the loop */
    assert_int_equal(count_degree(b.m, 2), b.m->nv); /* touching the outer and the inner ring */
    assert_int_equal(b.m->ne, b.m->nv);              /* one cycle */
    assert_int_equal(components(b.m), 1);
    for (size_t v = 0; v < b.m->nv; v++) assert_true(fabs(hypot(b.m->v[v].x, b.m->v[v].y) - 37.5) < 1.0);
    th_release(&b);
    /* Without pruning, the 128-gon's vertices each grow a branch. */
    b = th_build("syn_annulus.json", 1000, 0);
    assert_true(b.m->branch_points > 0);
    th_release(&b);
}

/* A circle's maximal disk touches the whole ring: one piece, degree 1,
 * whatever the vertex and sample counts. */
static void circles_have_one_centre(void **state)
{
    (void)state;
    const char *files[] = {"circle_64.json", "circle_200.json", "circle_1000.json", "circle_3000.json"};
    const size_t samples[] = {200, 1000, 3000};
    for (int f = 0; f < 4; f++)
        for (int k = 0; k < 3; k++) {
            th_built b = th_build_owned(files[f], samples[k], 10);
            double rmax = 0;
            size_t best = 0;
            for (size_t v = 0; v < b.m->nv; v++)
                if (b.m->v[v].r > rmax) rmax = b.m->v[v].r, best = v;
            if (mp__mat_degree(b.m, best) != 1 || fabs(hypot(b.m->v[best].x - 1000, b.m->v[best].y + 500)) > 0.05)
                fail_msg("%s, %zu samples: the largest disk at (%g, %g) has degree %d", files[f], samples[k],
                         b.m->v[best].x, b.m->v[best].y, mp__mat_degree(b.m, best));
            assert_true(rmax > 50 * cos(MP_PI / 64) - 1e-6 && rmax <= 50);
            th_release(&b);
        }
}

/* The 7-arm star's centre touches the 7 inner corners (co-circular): the
 * junction is found exactly whatever the sampling. */
static void star_centre_is_exact(void **state)
{
    (void)state;
    const size_t samples[] = {800, 1000, 1200, 1600, 2000};
    for (int k = 0; k < 5; k++) {
        th_built b = th_build_owned("star7.json", samples[k], 10);
        int found = 0;
        for (size_t v = 0; v < b.m->nv; v++)
            if (hypot(b.m->v[v].x, b.m->v[v].y) < 1e-6) {
                assert_int_equal(mp__mat_degree(b.m, v), 7);
                assert_true(fabs(b.m->v[v].r - 30) < 1e-5);
                found = 1;
            }
        if (!found) fail_msg("star7, %zu samples: no vertex at the centre", samples[k]);
        th_release(&b);
    }
}

static void two_squares_two_components(void **state)
{
    (void)state;
    th_built b = th_build("syn_two_squares.json", 1000, 10);
    assert_int_equal(components(b.m), 2);
    th_release(&b);
}

static void radius_is_distance_to_boundary(void **state)
{
    (void)state;
    /* In the rectangle every vertex's radius is its distance to the
     * nearest side, computed by hand. */
    th_built b = th_build("syn_rect_100x20.json", 1000, 10);
    double widest = 0;
    assert_true(b.m->nv >= 10); /* (an empty MAT is no answer) */
    for (size_t v = 0; v < b.m->nv; v++) {
        const mp_mat_vertex *p = &b.m->v[v];
        double d = fmin(fmin(p->x, 100 - p->x), fmin(p->y, 20 - p->y));
        assert_true(fabs(p->r - d) < 1e-9);
        widest = fmax(widest, p->r);
    }
    assert_true(fabs(widest - 10) < 0.05); /* the spine: half the width */
    th_release(&b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(rectangle),         cmocka_unit_test(plus_has_degree_four_centre),
        cmocka_unit_test(triangle_centre),   cmocka_unit_test(annulus_is_a_loop),
        cmocka_unit_test(two_squares_two_components), cmocka_unit_test(radius_is_distance_to_boundary),
        cmocka_unit_test(circles_have_one_centre),    cmocka_unit_test(star_centre_is_exact),
    };
    return cmocka_run_group_tests_name("mat", tests, NULL, NULL);
}
