/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * mesh_private.h - the layout of a mesh (mesh.h), shared by mesh.c (read,
 * placed, prepared) and slicing.c (cut into layers); no other file
 * includes it.
 */
#ifndef MP_MESH_PRIVATE_H
#define MP_MESH_PRIVATE_H

#include <stddef.h>

struct mp_mesh {
    double *xyz;
    size_t nv, nt;
    size_t *tri;
    int open;                 /* some edge has one triangle: cuts are closed by repair.h */
    double file_mm;           /* mm per unit the file declares (3MF), else 1 */
    size_t objects;           /* 3MF: mesh objects placed */
    void *slicer;             /* mp_mesh_prepare's; the soup (xyz, tri) is freed then */
    double lo[3], hi[3];
    char format[4];
};

#endif
