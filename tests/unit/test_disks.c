/*
 * test_disks.c - exact disk-union areas against closed forms and against
 * an independent slice integration.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>
#include <stdlib.h>

#include "disks.h"

#define PI 3.14159265358979323846

/* Area of the union by integrating, over x, the length of the union of
 * the disks' chords (exact per slice; Gauss-Legendre would be overkill:
 * 200000 midpoint slices give ~1e-7 relative). */
static double slice_union(const mp__disk *d, size_t n)
{
    double x0 = HUGE_VAL, x1 = -HUGE_VAL;
    for (size_t i = 0; i < n; i++) x0 = fmin(x0, d[i].x - d[i].r), x1 = fmax(x1, d[i].x + d[i].r);
    const int slices = 200000;
    double h = (x1 - x0) / slices, area = 0, lo[16], hi[16];
    for (int s = 0; s < slices; s++) {
        double x = x0 + (s + 0.5) * h;
        size_t m = 0;
        for (size_t i = 0; i < n; i++) {
            double dx = x - d[i].x;
            if (fabs(dx) >= d[i].r) continue;
            double w = sqrt(d[i].r * d[i].r - dx * dx);
            size_t k = m++;
            while (k > 0 && lo[k - 1] > d[i].y - w) lo[k] = lo[k - 1], hi[k] = hi[k - 1], k--;
            lo[k] = d[i].y - w, hi[k] = d[i].y + w;
        }
        double len = 0, at = -HUGE_VAL;
        for (size_t k = 0; k < m; k++) {
            if (hi[k] <= at) continue;
            len += hi[k] - fmax(lo[k], at);
            at = hi[k];
        }
        area += len * h;
    }
    return area;
}

static void single_and_contained(void **state)
{
    (void)state;
    mp__disk d = {1, 2, 3};
    assert_true(mp__disk_gain(d, NULL, 0) == PI * 9);
    mp__disk big = {0, 0, 10};
    assert_true(mp__disk_gain(d, &big, 1) == 0);                    /* covered */
    assert_true(fabs(mp__disk_gain(big, &d, 1) - PI * 91) < 1e-9);  /* small one inside */
    mp__disk far = {100, 0, 1};
    assert_true(mp__disk_gain(d, &far, 1) == PI * 9);               /* disjoint */
}

static void lens_closed_form(void **state)
{
    (void)state;
    for (double dist = 0.5; dist < 4; dist += 0.25) {
        mp__disk a = {0, 0, 2}, b = {dist, 0, 2};
        double lens = 2 * 4 * acos(dist / 4) - dist / 2 * sqrt(16 - dist * dist);
        double g = mp__disk_gain(a, &b, 1);
        assert_true(fabs(g - (PI * 4 - lens)) < 1e-12 * PI * 4);
    }
}

static void duplicates_count_once(void **state)
{
    (void)state;
    mp__disk u[3] = {{0, 0, 1}, {0, 0, 1}, {1, 0, 1}};
    double a = mp__disk_union_area(u, 3), b = mp__disk_union_area(u + 1, 2);
    assert_true(fabs(a - b) < 1e-12);
    assert_true(mp__disk_gain(u[0], u + 1, 1) == 0);
}

static void random_sets_match_integration(void **state)
{
    (void)state;
    srand(7);
    for (int trial = 0; trial < 20; trial++) {
        mp__disk d[8];
        size_t n = 2 + (size_t)(rand() % 7);
        for (size_t i = 0; i < n; i++)
            d[i] = (mp__disk){rand() % 1000 / 100.0, rand() % 1000 / 100.0, 0.5 + rand() % 400 / 100.0};
        double exact = mp__disk_union_area(d, n), ref = slice_union(d, n);
        if (fabs(exact - ref) > 1e-6 * ref) fail_msg("trial %d: exact %.12g vs slices %.12g", trial, exact, ref);
        /* The gain is the union's increment. */
        double g = mp__disk_gain(d[n - 1], d, n - 1), before = mp__disk_union_area(d, n - 1);
        assert_true(fabs(before + g - exact) < 1e-9 * exact);
    }
}

/* As many disks as robots can be: the stack buffers hold them; one more is
 * refused with NaN, never a wrong area. */
static void many_disks(void **state)
{
    (void)state;
    mp__disk u[100];
    for (int i = 0; i < 100; i++) u[i] = (mp__disk){cos(i * 0.0628) * 5, sin(i * 0.0628) * 5, 1};
    mp__disk c = {0, 0, 5.5};
    double g = mp__disk_gain(c, u, 100);
    mp__disk all[101];
    for (int i = 0; i < 100; i++) all[i] = u[i];
    all[100] = c;
    assert_true(g > 0 && g < PI * 5.5 * 5.5);
    assert_true(fabs(mp__disk_union_area(u, 100) + g - mp__disk_union_area(all, 101)) < 1e-8 * PI * 40);
    mp__disk ring[MP_DISKS_MAX + 1];
    for (int i = 0; i <= MP_DISKS_MAX; i++) ring[i] = (mp__disk){cos(i * 0.0245) * 5, sin(i * 0.0245) * 5, 0.5};
    double gm = mp__disk_gain(c, ring, MP_DISKS_MAX);
    assert_true(gm > 0 && gm < PI * 5.5 * 5.5);
    assert_true(isnan(mp__disk_gain(c, ring, MP_DISKS_MAX + 1)));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(single_and_contained), cmocka_unit_test(lens_closed_form),
        cmocka_unit_test(duplicates_count_once), cmocka_unit_test(random_sets_match_integration),
        cmocka_unit_test(many_disks),
    };
    return cmocka_run_group_tests_name("disks", tests, NULL, NULL);
}
