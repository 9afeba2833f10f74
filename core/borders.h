/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * borders.h - the borders of the faces (faces.h) as directed pieces.
 *
 * Every Voronoi ridge of the face points (bisector of points i and j, a
 * segment or a ray) is cut where it crosses the boundary; its pieces
 * inside the layer are borders between faces i and j.  The boundary is cut
 * at the same points: between two crossings it belongs to the point the
 * two ridges share.  A face is then the directed pieces around it
 * (interior on the left).  The points are computed once and shared, so
 * pieces are linked by comparing coordinates exactly (faces.c).
 */
#ifndef MP_BORDERS_H
#define MP_BORDERS_H

#include "bindex.h"
#include "sample.h"

/* A directed piece of a face's border: of a ridge (other = the face
 * across) or of the boundary (other = MP__BORDER_NONE). */
typedef struct mp__border {
    mp_pt a, b;
    size_t face, other;
} mp__border;

#define MP__BORDER_NONE ((size_t)-1)

/* The pieces of the faces of points pts[0..n) (layer l's samples s
 * first, then any others inside it), into *out (*nout of them; the
 * caller frees it).  MP_OK, MP_ENOMEM or MP_EGEOM (the Voronoi diagram
 * failed) with err filled. */
int mp__borders_cut(const mp__layer *l, const mp__bindex *bi, const mp__samples *s, const mp_pt *pts, size_t n,
                   mp__border **out, size_t *nout, mp_error *err);

#endif
