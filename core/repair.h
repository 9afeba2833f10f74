/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * repair.h - sections repaired as slicers repair them (core repair; used
 * by mesh.c's mp_mesh_slice).
 *
 * Gaps: a cut through a mesh that is not closed leaves open polylines.
 * They are joined end to end, the nearest ends first, wherever the gap is
 * under MP_REPAIR_CLOSE of the section's box diagonal; a chain whose ends
 * meet so is a closed loop.  A chain with no end that near closes on its
 * own chord when that is at most MP_REPAIR_CHORD of its length (a wall
 * missing: the section keeps its outline), else it is dropped (counted).
 *
 * Crossings: a section whose rings cross (the mesh crosses itself there:
 * self_intersection, rings_cross, hole_outside, holes_overlap,
 * parts_overlap) is replaced by the union of its rings, each oriented by
 * its nesting (outer counter-clockwise, holes clockwise), with the
 * nonzero rule (Clipper, on a grid of 2^-36 of the box diagonal), then
 * offset inwards by MP_REPAIR_SEPARATE of the diagonal so that rings that
 * touch at a point come apart (the layer's rings may not touch).
 */
#ifndef MP_REPAIR_H
#define MP_REPAIR_H

#include <stddef.h>

#include "medialpart.h"

#define MP_REPAIR_CLOSE 0.02
#define MP_REPAIR_CHORD 0.5
#define MP_REPAIR_SEPARATE 1e-7

/* Polylines: polyline k is points off[k] .. off[k + 1] - 1 of xy (2 per
 * point), open[k] when its ends do not meet.  The open ones joined into
 * closed loops as above: *loops gets the loops (malloc'ed, same layout,
 * the closing point not repeated: *nloops of them, *lxy their points),
 * *joined the gaps closed and *dropped the chains that could not close.
 * The ends are found through a grid (time about linear in the ends), and
 * ctx's cancel and deadline are checked as the chains grow.  MP_OK,
 * MP_ENOMEM, MP_ECANCELED or MP_EDEADLINE (err set). */
int mp__repair_join(const double *xy, const size_t *off, const int *open, size_t nlines, double close,
                    const mp_ctx *ctx, double **lxy, size_t **loff, size_t *nloops, size_t *joined, size_t *dropped,
                    mp_error *err);

/* 1 if code is one a union repairs. */
int mp__repair_crossing(int code);

/* The union of layer's polygons (rings oriented by their role) into
 * *pts, *rings, *polys (malloc'ed: rings and polys point into them), as
 * a layer view in *out.  MP_OK, MP_ENOMEM or MP_EGEOM. */
int mp__repair_unite(const mp_layer_in *layer, mp_pt **pts, mp_ring_in **rings, mp_polygon_in **polys,
                     mp_layer_in *out, mp_error *err);

#endif
