/*
 * jsonmem.c - jansson's allocations, with a per-thread failure count
 * (jsonmem.h).
 */
#include "jsonmem.h"

#include <jansson.h>
#include <stdlib.h>

static _Thread_local unsigned long failures;

static void *json_alloc(size_t n)
{
    void *p = malloc(n);
    if (!p) failures++;
    return p;
}

void mp_proto_json_install(void)
{
    json_set_alloc_funcs(json_alloc, free);
}

unsigned long mp_proto__json_failures(void)
{
    return failures;
}
