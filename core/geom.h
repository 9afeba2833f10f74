/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * geom.h - the narrow C boundary in front of CGAL.
 *
 * Everything CGAL does for medialpart goes through these functions: the
 * Delaunay/Voronoi diagram of a point set (geom_voronoi.cpp) - the
 * boundary samples for the medial axis and the faces' points for the
 * cells - reading and slicing meshes (geom_mesh.cpp), and triangulating
 * polygons (geom_solid.cpp); Clipper (geom_clip.cpp) intersects and
 * unites polygons on an integer grid for the exact cells.  Only plain C
 * types cross: no CGAL or
 * std:: type, no exception.  Every function returns 0 on success or a
 * negative MP_GEOM_* code, with a message copied into the caller's buffer.
 * Arrays handed out are malloc'ed; the caller frees them.
 */
#ifndef MP_GEOM_H
#define MP_GEOM_H

#include <stddef.h>

#ifdef __cplusplus
#define MP_GEOM_NOEXCEPT noexcept
extern "C" {
#else
#define MP_GEOM_NOEXCEPT
#endif

enum {
    MP_GEOM_OK = 0,
    MP_GEOM_ENOMEM = -1,   /* std::bad_alloc */
    MP_GEOM_EFAIL = -2,    /* a CGAL precondition or construction failed */
    MP_GEOM_EINTERNAL = -3 /* anything else */
};

/* One Voronoi ridge: the dual of the Delaunay edge between points s[0] and
 * s[1] (its perpendicular bisector).  It joins Voronoi vertices v[0] and
 * v[1] (then s[0] < s[1]), or, when v[1] is MP_GEOM_RAY, the edge is on
 * the convex hull and the ridge is the ray from v[0] to the right of
 * s[0] -> s[1] (the triangle of v[0] is on the edge's left: outwards). */
#define MP_GEOM_RAY ((size_t)-1)
typedef struct mp_geom_ridge {
    size_t v[2];
    size_t s[2];
} mp_geom_ridge;

/* Voronoi diagram of n >= 3 points xy[2n] (not all collinear, distinct).
 * On success *vxy holds 2 * *nv doubles (circumcentres of the finite
 * Delaunay faces, in a canonical order that depends only on the input),
 * *vsamples the 3 * *nv indices of the points each circle passes through
 * (ascending per vertex), and *ridges holds the *nr ridges, sorted by
 * (v[0], v[1]), rays last among those of a vertex.  Points are inserted in CGAL's spatial order (a Hilbert sort
 * after a shuffle by a generator with a fixed seed, local to the call), so
 * the result depends on the input only. */
int mp_geom_voronoi(const double *xy, size_t n, double **vxy, size_t **vsamples, size_t *nv,
                    mp_geom_ridge **ridges, size_t *nr, char *msg,
                    size_t msglen) MP_GEOM_NOEXCEPT;

/* The exact sign of the orientation of a, b, c (2 doubles each): 1 when
 * they turn left, -1 right, 0 collinear (CGAL's exact predicate: the one
 * the Delaunay triangulation itself answers to). */
int mp_geom_orientation(const double *a, const double *b, const double *c) MP_GEOM_NOEXCEPT;

/* A triangle soup read from a mesh file with CGAL's readers: STL (binary
 * or ASCII), OBJ or OFF, format "stl", "obj" or "off" (mesh.c reads OFF
 * and OBJ itself: CGAL's readers reserve what a file's counts say).  Faces with more than three vertices
 * are triangulated as fans.  *xyz holds 3 * *nv doubles, *tri 3 * *nt
 * vertex indices. */
int mp_geom_mesh_read(const char *data, size_t len, const char *format, double **xyz, size_t *nv, size_t **tri,
                      size_t *nt, char *msg, size_t msglen) MP_GEOM_NOEXCEPT;

/* A closed triangle mesh built from a soup, for slicing: an AABB tree
 * over its triangles (CGAL's Polygon_mesh_slicer).  The soup (*xyz, *tri,
 * malloc'ed) is taken: freed and set to NULL as soon as it is copied,
 * whatever the outcome.  *closed tells whether every edge has two
 * triangles (after orienting the soup); *h is the handle, freed with
 * mp_geom_slicer_free. */
int mp_geom_slicer_new(double **xyz, size_t nv, size_t **tri, size_t nt, int *closed, void **h, char *msg,
                       size_t msglen) MP_GEOM_NOEXCEPT;
void mp_geom_slicer_free(void *h) MP_GEOM_NOEXCEPT;

/* The cut of the mesh by the plane axis = z (axis 0 x, 1 y, 2 z): the
 * polylines, in the plane's coordinates (y, z for x; z, x for y; x, y for
 * z).  *xy holds 2 * *npts doubles, polyline k is points off[k] ..
 * off[k + 1] - 1, *open[k] 1 when it does not close (an open mesh). */
int mp_geom_slice(void *h, int axis, double z, double **xy, size_t *npts, size_t **off, int **open, size_t *nlines,
                  char *msg, size_t msglen) MP_GEOM_NOEXCEPT;

/* Polygons on an integer grid (the caller's: coordinates are whole
 * multiples of its quantum): ring r is points ring_off[r] ..
 * ring_off[r + 1] - 1 of xy (2 per point, not closed), polygon p is rings
 * poly_off[p] .. poly_off[p + 1] - 1, the first its outer ring
 * (counter-clockwise), the others its holes (clockwise).  Free with
 * mp_geom_polys_free. */
typedef struct mp_geom_polys {
    long long *xy;
    size_t *ring_off; /* nrings + 1 */
    size_t nrings;
    size_t *poly_off; /* npolys + 1 */
    size_t npolys;
} mp_geom_polys;

void mp_geom_polys_free(mp_geom_polys *p) MP_GEOM_NOEXCEPT;

/* A region to clip to: the rings (xy, ring_off as above, even-odd rule)
 * are copied; |coordinates| < 2^61.  *h is freed with
 * mp_geom_region_free. */
int mp_geom_region_new(const long long *xy, const size_t *ring_off, size_t nrings, void **h, char *msg,
                       size_t msglen) MP_GEOM_NOEXCEPT;
void mp_geom_region_free(void *h) MP_GEOM_NOEXCEPT;

/* The region of h intersected with the convex polygon cxy (n >= 3 points,
 * either orientation), into *out (zeroed first; no polygon when they do
 * not meet). */
int mp_geom_region_clip(const void *h, const long long *cxy, size_t n, mp_geom_polys *out, char *msg,
                        size_t msglen) MP_GEOM_NOEXCEPT;

/* The union of the polygons of in[0 .. nin - 1] (nonzero rule), into
 * *out. */
int mp_geom_union(const mp_geom_polys *in, size_t nin, mp_geom_polys *out, char *msg, size_t msglen) MP_GEOM_NOEXCEPT;

/* a AND b, or a MINUS b (op MP_GEOM_AND, MP_GEOM_MINUS; nonzero rule for
 * both), into *out (zeroed first; nothing when empty). */
enum { MP_GEOM_AND, MP_GEOM_MINUS };
int mp_geom_boolean(const mp_geom_polys *a, const mp_geom_polys *b, int op, mp_geom_polys *out, char *msg,
                    size_t msglen) MP_GEOM_NOEXCEPT;

/* The polygons of in (nonzero rule) offset by delta grid units (< 0:
 * inwards), mitred corners (limit 2), into *out (zeroed first; nothing
 * when the offset swallows them). */
int mp_geom_offset(const mp_geom_polys *in, double delta, mp_geom_polys *out, char *msg,
                   size_t msglen) MP_GEOM_NOEXCEPT;

/* Triangles covering a polygon with holes (geom_solid.cpp): nrings rings
 * of ring_len[r] points each, back to back in xy (2 doubles a point, not
 * closed), the faces inside an odd number of them, by CGAL's constrained
 * Delaunay triangulation.  *vxy holds 2 * *nv doubles: the input points
 * in order (a repeated point once), then any where rings cross; *tri 3 *
 * *nt indices, counter-clockwise; *edge 2 * *ne indices, the boundary's
 * edges (between a face inside and one outside), the inside on the left. */
int mp_geom_triangulate(const double *xy, const size_t *ring_len, size_t nrings, double **vxy, size_t *nv, size_t **tri,
                        size_t *nt, size_t **edge, size_t *ne, char *msg, size_t msglen) MP_GEOM_NOEXCEPT;

#ifdef __cplusplus
}
#endif
#endif
