/*
 * test_queue.c - the daemon's job queue (server/queue.h): bounded, one
 * client's jobs in order, and fair between clients (the client served
 * longest ago goes first).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <stdlib.h>

#include "queue.h"

/* n jobs of client sink, their layer numbers first, first + 1, ... */
static void jobs_of(mp_job *j, size_t n, uint64_t sink, long first)
{
    for (size_t k = 0; k < n; k++) j[k] = (mp_job){.sink = sink, .layer = first + (long)k};
}

static long pop_layer(mp_queue *q)
{
    mp_job *j = mp_queue_pop(q);
    return j ? j->layer : -1;
}

/* A client with a mesh's 5 layers queued, then two clients with one
 * layer each: they go second and third, not after the 5. */
static void fair_between_clients(void **state)
{
    (void)state;
    mp_queue *q = mp_queue_create(16);
    mp_job a[5], b[1], c[2], *p[5];
    size_t ahead;
    jobs_of(a, 5, 1, 0), jobs_of(b, 1, 2, 100), jobs_of(c, 2, 3, 200);
    for (int k = 0; k < 5; k++) p[k] = &a[k];
    assert_int_equal(mp_queue_push(q, p, 5, &ahead), 0);
    assert_int_equal(ahead, 0);
    p[0] = &b[0];
    assert_int_equal(mp_queue_push(q, p, 1, &ahead), 0);
    assert_int_equal(ahead, 5);
    p[0] = &c[0], p[1] = &c[1];
    assert_int_equal(mp_queue_push(q, p, 2, &ahead), 0);
    static const long want[] = {0, 100, 200, 1, 201, 2, 3, 4};
    for (size_t k = 0; k < sizeof want / sizeof *want; k++) assert_int_equal(pop_layer(q), want[k]);
    assert_int_equal(mp_queue_length(q), 0);
    mp_queue_close(q);
    assert_null(mp_queue_pop(q));
    mp_queue_free(q);
}

/* One client alone: first in, first out; the capacity holds (all or
 * none); a queued job can be removed, a popped one not. */
static void bounded_and_in_order(void **state)
{
    (void)state;
    mp_queue *q = mp_queue_create(4);
    mp_job a[5], *p[5];
    size_t ahead;
    jobs_of(a, 5, 7, 0);
    for (int k = 0; k < 5; k++) p[k] = &a[k];
    assert_int_equal(mp_queue_push(q, p, 5, &ahead), -1); /* all or none */
    assert_int_equal(mp_queue_length(q), 0);
    assert_int_equal(mp_queue_push(q, p, 4, &ahead), 0);
    assert_int_equal(mp_queue_push(q, p + 4, 1, &ahead), -1);
    assert_int_equal(mp_queue_remove(q, &a[2]), 1);
    assert_int_equal(pop_layer(q), 0);
    assert_int_equal(mp_queue_remove(q, &a[0]), 0);
    assert_int_equal(pop_layer(q), 1);
    assert_int_equal(pop_layer(q), 3);
    assert_int_equal(mp_queue_length(q), 0);
    mp_queue_free(q);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(fair_between_clients), cmocka_unit_test(bounded_and_in_order)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
