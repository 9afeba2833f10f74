/*
 * budget.c - the memory budget's charges (budget.h).
 */
#include "budget.h"

void mp_budget_init(mp_budget *b, size_t cap)
{
    b->cap = cap;
    atomic_init(&b->held, 0);
    atomic_init(&b->working, 0);
}

int mp_budget_charge(mp_budget *b, size_t bytes, const char *what, mp_error *err)
{
    if (bytes > b->cap)
        return mp_error_set(err, MP_ETOOLARGE, "%s needs about %zu MB; the daemon's budget is %zu MB (option "
                            "max_buffered_bytes)", what, bytes >> 20, b->cap >> 20);
    size_t w = atomic_load(&b->working);
    do {
        size_t held = atomic_load(&b->held);
        if (held + w + bytes > b->cap)
            return mp_error_set(err, MP_EBUSY, "%s needs about %zu MB; the daemon holds %zu of its %zu MB budget "
                                "(max_buffered_bytes) now; retry later", what, bytes >> 20, (held + w) >> 20, b->cap >> 20);
    } while (!atomic_compare_exchange_weak(&b->working, &w, w + bytes));
    return MP_OK;
}

void mp_budget_release(mp_budget *b, size_t bytes)
{
    atomic_fetch_sub(&b->working, bytes);
}
