/*
 * test_mat.c - the MAT graph on shapes whose medial axis is known by hand.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>
#include <stdlib.h>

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

static size_t count_degree(const mp__mat *m, int deg)
{
    size_t n = 0;
    for (size_t v = 0; v < m->nv; v++) n += m->v[v].degree == deg;
    return n;
}

static void rectangle(void **state)
{
    (void)state;
    th_built b = th_build("syn_rect_100x20.json", 1000, 10);
    const mp__mat *m = b.m;
    /* A tree: one central segment and two V-shaped ends. */
    assert_int_equal(components(m), 1);
    assert_int_equal(m->ne, m->nv - 1);
    assert_int_equal(m->branch_points, 2);
    assert_int_equal(count_degree(m, 1), 4);
    double rmax = 0;
    for (size_t v = 0; v < m->nv; v++) {
        const mp_mat_vertex *p = &m->v[v];
        rmax = fmax(rmax, p->r);
        if (p->degree == 3) {
            assert_true(fabs(p->y - 10) < 0.5);
            assert_true(fabs(p->x - 10) < 0.5 || fabs(p->x - 90) < 0.5);
        }
        /* the central segment (zig-zags by ~spacing^2 / width: top and bottom samples are offset) */
        if (p->x > 11 && p->x < 89) assert_true(fabs(p->y - 10) < 0.01);
    }
    assert_true(fabs(rmax - 10) < 0.05);
    th_release(&b);
}

static void plus_has_degree_four_centre(void **state)
{
    (void)state;
    th_built b = th_build("syn_plus.json", 1000, 10);
    int found = 0;
    for (size_t v = 0; v < b.m->nv; v++) {
        const mp_mat_vertex *p = &b.m->v[v];
        if (hypot(p->x - 50, p->y - 50) < 0.5) {
            assert_int_equal(p->degree, 4);
            assert_true(fabs(p->r - sqrt(200)) < 0.01 * sqrt(200));
            found = 1;
        }
    }
    assert_true(found);
    assert_int_equal(count_degree(b.m, 4), 1);
    th_release(&b);
}

static void triangle_centre(void **state)
{
    (void)state;
    th_built b = th_build("syn_triangle.json", 1000, 10);
    double inradius = 100 / (2 * sqrt(3));
    assert_int_equal(b.m->branch_points, 1);
    for (size_t v = 0; v < b.m->nv; v++)
        if (b.m->v[v].degree == 3) assert_true(fabs(b.m->v[v].r - inradius) < 0.005 * inradius);
    th_release(&b);
}

static void annulus_is_a_loop(void **state)
{
    (void)state;
    th_built b = th_build("syn_annulus.json", 1000, 10);
    assert_int_equal(b.m->branch_points, 0);
    assert_int_equal(count_degree(b.m, 2), b.m->nv); /* every vertex on the loop */
    assert_int_equal(b.m->ne, b.m->nv);              /* one cycle */
    assert_int_equal(components(b.m), 1);
    for (size_t v = 0; v < b.m->nv; v++) assert_true(fabs(hypot(b.m->v[v].x, b.m->v[v].y) - 37.5) < 1.0);
    th_release(&b);
    /* Without pruning, the 128-gon's vertices each grow a branch. */
    b = th_build("syn_annulus.json", 1000, 0);
    assert_true(b.m->branch_points > 0);
    th_release(&b);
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
    for (size_t v = 0; v < b.m->nv; v++) {
        const mp_mat_vertex *p = &b.m->v[v];
        double d = fmin(fmin(p->x, 100 - p->x), fmin(p->y, 20 - p->y));
        assert_true(fabs(p->r - d) < 1e-9);
    }
    th_release(&b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(rectangle),         cmocka_unit_test(plus_has_degree_four_centre),
        cmocka_unit_test(triangle_centre),   cmocka_unit_test(annulus_is_a_loop),
        cmocka_unit_test(two_squares_two_components), cmocka_unit_test(radius_is_distance_to_boundary),
    };
    return cmocka_run_group_tests_name("mat", tests, NULL, NULL);
}
