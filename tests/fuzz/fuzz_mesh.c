/*
 * fuzz_mesh.c - libFuzzer target: a mesh file (STL binary or ASCII, OBJ,
 * OFF; the format sniffed) read and, when it is one, cut at mid-height.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "mesh.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > (1 << 20)) return 0;
    mp_mesh *m = NULL;
    mp_error err;
    if (mp_mesh_read(data, size, NULL, &m, &err) == MP_OK) {
        double lo, hi;
        mp_mesh_range(m, MP_AXIS_Z, &lo, &hi);
        mp_slice s;
        if (mp_mesh_slice(m, MP_AXIS_Z, (lo + hi) / 2, NULL, &s, &err) == MP_OK) mp_slice_clear(&s);
        mp_mesh_free(m);
    }
    return 0;
}
