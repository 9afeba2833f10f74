/*
 * fuzz_request.c - libFuzzer target: one request line of the JSON-lines
 * protocol (and the HTTP body, the same parser), layers included, and a
 * partition_mesh's mesh_base64 found in the raw text, read and sliced.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "part.h"
#include "slice.h"
#include "request.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *buf = malloc(size ? size : 1); /* exactly size bytes: no NUL to lean on */
    if (!buf) return 0;
    memcpy(buf, data, size);
    mp_proto_limits lim = {64, 600000, 0};
    mp_proto_request *r = NULL;
    char id[MP_PROTO_MAX_ID + 1];
    mp_error err;
    if (mp_proto_request_parse(buf, size, &lim, &r, id, &err) == MP_OK) {
        if (r->mesh) mp_proto_request_slice(r, &lim, NULL, &err); /* a partition_mesh: read and cut */
        mp_proto_request_free(r);
    }
    free(buf);
    return 0;
}
