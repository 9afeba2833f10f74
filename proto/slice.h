/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * slice.h - a mesh request sliced into the layers of a request (proto
 * slice): the mesh read, placed, checked against the limits, cut at its
 * heights (part.h says how a part's rows and events look).
 */
#ifndef MP_PROTO_SLICE_H
#define MP_PROTO_SLICE_H

#include "medialpart.h"
#include "part.h"
#include "request.h"

/* Where slicing stops early, and how much room the caller has. */
typedef struct mp_proto_slice_ctl {
    const mp_ctx *ctx;      /* cancel and deadline (checked between layers); may be NULL */
    size_t queue_capacity;  /* jobs the queue holds: more layers are MP_ETOOLARGE; 0 = no check */
    size_t queue_free;      /* room in it now: more layers are MP_EBUSY */
    /* Asked before memory is taken beyond the soup (the slicer: about
     * MP_MESH_SLICER_BYTES a triangle; then each section's points): MP_OK,
     * or a code (busy, too_large) with err that stops the slicing.  NULL:
     * nothing asked. */
    int (*charge)(void *user, size_t bytes, const char *what, mp_error *err);
    void *charge_user;
} mp_proto_slice_ctl;

/* What the slicer of a mesh costs a triangle (its surface mesh and AABB
 * tree, with the soup while it is built), peak RSS less the file: 180 B
 * measured on a 180,000-triangle torus (make attack's), rounded up.  A
 * mesh of many small closed pieces costs more: 530 B a triangle measured
 * on 25,600 separate cubes (307,200 triangles), so there the charge is
 * about half of what it holds. */
#define MP_MESH_SLICER_BYTES 256

/* Slices r's mesh (r->mesh, from mp_proto_request_parse or
 * mp_proto_part_request) into r->layers and r->part, checking before the
 * costly steps: the triangles against lim->max_triangles once they are
 * read (the file's bytes are freed then), the layer count against
 * lim->max_layers and ctl's queue before the slicer (the mesh and its
 * AABB tree) is built.  MP_OK, or a code with err; r->mesh is NULL after
 * either. */
int mp_proto_request_slice(mp_proto_request *r, const mp_proto_limits *lim, const mp_proto_slice_ctl *ctl,
                           mp_error *err);

#endif
