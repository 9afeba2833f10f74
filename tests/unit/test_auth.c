/*
 * test_auth.c - the wrong-token table (server/auth.c), alone: an address
 * is blocked after MP_AUTH_FAILS within the window and free after it; a
 * flood of other addresses does not evict a blocked one (issue 28, 11:
 * the 256-slot table was evictable); the token compare.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <stdio.h>

#include "auth.h"

#define SEC 1000000000LL

static void blocked_then_free(void **state)
{
    (void)state;
    mp_auth *a = mp_auth_new();
    assert_non_null(a);
    for (int k = 0; k < MP_AUTH_FAILS; k++) {
        assert_false(mp_auth_blocked(a, "10.0.0.1:4000", SEC));
        mp_auth_failed(a, "10.0.0.1:4000", SEC);
    }
    assert_true(mp_auth_blocked(a, "10.0.0.1:5123", 2 * SEC)); /* the port does not matter */
    assert_false(mp_auth_blocked(a, "10.0.0.2:4000", 2 * SEC));
    assert_false(mp_auth_blocked(a, "10.0.0.1:4000", SEC + (MP_AUTH_WINDOW_MS + 1) * 1000000LL));
    mp_auth_free(a);
}

static void a_flood_does_not_evict_a_blocked_address(void **state)
{
    (void)state;
    mp_auth *a = mp_auth_new();
    for (int k = 0; k < MP_AUTH_FAILS; k++) mp_auth_failed(a, "[2001:db8::1]:443", SEC);
    char peer[64];
    for (int k = 0; k < 3 * MP_AUTH_SLOTS; k++) { /* one wrong token from each of many addresses */
        snprintf(peer, sizeof peer, "192.0.%d.%d:1", k / 250, k % 250);
        mp_auth_failed(a, peer, SEC + k);
    }
    assert_true(mp_auth_blocked(a, "[2001:db8::1]:80", 2 * SEC));
    mp_auth_free(a);
}

static void token_compare(void **state)
{
    (void)state;
    assert_true(mp_auth_token_equal("s3cret", "s3cret"));
    assert_false(mp_auth_token_equal("s3cret", "s3cre"));
    assert_false(mp_auth_token_equal("s3cret", "s3cret!"));
    assert_false(mp_auth_token_equal("", "x"));
    assert_true(mp_auth_token_equal("", ""));
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(blocked_then_free), cmocka_unit_test(a_flood_does_not_evict_a_blocked_address),
                                       cmocka_unit_test(token_compare)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
