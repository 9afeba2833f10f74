/*
 * fuzz_3mf.c - libFuzzer target: a 3MF package (zip, XML) read by
 * core/unzip.c and core/mesh_3mf.c under small budgets, and when it reads,
 * cut at mid-height.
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
    mp_mesh_limits lim = {20000, 20000, NULL};
    if (mp_mesh_read_soup_within(data, size, "3mf", &lim, &m, &err) != MP_OK) return 0;
    if (mp_mesh_prepare(m, &err) == MP_OK) {
        double lo, hi;
        mp_mesh_range(m, MP_AXIS_Z, &lo, &hi);
        mp_slice s;
        if (mp_mesh_slice(m, MP_AXIS_Z, (lo + hi) / 2, NULL, &s, &err) == MP_OK) mp_slice_clear(&s);
    }
    mp_mesh_free(m);
    return 0;
}
