/*
 * test_select.c - greedy selection: lazy == naive on every corpus layer,
 * the hand-derived expectations, and the paper's own sections.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "helpers.h"
#include "select.h"


static mp__selection run(const th_built *b, double alpha, int cap, int lazy)
{
    mp__selection sel;
    mp_error err;
    assert_int_equal(mp__select(b->m, b->l->centroid, alpha, cap, lazy, NULL, &sel, &err), MP_OK);
    return sel;
}

static void lazy_equals_naive_on_corpus(void **state)
{
    (void)state;
    const double alphas[] = {0.1, 0.2, 0.3};
    int layers = 0;
    for (const char *const *f = th_corpus_files(); *f; f++, layers++) {
        th_built b = th_build(*f, 1000, 10);
        for (int a = 0; a < 3; a++) {
            mp__selection lz = run(&b, alphas[a], 0, 1), nv = run(&b, alphas[a], 0, 0);
            if (lz.n != nv.n || lz.robots != nv.robots) fail_msg("%s alpha %g: lazy %zu picks, naive %zu", *f, alphas[a], lz.n, nv.n);
            for (size_t k = 0; k < lz.n; k++) {
                assert_int_equal(lz.picks[k].vertex, nv.picks[k].vertex);
                assert_true(lz.picks[k].f == nv.picks[k].f);
            }
            assert_int_equal(lz.stop, nv.stop);
            assert_true(lz.evaluations <= nv.evaluations);
            mp__selection_clear(&lz);
            mp__selection_clear(&nv);
        }
        th_release(&b);
    }
    assert_true(layers >= 18);
}

static void trace_is_consistent(void **state)
{
    (void)state;
    th_built b = th_build("real_dragon_x050.json", 1000, 10);
    mp__selection s = run(&b, 0.2, 0, 1);
    int n = 0;
    for (size_t k = 0; k < s.n; k++) {
        assert_true(s.picks[k].ratio >= 0.2 || k == 0);
        assert_true(fabs(s.picks[k].ratio - s.picks[k].f / s.picks[0].f) < 1e-12);
        if (k) assert_true(s.picks[k].f <= s.picks[k - 1].f / (1 - MP_SELECT_TIE_TOL)); /* gains fall, up to ties */
        n += s.picks[k].degree;
    }
    assert_int_equal(n, s.robots);
    assert_int_equal(s.stop, MP_STOP_ALPHA);
    assert_true(s.next_ratio < 0.2);
    mp__selection_clear(&s);
    th_release(&b);
}

static void rectangle_first_pick(void **state)
{
    (void)state;
    th_built b = th_build("syn_rect_100x20.json", 1000, 10);
    mp__selection s = run(&b, 0.2, 0, 1);
    assert_true(fabs(s.picks[0].r - 10) < 0.005 * 10);
    assert_int_equal(s.picks[0].degree, 3); /* ties on r go to the higher degree */
    mp__selection_clear(&s);
    th_release(&b);
}

static void two_squares_both_covered(void **state)
{
    (void)state;
    th_built b = th_build("syn_two_squares.json", 1000, 10);
    mp__selection s = run(&b, 0.2, 0, 1);
    int left = 0, right = 0;
    for (size_t k = 0; k < s.n; k++) left |= s.picks[k].x < 40, right |= s.picks[k].x > 60;
    assert_true(left && right);
    mp__selection_clear(&s);
    th_release(&b);
}

static void alpha_and_cap(void **state)
{
    (void)state;
    const char *files[] = {"real_dragon_x050.json", "syn_H.json", "real_coupling_z050.json"};
    for (int f = 0; f < 3; f++) {
        th_built b = th_build(files[f], 1000, 10);
        int prev = 1 << 30;
        for (double a = 0.05; a <= 0.5; a += 0.05) { /* higher alpha, fewer robots */
            mp__selection s = run(&b, a, 0, 1);
            assert_true(s.robots <= prev);
            prev = s.robots;
            mp__selection_clear(&s);
        }
        mp__selection s = run(&b, 0.05, 5, 1);
        assert_true(s.robots <= 5);
        assert_true(s.capped);
        mp__selection_clear(&s);
        s = run(&b, 0.2, 2, 1); /* the first vertex alone is capped */
        assert_int_equal(s.robots, 2);
        assert_int_equal(s.n, 1);
        mp__selection_clear(&s);
        th_release(&b);
    }
}

/* The alpha curve says what a run at any alpha gives: check it at the
 * middle of every step, and that a cut equals a fresh selection. */
static void curve_matches_runs(void **state)
{
    (void)state;
    const char *files[] = {"real_dragon_x050.json", "syn_H.json", "syn_annulus.json"};
    for (int f = 0; f < 3; f++) {
        th_built b = th_build(files[f], 1000, 10);
        mp__selection all = run(&b, 0.2, 0, 1);
        mp_alpha_step *c = malloc(sizeof *c * all.nall);
        size_t n = mp__select_curve(&all, c);
        assert_true(n >= 1);
        assert_true(c[0].from == 0 && c[n - 1].to == 1);
        for (size_t k = 0; k < n; k++) {
            if (k) assert_true(c[k].from == c[k - 1].to); /* the steps cover (0, 1] */
            if (k) assert_true(c[k].robots < c[k - 1].robots);
            double mid = (c[k].from + c[k].to) / 2;
            mp__selection s = run(&b, mid, 0, 1);
            if (s.robots != c[k].robots || s.n != c[k].selected)
                fail_msg("%s alpha %g: run gives %d robots / %zu vertices, curve %d / %zu", files[f], mid, s.robots,
                         s.n, c[k].robots, c[k].selected);
            assert_true(mp__select_margin(&s, mid) <= (c[k].to - c[k].from) / 2 + 1e-12);
            mp__select_cut(&all, mid);
            assert_int_equal(all.robots, s.robots);
            assert_int_equal(all.n, s.n);
            mp__selection_clear(&s);
        }
        free(c);
        mp__selection_clear(&all);
        th_release(&b);
    }
}

/* The authors' sections: the paper and the authors' code both report these
 * at alpha 0.2 and 1000 samples. */
static void paper_sections(void **state)
{
    (void)state;
    if (!th_have_paper()) {
        printf("SKIP paper_sections: %s/paper is absent\n", th_corpus());
        skip();
    }
    /* The paper: Benchy 4 vertices / 12 robots (11 tolerated), Horse 6 / 15
     * (up to 17 tolerated). */
    struct { const char *file; size_t picks; int lo, hi; } want[] = {
        {"paper/benchy.json", 4, 11, 12}, {"paper/horse.json", 6, 15, 17}};
    for (int k = 0; k < 2; k++) {
        th_built b = th_build(want[k].file, 1000, 10);
        mp__selection s = run(&b, 0.2, 0, 1);
        if (s.n != want[k].picks || s.robots < want[k].lo || s.robots > want[k].hi)
            fail_msg("%s: %zu vertices / %d robots, paper %zu / %d..%d", want[k].file, s.n, s.robots, want[k].picks,
                     want[k].lo, want[k].hi);
        mp__selection_clear(&s);
        th_release(&b);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(lazy_equals_naive_on_corpus), cmocka_unit_test(trace_is_consistent),
        cmocka_unit_test(rectangle_first_pick),        cmocka_unit_test(two_squares_both_covered),
        cmocka_unit_test(alpha_and_cap),               cmocka_unit_test(curve_matches_runs),
        cmocka_unit_test(paper_sections),
    };
    return cmocka_run_group_tests_name("select", tests, NULL, NULL);
}
