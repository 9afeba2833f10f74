/*
 * fuzz_layer.c - libFuzzer target: a GeoJSON layer read and then validated
 * (rings, orientation, crossings, holes, parts), as every job starts.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "layer.h"
#include "validate.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *buf = malloc(size ? size : 1);
    if (!buf) return 0;
    memcpy(buf, data, size);
    mp_proto_layer *pl = NULL;
    mp_error err;
    if (mp_proto_layer_parse(buf, size, &pl, &err) == MP_OK) {
        mp__layer *l = NULL;
        if (mp__layer_build(mp_proto_layer_view(pl), &l, &err) == MP_OK) mp__layer_free(l);
        mp_proto_layer_free(pl);
    }
    free(buf);
    return 0;
}
